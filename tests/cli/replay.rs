//! `swpc replay`: an episode's summary from its MCAP file alone.

use std::path::Path;

use record::sample::{self, SampleEpisode};
use record::{EpisodeSink, McapConfig, McapSink};

use crate::util::swpc;

/// Records the sample episode as MCAP at `path`.
pub(crate) fn record_episode(path: &Path) {
    let mut sink = Box::new(McapSink::create(path, McapConfig::default()).unwrap());
    SampleEpisode::new(120, 3.0)
        .play(sink.as_mut(), None)
        .unwrap();
    sink.finish().unwrap();
}

#[test]
fn replay_prints_the_episode_summary() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("episode.mcap");
    record_episode(&file);
    let out = swpc(&["replay", file.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.contains(&format!("instruction: {}", sample::INSTRUCTION)),
        "{text}"
    );
    assert!(
        text.contains("set: {bedroom (2), kitchen (0)} (size 2, method conformal, alpha 0.1"),
        "{text}"
    );
    assert!(
        text.contains("agent: Do you mean the bedroom (2) or the kitchen (0)?"),
        "{text}"
    );
    assert!(text.contains("user: The bedroom."), "{text}");
    assert!(text.contains("outcome: reached (decision right, reached true); intended bedroom (2), chosen bedroom (2); 1 question(s)"), "{text}");
    assert!(text.contains("120 poses"), "{text}");
    assert!(text.contains("duration: 3.500 s"), "{text}");
}

#[test]
fn replay_json_is_machine_readable() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("episode.mcap");
    record_episode(&file);
    let out = swpc(&["replay", "--json", file.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["instruction"], sample::INSTRUCTION);
    assert_eq!(v["set"]["regions"], serde_json::json!([2, 0]));
    assert_eq!(v["dialogue"][1]["speaker"], "user");
    assert_eq!(v["dialogue"][1]["text"], "The bedroom.");
    assert_eq!(v["outcome"]["reached"], true);
    assert_eq!(v["outcome"]["questions"], 1);
    assert_eq!(v["poses"], 120);
    assert_eq!(v["topics"]["/tf"], 120);
}

#[test]
fn replay_of_a_bad_file_fails_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.mcap");
    std::fs::write(&bad, b"not an mcap file at all").unwrap();
    let out = swpc(&["replay", bad.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("cannot replay") && err.contains("not a valid MCAP file"),
        "{err}"
    );

    let out = swpc(&["replay", dir.path().join("missing.mcap").to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot read"));
}
