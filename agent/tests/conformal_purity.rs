//! Keeps the conformal core pure: no IO, no simulation, no scene formats, no models, no other
//! module of the agent. Score matrices and labels in, sets and metrics out.

#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};

/// Text that must not appear in the code of `agent/src/conformal` (comments excluded).
const FORBIDDEN: &[&str] = &[
    "use sim",
    "sim::",
    "use scenes",
    "scenes::",
    "std::fs",
    "std::io",
    "std::net",
    "std::process",
    "std::env",
    "File::",
    "println!",
    "eprintln!",
    "print!",
    "ureq",
    "ort::",
    "tokenizers",
    "serde_json",
];

/// The code of a Rust file without its `//` comments (doc comments included), so that prose
/// may name what the code must not use.
fn code_only(text: &str) -> String {
    text.lines()
        .map(|line| match line.find("//") {
            Some(i) => &line[..i],
            None => line,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every forbidden use in `text`, as (line number, pattern).
fn violations(text: &str) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    for (i, line) in code_only(text).lines().enumerate() {
        for pat in FORBIDDEN {
            if line.contains(pat) {
                found.push((i + 1, (*pat).to_string()));
            }
        }
        // Within the crate, the core may only use itself.
        let mut rest = line;
        while let Some(pos) = rest.find("crate::") {
            let after = &rest[pos + "crate::".len()..];
            if !after.starts_with("conformal") {
                found.push((
                    i + 1,
                    format!("crate::{}", after.split(';').next().unwrap_or("")),
                ));
            }
            rest = after;
        }
    }
    found
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("agent/src/conformal is readable") {
        let path = entry.expect("directory entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn the_conformal_core_does_no_io_and_uses_no_simulation() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/conformal");
    let mut files = Vec::new();
    rust_files(&dir, &mut files);
    files.sort();
    assert!(
        files.len() >= 5,
        "expected the conformal module's files in {}",
        dir.display()
    );
    let mut report = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(file).expect("a source file is readable");
        for (line, pat) in violations(&text) {
            report.push(format!("{}:{line}: {pat}", file.display()));
        }
    }
    assert!(
        report.is_empty(),
        "the conformal core must stay pure:\n{}",
        report.join("\n")
    );
}

#[test]
fn the_check_catches_what_it_should() {
    assert!(!violations("use std::fs::File;").is_empty());
    assert!(!violations("let w = sim::World::new();").is_empty());
    assert!(!violations("use crate::nav::plan;").is_empty());
    assert!(violations("use crate::conformal::Method;").is_empty());
    assert!(violations("/// the conformal core never uses std::fs").is_empty());
}
