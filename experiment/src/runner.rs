//! Runs one shard of the experiment: the dataset, the split, scored instructions on the
//! calibration and test floors, calibration, and the embodied episodes of the test floors.
//!
//! Work is parallel over floors (rayon) and every record is written as soon as it is complete;
//! each record depends only on its key, the configuration and the seed, never on the thread that
//! made it. A floor that fails to load and an episode that errors are recorded with the reason,
//! and the batch goes on.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use rayon::prelude::*;
use scenes::{Dataset, FloorId};

use agent::baselines::llm::LlmBaselines;
use agent::scorer::Scorer;
use benchmark::episode::sweep::{SweepRule, SweepWork};
use benchmark::episode::{EpisodeKey, EpisodeOutcome, FloorScene};
use benchmark::split::{Split, SplitPart, split_floors};
use episode_events::{EpisodeSink, SinkError};

use crate::ExperimentError;
use crate::config::ExperimentConfig;
use crate::dataset::{DataLock, ensure_dataset};
use crate::episodes::{self, EpisodeStep, FloorRun, episode_keys, set_of, sweep_rules};
use crate::journal::{
    FloorKey, FloorRecord, JsonlWriter, SweepRecord, read_floor_records, read_jsonl,
};
use crate::layout::{RunManifest, files, read_manifest, remove_partials, write_json};
use crate::provenance::check_held_out;
use crate::results::calibrate;
use crate::scoring::{
    failed_record, llm_baselines, score_calibration_floors, score_floor, view_config,
};
use crate::shard::ShardSpec;

/// A progress bar of one step.
pub trait ProgressBar: Send + Sync {
    /// One more item done.
    fn inc(&self);
    /// The step is over.
    fn finish(&self);
}

/// Makes progress bars (the binary draws them on a terminal; a library caller may ignore them).
pub trait Progress: Sync {
    /// A bar for `step` with `total` items.
    fn bar(&self, step: &str, total: u64) -> Box<dyn ProgressBar>;
    /// A line of news ("generating 90 houses").
    fn note(&self, text: &str);
}

/// Progress that shows nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

struct NoBar;

impl ProgressBar for NoBar {
    fn inc(&self) {}
    fn finish(&self) {}
}

impl Progress for NoProgress {
    fn bar(&self, _step: &str, _total: u64) -> Box<dyn ProgressBar> {
        Box::new(NoBar)
    }
    fn note(&self, _text: &str) {}
}

/// Opens the recorders of one episode from a path without extension (`.rrd` and `.mcap` are
/// added by the opener).
pub type SinkOpener = dyn Fn(&Path) -> Result<Box<dyn EpisodeSink>, SinkError> + Sync;

/// What a shard run needs from its caller.
pub struct RunEnv<'a> {
    /// The scorer.
    pub scorer: &'a (dyn Scorer + Sync),
    /// Progress bars.
    pub progress: &'a dyn Progress,
    /// Opens recorders for the recorded episodes; `None` records nothing.
    pub sinks: Option<&'a SinkOpener>,
}

impl std::fmt::Debug for RunEnv<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunEnv")
            .field("scorer", &self.scorer.name())
            .finish_non_exhaustive()
    }
}

/// How to run a shard.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// The run folder.
    pub out: PathBuf,
    /// Which shard.
    pub shard: ShardSpec,
    /// Whether to continue the records already in `out` (the configuration must match) instead
    /// of starting afresh.
    pub resume: bool,
    /// Whether to start afresh over the records of a run already in `out`, deleting them;
    /// without it (and without `resume`) such a folder is refused, so that no run's results are
    /// lost to a command run twice.
    pub overwrite: bool,
}

/// What a shard run did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ShardReport {
    /// Floors scored in this call (calibration, test).
    pub floors_scored: (usize, usize),
    /// Floors that failed in this call.
    pub floors_failed: usize,
    /// Episodes run in this call.
    pub episodes_run: usize,
    /// Episodes found done already (resume).
    pub episodes_skipped: usize,
    /// Floors whose embodied sweep ran in this call.
    pub sweeps_run: usize,
    /// The work of this call's sweeps, summed over floors.
    pub sweep_work: SweepWork,
}

/// A finished shard run: what it did, and the dataset, still held for reading (the merge
/// that follows reads it too; see [`DataLock`]).
#[derive(Debug)]
pub struct ShardRun {
    /// What the run did.
    pub report: ShardReport,
    /// The data folder's lock, released when dropped.
    pub data_lock: DataLock,
}

/// What a test floor gave: whether it was scored in this call, whether it failed so, and
/// what it ran.
type TestFloorResult = Result<(bool, bool, FloorRun), ExperimentError>;

/// Runs the shard `options.shard` of the experiment into `options.out`.
///
/// # Errors
///
/// Configuration, dataset, IO and calibration errors. A floor or an episode that fails is
/// recorded, not returned.
pub fn run_shard(
    config: &ExperimentConfig,
    options: &RunOptions,
    env: &RunEnv<'_>,
) -> Result<ShardRun, ExperimentError> {
    config.validate()?;
    // A chat server that is not there is refused before any work.
    let llm = llm_baselines(config, env.progress)?;
    let (dataset, split, data_lock) = open_run_folder(config, options, env)?;
    let out = &options.out;
    let floors_path = out.join(files::FLOORS);
    // The records of an earlier run (resume), then this call's, in memory: the file is read once.
    let mut records: Vec<FloorRecord> = read_floor_records(&floors_path)?;
    let writer = Mutex::new(JsonlWriter::open_append(&floors_path)?);
    let view = view_config(config);
    let mut report = ShardReport::default();

    // 1. Every calibration floor (each shard needs the whole calibration).
    let scored = score_calibration_floors(
        config,
        env,
        &dataset,
        &split.calibration,
        &records,
        &writer,
        &view,
    )?;
    for rec in scored {
        report.floors_failed += usize::from(rec.error.is_some());
        report.floors_scored.0 += 1;
        records.push(rec);
    }
    let calibration = calibrate(config, &records)?;
    let set = set_of(
        config,
        &calibration,
        config.episodes.method,
        config.episodes.alpha,
    )?;

    // 2. This shard's test floors, scored, with their episodes.
    let episodes_path = out.join(files::EPISODES);
    let episodes_done: BTreeSet<EpisodeKey> = read_jsonl::<EpisodeOutcome>(&episodes_path)?
        .iter()
        .map(EpisodeOutcome::key)
        .collect();
    let test_done: BTreeMap<FloorKey, FloorRecord> = records
        .into_iter()
        .filter(|r| r.part == SplitPart::Test)
        .map(|r| (r.floor.clone(), r))
        .collect();
    let owned: Vec<(usize, &FloorId)> = split
        .test
        .iter()
        .enumerate()
        .filter(|(i, _)| options.shard.owns(*i))
        .collect();
    let largest_first = largest_first(&dataset, &owned);
    let setup = if config.episodes.enabled {
        Some(episodes::setup(config, |_| {})?)
    } else {
        None
    };
    let sweep_path = out.join(files::SWEEP);
    let sweeps_done: BTreeSet<FloorKey> = read_jsonl::<SweepRecord>(&sweep_path)?
        .into_iter()
        .map(|r| r.floor)
        .collect();
    let rules = if setup.is_some() && config.episodes.sweep {
        Some(sweep_rules(config, &calibration)?)
    } else {
        None
    };
    // Both journals are opened (and so exist) whether or not this shard runs episodes.
    let writer_of_episodes = JsonlWriter::open_append(&episodes_path)?;
    let writer_of_sweeps = JsonlWriter::open_append(&sweep_path)?;
    let steps = setup.as_ref().map(|setup| EpisodeStep {
        config,
        env,
        out,
        setup,
        set: &set,
        recorded: split
            .test
            .iter()
            .take(config.episodes.record)
            .map(FloorKey::from)
            .collect(),
        writer: Mutex::new(writer_of_episodes),
        sweep_writer: Mutex::new(writer_of_sweeps),
    });
    // The episodes of a floor's record still to run: none without a chair or for a failed floor.
    let pending = |rec: &FloorRecord| -> Vec<EpisodeKey> {
        if steps.is_none() || rec.error.is_some() {
            return Vec::new();
        }
        episode_keys(config, rec)
            .into_iter()
            .filter(|k| !episodes_done.contains(k))
            .collect()
    };
    // The floor's sweep still to run, with its rules: none without a chair or for a failed
    // floor.
    let sweep_of = |rec: &FloorRecord| -> Option<&[SweepRule]> {
        let rules = rules.as_deref()?;
        (rec.error.is_none() && !sweeps_done.contains(&rec.floor)).then_some(rules)
    };
    let bar = env
        .progress
        .bar("test floors and episodes", owned.len() as u64);
    let test_floor = |id: &FloorId| -> TestFloorResult {
        let key = FloorKey::from(id);
        let fresh;
        let (rec, scene, scored) = match test_done.get(&key) {
            Some(rec) => {
                if pending(rec).is_empty() && sweep_of(rec).is_none() {
                    bar.inc();
                    return Ok((false, false, FloorRun::default()));
                }
                (rec, FloorScene::load(&dataset, id, &view), false)
            }
            None => {
                let scene = FloorScene::load(&dataset, id, &view);
                fresh = scene
                    .as_ref()
                    .map_err(|e| e.to_string())
                    .and_then(|s| score_floor(config, s, SplitPart::Test, env.scorer, llm.as_ref()))
                    .unwrap_or_else(|e| failed_record(id, SplitPart::Test, e));
                if let Some(news) = llm.as_ref().and_then(LlmBaselines::take_stop_news) {
                    env.progress
                        .note(&format!("Prompt Set and Binary Set: {news}"));
                }
                lock(&writer)?.append(&fresh)?;
                (&fresh, scene, true)
            }
        };
        let keys = pending(rec);
        let sweep = sweep_of(rec);
        let ran = match (&scene, steps.as_ref()) {
            (Ok(scene), Some(steps)) if !keys.is_empty() || sweep.is_some() => {
                steps.run_floor(scene, rec, &keys, sweep)?
            }
            _ => FloorRun::default(),
        };
        bar.inc();
        Ok((scored, rec.error.is_some() && scored, ran))
    };
    // The floors are taken largest first, each by the next thread to come free, so that the
    // run does not end with one thread on a large floor; the results are put back in the
    // split's order.
    let mut results: Vec<(usize, TestFloorResult)> = largest_first
        .into_iter()
        .par_bridge()
        .map(|k| (k, test_floor(owned[k].1)))
        .collect();
    bar.finish();
    results.sort_by_key(|(k, _)| *k);
    for (_, r) in results {
        let (scored, failed, ran) = r?;
        report.floors_scored.1 += usize::from(scored);
        report.floors_failed += usize::from(failed);
        report.episodes_run += ran.episodes;
        if let Some(w) = ran.sweep {
            report.sweeps_run += 1;
            report.sweep_work.add(&w);
        }
    }
    report.episodes_skipped = episodes_done.len();
    Ok(ShardRun { report, data_lock })
}

/// The positions in `floors` ordered by the floor's room count, largest first (ties in the
/// given order): the floor's work grows with its rooms. A floor whose house file does not
/// load counts as empty; its error is reported when the floor itself is loaded.
fn largest_first(dataset: &Dataset, floors: &[(usize, &FloorId)]) -> Vec<usize> {
    let rooms: Vec<usize> = floors
        .par_iter()
        .map(|(_, id)| {
            dataset.load_house(&id.scan_id).map_or(0, |house| {
                house.regions.iter().filter(|r| r.level == id.level).count()
            })
        })
        .collect();
    let mut order: Vec<usize> = (0..floors.len()).collect();
    order.sort_by_key(|&k| std::cmp::Reverse(rooms[k]));
    order
}

/// The files of a run folder that hold a run's records or results.
const RUN_FILES: [&str; 7] = [
    files::RUN,
    files::FLOORS,
    files::EPISODES,
    files::SWEEP,
    files::RESULTS,
    files::CURVES,
    files::EMBODIED_CURVES,
];

/// Prepares the run folder: refuses (before any work) one of another configuration or shard
/// when resuming, and one that holds a run when neither resuming nor overwriting; removes what
/// a killed run left half-written, makes sure of the dataset, and writes the run's manifest.
/// Returns the dataset, its split and the data folder's lock.
fn open_run_folder(
    config: &ExperimentConfig,
    options: &RunOptions,
    env: &RunEnv<'_>,
) -> Result<(Dataset, Split, DataLock), ExperimentError> {
    let out = &options.out;
    let run_path = out.join(files::RUN);
    if options.resume && !run_path.exists() {
        env.progress.note(&format!(
            "--resume: {} holds no run to continue; starting afresh",
            out.display()
        ));
    }
    if !options.resume && !options.overwrite {
        let held: Vec<&str> = RUN_FILES
            .into_iter()
            .filter(|f| out.join(f).exists())
            .collect();
        if !held.is_empty() {
            let what = match read_manifest(out) {
                Ok(m) => format!(
                    "a run (shard {} of configuration {}, {} floor record(s))",
                    m.shard,
                    m.config_fingerprint,
                    crate::journal::count_lines(&out.join(files::FLOORS))
                ),
                Err(_) => format!("a run's files ({})", held.join(", ")),
            };
            return Err(ExperimentError::RunExists {
                dir: out.clone(),
                what,
            });
        }
    }
    std::fs::create_dir_all(out).map_err(|e| ExperimentError::io(out, e))?;
    let removed = remove_partials(out)?;
    if removed > 0 {
        env.progress.note(&format!(
            "removed {removed} unfinished file(s) (*.partial) that an interrupted run left in {}",
            out.display()
        ));
    }
    // A folder of another configuration or shard is refused before any work.
    let fingerprint = config.fingerprint();
    let resuming = options.resume && run_path.exists();
    if resuming {
        let have = read_manifest(out)?;
        if have.config_fingerprint != fingerprint || have.shard != options.shard {
            let settings = match ExperimentConfig::from_toml(&have.config, "run.json") {
                Ok(theirs) => config.differences(&theirs),
                Err(_) => Vec::new(),
            };
            let differ = if have.shard != options.shard {
                format!("shard {} here, {} there", options.shard, have.shard)
            } else {
                String::new()
            };
            let listed: Vec<String> = (!differ.is_empty())
                .then_some(differ)
                .into_iter()
                .chain(settings)
                .collect();
            return Err(ExperimentError::Mismatch(format!(
                "{} holds shard {} of configuration {}, not shard {} of {} ({}): resume with the \
                 same configuration and shard, or start afresh without --resume",
                out.display(),
                have.shard,
                have.config_fingerprint,
                options.shard,
                fingerprint,
                if listed.is_empty() {
                    "the settings differ".to_string()
                } else {
                    format!("what differs: {}", listed.join("; "))
                }
            )));
        }
    }
    let (dataset, data_lock) = ensure_dataset(config, env.progress)?;
    let floors = dataset
        .floors()
        .map_err(|source| ExperimentError::Dataset {
            dir: config.data.dir.clone(),
            source: Box::new(source),
        })?;
    let split = split_floors(&floors, &config.split);
    check_held_out(&split, env.scorer, config.user.describe.wording)?;
    let manifest = RunManifest {
        config_fingerprint: fingerprint,
        config: config.to_toml(),
        shard: options.shard,
        model: env.scorer.name().to_string(),
        test_floors: split.test.iter().map(|f| f.to_string()).collect(),
    };
    if !resuming {
        for name in &RUN_FILES[1..] {
            let p = out.join(name);
            if p.exists() {
                std::fs::remove_file(&p).map_err(|e| ExperimentError::io(&p, e))?;
            }
        }
    }
    write_json(&run_path, &manifest)?;
    Ok((dataset, split, data_lock))
}

pub(crate) fn lock<T>(m: &Mutex<T>) -> Result<std::sync::MutexGuard<'_, T>, ExperimentError> {
    m.lock()
        .map_err(|_| ExperimentError::Mismatch("a worker panicked while writing records".into()))
}

impl From<SinkError> for ExperimentError {
    fn from(e: SinkError) -> Self {
        ExperimentError::Recorders(e)
    }
}

impl From<benchmark::episode::EpisodeError> for ExperimentError {
    fn from(e: benchmark::episode::EpisodeError) -> Self {
        ExperimentError::Episode(Box::new(e))
    }
}
