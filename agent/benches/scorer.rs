//! Throughput of the bundled room-CLIP model through the scorer: images and texts encoded per
//! second, and one instruction scored against a floor of 35 rooms with and without cached views.
//!
//! The backend is the process's (`SWPC_ORT_BACKEND`, `ORT_DYLIB_PATH`; see
//! `agent::scorer::BackendChoice`), so one run measures one backend; `scripts/bench_scorer.py`
//! runs it for each backend beside Python's onnxruntime on the same model and prints the ratios.

use std::path::Path;

use agent::scorer::{
    BackendChoice, FloorViews, OnnxScorer, RgbImage, RoomView, Scorer, ScorerConfig,
};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};

const BATCH: usize = 32;

fn image(seed: u32) -> RgbImage {
    // A deterministic pattern: timing does not depend on content, but constant images could
    // let a backend take shortcuts.
    let pixels = (0..224u32 * 224)
        .flat_map(|i| {
            let v = i
                .wrapping_mul(2654435761)
                .wrapping_add(seed.wrapping_mul(40503));
            [(v >> 8) as u8, (v >> 16) as u8, (v >> 24) as u8]
        })
        .collect();
    RgbImage {
        width: 224,
        height: 224,
        pixels,
    }
}

const TEXTS: &[&str] = &[
    "a large bedroom with a green fabric armchair and a wooden bed, next to the bathroom",
    "the kitchen with the black fridge",
    "somewhere to sleep",
    "the bathroom",
];

fn bench(c: &mut Criterion) {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/roomclip/model.toml");
    let backend = match BackendChoice::from_env() {
        Ok(b) => b,
        Err(e) => panic!("{e}"),
    };
    let config = ScorerConfig {
        backend,
        intra_threads: 2,
        batch_size: BATCH,
        ..ScorerConfig::default()
    };
    let scorer = match OnnxScorer::open(&manifest, config) {
        Ok(s) => s,
        Err(e) => panic!("opening {}: {e}", manifest.display()),
    };
    let name = match scorer.backend() {
        agent::scorer::BackendInfo::Tract => "tract".to_string(),
        agent::scorer::BackendInfo::OnnxRuntime { .. } => "onnxruntime".to_string(),
    };
    let images: Vec<RgbImage> = (0..BATCH as u32).map(image).collect();
    let refs: Vec<&RgbImage> = images.iter().collect();
    let pixels = scorer.pixel_values(&refs).expect("preprocess");
    let texts: Vec<&str> = (0..BATCH).map(|i| TEXTS[i % TEXTS.len()]).collect();
    let (ids, mask) = scorer.tokenize(&texts).expect("tokenize");

    let mut g = c.benchmark_group("scorer");
    g.sample_size(10);
    g.warm_up_time(std::time::Duration::from_secs(1));
    g.measurement_time(std::time::Duration::from_secs(4));
    g.throughput(Throughput::Elements(BATCH as u64));
    g.bench_function(BenchmarkId::new("images", &name), |b| {
        b.iter(|| scorer.encode_pixels(&pixels, BATCH).expect("encode"))
    });
    g.bench_function(BenchmarkId::new("texts", &name), |b| {
        b.iter(|| scorer.encode_tokens(&ids, &mask, BATCH).expect("encode"))
    });
    g.bench_function(BenchmarkId::new("preprocess", &name), |b| {
        b.iter(|| scorer.pixel_values(&refs).expect("preprocess"))
    });
    g.throughput(Throughput::Elements(1));
    let floor = FloorViews {
        key: "bench".to_string(),
        rooms: (0..35u32)
            .map(|i| RoomView {
                region: i as usize,
                image: image(i),
            })
            .collect(),
    };
    g.bench_function(BenchmarkId::new("instruction_cached_floor", &name), |b| {
        b.iter(|| scorer.probabilities(&floor, TEXTS[0]).expect("score"))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
