//! The conformal quantile q_hat: the exact k-th smallest calibration score.

use crate::{ConformalError, check_alpha};

/// The rank k = ceil((n + 1)(1 - alpha)) of the calibration score that becomes q_hat, in
/// 0..=n + 1 (0: alpha = 1, empty sets; n + 1: alpha < 1/(n + 1), full sets).
///
/// The product is computed in floating point, which can land a hair above an integer it equals
/// in exact arithmetic ((n + 1)(1 - alpha) for alpha = 0.1 and n = 9 is 9; a naive ceil could
/// make it 10). Alpha in [0, 1] is stored with an absolute error of at most half an epsilon, and
/// the subtraction and product add at most an epsilon each relative to n + 1, so anything within
/// 4 epsilon (n + 1) above an integer is taken as that integer. No alpha given with fewer than
/// about 15 significant digits is moved by this.
pub fn conformal_rank(n: usize, alpha: f64) -> Result<usize, ConformalError> {
    check_alpha(alpha)?;
    let n1 = n as f64 + 1.0;
    let x = n1 * (1.0 - alpha);
    let slack = 4.0 * f64::EPSILON * n1;
    let k = (x - slack).ceil().max(0.0);
    // x lies in [0, n + 1], so k does too; the cast truncates an exact integer.
    Ok((k as usize).min(n + 1))
}

/// The conformal quantile of n calibration scores at one error rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quantile {
    /// The error rate alpha it was computed for.
    pub alpha: f64,
    /// Number of calibration scores.
    pub n: usize,
    /// The rank k = ceil((n + 1)(1 - alpha)) (1-based; 0 and n + 1 mark the two ends).
    pub k: usize,
    /// The k-th smallest score; -inf when k = 0, +inf when k > n.
    pub qhat: f64,
}

impl Quantile {
    fn from_rank(alpha: f64, n: usize, k: usize, kth: impl FnOnce(usize) -> f64) -> Self {
        let qhat = if k == 0 {
            f64::NEG_INFINITY
        } else if k > n {
            f64::INFINITY
        } else {
            kth(k - 1)
        };
        Self { alpha, n, k, qhat }
    }

    /// Whether q_hat is +inf (every room in every set).
    pub fn is_full(&self) -> bool {
        self.k > self.n
    }

    /// Whether q_hat is -inf (LAC and APS sets are empty).
    pub fn is_empty(&self) -> bool {
        self.k == 0
    }
}

fn check_scores(scores: &[f64]) -> Result<(), ConformalError> {
    if scores.is_empty() {
        return Err(ConformalError::EmptyCalibration);
    }
    match scores.iter().position(|s| s.is_nan()) {
        Some(index) => Err(ConformalError::NanScore { index }),
        None => Ok(()),
    }
}

/// q_hat of `scores` at `alpha`, by selection (linear time) on a copy.
pub fn quantile(scores: &[f64], alpha: f64) -> Result<Quantile, ConformalError> {
    let mut copy = scores.to_vec();
    quantile_in_place(&mut copy, alpha)
}

/// q_hat of `scores` at `alpha`, by selection in place (linear time; the order of `scores` is
/// changed).
pub fn quantile_in_place(scores: &mut [f64], alpha: f64) -> Result<Quantile, ConformalError> {
    check_scores(scores)?;
    let n = scores.len();
    let k = conformal_rank(n, alpha)?;
    Ok(Quantile::from_rank(alpha, n, k, |i| {
        let (_, kth, _) = scores.select_nth_unstable_by(i, f64::total_cmp);
        *kth
    }))
}

/// Calibration scores sorted once, so that q_hat at any alpha is a lookup (the alpha sweep).
#[derive(Debug, Clone, PartialEq)]
pub struct SortedScores {
    sorted: Vec<f64>,
}

impl SortedScores {
    /// Sorts `scores` (at least one, none NaN).
    pub fn new(mut scores: Vec<f64>) -> Result<Self, ConformalError> {
        check_scores(&scores)?;
        scores.sort_unstable_by(f64::total_cmp);
        Ok(Self { sorted: scores })
    }

    /// The scores, ascending.
    pub fn as_slice(&self) -> &[f64] {
        &self.sorted
    }

    /// Number of scores (n).
    pub fn len(&self) -> usize {
        self.sorted.len()
    }

    /// Always false: an empty calibration is refused on construction.
    pub fn is_empty(&self) -> bool {
        self.sorted.is_empty()
    }

    /// q_hat at `alpha`.
    pub fn quantile(&self, alpha: f64) -> Result<Quantile, ConformalError> {
        let n = self.sorted.len();
        let k = conformal_rank(n, alpha)?;
        Ok(Quantile::from_rank(alpha, n, k, |i| self.sorted[i]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn rank_is_exact_at_decimal_alphas() {
        assert_eq!(conformal_rank(9, 0.1).unwrap(), 9);
        assert_eq!(conformal_rank(99, 0.07).unwrap(), 93);
        assert_eq!(conformal_rank(999, 0.3).unwrap(), 700);
        assert_eq!(conformal_rank(19, 0.05).unwrap(), 19);
        assert_eq!(conformal_rank(10, 0.1).unwrap(), 10);
        assert_eq!(conformal_rank(8, 0.1).unwrap(), 9); // k > n: full set
        assert_eq!(conformal_rank(5, 0.0).unwrap(), 6);
        assert_eq!(conformal_rank(5, 1.0).unwrap(), 0);
        assert!(conformal_rank(5, 1.5).is_err());
    }

    proptest! {
        // Against integer arithmetic: with alpha = i / 1000, k = ceil((n + 1)(1000 - i) / 1000).
        #[test]
        fn rank_matches_integer_arithmetic(n in 1usize..100_000, i in 0u64..=1000) {
            let alpha = i as f64 / 1000.0;
            let num = (n as u64 + 1) * (1000 - i);
            let expected = num.div_ceil(1000) as usize;
            prop_assert_eq!(conformal_rank(n, alpha).unwrap(), expected);
        }

        #[test]
        fn selection_matches_sorting(
            scores in proptest::collection::vec(0.0f64..1.0, 1..200),
            alpha in 0.0f64..=1.0,
        ) {
            let sorted = SortedScores::new(scores.clone()).unwrap();
            prop_assert_eq!(quantile(&scores, alpha).unwrap(), sorted.quantile(alpha).unwrap());
        }
    }

    #[test]
    fn qhat_is_the_kth_smallest() {
        let scores = [0.5, 0.1, 0.9, 0.3, 0.7, 0.2, 0.8, 0.4, 0.6];
        // n = 9, alpha = 0.1: k = 9, the largest score.
        let q = quantile(&scores, 0.1).unwrap();
        assert_eq!((q.k, q.qhat), (9, 0.9));
        // alpha = 0.5: k = ceil(5) = 5, the fifth smallest.
        let q = quantile(&scores, 0.5).unwrap();
        assert_eq!((q.k, q.qhat), (5, 0.5));
        let q = quantile(&scores, 0.05).unwrap();
        assert!(q.is_full() && q.qhat == f64::INFINITY);
        let q = quantile(&scores, 1.0).unwrap();
        assert!(q.is_empty() && q.qhat == f64::NEG_INFINITY);
    }

    #[test]
    fn bad_scores_are_refused() {
        assert_eq!(quantile(&[], 0.1), Err(ConformalError::EmptyCalibration));
        assert_eq!(
            quantile(&[0.1, f64::NAN], 0.1),
            Err(ConformalError::NanScore { index: 1 })
        );
        assert!(SortedScores::new(vec![]).is_err());
    }
}
