//! `swpc score` and `swpc dataset eval` open their model the way `swpc experiment` does: on
//! the backend `SWPC_ORT_BACKEND` names, refusing a name it does not know.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn swpc_with_backend(backend: &str, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_swpc"))
        .args(args)
        .env("SWPC_ORT_BACKEND", backend)
        .env_remove("ORT_DYLIB_PATH")
        .output()
        .expect("the swpc binary runs")
}

/// Three generated houses in `dir`, and the folder of the first scan.
fn scenes(dir: &Path) -> PathBuf {
    let out = crate::util::swpc(&[
        "scenes",
        "generate",
        "--out",
        dir.to_str().unwrap(),
        "--houses",
        "3",
        "--seed",
        "4",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut scans: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("house_segmentations").is_dir())
        .collect();
    scans.sort();
    scans.remove(0)
}

#[test]
fn score_and_dataset_eval_honour_swpc_ort_backend() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("scenes");
    let scan = scenes(&root);
    let score = [
        "score",
        "--scene",
        scan.to_str().unwrap(),
        "--text",
        "the kitchen",
        "--json",
    ];
    let eval = [
        "dataset",
        "eval",
        "--scenes",
        root.to_str().unwrap(),
        "--split",
        "test",
        "--test-floors",
        "1",
        "--calibration-floors",
        "1",
        "--json",
    ];
    for args in [&score[..], &eval[..]] {
        let out = swpc_with_backend("tract", args);
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(v["backend"], "tract", "{args:?}: {v}");

        let out = swpc_with_backend("cuda-please", args);
        assert!(!out.status.success(), "{args:?} accepted a bad backend");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("SWPC_ORT_BACKEND=\"cuda-please\"") && err.contains("\"tract\""),
            "{args:?}: {err}"
        );
    }
}
