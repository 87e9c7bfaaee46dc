//! The experiment's dataset: a generated synthetic dataset reused while its manifest matches
//! the configuration, regenerated otherwise, and a folder of scans the run did not generate
//! (real Matterport3D) used as it is, never overwritten.

use scenes::Dataset;
use serde::{Deserialize, Serialize};

use crate::ExperimentError;
use crate::config::ExperimentConfig;
use crate::layout::write_json;
use crate::runner::Progress;

/// The manifest of a generated dataset, `swpc-dataset.json` in its folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DatasetManifest {
    /// Houses generated.
    pub houses: usize,
    /// The generator's seed.
    pub seed: u64,
    /// The generator's configuration, as JSON.
    pub synth: serde_json::Value,
}

/// The manifest's file name.
pub const DATASET_MANIFEST: &str = "swpc-dataset.json";
const GENERATING_MARK: &str = ".swpc-generating";

/// Makes sure the dataset of `config` exists: reuses a generated one whose manifest matches,
/// and otherwise (re)generates it. A folder of scans without the manifest is used as it is
/// when `data.generate` is false, and refused when it is true (it may be real data).
pub fn ensure_dataset(
    config: &ExperimentConfig,
    progress: &dyn Progress,
) -> Result<Dataset, ExperimentError> {
    let dir = &config.data.dir;
    let data_err = |source: scenes::Error| ExperimentError::Dataset {
        dir: dir.clone(),
        source: Box::new(source),
    };
    if !config.data.generate {
        return Dataset::open(dir).map_err(data_err);
    }
    let synth = scenes::synth::SynthConfig::default();
    let want = DatasetManifest {
        houses: config.data.houses,
        seed: config.data.seed,
        synth: serde_json::to_value(&synth).map_err(|e| ExperimentError::Format {
            path: dir.join(DATASET_MANIFEST),
            message: e.to_string(),
        })?,
    };
    let manifest_path = dir.join(DATASET_MANIFEST);
    if let Ok(text) = std::fs::read_to_string(&manifest_path)
        && let Ok(have) = serde_json::from_str::<DatasetManifest>(&text)
        && have == want
        && !dir.join(GENERATING_MARK).exists()
    {
        return Dataset::open(dir).map_err(data_err);
    }
    let ours = manifest_path.exists() || dir.join(GENERATING_MARK).exists();
    let non_empty = std::fs::read_dir(dir).is_ok_and(|mut d| d.next().is_some());
    if non_empty && !ours {
        return Err(ExperimentError::NotGenerated(dir.display().to_string()));
    }
    if dir.exists() {
        std::fs::remove_dir_all(dir).map_err(|e| ExperimentError::io(dir, e))?;
    }
    std::fs::create_dir_all(dir).map_err(|e| ExperimentError::io(dir, e))?;
    let mark = dir.join(GENERATING_MARK);
    std::fs::write(&mark, b"").map_err(|e| ExperimentError::io(&mark, e))?;
    progress.note(&format!(
        "generating {} synthetic houses (seed {}) into {}",
        config.data.houses,
        config.data.seed,
        dir.display()
    ));
    scenes::synth::generate_dataset(dir, config.data.houses, config.data.seed, &synth).map_err(
        |source| ExperimentError::Generate {
            dir: dir.clone(),
            source: Box::new(source),
        },
    )?;
    write_json(&manifest_path, &want)?;
    std::fs::remove_file(&mark).map_err(|e| ExperimentError::io(&mark, e))?;
    Dataset::open(dir).map_err(data_err)
}
