//! `swpc scenes ...`: generate and inspect scenes.

use anyhow::Result;
use clap::Subcommand;

/// Subcommands of `swpc scenes`.
#[derive(Debug, Subcommand)]
pub enum ScenesCommand {
    /// Print a summary of a scan folder or `.house` file.
    Info {
        /// A scan folder or a `.house` file.
        path: std::path::PathBuf,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
}

/// Runs a `swpc scenes` subcommand.
pub fn run(cmd: ScenesCommand) -> Result<()> {
    match cmd {
        ScenesCommand::Info { path, .. } => {
            anyhow::bail!("not yet implemented: {}", path.display())
        }
    }
}
