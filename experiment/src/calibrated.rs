//! A conformal contender as the agent runs it: its calibration, on every setting's pairs pooled
//! or by the detail of the description ([`Contender::by_detail`]), and the sets it forms. The
//! curves, the diagnostics, the episodes and the embodied sweep all form a contender's sets
//! through [`CalibratedRule`], so a rule is calibrated one way everywhere.

use rand::Rng;

use agent::conformal::{
    Calibration, ConformalError, GroupCalibration, Method, PredictionSet, SetMetrics, sweep,
};
use agent::instruct::{DescriptionDetail, DetailGrouping, DetailRule};
use benchmark::episode::SetFn;

use crate::ExperimentError;
use crate::config::ExperimentConfig;
use crate::contender::Contender;
use crate::report::CalibrationFile;

/// A conformal contender's calibration.
#[derive(Debug, Clone, PartialEq)]
pub enum CalibratedRule {
    /// One calibration of every setting's pairs pooled (the agent is not told the setting).
    Pooled(Calibration),
    /// One calibration per group of descriptions by detail, the grouping chosen on the
    /// calibration pairs.
    ByDetail {
        /// How descriptions are grouped.
        grouping: DetailGrouping,
        /// The calibration of each group (group i of `grouping` is key i).
        calibration: GroupCalibration<usize>,
    },
}

/// A rule's metrics at one alpha.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RulePoint {
    /// The error rate.
    pub alpha: f64,
    /// The one q_hat behind every set (`None` for a rule calibrated by detail, which has one per
    /// group).
    pub qhat: Option<f64>,
    /// The metrics of the sets.
    pub metrics: SetMetrics,
}

impl CalibratedRule {
    /// The calibration of `contender` in `calibration`, or `None` for a baseline.
    ///
    /// # Errors
    ///
    /// [`ExperimentError::Config`] when the file lacks the contender's scores.
    pub fn of(
        config: &ExperimentConfig,
        calibration: &CalibrationFile,
        contender: Contender,
    ) -> Result<Option<CalibratedRule>, ExperimentError> {
        let Some(method) = contender.method(&config.conformal) else {
            return Ok(None);
        };
        Ok(Some(if contender.by_detail() {
            let (grouping, calibration) =
                calibration.detail_calibration(contender, method, &config.conformal)?;
            CalibratedRule::ByDetail {
                grouping,
                calibration,
            }
        } else {
            CalibratedRule::Pooled(calibration.calibration(method)?)
        }))
    }

    /// The conformal method whose scores it calibrates.
    pub fn method(&self) -> Method {
        match self {
            CalibratedRule::Pooled(c) => c.method(),
            CalibratedRule::ByDetail { calibration, .. } => calibration.method(),
        }
    }

    /// The agent's set rule at `alpha`.
    ///
    /// # Errors
    ///
    /// Alpha out of range.
    pub fn set_fn(&self, alpha: f64) -> Result<SetFn, ConformalError> {
        Ok(match self {
            CalibratedRule::Pooled(c) => SetFn::Conformal(c.predictor(alpha)?),
            CalibratedRule::ByDetail {
                grouping,
                calibration,
            } => SetFn::ByDetail(DetailRule::new(
                grouping.clone(),
                calibration.predictor(alpha)?,
            )),
        })
    }

    /// The metrics of its sets on labelled rows at each alpha; `details[i]` is what row i's
    /// description holds (read by a rule calibrated by detail only). Randomised methods draw
    /// one uniform per row, in order, kept for every alpha ([`sweep`]).
    ///
    /// # Errors
    ///
    /// No rows, lengths that do not pair up, a bad row or label, alpha out of range.
    pub fn sweep<R: Rng + ?Sized>(
        &self,
        probs: &[Vec<f64>],
        labels: &[usize],
        details: &[DescriptionDetail],
        alphas: &[f64],
        rng: &mut R,
    ) -> Result<Vec<RulePoint>, ConformalError> {
        match self {
            CalibratedRule::Pooled(c) => Ok(sweep(c, probs, labels, alphas, rng)?
                .into_iter()
                .map(|p| RulePoint {
                    alpha: p.alpha,
                    qhat: Some(p.quantile.qhat),
                    metrics: p.metrics,
                })
                .collect()),
            CalibratedRule::ByDetail {
                grouping,
                calibration,
            } => {
                let groups: Vec<usize> = details
                    .iter()
                    .map(|d| grouping.group_of_detail(d))
                    .collect();
                Ok(calibration
                    .sweep(probs, labels, &groups, alphas, rng)?
                    .into_iter()
                    .map(|(alpha, metrics)| RulePoint {
                        alpha,
                        qhat: None,
                        metrics,
                    })
                    .collect())
            }
        }
    }

    /// Its set of every row at `alpha`, in order (a randomised method draws one uniform per
    /// row, in order); `details[i]` is what row i's description holds.
    ///
    /// # Errors
    ///
    /// A bad row, `details` not one per row, alpha out of range.
    pub fn sets<P: AsRef<[f64]>, R: Rng + ?Sized>(
        &self,
        probs: &[P],
        details: &[DescriptionDetail],
        alpha: f64,
        rng: &mut R,
    ) -> Result<Vec<PredictionSet>, ConformalError> {
        match self {
            CalibratedRule::Pooled(c) => c.predictor(alpha)?.predict_all(probs, rng),
            CalibratedRule::ByDetail {
                grouping,
                calibration,
            } => {
                if details.len() != probs.len() {
                    return Err(ConformalError::LengthMismatch {
                        what: "description details",
                        expected: probs.len(),
                        found: details.len(),
                    });
                }
                let predictor = calibration.predictor(alpha)?;
                probs
                    .iter()
                    .zip(details)
                    .map(|(p, d)| predictor.predict(p.as_ref(), &grouping.group_of_detail(d), rng))
                    .collect()
            }
        }
    }
}
