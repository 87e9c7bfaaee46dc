//! Real kills: `swpc experiment --quick` and `swpc scenes generate` stopped with SIGKILL at
//! several points (the dataset's generation among them) and run again give byte-identical
//! results; Ctrl-C says what is kept and how to resume, and releases the run's lock; two runs on
//! one folder do not interleave (the second is refused, naming the first; the lock of a killed
//! run is stale); the shards of a batch and a single run started together on a fresh data
//! folder share one generation of it and merge to the single run's results; a run of another
//! `[data]` is refused while a run reads the folder; a closed pipe on stdout ends the program
//! quietly.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use crate::util::swpc;

const RESULTS: [&str; 3] = ["results.json", "curves.csv", "episodes.jsonl"];

fn experiment_command(data: &Path, out: &Path, extra: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_swpc"));
    c.args(["experiment", "--quick", "--data"])
        .arg(data)
        .arg("--out")
        .arg(out)
        .args(extra)
        .env("RAYON_NUM_THREADS", "2");
    c
}

fn run_ok(mut c: Command) -> String {
    let out = c.output().expect("swpc runs");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        out.status.success(),
        "{c:?} failed:\n{}\n{stderr}",
        String::from_utf8_lossy(&out.stdout)
    );
    stderr
}

fn lines(path: &Path) -> usize {
    std::fs::read(path).map_or(0, |b| b.iter().filter(|&&c| c == b'\n').count())
}

/// Waits until `ready` holds (then returns true) or the child ends (false).
fn wait_for(child: &mut Child, ready: &dyn Fn() -> bool) -> bool {
    let deadline = Instant::now() + Duration::from_secs(600);
    while Instant::now() < deadline {
        if ready() {
            return true;
        }
        if child.try_wait().expect("the child's status").is_some() {
            return false;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    panic!("the child neither got ready nor ended in 10 minutes");
}

/// Sends SIGKILL (what `Child::kill` sends on Unix) and reaps the child; returns whether it
/// was still running (killed) rather than finished.
fn sigkill(child: &mut Child) -> bool {
    let _ = child.kill();
    let status = child.wait().expect("the killed child is reaped");
    !status.success()
}

fn spawn(mut c: Command) -> Child {
    c.stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("swpc starts")
}

fn partials(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.to_string_lossy().ends_with(".partial") {
                out.push(p);
            }
        }
    }
    out
}

fn assert_same_results(reference: &Path, resumed: &Path, point: &str) {
    for f in RESULTS {
        assert_eq!(
            std::fs::read(reference.join(f)).unwrap(),
            std::fs::read(resumed.join(f)).unwrap(),
            "{f} differs after a kill {point} and --resume"
        );
    }
    assert_eq!(
        partials(resumed),
        Vec::<PathBuf>::new(),
        "after a kill {point}"
    );
    assert!(!resumed.join(".swpc.lock").exists(), "the lock is released");
}

/// Starts `c` with its stderr in the file `log`.
fn spawn_logged(mut c: Command, log: &Path) -> Child {
    c.stdout(Stdio::null())
        .stderr(std::fs::File::create(log).unwrap())
        .spawn()
        .expect("swpc starts")
}

/// Waits for a child started by [`spawn_logged`] and returns its log, asserting success.
fn finish_logged(mut child: Child, log: &Path) -> String {
    let status = child.wait().expect("the child ends");
    let text = std::fs::read_to_string(log).unwrap();
    assert!(status.success(), "{}: {text}", log.display());
    text
}

#[test]
fn killed_experiments_resume_to_identical_results() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tmp.path().join("data");
    let reference = tmp.path().join("reference");

    // 0. On a fresh data folder, the two shards of a batch and the uninterrupted run start
    //    together: one of them generates the dataset while the others wait for it, and the
    //    shards merge to the single run's results.
    let shard_dirs: Vec<PathBuf> = (0..2)
        .map(|k| tmp.path().join(format!("shard-{k}")))
        .collect();
    let shards: Vec<(Child, PathBuf)> = shard_dirs
        .iter()
        .enumerate()
        .map(|(k, dir)| {
            let log = tmp.path().join(format!("shard-{k}.log"));
            let c = experiment_command(&data, dir, &["--shard", &format!("{k}/2")]);
            (spawn_logged(c, &log), log)
        })
        .collect();
    // The uninterrupted run; `--resume` on an empty folder starts afresh, and progress goes to
    // stderr as plain lines (stderr is a pipe here).
    std::fs::create_dir_all(&reference).unwrap();
    let stderr = run_ok(experiment_command(&data, &reference, &["--resume"]));
    let mut logs = vec![stderr.clone()];
    for (child, log) in shards {
        logs.push(finish_logged(child, &log));
    }
    let generated = logs
        .iter()
        .filter(|l| l.contains("generating 8 synthetic houses"))
        .count();
    assert_eq!(generated, 1, "one process generates the dataset: {logs:#?}");
    assert!(
        logs.iter()
            .any(|l| l.contains("which is preparing the dataset")),
        "the others say whom they wait for: {logs:#?}"
    );
    let merged = tmp.path().join("merged");
    let mut merge = Command::new(env!("CARGO_BIN_EXE_swpc"));
    merge
        .arg("merge")
        .args(&shard_dirs)
        .arg("--out")
        .arg(&merged);
    run_ok(merge);
    for f in RESULTS {
        assert_eq!(
            std::fs::read(reference.join(f)).unwrap(),
            std::fs::read(merged.join(f)).unwrap(),
            "{f}: the shards started with the single run on a fresh dataset merge to its results"
        );
    }
    assert!(
        stderr.contains("holds no run to continue; starting afresh"),
        "{stderr}"
    );
    assert!(stderr.contains("calibration floors: 0/5"), "{stderr}");
    assert!(stderr.contains("test floors and episodes: 5/5"), "{stderr}");
    assert!(!reference.join(".swpc.lock").exists());

    // 1. While floors are scored; a second run on the same folder is refused meanwhile, naming
    //    the first, and the killed run's lock is taken over as stale.
    let out = tmp.path().join("while-scoring");
    let mut child = spawn(experiment_command(&data, &out, &[]));
    let pid = child.id();
    assert!(
        wait_for(&mut child, &|| lines(&out.join("floors.jsonl")) >= 1),
        "the run ended before scoring a floor"
    );
    let second = experiment_command(&data, &out, &[]).output().unwrap();
    let err = String::from_utf8_lossy(&second.stderr);
    assert!(!second.status.success(), "the second run was not refused");
    assert!(
        err.contains(&format!("is in use by process {pid}"))
            && err.contains("choose another --out"),
        "{err}"
    );
    // A run of another [data] on the folder the first run reads is refused, not allowed to
    // regenerate the dataset under it.
    let three = tmp.path().join("three-houses.toml");
    std::fs::write(&three, "[data]\nhouses = 3\n").unwrap();
    let other = experiment_command(
        &data,
        &tmp.path().join("other-data-run"),
        &["--config", three.to_str().unwrap()],
    )
    .output()
    .unwrap();
    let err = String::from_utf8_lossy(&other.stderr);
    assert!(!other.status.success(), "the other [data] was not refused");
    assert!(
        err.contains("is in use by another swpc run, which reads its dataset"),
        "{err}"
    );
    assert!(
        child.try_wait().unwrap().is_none(),
        "the first run still runs"
    );
    sigkill(&mut child);
    assert!(
        out.join(".swpc.lock").exists(),
        "a killed run leaves its lock"
    );
    let scored = lines(&out.join("floors.jsonl"));
    assert!(
        scored < 10,
        "killed while scoring, with {scored} floors done"
    );
    let stderr = run_ok(experiment_command(&data, &out, &["--resume"]));
    assert!(
        stderr.contains("no longer running: taking it over"),
        "{stderr}"
    );
    assert_same_results(&reference, &out, "while floors are scored");

    // 2. While episodes run; started with `--resume` on a folder that does not exist, which
    //    starts afresh too.
    let out = tmp.path().join("while-driving");
    let log = tmp.path().join("while-driving.log");
    let mut child = experiment_command(&data, &out, &["--resume"])
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(&log).unwrap())
        .spawn()
        .expect("swpc starts");
    assert!(
        wait_for(&mut child, &|| lines(&out.join("episodes.jsonl")) >= 1),
        "the run ended before an episode"
    );
    sigkill(&mut child);
    assert!(
        !out.join("results.json").exists(),
        "killed before the results"
    );
    let log = std::fs::read_to_string(&log).unwrap();
    assert!(
        log.contains("holds no run to continue; starting afresh"),
        "{log}"
    );
    run_ok(experiment_command(&data, &out, &["--resume"]));
    assert_same_results(&reference, &out, "while episodes run");

    // 3. While results and figures are written: killed as soon as results.json is in place,
    //    with the figures still to draw.
    let out = tmp.path().join("while-writing");
    let mut child = spawn(experiment_command(&data, &out, &[]));
    let caught = wait_for(&mut child, &|| out.join("results.json").exists());
    let killed = sigkill(&mut child);
    assert!(caught, "the run ended before results.json appeared");
    eprintln!(
        "kill while writing: the run was {}",
        if killed { "killed" } else { "already done" }
    );
    // A half-written file of a killed writer, as a kill inside write_atomic leaves one.
    std::fs::write(out.join(".curves.csv.99999.partial"), b"method,sett").unwrap();
    let stderr = run_ok(experiment_command(&data, &out, &["--resume"]));
    assert!(
        stderr.contains("unfinished file(s) (*.partial)"),
        "{stderr}"
    );
    assert_same_results(&reference, &out, "while results are written");
    for f in ["fig3a_success_vs_set_size.png", "coverage_vs_alpha.png"] {
        assert_eq!(
            std::fs::read(reference.join(f)).unwrap(),
            std::fs::read(out.join(f)).unwrap(),
            "{f}"
        );
    }

    // 4. Ctrl-C while floors are scored: the run says what it keeps and how to continue,
    //    releases its lock and exits with the shell's code for SIGINT; a rerun without
    //    --resume is refused (the folder holds a run), and --resume finishes it.
    let out = tmp.path().join("interrupted");
    let log = tmp.path().join("interrupted.log");
    let mut child = spawn_logged(experiment_command(&data, &out, &[]), &log);
    assert!(
        wait_for(&mut child, &|| lines(&out.join("floors.jsonl")) >= 1),
        "the run ended before scoring a floor"
    );
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let status = child.wait().unwrap();
    let text = std::fs::read_to_string(&log).unwrap();
    assert_eq!(status.code(), Some(130), "{text}");
    assert!(text.contains("Ctrl-C (SIGINT): stopped."), "{text}");
    assert!(text.contains("floor record(s)"), "{text}");
    assert!(text.contains("--resume"), "{text}");
    assert!(!out.join(".swpc.lock").exists(), "the lock is released");
    let again = experiment_command(&data, &out, &[]).output().unwrap();
    let err = String::from_utf8_lossy(&again.stderr);
    assert!(
        !again.status.success(),
        "a rerun over the kept run was not refused"
    );
    assert!(
        err.contains("holds a run") && err.contains("--overwrite"),
        "{err}"
    );
    run_ok(experiment_command(&data, &out, &["--resume"]));
    assert_same_results(&reference, &out, "by Ctrl-C");

    // 5. Killed while it generates a fresh dataset: the rerun generates it again, whole, and
    //    gives the same results.
    let data2 = tmp.path().join("data2");
    let out = tmp.path().join("while-generating");
    let mut child = spawn(experiment_command(&data2, &out, &[]));
    let caught = wait_for(&mut child, &|| {
        data2.join(".swpc-generating").exists()
            && std::fs::read_dir(&data2).is_ok_and(|d| {
                d.flatten()
                    .any(|e| e.file_name().to_string_lossy().starts_with("synth-"))
            })
    });
    let killed = sigkill(&mut child);
    assert!(caught && killed, "killed while generating");
    assert!(!data2.join("swpc-dataset.json").exists());
    run_ok(experiment_command(&data2, &out, &["--resume"]));
    assert_same_results(&reference, &out, "while the dataset is generated");
}

/// Every file under `dir`, relative path and bytes, sorted.
fn tree(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap().to_string_lossy().into_owned();
                out.push((rel, std::fs::read(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

fn generate_command(out: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_swpc"));
    c.args([
        "scenes", "generate", "--houses", "6", "--seed", "3", "--out",
    ])
    .arg(out)
    .env("RAYON_NUM_THREADS", "2");
    c
}

#[test]
fn a_killed_generation_reruns_to_the_same_dataset() {
    let tmp = tempfile::tempdir().unwrap();
    let reference = tmp.path().join("reference");
    run_ok(generate_command(&reference));
    let want = tree(&reference);

    let out = tmp.path().join("killed");
    let mut child = spawn(generate_command(&out));
    // Killed once the first scan is in place, with others still being written.
    let scans = |dir: &Path| -> Vec<PathBuf> {
        std::fs::read_dir(dir)
            .into_iter()
            .flatten()
            .flatten()
            .map(|e| e.path())
            .filter(|p| !p.file_name().unwrap().to_string_lossy().starts_with('.'))
            .collect()
    };
    let caught = wait_for(&mut child, &|| !scans(&out).is_empty());
    assert!(sigkill(&mut child), "killed while generating");
    assert!(caught, "the generation ended before its first scan");
    // No half-written scan under its final name: every visible scan is whole, byte for byte.
    let visible = scans(&out);
    assert!(
        visible.len() < 6,
        "killed before the last scan ({visible:?})"
    );
    for scan in &visible {
        let name = scan.file_name().unwrap();
        assert_eq!(
            tree(scan),
            tree(&reference.join(name)),
            "{} is not whole",
            scan.display()
        );
    }
    run_ok(generate_command(&out));
    let got = tree(&out);
    // The names first, so that a left temporary is reported by name, not as bytes.
    let names = |t: &[(String, Vec<u8>)]| t.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
    assert_eq!(names(&got), names(&want), "the rerun gives the same files");
    assert!(got == want, "the rerun gives the same bytes");
}

/// Runs `args` with stdout a pipe whose reading end is closed at once.
fn closed_pipe(args: &[&str]) -> std::process::Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_swpc"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    child.wait_with_output().unwrap()
}

#[test]
fn a_closed_stdout_ends_quietly() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("scenes");
    crate::util::generate_house(&root, 6);
    let scan = std::fs::read_dir(&root)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.join("house_segmentations").is_dir())
        .unwrap();
    let scan = scan.to_str().unwrap();
    let scores = tmp.path().join("scores.jsonl");
    std::fs::write(&scores, "{\"label\": 0, \"probs\": [0.75, 0.25]}\n").unwrap();
    let scores = scores.to_str().unwrap();
    for args in [
        vec!["score", "--scene", scan, "--text", "the kitchen"],
        vec!["episode", "--scene", scan, "--target", "0", "--no-drive"],
        vec!["scenes", "info", scan],
        vec!["experiment", "--print-config"],
        vec![
            "conformal",
            "--calib",
            scores,
            "--test",
            scores,
            "--alpha",
            "0.1",
            "--method",
            "lac",
        ],
        vec!["dataset", "floors", "--scenes", scan, "--split", "test"],
    ] {
        let out = closed_pipe(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_ne!(out.status.code(), Some(101), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(!err.contains("Broken pipe"), "{args:?}: {err}");
        assert!(out.status.success(), "{args:?}: {err}");
    }
}

#[test]
fn quick_with_a_config_is_the_quick_run_with_the_files_changes() {
    let tmp = tempfile::tempdir().unwrap();
    let config = tmp.path().join("c.toml");
    std::fs::write(&config, "seed = 3\n[split]\ntest_floors = 2\n").unwrap();
    let out = swpc(&[
        "experiment",
        "--quick",
        "--config",
        config.to_str().unwrap(),
        "--print-config",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.starts_with("seed = 3\n"), "{text}");
    assert!(text.contains("houses = 8\n"), "{text}");
    assert!(text.contains("test_floors = 2\n"), "{text}");
    assert!(text.contains("calibration_floors = 5\n"), "{text}");
    assert!(text.contains("per_floor = 1\n"), "{text}");
}
