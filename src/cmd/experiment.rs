//! `swpc experiment`: the paper's experiment, end to end.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use episode_events::{EpisodeSink, SinkError};
use experiment::layout::files;
use experiment::lock::RunLock;
use experiment::runner::{self, Progress, ProgressBar, RunEnv, RunOptions};
use experiment::shard;
use experiment::{ExperimentConfig, ShardSpec};

use super::resolve;

/// Arguments of `swpc experiment`.
#[derive(Debug, Args)]
pub struct ExperimentArgs {
    /// A TOML file with any of the knobs `--print-config` shows (missing ones keep their
    /// defaults, or the values of `--quick` when it is given too).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Print the configuration (the defaults, or `--config`'s with the flags applied) as TOML
    /// and exit.
    #[arg(long)]
    pub print_config: bool,
    /// A small run (a few houses and floors) for CI and a first look.
    #[arg(long)]
    pub quick: bool,
    /// The output folder. Default `runs/experiment` (`runs/experiment-quick` with `--quick`;
    /// `.../shard-K-of-N` with `--shard`). A folder that holds a run is refused unless
    /// `--resume` or `--overwrite` says what to do with it.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run part K of N (0-based) of the batch, e.g. `--shard 3/8` (a Slurm array or an indexed
    /// job); combine the parts with `swpc merge`.
    #[arg(long, allow_hyphen_values = true)]
    pub shard: Option<String>,
    /// Continue an interrupted run in `--out` (same configuration and shard).
    #[arg(long, conflicts_with = "overwrite")]
    pub resume: bool,
    /// Start afresh in an `--out` that holds a run, deleting its records and results.
    #[arg(long)]
    pub overwrite: bool,
    /// Save Rerun (.rrd) and MCAP recordings of N episodes under `<out>/recordings/`.
    #[arg(long, value_parser = super::args::whole::<usize>)]
    pub record: Option<usize>,
    /// The experiment's seed.
    #[arg(long, value_parser = super::args::whole::<u64>)]
    pub seed: Option<u64>,
    /// The error rate of the per-method results and of the episodes, in [0, 1].
    #[arg(long, value_parser = super::args::alpha)]
    pub alpha: Option<f64>,
    /// Embodied episodes per test floor (0: every instruction).
    #[arg(long, value_parser = super::args::whole::<usize>)]
    pub episodes_per_floor: Option<usize>,
    /// The dataset folder.
    #[arg(long)]
    pub data: Option<PathBuf>,
    /// Use the dataset folder as it is (real Matterport3D scans) instead of generating it.
    #[arg(long)]
    pub no_generate: bool,
    /// The model manifest.
    #[arg(long)]
    pub model: Option<PathBuf>,
}

/// The configuration from the arguments.
pub fn config_of(args: &ExperimentArgs) -> Result<ExperimentConfig> {
    let base = if args.quick {
        ExperimentConfig::quick()
    } else {
        ExperimentConfig::default()
    };
    let mut c = match &args.config {
        Some(p) => ExperimentConfig::read_over(&base, p)
            .with_context(|| format!("--config {}", p.display()))?,
        None => base,
    };
    if let Some(s) = args.seed {
        c.seed = s;
    }
    if let Some(a) = args.alpha {
        c.episodes.alpha = a;
    }
    if let Some(n) = args.episodes_per_floor {
        c.episodes.per_floor = n;
    }
    if let Some(n) = args.record {
        c.episodes.record = n;
    }
    if let Some(d) = &args.data {
        c.data.dir = d.clone();
    }
    if args.no_generate {
        c.data.generate = false;
    }
    if let Some(m) = &args.model {
        c.model.manifest = m.clone();
    }
    c.validate()?;
    Ok(c)
}

/// indicatif bars on stderr, for a terminal.
struct Bars;

struct Bar(indicatif::ProgressBar);

impl ProgressBar for Bar {
    fn inc(&self) {
        self.0.inc(1);
    }
    fn finish(&self) {
        self.0.finish_and_clear();
    }
}

impl Progress for Bars {
    fn bar(&self, step: &str, total: u64) -> Box<dyn ProgressBar> {
        let bar = indicatif::ProgressBar::new(total);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{msg:28} [{bar:40}] {pos}/{len} {elapsed_precise} (eta {eta})",
        ) {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_message(step.to_string());
        Box::new(Bar(bar))
    }

    fn note(&self, text: &str) {
        eprintln!("{text}");
    }
}

/// Plain progress lines on stderr, for a log file or CI: a line when a step starts, at every
/// tenth of it, and when it ends.
struct Lines;

struct LineBar {
    step: String,
    total: u64,
    started: Instant,
    done: Mutex<u64>,
}

impl LineBar {
    fn line(&self, done: u64) {
        eprintln!(
            "{}: {done}/{} ({:.0} s)",
            self.step,
            self.total,
            self.started.elapsed().as_secs_f64()
        );
    }
}

impl ProgressBar for LineBar {
    fn inc(&self) {
        let Ok(mut done) = self.done.lock() else {
            return;
        };
        *done += 1;
        let tenth = self.total.div_ceil(10).max(1);
        if *done % tenth == 0 && *done < self.total {
            self.line(*done);
        }
    }

    fn finish(&self) {
        let done = self.done.lock().map_or(self.total, |d| *d);
        self.line(done);
    }
}

impl Progress for Lines {
    fn bar(&self, step: &str, total: u64) -> Box<dyn ProgressBar> {
        let bar = LineBar {
            step: step.to_string(),
            total,
            started: Instant::now(),
            done: Mutex::new(0),
        };
        bar.line(0);
        Box::new(bar)
    }

    fn note(&self, text: &str) {
        eprintln!("{text}");
    }
}

/// The progress of long steps on stderr: bars on a terminal, plain lines in a log file or CI.
pub fn progress_on_stderr() -> &'static dyn Progress {
    if std::io::stderr().is_terminal() {
        &Bars
    } else {
        &Lines
    }
}

/// Opens the recorders of an episode at `base` + `.rrd` / `.mcap`.
pub fn open_recorders(base: &Path) -> Result<Box<dyn EpisodeSink>, SinkError> {
    if let Some(dir) = base.parent() {
        std::fs::create_dir_all(dir).map_err(|source| SinkError::Io {
            sink: "recordings",
            action: "cannot create",
            path: dir.to_path_buf(),
            source,
        })?;
    }
    let rrd = base.with_extension("rrd");
    let mcap = base.with_extension("mcap");
    record::open_sinks(Some(&rrd), Some(&mcap))
}

/// Releases what a run holds, when it is stopped before its destructors run.
type Release = Box<dyn Fn() + Send + Sync>;

/// Prints, when the run is stopped by `signal`, what its folder keeps and the command that
/// continues it.
fn say_what_is_kept(signal: &str, out: &Path) {
    let count = |name: &str| experiment::journal::count_lines(&out.join(name));
    eprintln!(
        "\n{signal}: stopped. {} keeps what was done ({} floor record(s), {} episode(s)); \
         work in flight is lost. Continue with:\n  {}",
        out.display(),
        count(files::FLOORS),
        count(files::EPISODES),
        super::interrupt::resume_command()
    );
}

/// Runs `swpc experiment`.
pub fn run(args: ExperimentArgs) -> Result<()> {
    let mut config = config_of(&args)?;
    let shard = match &args.shard {
        Some(s) => ShardSpec::parse(s)?,
        None => ShardSpec::default(),
    };
    if args.print_config {
        return super::print(&config.to_toml());
    }
    config.episodes.urdf = resolve(&config.episodes.urdf);
    config.model.manifest = resolve(&config.model.manifest);
    let out = args.out.clone().unwrap_or_else(|| {
        // The quick run has a folder of its own: it must not take the full run's place.
        let base = PathBuf::from(if args.quick {
            "runs/experiment-quick"
        } else {
            "runs/experiment"
        });
        if shard.is_whole() {
            base
        } else {
            base.join(format!("shard-{}-of-{}", shard.index, shard.count))
        }
    });
    super::check_folder("--out", &out)?;
    let data_flag = if args.data.is_some() {
        "--data"
    } else {
        "data.dir"
    };
    super::check_folder(data_flag, &config.data.dir)?;
    experiment::dataset::check_apart(&out, &config.data.dir)?;
    let started = Instant::now();
    // Ctrl-C and SIGTERM say what is kept; set before any thread starts (see `interrupt`).
    let stop_lock: std::sync::Arc<Mutex<Option<Release>>> = std::sync::Arc::default();
    let stop_out = out.clone();
    let releaser = std::sync::Arc::clone(&stop_lock);
    super::interrupt::on_stop(move |signal| {
        say_what_is_kept(signal, &stop_out);
        if let Ok(guard) = releaser.lock()
            && let Some(release) = guard.as_ref()
        {
            release();
        }
    })
    .context("setting up Ctrl-C")?;
    // One process per run folder: a second one would interleave its records with ours.
    let lock = RunLock::acquire(&out)?;
    if let Ok(mut guard) = stop_lock.lock() {
        *guard = Some(Box::new(lock.releaser()));
    }
    if let Some(stale) = &lock.replaced {
        eprintln!(
            "{} was locked by {stale}, which is no longer running: taking it over",
            out.display()
        );
    }
    let scorer = super::open_scorer(&config.model.manifest, config.scorer_config())?;
    let progress = progress_on_stderr();
    let opener = open_recorders;
    let env = RunEnv {
        scorer: &scorer,
        progress,
        sinks: Some(&opener),
    };
    let options = RunOptions {
        out: out.clone(),
        shard,
        resume: args.resume,
        overwrite: args.overwrite,
    };
    let run = runner::run_shard(&config, &options, &env)?;
    let report = &run.report;
    eprintln!(
        "shard {shard}: scored {} calibration and {} test floors ({} failed), ran {} episodes \
         ({} already done) in {:.1} s",
        report.floors_scored.0,
        report.floors_scored.1,
        report.floors_failed,
        report.episodes_run,
        report.episodes_skipped,
        started.elapsed().as_secs_f64()
    );
    if !shard.is_whole() {
        eprintln!(
            "partial results in {}; when every shard is done: swpc merge <shard folders> --out DIR",
            out.display()
        );
        return Ok(());
    }
    let merged = shard::merge(std::slice::from_ref(&out), &out)?;
    super::merge::print_report(&merged)?;
    super::println(&format!("  {}", out.join(files::FLOORS).display()))?;
    eprintln!("total {:.1} s", started.elapsed().as_secs_f64());
    drop(run);
    drop(lock);
    Ok(())
}
