//! `swpc`: the command-line program of the SwPC navigator.

use anyhow::Result;
use clap::{Parser, Subcommand};

mod cmd;

/// SwPC navigator: conformal room recognition for a simulated power wheelchair.
#[derive(Debug, Parser)]
#[command(name = "swpc", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Generate and inspect Matterport3D-format scenes.
    #[command(subcommand)]
    Scenes(cmd::scenes::ScenesCommand),
}

fn main() {
    let cli = Cli::parse();
    if let Err(err) = run(cli) {
        eprintln!("error: {err}");
        for cause in err.chain().skip(1) {
            eprintln!("  caused by: {cause}");
        }
        std::process::exit(1);
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Scenes(c) => cmd::scenes::run(c),
    }
}
