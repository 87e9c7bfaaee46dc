//! The paper's metrics (success, help rate, set sizes) and diagnostics beyond it: coverage by
//! room type, coverage by set size, and the spread of coverage over calibration draws.
//!
//! Definitions, per description (one accounting for the curves, the episodes, the summary and
//! `swpc conformal`):
//! - *success*: the intended room is in the set (the person picks it when the set has several
//!   rooms); for a single answer, it is the intended room. For sets this is coverage, the
//!   quantity of the guarantee. An empty set names no room, so it is never a success.
//! - *help*: the agent asks the person anything, that is whenever the set does not hold exactly
//!   one room. A set of several rooms leads to "which of these?"; an empty set to an open
//!   question, which is help too. The empty sets are also reported on their own, as the
//!   *empty rate*.
//! - *set size* and *normalized set size* (size / K, since K differs from floor to floor).
//! - *unassisted error*: the agent acts alone (a set of one room) on the wrong room, the loss
//!   that [`Method::AskWhenUnsure`] controls.

use std::collections::BTreeMap;

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

use crate::calibrate::conformal_rank;
use crate::methods::{Calibration, Method};
use crate::sweep::PreparedPairs;
use crate::{ConformalError, Decision, PredictionSet, check_alpha, check_lengths, validate_pair};

/// Rates and averages over a batch of descriptions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SetMetrics {
    /// Number of descriptions.
    pub n: usize,
    /// Share of descriptions whose set (or single answer) holds the intended room; equal to
    /// coverage.
    pub success_rate: f64,
    /// Share of descriptions on which the agent asks: the set is empty or has more than one
    /// room.
    pub help_rate: f64,
    /// Share of empty sets (help without success: the agent asks an open question).
    pub empty_rate: f64,
    /// Share of descriptions on which the agent acts alone on the wrong room (a set of one
    /// room that is not the intended one).
    pub unassisted_error_rate: f64,
    /// Mean number of rooms in the set.
    pub avg_set_size: f64,
    /// Mean of set size / number of rooms of the floor.
    pub avg_normalized_set_size: f64,
}

impl SetMetrics {
    /// The metrics of `sets` against the intended rooms `labels`.
    pub fn from_sets(sets: &[PredictionSet], labels: &[usize]) -> Result<Self, ConformalError> {
        check_lengths("labels", sets.len(), labels.len())?;
        let mut acc = SetTally::default();
        for (set, &label) in sets.iter().zip(labels) {
            acc.add(set.len(), set.num_rooms(), set.contains(label));
        }
        acc.finish("test")
    }

    /// The metrics of decisions (of any method, baselines included); `num_rooms[i]` is K of
    /// description i's floor.
    pub fn from_decisions(
        decisions: &[Decision],
        labels: &[usize],
        num_rooms: &[usize],
    ) -> Result<Self, ConformalError> {
        check_lengths("labels", decisions.len(), labels.len())?;
        check_lengths("room counts", decisions.len(), num_rooms.len())?;
        let mut acc = SetTally::default();
        for ((d, &label), &k) in decisions.iter().zip(labels).zip(num_rooms) {
            if k == 0 {
                return Err(ConformalError::InvalidParameter {
                    name: "room count",
                    reason: "a floor needs at least one room".into(),
                });
            }
            acc.add_decision(d, k, label);
        }
        acc.finish("test")
    }

    /// Coverage: the share of sets that hold the intended room (the success rate).
    pub fn coverage(&self) -> f64 {
        self.success_rate
    }

    /// The rates that need no label.
    pub fn sizes(&self) -> SetSizes {
        SetSizes {
            n: self.n,
            help_rate: self.help_rate,
            empty_rate: self.empty_rate,
            avg_set_size: self.avg_set_size,
            avg_normalized_set_size: self.avg_normalized_set_size,
        }
    }
}

/// The rates of [`SetMetrics`] that need no intended room, for unlabelled sets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SetSizes {
    /// Number of sets.
    pub n: usize,
    /// Share of sets on which the agent asks (empty, or more than one room).
    pub help_rate: f64,
    /// Share of empty sets.
    pub empty_rate: f64,
    /// Mean number of rooms in the set.
    pub avg_set_size: f64,
    /// Mean of set size / number of rooms of the floor.
    pub avg_normalized_set_size: f64,
}

impl SetSizes {
    /// The rates of `sets`, by the same accounting as [`SetMetrics::from_sets`].
    pub fn of(sets: &[PredictionSet]) -> Result<Self, ConformalError> {
        let mut acc = SetTally::default();
        for set in sets {
            acc.add(set.len(), set.num_rooms(), false);
        }
        acc.finish("test").map(|m| m.sizes())
    }
}

/// Running sums behind [`SetMetrics`]: the one accounting of sets, public so that a caller
/// can tally sets batch by batch (a floor at a time) and merge the tallies.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SetTally {
    /// Sets tallied.
    pub n: usize,
    /// Sets (or single answers) that held the intended room.
    pub successes: usize,
    /// Sets on which the agent asks: empty, or more than one room.
    pub helps: usize,
    /// Empty sets.
    pub empties: usize,
    /// Sets of one room that is not the intended one (the agent acts alone, wrongly).
    pub wrong_alone: usize,
    /// The sum of the set sizes.
    pub size_sum: usize,
    /// The sum of set size / number of rooms of the floor.
    pub normalized_sum: f64,
}

impl SetTally {
    /// Adds one set of `size` rooms out of `num_rooms`, which holds the intended room or not.
    pub fn add(&mut self, size: usize, num_rooms: usize, success: bool) {
        self.n += 1;
        self.successes += usize::from(success);
        // Anything but a single room makes the agent ask: "which of these?" or an open question.
        self.helps += usize::from(size != 1);
        self.empties += usize::from(size == 0);
        self.wrong_alone += usize::from(size == 1 && !success);
        self.size_sum += size;
        self.normalized_sum += size as f64 / num_rooms.max(1) as f64;
    }

    /// Adds every set of `other` (tallies of disjoint batches, merged in a fixed order, give
    /// the same metrics whatever the order the batches were made in).
    pub fn merge(&mut self, other: &SetTally) {
        self.n += other.n;
        self.successes += other.successes;
        self.helps += other.helps;
        self.empties += other.empties;
        self.wrong_alone += other.wrong_alone;
        self.size_sum += other.size_sum;
        self.normalized_sum += other.normalized_sum;
    }

    fn add_decision(&mut self, d: &Decision, num_rooms: usize, label: usize) {
        // An open question names no candidate: an empty set, so help without success. A
        // question over all rooms is help with a full set.
        self.add(d.num_candidates(), num_rooms, d.reaches(label));
    }

    /// The metrics of the tallied sets (`what` names them in the error when there are none).
    ///
    /// # Errors
    ///
    /// [`ConformalError::NoRows`] when nothing was tallied.
    pub fn finish(self, what: &'static str) -> Result<SetMetrics, ConformalError> {
        if self.n == 0 {
            return Err(ConformalError::NoRows { what });
        }
        let n = self.n as f64;
        Ok(SetMetrics {
            n: self.n,
            success_rate: self.successes as f64 / n,
            help_rate: self.helps as f64 / n,
            empty_rate: self.empties as f64 / n,
            unassisted_error_rate: self.wrong_alone as f64 / n,
            avg_set_size: self.size_sum as f64 / n,
            avg_normalized_set_size: self.normalized_sum / n,
        })
    }
}

/// Coverage within one group of descriptions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroupCoverage {
    /// Number of descriptions in the group.
    pub n: usize,
    /// Share whose set holds the intended room.
    pub coverage: f64,
    /// Mean set size in the group.
    pub avg_set_size: f64,
}

/// Class-conditional coverage: coverage per group (`groups[i]`: the type of description i's
/// intended room), in group order. Marginal coverage can hide a type that is mostly missed.
pub fn coverage_by_group<G: Ord + Clone>(
    sets: &[PredictionSet],
    labels: &[usize],
    groups: &[G],
) -> Result<BTreeMap<G, GroupCoverage>, ConformalError> {
    check_lengths("labels", sets.len(), labels.len())?;
    check_lengths("groups", sets.len(), groups.len())?;
    let mut sums: BTreeMap<G, (usize, usize, usize)> = BTreeMap::new();
    for ((set, &label), g) in sets.iter().zip(labels).zip(groups) {
        let e = sums.entry(g.clone()).or_default();
        e.0 += 1;
        e.1 += usize::from(set.contains(label));
        e.2 += set.len();
    }
    Ok(sums
        .into_iter()
        .map(|(g, (n, covered, size))| {
            let nf = n as f64;
            (
                g,
                GroupCoverage {
                    n,
                    coverage: covered as f64 / nf,
                    avg_set_size: size as f64 / nf,
                },
            )
        })
        .collect())
}

/// A range of set sizes, `min..=max` (`max: None`: no upper end).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SizeBucket {
    /// Smallest size in the bucket.
    pub min: usize,
    /// Largest size in the bucket, or `None` for no limit.
    pub max: Option<usize>,
}

impl SizeBucket {
    /// Sizes 0, 1, 2, 3, 4-5, 6-10 and 11 or more.
    pub fn default_buckets() -> Vec<SizeBucket> {
        let b = |min, max| SizeBucket { min, max };
        vec![
            b(0, Some(0)),
            b(1, Some(1)),
            b(2, Some(2)),
            b(3, Some(3)),
            b(4, Some(5)),
            b(6, Some(10)),
            b(11, None),
        ]
    }

    fn contains(&self, size: usize) -> bool {
        size >= self.min && self.max.is_none_or(|m| size <= m)
    }
}

/// Coverage within one bucket of set sizes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StratumCoverage {
    /// The sizes.
    pub bucket: SizeBucket,
    /// Number of sets of these sizes.
    pub n: usize,
    /// Their coverage, `None` when the bucket is empty.
    pub coverage: Option<f64>,
}

/// Size-stratified coverage: coverage of the sets in each bucket of sizes. A method whose small
/// sets undercover and large sets overcover can still meet the marginal guarantee; this shows it.
/// Buckets must be ascending and disjoint; sets outside all buckets are not counted.
pub fn coverage_by_set_size(
    sets: &[PredictionSet],
    labels: &[usize],
    buckets: &[SizeBucket],
) -> Result<Vec<StratumCoverage>, ConformalError> {
    check_lengths("labels", sets.len(), labels.len())?;
    for (i, b) in buckets.iter().enumerate() {
        let bad_range = b.max.is_some_and(|m| m < b.min);
        let overlaps = i > 0 && buckets[i - 1].max.is_none_or(|m| m >= b.min);
        if bad_range || overlaps {
            return Err(ConformalError::InvalidParameter {
                name: "size buckets",
                reason: format!("bucket {i} is empty or overlaps the one before"),
            });
        }
    }
    let mut counts = vec![(0usize, 0usize); buckets.len()];
    for (set, &label) in sets.iter().zip(labels) {
        if let Some(i) = buckets.iter().position(|b| b.contains(set.len())) {
            counts[i].0 += 1;
            counts[i].1 += usize::from(set.contains(label));
        }
    }
    Ok(buckets
        .iter()
        .zip(counts)
        .map(|(&bucket, (n, covered))| StratumCoverage {
            bucket,
            n,
            coverage: (n > 0).then(|| covered as f64 / n as f64),
        })
        .collect())
}

/// Settings of repeated random calibration/test splits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SplitConfig {
    /// Pairs drawn for calibration in each split (the rest are the test set); default 500.
    pub n_calib: usize,
    /// Number of splits; default 100.
    pub repeats: usize,
    /// Error rate; default 0.1.
    pub alpha: f64,
    /// Seed of the ChaCha8 RNG that shuffles and randomises; default 0.
    pub seed: u64,
}

impl Default for SplitConfig {
    fn default() -> Self {
        Self {
            n_calib: 500,
            repeats: 100,
            alpha: 0.1,
            seed: 0,
        }
    }
}

/// Coverage over repeated calibration draws.
#[derive(Debug, Clone, PartialEq)]
pub struct CoverageSpread {
    /// Number of splits.
    pub repeats: usize,
    /// Calibration pairs per split.
    pub n_calib: usize,
    /// Test pairs per split.
    pub n_test: usize,
    /// The rank k of q_hat.
    pub k: usize,
    /// Coverage of each split, in order.
    pub per_split: Vec<f64>,
    /// Mean coverage over splits.
    pub mean: f64,
    /// Sample variance (divisor repeats - 1; 0 for one split).
    pub variance: f64,
    /// Smallest split coverage.
    pub min: f64,
    /// Largest split coverage.
    pub max: f64,
    /// The variance theory predicts for i.i.d. pairs with continuous scores: coverage given the
    /// calibration draw is Beta(k, n + 1 - k), and the finite test set adds binomial noise,
    /// E[C(1 - C)] / n_test.
    pub expected_variance: f64,
}

/// Splits the pool at random `repeats` times, calibrates on `n_calib` pairs and measures
/// coverage on the rest; seeded, so the same inputs give the same result.
pub fn coverage_over_splits<P: AsRef<[f64]>>(
    method: Method,
    probs: &[P],
    labels: &[usize],
    config: SplitConfig,
) -> Result<CoverageSpread, ConformalError> {
    check_alpha(config.alpha)?;
    check_lengths("labels", probs.len(), labels.len())?;
    for (i, (p, &l)) in probs.iter().zip(labels).enumerate() {
        validate_pair(i, p.as_ref(), l)?;
    }
    let n = config.n_calib;
    if n == 0 || n >= probs.len() || config.repeats == 0 {
        return Err(ConformalError::InvalidParameter {
            name: "split",
            reason: format!(
                "need 1 <= n_calib < {} pairs and at least one repeat, got n_calib {} and {} repeats",
                probs.len(),
                n,
                config.repeats
            ),
        });
    }
    let m = probs.len() - n;
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    let mut idx: Vec<usize> = (0..probs.len()).collect();
    let mut per_split = Vec::with_capacity(config.repeats);
    // A deterministic method draws nothing from `rng`, so the shuffles are the same either way;
    // its pairs are scored and ranked once.
    let prepared = PreparedPairs::new(method, probs, labels)?;
    for _ in 0..config.repeats {
        idx.shuffle(&mut rng);
        let (cal, test) = idx.split_at(n);
        if let Some(p) = &prepared {
            per_split.push(p.metrics(cal, test, config.alpha)?.coverage());
            continue;
        }
        let cal_probs: Vec<&[f64]> = cal.iter().map(|&i| probs[i].as_ref()).collect();
        let cal_labels: Vec<usize> = cal.iter().map(|&i| labels[i]).collect();
        let calibration = Calibration::fit(method, &cal_probs, &cal_labels, &mut rng)?;
        let predictor = calibration.predictor(config.alpha)?;
        let mut covered = 0usize;
        for &i in test {
            covered += usize::from(
                predictor
                    .predict(probs[i].as_ref(), &mut rng)?
                    .contains(labels[i]),
            );
        }
        per_split.push(covered as f64 / m as f64);
    }
    let r = per_split.len() as f64;
    let mean = per_split.iter().sum::<f64>() / r;
    let variance = if per_split.len() > 1 {
        per_split.iter().map(|c| (c - mean).powi(2)).sum::<f64>() / (r - 1.0)
    } else {
        0.0
    };
    let k = conformal_rank(n, config.alpha)?;
    let expected_variance = if k == 0 || k > n {
        0.0
    } else {
        let (a, b) = (k as f64, (n + 1 - k) as f64);
        let beta_var = a * b / ((a + b).powi(2) * (a + b + 1.0));
        let mean_c = a / (a + b);
        let second = a * (a + 1.0) / ((a + b) * (a + b + 1.0));
        beta_var + (mean_c - second) / m as f64
    };
    Ok(CoverageSpread {
        repeats: config.repeats,
        n_calib: n,
        n_test: m,
        k,
        min: per_split.iter().copied().fold(f64::INFINITY, f64::min),
        max: per_split.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        per_split,
        mean,
        variance,
        expected_variance,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(rooms: &[usize], k: usize) -> PredictionSet {
        PredictionSet::new(rooms.to_vec(), k).unwrap()
    }

    #[test]
    fn paper_metrics_by_hand() {
        let sets = [set(&[2], 4), set(&[0, 1], 4), set(&[], 5), set(&[1], 2)];
        let labels = [2, 1, 3, 0];
        let m = SetMetrics::from_sets(&sets, &labels).unwrap();
        assert_eq!(m.n, 4);
        // Successes: the first two.
        assert_eq!(m.success_rate, 0.5);
        // Help: the pair and the empty set (an open question); the empty set is also counted
        // on its own.
        assert_eq!(m.help_rate, 0.5);
        assert_eq!(m.empty_rate, 0.25);
        assert_eq!(m.avg_set_size, 1.0);
        let norm = (0.25 + 0.5 + 0.0 + 0.5) / 4.0;
        assert!((m.avg_normalized_set_size - norm).abs() < 1e-12);
        assert!(SetMetrics::from_sets(&[], &[]).is_err());
        // The unlabelled rates are the same numbers.
        assert_eq!(SetSizes::of(&sets).unwrap(), m.sizes());
        assert!(SetSizes::of(&[]).is_err());
    }

    #[test]
    fn decisions_count_like_sets() {
        let decisions = [
            Decision::Single(1),
            Decision::Single(0),
            Decision::Ask(vec![0, 1, 2]),
            Decision::AskOpen,
        ];
        let m = SetMetrics::from_decisions(&decisions, &[1, 1, 2, 0], &[3, 3, 3, 3]).unwrap();
        assert_eq!(m.success_rate, 0.5);
        // The question over three rooms and the open question.
        assert_eq!(m.help_rate, 0.5);
        assert_eq!(m.empty_rate, 0.25);
        assert_eq!(m.avg_set_size, 1.25);
    }

    #[test]
    fn group_and_size_strata() {
        let sets = [set(&[0], 3), set(&[1], 3), set(&[0, 1, 2], 3), set(&[], 3)];
        let labels = [0, 0, 2, 1];
        let groups = ["kitchen", "bedroom", "kitchen", "bedroom"];
        let by_group = coverage_by_group(&sets, &labels, &groups).unwrap();
        assert_eq!(by_group["kitchen"].coverage, 1.0);
        assert_eq!(by_group["bedroom"].coverage, 0.0);
        assert_eq!(by_group["kitchen"].avg_set_size, 2.0);
        let strata = coverage_by_set_size(&sets, &labels, &SizeBucket::default_buckets()).unwrap();
        assert_eq!(strata[0].n, 1);
        assert_eq!(strata[0].coverage, Some(0.0));
        assert_eq!(strata[1].n, 2);
        assert_eq!(strata[1].coverage, Some(0.5));
        assert_eq!(strata[3].coverage, Some(1.0));
        assert_eq!(strata[6].coverage, None);
        let overlapping = [
            SizeBucket {
                min: 0,
                max: Some(2),
            },
            SizeBucket { min: 2, max: None },
        ];
        assert!(coverage_by_set_size(&sets, &labels, &overlapping).is_err());
    }

    #[test]
    fn spread_is_seeded_and_near_theory() {
        // Exchangeable pairs: a fixed row family with labels drawn from the row itself.
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut probs = Vec::new();
        let mut labels = Vec::new();
        for _ in 0..600 {
            let raw: Vec<f64> = (0..5)
                .map(|_| rand::Rng::random::<f64>(&mut rng).powi(3))
                .collect();
            let s: f64 = raw.iter().sum();
            let p: Vec<f64> = raw.iter().map(|x| x / s).collect();
            let u: f64 = rand::Rng::random(&mut rng);
            let mut acc = 0.0;
            let mut label = p.len() - 1;
            for (j, &pj) in p.iter().enumerate() {
                acc += pj;
                if u < acc {
                    label = j;
                    break;
                }
            }
            probs.push(p);
            labels.push(label);
        }
        let config = SplitConfig {
            n_calib: 200,
            repeats: 40,
            alpha: 0.2,
            seed: 11,
        };
        let a = coverage_over_splits(Method::Lac, &probs, &labels, config).unwrap();
        let b = coverage_over_splits(Method::Lac, &probs, &labels, config).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.per_split.len(), 40);
        assert_eq!(a.k, 161);
        // Mean within 4 standard errors of [0.8, 0.8 + 1/201].
        let se = (a.variance / 40.0).sqrt();
        assert!(
            a.mean > 0.8 - 4.0 * se && a.mean < 0.805 + 4.0 * se,
            "{a:?}"
        );
        // The observed spread has the size theory predicts (a loose factor: 40 splits of a
        // finite pool).
        let ratio = a.variance / a.expected_variance;
        assert!(ratio > 0.3 && ratio < 3.0, "{ratio}");
        assert!(a.min <= a.mean && a.mean <= a.max);
    }
}
