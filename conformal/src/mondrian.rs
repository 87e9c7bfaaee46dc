//! Mondrian (group-conditional) calibration, two kinds.
//!
//! Marginal calibration promises coverage on average over all descriptions; a scorer that is
//! good at kitchens and poor at closets can meet it while missing most closets, and a rule
//! calibrated on detailed and terse descriptions together can over-cover the detailed ones and
//! under-cover the terse ones. Mondrian calibration sorts the calibration pairs into groups and
//! computes one q_hat per group, so that the guarantee holds within each group (Vovk, Gammerman
//! and Shafer, *Algorithmic Learning in a Random World*, 2005, ch. 4.5): for an exchangeable
//! pair of group g, the set holds the intended room with probability at least 1 - alpha.
//!
//! - [`MondrianCalibration`]: the group is a property of each *room* (its type). Every room of
//!   the floor is tested against the q_hat of its own type, so the guarantee holds for the
//!   descriptions of each room type.
//! - [`GroupCalibration`]: the group is a property of each *row*, known before the set is
//!   formed (how much detail the description gives, say). Every room of the row is tested
//!   against the q_hat of the row's group, so the set is a prefix of the ranking, as for the
//!   marginal predictor, and every method calibrates this way, `ask-when-unsure` included.
//!
//! Small groups: with n_g pairs the group's own q_hat is finite only when
//! alpha >= 1/(n_g + 1), and below a few dozen pairs it is very noisy. A group with fewer than
//! [`MondrianConfig::min_group_size`] pairs, and a group never seen in calibration, uses the
//! marginal q_hat instead; it then has only the marginal guarantee.
//! [`MondrianPredictor::uses_fallback`] and [`GroupPredictor::uses_fallback`] tell which.

use std::collections::BTreeMap;

use rand::Rng;

use crate::calibrate::{Quantile, SortedScores};
use crate::methods::{Calibration, Method, Predictor, RankedRow, draw_u, nonconformity_scores};
use crate::metrics::SetTally;
use crate::sweep::set_size;
use crate::{
    ConformalError, PredictionSet, check_alpha, check_lengths, validate_pair, validate_probs,
};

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

/// Calibration by a group of each row (Mondrian calibration by a property of the description),
/// with the marginal calibration of every pair as the fallback of small and unseen groups.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupCalibration<G: Ord> {
    marginal: Calibration,
    groups: BTreeMap<G, Calibration>,
    config: MondrianConfig,
}

impl<G: Ord + Clone> GroupCalibration<G> {
    /// Scores the calibration pairs once, in order (a randomised method draws one uniform per
    /// pair from `rng`, as [`Calibration::fit`] does), and sorts each group's scores;
    /// `groups[i]` is pair i's group. The marginal calibration is the one [`Calibration::fit`]
    /// makes of the same pairs with the same draws.
    ///
    /// # Errors
    ///
    /// As [`Calibration::fit`], and [`ConformalError::LengthMismatch`] when `groups` is not one
    /// per pair.
    pub fn fit<P: AsRef<[f64]>, R: Rng + ?Sized>(
        method: Method,
        probs: &[P],
        labels: &[usize],
        groups: &[G],
        config: MondrianConfig,
        rng: &mut R,
    ) -> Result<Self, ConformalError> {
        check_lengths("calibration groups", probs.len(), groups.len())?;
        let scores = nonconformity_scores(&method, probs, labels, rng)?;
        let offer = if method.offers_a_set() {
            Some(nonconformity_scores(&Method::LacPlus1, probs, labels, rng)?)
        } else {
            None
        };
        let mut by_group: BTreeMap<G, (Vec<f64>, Vec<f64>)> = BTreeMap::new();
        for (i, g) in groups.iter().enumerate() {
            let entry = by_group.entry(g.clone()).or_default();
            entry.0.push(scores[i]);
            if let Some(o) = &offer {
                entry.1.push(o[i]);
            }
        }
        let groups = by_group
            .into_iter()
            .map(|(g, (s, o))| (g, (s, offer.as_ref().map(|_| o))))
            .collect();
        Self::from_group_scores(method, groups, config)
    }

    /// The calibration from each group's scores (and, for a method that offers a set, the LAC
    /// scores of the same pairs), as [`GroupCalibration::group_scores`] gives them back; the
    /// marginal calibration is that of every group's scores together.
    ///
    /// # Errors
    ///
    /// No group, an empty group, a NaN score, or offer scores missing, extra or of another
    /// length than the group's own.
    pub fn from_group_scores(
        method: Method,
        groups: BTreeMap<G, (Vec<f64>, Option<Vec<f64>>)>,
        config: MondrianConfig,
    ) -> Result<Self, ConformalError> {
        method.validate()?;
        let mut all = Vec::new();
        let mut all_offer = Vec::new();
        let mut out = BTreeMap::new();
        for (g, (scores, offer)) in groups {
            all.extend_from_slice(&scores);
            if let Some(o) = &offer {
                all_offer.extend_from_slice(o);
            }
            out.insert(g, calibration_from(method, scores, offer)?);
        }
        let offer = method.offers_a_set().then_some(all_offer);
        Ok(Self {
            marginal: calibration_from(method, all, offer)?,
            groups: out,
            config,
        })
    }

    /// The method.
    pub fn method(&self) -> Method {
        self.marginal.method()
    }

    /// Number of calibration pairs in all.
    pub fn n(&self) -> usize {
        self.marginal.n()
    }

    /// The calibration of every pair together (the fallback).
    pub fn marginal(&self) -> &Calibration {
        &self.marginal
    }

    /// Number of calibration pairs per group, in group order.
    pub fn group_sizes(&self) -> BTreeMap<G, usize> {
        self.groups
            .iter()
            .map(|(g, c)| (g.clone(), c.n()))
            .collect()
    }

    /// Each group's scores, ascending, with the LAC scores of its offered sets for a method that
    /// offers one: what [`GroupCalibration::from_group_scores`] reads back.
    pub fn group_scores(&self) -> BTreeMap<G, (Vec<f64>, Option<Vec<f64>>)> {
        self.groups
            .iter()
            .map(|(g, c)| {
                (
                    g.clone(),
                    (c.scores().to_vec(), c.offer_scores().map(<[f64]>::to_vec)),
                )
            })
            .collect()
    }

    /// The predictor at `alpha`: its own q_hat for a group of at least
    /// [`MondrianConfig::min_group_size`] pairs, the marginal one for the rest.
    ///
    /// # Errors
    ///
    /// [`ConformalError::AlphaOutOfRange`].
    pub fn predictor(&self, alpha: f64) -> Result<GroupPredictor<G>, ConformalError> {
        let mut groups = BTreeMap::new();
        for (g, c) in &self.groups {
            if c.n() >= self.config.min_group_size {
                groups.insert(g.clone(), c.predictor(alpha)?);
            }
        }
        Ok(GroupPredictor {
            marginal: self.marginal.predictor(alpha)?,
            groups,
        })
    }

    /// The metrics of the sets on labelled test rows at each alpha (`groups[i]` is row i's
    /// group), as [`crate::sweep`] gives them for one calibration: each row is ranked once, a
    /// randomised method draws one uniform per row (in order) and keeps it for every alpha, and
    /// at each alpha a row's set is the one [`GroupPredictor::predict`] forms.
    ///
    /// # Errors
    ///
    /// No test rows, lengths that do not pair up, a bad row or label, alpha out of range.
    pub fn sweep<P: AsRef<[f64]>, R: Rng + ?Sized>(
        &self,
        test_probs: &[P],
        test_labels: &[usize],
        test_groups: &[G],
        alphas: &[f64],
        rng: &mut R,
    ) -> Result<Vec<(f64, crate::SetMetrics)>, ConformalError> {
        check_lengths("test labels", test_probs.len(), test_labels.len())?;
        check_lengths("test groups", test_probs.len(), test_groups.len())?;
        if test_probs.is_empty() {
            return Err(ConformalError::NoRows { what: "test" });
        }
        for &a in alphas {
            check_alpha(a)?;
        }
        let method = self.method();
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
                let top = p[row.order[0]];
                Ok((row, rank, top))
            })
            .collect::<Result<Vec<_>, ConformalError>>()?;
        alphas
            .iter()
            .map(|&alpha| {
                let predictor = self.predictor(alpha)?;
                let mut acc = SetTally::default();
                for ((row, rank, top), g) in rows.iter().zip(test_groups) {
                    let p = predictor.for_group(g);
                    let q = p.quantile().qhat;
                    let offer = p.offer_quantile().map(|o| o.qhat);
                    let size = set_size(&method, row, *top, q, offer);
                    acc.add(size, row.len(), *rank < size);
                }
                Ok((alpha, acc.finish("test")?))
            })
            .collect()
    }
}

/// The calibration of `method` from scores (and offer scores when it offers a set).
fn calibration_from(
    method: Method,
    scores: Vec<f64>,
    offer: Option<Vec<f64>>,
) -> Result<Calibration, ConformalError> {
    match (method.offers_a_set(), offer) {
        (true, Some(o)) => Calibration::with_offer(method, scores, o),
        (false, None) => Calibration::from_scores(method, scores),
        (true, None) => Err(ConformalError::InvalidParameter {
            name: "group calibration",
            reason: format!(
                "{} needs the LAC scores of the sets it offers in every group",
                method.name()
            ),
        }),
        (false, Some(_)) => Err(ConformalError::InvalidParameter {
            name: "group calibration",
            reason: format!("{} offers no set of its own", method.name()),
        }),
    }
}

/// Forms the sets of rows by their group: the predictor of the row's group, or the marginal one
/// for a group that has none.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupPredictor<G: Ord> {
    marginal: Predictor,
    groups: BTreeMap<G, Predictor>,
}

impl<G: Ord> GroupPredictor<G> {
    /// The predictor of rows of `group` (its own, or the marginal one).
    pub fn for_group(&self, group: &G) -> &Predictor {
        self.groups.get(group).unwrap_or(&self.marginal)
    }

    /// Whether rows of `group` fall back to the marginal predictor.
    pub fn uses_fallback(&self, group: &G) -> bool {
        !self.groups.contains_key(group)
    }

    /// The marginal predictor.
    pub fn marginal(&self) -> &Predictor {
        &self.marginal
    }

    /// The method.
    pub fn method(&self) -> Method {
        self.marginal.method()
    }

    /// The set of one row of `group` (a randomised method draws one uniform).
    ///
    /// # Errors
    ///
    /// [`ConformalError`] for a row that is not a probability vector.
    pub fn predict<R: Rng + ?Sized>(
        &self,
        probs: &[f64],
        group: &G,
        rng: &mut R,
    ) -> Result<PredictionSet, ConformalError> {
        self.for_group(group).predict(probs, rng)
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

    /// Rows of two kinds: group 0 confident and right, group 1 diffuse (the intended room is
    /// often not the most likely), `n` of each, in random order.
    fn two_kinds(n: usize, seed: u64) -> (Vec<Vec<f64>>, Vec<usize>, Vec<u8>) {
        use rand::Rng;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut probs = Vec::new();
        let mut labels = Vec::new();
        let mut groups = Vec::new();
        for i in 0..2 * n {
            let g = (i % 2) as u8;
            let k = 6;
            let sharp = if g == 0 { 6.0 } else { 1.0 };
            let label = rng.random_range(0..k);
            let logits: Vec<f64> = (0..k)
                .map(|j| {
                    let base = if j == label { sharp } else { 0.0 };
                    base + 2.0 * rng.random::<f64>()
                })
                .collect();
            let z: f64 = logits.iter().map(|l| l.exp()).sum();
            probs.push(logits.iter().map(|l| l.exp() / z).collect());
            labels.push(label);
            groups.push(g);
        }
        (probs, labels, groups)
    }

    fn coverage_of(sets: &[PredictionSet], labels: &[usize], keep: impl Fn(usize) -> bool) -> f64 {
        let (mut hit, mut n) = (0usize, 0usize);
        for (i, (s, &l)) in sets.iter().zip(labels).enumerate() {
            if keep(i) {
                n += 1;
                hit += usize::from(s.contains(l));
            }
        }
        hit as f64 / n as f64
    }

    #[test]
    fn a_row_group_calibration_covers_each_group_where_the_marginal_one_does_not() {
        let (cp, cl, cg) = two_kinds(1000, 1);
        let (tp, tl, tg) = two_kinds(10_000, 2);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let cal = GroupCalibration::fit(
            Method::Lac,
            &cp,
            &cl,
            &cg,
            MondrianConfig::default(),
            &mut rng,
        )
        .unwrap();
        assert_eq!(cal.group_sizes(), BTreeMap::from([(0, 1000), (1, 1000)]));
        // The marginal calibration is the one of every pair.
        let plain = Calibration::fit(Method::Lac, &cp, &cl, &mut rng).unwrap();
        assert_eq!(cal.marginal(), &plain);
        let alpha = 0.1;
        let grouped = cal.predictor(alpha).unwrap();
        let marginal = plain.predictor(alpha).unwrap();
        let sets_g: Vec<PredictionSet> = tp
            .iter()
            .zip(&tg)
            .map(|(p, g)| grouped.predict(p, g, &mut rng).unwrap())
            .collect();
        let sets_m = marginal.predict_all(&tp, &mut rng).unwrap();
        for g in [0u8, 1] {
            let cov_g = coverage_of(&sets_g, &tl, |i| tg[i] == g);
            assert!((cov_g - (1.0 - alpha)).abs() < 0.02, "group {g}: {cov_g}");
        }
        // Pooled, the confident rows are over-covered and the diffuse ones under-covered.
        let cov_m0 = coverage_of(&sets_m, &tl, |i| tg[i] == 0);
        let cov_m1 = coverage_of(&sets_m, &tl, |i| tg[i] == 1);
        assert!(cov_m0 > 0.95 && cov_m1 < 0.85, "{cov_m0} {cov_m1}");
        assert!(grouped.uses_fallback(&7) && !grouped.uses_fallback(&1));
        assert_eq!(grouped.for_group(&7), grouped.marginal());
    }

    /// One row of kind `g` (0 sharp, 1 diffuse) with its intended room, as [`two_kinds`] draws
    /// them.
    fn row_of_kind(g: u8, rng: &mut ChaCha8Rng) -> (Vec<f64>, usize) {
        use rand::Rng;
        let k = 6;
        let sharp = if g == 0 { 6.0 } else { 1.0 };
        let label = rng.random_range(0..k);
        let logits: Vec<f64> = (0..k)
            .map(|j| if j == label { sharp } else { 0.0 } + 2.0 * rng.random::<f64>())
            .collect();
        let z: f64 = logits.iter().map(|l| l.exp()).sum();
        (logits.iter().map(|l| l.exp() / z).collect(), label)
    }

    /// The finite-sample guarantee within each group: with n_g calibration pairs of group g and
    /// continuous scores (LAC), a test pair of group g is covered with probability exactly
    /// k_g / (n_g + 1), k_g = ceil((n_g + 1)(1 - alpha)), in [1 - alpha, 1 - alpha + 1/(n_g + 1)).
    /// The groups are of different sizes, so each has its own k_g; over `TRIALS` independent
    /// calibrations the mean coverage of each group's test pairs must lie within 5 standard
    /// errors of its own k_g / (n_g + 1), while the marginal calibration of the same pairs
    /// misses the diffuse group's target by far more.
    #[test]
    fn each_group_s_coverage_is_its_own_finite_sample_rank_over_many_calibrations() {
        const TRIALS: usize = 400;
        const TEST_PER_GROUP: usize = 200;
        let alpha = 0.1;
        let sizes = [40usize, 24];
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut per_trial = [Vec::new(), Vec::new()];
        let mut marginal_diffuse = Vec::new();
        for _ in 0..TRIALS {
            let (mut probs, mut labels, mut groups) = (Vec::new(), Vec::new(), Vec::new());
            for (g, &n) in sizes.iter().enumerate() {
                for _ in 0..n {
                    let (p, l) = row_of_kind(g as u8, &mut rng);
                    probs.push(p);
                    labels.push(l);
                    groups.push(g as u8);
                }
            }
            let config = MondrianConfig { min_group_size: 20 };
            let cal =
                GroupCalibration::fit(Method::Lac, &probs, &labels, &groups, config, &mut rng)
                    .unwrap();
            let pred = cal.predictor(alpha).unwrap();
            let marginal = cal.marginal().predictor(alpha).unwrap();
            for g in 0..2u8 {
                assert!(!pred.uses_fallback(&g));
                // The group's q_hat is the k_g-th smallest of its own scores.
                let q = pred.for_group(&g).quantile();
                let n = sizes[usize::from(g)];
                let k = ((n + 1) as f64 * (1.0 - alpha)).ceil() as usize;
                assert_eq!((q.n, q.k), (n, k));
                let (mut hit, mut hit_marginal) = (0usize, 0usize);
                for _ in 0..TEST_PER_GROUP {
                    let (p, l) = row_of_kind(g, &mut rng);
                    hit += usize::from(pred.predict(&p, &g, &mut rng).unwrap().contains(l));
                    hit_marginal +=
                        usize::from(marginal.predict(&p, &mut rng).unwrap().contains(l));
                }
                per_trial[usize::from(g)].push(hit as f64 / TEST_PER_GROUP as f64);
                if g == 1 {
                    marginal_diffuse.push(hit_marginal as f64 / TEST_PER_GROUP as f64);
                }
            }
        }
        for (g, &n) in sizes.iter().enumerate() {
            let k = ((n + 1) as f64 * (1.0 - alpha)).ceil();
            let want = k / (n + 1) as f64;
            assert!(want >= 1.0 - alpha && want < 1.0 - alpha + 1.0 / (n + 1) as f64);
            let xs = &per_trial[g];
            let mean = xs.iter().sum::<f64>() / TRIALS as f64;
            let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (TRIALS - 1) as f64;
            let se = (var / TRIALS as f64).sqrt();
            assert!(
                (mean - want).abs() <= 5.0 * se + 1e-9,
                "group {g} (n = {n}): mean coverage {mean}, want {want} +- {}",
                5.0 * se
            );
        }
        let pooled = marginal_diffuse.iter().sum::<f64>() / TRIALS as f64;
        assert!(
            pooled < 1.0 - alpha - 0.05,
            "pooled coverage of the diffuse group {pooled}"
        );
    }

    #[test]
    fn a_group_sweep_forms_the_predictor_s_sets_at_every_alpha() {
        let (cp, cl, cg) = two_kinds(200, 4);
        let (tp, tl, tg) = two_kinds(300, 5);
        let mut rng = ChaCha8Rng::seed_from_u64(6);
        let offer = Method::AskWhenUnsure { offer_alpha: 0.1 };
        for method in [Method::LacPlus1, Method::Aps { randomized: false }, offer] {
            let cal =
                GroupCalibration::fit(method, &cp, &cl, &cg, MondrianConfig::default(), &mut rng)
                    .unwrap();
            let alphas = [0.0, 0.05, 0.1, 0.3, 1.0];
            let swept = cal.sweep(&tp, &tl, &tg, &alphas, &mut rng).unwrap();
            for (alpha, metrics) in swept {
                let p = cal.predictor(alpha).unwrap();
                let sets: Vec<PredictionSet> = tp
                    .iter()
                    .zip(&tg)
                    .map(|(row, g)| p.predict(row, g, &mut rng).unwrap())
                    .collect();
                let want = crate::SetMetrics::from_sets(&sets, &tl).unwrap();
                assert_eq!(metrics, want, "{} at {alpha}", method.name());
            }
            // The scores read back give the same calibration.
            let back = GroupCalibration::from_group_scores(method, cal.group_scores(), cal.config)
                .unwrap();
            assert_eq!(back, cal);
        }
        assert!(cal_err_without_offer());
    }

    fn cal_err_without_offer() -> bool {
        let method = Method::AskWhenUnsure { offer_alpha: 0.1 };
        let groups = BTreeMap::from([(0u8, (vec![0.1, 0.2], None))]);
        GroupCalibration::from_group_scores(method, groups, MondrianConfig::default()).is_err()
    }

    #[test]
    fn prepared_pairs_give_the_group_calibration_s_metrics() {
        let (p, l, g) = two_kinds(300, 7);
        let groups: Vec<usize> = g.iter().map(|&x| usize::from(x)).collect();
        let cal: Vec<usize> = (0..300).collect();
        let test: Vec<usize> = (300..600).collect();
        let offer = Method::AskWhenUnsure { offer_alpha: 0.2 };
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        for method in [Method::LacPlus1, offer] {
            let prepared = crate::PreparedPairs::new(method, &p, &l).unwrap().unwrap();
            let config = MondrianConfig { min_group_size: 30 };
            let fit = GroupCalibration::fit(
                method,
                &p[..300],
                &l[..300],
                &groups[..300],
                config,
                &mut rng,
            )
            .unwrap();
            for alpha in [0.05, 0.1, 0.5] {
                let got = prepared
                    .group_metrics(&cal, &test, &groups, alpha, 30)
                    .unwrap();
                let pred = fit.predictor(alpha).unwrap();
                let sets: Vec<PredictionSet> = test
                    .iter()
                    .map(|&i| pred.predict(&p[i], &groups[i], &mut rng).unwrap())
                    .collect();
                let want = crate::SetMetrics::from_sets(&sets, &l[300..]).unwrap();
                assert_eq!(got, want, "{} at {alpha}", method.name());
            }
        }
    }
}
