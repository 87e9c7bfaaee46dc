//! The agent's set rule in an episode or at a point of a sweep: how it turns a row of
//! probabilities into the set it acts on, with the names its records carry.

use rand_chacha::ChaCha8Rng;

use agent::baselines::{simple_set, top_k, top_room};
use agent::conformal::{ConformalError, PredictionSet, Predictor};

/// How the agent forms its set from a row of probabilities: a calibrated conformal predictor at
/// one alpha, or a baseline that needs no calibration.
#[derive(Debug, Clone)]
pub enum SetFn {
    /// A calibrated conformal predictor (at one alpha).
    Conformal(Predictor),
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
        _description: &str,
        probs: &[f64],
        rng: &mut ChaCha8Rng,
    ) -> Result<PredictionSet, ConformalError> {
        match self {
            SetFn::Conformal(p) => p.predict(probs, rng),
            SetFn::SimpleSet(alpha) => simple_set(probs, *alpha),
            SetFn::NoHelp => PredictionSet::new(vec![top_room(probs)?], probs.len()),
            SetFn::TopK(k) => top_k(probs, *k),
        }
    }

    /// Whether the set depends on random draws (then no dialogue is shared between points).
    pub(crate) fn is_randomized(&self) -> bool {
        matches!(self, SetFn::Conformal(p) if p.method().is_randomized())
    }

    /// The calibrated threshold q_hat behind the set, in [0, 1], for a conformal predictor
    /// (`None` for a baseline).
    pub fn q_hat(&self) -> Option<f64> {
        match self {
            SetFn::Conformal(p) => Some(p.quantile().qhat.clamp(0.0, 1.0)),
            SetFn::SimpleSet(_) | SetFn::NoHelp | SetFn::TopK(_) => None,
        }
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
