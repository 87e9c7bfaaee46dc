//! The run folder's layout: its file names, its manifest (`run.json`: the configuration's
//! fingerprint, the shard, the model, the test floors), JSON written whole, and the removal of
//! the hidden `*.partial` temporaries a killed run leaves.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::ExperimentError;
use crate::journal::write_atomic;
use crate::shard::ShardSpec;

/// The `run.json` of a run folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunManifest {
    /// The configuration fingerprint.
    pub config_fingerprint: String,
    /// The configuration, as TOML.
    pub config: String,
    /// The shard.
    pub shard: ShardSpec,
    /// The scorer's name.
    pub model: String,
    /// Test floors of the whole split, sorted (every shard lists all of them).
    pub test_floors: Vec<String>,
}

/// The file names of a run folder.
pub mod files {
    /// The run manifest.
    pub const RUN: &str = "run.json";
    /// Scored floors.
    pub const FLOORS: &str = "floors.jsonl";
    /// Episode outcomes.
    pub const EPISODES: &str = "episodes.jsonl";
    /// The embodied sweep's tallies, one line per test floor.
    pub const SWEEP: &str = "sweep.jsonl";
    /// The embodied curves.
    pub const EMBODIED_CURVES: &str = "embodied_curves.csv";
    /// Fig. 3a with the person and the chair in the loop.
    pub const FIG3A_EMBODIED: &str = "fig3a_embodied_task_success_vs_set_size.png";
    /// Fig. 3b with the person and the chair in the loop.
    pub const FIG3B_EMBODIED: &str = "fig3b_embodied_task_success_vs_help_rate.png";
    /// The results.
    pub const RESULTS: &str = "results.json";
    /// The curves.
    pub const CURVES: &str = "curves.csv";
    /// The calibration scores.
    pub const CALIBRATION: &str = "calibration.json";
    /// The printed summary.
    pub const SUMMARY: &str = "summary.txt";
    /// Fig. 3a.
    pub const FIG3A: &str = "fig3a_success_vs_set_size.png";
    /// Fig. 3b.
    pub const FIG3B: &str = "fig3b_success_vs_help_rate.png";
    /// Coverage against 1 - alpha.
    pub const COVERAGE: &str = "coverage_vs_alpha.png";
    /// Coverage per setting against 1 - alpha, the methods calibrated by detail beside the
    /// pooled ones.
    pub const COVERAGE_BY_SETTING: &str = "coverage_by_setting.png";
    /// Fig. 4.
    pub const FIG4: &str = "fig4_qualitative.png";
}

/// Reads a text file whole, only when it is a regular file ([`atomicio::read_to_string`]: a
/// FIFO is refused before it is opened, which would block).
///
/// # Errors
///
/// [`ExperimentError::Io`] naming the file.
pub fn read_text(path: &Path) -> Result<String, ExperimentError> {
    atomicio::read_to_string(path).map_err(|e| ExperimentError::io(path, e.into_io()))
}

/// Reads a run folder's manifest.
pub fn read_manifest(dir: &Path) -> Result<RunManifest, ExperimentError> {
    let path = dir.join(files::RUN);
    let text = read_text(&path)?;
    serde_json::from_str(&text).map_err(|e| ExperimentError::Format {
        path,
        message: e.to_string(),
    })
}

/// Writes a value as pretty JSON (with a final newline) atomically.
pub fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), ExperimentError> {
    let mut text = serde_json::to_string_pretty(value).map_err(|e| ExperimentError::Format {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    text.push('\n');
    write_atomic(path, text.as_bytes())
}

/// Removes the temporaries (`*.partial`) of [`crate::journal::write_atomic`] that a killed
/// run left in `dir` and its own sub-folders (figures, recordings); returns how many.
pub fn remove_partials(dir: &Path) -> Result<usize, ExperimentError> {
    let atomic = |e: atomicio::Error| {
        let path = e.path().to_path_buf();
        ExperimentError::io(&path, e.into_io())
    };
    let mut removed = atomicio::remove_partials(dir).map_err(atomic)?;
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(removed),
        Err(e) => return Err(ExperimentError::io(dir, e)),
    };
    for entry in entries {
        let entry = entry.map_err(|e| ExperimentError::io(dir, e))?;
        if entry.file_type().is_ok_and(|t| t.is_dir()) {
            removed += atomicio::remove_partials(&entry.path()).map_err(atomic)?;
        }
    }
    Ok(removed)
}
