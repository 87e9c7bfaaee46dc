//! `swpc experiment --quick` end to end on a small generated dataset: the files it writes, the
//! conformal guarantee on its curves, determinism across thread counts, resuming after an
//! interruption, and sharding with `swpc merge`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use crate::util::swpc;

/// The dataset of the quick run, generated once and reused (its manifest is checked).
fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("swpc-quick-data")
}

fn experiment(out: &Path, threads: &str, extra: &[&str]) -> Output {
    let data = data_dir();
    let mut args = vec![
        "experiment",
        "--quick",
        "--data",
        data.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let out = Command::new(env!("CARGO_BIN_EXE_swpc"))
        .args(&args)
        .env("RAYON_NUM_THREADS", threads)
        .output()
        .expect("the swpc binary runs");
    assert!(
        out.status.success(),
        "swpc {args:?} failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

struct Row {
    method: String,
    setting: String,
    alpha: Option<f64>,
    success: f64,
    help: f64,
    coverage: f64,
}

fn curves(dir: &Path) -> Vec<Row> {
    let text = std::fs::read_to_string(dir.join("curves.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some(
            "method,setting,alpha,success,help_rate,avg_set_size,normalized_set_size,coverage,\
             empty_rate,unassisted_error"
        )
    );
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f.len(), 10, "{l}");
            Row {
                method: f[0].into(),
                setting: f[1].into(),
                alpha: (!f[2].is_empty()).then(|| f[2].parse().unwrap()),
                success: f[3].parse().unwrap(),
                help: f[4].parse().unwrap(),
                coverage: f[7].parse().unwrap(),
            }
        })
        .collect()
}

fn keep_lines(path: &Path, n: usize, partial: &str) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut kept: String = text.lines().take(n).map(|l| format!("{l}\n")).collect();
    kept.push_str(partial);
    std::fs::write(path, kept).unwrap();
}

#[test]
fn quick_experiment_end_to_end() {
    let tmp = tempfile::tempdir().unwrap();
    let a = tmp.path().join("a");
    let run = experiment(&a, "2", &["--record", "1"]);
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        stdout.contains("Beside the paper") && stdout.contains("Bound:"),
        "{stdout}"
    );
    for f in [
        "results.json",
        "curves.csv",
        "calibration.json",
        "episodes.jsonl",
        "fig3a_success_vs_set_size.png",
        "fig3b_success_vs_help_rate.png",
        "coverage_vs_alpha.png",
        "fig4_qualitative.png",
    ] {
        assert!(a.join(f).is_file(), "{f} missing; stdout:\n{stdout}");
    }
    let png = std::fs::read(a.join("fig3a_success_vs_set_size.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"));
    let rec = std::fs::read_dir(a.join("recordings")).unwrap().count();
    assert_eq!(rec, 2, "one .rrd and one .mcap");

    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("results.json")).unwrap()).unwrap();
    let n_cal = results["data"]["calibration_pairs"]["brief"]
        .as_f64()
        .unwrap();
    let n_test = results["data"]["test_instructions"]["brief"]
        .as_f64()
        .unwrap();
    let episodes = std::fs::read_to_string(a.join("episodes.jsonl")).unwrap();
    assert!(episodes.lines().count() >= 3, "{episodes}");
    for line in episodes.lines() {
        let e: serde_json::Value = serde_json::from_str(line).unwrap();
        for k in [
            "recognition_success",
            "navigation_success",
            "task_success",
            "spl",
            "failure_reason",
        ] {
            assert!(e.get(k).is_some(), "{k} in {line}");
        }
    }

    // The guarantee on the test floors, averaged over the settings (3 n rows each side), with
    // three standard deviations of tolerance for the finite samples.
    let rows = curves(&a);
    for alpha in [0.1, 0.2] {
        let r = rows
            .iter()
            .find(|r| r.method == "lac" && r.setting == "average" && r.alpha == Some(alpha))
            .expect("lac at alpha");
        let tol =
            3.0 * (alpha * (1.0 - alpha) * (1.0 / (3.0 * n_test) + 1.0 / (3.0 * n_cal))).sqrt();
        assert!(
            r.coverage >= 1.0 - alpha - tol,
            "alpha {alpha}: coverage {}",
            r.coverage
        );
        assert!(
            r.coverage <= 1.0 - alpha + 1.0 / (n_cal + 1.0) + tol,
            "alpha {alpha}: coverage {}",
            r.coverage
        );
    }
    // CP against No Help: at every help rate No Help's success is matched, and beaten once CP
    // may ask a little.
    let no_help = rows
        .iter()
        .find(|r| r.method == "no-help" && r.setting == "average")
        .unwrap();
    assert_eq!(no_help.help, 0.0);
    for h in [0.2, 0.4] {
        let cp = rows
            .iter()
            .filter(|r| r.method == "lac-plus1" && r.setting == "average" && r.help <= h)
            .map(|r| r.success)
            .fold(0.0, f64::max);
        assert!(
            cp > no_help.success,
            "help <= {h}: CP {cp} vs No Help {}",
            no_help.success
        );
    }

    // One thread gives byte-identical results.
    let b = tmp.path().join("b");
    experiment(&b, "1", &[]);
    for f in ["results.json", "curves.csv", "episodes.jsonl"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f} differs between 1 and 2 threads"
        );
    }

    // An interrupted run (records cut short, a half-written last line) resumes to the same
    // results.
    let c = tmp.path().join("c");
    std::fs::create_dir_all(&c).unwrap();
    for f in ["run.json", "floors.jsonl", "episodes.jsonl"] {
        std::fs::copy(b.join(f), c.join(f)).unwrap();
    }
    keep_lines(&c.join("floors.jsonl"), 6, "{\"floor\":{\"scan\":");
    keep_lines(&c.join("episodes.jsonl"), 1, "{\"scan\":\"");
    experiment(&c, "2", &["--resume"]);
    for f in ["results.json", "curves.csv", "episodes.jsonl"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(c.join(f)).unwrap(),
            "{f} differs after resume"
        );
    }

    // Two shards merged give the same results.
    let s0 = tmp.path().join("s0");
    let s1 = tmp.path().join("s1");
    experiment(&s0, "2", &["--shard", "0/2"]);
    experiment(&s1, "2", &["--shard", "1/2"]);
    let m = tmp.path().join("m");
    let out = swpc(&[
        "merge",
        s0.to_str().unwrap(),
        s1.to_str().unwrap(),
        "--out",
        m.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in ["results.json", "curves.csv", "episodes.jsonl"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(m.join(f)).unwrap(),
            "{f} differs after merging shards"
        );
    }
}

#[test]
fn print_config_round_trips_and_bad_flags_fail() {
    let out = swpc(&["experiment", "--print-config"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("alpha_step = 0.01"), "{text}");
    assert!(text.contains("test_floors = 43"), "{text}");
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("c.toml");
    std::fs::write(&path, text.replace("seed = 0\n", "seed = 5\n")).unwrap();
    let out = swpc(&[
        "experiment",
        "--config",
        path.to_str().unwrap(),
        "--print-config",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("seed = 5"));
    // A bad --shard is refused even with --print-config, before anything is printed.
    let out = swpc(&["experiment", "--shard", "2/2", "--print-config"]);
    assert!(!out.status.success(), "--shard 2/2 was accepted");
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("--shard"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stdout.is_empty());
    let out = swpc(&["experiment", "--alpha", "1.5", "--print-config"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--alpha"));
    let out = swpc(&[
        "merge",
        tmp.path().to_str().unwrap(),
        "--out",
        tmp.path().join("o").to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("run.json"));
}

/// The bundled model's files, copied to `dir` with a `[provenance]` of the bundled model's form
/// (a generated dataset, no split) that names `floors` as its training floors; returns the
/// copy's manifest.
fn model_trained_on(dir: &Path, floors: &str) -> PathBuf {
    model_trained_on_with(dir, floors, "training")
}

/// As [`model_trained_on`], with its training texts in the `wording` family.
fn model_trained_on_with(dir: &Path, floors: &str, wording: &str) -> PathBuf {
    use sha2::{Digest, Sha256};
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/roomclip");
    std::fs::create_dir_all(dir).unwrap();
    for f in ["image.onnx", "text.onnx", "tokenizer.json"] {
        std::fs::copy(src.join(f), dir.join(f)).unwrap();
    }
    std::fs::write(dir.join("training_floors.txt"), floors).unwrap();
    let digest: String = Sha256::digest(floors.as_bytes())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    let manifest = std::fs::read_to_string(src.join("model.toml")).unwrap();
    let head = manifest.split("[provenance]").next().unwrap();
    let text = format!(
        "{head}[provenance]\ngenerator_seed = 1\nhouses = 8\n\
         training_floors = \"training_floors.txt\"\n\
         training_floors_sha256 = \"{digest}\"\nwording = \"{wording}\"\n"
    );
    let path = dir.join("model.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// `swpc experiment --quick` on `data` with `model`, writing into `dir/out`.
fn quick_run_in(dir: &Path, data: &Path, model: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_swpc"))
        .args(["experiment", "--quick", "--data"])
        .arg(data)
        .arg("--out")
        .arg(dir.join("out"))
        .arg("--model")
        .arg(model)
        .output()
        .unwrap()
}

#[test]
fn a_model_is_never_calibrated_or_tested_on_its_training_floors() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tmp.path().join("data");
    // Every floor the quick run's houses can have.
    let all: String = (0..8)
        .flat_map(|h| (0..4).map(move |l| format!("synth-s1-h{h:04} {l}\n")))
        .collect();
    let model = model_trained_on(&tmp.path().join("model"), &all);
    let run = |model: &Path| quick_run_in(tmp.path(), &data, model);
    let out = run(&model);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("was trained on") && err.contains("floors it never saw"),
        "{err}"
    );
    assert!(
        !tmp.path().join("out/floors.jsonl").exists(),
        "refused before any work"
    );

    // A changed list is caught by its digest.
    std::fs::write(
        tmp.path().join("model/training_floors.txt"),
        "synth-s1-h0000 0\n",
    )
    .unwrap();
    let out = run(&model);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("SHA-256") && err.contains("training_floors.txt"),
        "{err}"
    );
}

#[test]
fn a_model_is_never_tested_on_the_wording_it_was_trained_on() {
    let tmp = tempfile::tempdir().unwrap();
    // Trained on other floors, but on the wording the experiment's people speak by default.
    let model = model_trained_on_with(
        &tmp.path().join("model"),
        "synth-s9-h0000 0\n",
        "evaluation",
    );
    let out = quick_run_in(tmp.path(), &tmp.path().join("data"), &model);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("trained on descriptions in the evaluation wording"),
        "{err}"
    );
    assert!(!tmp.path().join("out/floors.jsonl").exists());
}
