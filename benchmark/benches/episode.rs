//! Episodes per second: recognition only (instruction, scoring, set, dialogue) and embodied
//! (the same, then planning and driving the chair in the physics world), on one generated
//! synthetic floor with the bundled room-CLIP model.
//!
//! `cargo bench -p benchmark --bench episode`. The throughput is printed by criterion as
//! elements per second (one element is one episode).

use std::path::PathBuf;

use agent::conformal::{Calibration, Method};
use agent::instruct::RuleParser;
use agent::scorer::{OnnxScorer, ScorerConfig};
use benchmark::describe::Setting;
use benchmark::episode::{
    Agent, EpisodeConfig, EpisodeKey, EpisodeSetup, FloorEpisodes, FloorScene, SetFn, SetRule,
};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use episode_events::NullSink;
use scenes::Dataset;
use sim::ViewConfig;

fn repo(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(path)
}

fn bench(c: &mut Criterion) {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    scenes::synth::generate_dataset(tmp.path(), 1, 0, &scenes::synth::SynthConfig::default())
        .expect("one synthetic house");
    let dataset = Dataset::open(tmp.path()).expect("the dataset");
    let floors = dataset.floors().expect("its floors");
    let id = floors.first().expect("a floor").clone();
    let scene = FloorScene::load(&dataset, &id, &ViewConfig::default()).expect("the floor loads");
    let manifest = repo("models/roomclip/model.toml");
    let scorer = OnnxScorer::open(&manifest, ScorerConfig::default())
        .unwrap_or_else(|e| panic!("the bundled model {}: {e}", manifest.display()));
    // A calibration typical of the brief setting: most scores small, a tail of large ones.
    let scores: Vec<f64> = (0..200).map(|i| (f64::from(i) / 200.0).powi(3)).collect();
    let cal = Calibration::from_scores(Method::Lac, scores).expect("scores");
    let set = SetFn::Conformal(cal.predictor(0.1).expect("a predictor"));
    let rule = SetRule {
        name: "lac",
        alpha: Some(0.1),
        set: &set,
    };
    let agent = Agent {
        scorer: &scorer,
        parser: &RuleParser,
    };
    let key = |target| EpisodeKey {
        scan: id.scan_id.clone(),
        level: id.level,
        target,
        setting: Setting::Brief,
    };
    let run = |floor: &FloorEpisodes<'_>, target| {
        floor
            .run(&key(target), agent, rule, None, &mut NullSink)
            .expect("an episode")
    };
    let targets: Vec<usize> = scene.floor.regions.iter().map(|r| r.index).collect();

    let mut g = c.benchmark_group("episode");
    g.sample_size(10);
    g.throughput(Throughput::Elements(targets.len() as u64));
    let recognition = EpisodeSetup::new(EpisodeConfig {
        drive: false,
        ..EpisodeConfig::default()
    })
    .expect("the setup");
    let recognition = recognition.floor(&scene).expect("the floor's episodes");
    g.bench_function("recognition_only_all_rooms", |b| {
        b.iter(|| {
            for &t in &targets {
                std::hint::black_box(run(&recognition, t));
            }
        });
    });
    let embodied = EpisodeSetup::new(EpisodeConfig {
        urdf: repo("models/wheelchair.urdf"),
        ..EpisodeConfig::default()
    })
    .expect("the wheelchair");
    let few: Vec<usize> = targets.iter().copied().take(4).collect();
    g.throughput(Throughput::Elements(few.len() as u64));
    g.bench_function("embodied_4_rooms", |b| {
        b.iter(|| {
            // Every drive from scratch, as the episodes of a new floor run.
            let floor = embodied.floor_from_scratch(&scene).expect("the grid");
            for &t in &few {
                std::hint::black_box(run(&floor, t));
            }
        });
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_secs(1))
        .measurement_time(std::time::Duration::from_secs(5));
    targets = bench
}
criterion_main!(benches);
