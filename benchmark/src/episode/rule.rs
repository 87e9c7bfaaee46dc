//! The agent's set rule in an episode or at a point of a sweep: how it turns a row of
//! probabilities into the set it acts on, with the names its records carry.

use rand_chacha::ChaCha8Rng;

use agent::baselines::{simple_set, top_k, top_room};
use agent::conformal::{ConformalError, PredictionSet, Predictor};
use agent::instruct::DetailRule;

/// How the agent forms its set from a row of probabilities: a calibrated conformal predictor at
/// one alpha (one for every description, or one per group of descriptions by detail), or a
/// baseline that needs no calibration.
#[derive(Debug, Clone)]
pub enum SetFn {
    /// A calibrated conformal predictor (at one alpha).
    Conformal(Predictor),
    /// Conformal predictors by the detail of the description (at one alpha): the description's
    /// group picks the predictor.
    ByDetail(DetailRule),
    /// Simple Set: the most likely rooms until their mass reaches 1 - alpha.
    SimpleSet(f64),
    /// No Help: the most likely room, never a question.
    NoHelp,
    /// The k most likely rooms.
    TopK(usize),
}

impl SetFn {
    /// The set of a row of probabilities scored for `description` (rooms most likely first).
    ///
    /// # Errors
    ///
    /// [`ConformalError`] for a row that is not a probability vector.
    pub fn set(
        &self,
        description: &str,
        probs: &[f64],
        rng: &mut ChaCha8Rng,
    ) -> Result<PredictionSet, ConformalError> {
        match self {
            SetFn::Conformal(p) => p.predict(probs, rng),
            SetFn::ByDetail(r) => r.predict(description, probs, rng),
            SetFn::SimpleSet(alpha) => simple_set(probs, *alpha),
            SetFn::NoHelp => PredictionSet::new(vec![top_room(probs)?], probs.len()),
            SetFn::TopK(k) => top_k(probs, *k),
        }
    }

    /// Whether the set depends on random draws (then no dialogue is shared between points).
    pub(crate) fn is_randomized(&self) -> bool {
        match self {
            SetFn::Conformal(p) => p.method().is_randomized(),
            SetFn::ByDetail(r) => r.predictor().method().is_randomized(),
            SetFn::SimpleSet(_) | SetFn::NoHelp | SetFn::TopK(_) => false,
        }
    }

    /// The calibrated threshold q_hat behind the set of a row scored for `description`, in
    /// [0, 1], for a conformal predictor (`None` for a baseline). A rule by detail without a
    /// description gives the q_hat of every description pooled.
    pub fn q_hat(&self, description: Option<&str>) -> Option<f64> {
        let p = match self {
            SetFn::Conformal(p) => p,
            SetFn::ByDetail(r) => match description {
                Some(d) => r.predictor_for(d),
                None => r.predictor().marginal(),
            },
            SetFn::SimpleSet(_) | SetFn::NoHelp | SetFn::TopK(_) => return None,
        };
        Some(p.quantile().qhat.clamp(0.0, 1.0))
    }
}

/// The set rule of an episode, with the names its records carry.
#[derive(Debug, Clone, Copy)]
pub struct SetRule<'a> {
    /// The name in the records (`lac-plus1`, `no-help`, ...).
    pub name: &'a str,
    /// The error rate, for a rule that has one.
    pub alpha: Option<f64>,
    /// How the set is formed.
    pub set: &'a SetFn,
}
