//! One module per subcommand; each parses its own arguments and prints its own output.

pub mod conformal;
pub mod dataset;
pub mod episode;
pub mod experiment;
pub mod merge;
pub mod render;
pub mod replay;
pub mod scenes;
pub mod score;

use std::path::Path;

use ::scenes::{Dataset, FloorId};
use anyhow::{Context, Result, bail};

/// Opens a folder that holds exactly one scan and names its floor at `level`; the error names
/// the folder when it holds none or several.
pub fn open_one_scan(scene: &Path, level: usize) -> Result<(Dataset, FloorId)> {
    let dataset = Dataset::open(scene).with_context(|| format!("opening {}", scene.display()))?;
    let [scan] = dataset.scans() else {
        bail!(
            "{} holds {} scans; name one scan folder",
            scene.display(),
            dataset.scans().len()
        );
    };
    let id = FloorId {
        scan_id: scan.id.clone(),
        level,
    };
    Ok((dataset, id))
}
