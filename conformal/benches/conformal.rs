//! Benchmarks of the conformal core at the sizes of the paper's experiment and beyond:
//! calibration of 1e6 scores, the sets of 1e5 floors of 40 rooms, and a full alpha sweep
//! (101 alphas) on 1,500 test rows of about 35 rooms (the paper evaluated 1,504 rooms).

use std::hint::black_box;
use std::time::Duration;

use conformal::{Calibration, Method, SortedScores, alpha_grid, quantile_in_place, sweep};
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A softmax over `k` rooms of logits spread like a CLIP-style scorer's (scaled sums of uniforms).
fn row(rng: &mut ChaCha8Rng, k: usize) -> Vec<f64> {
    let logits: Vec<f64> = (0..k)
        .map(|_| 3.0 * ((0..3).map(|_| rng.random::<f64>()).sum::<f64>() - 1.5))
        .collect();
    let m = logits.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let e: Vec<f64> = logits.iter().map(|z| (z - m).exp()).collect();
    let s: f64 = e.iter().sum();
    e.into_iter().map(|x| x / s).collect()
}

/// `n` rows with room counts in `k_range` and a label drawn from each row's own probabilities.
fn pairs(
    seed: u64,
    n: usize,
    k_range: std::ops::RangeInclusive<usize>,
) -> (Vec<Vec<f64>>, Vec<usize>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let k = rng.random_range(k_range.clone());
            let p = row(&mut rng, k);
            let u: f64 = rng.random();
            let mut acc = 0.0;
            let label = p
                .iter()
                .position(|&x| {
                    acc += x;
                    u < acc
                })
                .unwrap_or(k - 1);
            (p, label)
        })
        .unzip()
}

fn calibration(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let scores: Vec<f64> = (0..1_000_000).map(|_| rng.random::<f64>()).collect();
    let mut g = c.benchmark_group("calibrate_1e6_scores");
    g.measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_secs(1))
        .sample_size(20);
    g.bench_function("quantile_select", |b| {
        b.iter_batched(
            || scores.clone(),
            |mut s| black_box(quantile_in_place(&mut s, 0.1).expect("finite scores")),
            BatchSize::LargeInput,
        )
    });
    g.bench_function("sort_for_sweep", |b| {
        b.iter_batched(
            || scores.clone(),
            |s| black_box(SortedScores::new(s).expect("finite scores")),
            BatchSize::LargeInput,
        )
    });
    g.finish();
}

fn prediction(c: &mut Criterion) {
    let (cp, cl) = pairs(2, 2_000, 40..=40);
    let (tp, _) = pairs(3, 100_000, 40..=40);
    let mut g = c.benchmark_group("sets_1e5_floors_40_rooms");
    g.measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_secs(1))
        .sample_size(10);
    for method in [
        Method::Lac,
        Method::Aps { randomized: false },
        Method::Aps { randomized: true },
    ] {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let predictor = Calibration::fit(method, &cp, &cl, &mut rng)
            .expect("valid calibration pairs")
            .predictor(0.1)
            .expect("alpha in [0, 1]");
        let name = format!(
            "{}{}",
            method.name(),
            if method.is_randomized() { "_rand" } else { "" }
        );
        g.bench_function(name, |b| {
            b.iter(|| black_box(predictor.predict_all(&tp, &mut rng).expect("valid rows")))
        });
    }
    g.finish();
}

fn alpha_sweep(c: &mut Criterion) {
    let (cp, cl) = pairs(5, 1_500, 30..=40);
    let (tp, tl) = pairs(6, 1_500, 30..=40);
    let alphas = alpha_grid(0.01).expect("0.01 divides 1");
    let mut g = c.benchmark_group("sweep_101_alphas_1500_rows_35_rooms");
    g.measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_secs(1))
        .sample_size(20);
    for method in [Method::Lac, Method::Aps { randomized: false }] {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let cal = Calibration::fit(method, &cp, &cl, &mut rng).expect("valid calibration pairs");
        g.bench_function(method.name(), |b| {
            b.iter(|| black_box(sweep(&cal, &tp, &tl, &alphas, &mut rng).expect("valid rows")))
        });
    }
    g.finish();
}

criterion_group!(benches, calibration, prediction, alpha_sweep);
criterion_main!(benches);
