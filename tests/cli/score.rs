//! `swpc score` and `swpc dataset export` on generated scenes.

use std::path::{Path, PathBuf};
use std::process::Output;

use crate::util::swpc;

fn generate(dir: &Path, houses: &str, seed: &str) {
    let out = swpc(&[
        "scenes",
        "generate",
        "--out",
        dir.to_str().expect("utf-8 path"),
        "--houses",
        houses,
        "--seed",
        seed,
    ]);
    assert!(
        out.status.success(),
        "generate: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn first_scan(dir: &Path) -> PathBuf {
    let mut scans: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("list")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.join("house_segmentations").is_dir())
        .collect();
    scans.sort();
    scans.into_iter().next().expect("a generated scan")
}

/// One generated house with `seed` in `dir`, and its scan folder.
fn generated_scan(dir: &Path, seed: &str) -> PathBuf {
    generate(dir, "1", seed);
    first_scan(dir)
}

/// `swpc score` of `text` on level 0 of `scene`, with `extra` arguments.
fn score(scene: &Path, text: &str, extra: &[&str]) -> Output {
    let mut args = vec![
        "score",
        "--scene",
        scene.to_str().expect("utf-8"),
        "--level",
        "0",
        "--text",
        text,
    ];
    args.extend(extra);
    swpc(&args)
}

#[test]
fn score_prints_probabilities_over_every_room_sorted() {
    let dir = tempfile::tempdir().expect("tempdir");
    let scan = generated_scan(dir.path(), "5");
    let out = score(
        &scan,
        "Could you take me to the bedroom with the bed?",
        &["--json"],
    );
    assert!(
        out.status.success(),
        "score: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    assert_eq!(v["model"], "roomclip-small");
    let rooms = v["rooms"].as_array().expect("rooms");
    assert!(rooms.len() >= 2, "{v}");
    let probs: Vec<f64> = rooms
        .iter()
        .map(|r| r["prob"].as_f64().expect("prob"))
        .collect();
    assert!((probs.iter().sum::<f64>() - 1.0).abs() < 1e-4, "{probs:?}");
    assert!(probs.windows(2).all(|w| w[0] >= w[1]), "sorted: {probs:?}");
    let mut regions: Vec<i64> = rooms
        .iter()
        .map(|r| r["region"].as_i64().expect("region"))
        .collect();
    regions.sort();
    regions.dedup();
    assert_eq!(regions.len(), rooms.len(), "each room once");
    assert!(
        rooms
            .iter()
            .all(|r| r["label"].as_str().is_some_and(|l| !l.is_empty()))
    );
}

#[test]
fn score_reports_bad_input_clearly() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = score(dir.path(), "x", &["--json"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("error"));
    let scan = generated_scan(dir.path(), "6");
    let out = score(
        &scan,
        "the kitchen",
        &["--model", "/nonexistent/model.toml"],
    );
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/model.toml"));
}

#[test]
fn dataset_export_writes_views_and_pairs_of_one_split() {
    let dir = tempfile::tempdir().expect("tempdir");
    let scenes = dir.path().join("scenes");
    generate(&scenes, "4", "7");
    let mut seen_floors = Vec::new();
    for split in ["train", "test"] {
        let out_dir = dir.path().join(split);
        let out = swpc(&[
            "dataset",
            "export",
            "--scenes",
            scenes.to_str().expect("utf-8"),
            "--split",
            split,
            "--out",
            out_dir.to_str().expect("utf-8"),
            "--texts-per-setting",
            "2",
        ]);
        assert!(
            out.status.success(),
            "export: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = std::fs::read_to_string(out_dir.join("pairs.jsonl")).expect("pairs.jsonl");
        let mut floors = std::collections::BTreeSet::new();
        let mut settings = std::collections::BTreeSet::new();
        let mut n = 0;
        for line in text.lines() {
            let v: serde_json::Value = serde_json::from_str(line).expect("a JSON line");
            let image = out_dir.join(v["image"].as_str().expect("image"));
            let bytes = std::fs::read(&image).expect("the view exists");
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}", image.display());
            assert!(!v["text"].as_str().expect("text").is_empty());
            assert!(v["label"].as_str().is_some() && v["region"].as_u64().is_some());
            settings.insert(v["setting"].as_str().expect("setting").to_string());
            floors.insert((
                v["scan_id"].as_str().expect("scan").to_string(),
                v["level"].as_u64().expect("level"),
            ));
            n += 1;
        }
        assert!(n > 0);
        assert_eq!(settings.len(), 3, "{settings:?}");
        // stderr is a pipe here: the progress comes as plain lines, from none to every floor.
        let err = String::from_utf8_lossy(&out.stderr);
        let total = floors.len();
        assert!(err.contains("exporting floors: 0/"), "{err}");
        assert!(
            err.contains(&format!("exporting floors: {total}/{total} (")),
            "{err}"
        );
        seen_floors.push(floors);
    }
    assert!(
        seen_floors[0].is_disjoint(&seen_floors[1]),
        "train and test floors overlap"
    );
}

#[test]
fn dataset_export_writes_room_facts_and_phrases_and_eval_measures_them() {
    let dir = tempfile::tempdir().expect("tempdir");
    let scenes = dir.path().join("scenes");
    generate(&scenes, "3", "7");
    let scenes_s = scenes.to_str().expect("utf-8");
    let out_dir = dir.path().join("export");
    let out = swpc(&[
        "dataset",
        "export",
        "--scenes",
        scenes_s,
        "--split",
        "train",
        "--test-floors",
        "0",
        "--calibration-floors",
        "0",
        "--out",
        out_dir.to_str().expect("utf-8"),
        "--texts-per-setting",
        "1",
        "--phrases",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rooms = std::fs::read_to_string(out_dir.join("rooms.jsonl")).expect("rooms.jsonl");
    let images = std::fs::read_dir(out_dir.join("images"))
        .expect("images")
        .count();
    assert_eq!(rooms.lines().count(), images);
    let mut objects = 0;
    for line in rooms.lines() {
        let v: serde_json::Value = serde_json::from_str(line).expect("a JSON line");
        let nouns = v["nouns"].as_array().expect("nouns");
        assert!(!nouns.is_empty() && v["label"].is_string() && v["area_m2"].is_f64());
        for o in v["objects"].as_array().expect("objects") {
            assert_eq!(o["names"][0], o["name"], "{o}");
            objects += 1;
        }
    }
    assert!(objects > 0);
    let pairs = std::fs::read_to_string(out_dir.join("pairs.jsonl")).expect("pairs.jsonl");
    let mut kinds = std::collections::BTreeSet::new();
    for line in pairs.lines() {
        let v: serde_json::Value = serde_json::from_str(line).expect("a JSON line");
        if v["setting"] == "phrase" {
            assert_eq!(v["wording"], "training");
            kinds.insert(v["kind"].as_str().expect("kind").to_string());
        } else {
            assert!(v.get("kind").is_none(), "{v}");
        }
    }
    let want: std::collections::BTreeSet<String> = ["type", "object", "colour", "material"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    assert_eq!(kinds, want);

    let out = swpc(&[
        "dataset",
        "eval",
        "--scenes",
        scenes_s,
        "--split",
        "train",
        "--test-floors",
        "0",
        "--calibration-floors",
        "0",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let share = |x: &serde_json::Value| x.as_f64().is_some_and(|f| (0.0..=1.0).contains(&f));
    for wording in ["training", "evaluation"] {
        let m = &v["wordings"][wording]["detailed"];
        assert!(
            share(&m["tiny"]) && share(&m["ece"]) && share(&m["top1"]),
            "{m}"
        );
        assert!(m["nll"].as_f64().is_some_and(|f| f >= 0.0), "{m}");
    }
    for kind in ["type", "object", "colour", "material"] {
        let m = &v["phrases"][kind];
        assert!(m["rooms"].as_u64().is_some_and(|n| n > 0), "{kind}: {m}");
        assert!(share(&m["top_true"]) && share(&m["chance"]), "{kind}: {m}");
    }
    assert!(v["phrases"]["type"]["phrases"].as_u64() > Some(20));
    assert!(
        v["held_out_nouns"]["usual nouns of those types"]["queries"].as_u64() > Some(0),
        "{}",
        v["held_out_nouns"]
    );
}
