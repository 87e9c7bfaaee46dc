//! The coverage guarantee of split conformal prediction, checked on exchangeable data.
//!
//! Conditional on a pool of pairs, a uniformly random calibration/test split makes the
//! calibration and test pairs exchangeable, so the expected coverage of a random split is
//! exactly k/(n + 1) for scores without ties (LAC on continuous probabilities, randomised APS and
//! RAPS), which lies in [1 - alpha, 1 - alpha + 1/(n + 1)); conservative methods (non-randomised
//! APS and RAPS, LAC + 1) only keep the lower end. The test draws many pools (proptest, with a
//! fixed seed so a run is repeatable), averages coverage over R random splits of each and
//! compares with those bounds.
//!
//! Tolerance: given the pool, the split coverages are i.i.d. in [0, 1], so their mean is within
//! a few standard errors sd / sqrt(R) of its expectation (central limit theorem). We allow
//! 5 standard errors (a spurious failure has probability below 1e-6 per comparison) plus
//! 1e-9 for rounding, where sd is the sample standard deviation over the R splits.

#![allow(clippy::unwrap_used)]

use conformal::{Calibration, Method, conformal_rank};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Draws one pair: K rooms, probabilities a softmax of random logits, and the intended room drawn
/// from a softmax at another temperature (a miscalibrated scorer: the guarantee must not care).
fn draw_pair(rng: &mut ChaCha8Rng, k_max: usize, sharpness: f64) -> (Vec<f64>, usize) {
    let k = rng.random_range(2..=k_max);
    // Logits as sums of uniforms (close to normal without another dependency).
    let logits: Vec<f64> = (0..k)
        .map(|_| (0..4).map(|_| rng.random::<f64>()).sum::<f64>() - 2.0)
        .collect();
    let softmax = |t: f64| {
        let m = logits.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let e: Vec<f64> = logits.iter().map(|z| ((z - m) * t).exp()).collect();
        let s: f64 = e.iter().sum();
        e.into_iter().map(|x| x / s).collect::<Vec<f64>>()
    };
    let probs = softmax(sharpness);
    let truth = softmax(2.0);
    let u: f64 = rng.random();
    let mut acc = 0.0;
    let mut label = k - 1;
    for (j, p) in truth.iter().enumerate() {
        acc += p;
        if u < acc {
            label = j;
            break;
        }
    }
    (probs, label)
}

#[derive(Debug, Clone)]
struct Case {
    seed: u64,
    n: usize,
    alpha: f64,
    k_max: usize,
    sharpness: f64,
}

fn cases() -> impl Strategy<Value = Case> {
    (
        any::<u64>(),
        20usize..300,
        0.05f64..0.6,
        2usize..15,
        0.5f64..6.0,
    )
        .prop_map(|(seed, n, alpha, k_max, sharpness)| Case {
            seed,
            n,
            alpha,
            k_max,
            sharpness,
        })
}

const SPLITS: usize = 150;

/// Runs `check` on 12 cases drawn with the proptest seed `[seed; 32]`, each with its pool of
/// `case.n + TEST_PAIRS` pairs.
fn run_cases(seed: u8, check: impl Fn(&Case, &[Vec<f64>], &[usize]) -> Result<(), TestCaseError>) {
    let config = Config {
        cases: 12,
        failure_persistence: None,
        ..Config::default()
    };
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[seed; 32]);
    let mut runner = TestRunner::new_with_rng(config, rng);
    runner
        .run(&cases(), |case| {
            let mut rng = ChaCha8Rng::seed_from_u64(case.seed);
            let (probs, labels): (Vec<_>, Vec<_>) = (0..case.n + TEST_PAIRS)
                .map(|_| draw_pair(&mut rng, case.k_max, case.sharpness))
                .unzip();
            check(&case, &probs, &labels)
        })
        .unwrap();
}
const TEST_PAIRS: usize = 100;

/// Mean and standard error of coverage over random splits of one pool.
/// Mean and standard error over SPLITS random splits (seeded by `case.seed ^ salt`) of
/// `of_split`: the share of its test rows, given the predictor calibrated at `case.alpha` on
/// the split's calibration rows, that it counts. Calibration and prediction draw from the
/// splits' RNG, in order.
fn over_splits(
    method: Method,
    probs: &[Vec<f64>],
    labels: &[usize],
    case: &Case,
    salt: u64,
    mut counts: impl FnMut(&conformal::PredictionSet, usize) -> bool,
) -> (f64, f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(case.seed ^ salt);
    let mut idx: Vec<usize> = (0..probs.len()).collect();
    let mut shares = Vec::with_capacity(SPLITS);
    for _ in 0..SPLITS {
        idx.shuffle(&mut rng);
        let (cal, test) = idx.split_at(case.n);
        let cp: Vec<&[f64]> = cal.iter().map(|&i| probs[i].as_slice()).collect();
        let cl: Vec<usize> = cal.iter().map(|&i| labels[i]).collect();
        let pred = Calibration::fit(method, &cp, &cl, &mut rng)
            .expect("valid calibration pairs")
            .predictor(case.alpha)
            .expect("alpha in [0, 1]");
        let mut counted = 0usize;
        for &i in test {
            let set = pred.predict(&probs[i], &mut rng).expect("a valid row");
            counted += usize::from(counts(&set, labels[i]));
        }
        shares.push(counted as f64 / test.len() as f64);
    }
    let r = shares.len() as f64;
    let mean = shares.iter().sum::<f64>() / r;
    let var = shares.iter().map(|c| (c - mean).powi(2)).sum::<f64>() / (r - 1.0);
    (mean, (var / r).sqrt())
}

fn split_coverage(method: Method, probs: &[Vec<f64>], labels: &[usize], case: &Case) -> (f64, f64) {
    over_splits(method, probs, labels, case, 0x5eed, |set, label| {
        set.contains(label)
    })
}

#[test]
fn mean_coverage_lies_within_the_conformal_bounds() {
    run_cases(7, |case, probs, labels| {
        let k = conformal_rank(case.n, case.alpha).unwrap();
        let exact = k as f64 / (case.n + 1) as f64;
        let lower = 1.0 - case.alpha;
        let upper = 1.0 - case.alpha + 1.0 / (case.n + 1) as f64;
        let methods = [
            (Method::Lac, true),
            (Method::Aps { randomized: true }, true),
            (
                Method::Raps {
                    lambda: 0.02,
                    k_reg: 2,
                    randomized: true,
                },
                true,
            ),
            (Method::Aps { randomized: false }, false),
            (Method::LacPlus1, false),
        ];
        for (method, exactly_valid) in methods {
            let (mean, se) = split_coverage(method, probs, labels, case);
            let tol = 5.0 * se + 1e-9;
            prop_assert!(
                mean >= lower - tol,
                "{method:?} {case:?}: mean coverage {mean} below 1 - alpha = {lower} (tol {tol})"
            );
            if exactly_valid {
                prop_assert!(
                    mean <= upper + tol,
                    "{method:?} {case:?}: mean coverage {mean} above {upper} (tol {tol})"
                );
                prop_assert!(
                    (mean - exact).abs() <= tol,
                    "{method:?} {case:?}: mean coverage {mean}, expected k/(n+1) = {exact}"
                );
            }
        }
        Ok(())
    });
}

/// Leave-one-out over n + 1 pairs with distinct scores: calibrating on the other n and testing
/// the one left out covers it exactly k times (the identity behind the guarantee), for every
/// alpha. Non-randomised APS covers at least k times.
#[test]
fn leave_one_out_covers_exactly_k_times() {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let (probs, labels): (Vec<_>, Vec<_>) = (0..60).map(|_| draw_pair(&mut rng, 8, 3.0)).unzip();
    let n = probs.len() - 1;
    for step in 0..=20 {
        let alpha = step as f64 / 20.0;
        let k = conformal_rank(n, alpha).unwrap();
        for (method, exact) in [
            (Method::Lac, true),
            (Method::Aps { randomized: false }, false),
        ] {
            let mut covered = 0;
            for i in 0..probs.len() {
                let cp: Vec<&[f64]> = (0..probs.len())
                    .filter(|&j| j != i)
                    .map(|j| probs[j].as_slice())
                    .collect();
                let cl: Vec<usize> = (0..labels.len())
                    .filter(|&j| j != i)
                    .map(|j| labels[j])
                    .collect();
                let pred = Calibration::fit(method, &cp, &cl, &mut rng)
                    .unwrap()
                    .predictor(alpha)
                    .unwrap();
                covered += usize::from(
                    pred.predict(&probs[i], &mut rng)
                        .unwrap()
                        .contains(labels[i]),
                );
            }
            let expected = k.min(n + 1);
            if exact {
                assert_eq!(covered, expected, "{method:?} alpha {alpha}");
            } else {
                assert!(
                    covered >= expected,
                    "{method:?} alpha {alpha}: {covered} < {expected}"
                );
            }
        }
    }
}

/// The mean over random splits of the unassisted error (the agent acts alone on a wrong room)
/// of [`Method::AskWhenUnsure`] at `case.alpha`, with its standard error, and the mean help
/// rate.
fn split_unassisted_error(probs: &[Vec<f64>], labels: &[usize], case: &Case) -> (f64, f64, f64) {
    let method = Method::AskWhenUnsure { offer_alpha: 0.1 };
    let (mean, se) = over_splits(
        method,
        probs,
        labels,
        case,
        0xa5c,
        |set, label| matches!(set.rooms(), [room] if *room != label),
    );
    let (help, _) = over_splits(method, probs, labels, case, 0xa5c, |set, _| {
        // It acts on one room or asks with at least two (the floors have two or more).
        assert!(!set.is_empty(), "an empty set");
        set.len() != 1
    });
    (mean, se, help)
}

/// Conformal risk control: over exchangeable splits the unassisted error of
/// [`Method::AskWhenUnsure`] stays at most alpha (its bound), on scorers of every sharpness; and
/// it does not buy that by always asking when the scorer is good enough not to need it.
#[test]
fn ask_when_unsure_keeps_the_unassisted_error_under_alpha() {
    run_cases(11, |case, probs, labels| {
        let (mean, se, help) = split_unassisted_error(probs, labels, case);
        let tol = 5.0 * se + 1e-9;
        prop_assert!(
            mean <= case.alpha + tol,
            "{case:?}: mean unassisted error {mean} above alpha (tol {tol}), help {help}"
        );
        // The error of never asking, the No Help baseline: when it is already within
        // alpha, the threshold lets the agent act on most instructions.
        let no_help = probs
            .iter()
            .zip(labels)
            .filter(|(p, l)| {
                let top = (0..p.len())
                    .max_by(|&a, &b| p[a].total_cmp(&p[b]).then(b.cmp(&a)))
                    .unwrap();
                top != **l
            })
            .count() as f64
            / probs.len() as f64;
        if no_help < case.alpha * 0.5 {
            prop_assert!(
                help < 0.5,
                "{case:?}: help {help} with No Help error {no_help}"
            );
        }
        Ok(())
    });
}

/// The threshold of [`Method::AskWhenUnsure`] is, by brute force over every candidate, the
/// smallest t whose risk bound (n / (n + 1)) R_n(t) + 1 / (n + 1) is at most alpha, where
/// R_n(t) is the share of calibration pairs whose top room is wrong with probability above t.
#[test]
fn ask_when_unsure_threshold_is_the_smallest_with_a_bound_under_alpha() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let (probs, labels): (Vec<_>, Vec<_>) = (0..80).map(|_| draw_pair(&mut rng, 6, 2.0)).unzip();
    let n = probs.len() as f64;
    let cal = Calibration::fit(
        Method::AskWhenUnsure { offer_alpha: 0.1 },
        &probs,
        &labels,
        &mut rng,
    )
    .unwrap();
    let top = |p: &[f64]| {
        (0..p.len())
            .max_by(|&a, &b| p[a].total_cmp(&p[b]).then(b.cmp(&a)))
            .unwrap()
    };
    let bound = |t: f64| {
        let losses = probs
            .iter()
            .zip(&labels)
            .filter(|(p, l)| {
                let j = top(p);
                j != **l && p[j] > t
            })
            .count() as f64;
        (n / (n + 1.0)) * (losses / n) + 1.0 / (n + 1.0)
    };
    // Candidates: every top probability and 0 (the loss only changes there).
    let mut candidates: Vec<f64> = probs.iter().map(|p| p[top(p)]).collect();
    candidates.push(0.0);
    candidates.sort_by(f64::total_cmp);
    for step in 1..20 {
        let alpha = step as f64 / 20.0;
        let t = cal.quantile(alpha).unwrap().qhat;
        let smallest = candidates.iter().copied().find(|&c| bound(c) <= alpha);
        match smallest {
            Some(c) => assert_eq!(t, c, "alpha {alpha}"),
            None => assert_eq!(t, f64::INFINITY, "alpha {alpha}"),
        }
    }
}
