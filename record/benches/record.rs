//! Recording overhead: a whole scripted episode (floor, map, three views, decision, dialogue,
//! 300 poses over 5 s, a collision, the outcome) written to each format and finished (flushed,
//! synced, renamed), reported as events per second.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use record::sample::SampleEpisode;
use record::{McapConfig, McapSink, NullSink, RerunConfig, RerunSink};

fn bench(c: &mut Criterion) {
    let ep = SampleEpisode::new(300, 5.0);
    let events = ep
        .play(&mut NullSink, None)
        .expect("a null sink takes every event") as u64;
    let dir = tempfile::tempdir().expect("a temporary folder");
    let mut group = c.benchmark_group("record_episode");
    group.throughput(Throughput::Elements(events));
    group.sample_size(20);
    group.measurement_time(std::time::Duration::from_secs(3));
    group.warm_up_time(std::time::Duration::from_secs(1));

    group.bench_function("mcap", |b| {
        let path = dir.path().join("bench.mcap");
        b.iter(|| {
            let mut sink = Box::new(McapSink::create(&path, McapConfig::default()).expect("opens"));
            ep.play(sink.as_mut(), None).expect("records");
            episode_events::EpisodeSink::finish(sink).expect("finishes");
        });
    });
    group.bench_function("rerun", |b| {
        let path = dir.path().join("bench.rrd");
        b.iter(|| {
            let mut sink =
                Box::new(RerunSink::create(&path, RerunConfig::default()).expect("opens"));
            ep.play(sink.as_mut(), None).expect("records");
            episode_events::EpisodeSink::finish(sink).expect("finishes");
        });
    });
    group.bench_function("null", |b| {
        b.iter(|| ep.play(&mut NullSink, None).expect("records"));
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
