//! The catalogue of bad inputs: every subcommand fed what a user gets wrong (missing paths,
//! broken files, values out of range, names that do not exist) and what a careless command, a
//! hostile file or a dead server does (work that would be lost, sizes that would abort, inputs
//! that would hang). Each case must end within [`CASE_LIMIT`] with a non-zero exit that is not
//! a panic (no exit code 101, no "panicked at") nor an abort (no SIGABRT, no exit code 134), and
//! a message that names what was wrong and where. `cargo test --test cli bad_inputs --
//! --nocapture` prints the table of inputs, the class of each and its message, then the count
//! of cases by class, which `docs/robustness.md` states (checked here).

use std::ffi::{OsStr, OsString};
use std::os::unix::ffi::OsStrExt;
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// The longest a case may take: past it, it is killed and counted a hang.
const CASE_LIMIT: Duration = Duration::from_secs(10);

/// The classes of the catalogue, in the order `docs/robustness.md` lists them.
const CLASSES: [&str; 5] = [
    "bad input",
    "work lost",
    "panic or abort",
    "hang",
    "what a person sees",
];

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

/// An input, its class and the words its message must hold.
struct Case {
    class: &'static str,
    input: &'static str,
    args: Vec<OsString>,
    expect: Vec<&'static str>,
}

fn case(input: &'static str, args: &[impl AsRef<OsStr>], expect: &[&'static str]) -> Case {
    case_of("bad input", input, args, expect)
}

fn case_of(
    class: &'static str,
    input: &'static str,
    args: &[impl AsRef<OsStr>],
    expect: &[&'static str],
) -> Case {
    assert!(CLASSES.contains(&class), "{class}");
    Case {
        class,
        input,
        args: args.iter().map(|s| s.as_ref().to_os_string()).collect(),
        expect: expect.to_vec(),
    }
}

/// Makes a FIFO (named pipe) at `path`, as a hostile or careless user can put one in any slot.
fn fifo(path: &Path) -> String {
    let _ = std::fs::remove_file(path);
    let status = std::process::Command::new("mkfifo")
        .arg(path)
        .status()
        .expect("mkfifo runs");
    assert!(status.success(), "mkfifo {}", path.display());
    path.to_str().unwrap().to_string()
}

/// How a case ended: its exit status, its stderr, and whether it ran out of time (and was
/// killed).
struct Ended {
    status: std::process::ExitStatus,
    stderr: String,
    took: Duration,
    hung: bool,
}

/// Runs `swpc` with `args` (stdin empty, output to files), killing it at [`CASE_LIMIT`].
fn run_case(args: &[OsString], dir: &Path) -> Ended {
    let (out, err) = (dir.join("stdout"), dir.join("stderr"));
    let started = Instant::now();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_swpc"))
        .args(args)
        .stdin(std::process::Stdio::null())
        .stdout(std::fs::File::create(&out).unwrap())
        .stderr(std::fs::File::create(&err).unwrap())
        .spawn()
        .expect("the swpc binary runs");
    let mut hung = false;
    let status = loop {
        if let Some(status) = child.try_wait().expect("the child's status") {
            break status;
        }
        if started.elapsed() > CASE_LIMIT {
            hung = true;
            let _ = child.kill();
            break child.wait().expect("the killed child is reaped");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Ended {
        status,
        stderr: String::from_utf8_lossy(&std::fs::read(&err).unwrap()).into_owned(),
        took: started.elapsed(),
        hung,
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

    // What the hostile and careless cases need. The dataset of the quick run is held for
    // reading, as a running run holds it, for the whole catalogue.
    let busy = std::fs::File::open(Path::new(&quick_data).join(".swpc-data.lock"))
        .expect("the quick run's data lock file");
    busy.lock_shared().unwrap();
    let other_run_dir = PathBuf::from(&other_run);
    let run_copy = |name: &OsStr| -> PathBuf {
        let d = t.join(name);
        copy_dir(&other_run_dir, &d);
        d
    };
    let path_of = |p: &Path| p.to_str().unwrap().to_string();
    // Work that would be lost.
    let fresh = |name: &str| path_of(&t.join(name));
    let data_with_extra = t.join("extra-data");
    copy_dir(Path::new(&quick_data), &data_with_extra);
    copy_dir(scene(), &data_with_extra.join(scene().file_name().unwrap()));
    let foreign_data = t.join("foreign-data");
    write(&foreign_data, "notes.txt", b"my own files");
    let three_houses = write(t, "three-houses.toml", b"[data]\nhouses = 3\n");
    let with_rewrite = |run: &Path, f: &dyn Fn(&mut serde_json::Value)| {
        let path = run.join("run.json");
        let mut v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        f(&mut v);
        std::fs::write(&path, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    };
    let shard_a = run_copy(OsStr::new("shard-a"));
    let shard_b = run_copy(OsStr::new("shard-b"));
    with_rewrite(&shard_a, &|v| {
        v["shard"] = serde_json::json!({"index": 0, "count": 2})
    });
    with_rewrite(&shard_b, &|v| {
        v["shard"] = serde_json::json!({"index": 1, "count": 2})
    });
    let another_run = run_copy(OsStr::new("another-run"));
    let blocked = t.join("merge-blocked");
    std::fs::create_dir_all(blocked.join("fig3a_success_vs_set_size.png")).unwrap();
    let short_row = run_copy(OsStr::new("short-row"));
    {
        let path = short_row.join("floors.jsonl");
        let text = std::fs::read_to_string(&path).unwrap();
        let mut lines: Vec<serde_json::Value> = text
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        let test = lines
            .iter_mut()
            .find(|r| r["part"] == "test" && r["error"].is_null())
            .expect("a scored test floor");
        test["rows"][0]["probs"].as_array_mut().unwrap().pop();
        let text: String = lines.iter().map(|l| format!("{l}\n")).collect();
        std::fs::write(&path, text).unwrap();
    }
    let a_recording = write(t, "rec/e.mcap", b"");
    let _ = std::fs::remove_file(&a_recording);
    // Sizes that would abort.
    let mut shifted: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("models/roomclip/tokenizer.json"),
        )
        .unwrap(),
    )
    .unwrap();
    for (_, id) in shifted["model"]["vocab"].as_object_mut().unwrap() {
        let n = id.as_u64().unwrap();
        if n >= 3 {
            *id = serde_json::json!(n + 100_000);
        }
    }
    let far_tokens = model_with(
        t,
        "m8",
        &|s| s.to_string(),
        Some(("tokenizer.json", shifted.to_string().as_bytes())),
    );
    let long_context = model_with(
        t,
        "m9",
        &|s| s.replace("context_length = 32", "context_length = 1000000000000"),
        None,
    );
    let huge_resize = model_with(
        t,
        "m10",
        &|s| s.replace("resize = 224", "resize = 4000000000"),
        None,
    );
    let probability = write(t, "prob.toml", b"[user.describe]\nsize_prob = 1.5\n");
    let forever_timeout = write(t, "timeout.toml", b"[baselines]\nllm_timeout_s = 1e300\n");
    let many_houses = write(t, "houses.toml", b"[data]\nhouses = 1000000000000\n");
    let many_resplits = write(
        t,
        "resplits.toml",
        b"[conformal]\nresplits = 1000000000000\n",
    );
    let many_questions = write(
        t,
        "questions.toml",
        b"[dialogue]\nmax_questions = 1000000000000\n",
    );
    let fine_grid = write(t, "grid.toml", b"[conformal]\nalpha_step = 1e-12\n");
    let mut empty_faces =
        b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n\
property float y\nproperty float z\nelement face 100000\nproperty list uchar int vertex_indices\n\
end_header\n"
            .to_vec();
    empty_faces.extend_from_slice(&[0u8; 36 + 100_000]);
    let empty_faces_scan = path_of(&scene_with_meshes(t, "empty-faces", &empty_faces));
    let mut non_utf8 = t.join("run-").into_os_string();
    non_utf8.push(OsStr::from_bytes(b"\xff"));
    copy_dir(&other_run_dir, Path::new(&non_utf8));
    // Inputs that would hang.
    let fifo_config = fifo(&t.join("fifo.toml"));
    let fifo_manifest = fifo(&t.join("fifo-model.toml"));
    let fifo_scores = fifo(&t.join("fifo.jsonl"));
    let fifo_calibration = fifo(&t.join("fifo-calibration.json"));
    let fifo_mcap = fifo(&t.join("fifo.mcap"));
    let fifo_house = fifo(&t.join("fifo.house"));
    let fifo_out = fifo(&t.join("fifo-out.png"));
    let fifo_onnx = model_with(t, "m11", &|s| s.to_string(), None);
    fifo(&fifo_onnx.with_file_name("text.onnx"));
    let fifo_tokenizer = model_with(t, "m12", &|s| s.to_string(), None);
    fifo(&fifo_tokenizer.with_file_name("tokenizer.json"));
    let fifo_journal = run_copy(OsStr::new("fifo-journal"));
    fifo(&fifo_journal.join("floors.jsonl"));
    let fifo_lock = run_copy(OsStr::new("fifo-lock"));
    fifo(&fifo_lock.join(".swpc.lock"));
    let fifo_meshes = scene_with_meshes(t, "fifo-meshes", b"");
    for e in std::fs::read_dir(fifo_meshes.join("region_segmentations")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "ply") {
            fifo(&p);
        }
    }
    let fifo_meshes = path_of(&fifo_meshes);
    let mut lying_chunk = whole.clone();
    {
        // The first chunk record's `uncompressed_size` (8 bytes after its two times).
        let mut at = 8;
        loop {
            let len = u64::from_le_bytes(whole[at + 1..at + 9].try_into().unwrap()) as usize;
            if whole[at] == 0x06 {
                let field = at + 9 + 16;
                let size = u64::from_le_bytes(whole[field..field + 8].try_into().unwrap());
                lying_chunk[field..field + 8].copy_from_slice(&(size * 2).to_le_bytes());
                break;
            }
            at += 9 + len;
        }
    }
    let lying_chunk = write(t, "lying-chunk.mcap", &lying_chunk);
    let mut overdrawn =
        b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n\
property float y\nproperty float z\nelement face 20000\nproperty list uchar int vertex_indices\n\
end_header\n"
            .to_vec();
    for v in [
        [-100.0f32, -100.0, 0.0],
        [100.0, -100.0, 0.0],
        [0.0, 100.0, 0.0],
    ] {
        for c in v {
            overdrawn.extend_from_slice(&c.to_le_bytes());
        }
    }
    // Each face: its vertex count, then its three vertex indices.
    let face: Vec<u8> = std::iter::once(3u8)
        .chain((0..3i32).flat_map(i32::to_le_bytes))
        .collect();
    for _ in 0..20_000 {
        overdrawn.extend_from_slice(&face);
    }
    let overdrawn_scan = path_of(&scene_with_meshes(t, "overdrawn", &overdrawn));
    let tiny_step = write(t, "dt.toml", b"[physics]\ndt_s = 1e-9\n");
    let many_iterations = write(
        t,
        "iterations.toml",
        b"[physics]\nsolver_iterations = 1000000000\n",
    );
    let long_drive = write(t, "drive.toml", b"[episodes]\nmax_sim_time_s = 1e9\n");
    let dead_port = std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .unwrap()
        .port();
    let dead_server = write(
        t,
        "dead-server.toml",
        format!("[baselines]\nllm_base_url = \"http://127.0.0.1:{dead_port}\"\n").as_bytes(),
    );
    // What a person sees.
    let loop_a = t.join("loop-a");
    std::os::unix::fs::symlink(t.join("loop-b"), &loop_a).unwrap();
    std::os::unix::fs::symlink(&loop_a, t.join("loop-b")).unwrap();
    let loop_a = path_of(&loop_a);

    let cases = vec![
        case(
            "scenes info: a missing path",
            &["scenes", "info", "/nonexistent/x.house"],
            &["/nonexistent/x.house", "no such file"],
        ),
        case(
            "scenes info: a dangling link",
            &["scenes", "info", &dangling],
            &[
                "dangling.house",
                "a symbolic link to a file or folder that does not exist",
            ],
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
            &["--calib /nonexistent/c.jsonl", "no such file or folder"],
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
                "16 to 2048 pixels, got 20000",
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
                "what differs: seed: 9 here, 0 there",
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
            &["cannot read", "the path is a folder"],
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
        // Work that would be lost.
        case_of(
            "work lost",
            "experiment: a rerun over a finished run, without --resume",
            &[
                "experiment",
                "--quick",
                "--data",
                &quick_data,
                "--out",
                &other_run,
            ],
            &[
                "other-run holds a run (shard 0/1",
                "--resume",
                "--overwrite",
            ],
        ),
        case_of(
            "work lost",
            "experiment: --out equal to --data",
            &[
                "experiment",
                "--quick",
                "--data",
                &fresh("same"),
                "--out",
                &fresh("same"),
            ],
            &[
                "--out",
                "are the same folder",
                "choose another --out or --data",
            ],
        ),
        case_of(
            "work lost",
            "experiment: --out inside --data",
            &[
                "experiment",
                "--quick",
                "--data",
                &quick_data,
                "--out",
                &format!("{quick_data}/run"),
            ],
            &["the run folder is inside the data folder"],
        ),
        case_of(
            "work lost",
            "experiment: another [data] on a data folder a run reads",
            &[
                "experiment",
                "--quick",
                "--config",
                &three_houses,
                "--data",
                &quick_data,
                "--out",
                &fresh("busy-run"),
            ],
            &[
                "quick-data is in use by another swpc run",
                "it holds 8 houses of seed 1, and generating 3 houses of seed 1",
            ],
        ),
        case_of(
            "work lost",
            "experiment: a data folder of files swpc did not generate",
            &[
                "experiment",
                "--quick",
                "--data",
                &path_of(&foreign_data),
                "--out",
                &fresh("foreign-run"),
            ],
            &[
                "foreign-data holds files that swpc did not generate",
                "--no-generate",
            ],
        ),
        case_of(
            "work lost",
            "episode: --rrd and --mcap the same file",
            &[
                "episode",
                "--scene",
                &scan,
                "--target",
                "0",
                "--no-drive",
                "--rrd",
                &a_recording,
                "--mcap",
                &a_recording,
            ],
            &["e.mcap", "one file cannot hold both"],
        ),
        case_of(
            "work lost",
            "episode: --mcap /dev/null",
            &[
                "episode",
                "--scene",
                &scan,
                "--target",
                "0",
                "--no-drive",
                "--mcap",
                "/dev/null",
            ],
            &["/dev/null", "a character device, not a regular file"],
        ),
        case_of(
            "work lost",
            "render: --out a FIFO",
            &["render", "--scene", &scan, "--map", "--out", &fifo_out],
            &["fifo-out.png", "a FIFO (named pipe), not a regular file"],
        ),
        case_of(
            "work lost",
            "merge: --out one of the shards",
            &[
                "merge",
                &path_of(&shard_a),
                &path_of(&shard_b),
                "--out",
                &path_of(&shard_a),
            ],
            &[
                "shard-a is one of the shards being merged",
                "a folder of its own",
            ],
        ),
        case_of(
            "work lost",
            "merge: --out the folder of another run",
            &["merge", &other_run, "--out", &path_of(&another_run)],
            &[
                "another-run holds a run of swpc experiment",
                "choose another --out",
            ],
        ),
        case_of(
            "work lost",
            "merge: a figure that cannot be written",
            &["merge", &other_run, "--out", &path_of(&blocked)],
            &["could not be written", "fig3a_success_vs_set_size.png"],
        ),
        case_of(
            "work lost",
            "experiment --resume: a journal row with fewer probabilities than rooms",
            &[
                "experiment",
                "--quick",
                "--resume",
                "--data",
                &quick_data,
                "--out",
                &path_of(&short_row),
            ],
            &["floors.jsonl: line", "probabilities for the floor's"],
        ),
        case_of(
            "work lost",
            "merge: a journal row with fewer probabilities than rooms",
            &[
                "merge",
                &path_of(&short_row),
                "--out",
                &fresh("short-merged"),
            ],
            &["floors.jsonl: line", "probabilities for the floor's"],
        ),
        // Sizes and values that would panic or abort.
        case_of(
            "panic or abort",
            "score: a tokenizer whose ids go past the text encoder's table",
            &score_with(&far_tokens),
            &["tokenizer.json", "embeds ids 0 to", "not one model's"],
        ),
        case_of(
            "panic or abort",
            "score: a manifest's context length of 10^12 tokens",
            &score_with(&long_context),
            &["model.toml", "text.context_length must be 1 to 4096"],
        ),
        case_of(
            "panic or abort",
            "score: a manifest's resize of 4 billion pixels",
            &score_with(&huge_resize),
            &["model.toml", "image.resize must be at most"],
        ),
        case_of(
            "panic or abort",
            "experiment: a probability of 1.5",
            &["experiment", "--config", &probability, "--print-config"],
            &["prob.toml", "user.describe.size_prob", "[0, 1], got 1.5"],
        ),
        case_of(
            "panic or abort",
            "experiment: a chat timeout of 10^300 s",
            &["experiment", "--config", &forever_timeout, "--print-config"],
            &["baselines.llm_timeout_s", "at most 3600 s"],
        ),
        case_of(
            "panic or abort",
            "experiment: 10^12 houses",
            &["experiment", "--config", &many_houses, "--print-config"],
            &["data.houses", "at most 10000"],
        ),
        case_of(
            "panic or abort",
            "experiment: 10^12 re-splits",
            &["experiment", "--config", &many_resplits, "--print-config"],
            &["conformal.resplits", "at most 10000"],
        ),
        case_of(
            "panic or abort",
            "experiment: 10^12 questions",
            &["experiment", "--config", &many_questions, "--print-config"],
            &["dialogue.max_questions", "at most 100"],
        ),
        case_of(
            "panic or abort",
            "experiment: an alpha grid of 10^12 points",
            &["experiment", "--config", &fine_grid, "--print-config"],
            &["conformal.alpha_step", "at least 0.001"],
        ),
        case_of(
            "panic or abort",
            "scenes generate: --houses 10^12",
            &[
                "scenes",
                "generate",
                "--houses",
                "1000000000000",
                "--out",
                &fresh("many"),
            ],
            &["--houses 1000000000000", "at most 10000"],
        ),
        case_of(
            "panic or abort",
            "render: a PLY of 100,000 empty faces",
            &[
                "render",
                "--scene",
                &empty_faces_scan,
                "--map",
                "--out",
                &fresh("e.png"),
            ],
            &["malformed PLY", "more data than the file holds"],
        ),
        case_of(
            "panic or abort",
            "experiment: a non-UTF-8 --out",
            &[
                OsStr::new("experiment"),
                OsStr::new("--quick"),
                OsStr::new("--seed"),
                OsStr::new("9"),
                OsStr::new("--resume"),
                OsStr::new("--data"),
                OsStr::new(&quick_data),
                OsStr::new("--out"),
                &non_utf8,
            ],
            &["holds shard 0/1 of configuration", "seed: 9 here, 0 there"],
        ),
        case_of(
            "panic or abort",
            "merge: a non-UTF-8 --out",
            &[
                OsStr::new("merge"),
                OsStr::new(&other_run),
                OsStr::new("--out"),
                &non_utf8,
            ],
            &["holds a run of swpc experiment"],
        ),
        // Inputs that would hang.
        case_of(
            "hang",
            "experiment: --config a FIFO",
            &["experiment", "--config", &fifo_config, "--print-config"],
            &["fifo.toml", "a FIFO (named pipe), not a regular file"],
        ),
        case_of(
            "hang",
            "score: --model a FIFO",
            &[
                "score",
                "--scene",
                &scan,
                "--text",
                "the kitchen",
                "--model",
                &fifo_manifest,
            ],
            &["fifo-model.toml", "a FIFO (named pipe)"],
        ),
        case_of(
            "hang",
            "score: the text encoder a FIFO",
            &score_with(&fifo_onnx),
            &["text.onnx", "a FIFO (named pipe)"],
        ),
        case_of(
            "hang",
            "score: the tokenizer a FIFO",
            &score_with(&fifo_tokenizer),
            &["tokenizer.json", "a FIFO (named pipe)"],
        ),
        case_of(
            "hang",
            "episode: --calibration a FIFO",
            &[
                "episode",
                "--scene",
                &scan,
                "--target",
                "0",
                "--no-drive",
                "--calibration",
                &fifo_calibration,
            ],
            &["fifo-calibration.json", "a FIFO (named pipe)"],
        ),
        case_of(
            "hang",
            "conformal: --calib a FIFO",
            &conformal(&fifo_scores, &[]),
            &["--calib", "fifo.jsonl", "a FIFO (named pipe)"],
        ),
        case_of(
            "hang",
            "experiment --resume: floors.jsonl a FIFO",
            &[
                "experiment",
                "--quick",
                "--resume",
                "--data",
                &quick_data,
                "--out",
                &path_of(&fifo_journal),
            ],
            &["floors.jsonl", "a FIFO (named pipe)"],
        ),
        case_of(
            "hang",
            "experiment: the run folder's lock a FIFO",
            &[
                "experiment",
                "--quick",
                "--resume",
                "--data",
                &quick_data,
                "--out",
                &path_of(&fifo_lock),
            ],
            &["fifo-lock is in use", "unreadable lock"],
        ),
        case_of(
            "hang",
            "replay: a FIFO",
            &["replay", &fifo_mcap],
            &["fifo.mcap", "a FIFO (named pipe)"],
        ),
        case_of(
            "hang",
            "scenes info: a FIFO",
            &["scenes", "info", &fifo_house],
            &[
                "fifo.house",
                "a FIFO (named pipe), not a regular file or folder",
            ],
        ),
        case_of(
            "hang",
            "render: region meshes that are FIFOs",
            &[
                "render",
                "--scene",
                &fifo_meshes,
                "--map",
                "--out",
                &fresh("f.png"),
            ],
            &[".ply", "a FIFO (named pipe), not a regular file"],
        ),
        case_of(
            "hang",
            "replay: an MCAP chunk whose size field lies",
            &["replay", &lying_chunk],
            &[
                "lying-chunk.mcap",
                "says its records unpack to",
                "but they unpack to",
            ],
        ),
        case_of(
            "hang",
            "render: a PLY of 20,000 faces each covering the floor",
            &[
                "render",
                "--scene",
                &overdrawn_scan,
                "--map",
                "--out",
                &fresh("o.png"),
            ],
            &["its meshes cover the floor", "times over", "at most 1000"],
        ),
        case_of(
            "hang",
            "experiment: dt_s = 1e-9",
            &["experiment", "--config", &tiny_step, "--print-config"],
            &["physics.dt_s", "[0.0001, 0.1] seconds, got 0.000000001"],
        ),
        case_of(
            "hang",
            "experiment: a billion solver iterations",
            &["experiment", "--config", &many_iterations, "--print-config"],
            &[
                "physics.solver_iterations",
                "expected 1 to 64, got 1000000000",
            ],
        ),
        case_of(
            "hang",
            "experiment: drives of up to 10^9 s",
            &["experiment", "--config", &long_drive, "--print-config"],
            &["episodes.max_sim_time_s", "at most 1000000 are allowed"],
        ),
        case_of(
            "hang",
            "episode: --max-sim-time-s 1e9",
            &[
                "episode",
                "--scene",
                &scan,
                "--target",
                "0",
                "--max-sim-time-s",
                "1e9",
            ],
            &["episodes.max_sim_time_s", "at most 1000000 are allowed"],
        ),
        case_of(
            "hang",
            "experiment: a chat server that is not there",
            &[
                "experiment",
                "--quick",
                "--config",
                &dead_server,
                "--data",
                &quick_data,
                "--out",
                &fresh("dead-server-run"),
            ],
            &[
                "baselines.llm_base_url",
                "no server answers (is it running?)",
            ],
        ),
        // What a person sees.
        case_of(
            "what a person sees",
            "experiment: scans added to a generated dataset",
            &[
                "experiment",
                "--quick",
                "--data",
                &path_of(&data_with_extra),
                "--out",
                &fresh("extra-run"),
            ],
            &[
                "extra-data holds 1 scan(s) that swpc did not generate there",
                "synth-s6-h0000",
            ],
        ),
        case_of(
            "what a person sees",
            "render: --out x.jpg",
            &[
                "render",
                "--scene",
                &scan,
                "--map",
                "--out",
                &fresh("x.jpg"),
            ],
            &["x.jpg", "writes PNG images; name the file with .png"],
        ),
        case_of(
            "what a person sees",
            "scenes info: a loop of symbolic links",
            &["scenes", "info", &loop_a],
            &["loop-a", "a loop of symbolic links"],
        ),
    ];

    let mut failures = Vec::new();
    let runs = t.join("case-output");
    std::fs::create_dir_all(&runs).unwrap();
    println!("| input | class | message |\n| --- | --- | --- |");
    for c in &cases {
        let ended = run_case(&c.args, &runs);
        let stderr = &ended.stderr;
        // The message and its causes, before clap's usage lines.
        let message = stderr
            .lines()
            .take_while(|l| !l.starts_with("Usage:"))
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect::<Vec<_>>()
            .join(" / ")
            .replace('|', "\\|");
        println!("| {} | {} | {} |", c.input, c.class, message);
        let code = ended.status.code();
        let mut wrong = Vec::new();
        if ended.hung {
            wrong.push(format!(
                "it hung (killed after {:.0} s)",
                CASE_LIMIT.as_secs_f64()
            ));
        } else if ended.status.success() {
            wrong.push("it succeeded".to_string());
        }
        if code == Some(101) || stderr.contains("panicked at") {
            wrong.push("it panicked".to_string());
        }
        if code == Some(134) || ended.status.signal() == Some(6) {
            wrong.push("it aborted".to_string());
        }
        if let Some(sig) = ended.status.signal().filter(|_| !ended.hung) {
            wrong.push(format!("it died of signal {sig}"));
        }
        for e in &c.expect {
            if !stderr.contains(e) {
                wrong.push(format!("the message lacks {e:?}"));
            }
        }
        if !wrong.is_empty() {
            let args: Vec<String> = c
                .args
                .iter()
                .map(|a| a.to_string_lossy().into_owned())
                .collect();
            failures.push(format!(
                "{}: {} (exit {code:?}, {:.1} s)\n  swpc {}\n{stderr}",
                c.input,
                wrong.join(", "),
                ended.took.as_secs_f64(),
                args.join(" ")
            ));
        }
    }
    drop(busy);
    let by_class: Vec<(&str, usize)> = CLASSES
        .iter()
        .map(|&k| (k, cases.iter().filter(|c| c.class == k).count()))
        .collect();
    println!("\n{} cases: {by_class:?}", cases.len());
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // The note on robustness states the catalogue's size and classes: kept true here.
    let note =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/robustness.md"))
            .unwrap();
    let size = format!("{} cases", cases.len());
    assert!(
        note.contains(&size),
        "docs/robustness.md does not say {size:?}"
    );
    for (class, n) in by_class {
        assert!(n > 0, "the class {class:?} has no case");
        let line = format!("| {class} | {n} |");
        assert!(
            note.contains(&line),
            "docs/robustness.md lacks the row {line:?}"
        );
    }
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
