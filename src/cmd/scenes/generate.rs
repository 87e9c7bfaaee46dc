//! `swpc scenes generate`: writes a synthetic dataset in the Matterport3D layout.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use scenes::synth::{SynthConfig, generate_dataset};

/// Arguments of `swpc scenes generate`.
#[derive(Debug, clap::Args)]
pub struct GenerateArgs {
    /// The folder to write the scans into (created if missing; scans of the same id are
    /// replaced).
    #[arg(long)]
    pub out: PathBuf,
    /// How many houses to generate (Matterport3D has 90).
    #[arg(long, default_value_t = 90, value_parser = crate::cmd::args::whole::<usize>)]
    pub houses: usize,
    /// The dataset seed: house `i` depends on the seed and `i` only.
    #[arg(long, default_value_t = 0, value_parser = crate::cmd::args::whole::<u64>)]
    pub seed: u64,
    /// Also print the histograms of regions per level and of room labels, beside
    /// Matterport3D's figures.
    #[arg(long)]
    pub stats: bool,
}

/// Removes the temporary scan folders (`.tmp-scan-*`) that a killed generation left in `out`;
/// returns how many. Finished scans are renamed into place whole, so these are never read as
/// scans, but they would stay forever.
fn remove_unfinished_scans(out: &Path) -> Result<usize> {
    let Ok(entries) = std::fs::read_dir(out) else {
        return Ok(0);
    };
    let mut removed = 0;
    for entry in entries {
        let entry = entry.with_context(|| format!("listing {}", out.display()))?;
        let unfinished = entry
            .file_name()
            .to_string_lossy()
            .starts_with(".tmp-scan-")
            && entry.file_type().is_ok_and(|t| t.is_dir());
        if unfinished {
            std::fs::remove_dir_all(entry.path())
                .with_context(|| format!("removing {}", entry.path().display()))?;
            removed += 1;
        }
    }
    Ok(removed)
}

/// Runs `swpc scenes generate`.
pub fn run(args: &GenerateArgs) -> Result<()> {
    let start = Instant::now();
    if args.houses == 0 {
        anyhow::bail!("--houses 0: nothing to generate (give at least 1)");
    }
    if args.houses > experiment::config::limits::HOUSES {
        anyhow::bail!(
            "--houses {}: at most {} houses are generated at once",
            args.houses,
            experiment::config::limits::HOUSES
        );
    }
    crate::cmd::check_folder("--out", &args.out)?;
    // A data folder that a run reads is not written into under it.
    let _writing = experiment::dataset::DataLock::for_writing(&args.out)?;
    let removed = remove_unfinished_scans(&args.out)?;
    if removed > 0 {
        eprintln!(
            "removed {removed} unfinished scan folder(s) that an interrupted generation left in {}",
            args.out.display()
        );
    }
    let summary = generate_dataset(&args.out, args.houses, args.seed, &SynthConfig::default())
        .with_context(|| {
            format!(
                "generating {} houses into {}",
                args.houses,
                args.out.display()
            )
        })?;
    let secs = start.elapsed().as_secs_f64();
    let mut text = format!(
        "generated {} into {} in {secs:.1} s (seed {})\n",
        summary.headline(),
        args.out.display(),
        args.seed
    );
    if args.stats {
        text.push_str(&summary.report());
    }
    crate::cmd::print(&text)
}
