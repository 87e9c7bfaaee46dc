//! `swpc`: the command-line program of the SwPC navigator.

use anyhow::Result;
use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

mod cmd;

/// The program's allocator (see the workspace manifest).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// mimalloc's `mi_option_purge_delay` (its position in `mi_option_e` of the pinned mimalloc
/// 3 header; `libmimalloc-sys` names the options around it but not this one).
const MI_OPTION_PURGE_DELAY: libmimalloc_sys::mi_option_t = 15;

/// Turns off mimalloc's purging of freed pages: the experiment frees and reallocates the same
/// buffers all the time, and with purging on it spends ten times the system time (`madvise` and
/// the page faults after it) for the memory it gives back.
fn keep_freed_pages() {
    // SAFETY: `mi_option_set` only stores the value in mimalloc's option table; it is called
    // once, before any thread is started.
    #[allow(unsafe_code)]
    unsafe {
        libmimalloc_sys::mi_option_set(MI_OPTION_PURGE_DELAY, -1);
    }
}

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
    /// Calibrate conformal room sets on scored descriptions and form the sets of others.
    Conformal(cmd::conformal::ConformalArgs),
    /// Export room views and descriptions of a split, or measure a model's room retrieval.
    #[command(subcommand)]
    Dataset(cmd::dataset::DatasetCommand),
    /// Score an instruction against every room of a floor with the vision-language model.
    Score(cmd::score::ScoreArgs),
    /// Render a top-down view of a region, or the map of a floor, as PNG.
    Render(cmd::render::RenderArgs),
    /// Run the paper's experiment: calibration, the alpha sweep, baselines, episodes, figures.
    Experiment(cmd::experiment::ExperimentArgs),
    /// Run one episode (instruction, dialogue, drive) and print its outcome as JSON.
    Episode(cmd::episode::EpisodeArgs),
    /// Merge the shards of a batch (`swpc experiment --shard K/N`) into one run's results.
    Merge(cmd::merge::MergeArgs),
    /// Summarise an episode recorded as MCAP: instruction, set, dialogue, outcome, duration.
    Replay(cmd::replay::ReplayArgs),
}

fn main() {
    keep_freed_pages();
    let cli = Cli::from_arg_matches(&command().get_matches()).unwrap_or_else(|e| e.exit());
    if let Err(err) = run(cli) {
        if closed_stdout(&err) {
            // The reader of our output went away (`swpc score ... | head`): what it wanted was
            // printed, so the program ends quietly, as `cat` or `grep` do.
            return;
        }
        eprintln!("error: {err}");
        let mut shown = err.to_string();
        for cause in err.chain().skip(1) {
            let text = cause.to_string();
            // A message that already quotes its cause (`{path}: {source}`) is not repeated.
            if !shown.contains(&text) {
                eprintln!("  caused by: {text}");
            }
            shown = text;
        }
        std::process::exit(1);
    }
}

/// The command line. A value that looks like a negative number (`--alpha -1`, `--level -1`) is
/// taken as the option's value, so that its parser names the option and the allowed range,
/// instead of being read as an unknown flag `-1` (no option of ours is a digit).
fn command() -> clap::Command {
    fn negative_numbers_are_values(cmd: clap::Command) -> clap::Command {
        cmd.mut_args(|a| {
            if a.get_action().takes_values() {
                a.allow_negative_numbers(true)
            } else {
                a
            }
        })
        .mut_subcommands(negative_numbers_are_values)
    }
    negative_numbers_are_values(Cli::command())
}

/// Whether an error is a write to a closed pipe.
fn closed_stdout(err: &anyhow::Error) -> bool {
    err.chain().any(|cause| {
        cause
            .downcast_ref::<std::io::Error>()
            .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Scenes(c) => cmd::scenes::run(c),
        Command::Conformal(a) => cmd::conformal::run(a),
        Command::Dataset(c) => cmd::dataset::run(c),
        Command::Score(a) => cmd::score::run(a),
        Command::Render(a) => cmd::render::run(a),
        Command::Replay(a) => cmd::replay::run(&a),
        Command::Experiment(a) => cmd::experiment::run(a),
        Command::Episode(a) => cmd::episode::run(a),
        Command::Merge(a) => cmd::merge::run(a),
    }
}
