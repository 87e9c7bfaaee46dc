//! Helpers shared by the end-to-end tests.

use std::process::{Command, Output};

/// Runs the `swpc` binary built for this test run with the given arguments.
pub fn swpc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_swpc"))
        .args(args)
        .output()
        .expect("the swpc binary runs")
}

/// Generates one synthetic house of `seed` into `root` with `swpc scenes generate`, asserting
/// that it succeeds.
pub fn generate_house(root: &std::path::Path, seed: u64) {
    let seed = seed.to_string();
    let out = swpc(&[
        "scenes",
        "generate",
        "--out",
        root.to_str().expect("a UTF-8 path"),
        "--houses",
        "1",
        "--seed",
        &seed,
    ]);
    assert!(
        out.status.success(),
        "generating a house failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn help_lists_subcommands() {
    let out = swpc(&["--help"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("scenes"), "{text}");
}
