//! Helpers shared by the end-to-end tests.

use std::process::{Command, Output};

/// Runs the `swpc` binary built for this test run with the given arguments.
pub fn swpc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_swpc"))
        .args(args)
        .output()
        .expect("the swpc binary runs")
}

#[test]
fn help_lists_subcommands() {
    let out = swpc(&["--help"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("scenes"), "{text}");
}
