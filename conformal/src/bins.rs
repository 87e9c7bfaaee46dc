//! The groups of a [`crate::GroupCalibration`], chosen from the calibration pairs alone:
//! contiguous bins of an ordered feature of the rows (how many content words a description
//! holds, say), by cross-validation over folds of the calibration pairs.
//!
//! Coarse bins miss what the feature says about the scores (one bin is the marginal
//! calibration); fine bins follow it but each calibrates on few pairs, so its q_hat is noisy.
//! The choice weighs the two on pairs held out of each bin's calibration. Every pair is given a
//! *cell* (the finest description of it the caller has, the feature itself or several features
//! together) and a *fold* (the caller keeps the pairs of one floor in one fold, since pairs of a
//! floor are alike). For a candidate bin, each fold's pairs are tested against the q_hat of the
//! bin's pairs of the other folds, and a pair misses when its score exceeds that q_hat (the
//! event whose rate the calibration keeps at alpha: a set that leaves the intended room out, or
//! for `ask-when-unsure` acting alone on a wrong room). With E_c the cell's misses less alpha
//! times its held-out pairs, and N_c those pairs, the bin costs the sum over its cells of
//! E_c^2 / N_c: the cell's squared distance from alpha, weighted by its pairs. Bins add up, so
//! the cheapest partition of the feature's values into contiguous bins of at least
//! [`BinConfig::min_group_size`] pairs each is found exactly by dynamic programming over the
//! values.
//!
//! The choice reads the calibration pairs only. The guarantee of a group calibration is exact
//! for groups fixed before the calibration pairs are seen; groups chosen on the same pairs make
//! it approximate, which is why the choice scores bins on held-out folds and not on the pairs
//! that calibrate them.

use crate::{ConformalError, check_alpha, check_lengths};

/// Settings of the choice of bins.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BinConfig {
    /// Fewest calibration pairs a bin may hold. Count of pairs; default 100 (a bin's q_hat at
    /// alpha 0.1 is then at least the 91st smallest of its scores, and finite for
    /// alpha >= 1/101).
    pub min_group_size: usize,
}

impl Default for BinConfig {
    fn default() -> Self {
        Self {
            min_group_size: 100,
        }
    }
}

/// Contiguous bins of the values of an ordered feature: bin i holds the values above
/// `upper_bounds[i - 1]` (none for bin 0) and at most `upper_bounds[i]` (no end for the last
/// bin), so every value has a bin, values never seen in calibration included.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Bins {
    upper: Vec<u32>,
}

impl Bins {
    /// One bin for every value (the marginal calibration).
    pub fn single() -> Self {
        Self::default()
    }

    /// Bins from the upper bounds of every bin but the last.
    ///
    /// # Errors
    ///
    /// [`ConformalError::InvalidParameter`] when the bounds do not strictly increase.
    pub fn from_upper_bounds(upper: Vec<u32>) -> Result<Self, ConformalError> {
        if upper.windows(2).any(|w| w[0] >= w[1]) {
            return Err(ConformalError::InvalidParameter {
                name: "bins",
                reason: format!("upper bounds must strictly increase, got {upper:?}"),
            });
        }
        Ok(Self { upper })
    }

    /// The upper bounds of every bin but the last, increasing.
    pub fn upper_bounds(&self) -> &[u32] {
        &self.upper
    }

    /// Number of bins (at least one).
    pub fn len(&self) -> usize {
        self.upper.len() + 1
    }

    /// Always false: there is at least one bin.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The bin of `value`, 0-based.
    pub fn bin_of(&self, value: u32) -> usize {
        self.upper.partition_point(|&u| u < value)
    }

    /// The values of bin `i` as a range `(lowest, highest)`: `None` for an end that is open.
    pub fn range_of(&self, i: usize) -> (Option<u32>, Option<u32>) {
        let low = i
            .checked_sub(1)
            .and_then(|j| self.upper.get(j))
            .map(|&u| u + 1);
        (low, self.upper.get(i).copied())
    }
}

/// The bins chosen, and what they cost on the held-out pairs.
#[derive(Debug, Clone, PartialEq)]
pub struct BinChoice {
    /// The bins.
    pub bins: Bins,
    /// The cross-validated cost of the bins (the sum over cells of E_c^2 / N_c, see the module
    /// docs): lower is closer to alpha in every cell. Comparable between features whose
    /// choices were given the same cells and folds.
    pub cv_loss: f64,
}

/// The contiguous bins of `values` (one per calibration pair) that keep the held-out miss rate
/// of every cell closest to `alpha` (see the module docs), each bin holding at least
/// `config.min_group_size` pairs. `scores[i]` is pair i's non-conformity score under the
/// method to be calibrated, `cells[i]` its cell and `folds[i]` its fold (0-based; at least two
/// folds). When the pairs are too few for two bins, or for one, the single bin is returned.
///
/// # Errors
///
/// No pairs, lengths that do not pair up, fewer than two folds, a NaN score, alpha out of
/// range.
pub fn choose_bins<C: Ord>(
    values: &[u32],
    cells: &[C],
    scores: &[f64],
    folds: &[usize],
    alpha: f64,
    config: BinConfig,
) -> Result<BinChoice, ConformalError> {
    check_alpha(alpha)?;
    check_lengths("bin cells", values.len(), cells.len())?;
    check_lengths("bin scores", values.len(), scores.len())?;
    check_lengths("bin folds", values.len(), folds.len())?;
    if values.is_empty() {
        return Err(ConformalError::EmptyCalibration);
    }
    if let Some(index) = scores.iter().position(|s| s.is_nan()) {
        return Err(ConformalError::NanScore { index });
    }
    let n_folds = folds.iter().max().map_or(0, |&f| f + 1);
    if n_folds < 2 {
        return Err(ConformalError::InvalidParameter {
            name: "folds",
            reason: "choosing bins needs pairs in at least two folds".into(),
        });
    }
    // The distinct values, each with its pairs, and every pair's cell as a dense index.
    let mut distinct: Vec<u32> = values.to_vec();
    distinct.sort_unstable();
    distinct.dedup();
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); distinct.len()];
    for (i, v) in values.iter().enumerate() {
        // Every value is in `distinct`.
        let at = distinct.partition_point(|d| d < v);
        members[at].push(i);
    }
    let mut order: Vec<usize> = (0..cells.len()).collect();
    order.sort_by(|&a, &b| cells[a].cmp(&cells[b]));
    let mut cell_of = vec![0usize; cells.len()];
    let mut n_cells = 0;
    for (k, &i) in order.iter().enumerate() {
        if k > 0 && cells[order[k - 1]] != cells[i] {
            n_cells += 1;
        }
        cell_of[i] = n_cells;
    }
    n_cells += 1;
    let pairs = Pairs {
        scores,
        folds,
        cell_of: &cell_of,
        n_folds,
        n_cells,
        alpha,
    };

    let v = distinct.len();
    // cost[a][b - a]: the bin of values a..=b, or None when it holds too few pairs.
    let mut cost: Vec<Vec<Option<f64>>> = Vec::with_capacity(v);
    for a in 0..v {
        let mut row = Vec::with_capacity(v - a);
        let mut bin: Vec<usize> = Vec::new();
        for m in &members[a..] {
            bin.extend_from_slice(m);
            row.push((bin.len() >= config.min_group_size).then(|| pairs.cost(&bin)));
        }
        cost.push(row);
    }
    // best[b]: the cheapest partition of values 0..b into bins, and where its last bin starts.
    let mut best: Vec<Option<(f64, usize)>> = vec![None; v + 1];
    best[0] = Some((0.0, 0));
    for b in 1..=v {
        for a in 0..b {
            let (Some((before, _)), Some(c)) = (best[a], cost[a][b - 1 - a]) else {
                continue;
            };
            let total = before + c;
            if best[b].is_none_or(|(t, _)| total < t) {
                best[b] = Some((total, a));
            }
        }
    }
    let Some((cv_loss, _)) = best[v] else {
        let all: Vec<usize> = (0..values.len()).collect();
        return Ok(BinChoice {
            bins: Bins::single(),
            cv_loss: pairs.cost(&all),
        });
    };
    let mut upper = Vec::new();
    let mut b = v;
    while b > 0 {
        let (_, a) = best[b].unwrap_or((0.0, 0));
        if b < v {
            upper.push(distinct[b - 1]);
        }
        b = a;
    }
    upper.reverse();
    Ok(BinChoice {
        bins: Bins { upper },
        cv_loss,
    })
}

/// The calibration pairs as the cost of a bin reads them.
struct Pairs<'a> {
    scores: &'a [f64],
    folds: &'a [usize],
    cell_of: &'a [usize],
    n_folds: usize,
    n_cells: usize,
    alpha: f64,
}

impl Pairs<'_> {
    /// The cross-validated cost of the bin of pairs `bin`.
    fn cost(&self, bin: &[usize]) -> f64 {
        let mut excess = vec![0.0f64; self.n_cells];
        let mut held_out = vec![0usize; self.n_cells];
        let mut train: Vec<f64> = Vec::with_capacity(bin.len());
        for f in 0..self.n_folds {
            train.clear();
            train.extend(
                bin.iter()
                    .filter(|&&i| self.folds[i] != f)
                    .map(|&i| self.scores[i]),
            );
            if train.len() == bin.len() {
                // No pair of the bin is in this fold.
                continue;
            }
            // No training pair: no calibration, every room in every set.
            let q =
                crate::quantile_in_place(&mut train, self.alpha).map_or(f64::INFINITY, |q| q.qhat);
            for &i in bin.iter().filter(|&&i| self.folds[i] == f) {
                let miss = if self.scores[i] > q { 1.0 } else { 0.0 };
                excess[self.cell_of[i]] += miss - self.alpha;
                held_out[self.cell_of[i]] += 1;
            }
        }
        excess
            .iter()
            .zip(&held_out)
            .filter(|(_, n)| **n > 0)
            .map(|(e, &n)| e * e / n as f64)
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_place_every_value() {
        let b = Bins::from_upper_bounds(vec![1, 4]).unwrap();
        assert_eq!(b.len(), 3);
        let got: Vec<usize> = (0..8).map(|v| b.bin_of(v)).collect();
        assert_eq!(got, [0, 0, 1, 1, 1, 2, 2, 2]);
        assert_eq!(b.range_of(0), (None, Some(1)));
        assert_eq!(b.range_of(1), (Some(2), Some(4)));
        assert_eq!(b.range_of(2), (Some(5), None));
        assert_eq!(Bins::single().bin_of(7), 0);
        assert!(Bins::from_upper_bounds(vec![3, 3]).is_err());
    }

    /// Pairs whose scores depend on their value: values 0..3 score low, 4..7 high.
    fn two_regimes(n_per_value: usize) -> (Vec<u32>, Vec<f64>, Vec<usize>) {
        let mut values = Vec::new();
        let mut scores = Vec::new();
        let mut folds = Vec::new();
        for v in 0..8u32 {
            for i in 0..n_per_value {
                values.push(v);
                let spread = (i * 7919 % n_per_value) as f64 / n_per_value as f64;
                scores.push(if v < 4 {
                    0.3 * spread
                } else {
                    0.5 + 0.5 * spread
                });
                folds.push(i % 5);
            }
        }
        (values, scores, folds)
    }

    #[test]
    fn a_feature_that_splits_the_scores_is_cut_where_it_does() {
        let (values, scores, folds) = two_regimes(60);
        let choice = choose_bins(
            &values,
            &values,
            &scores,
            &folds,
            0.1,
            BinConfig {
                min_group_size: 100,
            },
        )
        .unwrap();
        // Each bin lies within one regime, and a cut falls between them.
        let b = &choice.bins;
        assert!(b.len() >= 2, "{b:?}");
        assert_ne!(b.bin_of(3), b.bin_of(4), "{b:?}");
        for v in 1..8 {
            assert!(b.bin_of(v) >= b.bin_of(v - 1));
        }
        let one = choose_bins(
            &values,
            &values,
            &scores,
            &folds,
            0.1,
            BinConfig {
                min_group_size: 480,
            },
        )
        .unwrap();
        assert_eq!(one.bins, Bins::single());
        assert!(one.cv_loss > choice.cv_loss, "{one:?} {choice:?}");
    }

    #[test]
    fn a_feature_that_says_nothing_keeps_bins_large() {
        // Scores independent of the value: splitting only adds noise.
        let mut values = Vec::new();
        let mut scores = Vec::new();
        let mut folds = Vec::new();
        for i in 0..2000usize {
            values.push((i % 10) as u32);
            scores.push((i * 7919 % 2000) as f64 / 2000.0);
            folds.push(i % 5);
        }
        let config = BinConfig {
            min_group_size: 100,
        };
        let choice = choose_bins(&values, &values, &scores, &folds, 0.1, config).unwrap();
        assert!(choice.bins.len() <= 3, "{:?}", choice.bins);
    }

    #[test]
    fn too_few_pairs_give_one_bin_and_bad_input_is_refused() {
        let (values, scores, folds) = two_regimes(5);
        let choice =
            choose_bins(&values, &values, &scores, &folds, 0.1, BinConfig::default()).unwrap();
        assert_eq!(choice.bins, Bins::single());
        let config = BinConfig::default();
        assert!(choose_bins::<u32>(&[], &[], &[], &[], 0.1, config).is_err());
        assert!(choose_bins(&[1], &[1], &[0.5], &[0], 0.1, config).is_err());
        assert!(choose_bins(&[1, 2], &[1, 2], &[0.5, f64::NAN], &[0, 1], 0.1, config).is_err());
        assert!(choose_bins(&[1, 2], &[1], &[0.5, 0.1], &[0, 1], 0.1, config).is_err());
        assert!(choose_bins(&[1, 2], &[1, 2], &[0.5, 0.1], &[0, 1], 1.5, config).is_err());
    }
}
