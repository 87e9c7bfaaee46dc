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

/// The well-formed seeds read without error, so that the fuzzers' mutations of them reach past
/// the headers into the records (the others are kept to start from an error path).
#[test]
fn the_well_formed_seeds_read() {
    let seeds = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/seeds");
    let bytes = |f: &str| std::fs::read(seeds.join(f)).unwrap();
    let text = |f: &str| String::from_utf8(bytes(f)).unwrap();
    for f in [
        "house/golden.house",
        "house/golden_crlf.house",
        "house/one_room.house",
    ] {
        scenes::house::HouseFile::parse(&text(f), Path::new(f))
            .unwrap_or_else(|e| panic!("{f}: {e}"));
    }
    for f in [
        "ply/quad_minimal.ply",
        "ply/region_binary.ply",
        "ply/triangle_ascii.ply",
        "ply/triangle_big_endian.ply",
        "ply/triangle_binary.ply",
    ] {
        scenes::ply::parse_region_mesh(&bytes(f), Path::new(f))
            .unwrap_or_else(|e| panic!("{f}: {e}"));
    }
    for f in [
        "scorefile/crlf.jsonl",
        "scorefile/labelled.jsonl",
        "scorefile/unlabelled.jsonl",
    ] {
        benchmark::scorefile::parse(&bytes(f), Path::new(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
    }
    for f in [
        "config/conformal.toml",
        "config/defaults.toml",
        "config/partial.toml",
    ] {
        experiment::ExperimentConfig::from_toml(&text(f), f).unwrap_or_else(|e| panic!("{f}: {e}"));
    }
}
