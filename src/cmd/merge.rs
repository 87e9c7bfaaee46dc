//! `swpc merge`: combines the shards of a batch into the results of one run.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use experiment::lock::RunLock;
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
    for dir in &args.dirs {
        if !dir.is_dir() {
            anyhow::bail!("{}: no such run folder", dir.display());
        }
        if !dir.join(experiment::layout::files::RUN).is_file() {
            anyhow::bail!(
                "{}: not a run folder of `swpc experiment` (it has no {})",
                dir.display(),
                experiment::layout::files::RUN
            );
        }
    }
    super::check_folder("--out", &args.out)?;
    // The output folder may be one of the shards' (a single run merges its own folder): one
    // lock on it keeps a running shard and this merge apart.
    let lock = RunLock::acquire(&args.out)?;
    let merged = shard::merge(&args.dirs, &args.out)?;
    drop(lock);
    print_report(&merged)
}

/// Prints a merge's summary table and the files it wrote on stdout, its warnings on stderr;
/// fails when a file it was to write could not be written.
pub fn print_report(merged: &MergeReport) -> Result<()> {
    let mut text = merged.summary.clone();
    for w in &merged.warnings {
        eprintln!("warning: {w}");
    }
    text.push_str("\nwrote:\n");
    for p in &merged.written {
        text.push_str(&format!("  {}\n", p.display()));
    }
    super::print(&text)?;
    if !merged.failed.is_empty() {
        anyhow::bail!(
            "{} file(s) could not be written, and the results are incomplete: {}",
            merged.failed.len(),
            merged.failed.join("; ")
        );
    }
    Ok(())
}
