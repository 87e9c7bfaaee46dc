//! `swpc conformal`: calibration and sets from JSON Lines files, as a user runs it.

use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::util::swpc;

/// Writes `lines` to a file in `dir` and returns its path.
fn write(dir: &Path, name: &str, lines: &[&str]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, lines.join("\n") + "\n").expect("write a test file");
    path
}

/// Nine calibration pairs on floors of 2 to 4 rooms whose LAC scores (1 - p of the label) are
/// 0.1, 0.2, ..., 0.9.
fn calibration(dir: &Path) -> PathBuf {
    write(
        dir,
        "calib.jsonl",
        &[
            r#"{"label": 0, "probs": [0.9, 0.1]}"#,
            r#"{"label": 1, "probs": [0.2, 0.8]}"#,
            r#"{"label": 2, "probs": [0.1, 0.2, 0.7]}"#,
            r#"{"label": 0, "probs": [0.6, 0.4]}"#,
            r#"{"label": 3, "probs": [0.2, 0.2, 0.1, 0.5]}"#,
            "",
            r#"{"label": 1, "probs": [0.5, 0.4, 0.1]}"#,
            r#"{"label": 0, "probs": [0.3, 0.7]}"#,
            r#"{"label": 1, "probs": [0.7, 0.2, 0.1]}"#,
            r#"{"label": 0, "probs": [0.1, 0.9]}"#,
        ],
    )
}

fn test_rows(dir: &Path) -> PathBuf {
    write(
        dir,
        "test.jsonl",
        &[
            r#"{"label": 1, "probs": [0.05, 0.95]}"#,
            r#"{"label": 0, "probs": [0.35, 0.3, 0.35]}"#,
            r#"{"label": 2, "probs": [0.6, 0.3, 0.05, 0.05]}"#,
        ],
    )
}

fn run_json(args: &[&str]) -> Value {
    let out = swpc(args);
    assert!(
        out.status.success(),
        "swpc {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON object")
}

/// The arguments of `swpc conformal` on `calib` and `test` at `alpha` with `method`.
fn conformal_args<'a>(
    calib: &'a str,
    test: &'a str,
    alpha: &'a str,
    method: &'a str,
) -> Vec<&'a str> {
    vec![
        "conformal",
        "--calib",
        calib,
        "--test",
        test,
        "--alpha",
        alpha,
        "--method",
        method,
    ]
}

/// The JSON output of `swpc conformal` on `calib` and `test` at `alpha` with `method`.
fn conformal_json(calib: &str, test: &str, alpha: &str, method: &str) -> Value {
    let mut args = conformal_args(calib, test, alpha, method);
    args.push("--json");
    run_json(&args)
}

fn sets(v: &Value) -> Vec<Vec<u64>> {
    v["sets"]
        .as_array()
        .expect("sets is an array")
        .iter()
        .map(|s| {
            s.as_array()
                .expect("a set is an array")
                .iter()
                .map(|r| r.as_u64().expect("a room index"))
                .collect()
        })
        .collect()
}

fn paths(dir: &Path) -> (String, String) {
    (
        calibration(dir).display().to_string(),
        test_rows(dir).display().to_string(),
    )
}

#[test]
fn lac_uses_the_exact_order_statistic() {
    let dir = tempfile::tempdir().unwrap();
    let (calib, test) = paths(dir.path());
    // n = 9, alpha = 0.1: k = ceil(10 * 0.9) = 9 exactly, q_hat the largest score (0.9). A rank
    // rounded up by floating error would give k = 10 > n and full sets.
    let v = conformal_json(&calib, &test, "0.1", "lac");
    assert_eq!(v["method"], "lac");
    assert_eq!(v["alpha"], 0.1);
    assert_eq!(v["n"], 9);
    assert_eq!(v["k"], 9);
    assert!((v["qhat"].as_f64().unwrap() - 0.9).abs() < 1e-12);
    // Row 1: 1 - 0.05 > 0.9, so only room 1. Row 2: all rooms, ties (rooms 0 and 2) by index.
    // Row 3: rooms with p >= 0.1.
    assert_eq!(sets(&v), vec![vec![1], vec![0, 2, 1], vec![0, 1]]);
    assert!((v["coverage"].as_f64().unwrap() - 2.0 / 3.0).abs() < 1e-12);
    assert!((v["avg_set_size"].as_f64().unwrap() - 2.0).abs() < 1e-12);
    assert!((v["help_rate"].as_f64().unwrap() - 2.0 / 3.0).abs() < 1e-12);
    // At alpha = 0.5: k = 5, q_hat = 0.5.
    let v = conformal_json(&calib, &test, "0.5", "lac");
    assert_eq!(v["k"], 5);
    assert_eq!(sets(&v), vec![vec![1], vec![], vec![0]]);
    assert_eq!(v["empty_rate"].as_f64().unwrap(), 1.0 / 3.0);
}

#[test]
fn the_ends_of_alpha() {
    let dir = tempfile::tempdir().unwrap();
    let (calib, test) = paths(dir.path());
    let v = conformal_json(&calib, &test, "0", "lac");
    assert_eq!(v["k"], 10);
    assert_eq!(v["qhat"], 1.0);
    assert_eq!(v["coverage"], 1.0);
    assert_eq!(sets(&v)[2].len(), 4);
    let v = conformal_json(&calib, &test, "1", "lac");
    assert_eq!(v["k"], 0);
    assert_eq!(v["qhat"], -1.0);
    assert_eq!(v["help_rate"], 1.0);
    assert!(sets(&v).iter().all(Vec::is_empty));
    // The paper's formula names the top room even then.
    let v = conformal_json(&calib, &test, "1", "lac-plus1");
    assert_eq!(sets(&v), vec![vec![1], vec![0], vec![0]]);
    let v = conformal_json(&calib, &test, "0", "aps");
    assert_eq!(v["qhat"], f64::MAX);
}

#[test]
fn aps_raps_and_randomisation_are_seeded() {
    let dir = tempfile::tempdir().unwrap();
    let (calib, test) = paths(dir.path());
    let base = [
        "conformal",
        "--calib",
        &calib,
        "--test",
        &test,
        "--alpha",
        "0.3",
        "--json",
    ];
    let aps = run_json(&[&base[..], &["--method", "aps"]].concat());
    // Every APS set holds the top room unless q_hat is -inf.
    assert!(sets(&aps).iter().all(|s| !s.is_empty()));
    let raps = run_json(
        &[
            &base[..],
            &["--method", "raps", "--lambda", "0.5", "--k-reg", "1"],
        ]
        .concat(),
    );
    assert_eq!(raps["method"], "raps");
    assert!(sets(&raps).iter().all(|s| !s.is_empty()));
    let err = swpc(&[&base[..], &["--method", "raps", "--lambda", "-1"]].concat());
    assert!(!err.status.success());
    let r1 = run_json(
        &[
            &base[..],
            &["--method", "aps", "--randomized", "--seed", "3"],
        ]
        .concat(),
    );
    let r2 = run_json(
        &[
            &base[..],
            &["--method", "aps", "--randomized", "--seed", "3"],
        ]
        .concat(),
    );
    assert_eq!(r1, r2);
    assert_eq!(r1["randomized"], true);
    assert_eq!(r1["seed"], 3);
}

#[test]
fn unlabelled_test_rows_have_no_coverage() {
    let dir = tempfile::tempdir().unwrap();
    let calib = calibration(dir.path());
    let test = write(
        dir.path(),
        "unlabelled.jsonl",
        &[
            r#"{"probs": [0.5, 0.5]}"#,
            r#"{"probs": [0.2, 0.3, 0.1, 0.1, 0.3]}"#,
        ],
    );
    let v = conformal_json(
        calib.to_str().unwrap(),
        test.to_str().unwrap(),
        "0.2",
        "lac",
    );
    assert!(v["coverage"].is_null());
    assert_eq!(v["n_test"], 2);
}

#[test]
fn text_summary() {
    let dir = tempfile::tempdir().unwrap();
    let (calib, test) = paths(dir.path());
    let out = swpc(&conformal_args(&calib, &test, "0.1", "lac"));
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("k = 9 of n = 9"), "{text}");
    assert!(text.contains("coverage 0.6667"), "{text}");
}

/// Runs with a bad calibration file (or arguments) and returns stderr.
fn refused(calib_lines: &[&str], extra: &[&str]) -> String {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let calib = write(dir.path(), "bad.jsonl", calib_lines);
    let test = test_rows(dir.path());
    let mut args = vec![
        "conformal",
        "--calib",
        calib.to_str().expect("a UTF-8 path"),
        "--test",
        test.to_str().expect("a UTF-8 path"),
        "--method",
        "lac",
    ];
    if !extra.contains(&"--alpha") {
        args.extend(["--alpha", "0.1"]);
    }
    args.extend(extra);
    let out = swpc(&args);
    assert!(!out.status.success(), "{args:?} was accepted");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn bad_input_is_refused_with_file_and_line() {
    let good = r#"{"label": 0, "probs": [0.9, 0.1]}"#;
    let err = refused(&[good, r#"{"label": 0, "probs": [1.1, -0.1]}"#], &[]);
    assert!(
        err.contains("bad.jsonl:2") && err.contains("probs[1] = -0.1"),
        "{err}"
    );
    let err = refused(&[good, r#"{"label": 0, "probs": [0.5, 0.4]}"#], &[]);
    assert!(
        err.contains("bad.jsonl:2") && err.contains("sum to 0.9"),
        "{err}"
    );
    let err = refused(&[good, good, r#"{"label": 0, "probs": [NaN, 1.0]}"#], &[]);
    assert!(
        err.contains("bad.jsonl:3") && err.contains("NaN or Infinity is not a JSON number"),
        "{err}"
    );
    let err = refused(&[r#"{"label": 2, "probs": [0.5, 0.5]}"#], &[]);
    assert!(
        err.contains("bad.jsonl:1") && err.contains("label 2 is out of range"),
        "{err}"
    );
    let err = refused(&[good, "{\"label\": 0, \"probs\": [0.5, 0.5]"], &[]);
    assert!(
        err.contains("bad.jsonl:2") && err.contains("bad JSON"),
        "{err}"
    );
    let err = refused(&[r#"{"probs": [0.5, 0.5]}"#], &[]);
    assert!(
        err.contains("bad.jsonl:1") && err.contains("missing \"label\""),
        "{err}"
    );
    let err = refused(&[r#"{"label": 0, "probs": []}"#], &[]);
    assert!(
        err.contains("bad.jsonl:1") && err.contains("empty"),
        "{err}"
    );
    let err = refused(&[r#"{"label": 0, "prob": [1.0]}"#], &[]);
    assert!(err.contains("bad.jsonl:1"), "{err}");
    let err = refused(&["", "  "], &[]);
    assert!(
        err.contains("bad.jsonl") && err.contains("no calibration pairs"),
        "{err}"
    );
    let err = refused(&[good], &["--alpha", "1.5"]);
    assert!(err.contains("--alpha"), "{err}");
    let err = refused(&[good], &["--alpha", "-0.1"]);
    assert!(err.contains("--alpha"), "{err}");
    let err = refused(&[good], &["--lambda", "0.1"]);
    assert!(err.contains("--lambda"), "{err}");
}

#[test]
fn mixed_labels_in_the_test_file_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let calib = calibration(dir.path());
    let test = write(
        dir.path(),
        "mixed.jsonl",
        &[
            r#"{"label": 0, "probs": [0.5, 0.5]}"#,
            r#"{"probs": [0.5, 0.5]}"#,
        ],
    );
    let out = swpc(&conformal_args(
        calib.to_str().unwrap(),
        test.to_str().unwrap(),
        "0.2",
        "lac",
    ));
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("mixed.jsonl:2"), "{err}");
}
