//! `swpc scenes generate`: writes a synthetic dataset in the Matterport3D layout.

use std::path::PathBuf;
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
    #[arg(long, default_value_t = 90)]
    pub houses: usize,
    /// The dataset seed: house `i` depends on the seed and `i` only.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Also print the histograms of regions per level and of room labels, beside
    /// Matterport3D's figures.
    #[arg(long)]
    pub stats: bool,
}

/// Runs `swpc scenes generate`.
pub fn run(args: &GenerateArgs) -> Result<()> {
    let start = Instant::now();
    let summary = generate_dataset(&args.out, args.houses, args.seed, &SynthConfig::default())
        .with_context(|| {
            format!(
                "generating {} houses into {}",
                args.houses,
                args.out.display()
            )
        })?;
    let secs = start.elapsed().as_secs_f64();
    println!(
        "generated {} into {} in {secs:.1} s (seed {})",
        summary.headline(),
        args.out.display(),
        args.seed
    );
    if args.stats {
        print!("{}", summary.report());
    }
    Ok(())
}
