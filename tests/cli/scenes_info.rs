//! `swpc scenes info`: the golden house written as a scan folder, summarised as JSON and text.

use std::path::Path;

use crate::util::swpc;

const GOLDEN: &str = include_str!("../../scenes/tests/data/golden.house");

/// Writes the golden house as `<root>/golden1/house_segmentations/golden1.house`.
fn golden_scan(root: &Path) -> std::path::PathBuf {
    let scan = root.join("golden1");
    std::fs::create_dir_all(scan.join("house_segmentations")).expect("mkdir");
    std::fs::create_dir_all(scan.join("region_segmentations")).expect("mkdir");
    std::fs::write(scan.join("house_segmentations/golden1.house"), GOLDEN).expect("write");
    scan
}

fn info_json(path: &Path) -> serde_json::Value {
    let out = swpc(&[
        "scenes",
        "info",
        path.to_str().expect("a UTF-8 path"),
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("the output is JSON")
}

#[test]
fn json_summary_of_a_scan_folder() {
    let root = tempfile::tempdir().unwrap();
    let scan = golden_scan(root.path());
    let v = info_json(&scan);
    assert_eq!(v["scan_id"], "golden1");
    assert_eq!(v["objects"], 3);
    assert_eq!(v["categories"], 3);
    let levels = v["levels"].as_array().unwrap();
    assert_eq!(levels.len(), 2);
    assert_eq!(levels[0]["index"], 0);
    assert_eq!(levels[0]["portals"], 1);
    assert_eq!(levels[1]["portals"], 1);
    let regions = levels[0]["regions"].as_array().unwrap();
    assert_eq!(regions.len(), 2);
    assert_eq!(regions[0]["index"], 0);
    assert_eq!(regions[0]["label"], "b");
    assert_eq!(regions[0]["label_name"], "bedroom");
    assert!((regions[0]["area_m2"].as_f64().unwrap() - 6.0).abs() < 1e-9);
    assert_eq!(regions[0]["objects"], 1);
    assert_eq!(regions[1]["label"], "k");
    assert_eq!(regions[1]["label_name"], "kitchen");
    let upstairs = levels[1]["regions"].as_array().unwrap();
    assert_eq!(upstairs[0]["label"], "-");
    assert_eq!(upstairs[0]["label_name"], "no label");
    assert!((upstairs[0]["area_m2"].as_f64().unwrap() - 3.0).abs() < 1e-9);
    assert_eq!(upstairs[1]["label"], "h");
    assert_eq!(upstairs[1]["area_m2"], 0.0);

    // The same summary from the `.house` file itself.
    let house = scan.join("house_segmentations/golden1.house");
    assert_eq!(info_json(&house), v);
}

#[test]
fn text_summary() {
    let root = tempfile::tempdir().unwrap();
    let scan = golden_scan(root.path());
    let out = swpc(&["scenes", "info", scan.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("scan golden1: 2 level(s), 4 region(s)"),
        "{text}"
    );
    assert!(text.contains("level 1: 2 region(s), 1 portal(s)"), "{text}");
    assert!(
        text.lines()
            .any(|l| l.contains("bedroom") && l.contains("6.00")),
        "{text}"
    );
}

#[test]
fn a_broken_house_file_is_a_clear_error() {
    let root = tempfile::tempdir().unwrap();
    let scan = golden_scan(root.path());
    let path = scan.join("house_segmentations/golden1.house");
    std::fs::write(&path, GOLDEN.replace("R 1 0 0 0 k", "R 1 7 0 0 k")).unwrap();
    let out = swpc(&["scenes", "info", scan.to_str().unwrap(), "--json"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("golden1.house:6:"), "{err}");
    assert!(err.contains("level 7"), "{err}");
    assert!(out.stdout.is_empty());
}
