//! The model's provenance against the split: no calibration or test floor may be a floor the
//! model was trained on, and the experiment's people may not speak the wording of its training
//! texts.

use agent::scorer::Scorer;
use benchmark::describe::Wording;
use benchmark::split::Split;

use crate::ExperimentError;

/// Refuses a split whose calibration or test floors include a training floor of the model, and
/// people who would speak the wording family of its training texts (both read from its
/// manifest's provenance; a model without one is not checked).
pub fn check_held_out(
    split: &Split,
    scorer: &dyn Scorer,
    wording: Wording,
) -> Result<(), ExperimentError> {
    let Some(provenance) = scorer.provenance() else {
        return Ok(());
    };
    let model = scorer.name().to_string();
    if provenance.wording.as_deref() == Some(wording.name()) {
        return Err(ExperimentError::TrainingWording { model, wording });
    }
    let trained = provenance
        .read_training_floors()
        .map_err(|e| ExperimentError::Provenance {
            model: model.clone(),
            source: Box::new(e),
        })?;
    for (part, floors) in [("calibration", &split.calibration), ("test", &split.test)] {
        let seen: Vec<String> = floors
            .iter()
            .filter(|f| trained.contains(f))
            .map(|f| f.to_string())
            .collect();
        if !seen.is_empty() {
            return Err(ExperimentError::TrainingFloors {
                model,
                part,
                floors: seen,
            });
        }
    }
    Ok(())
}
