//! The score functions (LAC, LAC + 1, never-empty LAC, APS, RAPS), calibration and set
//! prediction.

use rand::Rng;

use crate::calibrate::{Quantile, SortedScores};
use crate::{
    ConformalError, PredictionSet, check_alpha, check_lengths, validate_pair, validate_probs,
};

/// How non-conformity is scored and how a set is formed from q_hat.
///
/// With p the probabilities of a row, ranks taken by descending probability (ties: lower index
/// first) and m_r the *mass* of the room at 0-based rank r (its probability, plus lambda when
/// r >= k_reg for RAPS), M_r = m_0 + ... + m_{r-1} is the mass ranked before it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Least ambiguous set (the paper's score): s = 1 - p(label); the set is every room with
    /// 1 - p <= q_hat.
    Lac,
    /// The paper's rule as written, k = sup{k' : s(k') <= q_hat} + 1: the LAC set plus the
    /// next room in rank order, so always at least the top room (calibrated with LAC scores;
    /// more conservative than LAC). The headline method, because it is the paper's.
    LacPlus1,
    /// LAC that never returns an empty set: the LAC set, or the most likely room when no room
    /// passes (calibrated with LAC scores). It shows what the empty-set convention alone does
    /// to LAC's curves; its coverage is at least LAC's.
    LacNonEmpty,
    /// Adaptive prediction sets (Romano, Sesia and Candes 2020).
    ///
    /// Non-randomised: s = M_r + m_r for the label at rank r; a room is in the set when the mass
    /// before it is below q_hat (or the mass through it is at most q_hat), so the room that
    /// crosses the threshold is included: never empty unless q_hat = -inf, conservative.
    /// Randomised: s = M_r + u m_r with u uniform in [0, 1), drawn per pair from the caller's RNG;
    /// a room is in the set when M_r + u m_r <= q_hat with one u per test row: exactly valid,
    /// and sets may be empty.
    Aps {
        /// Whether to randomise (exact coverage) or include the crossing room (conservative).
        randomized: bool,
    },
    /// Regularised APS (Angelopoulos, Bates, Malik and Jordan 2021): APS with every room from
    /// 0-based rank `k_reg` on carrying `lambda` extra mass, which keeps sets small when the
    /// scorer spreads probability over many rooms.
    Raps {
        /// Penalty per room beyond the first `k_reg` (non-negative; 0 is APS).
        lambda: f64,
        /// Number of top-ranked rooms without penalty.
        k_reg: usize,
        /// As for [`Method::Aps`].
        randomized: bool,
    },
    /// Calibrates when to ask rather than which rooms to list: conformal risk control
    /// (Angelopoulos, Bates, Fisch, Lei and Schuster 2022) of the unassisted error. The agent
    /// acts alone on the top room when its probability exceeds a threshold t calibrated at
    /// alpha, and otherwise asks, offering the paper's rule's set (LAC + 1) calibrated at
    /// `offer_alpha`, with at least two rooms. Sweeping alpha moves only when it asks; the sets
    /// it offers keep their coverage.
    ///
    /// The loss of a calibration pair at t is 1 when the agent would act on a wrong room
    /// without asking (its top room is not the intended one and its probability is above t).
    /// The loss never increases with t, and t is the smallest threshold whose bound
    /// (n / (n + 1)) R_n(t) + 1 / (n + 1) is at most alpha. With the score s_i = p_top when the
    /// top room is wrong and 0 when it is right, R_n(t) = #{s_i > t} / n, and that t is exactly
    /// q_hat of the scores s_i, the k-th smallest with k = ceil((n + 1)(1 - alpha)): so the
    /// unassisted error on an exchangeable test pair is at most alpha. q_hat = +inf (alpha
    /// below 1 / (n + 1)) asks always; -inf (alpha = 1) never asks.
    AskWhenUnsure {
        /// The error rate of the offered sets (in [0, 1]; 0.1 by default in the experiment).
        offer_alpha: f64,
    },
}

impl Method {
    /// The name used on the command line: `lac`, `lac-plus1`, `lac-nonempty`, `aps`, `raps`,
    /// `ask-when-unsure`.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Lac => "lac",
            Method::LacPlus1 => "lac-plus1",
            Method::LacNonEmpty => "lac-nonempty",
            Method::Aps { .. } => "aps",
            Method::Raps { .. } => "raps",
            Method::AskWhenUnsure { .. } => "ask-when-unsure",
        }
    }

    /// Whether calibration and prediction draw from the RNG.
    pub fn is_randomized(&self) -> bool {
        match self {
            Method::Lac | Method::LacPlus1 | Method::LacNonEmpty | Method::AskWhenUnsure { .. } => {
                false
            }
            Method::Aps { randomized } | Method::Raps { randomized, .. } => *randomized,
        }
    }

    /// Checks the parameters (RAPS lambda finite and non-negative, the offered sets' alpha in
    /// [0, 1]).
    pub fn validate(&self) -> Result<(), ConformalError> {
        if let Method::AskWhenUnsure { offer_alpha } = self {
            check_alpha(*offer_alpha)?;
        }
        if let Method::Raps { lambda, .. } = self
            && !(lambda.is_finite() && *lambda >= 0.0)
        {
            return Err(ConformalError::InvalidParameter {
                name: "lambda",
                reason: format!("must be a finite non-negative number, got {lambda}"),
            });
        }
        Ok(())
    }

    fn penalty(&self) -> Option<(f64, usize)> {
        match self {
            Method::Raps { lambda, k_reg, .. } => Some((*lambda, *k_reg)),
            _ => None,
        }
    }

    /// Whether rooms are ranked with LAC's statistic 1 - p (for [`Method::AskWhenUnsure`],
    /// that of the set it offers).
    fn is_lac(&self) -> bool {
        matches!(
            self,
            Method::Lac | Method::LacPlus1 | Method::LacNonEmpty | Method::AskWhenUnsure { .. }
        )
    }

    /// Whether calibration also holds the LAC scores of the sets offered when the agent asks.
    pub fn offers_a_set(&self) -> bool {
        matches!(self, Method::AskWhenUnsure { .. })
    }

    /// Whether the set rule adds the most likely room left out to a set of `len` rooms that
    /// pass q_hat: always for LAC + 1 (and the set [`Method::AskWhenUnsure`] offers), to an
    /// empty set for never-empty LAC.
    pub(crate) fn adds_next_room(&self, len: usize) -> bool {
        match self {
            Method::LacPlus1 | Method::AskWhenUnsure { .. } => true,
            Method::LacNonEmpty => len == 0,
            _ => false,
        }
    }

    /// The size of the set this method forms when `prefix` of the `k` rooms pass q_hat.
    pub(crate) fn adjust_size(&self, prefix: usize, k: usize) -> usize {
        if self.adds_next_room(prefix) {
            (prefix + 1).min(k)
        } else {
            prefix
        }
    }
}

/// Room indices ranked by descending probability, ties by ascending index (a strict total order,
/// so an unstable sort is deterministic).
pub(crate) fn rank_order(probs: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..probs.len()).collect();
    order.sort_unstable_by(|&a, &b| probs[b].total_cmp(&probs[a]).then(a.cmp(&b)));
    order
}

fn mass(p: f64, rank: usize, penalty: Option<(f64, usize)>) -> f64 {
    match penalty {
        Some((lambda, k_reg)) if rank >= k_reg => p + lambda,
        _ => p,
    }
}

/// A row in rank order with the statistic its set rule compares with q_hat at each rank.
///
/// Calibration scores and test statistics come from the same accumulation in the same order, so
/// the score of the true room equals, bit for bit, the statistic it is tested with.
#[derive(Debug, Clone)]
pub(crate) struct RankedRow {
    /// Room indices, most likely first.
    pub(crate) order: Vec<usize>,
    /// LAC: 1 - p. APS: the mass before the room (plus u times its own when randomised).
    stat: Vec<f64>,
    /// Non-randomised APS only: the mass through the room.
    through: Vec<f64>,
}

impl RankedRow {
    /// Ranks a validated row; `u` is the row's uniform draw for randomised methods.
    pub(crate) fn new(method: &Method, probs: &[f64], u: f64) -> Self {
        let order = rank_order(probs);
        let k = probs.len();
        let mut stat = Vec::with_capacity(k);
        let mut through = Vec::new();
        if method.is_lac() {
            stat.extend(order.iter().map(|&j| 1.0 - probs[j]));
        } else {
            let penalty = method.penalty();
            let randomized = method.is_randomized();
            if !randomized {
                through.reserve(k);
            }
            let mut before = 0.0;
            for (r, &j) in order.iter().enumerate() {
                let m = mass(probs[j], r, penalty);
                if randomized {
                    stat.push(before + u * m);
                } else {
                    stat.push(before);
                    through.push(before + m);
                }
                before += m;
            }
        }
        Self {
            order,
            stat,
            through,
        }
    }

    /// Number of rooms.
    pub(crate) fn len(&self) -> usize {
        self.order.len()
    }

    /// Whether the room at `rank` passes the set rule against `q`.
    pub(crate) fn passes(&self, rank: usize, q: f64) -> bool {
        if self.through.is_empty() {
            self.stat[rank] <= q
        } else {
            self.stat[rank] < q || self.through[rank] <= q
        }
    }

    /// Number of leading ranks that pass against `q`. The statistics never decrease with rank,
    /// so the passing ranks are a prefix and a binary search finds its end.
    pub(crate) fn prefix_len(&self, q: f64) -> usize {
        let (mut lo, mut hi) = (0, self.len());
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if self.passes(mid, q) {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        lo
    }

    /// The rank of `room`.
    pub(crate) fn rank_of(&self, room: usize) -> usize {
        self.order
            .iter()
            .position(|&j| j == room)
            .unwrap_or(self.len())
    }
}

/// Draws the uniform of one row when the method is randomised (0 otherwise, without drawing, so
/// deterministic methods leave the RNG untouched).
pub(crate) fn draw_u<G: Rng + ?Sized>(method: &Method, rng: &mut G) -> f64 {
    if method.is_randomized() {
        rng.random::<f64>()
    } else {
        0.0
    }
}

/// The non-conformity score of a validated pair (for [`Method::AskWhenUnsure`], its risk score:
/// the top room's probability when the top room is wrong, else 0).
pub(crate) fn score_of(method: &Method, probs: &[f64], label: usize, u: f64) -> f64 {
    if let Method::AskWhenUnsure { .. } = method {
        let top = rank_order(probs)[0];
        return if top == label { 0.0 } else { probs[top] };
    }
    if method.is_lac() {
        return 1.0 - probs[label];
    }
    let row = RankedRow::new(method, probs, u);
    let rank = row.rank_of(label);
    if row.through.is_empty() {
        row.stat[rank]
    } else {
        row.through[rank]
    }
}

/// The non-conformity score of every calibration pair, in order. Randomised methods draw one
/// uniform per pair from `rng`, in order.
pub fn nonconformity_scores<P: AsRef<[f64]>, G: Rng + ?Sized>(
    method: &Method,
    probs: &[P],
    labels: &[usize],
    rng: &mut G,
) -> Result<Vec<f64>, ConformalError> {
    method.validate()?;
    check_lengths("calibration labels", probs.len(), labels.len())?;
    if probs.is_empty() {
        return Err(ConformalError::EmptyCalibration);
    }
    probs
        .iter()
        .zip(labels)
        .enumerate()
        .map(|(i, (p, &label))| {
            let p = p.as_ref();
            validate_pair(i, p, label)?;
            let u = draw_u(method, rng);
            Ok(score_of(method, p, label, u))
        })
        .collect()
}

/// Sorted calibration scores of one method: q_hat at any alpha in constant time.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    method: Method,
    scores: SortedScores,
    /// [`Method::AskWhenUnsure`] only: the LAC scores of the same pairs, for the offered sets.
    offer: Option<SortedScores>,
}

impl Calibration {
    /// Scores the calibration pairs (`probs[i]` over the rooms of pair i's floor, `labels[i]`
    /// the intended room) and sorts the scores once.
    pub fn fit<P: AsRef<[f64]>, G: Rng + ?Sized>(
        method: Method,
        probs: &[P],
        labels: &[usize],
        rng: &mut G,
    ) -> Result<Self, ConformalError> {
        let scores = nonconformity_scores(&method, probs, labels, rng)?;
        let offer = if method.offers_a_set() {
            let lac = nonconformity_scores(&Method::LacPlus1, probs, labels, rng)?;
            Some(SortedScores::new(lac)?)
        } else {
            None
        };
        Ok(Self {
            method,
            scores: SortedScores::new(scores)?,
            offer,
        })
    }

    /// Calibration from scores computed elsewhere with `method`'s score function. A method
    /// that offers a set ([`Method::AskWhenUnsure`]) needs [`Calibration::with_offer`].
    pub fn from_scores(method: Method, scores: Vec<f64>) -> Result<Self, ConformalError> {
        method.validate()?;
        if method.offers_a_set() {
            return Err(ConformalError::InvalidParameter {
                name: "calibration",
                reason: format!(
                    "{} also needs the LAC scores of the sets it offers (Calibration::with_offer)",
                    method.name()
                ),
            });
        }
        Ok(Self {
            method,
            scores: SortedScores::new(scores)?,
            offer: None,
        })
    }

    /// Calibration of a method that offers a set when it asks, from its own scores and the LAC
    /// scores of the same pairs.
    pub fn with_offer(
        method: Method,
        scores: Vec<f64>,
        offer_scores: Vec<f64>,
    ) -> Result<Self, ConformalError> {
        method.validate()?;
        if !method.offers_a_set() {
            return Err(ConformalError::InvalidParameter {
                name: "calibration",
                reason: format!("{} offers no set of its own", method.name()),
            });
        }
        check_lengths("offer scores", scores.len(), offer_scores.len())?;
        Ok(Self {
            method,
            scores: SortedScores::new(scores)?,
            offer: Some(SortedScores::new(offer_scores)?),
        })
    }

    /// The LAC scores of the offered sets, ascending ([`Method::AskWhenUnsure`] only).
    pub fn offer_scores(&self) -> Option<&[f64]> {
        self.offer.as_ref().map(SortedScores::as_slice)
    }

    /// q_hat of the offered sets, at the method's `offer_alpha` ([`Method::AskWhenUnsure`]
    /// only).
    pub(crate) fn offer_quantile(&self) -> Result<Option<Quantile>, ConformalError> {
        match (self.method, &self.offer) {
            (Method::AskWhenUnsure { offer_alpha }, Some(o)) => o.quantile(offer_alpha).map(Some),
            _ => Ok(None),
        }
    }

    /// The method.
    pub fn method(&self) -> Method {
        self.method
    }

    /// Number of calibration pairs (n).
    pub fn n(&self) -> usize {
        self.scores.len()
    }

    /// The scores, ascending.
    pub fn scores(&self) -> &[f64] {
        self.scores.as_slice()
    }

    /// q_hat at `alpha`.
    pub fn quantile(&self, alpha: f64) -> Result<Quantile, ConformalError> {
        self.scores.quantile(alpha)
    }

    /// The set predictor at `alpha`.
    pub fn predictor(&self, alpha: f64) -> Result<Predictor, ConformalError> {
        Ok(Predictor {
            method: self.method,
            quantile: self.quantile(alpha)?,
            offer: self.offer_quantile()?,
        })
    }
}

/// Forms prediction sets from a method and its q_hat.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Predictor {
    method: Method,
    quantile: Quantile,
    /// [`Method::AskWhenUnsure`] only: q_hat of the offered sets.
    offer: Option<Quantile>,
}

impl Predictor {
    /// A predictor from a method and a quantile of scores of that method (for
    /// [`Method::AskWhenUnsure`], [`Predictor::asking`]).
    pub fn new(method: Method, quantile: Quantile) -> Result<Self, ConformalError> {
        method.validate()?;
        if method.offers_a_set() {
            return Err(ConformalError::InvalidParameter {
                name: "predictor",
                reason: format!(
                    "{} also needs the quantile of the sets it offers (Predictor::asking)",
                    method.name()
                ),
            });
        }
        Ok(Self {
            method,
            quantile,
            offer: None,
        })
    }

    /// The predictor of [`Method::AskWhenUnsure`]: act alone when the top room's probability
    /// exceeds `threshold.qhat`, else offer the LAC + 1 set of `offer.qhat`.
    pub fn asking(threshold: Quantile, offer: Quantile) -> Self {
        Self {
            method: Method::AskWhenUnsure {
                offer_alpha: offer.alpha,
            },
            quantile: threshold,
            offer: Some(offer),
        }
    }

    /// The quantile of the offered sets ([`Method::AskWhenUnsure`] only).
    pub fn offer_quantile(&self) -> Option<Quantile> {
        self.offer
    }

    /// The method.
    pub fn method(&self) -> Method {
        self.method
    }

    /// The quantile in use.
    pub fn quantile(&self) -> Quantile {
        self.quantile
    }

    /// The set of one row (errors name it row 0). Randomised methods draw one uniform.
    pub fn predict<G: Rng + ?Sized>(
        &self,
        probs: &[f64],
        rng: &mut G,
    ) -> Result<PredictionSet, ConformalError> {
        self.predict_row(0, probs, rng)
    }

    /// The sets of many rows, in order (errors name the row). Randomised methods draw one uniform
    /// per row, in order.
    pub fn predict_all<P: AsRef<[f64]>, G: Rng + ?Sized>(
        &self,
        rows: &[P],
        rng: &mut G,
    ) -> Result<Vec<PredictionSet>, ConformalError> {
        rows.iter()
            .enumerate()
            .map(|(i, p)| self.predict_row(i, p.as_ref(), rng))
            .collect()
    }

    fn predict_row<G: Rng + ?Sized>(
        &self,
        row: usize,
        probs: &[f64],
        rng: &mut G,
    ) -> Result<PredictionSet, ConformalError> {
        validate_probs(row, probs)?;
        let q = self.quantile.qhat;
        let k = probs.len();
        let rooms = match self.method {
            Method::Lac | Method::LacPlus1 | Method::LacNonEmpty => {
                // A scan and a sort of the members only: sets are usually much smaller than K.
                let mut rooms: Vec<usize> = (0..k).filter(|&j| 1.0 - probs[j] <= q).collect();
                rooms.sort_unstable_by(|&a, &b| probs[b].total_cmp(&probs[a]).then(a.cmp(&b)));
                if self.method.adds_next_room(rooms.len())
                    && let Some(next) = most_likely_outside(probs, &rooms)
                {
                    rooms.push(next);
                }
                rooms
            }
            Method::Aps { .. } | Method::Raps { .. } => {
                let u = draw_u(&self.method, rng);
                let ranked = RankedRow::new(&self.method, probs, u);
                let len = ranked.prefix_len(q);
                let mut order = ranked.order;
                order.truncate(len);
                order
            }
            Method::AskWhenUnsure { .. } => {
                let ranked = RankedRow::new(&self.method, probs, 0.0);
                let offer = self.offer.map_or(f64::INFINITY, |o| o.qhat);
                let len = ask_size(probs[ranked.order[0]], q, &ranked, offer);
                let mut order = ranked.order;
                order.truncate(len);
                order
            }
        };
        Ok(PredictionSet::from_trusted(rooms, k))
    }
}

/// A row ranked once for one non-randomised method ([`Predictor::rank`]): the set that method
/// forms at any q_hat is a prefix of the rank order, found without sorting the row again
/// ([`Predictor::ranked_rooms`]).
#[derive(Debug, Clone)]
pub struct RankedProbs {
    method: Method,
    probs: Vec<f64>,
    row: RankedRow,
}

impl RankedProbs {
    /// How many of the first rooms [`Predictor::predict`] would keep at q_hat = `q` (`None`
    /// when its set is not a prefix of the rank order: see [`Predictor::ranked_rooms`]).
    fn set_len(&self, q: f64, offer: Option<Quantile>) -> Option<usize> {
        let k = self.row.len();
        Some(match self.method {
            Method::Lac | Method::LacPlus1 | Method::LacNonEmpty => {
                let len = self.row.prefix_len(q);
                if !(self.method.adds_next_room(len) && len < k) {
                    return Some(len);
                }
                // The most likely room left out, ties to the lower index as in `predict`
                // (which compares probabilities with `>=`, so a -0 ties with a +0 too).
                (self.next_outside(len) == self.row.order[len]).then_some(len + 1)?
            }
            Method::Aps { .. } | Method::Raps { .. } => self.row.prefix_len(q),
            Method::AskWhenUnsure { .. } => {
                let offer = offer.map_or(f64::INFINITY, |o| o.qhat);
                ask_size(self.probs[self.row.order[0]], q, &self.row, offer)
            }
        })
    }

    /// The room `most_likely_outside` picks when the first `len` rooms are in the set.
    fn next_outside(&self, len: usize) -> usize {
        let top = self.probs[self.row.order[len]];
        self.row.order[len..]
            .iter()
            .take_while(|&&j| self.probs[j] == top)
            .copied()
            .min()
            .unwrap_or(self.row.order[len])
    }
}

impl Predictor {
    /// Ranks a row for this predictor's method, once for every q_hat of that method.
    ///
    /// # Errors
    ///
    /// [`ConformalError`] for a row that is not a probability vector, or for a randomised
    /// method (its sets draw a uniform per row, so a ranking holds for one set only).
    pub fn rank(&self, probs: &[f64]) -> Result<RankedProbs, ConformalError> {
        validate_probs(0, probs)?;
        if self.method.is_randomized() {
            return Err(ConformalError::InvalidParameter {
                name: "rank",
                reason: format!(
                    "{} is randomised: its sets cannot be formed from a shared ranking",
                    self.method.name()
                ),
            });
        }
        Ok(RankedProbs {
            method: self.method,
            probs: probs.to_vec(),
            row: RankedRow::new(&self.method, probs, 0.0),
        })
    }

    /// The rooms of the set [`Predictor::predict`] forms on the row `ranked` was made of, most
    /// likely first; `None` when `ranked` was made for another method, or when its row ties
    /// rooms in a way only `predict` resolves (a +0 and a -0 probability at the set's edge).
    pub fn ranked_rooms<'r>(&self, ranked: &'r RankedProbs) -> Option<&'r [usize]> {
        if ranked.method != self.method || ranked.row.len() == 0 {
            return None;
        }
        let len = ranked.set_len(self.quantile.qhat, self.offer)?;
        ranked.row.order.get(..len)
    }
}

/// The size of [`Method::AskWhenUnsure`]'s set of a ranked row whose top room has probability
/// `top`: 1 when `top` exceeds the threshold `t`, else the LAC + 1 set of `offer` with at least
/// two rooms (one on a floor of one room).
pub(crate) fn ask_size(top: f64, t: f64, ranked: &RankedRow, offer: f64) -> usize {
    let k = ranked.len();
    if top > t {
        return 1;
    }
    let lac_plus1 = (ranked.prefix_len(offer) + 1).min(k);
    lac_plus1.max(2.min(k))
}

/// The most likely room not in `members` (ties: lower index), or `None` when all are members.
/// LAC sets are closed under ties, so this is the next room in rank order.
fn most_likely_outside(probs: &[f64], members: &[usize]) -> Option<usize> {
    if members.len() == probs.len() {
        return None;
    }
    let mut inside = vec![false; probs.len()];
    for &m in members {
        inside[m] = true;
    }
    let mut best: Option<usize> = None;
    for (j, &p) in probs.iter().enumerate() {
        if inside[j] {
            continue;
        }
        match best {
            Some(b) if probs[b] >= p => {}
            _ => best = Some(j),
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn rng() -> ChaCha8Rng {
        ChaCha8Rng::seed_from_u64(7)
    }

    fn predictor(method: Method, qhat: f64) -> Predictor {
        Predictor::new(
            method,
            Quantile {
                alpha: 0.1,
                n: 10,
                k: 5,
                qhat,
            },
        )
        .unwrap()
    }

    #[test]
    fn a_ranked_row_gives_the_set_predict_forms_at_every_qhat() {
        use rand::Rng;
        let mut r = rng();
        let q = |qhat| Quantile {
            alpha: 0.1,
            n: 10,
            k: 5,
            qhat,
        };
        let methods = [
            Method::Lac,
            Method::LacPlus1,
            Method::LacNonEmpty,
            Method::Aps { randomized: false },
            Method::Raps {
                lambda: 0.05,
                k_reg: 2,
                randomized: false,
            },
        ];
        let mut rows: Vec<Vec<f64>> = (0..200)
            .map(|i| {
                // Rows with ties (a few distinct values) and rows without.
                let k = 1 + i % 9;
                let w: Vec<f64> = (0..k)
                    .map(|_| {
                        if i % 2 == 0 {
                            f64::from(r.random_range(0..3u8))
                        } else {
                            r.random::<f64>()
                        }
                    })
                    .collect();
                let s: f64 = w.iter().sum();
                if s > 0.0 {
                    w.iter().map(|x| x / s).collect()
                } else {
                    vec![1.0 / k as f64; k]
                }
            })
            .collect();
        // A -0 beside a +0 at the edge: `predict` ties them, the rank order does not.
        rows.push(vec![0.5, 0.5, -0.0, 0.0]);
        let mut compared = 0;
        for probs in &rows {
            for qhat in (0..=40).map(|i| f64::from(i) / 40.0) {
                let mut predictors: Vec<Predictor> =
                    methods.iter().map(|&m| predictor(m, qhat)).collect();
                predictors.push(Predictor::asking(q(qhat), q(0.6)));
                for p in &predictors {
                    let ranked = p.rank(probs).unwrap();
                    let set = p.predict(probs, &mut rng()).unwrap();
                    match p.ranked_rooms(&ranked) {
                        Some(rooms) => {
                            assert_eq!(rooms, set.rooms(), "{:?} at {qhat} on {probs:?}", p.method);
                            compared += 1;
                        }
                        // Only the -0 row may fall back to `predict`.
                        None => assert!(probs.iter().any(|x| x.is_sign_negative())),
                    }
                }
            }
        }
        assert!(compared > 10_000, "{compared}");
        // Another method's ranking is refused, and so is a randomised method.
        let lac = predictor(Method::Lac, 0.5).rank(&[0.6, 0.4]).unwrap();
        assert!(
            predictor(Method::LacPlus1, 0.5)
                .ranked_rooms(&lac)
                .is_none()
        );
        assert!(
            predictor(Method::Aps { randomized: true }, 0.5)
                .rank(&[0.6, 0.4])
                .is_err()
        );
    }

    #[test]
    fn lac_keeps_rooms_above_one_minus_qhat() {
        let p = [0.1, 0.5, 0.3, 0.1];
        let set = predictor(Method::Lac, 0.75)
            .predict(&p, &mut rng())
            .unwrap();
        // 1 - p = [0.9, 0.5, 0.7, 0.9]: rooms 1 and 2, most likely first.
        assert_eq!(set.rooms(), &[1, 2]);
        let set = predictor(Method::Lac, 0.4).predict(&p, &mut rng()).unwrap();
        assert!(set.is_empty());
        let set = predictor(Method::Lac, f64::INFINITY)
            .predict(&p, &mut rng())
            .unwrap();
        // Ties (rooms 0 and 3) are ranked by index.
        assert_eq!(set.rooms(), &[1, 2, 0, 3]);
    }

    #[test]
    fn lac_keeps_or_drops_tied_rooms_together() {
        let p = [0.3, 0.4, 0.3];
        let set = predictor(Method::Lac, 0.71)
            .predict(&p, &mut rng())
            .unwrap();
        assert_eq!(set.rooms(), &[1, 0, 2]);
        let set = predictor(Method::Lac, 0.69)
            .predict(&p, &mut rng())
            .unwrap();
        assert_eq!(set.rooms(), &[1]);
    }

    #[test]
    fn never_empty_lac_is_lac_or_the_top_room() {
        let p = [0.1, 0.5, 0.3, 0.1];
        let set = predictor(Method::LacNonEmpty, 0.75)
            .predict(&p, &mut rng())
            .unwrap();
        assert_eq!(set.rooms(), &[1, 2], "a non-empty LAC set is kept");
        for q in [0.4, f64::NEG_INFINITY] {
            let set = predictor(Method::LacNonEmpty, q)
                .predict(&p, &mut rng())
                .unwrap();
            assert_eq!(set.rooms(), &[1], "no room passes: the most likely one");
        }
    }

    #[test]
    fn lac_plus1_adds_the_next_room() {
        let p = [0.1, 0.5, 0.3, 0.1];
        let set = predictor(Method::LacPlus1, 0.75)
            .predict(&p, &mut rng())
            .unwrap();
        assert_eq!(set.rooms(), &[1, 2, 0]);
        // The empty LAC set becomes the top room: sup of the empty set is 0.
        let set = predictor(Method::LacPlus1, f64::NEG_INFINITY)
            .predict(&p, &mut rng())
            .unwrap();
        assert_eq!(set.rooms(), &[1]);
        let set = predictor(Method::LacPlus1, f64::INFINITY)
            .predict(&p, &mut rng())
            .unwrap();
        assert_eq!(set.len(), 4);
    }

    #[test]
    fn aps_includes_the_crossing_room() {
        let p = [0.1, 0.5, 0.3, 0.1];
        // Ranked: room 1 (0.5), room 2 (0.3), room 0 (0.1), room 3 (0.1); mass before each:
        // 0, 0.5, 0.8, 0.9.
        let aps = Method::Aps { randomized: false };
        assert_eq!(
            predictor(aps, 0.6).predict(&p, &mut rng()).unwrap().rooms(),
            &[1, 2]
        );
        assert_eq!(
            predictor(aps, 0.5).predict(&p, &mut rng()).unwrap().rooms(),
            &[1]
        );
        assert_eq!(
            predictor(aps, 0.01)
                .predict(&p, &mut rng())
                .unwrap()
                .rooms(),
            &[1]
        );
        assert!(
            predictor(aps, f64::NEG_INFINITY)
                .predict(&p, &mut rng())
                .unwrap()
                .is_empty()
        );
        // The calibration score is the mass through the label.
        assert!((score_of(&aps, &p, 2, 0.0) - 0.8).abs() < 1e-12);
        assert!((score_of(&aps, &p, 1, 0.0) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn randomized_aps_uses_the_draw() {
        let p = [0.1, 0.5, 0.3, 0.1];
        let aps = Method::Aps { randomized: true };
        // Statistic of rank r: M_r + u m_r. With u = 0.5: 0.25, 0.65, 0.85, 0.95.
        let row = RankedRow::new(&aps, &p, 0.5);
        assert_eq!(row.prefix_len(0.6), 1);
        assert_eq!(row.prefix_len(0.66), 2);
        assert_eq!(row.prefix_len(0.2), 0);
        assert!((score_of(&aps, &p, 2, 0.5) - 0.65).abs() < 1e-12);
        // Non-randomised methods do not touch the RNG.
        let mut a = rng();
        let b = rng();
        let _ = predictor(Method::Lac, 0.5).predict(&p, &mut a).unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn raps_penalises_low_ranks() {
        let p = [0.25, 0.25, 0.25, 0.25];
        let raps = Method::Raps {
            lambda: 0.5,
            k_reg: 1,
            randomized: false,
        };
        // Masses: 0.25, 0.75, 0.75, 0.75; before: 0, 0.25, 1.0, 1.75.
        assert_eq!(
            predictor(raps, 0.9).predict(&p, &mut rng()).unwrap().len(),
            2
        );
        let aps = Method::Aps { randomized: false };
        assert_eq!(
            predictor(aps, 0.9).predict(&p, &mut rng()).unwrap().len(),
            4
        );
        assert!((score_of(&raps, &p, 2, 0.0) - 1.75).abs() < 1e-12);
        assert!(
            Method::Raps {
                lambda: -1.0,
                k_reg: 0,
                randomized: false
            }
            .validate()
            .is_err()
        );
    }

    #[test]
    fn calibration_validates_pairs() {
        let probs = vec![vec![0.5, 0.5], vec![0.2, 0.3, 0.5]];
        assert!(matches!(
            Calibration::fit(Method::Lac, &probs, &[0, 3], &mut rng()),
            Err(ConformalError::LabelOutOfRange { row: 1, .. })
        ));
        assert!(matches!(
            Calibration::fit(Method::Lac, &probs, &[0], &mut rng()),
            Err(ConformalError::LengthMismatch { .. })
        ));
        let empty: Vec<Vec<f64>> = vec![];
        assert_eq!(
            Calibration::fit(Method::Lac, &empty, &[], &mut rng()),
            Err(ConformalError::EmptyCalibration)
        );
        let cal = Calibration::fit(Method::Lac, &probs, &[0, 2], &mut rng()).unwrap();
        assert_eq!(cal.scores(), &[0.5, 0.5]);
    }

    #[test]
    fn ragged_rows_end_to_end() {
        // Floors of 2, 3 and 5 rooms in one calibration.
        let calib = vec![
            vec![0.9, 0.1],
            vec![0.2, 0.7, 0.1],
            vec![0.1, 0.1, 0.6, 0.1, 0.1],
            vec![0.6, 0.4],
        ];
        let labels = [0, 1, 2, 1];
        let cal = Calibration::fit(Method::Lac, &calib, &labels, &mut rng()).unwrap();
        // Scores: 0.1, 0.3, 0.4, 0.6 (sorted); alpha = 0.4: k = ceil(3) = 3, q_hat = 0.4.
        let pred = cal.predictor(0.4).unwrap();
        assert_eq!(pred.quantile().k, 3);
        assert!((pred.quantile().qhat - 0.4).abs() < 1e-12);
        let sets = pred
            .predict_all(&[vec![0.65, 0.35], vec![0.3, 0.3, 0.4]], &mut rng())
            .unwrap();
        assert_eq!(sets[0].rooms(), &[0]);
        assert!(sets[1].is_empty());
    }
}
