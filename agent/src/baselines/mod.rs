//! The baselines SwPC is compared with.
//!
//! - *No Help* (the paper): always the most likely room, never asks.
//! - *Top-k*: the k most likely rooms, a fixed size whatever the scores say.
//! - *Simple Set* (KnowNo's uncalibrated threshold): rooms by descending probability until
//!   their total reaches 1 - alpha. It reads the probabilities as if they were calibrated, so
//!   its coverage has no guarantee (an overconfident scorer undercovers).
//! - *Prompt Set* and *Binary Set* (the paper): a multimodal LLM asked for the set, or for
//!   certain/uncertain; see [`llm`].
//!
//! Rows are validated as in [`crate::conformal`]; ties rank the lower room index first.

pub mod llm;

use crate::conformal::{ConformalError, Decision, PredictionSet, check_alpha, validate_probs};

fn ranked(probs: &[f64]) -> Result<Vec<usize>, ConformalError> {
    validate_probs(0, probs)?;
    let mut order: Vec<usize> = (0..probs.len()).collect();
    order.sort_unstable_by(|&a, &b| probs[b].total_cmp(&probs[a]).then(a.cmp(&b)));
    Ok(order)
}

/// The most likely room (ties: the lower index).
pub fn top_room(probs: &[f64]) -> Result<usize, ConformalError> {
    validate_probs(0, probs)?;
    let mut best = 0;
    for (j, &p) in probs.iter().enumerate() {
        if p > probs[best] {
            best = j;
        }
    }
    Ok(best)
}

/// No Help: drive to the most likely room without asking.
pub fn no_help(probs: &[f64]) -> Result<Decision, ConformalError> {
    top_room(probs).map(Decision::Single)
}

/// The `k` most likely rooms (all of them when the floor has fewer; empty for k = 0).
pub fn top_k(probs: &[f64], k: usize) -> Result<PredictionSet, ConformalError> {
    let mut order = ranked(probs)?;
    order.truncate(k);
    PredictionSet::new(order, probs.len())
}

/// Simple Set: rooms by descending probability until their total reaches 1 - alpha, without
/// calibration. alpha = 1 gives the empty set (nothing is needed to reach 0); a total that
/// rounding keeps just below 1 - alpha gives the full set.
pub fn simple_set(probs: &[f64], alpha: f64) -> Result<PredictionSet, ConformalError> {
    check_alpha(alpha)?;
    let order = ranked(probs)?;
    let target = 1.0 - alpha;
    let mut rooms = Vec::new();
    let mut total = 0.0;
    for &j in &order {
        if total >= target {
            break;
        }
        rooms.push(j);
        total += probs[j];
    }
    PredictionSet::new(rooms, probs.len())
}

/// A row ranked once for Simple Set: its set at any alpha is a prefix of the rank order, found
/// from the running totals [`simple_set`] adds up, in the same order (so the same sums).
#[derive(Debug, Clone)]
pub struct SimpleRanked {
    order: Vec<usize>,
    /// `before[r]`: the total of the first r rooms.
    before: Vec<f64>,
}

impl SimpleRanked {
    /// Ranks a row.
    ///
    /// # Errors
    ///
    /// [`ConformalError`] for a row that is not a probability vector.
    pub fn new(probs: &[f64]) -> Result<Self, ConformalError> {
        let order = ranked(probs)?;
        let mut before = Vec::with_capacity(order.len());
        let mut total = 0.0;
        for &j in &order {
            before.push(total);
            total += probs[j];
        }
        Ok(Self { order, before })
    }

    /// The rooms of [`simple_set`] at `alpha` (`None` for an alpha it refuses).
    pub fn rooms(&self, alpha: f64) -> Option<&[usize]> {
        check_alpha(alpha).ok()?;
        let target = 1.0 - alpha;
        let len = self
            .before
            .iter()
            .position(|&t| t >= target)
            .unwrap_or(self.order.len());
        Some(&self.order[..len])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_help_takes_the_top_room() {
        assert_eq!(no_help(&[0.2, 0.5, 0.3]).unwrap(), Decision::Single(1));
        assert_eq!(no_help(&[0.4, 0.2, 0.4]).unwrap(), Decision::Single(0));
        assert!(no_help(&[]).is_err());
    }

    #[test]
    fn top_k_sets() {
        let p = [0.1, 0.4, 0.2, 0.3];
        assert_eq!(top_k(&p, 2).unwrap().rooms(), &[1, 3]);
        assert_eq!(top_k(&p, 9).unwrap().len(), 4);
        assert!(top_k(&p, 0).unwrap().is_empty());
    }

    #[test]
    fn a_ranked_row_gives_simple_sets_at_every_alpha() {
        let rows = [
            vec![0.1, 0.4, 0.2, 0.3],
            vec![0.25; 4],
            vec![1.0],
            vec![0.7, 0.1, 0.1, 0.1],
            vec![0.0, 0.5, 0.0, 0.5],
        ];
        for probs in &rows {
            let ranked = SimpleRanked::new(probs).unwrap();
            for alpha in (0..=100).map(|i| f64::from(i) / 100.0) {
                let set = simple_set(probs, alpha).unwrap();
                assert_eq!(
                    ranked.rooms(alpha),
                    Some(set.rooms()),
                    "{probs:?} at {alpha}"
                );
            }
            assert_eq!(ranked.rooms(1.5), None);
        }
    }

    #[test]
    fn simple_set_accumulates_to_one_minus_alpha() {
        let p = [0.1, 0.4, 0.2, 0.3];
        assert_eq!(simple_set(&p, 0.5).unwrap().rooms(), &[1, 3]);
        assert_eq!(simple_set(&p, 0.65).unwrap().rooms(), &[1]);
        assert_eq!(simple_set(&p, 0.25).unwrap().rooms(), &[1, 3, 2]);
        assert_eq!(simple_set(&p, 0.0).unwrap().len(), 4);
        assert!(simple_set(&p, 1.0).unwrap().is_empty());
        assert!(simple_set(&p, 1.5).is_err());
    }
}
