//! The alpha sweep: metrics at every error rate of a grid, the curves of the paper's Fig. 3
//! (success against normalized set size, success against help rate).
//!
//! Work is shared across alphas: the calibration scores are sorted once (q_hat at any alpha is
//! a lookup), each test row is ranked once (its statistics never decrease with rank), and at
//! each alpha a row's set size is a binary search, so a sweep costs
//! O(T K log K + A T log K) for T rows of K rooms and A alphas, without building the sets.

use rand::Rng;

use crate::calibrate::Quantile;
use crate::methods::{Calibration, Method, RankedRow, ask_size, draw_u};
use crate::metrics::{SetMetrics, SetTally};
use crate::{ConformalError, check_alpha, check_lengths, validate_pair};

/// Default step of the alpha grid.
pub const DEFAULT_ALPHA_STEP: f64 = 0.01;

/// The grid 0, step, 2 step, ..., 1 (`1 / step` must be a whole number within 1e-9); points are
/// i / count, so 0.01 gives exactly the decimals 0.00 to 1.00 as f64 parses them.
pub fn alpha_grid(step: f64) -> Result<Vec<f64>, ConformalError> {
    let bad = || ConformalError::InvalidParameter {
        name: "alpha step",
        reason: format!("must divide 1 into a whole number of steps, got {step}"),
    };
    if !(step > 0.0 && step <= 1.0) {
        return Err(bad());
    }
    let count = (1.0 / step).round();
    if (count * step - 1.0).abs() > 1e-9 || count > 1e7 {
        return Err(bad());
    }
    let count = count as usize;
    Ok((0..=count).map(|i| i as f64 / count as f64).collect())
}

/// The metrics at one alpha.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepPoint {
    /// The error rate.
    pub alpha: f64,
    /// Its q_hat.
    pub quantile: Quantile,
    /// Metrics of the test sets at this alpha.
    pub metrics: SetMetrics,
}

/// Metrics of `calibration`'s sets on labelled test rows at each alpha, in the given order.
/// Randomised methods draw one uniform per test row (in order) and keep it for every alpha,
/// so sets grow monotonically with 1 - alpha as they would for one person asking repeatedly.
pub fn sweep<P: AsRef<[f64]>, G: Rng + ?Sized>(
    calibration: &Calibration,
    test_probs: &[P],
    test_labels: &[usize],
    alphas: &[f64],
    rng: &mut G,
) -> Result<Vec<SweepPoint>, ConformalError> {
    check_lengths("test labels", test_probs.len(), test_labels.len())?;
    if test_probs.is_empty() {
        return Err(ConformalError::NoRows { what: "test" });
    }
    for &a in alphas {
        check_alpha(a)?;
    }
    let method = calibration.method();
    let rows = test_probs
        .iter()
        .zip(test_labels)
        .enumerate()
        .map(|(i, (p, &label))| {
            let p = p.as_ref();
            validate_pair(i, p, label)?;
            let u = draw_u(&method, rng);
            let row = RankedRow::new(&method, p, u);
            let rank = row.rank_of(label);
            Ok((row, rank))
        })
        .collect::<Result<Vec<_>, ConformalError>>()?;
    alphas
        .iter()
        .map(|&alpha| {
            let quantile = calibration.quantile(alpha)?;
            let offer = calibration.offer_quantile()?;
            let mut acc = SetTally::default();
            for (i, (row, rank)) in rows.iter().enumerate() {
                let top = test_probs[i].as_ref()[row.order[0]];
                let size = set_size(&method, row, top, quantile.qhat, offer.map(|o| o.qhat));
                acc.add(size, row.len(), *rank < size);
            }
            Ok(SweepPoint {
                alpha,
                quantile,
                metrics: acc.finish("test")?,
            })
        })
        .collect()
}

/// The size of `method`'s set of a ranked row (LAC's, APS's prefix with its adjustment, or
/// [`Method::AskWhenUnsure`]'s: one room or the offered set of `offer`), whose top room has
/// probability `top`; the same sets as [`crate::Predictor::predict`] forms.
pub(crate) fn set_size(
    method: &Method,
    row: &RankedRow,
    top: f64,
    q: f64,
    offer: Option<f64>,
) -> usize {
    match (method, offer) {
        (Method::AskWhenUnsure { .. }, Some(o)) => ask_size(top, q, row, o),
        _ => method.adjust_size(row.prefix_len(q), row.len()),
    }
}

/// Labelled rows scored and ranked once by a deterministic method, so that many splits of them
/// into calibration and test rows (re-splits) cost a selection and a binary search per row
/// instead of a calibration and a set per row. The metrics are those of
/// [`Calibration::fit`] on the calibration rows and the predictor's sets on the test rows, to
/// the bit: the same scores, the same k-th smallest, the same set sizes.
#[derive(Debug, Clone)]
pub struct PreparedPairs {
    method: Method,
    scores: Vec<f64>,
    offer_scores: Option<Vec<f64>>,
    /// Per row: its ranking, the rank of its label and its top room's probability.
    rows: Vec<(RankedRow, usize, f64)>,
}

impl PreparedPairs {
    /// Scores and ranks every pair; `None` for a randomised method, whose draws depend on the
    /// split.
    ///
    /// # Errors
    ///
    /// As [`crate::nonconformity_scores`].
    pub fn new<P: AsRef<[f64]>>(
        method: Method,
        probs: &[P],
        labels: &[usize],
    ) -> Result<Option<Self>, ConformalError> {
        if method.is_randomized() {
            return Ok(None);
        }
        // Deterministic methods draw nothing: any RNG serves.
        let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(0);
        let scores = crate::nonconformity_scores(&method, probs, labels, &mut rng)?;
        let offer_scores = if method.offers_a_set() {
            Some(crate::nonconformity_scores(
                &Method::LacPlus1,
                probs,
                labels,
                &mut rng,
            )?)
        } else {
            None
        };
        let rows = probs
            .iter()
            .zip(labels)
            .map(|(p, &label)| {
                let p = p.as_ref();
                let row = RankedRow::new(&method, p, 0.0);
                let rank = row.rank_of(label);
                let top = p[row.order[0]];
                (row, rank, top)
            })
            .collect();
        Ok(Some(Self {
            method,
            scores,
            offer_scores,
            rows,
        }))
    }

    /// Number of pairs.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether there are no pairs (never: calibration needs at least one).
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// The metrics on the pairs `test` of the method calibrated at `alpha` on the pairs `cal`
    /// (indices into the pairs given to [`PreparedPairs::new`]).
    ///
    /// # Errors
    ///
    /// No calibration or no test pairs, alpha out of range.
    pub fn metrics(
        &self,
        cal: &[usize],
        test: &[usize],
        alpha: f64,
    ) -> Result<SetMetrics, ConformalError> {
        let (q, offer) = self.thresholds(cal, alpha)?;
        let mut acc = SetTally::default();
        for &i in test {
            let (row, rank, top) = &self.rows[i];
            let size = set_size(&self.method, row, *top, q, offer);
            acc.add(size, row.len(), *rank < size);
        }
        acc.finish("test")
    }

    /// The q_hat (and, for a method that offers a set, the offered sets' q_hat) at `alpha` of
    /// the pairs `cal`.
    fn thresholds(&self, cal: &[usize], alpha: f64) -> Result<(f64, Option<f64>), ConformalError> {
        let pick = |scores: &[f64]| -> Vec<f64> { cal.iter().map(|&i| scores[i]).collect() };
        let q = crate::quantile_in_place(&mut pick(&self.scores), alpha)?.qhat;
        let offer = match (&self.offer_scores, self.method) {
            (Some(o), Method::AskWhenUnsure { offer_alpha }) => {
                Some(crate::quantile_in_place(&mut pick(o), offer_alpha)?.qhat)
            }
            _ => None,
        };
        Ok((q, offer))
    }

    /// The metrics on the pairs `test` of the method calibrated at `alpha` by group on the
    /// pairs `cal` (`groups[i]` is pair i's group, a dense index): a group with at least
    /// `min_group_size` pairs in `cal` has its own q_hat, the others the q_hat of every pair of
    /// `cal`. The same sets as [`crate::GroupCalibration::fit`] on the calibration pairs and
    /// its predictor's on the test pairs, to the bit.
    ///
    /// # Errors
    ///
    /// No calibration or no test pairs, `groups` not one per pair, alpha out of range.
    pub fn group_metrics(
        &self,
        cal: &[usize],
        test: &[usize],
        groups: &[usize],
        alpha: f64,
        min_group_size: usize,
    ) -> Result<SetMetrics, ConformalError> {
        check_lengths("pair groups", self.rows.len(), groups.len())?;
        let marginal = self.thresholds(cal, alpha)?;
        let n_groups = groups.iter().max().map_or(0, |&g| g + 1);
        let mut members: Vec<Vec<usize>> = vec![Vec::new(); n_groups];
        for &i in cal {
            members[groups[i]].push(i);
        }
        let own = members
            .iter()
            .map(|m| {
                if m.len() >= min_group_size.max(1) {
                    self.thresholds(m, alpha)
                } else {
                    Ok(marginal)
                }
            })
            .collect::<Result<Vec<_>, ConformalError>>()?;
        let mut acc = SetTally::default();
        for &i in test {
            let (row, rank, top) = &self.rows[i];
            let (q, offer) = own[groups[i]];
            let size = set_size(&self.method, row, *top, q, offer);
            acc.add(size, row.len(), *rank < size);
        }
        acc.finish("test")
    }

    /// Every pair's non-conformity score, in the order the pairs were given.
    pub fn scores(&self) -> &[f64] {
        &self.scores
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::methods::Method;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn grid_has_exact_decimals() {
        let g = alpha_grid(0.01).unwrap();
        assert_eq!(g.len(), 101);
        assert_eq!(g[0], 0.0);
        assert_eq!(g[10], 0.1);
        assert_eq!(g[7], 0.07);
        assert_eq!(g[100], 1.0);
        assert_eq!(alpha_grid(0.25).unwrap(), vec![0.0, 0.25, 0.5, 0.75, 1.0]);
        assert!(alpha_grid(0.3).is_err());
        assert!(alpha_grid(0.0).is_err());
    }

    fn data(seed: u64, rows: usize) -> (Vec<Vec<f64>>, Vec<usize>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut probs = Vec::new();
        let mut labels = Vec::new();
        for _ in 0..rows {
            let k = rng.random_range(2..9);
            let raw: Vec<f64> = (0..k).map(|_| rng.random::<f64>().powi(2)).collect();
            let s: f64 = raw.iter().sum();
            probs.push(raw.iter().map(|x| x / s).collect());
            labels.push(rng.random_range(0..k));
        }
        (probs, labels)
    }

    #[test]
    fn prepared_pairs_equal_calibrating_and_predicting() {
        let (probs, labels) = data(3, 120);
        let cal: Vec<usize> = (0..120).filter(|i| i % 3 != 0).collect();
        let test: Vec<usize> = (0..120).filter(|i| i % 3 == 0).collect();
        for method in [
            Method::Lac,
            Method::LacPlus1,
            Method::LacNonEmpty,
            Method::Aps { randomized: false },
            Method::Raps {
                lambda: 0.05,
                k_reg: 1,
                randomized: false,
            },
            Method::AskWhenUnsure { offer_alpha: 0.2 },
        ] {
            let prepared = PreparedPairs::new(method, &probs, &labels)
                .unwrap()
                .expect("a deterministic method");
            let cp: Vec<&[f64]> = cal.iter().map(|&i| probs[i].as_slice()).collect();
            let cl: Vec<usize> = cal.iter().map(|&i| labels[i]).collect();
            let calibration =
                Calibration::fit(method, &cp, &cl, &mut ChaCha8Rng::seed_from_u64(0)).unwrap();
            for alpha in [0.0, 0.05, 0.1, 0.3, 0.7, 1.0] {
                let sets = calibration
                    .predictor(alpha)
                    .unwrap()
                    .predict_all(
                        &test
                            .iter()
                            .map(|&i| probs[i].as_slice())
                            .collect::<Vec<_>>(),
                        &mut ChaCha8Rng::seed_from_u64(0),
                    )
                    .unwrap();
                let tl: Vec<usize> = test.iter().map(|&i| labels[i]).collect();
                let direct = SetMetrics::from_sets(&sets, &tl).unwrap();
                assert_eq!(
                    prepared.metrics(&cal, &test, alpha).unwrap(),
                    direct,
                    "{method:?} at {alpha}"
                );
            }
        }
        assert!(
            PreparedPairs::new(Method::Aps { randomized: true }, &probs, &labels)
                .unwrap()
                .is_none()
        );
    }

    #[test]
    fn sweep_equals_building_the_sets() {
        let (cp, cl) = data(1, 60);
        let (tp, tl) = data(2, 40);
        let alphas = alpha_grid(0.05).unwrap();
        for method in [
            Method::Lac,
            Method::LacPlus1,
            Method::LacNonEmpty,
            Method::Aps { randomized: false },
            Method::Aps { randomized: true },
            Method::Raps {
                lambda: 0.05,
                k_reg: 1,
                randomized: false,
            },
            Method::Raps {
                lambda: 0.05,
                k_reg: 2,
                randomized: true,
            },
            Method::AskWhenUnsure { offer_alpha: 0.2 },
        ] {
            let cal =
                Calibration::fit(method, &cp, &cl, &mut ChaCha8Rng::seed_from_u64(5)).unwrap();
            let points = sweep(&cal, &tp, &tl, &alphas, &mut ChaCha8Rng::seed_from_u64(9)).unwrap();
            for point in &points {
                // The same draws: predict_all draws one uniform per row in order, as the sweep.
                let sets = cal
                    .predictor(point.alpha)
                    .unwrap()
                    .predict_all(&tp, &mut ChaCha8Rng::seed_from_u64(9))
                    .unwrap();
                let direct = SetMetrics::from_sets(&sets, &tl).unwrap();
                assert_eq!(point.metrics.n, direct.n);
                assert_eq!(
                    point.metrics.success_rate, direct.success_rate,
                    "{method:?}"
                );
                assert_eq!(point.metrics.help_rate, direct.help_rate, "{method:?}");
                assert_eq!(point.metrics.empty_rate, direct.empty_rate, "{method:?}");
                assert_eq!(
                    point.metrics.unassisted_error_rate, direct.unassisted_error_rate,
                    "{method:?}"
                );
                assert_eq!(
                    point.metrics.avg_set_size, direct.avg_set_size,
                    "{method:?}"
                );
                assert!(
                    (point.metrics.avg_normalized_set_size - direct.avg_normalized_set_size).abs()
                        < 1e-12
                );
            }
            // Sets shrink as alpha grows.
            for w in points.windows(2) {
                assert!(w[1].metrics.avg_set_size <= w[0].metrics.avg_set_size);
            }
            if let Method::AskWhenUnsure { .. } = method {
                // alpha = 0 always asks; alpha = 1 never does (and acts on the top room).
                assert_eq!(points[0].metrics.help_rate, 1.0);
                assert_eq!(points.last().map(|p| p.metrics.help_rate), Some(0.0));
            } else {
                // alpha = 0 is the full set (k = n + 1) with perfect success.
                assert_eq!(points[0].metrics.success_rate, 1.0);
            }
        }
    }
}
