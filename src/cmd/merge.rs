//! `swpc merge`: combines the shards of a batch into the results of one run.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use experiment::shard::{self, MergeReport};

/// Arguments of `swpc merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The shards' run folders (every shard of one `--shard K/N` batch).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Where to write the results. Default `runs/experiment`.
    #[arg(long, default_value = "runs/experiment")]
    pub out: PathBuf,
}

/// Runs `swpc merge`.
pub fn run(args: MergeArgs) -> Result<()> {
    let merged = shard::merge(&args.dirs, &args.out)?;
    print_report(&merged);
    Ok(())
}

/// Prints a merge's summary table and the files it wrote on stdout, its warnings on stderr.
pub fn print_report(merged: &MergeReport) {
    print!("{}", merged.summary);
    for w in &merged.warnings {
        eprintln!("warning: {w}");
    }
    println!("\nwrote:");
    for p in &merged.written {
        println!("  {}", p.display());
    }
}
