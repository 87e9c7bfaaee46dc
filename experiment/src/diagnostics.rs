//! Coverage diagnostics of the episodes' method: its fixed-split coverage against seeded random
//! re-splits of the floors and of the pairs, and coverage by room type and by set size. They
//! show that the fixed split's coverage is one draw of many.

use std::collections::BTreeMap;

use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use agent::conformal::{
    Calibration, ConformalError, Method, SetMetrics, SizeBucket, SplitConfig, coverage_by_group,
    coverage_by_set_size, coverage_over_splits,
};
use agent::describe::Setting;

use crate::ExperimentError;
use crate::config::ExperimentConfig;
use crate::journal::FloorRecord;
use crate::results::*;

/// Coverage diagnostics of one conformal method at one alpha: how far the fixed split's
/// coverage is from its mean over random re-splits (pairs are clustered by floor, so the fixed
/// split is one draw of many), and where the sets cover (by room type, by set size).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Diagnostics {
    /// The method (`episodes.method`).
    pub method: String,
    /// The error rate (the results' `alpha`).
    pub alpha: f64,
    /// Re-splits of each kind asked for (`conformal.resplits`; 0: none were run).
    pub resplits: usize,
    /// Per setting, by name.
    pub settings: BTreeMap<String, SettingDiagnostics>,
}

/// The diagnostics of one setting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SettingDiagnostics {
    /// Calibration pairs of the fixed split.
    pub calibration_pairs: usize,
    /// Test pairs of the fixed split.
    pub test_pairs: usize,
    /// Coverage on the fixed split's test floors (as in the per-method results).
    pub fixed_coverage: f64,
    /// Coverage over random re-splits of the pooled calibration and test floors into halves
    /// of the real split's floor counts; absent when re-splits are disabled.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub floor_resplits: Option<FloorResplits>,
    /// Coverage over random re-splits of the pooled pairs (calibration pairs as many as in the
    /// real split), ignoring floors; absent when re-splits are disabled.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pair_resplits: Option<PairResplits>,
    /// Coverage on the fixed split's test pairs by the intended room's type code.
    pub by_room_type: BTreeMap<String, GroupStat>,
    /// Coverage on the fixed split's test pairs by set size (sizes 0, 1, 2, 3, 4-5, 6-10, 11+).
    pub by_set_size: Vec<SizeStat>,
}

/// Coverage over re-splits of the floors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FloorResplits {
    /// Re-splits evaluated.
    pub repeats: usize,
    /// Floors calibrated on in each re-split (the real split's calibration floors).
    pub calibration_floors: usize,
    /// Floors tested on in each re-split (the real split's test floors).
    pub test_floors: usize,
    /// Mean coverage.
    pub mean: f64,
    /// Sample standard deviation of the coverage (divisor repeats - 1; 0 for one re-split).
    pub sd: f64,
    /// Smallest coverage.
    pub min: f64,
    /// Largest coverage.
    pub max: f64,
}

/// Coverage over re-splits of the pairs (`conformal::coverage_over_splits`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairResplits {
    /// Re-splits evaluated.
    pub repeats: usize,
    /// Calibration pairs in each re-split.
    pub n_calib: usize,
    /// Test pairs in each re-split.
    pub n_test: usize,
    /// Mean coverage.
    pub mean: f64,
    /// Sample variance of the coverage.
    pub variance: f64,
    /// Its square root.
    pub sd: f64,
    /// Smallest coverage.
    pub min: f64,
    /// Largest coverage.
    pub max: f64,
    /// The variance theory predicts for exchangeable pairs (Beta of the calibration draw plus
    /// the binomial noise of the test pairs).
    pub expected_variance: f64,
    /// Its square root.
    pub expected_sd: f64,
}

/// Coverage of one group of test pairs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroupStat {
    /// Test pairs in the group.
    pub n: usize,
    /// Share whose set holds the intended room.
    pub coverage: f64,
    /// Mean set size.
    pub avg_set_size: f64,
}

/// Coverage of the test sets whose size lies in one range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SizeStat {
    /// Smallest size of the range.
    pub min_size: usize,
    /// Largest size of the range (`null`: no upper end).
    pub max_size: Option<usize>,
    /// Test sets of these sizes.
    pub n: usize,
    /// Their coverage (`null` when there are none).
    pub coverage: Option<f64>,
}

/// One floor's rows of one setting: probabilities, intended rooms and their type codes.
#[derive(Debug, Default)]
struct FloorRows {
    probs: Vec<Vec<f64>>,
    labels: Vec<usize>,
    types: Vec<String>,
}

fn floor_rows(rec: &FloorRecord, setting: Setting) -> FloorRows {
    let mut out = FloorRows::default();
    for row in rec.rows.iter().filter(|r| r.setting == setting) {
        out.probs.push(row.probs_f64());
        out.labels.push(row.room);
        out.types.push(
            rec.labels
                .get(row.room)
                .cloned()
                .unwrap_or_else(|| "unknown".into()),
        );
    }
    out
}

/// The rows of many floors, in order, as one list.
fn flatten(floors: &[FloorRows]) -> (Vec<&[f64]>, Vec<usize>) {
    let probs = floors
        .iter()
        .flat_map(|f| f.probs.iter().map(Vec::as_slice))
        .collect();
    let labels = floors
        .iter()
        .flat_map(|f| f.labels.iter().copied())
        .collect();
    (probs, labels)
}

/// Mean, sample standard deviation, min and max of a non-empty list.
fn spread(xs: &[f64]) -> (f64, f64, f64, f64) {
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let sd = if xs.len() > 1 {
        (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        0.0
    };
    let min = xs.iter().copied().fold(f64::INFINITY, f64::min);
    let max = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (mean, sd, min, max)
}

/// Coverage over `repeats` random re-splits of `floors` into `n_cal` calibration floors and
/// the rest as test floors. Every shuffle, fit and randomised draw comes from `rng`, in order.
/// A re-split whose calibration or test half has no pair is skipped; `None` when none is left.
fn floor_resplits(
    method: Method,
    alpha: f64,
    floors: &[FloorRows],
    n_cal: usize,
    repeats: usize,
    rng: &mut ChaCha8Rng,
) -> Result<Option<FloorResplits>, ConformalError> {
    if repeats == 0 || n_cal == 0 || n_cal >= floors.len() {
        return Ok(None);
    }
    let mut idx: Vec<usize> = (0..floors.len()).collect();
    let mut per_split = Vec::with_capacity(repeats);
    for _ in 0..repeats {
        idx.shuffle(rng);
        let (cal, test) = idx.split_at(n_cal);
        let cal_probs: Vec<&[f64]> = cal
            .iter()
            .flat_map(|&f| floors[f].probs.iter().map(Vec::as_slice))
            .collect();
        let cal_labels: Vec<usize> = cal
            .iter()
            .flat_map(|&f| floors[f].labels.iter().copied())
            .collect();
        let n_test: usize = test.iter().map(|&f| floors[f].labels.len()).sum();
        if cal_probs.is_empty() || n_test == 0 {
            continue;
        }
        let predictor = Calibration::fit(method, &cal_probs, &cal_labels, rng)?.predictor(alpha)?;
        let mut covered = 0usize;
        for &f in test {
            for (p, &label) in floors[f].probs.iter().zip(&floors[f].labels) {
                covered += usize::from(predictor.predict(p, rng)?.contains(label));
            }
        }
        per_split.push(covered as f64 / n_test as f64);
    }
    if per_split.is_empty() {
        return Ok(None);
    }
    let (mean, sd, min, max) = spread(&per_split);
    Ok(Some(FloorResplits {
        repeats: per_split.len(),
        calibration_floors: n_cal,
        test_floors: floors.len() - n_cal,
        mean,
        sd,
        min,
        max,
    }))
}

/// The coverage diagnostics of the episodes' method at `alpha`, per setting: the fixed split
/// (the sets of the per-method results, drawn from the same seeded RNG), re-splits of the
/// floors and of the pairs, and coverage by room type and by set size. A pure function of the
/// sorted records, the calibration and the seed.
pub(crate) fn diagnostics(
    config: &ExperimentConfig,
    calibration: &CalibrationFile,
    cal: &[&FloorRecord],
    test: &[&FloorRecord],
    alpha: f64,
) -> Result<Diagnostics, ExperimentError> {
    let method = config.conformal.method(&config.episodes.method)?;
    let name = method.name();
    let repeats = config.conformal.resplits;
    let mut settings = BTreeMap::new();
    for &setting in &config.settings {
        // Calibration floors, then test floors, each in key order.
        let n_cal_floors = cal.len();
        let pooled: Vec<FloorRows> = cal
            .iter()
            .chain(test)
            .map(|r| floor_rows(r, setting))
            .collect();
        let (cal_floors, test_floors) = pooled.split_at(n_cal_floors);
        let (cal_probs, _) = flatten(cal_floors);
        let (test_probs, test_labels) = flatten(test_floors);
        let test_types: Vec<&str> = test_floors
            .iter()
            .flat_map(|f| f.types.iter().map(String::as_str))
            .collect();
        // The fixed split: the same sets as the per-method results (one draw per test row, in
        // order, from the sweep's RNG).
        let predictor = calibration.calibration(setting, method)?.predictor(alpha)?;
        let mut rng = rng_for(config.seed, "sweep", name, setting);
        let sets = predictor.predict_all(&test_probs, &mut rng)?;
        let fixed = SetMetrics::from_sets(&sets, &test_labels)?;
        let by_room_type = coverage_by_group(&sets, &test_labels, &test_types)?
            .into_iter()
            .map(|(t, g)| {
                (
                    t.to_string(),
                    GroupStat {
                        n: g.n,
                        coverage: g.coverage,
                        avg_set_size: g.avg_set_size,
                    },
                )
            })
            .collect();
        let by_set_size =
            coverage_by_set_size(&sets, &test_labels, &SizeBucket::default_buckets())?
                .into_iter()
                .map(|s| SizeStat {
                    min_size: s.bucket.min,
                    max_size: s.bucket.max,
                    n: s.n,
                    coverage: s.coverage,
                })
                .collect();
        // Re-splits of the floors.
        let mut rng = rng_for(config.seed, "floor-resplits", name, setting);
        let floor_resplits =
            floor_resplits(method, alpha, &pooled, n_cal_floors, repeats, &mut rng)?;
        // Re-splits of the pairs, as many calibration pairs as the fixed split has.
        let pair_resplits = if repeats == 0 || cal_probs.is_empty() || test_probs.is_empty() {
            None
        } else {
            let (probs, labels) = flatten(&pooled);
            let split = coverage_over_splits(
                method,
                &probs,
                &labels,
                SplitConfig {
                    n_calib: cal_probs.len(),
                    repeats,
                    alpha,
                    seed: seed_for(config.seed, "pair-resplits", name, setting),
                },
            )?;
            Some(PairResplits {
                repeats: split.repeats,
                n_calib: split.n_calib,
                n_test: split.n_test,
                mean: split.mean,
                variance: split.variance,
                sd: split.variance.sqrt(),
                min: split.min,
                max: split.max,
                expected_variance: split.expected_variance,
                expected_sd: split.expected_variance.sqrt(),
            })
        };
        settings.insert(
            setting.name().to_string(),
            SettingDiagnostics {
                calibration_pairs: cal_probs.len(),
                test_pairs: test_probs.len(),
                fixed_coverage: fixed.coverage(),
                floor_resplits,
                pair_resplits,
                by_room_type,
                by_set_size,
            },
        );
    }
    Ok(Diagnostics {
        method: name.to_string(),
        alpha,
        resplits: repeats,
        settings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `count` floors of 4 rooms, one row per room, the intended room the most likely.
    fn floors(count: usize) -> Vec<FloorRows> {
        (0..count)
            .map(|f| {
                let mut out = FloorRows::default();
                for room in 0..4 {
                    let top = 0.4 + 0.05 * ((f + room) % 7) as f64;
                    let rest = (1.0 - top) / 3.0;
                    let p: Vec<f64> = (0..4).map(|j| if j == room { top } else { rest }).collect();
                    out.probs.push(p);
                    out.labels.push(room);
                    out.types.push("b".into());
                }
                out
            })
            .collect()
    }

    #[test]
    fn floor_resplits_are_seeded_and_can_be_disabled() {
        let fl = floors(10);
        let run = |seed: u64, repeats: usize| {
            let mut rng = rng_for(seed, "floor-resplits", "lac", Setting::Brief);
            floor_resplits(Method::Lac, 0.1, &fl, 5, repeats, &mut rng).unwrap()
        };
        let a = run(0, 30).unwrap();
        assert_eq!(Some(&a), run(0, 30).as_ref());
        assert_eq!((a.repeats, a.calibration_floors, a.test_floors), (30, 5, 5));
        assert!(a.min <= a.mean && a.mean <= a.max && a.sd >= 0.0, "{a:?}");
        assert!(run(0, 0).is_none());
        let mut rng = rng_for(0, "floor-resplits", "lac", Setting::Brief);
        assert!(
            floor_resplits(Method::Lac, 0.1, &fl, 10, 5, &mut rng)
                .unwrap()
                .is_none()
        );
        assert_eq!(spread(&[1.0, 3.0]), (2.0, 2f64.sqrt(), 1.0, 3.0));
    }
}
