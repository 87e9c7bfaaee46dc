//! Class-conditional (Mondrian) calibration by room type.
//!
//! Marginal calibration promises coverage on average over all descriptions; a scorer that is
//! good at kitchens and poor at closets can meet it while missing most closets. Mondrian
//! calibration sorts the calibration pairs into groups by the type of the intended room and
//! computes one q_hat per group. At prediction time every room of the floor is tested against
//! the q_hat of its own type, so the guarantee holds within each type: for a description of a
//! room of type g, the set contains it with probability at least 1 - alpha.
//!
//! Small groups: with n_g pairs the group's own q_hat is finite only when
//! alpha >= 1/(n_g + 1), and below a few dozen pairs it is very noisy. A group with fewer than
//! [`MondrianConfig::min_group_size`] pairs, and a type never seen in calibration, uses the
//! marginal q_hat instead; its rooms then have only the marginal guarantee.
//! [`MondrianPredictor::uses_fallback`] tells which.

use std::collections::BTreeMap;

use rand::Rng;

use crate::calibrate::{Quantile, SortedScores};
use crate::methods::{Method, RankedRow, draw_u, nonconformity_scores};
use crate::{ConformalError, PredictionSet, check_lengths, validate_probs};

/// Settings of Mondrian calibration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MondrianConfig {
    /// Fewest calibration pairs a group needs for its own q_hat; smaller groups use the
    /// marginal q_hat. Count of pairs; default 30 (own q_hat finite for alpha >= 1/31).
    pub min_group_size: usize,
}

impl Default for MondrianConfig {
    fn default() -> Self {
        Self { min_group_size: 30 }
    }
}

/// Sorted calibration scores, marginal and per group.
#[derive(Debug, Clone, PartialEq)]
pub struct MondrianCalibration<G: Ord> {
    method: Method,
    marginal: SortedScores,
    groups: BTreeMap<G, SortedScores>,
    config: MondrianConfig,
}

impl<G: Ord + Clone> MondrianCalibration<G> {
    /// Scores the calibration pairs; `groups[i]` is the type of pair i's intended room.
    pub fn fit<P: AsRef<[f64]>, R: Rng + ?Sized>(
        method: Method,
        probs: &[P],
        labels: &[usize],
        groups: &[G],
        config: MondrianConfig,
        rng: &mut R,
    ) -> Result<Self, ConformalError> {
        check_lengths("calibration groups", probs.len(), groups.len())?;
        if method.offers_a_set() {
            return Err(ConformalError::InvalidParameter {
                name: "method",
                reason: format!(
                    "{} decides when to ask, not which rooms to keep: it has no per-group sets",
                    method.name()
                ),
            });
        }
        let scores = nonconformity_scores(&method, probs, labels, rng)?;
        let mut by_group: BTreeMap<G, Vec<f64>> = BTreeMap::new();
        for (score, group) in scores.iter().zip(groups) {
            by_group.entry(group.clone()).or_default().push(*score);
        }
        let groups = by_group
            .into_iter()
            .map(|(g, s)| SortedScores::new(s).map(|s| (g, s)))
            .collect::<Result<_, _>>()?;
        Ok(Self {
            method,
            marginal: SortedScores::new(scores)?,
            groups,
            config,
        })
    }

    /// Number of calibration pairs per group, in group order.
    pub fn group_sizes(&self) -> BTreeMap<G, usize> {
        self.groups
            .iter()
            .map(|(g, s)| (g.clone(), s.len()))
            .collect()
    }

    /// Number of calibration pairs in all.
    pub fn n(&self) -> usize {
        self.marginal.len()
    }

    /// The predictor at `alpha`: q_hat per group large enough, the marginal q_hat for the rest.
    pub fn predictor(&self, alpha: f64) -> Result<MondrianPredictor<G>, ConformalError> {
        let marginal = self.marginal.quantile(alpha)?;
        let mut groups = BTreeMap::new();
        for (g, scores) in &self.groups {
            if scores.len() >= self.config.min_group_size {
                groups.insert(g.clone(), scores.quantile(alpha)?);
            }
        }
        Ok(MondrianPredictor {
            method: self.method,
            marginal,
            groups,
        })
    }
}

/// Forms class-conditional sets: each room is tested against the q_hat of its type.
#[derive(Debug, Clone, PartialEq)]
pub struct MondrianPredictor<G: Ord> {
    method: Method,
    marginal: Quantile,
    groups: BTreeMap<G, Quantile>,
}

impl<G: Ord> MondrianPredictor<G> {
    /// The quantile used for rooms of type `group` (its own, or the marginal one).
    pub fn quantile_for(&self, group: &G) -> &Quantile {
        self.groups.get(group).unwrap_or(&self.marginal)
    }

    /// Whether rooms of type `group` fall back to the marginal q_hat.
    pub fn uses_fallback(&self, group: &G) -> bool {
        !self.groups.contains_key(group)
    }

    /// The marginal quantile.
    pub fn marginal(&self) -> &Quantile {
        &self.marginal
    }

    /// The set of one row; `room_groups[j]` is the type of room j. The set need not be a prefix
    /// of the ranking (types have different thresholds); it is listed most likely first. LAC + 1
    /// adds the most likely room left out. Randomised methods draw one uniform.
    pub fn predict<R: Rng + ?Sized>(
        &self,
        probs: &[f64],
        room_groups: &[G],
        rng: &mut R,
    ) -> Result<PredictionSet, ConformalError> {
        validate_probs(0, probs)?;
        check_lengths("room groups", probs.len(), room_groups.len())?;
        let u = draw_u(&self.method, rng);
        let ranked = RankedRow::new(&self.method, probs, u);
        let mut rooms = Vec::new();
        let mut first_out = None;
        for (rank, &room) in ranked.order.iter().enumerate() {
            let q = self.quantile_for(&room_groups[room]).qhat;
            if ranked.passes(rank, q) {
                rooms.push(room);
            } else if first_out.is_none() {
                first_out = Some(room);
            }
        }
        if self.method.adds_next_room(rooms.len())
            && let Some(next) = first_out
        {
            rooms.push(next);
        }
        Ok(PredictionSet::from_trusted(rooms, probs.len()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn groups_get_their_own_threshold() {
        // Type 0 rooms are scored confidently, type 1 rooms poorly.
        let mut probs = Vec::new();
        let mut labels = Vec::new();
        let mut groups = Vec::new();
        for i in 0..40 {
            let good = 0.9 - 0.001 * i as f64;
            probs.push(vec![good, 1.0 - good]);
            labels.push(0);
            groups.push(0u8);
            let poor = 0.4 - 0.001 * i as f64;
            probs.push(vec![1.0 - poor, poor]);
            labels.push(1);
            groups.push(1u8);
        }
        // A rare type with too few pairs.
        probs.push(vec![0.5, 0.5]);
        labels.push(0);
        groups.push(2u8);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let cal = MondrianCalibration::fit(
            Method::Lac,
            &probs,
            &labels,
            &groups,
            MondrianConfig::default(),
            &mut rng,
        )
        .unwrap();
        assert_eq!(cal.group_sizes().get(&2), Some(&1));
        let pred = cal.predictor(0.1).unwrap();
        let q0 = pred.quantile_for(&0).qhat;
        let q1 = pred.quantile_for(&1).qhat;
        assert!(q0 < 0.2 && q1 > 0.6, "{q0} {q1}");
        assert!(pred.uses_fallback(&2) && pred.uses_fallback(&9));
        assert_eq!(pred.quantile_for(&2), pred.marginal());
        // A type-1 room with probability 0.37 is kept; a type-0 room with 0.63 is not.
        let set = pred.predict(&[0.63, 0.37], &[0, 1], &mut rng).unwrap();
        assert_eq!(set.rooms(), &[1]);
        assert!(pred.predict(&[0.65, 0.35], &[0], &mut rng).is_err());
    }
}
