//! Records the scripted sample episode to `DIR/sample.rrd` and `DIR/sample.mcap`.
//!
//! `cargo run -p record --example sample_episode -- DIR`

use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(std::env::args().nth(1).ok_or("usage: sample_episode DIR")?);
    let rrd = dir.join("sample.rrd");
    let mcap = dir.join("sample.mcap");
    let mut sink = record::open_sinks(Some(&rrd), Some(&mcap))?;
    let events = record::sample::SampleEpisode::new(300, 5.0).play(sink.as_mut(), None)?;
    sink.finish()?;
    for p in [&rrd, &mcap] {
        println!(
            "{} ({} bytes, {events} events)",
            p.display(),
            std::fs::metadata(p)?.len()
        );
    }
    Ok(())
}
