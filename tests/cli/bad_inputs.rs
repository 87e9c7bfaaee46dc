//! The catalogue of bad inputs: every subcommand fed what a user gets wrong (missing paths,
//! broken files, values out of range, names that do not exist). Each case must end with a
//! non-zero exit that is not a panic (no exit code 101, no "panicked at") and a message that
//! names what was wrong and where. `cargo test --test cli bad_inputs -- --nocapture` prints the
//! table of inputs and the first line of each message.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

const GOLDEN: &str = include_str!("../../scenes/tests/data/golden.house");

/// One generated house, made once for all the cases of this binary.
fn scene() -> &'static Path {
    static SCENE: OnceLock<PathBuf> = OnceLock::new();
    SCENE.get_or_init(|| {
        let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bad-inputs-scene");
        let _ = std::fs::remove_dir_all(&root);
        crate::util::generate_house(&root, 6);
        std::fs::read_dir(&root)
            .unwrap()
            .map(|e| e.unwrap().path())
            .find(|p| p.join("house_segmentations").is_dir())
            .expect("a generated scan")
    })
}

/// A copy of the generated scan with every region mesh replaced by `ply`.
fn scene_with_meshes(dir: &Path, name: &str, ply: &[u8]) -> PathBuf {
    let src = scene();
    let dst = dir.join(name).join(src.file_name().unwrap());
    copy_dir(src, &dst);
    for e in std::fs::read_dir(dst.join("region_segmentations")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "ply") {
            std::fs::write(&p, ply).unwrap();
        }
    }
    dst
}

fn copy_dir(src: &Path, dst: &Path) {
    std::fs::create_dir_all(dst).unwrap();
    for e in std::fs::read_dir(src).unwrap() {
        let e = e.unwrap();
        let to = dst.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &to);
        } else {
            std::fs::copy(e.path(), &to).unwrap();
        }
    }
}

/// A copy of the bundled model whose manifest is changed by `edit`, with `file` replaced by
/// `bytes` when given.
fn model_with(
    dir: &Path,
    name: &str,
    edit: &dyn Fn(&str) -> String,
    file: Option<(&str, &[u8])>,
) -> PathBuf {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/roomclip");
    let dst = dir.join(name);
    copy_dir(&src, &dst);
    let manifest = dst.join("model.toml");
    let text = std::fs::read_to_string(&manifest).unwrap();
    std::fs::write(&manifest, edit(&text)).unwrap();
    if let Some((f, bytes)) = file {
        std::fs::write(dst.join(f), bytes).unwrap();
    }
    manifest
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> String {
    let p = dir.join(name);
    if let Some(parent) = p.parent() {
        std::fs::create_dir_all(parent).unwrap();
    }
    std::fs::write(&p, bytes).unwrap();
    p.to_str().unwrap().to_string()
}

/// An input and the words its message must hold.
struct Case {
    input: &'static str,
    args: Vec<String>,
    expect: Vec<&'static str>,
}

fn case(input: &'static str, args: &[impl AsRef<str>], expect: &[&'static str]) -> Case {
    Case {
        input,
        args: args.iter().map(|s| s.as_ref().to_string()).collect(),
        expect: expect.to_vec(),
    }
}

/// The golden house cut after its first `n` lines.
fn golden_lines(n: usize) -> String {
    GOLDEN.lines().take(n).map(|l| format!("{l}\n")).collect()
}

fn ply_header(vertices: &str) -> String {
    format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {vertices}\nproperty float x\n\
         property float y\nproperty float z\nelement face 1\nproperty list uchar int \
         vertex_indices\nend_header\n"
    )
}

#[test]
fn every_bad_input_gets_a_clear_error_and_no_panic() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    let scan = scene().to_str().unwrap().to_string();

    // .house files.
    let empty_house = write(t, "empty.house", b"");
    let cut_house = write(t, "cut.house", golden_lines(6).as_bytes());
    let latin1 = write(
        t,
        "latin1.house",
        b"ASCII 1.1\nH caf\xe9 - 0 0 0 0 0 0 0 0 0 0\n",
    );
    let more = write(
        t,
        "more.house",
        GOLDEN
            .replacen(
                "H golden1 - 2 2 13 4 3 3 3 4 2 2",
                "H golden1 - 2 2 13 4 3 3 3 5 2 2",
                1,
            )
            .as_bytes(),
    );
    let huge = write(
        t,
        "huge.house",
        GOLDEN
            .replacen(
                "H golden1 - 2 2 13 4 3 3 3 4 2 2",
                "H golden1 - 2 2 99999999999999 4 3 3 3 4 2 2",
                1,
            )
            .as_bytes(),
    );
    let dangling = t.join("dangling.house");
    std::os::unix::fs::symlink(t.join("nowhere"), &dangling).unwrap();
    let dangling = dangling.to_str().unwrap().to_string();

    // Region meshes.
    let mut lying = ply_header("1000000000").into_bytes();
    lying.extend_from_slice(&[0u8; 64]);
    let lying_scan = scene_with_meshes(t, "lying", &lying);
    let mut cut_ply = ply_header("3").into_bytes();
    cut_ply.extend_from_slice(&1.0f32.to_le_bytes());
    cut_ply.extend_from_slice(&2.0f32.to_le_bytes());
    let cut_scan = scene_with_meshes(t, "cut-ply", &cut_ply);
    let (lying_scan, cut_scan) = (
        lying_scan.to_str().unwrap().to_string(),
        cut_scan.to_str().unwrap().to_string(),
    );

    // Score files.
    let good = write(t, "good.jsonl", b"{\"label\": 0, \"probs\": [0.9, 0.1]}\n");
    let nan = write(t, "nan.jsonl", b"{\"label\": 0, \"probs\": [NaN, 1.0]}\n");
    let negative = write(t, "neg.jsonl", b"{\"label\": 0, \"probs\": [1.5, -0.5]}\n");
    let unnormalised = write(t, "sum.jsonl", b"{\"label\": 0, \"probs\": [0.5, 0.2]}\n");
    let label = write(t, "label.jsonl", b"{\"label\": 5, \"probs\": [0.5, 0.5]}\n");
    let ragged = write(
        t,
        "ragged.jsonl",
        b"{\"label\": 0, \"probs\": [1.0]}\n[0.5, 0.5]\n",
    );
    let empty_scores = write(t, "empty.jsonl", b"\n\n");
    let cut_scores = write(
        t,
        "cut.jsonl",
        b"{\"label\": 0, \"probs\": [0.9, 0.1]}\n{\"label\": 1, \"probs\": [0.2,",
    );
    let binary_scores = write(
        t,
        "binary.jsonl",
        b"{\"label\": 0, \"probs\": [1.0]}\n\xff\xfe\n",
    );
    let conformal = |calib: &str, extra: &[&str]| -> Vec<String> {
        let mut a: Vec<String> = [
            "conformal",
            "--calib",
            calib,
            "--test",
            &good,
            "--method",
            "lac",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        if extra.contains(&"--method") {
            a.truncate(5);
        }
        if !extra.contains(&"--alpha") {
            a.extend(["--alpha".to_string(), "0.1".to_string()]);
        }
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };

    // Configurations and run folders.
    let unknown_key = write(t, "unknown.toml", b"seed = 1\n[episodes]\nalphaa = 0.2\n");
    let wrong_type = write(
        t,
        "type.toml",
        b"seed = 1\n[split]\ntest_floors = \"many\"\n",
    );
    let infinite = write(t, "inf.toml", b"[episodes]\nmax_sim_time_s = inf\n");
    let huge_views = write(t, "views.toml", b"[model]\nview_px = 20000\n");
    let no_test = write(t, "no-test.toml", b"[split]\ntest_floors = 0\n");
    let blocker = write(t, "blocker", b"a file, not a folder");
    // A finished quick run, to resume under another seed.
    let quick_data = t.join("quick-data").to_str().unwrap().to_string();
    let other_run = t.join("other-run").to_str().unwrap().to_string();
    let quick = crate::util::swpc(&[
        "experiment",
        "--quick",
        "--data",
        &quick_data,
        "--out",
        &other_run,
    ]);
    assert!(
        quick.status.success(),
        "{}",
        String::from_utf8_lossy(&quick.stderr)
    );
    let not_a_run = t.join("not-a-run");
    std::fs::create_dir_all(&not_a_run).unwrap();
    let not_a_run = not_a_run.to_str().unwrap().to_string();

    // Models.
    let missing_onnx = model_with(
        t,
        "m1",
        &|s| s.replace("onnx = \"image.onnx\"", "onnx = \"gone.onnx\""),
        None,
    );
    let corrupt_onnx = model_with(
        t,
        "m2",
        &|s| s.to_string(),
        Some(("image.onnx", b"not an onnx graph")),
    );
    let bad_tokenizer = model_with(
        t,
        "m3",
        &|s| s.to_string(),
        Some(("tokenizer.json", b"{\"garbage\": true")),
    );
    let wrong_size = model_with(t, "m4", &|s| s.replace("size = 224", "size = 64"), None);
    let bad_manifest = model_with(t, "m5", &|s| s.replace("logit_scale", "logit_scal"), None);
    let undeclared_text = model_with(
        t,
        "m7",
        &|s| s.replace("onnx = \"text.onnx\"", "onnx = \"undeclared.onnx\""),
        Some((
            "undeclared.onnx",
            &crate::tiny_onnx::text_encoder_of_undeclared_size(32, 8),
        )),
    );
    let narrow_text = model_with(
        t,
        "m6",
        &|s| s.replace("onnx = \"text.onnx\"", "onnx = \"narrow.onnx\""),
        Some(("narrow.onnx", &crate::tiny_onnx::text_encoder(32, 8))),
    );
    let score_with = |model: &Path| -> Vec<String> {
        [
            "score",
            "--scene",
            &scan,
            "--text",
            "the kitchen",
            "--model",
            model.to_str().unwrap(),
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    };

    // Recordings.
    let cut_mcap = write(
        t,
        "cut.mcap",
        b"\x89MCAP0\r\n\x01\x10\x00\x00\x00\x00\x00\x00\x00",
    );
    let not_mcap = write(t, "not.mcap", b"hello, world");
    let whole = t.join("whole.mcap");
    crate::replay::record_episode(&whole);
    let whole = std::fs::read(&whole).unwrap();
    let half_mcap = write(t, "half.mcap", &whole[..whole.len() / 2]);

    let cases = vec![
        case(
            "scenes info: a missing path",
            &["scenes", "info", "/nonexistent/x.house"],
            &["/nonexistent/x.house", "no such file"],
        ),
        case(
            "scenes info: a dangling link",
            &["scenes", "info", &dangling],
            &["dangling.house", "no such file"],
        ),
        case(
            "scenes info: a folder without scans",
            &["scenes", "info", t.to_str().unwrap()],
            &["no scan"],
        ),
        case(
            "scenes info: an empty .house",
            &["scenes", "info", &empty_house],
            &["empty.house"],
        ),
        case(
            "scenes info: a .house cut after 6 lines",
            &["scenes", "info", &cut_house],
            &["cut.house"],
        ),
        case(
            "scenes info: a non-UTF-8 .house",
            &["scenes", "info", &latin1],
            &["latin1.house:2", "UTF-8"],
        ),
        case(
            "scenes info: H counts more regions than the file holds",
            &["scenes", "info", &more],
            &["more.house:9", "#regions is 5"],
        ),
        case(
            "scenes info: H claims 10^14 vertices",
            &["scenes", "info", &huge],
            &["huge.house", "99999999999999"],
        ),
        case(
            "render: PLY header claims 10^9 vertices",
            &[
                "render",
                "--scene",
                &lying_scan,
                "--map",
                "--out",
                &format!("{}/m.png", t.display()),
            ],
            &["malformed PLY", ".ply"],
        ),
        case(
            "render: PLY cut mid-payload",
            &[
                "render",
                "--scene",
                &cut_scan,
                "--map",
                "--out",
                &format!("{}/m.png", t.display()),
            ],
            &["malformed PLY", ".ply"],
        ),
        case(
            "render: a region that does not exist",
            &[
                "render",
                "--scene",
                &scan,
                "--region",
                "999",
                "--out",
                &format!("{}/r.png", t.display()),
            ],
            &["--region 999", "no region 999"],
        ),
        case(
            "render: a level that does not exist",
            &[
                "render",
                "--scene",
                &scan,
                "--level",
                "7",
                "--map",
                "--out",
                &format!("{}/r.png", t.display()),
            ],
            &["--level 7", "its levels"],
        ),
        case(
            "render: --out under a file",
            &[
                "render",
                "--scene",
                &scan,
                "--map",
                "--out",
                &format!("{blocker}/m.png"),
            ],
            &["--out", "blocker", "is not a folder"],
        ),
        case(
            "render: --region -1",
            &[
                "render", "--scene", &scan, "--region", "-1", "--out", "x.png",
            ],
            &["--region", "whole number >= 0, got -1"],
        ),
        case(
            "render: --size 0",
            &[
                "render", "--scene", &scan, "--map", "--size", "0", "--out", "x.png",
            ],
            &["--size", "1 to 16384"],
        ),
        case(
            "render: --size -3",
            &[
                "render", "--scene", &scan, "--map", "--size", "-3", "--out", "x.png",
            ],
            &["--size", "1 to 16384"],
        ),
        case(
            "conformal: --alpha -1",
            &conformal(&good, &["--alpha", "-1"]),
            &["--alpha", "must be a number in [0, 1], got -1"],
        ),
        case(
            "conformal: --alpha 1.5",
            &conformal(&good, &["--alpha", "1.5"]),
            &["--alpha", "[0, 1], got 1.5"],
        ),
        case(
            "conformal: --alpha NaN",
            &conformal(&good, &["--alpha", "NaN"]),
            &["--alpha", "[0, 1], got NaN"],
        ),
        case(
            "conformal: --alpha abc",
            &conformal(&good, &["--alpha", "abc"]),
            &["--alpha", "\"abc\" is not a number"],
        ),
        case(
            "conformal: --lambda -1",
            &conformal(&good, &["--method", "raps", "--lambda", "-1"]),
            &["--lambda", ">= 0, got -1"],
        ),
        case(
            "conformal: --k-reg -1",
            &conformal(&good, &["--method", "raps", "--k-reg", "-1"]),
            &["--k-reg", "whole number >= 0, got -1"],
        ),
        case(
            "conformal: a missing score file",
            &conformal("/nonexistent/c.jsonl", &[]),
            &["--calib /nonexistent/c.jsonl", "No such file"],
        ),
        case(
            "conformal: NaN probability",
            &conformal(&nan, &[]),
            &["nan.jsonl:1", "NaN or Infinity is not a JSON number"],
        ),
        case(
            "conformal: negative probability",
            &conformal(&negative, &[]),
            &["neg.jsonl:1", "probs[1] = -0.5"],
        ),
        case(
            "conformal: unnormalised probabilities",
            &conformal(&unnormalised, &[]),
            &["sum.jsonl:1", "sum to 0.7"],
        ),
        case(
            "conformal: label out of range",
            &conformal(&label, &[]),
            &["label.jsonl:1", "label 5 is out of range for 2 rooms"],
        ),
        case(
            "conformal: a ragged line (an array, not an object)",
            &conformal(&ragged, &[]),
            &[
                "ragged.jsonl:2",
                "expected an object {\"label\": <room>, \"probs\": [...]}",
            ],
        ),
        case(
            "conformal: a score file cut mid-line",
            &conformal(&cut_scores, &[]),
            &["cut.jsonl:2", "bad JSON", "EOF while parsing"],
        ),
        case(
            "conformal: a folder as --test",
            &[
                "conformal",
                "--calib",
                &good,
                "--test",
                t.to_str().unwrap(),
                "--alpha",
                "0.1",
                "--method",
                "lac",
            ],
            &["--test", "Is a directory"],
        ),
        case(
            "conformal: an empty score file",
            &conformal(&empty_scores, &[]),
            &["empty.jsonl", "no calibration pairs"],
        ),
        case(
            "conformal: a non-UTF-8 score file",
            &conformal(&binary_scores, &[]),
            &["binary.jsonl", "not UTF-8"],
        ),
        case(
            "conformal: an unknown --method",
            &conformal(&good, &["--method", "lacc"]),
            &["--method", "lacc"],
        ),
        case(
            "episode: --alpha -1",
            &[
                "episode", "--scene", &scan, "--target", "0", "--alpha", "-1",
            ],
            &["--alpha", "must be a number in [0, 1], got -1"],
        ),
        case(
            "episode: --target -1",
            &["episode", "--scene", &scan, "--target", "-1"],
            &["--target", "whole number >= 0, got -1"],
        ),
        case(
            "episode: --level -1",
            &[
                "episode", "--scene", &scan, "--level", "-1", "--target", "0",
            ],
            &["--level", "whole number >= 0, got -1"],
        ),
        case(
            "episode: --max-sim-time-s 0",
            &[
                "episode",
                "--scene",
                &scan,
                "--target",
                "0",
                "--max-sim-time-s",
                "0",
            ],
            &["--max-sim-time-s", "> 0, got 0"],
        ),
        case(
            "episode: --max-sim-time-s -5",
            &[
                "episode",
                "--scene",
                &scan,
                "--target",
                "0",
                "--max-sim-time-s",
                "-5",
            ],
            &["--max-sim-time-s", "> 0, got -5"],
        ),
        case(
            "episode: --setting vague",
            &[
                "episode",
                "--scene",
                &scan,
                "--target",
                "0",
                "--setting",
                "vague",
            ],
            &["--setting", "vague", "ambiguous"],
        ),
        case(
            "episode: --method foo",
            &[
                "episode", "--scene", &scan, "--target", "0", "--method", "foo",
            ],
            &["--method", "foo", "lac-plus1"],
        ),
        case(
            "episode: a level that does not exist",
            &["episode", "--scene", &scan, "--level", "7", "--target", "0"],
            &["--level 7", "its levels"],
        ),
        case(
            "episode: a region that does not exist",
            &["episode", "--scene", &scan, "--target", "999"],
            &["--target 999", "its regions"],
        ),
        case(
            "episode: a missing calibration",
            &[
                "episode",
                "--scene",
                &scan,
                "--target",
                "0",
                "--calibration",
                "/nonexistent/calibration.json",
            ],
            &["/nonexistent/calibration.json", "swpc experiment"],
        ),
        case(
            "episode: a missing --model",
            &[
                "episode",
                "--scene",
                &scan,
                "--target",
                "0",
                "--model",
                "/nonexistent/model.toml",
            ],
            &["--model /nonexistent/model.toml", "no such file"],
        ),
        case(
            "episode: --mcap under a file",
            &[
                "episode",
                "--scene",
                &scan,
                "--target",
                "0",
                "--no-drive",
                "--mcap",
                &format!("{blocker}/e.mcap"),
            ],
            &["mcap", "blocker/e.mcap", "blocker is not a folder"],
        ),
        case(
            "episode: a missing scene",
            &["episode", "--scene", "/nonexistent/scan", "--target", "0"],
            &["--scene /nonexistent/scan", "no such file"],
        ),
        case(
            "score: a level that does not exist",
            &[
                "score", "--scene", &scan, "--level", "3", "--text", "kitchen",
            ],
            &["--level 3", "its levels"],
        ),
        case(
            "score: a folder without scans",
            &["score", "--scene", t.to_str().unwrap(), "--text", "kitchen"],
            &["no scan"],
        ),
        case(
            "score: model.toml points at a missing .onnx",
            &score_with(&missing_onnx),
            &["model.toml", "gone.onnx"],
        ),
        case(
            "score: a corrupt .onnx",
            &score_with(&corrupt_onnx),
            &["image.onnx"],
        ),
        case(
            "score: a garbage tokenizer.json",
            &score_with(&bad_tokenizer),
            &["tokenizer.json"],
        ),
        case(
            "score: an image size the encoder does not take",
            &score_with(&wrong_size),
            &["image.onnx", "takes 224 x 224 images", "image.size is 64"],
        ),
        case(
            "score: text embeddings of another size than the image embeddings",
            &score_with(&narrow_text),
            &[
                "narrow.onnx",
                "its embeddings have 8 values",
                "image.onnx",
                "not one model's",
            ],
        ),
        case(
            "score: text embeddings of another size, not declared in the graph",
            &score_with(&undeclared_text),
            &[
                "undeclared.onnx",
                "its embeddings have 8 values",
                "have 128",
            ],
        ),
        case(
            "score: a manifest with an unknown key",
            &score_with(&bad_manifest),
            &["model.toml", "logit_scal"],
        ),
        case(
            "experiment: --shard 0/0",
            &[
                "experiment",
                "--shard",
                "0/0",
                "--out",
                &format!("{}/s", t.display()),
            ],
            &["--shard \"0/0\"", "0 <= K < N"],
        ),
        case(
            "experiment: --shard 3/2",
            &[
                "experiment",
                "--shard",
                "3/2",
                "--out",
                &format!("{}/s", t.display()),
            ],
            &["--shard \"3/2\"", "0 <= K < N"],
        ),
        case(
            "experiment: --shard abc",
            &[
                "experiment",
                "--shard",
                "abc",
                "--out",
                &format!("{}/s", t.display()),
            ],
            &["--shard \"abc\"", "K/N"],
        ),
        case(
            "experiment: --shard -1/2",
            &["experiment", "--shard", "-1/2", "--print-config"],
            &["--shard \"-1/2\"", "0 <= K < N"],
        ),
        case(
            "experiment: --episodes-per-floor -1",
            &["experiment", "--episodes-per-floor", "-1", "--print-config"],
            &["--episodes-per-floor", "whole number >= 0, got -1"],
        ),
        case(
            "scenes generate: --houses -1",
            &["scenes", "generate", "--houses", "-1", "--out", "x"],
            &["--houses", "whole number >= 0, got -1"],
        ),
        case(
            "dataset floors: --test-floors 2.5",
            &[
                "dataset",
                "floors",
                "--scenes",
                t.to_str().unwrap(),
                "--split",
                "test",
                "--test-floors",
                "2.5",
            ],
            &["--test-floors", "whole number >= 0, got 2.5"],
        ),
        case(
            "experiment: a config with an unknown key",
            &["experiment", "--config", &unknown_key, "--print-config"],
            &["unknown.toml", "alphaa"],
        ),
        case(
            "experiment: a config with a wrong type",
            &["experiment", "--config", &wrong_type, "--print-config"],
            &["type.toml", "line 3", "test_floors"],
        ),
        case(
            "experiment: a config with an infinite time limit",
            &["experiment", "--config", &infinite, "--print-config"],
            &[
                "--config",
                "inf.toml",
                "episodes.max_sim_time_s",
                "finite number of seconds > 0, got inf",
            ],
        ),
        case(
            "experiment: a config with 20000-pixel views",
            &["experiment", "--config", &huge_views, "--print-config"],
            &[
                "views.toml",
                "model.view_px",
                "16 to 16384 pixels, got 20000",
            ],
        ),
        case(
            "experiment: a config with no test floors",
            &["experiment", "--config", &no_test, "--print-config"],
            &["no-test.toml", "split.test_floors", "at least 1, got 0"],
        ),
        case(
            "experiment: --data under a file",
            &[
                "experiment",
                "--quick",
                "--data",
                &format!("{blocker}/data"),
                "--out",
                &format!("{}/d", t.display()),
            ],
            &["--data", "blocker is a file, not a folder"],
        ),
        case(
            "experiment: a missing config",
            &["experiment", "--config", "/nonexistent/c.toml"],
            &["--config /nonexistent/c.toml", "No such file"],
        ),
        case(
            "experiment: --alpha -1",
            &["experiment", "--alpha", "-1", "--print-config"],
            &["--alpha", "[0, 1], got -1"],
        ),
        case(
            "experiment: --out whose parent is a file",
            &["experiment", "--quick", "--out", &format!("{blocker}/run")],
            &["--out", "blocker is a file, not a folder"],
        ),
        case(
            "experiment: --resume on a folder of another configuration",
            &[
                "experiment",
                "--quick",
                "--seed",
                "9",
                "--resume",
                "--data",
                &quick_data,
                "--out",
                &other_run,
            ],
            &[
                "other-run holds shard 0/1 of configuration",
                "resume with the same configuration and shard",
            ],
        ),
        case(
            "replay: an MCAP cut short",
            &["replay", &cut_mcap],
            &["cut.mcap", "incomplete"],
        ),
        case(
            "replay: a recorded episode cut in half",
            &["replay", &half_mcap],
            &[
                "half.mcap",
                "it is incomplete",
                "as a recording cut short by a killed process",
            ],
        ),
        case(
            "replay: not an MCAP file",
            &["replay", &not_mcap],
            &["not.mcap", "does not start with MCAP's magic bytes"],
        ),
        case(
            "replay: a folder",
            &["replay", t.to_str().unwrap()],
            &["cannot read", "Is a directory"],
        ),
        case(
            "replay: a missing file",
            &["replay", "/nonexistent/e.mcap"],
            &["/nonexistent/e.mcap", "No such file"],
        ),
        case(
            "dataset export: a missing scenes folder",
            &[
                "dataset",
                "export",
                "--scenes",
                "/nonexistent/scenes",
                "--split",
                "test",
                "--out",
                &format!("{}/e", t.display()),
            ],
            &["--scenes /nonexistent/scenes", "no such folder"],
        ),
        case(
            "dataset export: --out under a file",
            &[
                "dataset",
                "export",
                "--scenes",
                t.to_str().unwrap(),
                "--split",
                "test",
                "--out",
                &format!("{blocker}/e"),
            ],
            &["--out", "blocker is a file, not a folder"],
        ),
        case(
            "dataset eval: an unknown --split",
            &[
                "dataset",
                "eval",
                "--scenes",
                t.to_str().unwrap(),
                "--split",
                "dev",
            ],
            &["--split", "dev", "calibration"],
        ),
        case(
            "merge: a missing run folder",
            &[
                "merge",
                "/nonexistent/shard-0",
                "--out",
                &format!("{}/m", t.display()),
            ],
            &["/nonexistent/shard-0", "no such run folder"],
        ),
        case(
            "merge: --out under a file",
            &["merge", &other_run, "--out", &format!("{blocker}/m")],
            &["--out", "blocker is a file, not a folder"],
        ),
        case(
            "merge: a folder that is not a run",
            &["merge", &not_a_run, "--out", &format!("{}/m", t.display())],
            &["not-a-run: not a run folder", "no run.json"],
        ),
        case(
            "scenes generate: --houses 0",
            &["scenes", "generate", "--houses", "0", "--out", "x"],
            &["--houses 0", "nothing to generate"],
        ),
        case(
            "scenes generate: --out is a file",
            &["scenes", "generate", "--out", &blocker, "--houses", "1"],
            &["--out", "blocker is a file, not a folder"],
        ),
    ];

    let mut failures = Vec::new();
    println!("| input | message |\n| --- | --- |");
    for c in &cases {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_swpc"))
            .args(&c.args)
            .output()
            .expect("the swpc binary runs");
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        // The message and its causes, before clap's usage lines.
        let message = stderr
            .lines()
            .take_while(|l| !l.starts_with("Usage:"))
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect::<Vec<_>>()
            .join(" / ")
            .replace('|', "\\|");
        println!("| {} | {} |", c.input, message);
        let code = out.status.code();
        let mut wrong = Vec::new();
        if out.status.success() {
            wrong.push("it succeeded".to_string());
        }
        if code == Some(101) || stderr.contains("panicked at") {
            wrong.push("it panicked".to_string());
        }
        for e in &c.expect {
            if !stderr.contains(e) {
                wrong.push(format!("the message lacks {e:?}"));
            }
        }
        if !wrong.is_empty() {
            failures.push(format!(
                "{}: {} (exit {code:?})\n  swpc {}\n{stderr}",
                c.input,
                wrong.join(", "),
                c.args.join(" ")
            ));
        }
    }
    assert!(cases.len() >= 30);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_crlf_house_reads_as_its_lf_original() {
    let tmp = tempfile::tempdir().unwrap();
    let lf = write(tmp.path(), "lf.house", GOLDEN.as_bytes());
    let crlf = write(
        tmp.path(),
        "crlf.house",
        GOLDEN.replace('\n', "\r\n").as_bytes(),
    );
    let a = crate::util::swpc(&["scenes", "info", &lf, "--json"]);
    let b = crate::util::swpc(&["scenes", "info", &crlf, "--json"]);
    assert!(a.status.success());
    assert!(b.status.success(), "{}", String::from_utf8_lossy(&b.stderr));
    assert_eq!(a.stdout, b.stdout);
}

/// The tiny text encoder of the embedding-size cases is a working graph: with the image
/// encoder's embedding size it scores, so those cases fail for the size alone.
#[test]
fn a_tiny_text_encoder_of_the_right_size_scores() {
    let tmp = tempfile::tempdir().unwrap();
    for (name, graph) in [
        ("declared", crate::tiny_onnx::text_encoder(32, 128)),
        (
            "undeclared",
            crate::tiny_onnx::text_encoder_of_undeclared_size(32, 128),
        ),
    ] {
        let file = format!("{name}.onnx");
        let manifest = model_with(
            tmp.path(),
            name,
            &|s| s.replace("onnx = \"text.onnx\"", &format!("onnx = \"{file}\"")),
            Some((&file, &graph)),
        );
        let out = crate::util::swpc(&[
            "score",
            "--scene",
            scene().to_str().unwrap(),
            "--text",
            "the kitchen",
            "--model",
            manifest.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}
