//! Conformal room sets: which rooms of a floor a person may mean, with a coverage guarantee.
//!
//! The crate is pure: probability rows and labels in, sets, decisions and metrics out. It does
//! no IO and knows nothing of images, files, models or the simulation; it depends only on the
//! `rand` family and `thiserror`, which the compiler enforces (and `scripts/check_boundaries.py`
//! keeps its manifest so).
//!
//! # Data
//! A *row* is the probability the scorer gives to each of the K rooms of one floor for one
//! description (a softmax, so non-negative and summing to 1 within [`PROB_SUM_TOLERANCE`]).
//! K differs from floor to floor: every function takes ragged rows (`&[P]` with
//! `P: AsRef<[f64]>`, e.g. `&[Vec<f64>]`) and never assumes a fixed number of classes. A
//! *label* is the index of the intended room in its row.
//!
//! # Calibration
//! Each calibration pair gets a non-conformity score s_i (see [`Method`]). With n pairs and
//! error rate alpha, q_hat is the exact k-th smallest score, k = ceil((n + 1)(1 - alpha))
//! ([`conformal_rank`], which absorbs the floating error of the product, so alpha = 0.1 with
//! n = 9 gives k = 9). Two ends are explicit rather than interpolated:
//! - k > n (alpha < 1/(n + 1)): q_hat = +inf, every room is in every set;
//! - k = 0 (alpha = 1): q_hat = -inf, every LAC or APS set is empty (LAC + 1 and never-empty
//!   LAC still name the top room).
//!
//! For exchangeable calibration and test pairs the set contains the intended room with
//! probability at least 1 - alpha, and at most 1 - alpha + 1/(n + 1) when scores have no ties
//! (LAC with continuous probabilities, randomised APS and RAPS). Non-randomised APS and RAPS
//! include the room that crosses the threshold and are conservative (only the lower bound).
//!
//! # Ties
//! Rooms are ranked by descending probability; rooms of equal probability are ranked by
//! ascending room index, so every result is deterministic. LAC sets depend on the scores only:
//! rooms of equal probability are both in or both out. APS and RAPS accumulate mass in rank
//! order, so of two tied rooms the one with the lower index is reached first; LAC + 1 adds the
//! next room in rank order. The same ranking is used in calibration and prediction, which keeps
//! the score a fixed function of (row, room) and so keeps the guarantee.
//!
//! # Empty sets and decisions
//! An empty set says that no room reaches the confidence asked for (alpha = 1, a large alpha, or
//! a randomised APS draw). It is not evidence that the person means no room, and the agent must
//! not turn it into a guess of the top room (that would silently become the No Help baseline):
//! [`Decision::AskOpen`] tells it to ask an open question. A set of one room is
//! [`Decision::Single`] (drive there), a larger one [`Decision::Ask`] (ask which of these).
//! Asking anything is help, so the metrics count an empty set as help without success
//! ([`SetMetrics`]); [`Method::LacNonEmpty`] is LAC with the top room in place of an empty set.
//!
//! # Example
//!
//! A calibration of LAC on four descriptions, and the set of a new one at alpha = 0.25:
//!
//! ```
//! use conformal::{Calibration, Decision, Method};
//! use rand::SeedableRng;
//! use rand_chacha::ChaCha8Rng;
//!
//! // Four calibration descriptions: each a softmax over its floor's rooms, and the intended room.
//! let rows = vec![
//!     vec![0.7, 0.2, 0.1],
//!     vec![0.5, 0.5],
//!     vec![0.1, 0.6, 0.2, 0.1],
//!     vec![0.3, 0.3, 0.4],
//! ];
//! let labels = vec![0, 1, 1, 2];
//! // LAC draws nothing; the RNG serves the randomised methods.
//! let mut rng = ChaCha8Rng::seed_from_u64(0);
//! let calibration = Calibration::fit(Method::Lac, &rows, &labels, &mut rng)?;
//! let set = calibration
//!     .predictor(0.25)?
//!     .predict(&[0.5, 0.45, 0.05], &mut rng)?;
//! assert_eq!(set.rooms(), &[0, 1]);
//! assert_eq!(set.decision(), Decision::Ask(vec![0, 1]));
//! # Ok::<(), conformal::ConformalError>(())
//! ```

mod bins;
mod calibrate;
mod methods;
mod metrics;
mod mondrian;
mod sweep;

pub use bins::{BinChoice, BinConfig, Bins, choose_bins};
pub use calibrate::{Quantile, SortedScores, conformal_rank, quantile, quantile_in_place};
pub use methods::{Calibration, Method, Predictor, RankedProbs, nonconformity_scores};
pub use metrics::{
    CoverageSpread, GroupCoverage, SetMetrics, SetSizes, SetTally, SizeBucket, SplitConfig,
    StratumCoverage, coverage_by_group, coverage_by_set_size, coverage_over_splits,
};
pub use mondrian::{
    GroupCalibration, GroupPredictor, MondrianCalibration, MondrianConfig, MondrianPredictor,
};
pub use sweep::{DEFAULT_ALPHA_STEP, PreparedPairs, SweepPoint, alpha_grid, sweep};

use thiserror::Error;

/// How far the probabilities of a row may sum from 1 (a softmax in f32 sums to 1 within about
/// 1e-6; 1e-3 also accepts rows rounded to a few decimals in text files).
pub const PROB_SUM_TOLERANCE: f64 = 1e-3;

/// Errors of the conformal core: bad parameters or bad rows, with the row and room they concern.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ConformalError {
    /// The error rate is outside [0, 1] or not a number.
    #[error("alpha must be a number in [0, 1], got {alpha}")]
    AlphaOutOfRange {
        /// The rejected value.
        alpha: f64,
    },
    /// Calibration needs at least one pair.
    #[error("no calibration pairs: calibration needs at least one (probabilities, label) pair")]
    EmptyCalibration,
    /// A metric was asked of zero rows.
    #[error("no {what} rows: the metric is undefined on an empty set of rows")]
    NoRows {
        /// Which rows were missing.
        what: &'static str,
    },
    /// A row has no rooms.
    #[error("row {row}: no rooms (a floor needs at least one room)")]
    EmptyRow {
        /// Index of the row.
        row: usize,
    },
    /// A probability is negative, infinite or not a number.
    #[error("row {row}, room {room}: probability {value} is not a finite non-negative number")]
    BadProbability {
        /// Index of the row.
        row: usize,
        /// Index of the room in the row.
        room: usize,
        /// The rejected value.
        value: f64,
    },
    /// The probabilities of a row do not sum to 1.
    #[error("row {row}: probabilities sum to {sum}, expected 1 within {tolerance}")]
    NotNormalised {
        /// Index of the row.
        row: usize,
        /// Their sum.
        sum: f64,
        /// The accepted distance from 1.
        tolerance: f64,
    },
    /// A label names a room the row does not have.
    #[error("row {row}: label {label} is out of range for a floor of {num_rooms} rooms")]
    LabelOutOfRange {
        /// Index of the row.
        row: usize,
        /// The label.
        label: usize,
        /// Number of rooms of the row.
        num_rooms: usize,
    },
    /// Two inputs that must pair up have different lengths.
    #[error("{what}: expected {expected} entries (one per row), got {found}")]
    LengthMismatch {
        /// What was being paired.
        what: &'static str,
        /// The length required.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// A score given directly to the quantile is not a number.
    #[error("score {index} is not a number")]
    NanScore {
        /// Index of the score.
        index: usize,
    },
    /// A method or metric parameter is invalid.
    #[error("invalid {name}: {reason}")]
    InvalidParameter {
        /// The parameter.
        name: &'static str,
        /// Why it was refused.
        reason: String,
    },
}

/// Checks one row: at least one room, every probability finite and non-negative, and the sum
/// within [`PROB_SUM_TOLERANCE`] of 1. `row` is only used in the error.
pub fn validate_probs(row: usize, probs: &[f64]) -> Result<(), ConformalError> {
    if probs.is_empty() {
        return Err(ConformalError::EmptyRow { row });
    }
    let mut sum = 0.0;
    for (room, &value) in probs.iter().enumerate() {
        if !value.is_finite() || value < 0.0 {
            return Err(ConformalError::BadProbability { row, room, value });
        }
        sum += value;
    }
    if (sum - 1.0).abs() > PROB_SUM_TOLERANCE {
        return Err(ConformalError::NotNormalised {
            row,
            sum,
            tolerance: PROB_SUM_TOLERANCE,
        });
    }
    Ok(())
}

/// Checks a row and its label.
pub fn validate_pair(row: usize, probs: &[f64], label: usize) -> Result<(), ConformalError> {
    validate_probs(row, probs)?;
    if label >= probs.len() {
        return Err(ConformalError::LabelOutOfRange {
            row,
            label,
            num_rooms: probs.len(),
        });
    }
    Ok(())
}

/// Checks that alpha is a number in [0, 1].
pub fn check_alpha(alpha: f64) -> Result<(), ConformalError> {
    if (0.0..=1.0).contains(&alpha) {
        Ok(())
    } else {
        Err(ConformalError::AlphaOutOfRange { alpha })
    }
}

pub(crate) fn check_lengths(
    what: &'static str,
    expected: usize,
    found: usize,
) -> Result<(), ConformalError> {
    if expected == found {
        Ok(())
    } else {
        Err(ConformalError::LengthMismatch {
            what,
            expected,
            found,
        })
    }
}

/// The rooms of a floor kept for one description, most likely first.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PredictionSet {
    rooms: Vec<usize>,
    num_rooms: usize,
}

impl PredictionSet {
    /// A set of `rooms` (indices into a floor of `num_rooms` rooms), in the order given, which
    /// callers keep most likely first. Indices must be distinct and below `num_rooms`.
    pub fn new(rooms: Vec<usize>, num_rooms: usize) -> Result<Self, ConformalError> {
        let mut seen = vec![false; num_rooms];
        for &room in &rooms {
            if room >= num_rooms || seen[room] {
                return Err(ConformalError::InvalidParameter {
                    name: "prediction set",
                    reason: format!(
                        "room {room} is repeated or out of range for {num_rooms} rooms"
                    ),
                });
            }
            seen[room] = true;
        }
        Ok(Self { rooms, num_rooms })
    }

    /// Builds a set from indices already known to be distinct and in range.
    pub(crate) fn from_trusted(rooms: Vec<usize>, num_rooms: usize) -> Self {
        debug_assert!(rooms.iter().all(|&r| r < num_rooms));
        Self { rooms, num_rooms }
    }

    /// The rooms, most likely first (ties: lower index first).
    pub fn rooms(&self) -> &[usize] {
        &self.rooms
    }

    /// Number of rooms in the set.
    pub fn len(&self) -> usize {
        self.rooms.len()
    }

    /// Whether the set holds no room (see the module docs: the agent must ask an open question).
    pub fn is_empty(&self) -> bool {
        self.rooms.is_empty()
    }

    /// Whether `room` is in the set.
    pub fn contains(&self, room: usize) -> bool {
        self.rooms.contains(&room)
    }

    /// Number of rooms of the floor (K).
    pub fn num_rooms(&self) -> usize {
        self.num_rooms
    }

    /// Set size divided by the number of rooms of the floor, in [0, 1].
    pub fn normalized_size(&self) -> f64 {
        self.rooms.len() as f64 / self.num_rooms as f64
    }

    /// What the agent does with this set.
    pub fn decision(&self) -> Decision {
        match self.rooms.as_slice() {
            [] => Decision::AskOpen,
            [room] => Decision::Single(*room),
            rooms => Decision::Ask(rooms.to_vec()),
        }
    }
}

/// What the agent does with a set of candidate rooms.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Decision {
    /// One room is left: drive there without asking.
    Single(usize),
    /// Several rooms are left (most likely first): ask the person which of them they mean.
    Ask(Vec<usize>),
    /// No room is left: ask an open question ("which room do you mean?"); never guess.
    AskOpen,
}

impl Decision {
    /// Whether the agent has to involve the person (any decision but [`Decision::Single`]).
    pub fn needs_help(&self) -> bool {
        !matches!(self, Decision::Single(_))
    }

    /// Number of candidate rooms the decision names (0 for an open question).
    pub fn num_candidates(&self) -> usize {
        match self {
            Decision::Single(_) => 1,
            Decision::Ask(rooms) => rooms.len(),
            Decision::AskOpen => 0,
        }
    }

    /// Whether the decision ends in `room` (the single answer is it, or it is a candidate). An
    /// open question names no candidate, so it is never a success of the predictor.
    pub fn reaches(&self, room: usize) -> bool {
        match self {
            Decision::Single(r) => *r == room,
            Decision::Ask(rooms) => rooms.contains(&room),
            Decision::AskOpen => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_names_row_and_room() {
        assert_eq!(
            validate_probs(3, &[0.5, -0.1, 0.6]),
            Err(ConformalError::BadProbability {
                row: 3,
                room: 1,
                value: -0.1
            })
        );
        assert!(matches!(
            validate_probs(1, &[0.5, f64::NAN]),
            Err(ConformalError::BadProbability {
                row: 1,
                room: 1,
                ..
            })
        ));
        assert!(matches!(
            validate_probs(0, &[0.5, 0.4]),
            Err(ConformalError::NotNormalised { row: 0, .. })
        ));
        assert_eq!(
            validate_probs(2, &[]),
            Err(ConformalError::EmptyRow { row: 2 })
        );
        assert!(validate_probs(0, &[0.5, 0.5005]).is_ok());
        assert_eq!(
            validate_pair(4, &[0.5, 0.5], 2),
            Err(ConformalError::LabelOutOfRange {
                row: 4,
                label: 2,
                num_rooms: 2
            })
        );
    }

    #[test]
    fn alpha_bounds() {
        assert!(check_alpha(0.0).is_ok());
        assert!(check_alpha(1.0).is_ok());
        assert!(check_alpha(-0.01).is_err());
        assert!(check_alpha(1.01).is_err());
        assert!(check_alpha(f64::NAN).is_err());
    }

    #[test]
    fn decisions_from_sets() {
        let empty = PredictionSet::new(vec![], 4).unwrap();
        assert_eq!(empty.decision(), Decision::AskOpen);
        assert!(empty.decision().needs_help());
        assert!(!empty.decision().reaches(0));
        let one = PredictionSet::new(vec![2], 4).unwrap();
        assert_eq!(one.decision(), Decision::Single(2));
        assert!(!one.decision().needs_help());
        let two = PredictionSet::new(vec![3, 0], 4).unwrap();
        assert_eq!(two.decision(), Decision::Ask(vec![3, 0]));
        assert!(two.decision().reaches(0));
        assert!(!two.decision().reaches(1));
        assert_eq!(two.normalized_size(), 0.5);
        assert!(PredictionSet::new(vec![1, 1], 4).is_err());
        assert!(PredictionSet::new(vec![4], 4).is_err());
    }
}
