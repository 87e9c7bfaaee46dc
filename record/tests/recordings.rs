//! The recorders' files checked by independent readers: Rerun's CLI (`rerun rrd verify`) and
//! Python reader for `.rrd`, the PyPI `mcap` reader with CRC checks and the Foxglove protobuf
//! decoder for `.mcap`; plus the integrity guarantees (no partial file under the final name).

#![allow(clippy::unwrap_used)]

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use episode_events::{EpisodeEvent, EpisodeSink, Pose, SinkError};
use record::replay::FileShape;
use record::sample::{self, SampleEpisode};
use record::{McapConfig, McapSink, RerunConfig, RerunSink, is_partial_file, open_sinks};
use serde_json::Value;

/// The Python interpreter of the test tools: `SWPC_PYTHON`, else the workspace's `.venv`.
fn python() -> PathBuf {
    if let Some(p) = std::env::var_os("SWPC_PYTHON") {
        return PathBuf::from(p);
    }
    let venv = Path::new(env!("CARGO_MANIFEST_DIR")).join("../.venv/bin/python");
    if venv.exists() {
        return venv;
    }
    let shared = PathBuf::from("/work/main/.venv/bin/python");
    if shared.exists() {
        return shared;
    }
    panic!(
        "no Python with the test readers: set SWPC_PYTHON or run scripts/setup.sh (it installs \
         rerun-sdk, mcap and mcap-protobuf-support into .venv)"
    );
}

/// The `rerun` command of the `rerun-sdk` package installed beside that interpreter.
fn rerun_cli() -> PathBuf {
    let py = python();
    let cli = py.with_file_name("rerun");
    assert!(
        cli.exists(),
        "{} not found: the rerun-sdk package is not installed in {} (run scripts/setup.sh)",
        cli.display(),
        py.display()
    );
    cli
}

fn run_py(script: &str, file: &Path) -> Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/py")
        .join(script);
    let out = Command::new(python())
        .arg(&script)
        .arg(file)
        .output()
        .expect("python runs");
    assert!(
        out.status.success(),
        "{} failed:\n{}",
        script.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "{} printed no JSON ({e}):\n{}",
            script.display(),
            String::from_utf8_lossy(&out.stdout)
        )
    })
}

fn rerun(args: &[&str]) -> (bool, String) {
    let out = Command::new(rerun_cli())
        .args(args)
        .output()
        .expect("rerun runs");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    (out.status.success(), text)
}

fn verify_rrd(path: &Path) -> (bool, String) {
    // The first run of the CLI otherwise prints an analytics banner.
    let _ = rerun(&["analytics", "disable"]);
    rerun(&["rrd", "verify", path.to_str().expect("a UTF-8 path")])
}

fn record_sample(dir: &Path) -> (PathBuf, PathBuf, usize, SampleEpisode) {
    let ep = SampleEpisode::new(300, 5.0);
    let rrd = dir.join("episode.rrd");
    let mcap = dir.join("episode.mcap");
    let mut sink = open_sinks(Some(&rrd), Some(&mcap)).unwrap();
    let n = ep.play(sink.as_mut(), None).unwrap();
    assert!(
        !rrd.exists() && !mcap.exists(),
        "nothing is final before finish"
    );
    sink.finish().unwrap();
    (rrd, mcap, n, ep)
}

fn leftovers(dir: &Path) -> Vec<PathBuf> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| is_partial_file(p))
        .collect()
}

#[test]
fn rerun_file_verifies_and_holds_the_episode() {
    let dir = tempfile::tempdir().unwrap();
    let (rrd, _, _, ep) = record_sample(dir.path());
    assert!(leftovers(dir.path()).is_empty());

    let (ok, text) = verify_rrd(&rrd);
    assert!(ok, "rerun rrd verify failed:\n{text}");
    assert!(
        text.contains("1 file verified without error"),
        "unexpected verify output:\n{text}"
    );

    let info = run_py("check_rrd.py", &rrd);
    let recordings = info["recordings"].as_array().unwrap();
    assert_eq!(recordings.len(), 1, "{info}");
    assert_eq!(recordings[0]["application_id"], "swpc", "{info}");
    assert!(info["blueprints"].as_u64().unwrap() >= 1, "{info}");
    let bp: Vec<&str> = info["blueprint_entities"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert!(
        bp.iter().any(|e| e.contains("viewport")),
        "the blueprint has a viewport: {bp:?}"
    );

    let entities = &info["entities"];
    let static_entities = [
        "/world",
        "/world/floor/rooms",
        "/world/floor/map",
        "/world/chair/body",
        "/world/chair/heading",
        "/episode",
    ];
    for e in static_entities {
        assert_eq!(entities[e]["static"], true, "{e} is static: {info}");
    }
    let timed = [
        "/world/chair",
        "/world/trajectory",
        "/world/plan",
        "/world/collisions",
        "/chair/speed_mps",
        "/views/region_0",
        "/views/region_1",
        "/views/region_2",
        "/decision/scores",
        "/decision/set",
        "/dialogue",
        "/outcome",
    ];
    for e in timed {
        let timelines = entities[e]["timelines"].as_array();
        assert!(
            timelines.is_some_and(|t| t.iter().any(|n| n == "sim_time")),
            "{e} is on sim_time: {}",
            entities[e]
        );
    }
    // One transform per pose; the dialogue log holds the instruction, the set, both turns,
    // the collision and the outcome.
    assert_eq!(entities["/world/chair"]["rows"], ep.poses.len(), "{info}");
    assert_eq!(entities["/dialogue"]["rows"], 6, "{info}");
    let cols = |e: &str| entities[e]["columns"].to_string();
    assert!(
        cols("/world/chair").contains("Transform3D"),
        "{}",
        cols("/world/chair")
    );
    assert!(
        cols("/views/region_2").contains("EncodedImage"),
        "{}",
        cols("/views/region_2")
    );
    assert!(
        cols("/decision/scores").contains("BarChart"),
        "{}",
        cols("/decision/scores")
    );
    assert!(
        cols("/world/floor/map").contains("Mesh3D"),
        "{}",
        cols("/world/floor/map")
    );
}

#[test]
fn a_garbage_or_truncated_rrd_does_not_verify() {
    let dir = tempfile::tempdir().unwrap();
    let (rrd, _, _, _) = record_sample(dir.path());
    let bytes = std::fs::read(&rrd).unwrap();
    let cut = dir.path().join("cut.rrd");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let (_, text) = verify_rrd(&cut);
    assert!(
        !text.contains("1 file verified without error"),
        "a truncated file verified:\n{text}"
    );
    let garbage = dir.path().join("garbage.rrd");
    std::fs::write(&garbage, b"this is not a recording").unwrap();
    let (_, text) = verify_rrd(&garbage);
    assert!(
        !text.contains("1 file verified without error"),
        "a garbage file verified:\n{text}"
    );
}

#[test]
fn mcap_file_reads_with_crcs_and_decodes_as_foxglove_messages() {
    let dir = tempfile::tempdir().unwrap();
    let (_, mcap, _, ep) = record_sample(dir.path());
    let info = run_py("check_mcap.py", &mcap);

    assert_eq!(info["file_order_is_time_order"], true, "{info}");
    let total = info["messages"].as_u64().unwrap();
    assert_eq!(info["statistics"]["message_count"], total, "{info}");
    assert_eq!(info["indexed_messages"], total, "{info}");

    let topic = |t: &str| &info["topics"][t];
    let count = |t: &str| topic(t)["count"].as_u64().unwrap_or(0);
    let n_poses = ep.poses.len() as u64;
    assert_eq!(count("/tf"), n_poses);
    assert_eq!(count("/chair/pose"), n_poses);
    assert_eq!(count("/dialogue"), 2);
    assert_eq!(count("/collisions"), 1);
    assert_eq!(count("/plan"), 1);
    for k in 0..3 {
        assert_eq!(count(&format!("/views/region_{k}")), 1);
    }
    for t in [
        "/floor/scene",
        "/floor/map",
        "/floor/regions",
        "/chair/shape",
        "/outcome",
    ] {
        assert_eq!(count(t), 1, "{t}: {info}");
    }
    for (t, schema) in [
        ("/tf", "foxglove.FrameTransform"),
        ("/chair/pose", "foxglove.PoseInFrame"),
        ("/floor/scene", "foxglove.SceneUpdate"),
        ("/views/region_1", "foxglove.CompressedImage"),
        ("/dialogue", "foxglove.Log"),
    ] {
        assert_eq!(topic(t)["schema"], schema, "{t}");
        assert_eq!(topic(t)["schema_encoding"], "protobuf", "{t}");
        assert_eq!(topic(t)["message_encoding"], "protobuf", "{t}");
    }
    for t in [
        "/decision/scores",
        "/decision/set",
        "/outcome",
        "/instruction",
    ] {
        assert_eq!(topic(t)["schema_encoding"], "jsonschema", "{t}");
        assert_eq!(topic(t)["message_encoding"], "json", "{t}");
    }
    for (name, t) in info["topics"].as_object().unwrap() {
        assert_eq!(t["sequences_increase"], true, "{name}");
        assert!(t.get("publish_time_differs").is_none(), "{name}");
    }

    // Poses: as recorded, in time order, stamped with their log time.
    let poses = info["poses"].as_array().unwrap();
    assert_eq!(poses.len(), ep.poses.len());
    for (got, want) in poses.iter().zip(&ep.poses) {
        let xyz = got["xyz"].as_array().unwrap();
        assert!((xyz[0].as_f64().unwrap() - want.x_m).abs() < 1e-9);
        assert!((xyz[1].as_f64().unwrap() - want.y_m).abs() < 1e-9);
        let qz = got["q"][2].as_f64().unwrap();
        assert!((qz - (want.yaw_rad / 2.0).sin()).abs() < 1e-9);
        assert_eq!(got["stamp_ns"], got["log_time"]);
        assert_eq!(got["log_time"], (want.t_s * 1e9).round() as u64);
        assert_eq!(got["frame_id"], "world");
    }
    assert!(
        info["tf"]
            .as_array()
            .unwrap()
            .iter()
            .all(|p| p == &serde_json::json!(["world", "chair"]))
    );

    let dialogue = info["dialogue"].as_array().unwrap();
    for (got, (speaker, text)) in dialogue.iter().zip(sample::DIALOGUE) {
        assert_eq!(got["name"], speaker.name());
        assert_eq!(got["message"], text);
        assert_eq!(got["stamp_ns"], got["log_time"]);
    }

    let rooms = info["scene_entities"]["/floor/scene"].as_array().unwrap();
    assert_eq!(rooms.len(), 3, "{rooms:?}");
    assert_eq!(rooms[2]["texts"][0], "bedroom (2)");
    assert_eq!(rooms[0]["line_types"][0], "LINE_LOOP");
    assert_eq!(rooms[0]["lines"][0], 4);
    let chair = &info["scene_entities"]["/chair/shape"][0];
    assert_eq!(chair["frame_id"], "chair");
    assert_eq!(chair["frame_locked"], true);
    assert_eq!(chair["cubes"], 1);
    assert_eq!(
        info["scene_entities"]["/plan"][0]["lines"][0],
        ep.path_m.len()
    );
    assert_eq!(info["scene_entities"]["/collisions"][0]["spheres"], 1);

    for (t, img) in info["images"].as_object().unwrap() {
        assert_eq!(img["format"], "png", "{t}");
        assert_eq!(img["png"], true, "{t}");
    }
    assert_eq!(info["images"]["/views/region_0"]["frame_id"], "region_0");

    let set = &info["json"]["/decision/set"][0];
    assert_eq!(set["regions"], serde_json::json!([2, 0]));
    assert_eq!(set["labels"], serde_json::json!(["bedroom", "kitchen"]));
    let outcome = &info["json"]["/outcome"][0];
    assert_eq!(outcome["reason"], "reached");
    assert_eq!(outcome["set_size"], 2);
    let scores = &info["json"]["/decision/scores"][0]["scores"];
    assert_eq!(scores.as_array().unwrap().len(), 3);

    let meta = &info["metadata"][0];
    assert_eq!(meta["name"], "swpc.episode");
    assert_eq!(meta["metadata"]["scan_id"], "sample0000");
    assert_eq!(
        meta["metadata"]["format"],
        record::mcap_sink::FORMAT_VERSION
    );
    assert!(
        info["header"]["library"]
            .as_str()
            .unwrap()
            .starts_with("swpc-record"),
        "{}",
        info["header"]
    );
}

#[test]
fn rerun_imports_the_mcap_file_as_foxglove_messages() {
    let dir = tempfile::tempdir().unwrap();
    let (_, mcap, _, ep) = record_sample(dir.path());
    let info = run_py("check_rerun_mcap.py", &mcap);
    let e = &info["entities"];
    let has = |entity: &str, column: &str| {
        e[entity]["columns"]
            .as_array()
            .is_some_and(|c| c.iter().any(|n| n == column))
    };
    // Rerun's importer turns the well-known schemas into its own archetypes...
    assert!(has("/tf", "Transform3D:translation"), "{}", e["/tf"]);
    assert!(has("/tf", "Transform3D:child_frame"), "{}", e["/tf"]);
    assert!(
        has("/chair/pose", "InstancePoses3D:translations"),
        "{}",
        e["/chair/pose"]
    );
    assert!(has("/dialogue", "TextLog:text"), "{}", e["/dialogue"]);
    assert!(
        has("/views/region_0", "EncodedImage:blob"),
        "{}",
        e["/views/region_0"]
    );
    assert!(
        has("/floor/map", "EncodedImage:blob"),
        "{}",
        e["/floor/map"]
    );
    // ...and decodes the scene updates through the descriptors the file embeds.
    assert!(
        has("/floor/scene", "foxglove.SceneUpdate:message"),
        "{}",
        e["/floor/scene"]
    );
    assert!(
        has("/plan", "foxglove.SceneUpdate:message"),
        "{}",
        e["/plan"]
    );
    assert_eq!(e["/tf"]["rows"], ep.poses.len(), "{}", e["/tf"]);
    assert_eq!(e["/dialogue"]["rows"], 2, "{}", e["/dialogue"]);
}

#[test]
fn replay_summary_matches_the_recorded_episode() {
    let dir = tempfile::tempdir().unwrap();
    let (_, mcap, _, ep) = record_sample(dir.path());
    let s = record::read_episode(&mcap).unwrap();
    assert_eq!(s.scan_id.as_deref(), Some("sample0000"));
    assert_eq!(s.level, Some(0));
    assert_eq!(s.rooms.len(), 3);
    assert_eq!(s.instruction.as_deref(), Some(sample::INSTRUCTION));
    let set = s.set.as_ref().unwrap();
    assert_eq!(set.regions, vec![2, 0]);
    assert_eq!(set.method, "conformal");
    assert_eq!(s.dialogue.len(), 2);
    let answers: Vec<&str> = s.answers().map(|t| t.text.as_str()).collect();
    assert_eq!(answers, vec!["The bedroom."]);
    assert_eq!(s.outcome.as_ref(), Some(&ep.outcome));
    assert_eq!(s.poses, ep.poses.len());
    assert_eq!(s.collisions, 1);
    let planned: f64 = ep
        .path_m
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum();
    assert!(
        (s.travelled_m - planned).abs() < 0.01,
        "{} vs {planned}",
        s.travelled_m
    );
    assert!(
        (s.duration_s - ep.outcome.duration_s).abs() < 1e-9,
        "{}",
        s.duration_s
    );
    let text = s.to_string();
    assert!(text.contains("set: {bedroom (2), kitchen (0)}"), "{text}");
    assert!(text.contains("user: The bedroom."), "{text}");
}

#[test]
fn a_truncated_or_foreign_mcap_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let (_, mcap, _, _) = record_sample(dir.path());
    let bytes = std::fs::read(&mcap).unwrap();
    let cut = dir.path().join("cut.mcap");
    let kept = bytes.len() * 2 / 3;
    std::fs::write(&cut, &bytes[..kept]).unwrap();
    let err = record::read_episode(&cut).unwrap_err();
    assert!(
        matches!(err, record::ReplayError::Mcap { shape: FileShape::Cut(n), .. } if n == kept),
        "{err}"
    );
    assert!(err.to_string().contains("not a valid MCAP file"), "{err}");
    assert!(
        err.to_string().contains(&format!(
            "it is incomplete (it starts as an MCAP file but ends after {kept} bytes"
        )),
        "{err}"
    );

    let text = dir.path().join("text.mcap");
    std::fs::write(&text, b"hello, world").unwrap();
    let err = record::read_episode(&text).unwrap_err();
    assert!(
        matches!(
            err,
            record::ReplayError::Mcap {
                shape: FileShape::NotMcap,
                ..
            }
        ),
        "{err}"
    );
    assert!(
        err.to_string()
            .contains("does not start with MCAP's magic bytes"),
        "{err}"
    );

    // Both ends intact, a byte of the first chunk's records changed: the chunk's CRC (or its
    // decompression) catches it, and it is not called cut. Records follow the magic, each an
    // opcode, a u64 length and its content; a chunk's (opcode 6) records start after 44 bytes
    // of its own fields.
    let mut chunk = 8;
    while bytes[chunk] != 0x06 {
        chunk += 9 + u64::from_le_bytes(bytes[chunk + 1..chunk + 9].try_into().unwrap()) as usize;
    }
    let mut flipped = bytes.clone();
    flipped[chunk + 9 + 44 + 16] ^= 0xff;
    let damaged = dir.path().join("damaged.mcap");
    std::fs::write(&damaged, &flipped).unwrap();
    let err = record::read_episode(&damaged).unwrap_err();
    assert!(
        matches!(
            err,
            record::ReplayError::Mcap {
                shape: FileShape::Whole,
                ..
            }
        ),
        "{err}"
    );
    assert!(!err.to_string().contains("incomplete"), "{err}");

    let missing = record::read_episode(&dir.path().join("nope.mcap")).unwrap_err();
    assert!(
        matches!(missing, record::ReplayError::Io { .. }),
        "{missing}"
    );

    // A valid MCAP file with none of the episode's topics.
    let foreign = dir.path().join("foreign.mcap");
    {
        let mut w = mcap::Writer::new(std::io::BufWriter::new(
            std::fs::File::create(&foreign).unwrap(),
        ))
        .unwrap();
        let ch = w
            .add_channel(0, "/camera", "raw", &Default::default())
            .unwrap();
        w.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: ch,
                sequence: 1,
                log_time: 5,
                publish_time: 5,
            },
            b"x",
        )
        .unwrap();
        w.finish().unwrap();
    }
    let err = record::read_episode(&foreign).unwrap_err();
    assert!(
        matches!(err, record::ReplayError::NotAnEpisode { messages: 1, .. }),
        "{err}"
    );
}

fn pose(t_s: f64) -> EpisodeEvent<'static> {
    EpisodeEvent::Pose(Pose {
        t_s,
        x_m: 1.0,
        y_m: 2.0,
        yaw_rad: 0.3,
        velocity: None,
    })
}

#[test]
fn both_sinks_reject_time_going_back_and_stay_usable() {
    let dir = tempfile::tempdir().unwrap();
    let sinks: Vec<(PathBuf, Box<dyn EpisodeSink>)> = vec![
        {
            let p = dir.path().join("t.rrd");
            let s = RerunSink::create(&p, RerunConfig::default()).unwrap();
            (p, Box::new(s))
        },
        {
            let p = dir.path().join("t.mcap");
            let s = McapSink::create(&p, McapConfig::default()).unwrap();
            (p, Box::new(s))
        },
    ];
    for (path, mut sink) in sinks {
        sink.event(&pose(1.0)).unwrap();
        let err = sink.event(&pose(0.5)).unwrap_err();
        assert!(matches!(err, SinkError::TimeWentBack { .. }), "{err}");
        sink.event(&pose(1.5)).unwrap();
        sink.finish().unwrap();
        assert!(path.exists(), "{}", path.display());
    }
    let info = run_py("check_mcap.py", &dir.path().join("t.mcap"));
    assert_eq!(info["topics"]["/chair/pose"]["count"], 2, "{info}");
    let (ok, text) = verify_rrd(&dir.path().join("t.rrd"));
    assert!(
        ok && text.contains("1 file verified without error"),
        "{text}"
    );
}

#[test]
fn a_sink_dropped_without_finish_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("d.rrd");
    let mcap = dir.path().join("d.mcap");
    let ep = SampleEpisode::new(50, 1.0);
    let mut sink = open_sinks(Some(&rrd), Some(&mcap)).unwrap();
    ep.play(sink.as_mut(), Some(30)).unwrap();
    assert_eq!(
        leftovers(dir.path()).len(),
        2,
        "both write to temporary files"
    );
    drop(sink);
    assert!(!rrd.exists() && !mcap.exists());
    assert!(
        leftovers(dir.path()).is_empty(),
        "{:?}",
        leftovers(dir.path())
    );
}

#[test]
fn open_sinks_without_paths_records_nothing() {
    let mut sink = open_sinks(None, None).unwrap();
    assert!(!sink.is_recording());
    SampleEpisode::new(10, 1.0)
        .play(sink.as_mut(), None)
        .unwrap();
    sink.finish().unwrap();
    let Err(err) = open_sinks(Some(Path::new("/nonexistent-dir/e.rrd")), None) else {
        panic!("a missing folder opens no sink");
    };
    let text = episode_events::error_chain(&err);
    assert!(
        text.contains("e.rrd") && text.contains("is not a folder"),
        "{text}"
    );
}

/// Set in the child process of `a_killed_run_leaves_no_final_file`: the folder to record into.
const CHILD_DIR_VAR: &str = "SWPC_RECORD_KILL_TEST_DIR";

/// Run as the child of `a_killed_run_leaves_no_final_file`: records part of an episode to both
/// formats, says so on stdout, and waits to be killed.
#[test]
#[ignore = "the child process of a_killed_run_leaves_no_final_file"]
fn child_records_until_killed() {
    let Some(dir) = std::env::var_os(CHILD_DIR_VAR) else {
        return;
    };
    let dir = PathBuf::from(dir);
    let ep = SampleEpisode::new(300, 5.0);
    let mut sink = open_sinks(Some(&dir.join("k.rrd")), Some(&dir.join("k.mcap"))).unwrap();
    ep.play(sink.as_mut(), Some(200)).unwrap();
    println!("RECORDING");
    std::thread::sleep(std::time::Duration::from_secs(120));
    sink.finish().unwrap();
}

#[test]
fn a_killed_run_leaves_no_final_file() {
    let dir = tempfile::tempdir().unwrap();
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args([
            "--ignored",
            "--exact",
            "child_records_until_killed",
            "--nocapture",
            "--test-threads",
            "1",
        ])
        .env(CHILD_DIR_VAR, dir.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let stdout = child.stdout.take().unwrap();
    let mut recording = false;
    for line in BufReader::new(stdout).lines() {
        if line.unwrap().contains("RECORDING") {
            recording = true;
            break;
        }
    }
    assert!(recording, "the child never started recording");
    assert_eq!(
        leftovers(dir.path()).len(),
        2,
        "the child writes temporary files"
    );
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!dir.path().join("k.rrd").exists());
    assert!(!dir.path().join("k.mcap").exists());
    // What a killed run leaves is only its hidden `.partial` files, which no reader mistakes for
    // a recording.
    let names: Vec<PathBuf> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert!(names.iter().all(|p| is_partial_file(p)), "{names:?}");
}

#[test]
fn mcap_schemas_match_the_descriptors_foxglove_publishes() {
    let dir = tempfile::tempdir().unwrap();
    let (_, mcap, _, _) = record_sample(dir.path());
    let report = run_py("check_foxglove_schemas.py", &mcap);
    assert_eq!(report["self_check"], true, "{report}");
    let schemas: Vec<&str> = report["schemas"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(Value::as_str)
        .collect();
    // Every protobuf schema the recorder can write is in the sample episode's file.
    let mut expected: Vec<&str> = record::foxglove::SCHEMA_NAMES.to_vec();
    expected.sort_unstable();
    assert_eq!(schemas, expected, "{report}");
    let types = report["types"].as_array().unwrap();
    assert!(
        types.iter().any(|t| t == "foxglove.SceneEntity")
            && types.iter().any(|t| t == "google.protobuf.Timestamp"),
        "{report}"
    );
    assert_eq!(
        report["mismatches"].as_array().map(Vec::len),
        Some(0),
        "the MCAP schemas differ from foxglove-schemas-protobuf: {:#}",
        report["mismatches"]
    );
}

/// Fails with the way to install it when llvmpipe's Vulkan driver, on which the viewer renders
/// without a display, is missing.
fn assert_vulkan_driver() {
    let icds = Path::new("/usr/share/vulkan/icd.d");
    let lvp = std::fs::read_dir(icds).is_ok_and(|d| {
        d.filter_map(Result::ok)
            .any(|e| e.file_name().to_string_lossy().starts_with("lvp_icd"))
    });
    assert!(
        lvp,
        "no llvmpipe Vulkan driver in {}: install Debian's mesa-vulkan-drivers (scripts/setup.sh \
         does, as root)",
        icds.display()
    );
}

/// The viewer's screenshot of `file`: width, height and RGBA pixels.
fn viewer_screenshot(file: &Path, dir: &Path) -> (u32, u32, Vec<u8>) {
    assert_vulkan_driver();
    let _ = rerun(&["analytics", "disable"]);
    let png_path = dir.join(format!(
        "{}.png",
        file.file_name().unwrap().to_string_lossy()
    ));
    // A viewer of its own on a free port: two tests run at once, and a second viewer on the
    // default port would stream its file to the first one and write no screenshot.
    let (ok, text) = rerun(&[
        "--headless",
        "--port",
        "auto",
        "--window-size",
        "1280x800",
        "--screenshot-to",
        png_path.to_str().unwrap(),
        file.to_str().unwrap(),
    ]);
    assert!(ok, "the viewer failed on {}:\n{text}", file.display());
    let bytes = std::fs::read(&png_path)
        .unwrap_or_else(|e| panic!("no screenshot at {}: {e}\n{text}", png_path.display()));
    let (rgba, width, height) = record::rerun_sink::decode_rgba(&bytes)
        .unwrap_or_else(|e| panic!("the screenshot {} is not a PNG: {e}", png_path.display()));
    (width, height, rgba)
}

/// What tells a rendered recording from an empty viewer: how many colours (at 4 bits a
/// channel) each cover at least 0.01% of the picture. The viewer's own chrome is a few greys, a
/// blue and anti-aliased text: 21 such colours with an empty recording, on llvmpipe. The sample
/// episode adds its map, room views, paths and bars (29 for its MCAP file, which Rerun lays out
/// itself; 73 for a real episode's MCAP file and 87 for its `.rrd`).
fn colours(rgba: &[u8]) -> usize {
    let mut bins = vec![0usize; 4096];
    for p in rgba.chunks_exact(4) {
        let bin =
            (usize::from(p[0] >> 4) << 8) | (usize::from(p[1] >> 4) << 4) | usize::from(p[2] >> 4);
        bins[bin] += 1;
    }
    let least = rgba.len() / 4 / 10_000;
    bins.iter().filter(|&&n| n > least).count()
}

/// Most colours a screenshot of the viewer with nothing in it shows, with a margin.
const EMPTY_VIEWER_COLOURS: usize = 24;

#[test]
fn the_viewer_renders_the_rrd_file() {
    let dir = tempfile::tempdir().unwrap();
    let (rrd, _, _, _) = record_sample(dir.path());
    assert_viewer_shows(&rrd, dir.path());
}

/// Most screenshots taken of one file before the viewer is held not to show it.
const SCREENSHOT_ATTEMPTS: usize = 4;

/// Asserts that the viewer shows the recording `file`. The viewer takes its screenshot a fixed
/// number of frames after it starts, whether or not it has loaded the file by then, and on a
/// loaded machine (or the first run after the Vulkan driver is installed, while it compiles its
/// shaders) that can be before: an empty viewer then, which says nothing about the file. So
/// the check waits for what it checks: it takes the screenshot again, up to
/// [`SCREENSHOT_ATTEMPTS`] times, until it shows the recording, and fails only when none does.
fn assert_viewer_shows(file: &Path, dir: &Path) {
    let mut seen = Vec::new();
    for attempt in 0..SCREENSHOT_ATTEMPTS {
        let shot = dir.join(format!("attempt-{attempt}"));
        std::fs::create_dir_all(&shot).unwrap();
        let (w, h, rgba) = viewer_screenshot(file, &shot);
        assert!(w >= 1280 && h >= 800, "{w}x{h}");
        let n = colours(&rgba);
        if n > EMPTY_VIEWER_COLOURS {
            return;
        }
        seen.push(n);
    }
    panic!(
        "the screenshot shows no recording in {SCREENSHOT_ATTEMPTS} attempts: {seen:?} colours \
         (an empty viewer shows at most {EMPTY_VIEWER_COLOURS})"
    );
}

#[test]
fn the_viewer_renders_the_mcap_file() {
    let dir = tempfile::tempdir().unwrap();
    let (_, mcap, _, _) = record_sample(dir.path());
    assert_viewer_shows(&mcap, dir.path());
}
