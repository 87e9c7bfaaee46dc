//! Every file of the fuzz targets' committed corpora (`fuzz/seeds/<target>/`: the seeds and
//! each input a fuzzer found that failed once) replayed through the targets' own properties,
//! so that `cargo test` checks the fuzzers' findings without running a fuzzer.

use std::path::Path;

#[path = "../../fuzz/src/lib.rs"]
#[allow(dead_code, missing_docs)]
mod properties;

fn replay(target: &str, check: fn(&[u8])) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/seeds")
        .join(target);
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    assert!(!files.is_empty(), "{} holds no corpus", dir.display());
    for f in &files {
        let bytes = std::fs::read(f).unwrap();
        // A panic names the file that caused it.
        let r = std::panic::catch_unwind(|| check(&bytes));
        assert!(r.is_ok(), "{} fails the {target} property", f.display());
    }
}

#[test]
fn house_corpus() {
    replay("house", properties::house);
}

#[test]
fn ply_corpus() {
    replay("ply", properties::ply);
}

#[test]
fn scorefile_corpus() {
    replay("scorefile", properties::scorefile);
}

#[test]
fn config_corpus() {
    replay("config", properties::config);
}
