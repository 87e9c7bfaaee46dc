//! `swpc replay FILE.mcap`: what a recorded episode shows, from the file alone.

use std::path::PathBuf;

use anyhow::{Context, Result};

/// Arguments of `swpc replay`.
#[derive(Debug, clap::Args)]
pub struct ReplayArgs {
    /// An episode recorded as MCAP (`swpc episode --mcap FILE`).
    pub file: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Prints the summary of a recorded episode: instruction, set, dialogue, outcome, duration.
pub fn run(args: &ReplayArgs) -> Result<()> {
    let summary = record::read_episode(&args.file)
        .with_context(|| format!("cannot replay {}", args.file.display()))?;
    if args.json {
        super::println(&serde_json::to_string_pretty(&summary)?)
    } else {
        super::println(&summary.to_string())
    }
}
