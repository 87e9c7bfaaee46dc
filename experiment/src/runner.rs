//! Runs one shard of the experiment: the dataset, the split, scored instructions on the
//! calibration and test floors, calibration, and the embodied episodes of the test floors.
//!
//! Work is parallel over floors (rayon) and every record is written as soon as it is complete;
//! each record depends only on its key, the configuration and the seed, never on the thread that
//! made it. A floor that fails to load and an episode that errors are recorded with the reason,
//! and the batch goes on.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use scenes::{Dataset, FloorId};
use serde::{Deserialize, Serialize};
use sim::{ViewConfig, WheelchairModel, WorldConfig};

use agent::baselines::llm::{Candidate, LlmBaselines, LlmConfig, LlmOutcome};
use agent::conformal::{Decision, Predictor};

use agent::episode::sweep::{SetFn, SweepInstruction, SweepRule, SweepWork, sweep_floor};
use agent::episode::{
    DriveCache, DriveContext, EpisodeConfig, EpisodeKey, EpisodeOutcome, FloorScene, SetRule,
    failed_outcome, grid_config, load_wheelchair, run_episode,
};
use agent::instruct::{InstructionParser, RuleParser};
use agent::scorer::Scorer;
use agent::split::{SplitPart, split_floors};
use agent::user::{User, stable_hash};
use episode_events::{EpisodeSink, NullSink, SinkError};

use crate::ExperimentError;
use crate::config::ExperimentConfig;
use crate::journal::{
    FloorKey, FloorRecord, InstructionRow, JsonlWriter, LlmAnswer, SweepPointRecord, SweepRecord,
    SweepRuleRecord, read_jsonl,
};
use crate::results::{CalibrationFile, NO_HELP, SIMPLE_SET, TOP_K, calibrate};
use crate::shard::{RunManifest, ShardSpec, files, read_manifest, write_json};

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

/// The manifest of a generated dataset, `swpc-dataset.json` in its folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DatasetManifest {
    /// Houses generated.
    pub houses: usize,
    /// The generator's seed.
    pub seed: u64,
    /// The generator's configuration, as JSON.
    pub synth: serde_json::Value,
}

/// The manifest's file name.
pub const DATASET_MANIFEST: &str = "swpc-dataset.json";
const GENERATING_MARK: &str = ".swpc-generating";

/// Makes sure the dataset of `config` exists: reuses a generated one whose manifest matches,
/// and otherwise (re)generates it. A folder of scans without the manifest is used as it is
/// when `data.generate` is false, and refused when it is true (it may be real data).
pub fn ensure_dataset(
    config: &ExperimentConfig,
    progress: &dyn Progress,
) -> Result<Dataset, ExperimentError> {
    let dir = &config.data.dir;
    let data_err = |source: scenes::Error| ExperimentError::Dataset {
        dir: dir.clone(),
        source: Box::new(source),
    };
    if !config.data.generate {
        return Dataset::open(dir).map_err(data_err);
    }
    let synth = scenes::synth::SynthConfig::default();
    let want = DatasetManifest {
        houses: config.data.houses,
        seed: config.data.seed,
        synth: serde_json::to_value(&synth).map_err(|e| ExperimentError::Format {
            path: dir.join(DATASET_MANIFEST),
            message: e.to_string(),
        })?,
    };
    let manifest_path = dir.join(DATASET_MANIFEST);
    if let Ok(text) = std::fs::read_to_string(&manifest_path)
        && let Ok(have) = serde_json::from_str::<DatasetManifest>(&text)
        && have == want
        && !dir.join(GENERATING_MARK).exists()
    {
        return Dataset::open(dir).map_err(data_err);
    }
    let ours = manifest_path.exists() || dir.join(GENERATING_MARK).exists();
    let non_empty = std::fs::read_dir(dir).is_ok_and(|mut d| d.next().is_some());
    if non_empty && !ours {
        return Err(ExperimentError::NotGenerated(dir.display().to_string()));
    }
    if dir.exists() {
        std::fs::remove_dir_all(dir).map_err(|e| ExperimentError::io(dir, e))?;
    }
    std::fs::create_dir_all(dir).map_err(|e| ExperimentError::io(dir, e))?;
    let mark = dir.join(GENERATING_MARK);
    std::fs::write(&mark, b"").map_err(|e| ExperimentError::io(&mark, e))?;
    progress.note(&format!(
        "generating {} synthetic houses (seed {}) into {}",
        config.data.houses,
        config.data.seed,
        dir.display()
    ));
    scenes::synth::generate_dataset(dir, config.data.houses, config.data.seed, &synth).map_err(
        |source| ExperimentError::Generate {
            dir: dir.clone(),
            source: Box::new(source),
        },
    )?;
    write_json(&manifest_path, &want)?;
    std::fs::remove_file(&mark).map_err(|e| ExperimentError::io(&mark, e))?;
    Dataset::open(dir).map_err(data_err)
}

/// The view configuration of the scorer's room views.
pub fn view_config(config: &ExperimentConfig) -> ViewConfig {
    ViewConfig {
        size_px: config.model.view_px,
        ..ViewConfig::default()
    }
}

/// The episodes' configuration from the experiment's.
pub fn episode_config(config: &ExperimentConfig) -> EpisodeConfig {
    EpisodeConfig {
        seed: config.seed,
        user: config.user.clone(),
        dialogue: config.dialogue.clone(),
        drive: true,
        max_sim_time_s: config.episodes.max_sim_time_s,
        urdf: config.episodes.urdf.clone(),
        ..EpisodeConfig::default()
    }
}

/// Scores every (room, setting) instruction of a floor.
fn score_floor(
    config: &ExperimentConfig,
    scene: &FloorScene,
    part: SplitPart,
    scorer: &dyn Scorer,
    llm: Option<&LlmBaselines>,
) -> Result<FloorRecord, String> {
    let parser = RuleParser;
    let mut rows = Vec::new();
    for room in 0..scene.rooms() {
        for &setting in &config.settings {
            let mut user = scene.person(room, setting, &config.user, config.seed);
            let instruction = user.instruction();
            let description = parser
                .room_description(&instruction)
                .unwrap_or_else(|_| instruction.clone());
            rows.push(InstructionRow {
                room,
                setting,
                instruction,
                description,
                probs: Vec::new(),
                prompt_set: None,
                binary_set: None,
            });
        }
    }
    let texts: Vec<&str> = rows.iter().map(|r| r.description.as_str()).collect();
    let probs = scorer
        .score_batch(&scene.views, &texts)
        .map_err(|e| format!("scoring: {}", agent::error_chain(&e)))?;
    if probs.len() != rows.len() {
        return Err(format!(
            "scoring: the scorer returned {} rows for {} descriptions",
            probs.len(),
            rows.len()
        ));
    }
    for (row, p) in rows.iter_mut().zip(probs) {
        if p.len() != scene.rooms() {
            return Err(format!(
                "scoring: a row has {} probabilities for {} rooms",
                p.len(),
                scene.rooms()
            ));
        }
        row.probs = p;
    }
    if let Some(llm) = llm.filter(|l| l.is_configured() && part == SplitPart::Test) {
        let candidates = llm_candidates(scene)?;
        for row in &mut rows {
            row.prompt_set = Some(llm_answer(llm.prompt_set(&row.instruction, &candidates)));
            let top = agent::baselines::top_room(&row.probs_f64()).unwrap_or(0);
            row.binary_set = Some(llm_answer(llm.binary_set(
                &row.instruction,
                &candidates,
                top,
            )));
        }
    }
    rows.sort_by_key(|r| (r.room, r.setting));
    Ok(FloorRecord {
        floor: FloorKey::from(&scene.id),
        part,
        regions: scene.floor.regions.iter().map(|r| r.index).collect(),
        labels: scene
            .floor
            .regions
            .iter()
            .map(|r| r.label.code().to_string())
            .collect(),
        rows,
        error: None,
    })
}

fn llm_candidates(scene: &FloorScene) -> Result<Vec<Candidate>, String> {
    scene
        .views
        .rooms
        .iter()
        .map(|v| {
            sim::RgbImage {
                width: v.image.width,
                height: v.image.height,
                pixels: v.image.pixels.clone(),
            }
            .to_png()
            .map(|png| Candidate {
                image_png: Some(png),
                caption: None,
            })
            .map_err(|e| format!("encoding a view for the LLM: {}", agent::error_chain(&e)))
        })
        .collect()
}

fn llm_answer(r: Result<LlmOutcome, agent::baselines::llm::LlmError>) -> LlmAnswer {
    match r {
        Ok(LlmOutcome::Decided { decision, .. }) => LlmAnswer::Set(match decision {
            Decision::Single(r) => vec![r],
            Decision::Ask(rooms) => rooms,
            Decision::AskOpen => Vec::new(),
        }),
        Ok(LlmOutcome::NotRun { reason }) => LlmAnswer::Failed(reason),
        Err(e) => LlmAnswer::Failed(e.to_string()),
    }
}

fn failed_record(id: &FloorId, part: SplitPart, error: String) -> FloorRecord {
    FloorRecord {
        floor: FloorKey::from(id),
        part,
        regions: Vec::new(),
        labels: Vec::new(),
        rows: Vec::new(),
        error: Some(error),
    }
}

/// The episodes of a test floor: `per_floor` (room, setting) pairs drawn by a shuffle seeded
/// from the seed and the floor (every pair when `per_floor` is 0), sorted.
pub fn episode_keys(config: &ExperimentConfig, record: &FloorRecord) -> Vec<EpisodeKey> {
    let mut pairs: Vec<EpisodeKey> = record
        .regions
        .iter()
        .flat_map(|&region| {
            config.settings.iter().map(move |&setting| EpisodeKey {
                scan: record.floor.scan.clone(),
                level: record.floor.level,
                target: region,
                setting,
            })
        })
        .collect();
    pairs.sort();
    let n = config.episodes.per_floor;
    if n > 0 && n < pairs.len() {
        let mut rng = ChaCha8Rng::seed_from_u64(stable_hash(&[
            b"episodes",
            &config.seed.to_le_bytes(),
            record.floor.scan.as_bytes(),
            &(record.floor.level as u64).to_le_bytes(),
        ]));
        pairs.shuffle(&mut rng);
        pairs.truncate(n);
        pairs.sort();
    }
    pairs
}

/// The predictor of the episodes: the pooled calibration, whatever the setting of the
/// instruction (the agent does not hear the setting).
fn episode_predictor(
    config: &ExperimentConfig,
    calibration: &CalibrationFile,
) -> Result<Predictor, ExperimentError> {
    let method = config.conformal.method(&config.episodes.method)?;
    Ok(calibration
        .calibration(method)?
        .predictor(config.episodes.alpha)?)
}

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
) -> Result<ShardReport, ExperimentError> {
    config.validate()?;
    let (dataset, split) = open_run_folder(config, options, env)?;
    let llm = llm_baselines(config)?;
    let out = &options.out;
    let floors_path = out.join(files::FLOORS);
    // The records of an earlier run (resume), then this call's, in memory: the file is read once.
    let mut records: Vec<FloorRecord> = read_jsonl(&floors_path)?;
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
    let predictor = episode_predictor(config, &calibration)?;

    // 2. This shard's test floors, scored, with their episodes.
    let episodes_path = out.join(files::EPISODES);
    let episodes_done: BTreeSet<EpisodeKey> = read_jsonl::<EpisodeOutcome>(&episodes_path)?
        .iter()
        .map(EpisodeOutcome::key)
        .collect();
    let test_done: std::collections::BTreeMap<FloorKey, FloorRecord> = records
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
    let ep_config = episode_config(config);
    let chair = if config.episodes.enabled {
        Some(load_wheelchair(&ep_config)?)
    } else {
        None
    };
    let sweep_path = out.join(files::SWEEP);
    let sweeps_done: BTreeSet<FloorKey> = read_jsonl::<SweepRecord>(&sweep_path)?
        .into_iter()
        .map(|r| r.floor)
        .collect();
    let rules = if chair.is_some() && config.episodes.sweep {
        Some(sweep_rules(config, &calibration)?)
    } else {
        None
    };
    let world = config.physics.world();
    let episodes = EpisodeStep {
        config,
        env,
        out,
        predictor: &predictor,
        ep_config: &ep_config,
        world: &world,
        recorded: split
            .test
            .iter()
            .take(config.episodes.record)
            .map(FloorKey::from)
            .collect(),
        writer: Mutex::new(JsonlWriter::open_append(&episodes_path)?),
        sweep_writer: Mutex::new(JsonlWriter::open_append(&sweep_path)?),
    };
    // The episodes of a floor's record still to run: none without a chair or for a failed floor.
    let pending = |rec: &FloorRecord| -> Vec<EpisodeKey> {
        if chair.is_none() || rec.error.is_some() {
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
                lock(&writer)?.append(&fresh)?;
                (&fresh, scene, true)
            }
        };
        let keys = pending(rec);
        let sweep = sweep_of(rec);
        let ran = match (&scene, chair.as_ref()) {
            (Ok(scene), Some(chair)) if !keys.is_empty() || sweep.is_some() => {
                episodes.run_floor(scene, chair, rec, &keys, sweep)?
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
    Ok(report)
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

/// Prepares the run folder: refuses one of another configuration or shard when resuming
/// (before any work), removes what a killed run left half-written, makes sure of the dataset,
/// and writes the run's manifest. Returns the dataset and its split.
fn open_run_folder(
    config: &ExperimentConfig,
    options: &RunOptions,
    env: &RunEnv<'_>,
) -> Result<(Dataset, agent::split::Split), ExperimentError> {
    let out = &options.out;
    if options.resume && !out.join(files::RUN).exists() {
        env.progress.note(&format!(
            "--resume: {} holds no run to continue; starting afresh",
            out.display()
        ));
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
    let run_path = out.join(files::RUN);
    let fingerprint = config.fingerprint();
    let resuming = options.resume && run_path.exists();
    if resuming {
        let have = read_manifest(out)?;
        if have.config_fingerprint != fingerprint || have.shard != options.shard {
            return Err(ExperimentError::Mismatch(format!(
                "{} holds shard {} of configuration {}, not shard {} of {}: resume with the \
                 same configuration and shard, or start afresh without --resume",
                out.display(),
                have.shard,
                have.config_fingerprint,
                options.shard,
                fingerprint
            )));
        }
    }
    let dataset = ensure_dataset(config, env.progress)?;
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
        for name in [
            files::FLOORS,
            files::EPISODES,
            files::SWEEP,
            files::RESULTS,
            files::CURVES,
            files::EMBODIED_CURVES,
        ] {
            let p = out.join(name);
            if p.exists() {
                std::fs::remove_file(&p).map_err(|e| ExperimentError::io(&p, e))?;
            }
        }
    }
    write_json(&run_path, &manifest)?;
    Ok((dataset, split))
}

/// The multimodal-LLM baselines, when a chat server is configured.
fn llm_baselines(config: &ExperimentConfig) -> Result<Option<LlmBaselines>, ExperimentError> {
    if config.baselines.llm_base_url.is_empty() {
        return Ok(None);
    }
    let c = LlmConfig {
        base_url: Some(config.baselines.llm_base_url.clone()),
        model: config.baselines.llm_model.clone(),
        timeout_secs: config.baselines.llm_timeout_s,
        ..LlmConfig::default()
    };
    LlmBaselines::from_config(&c)
        .map(Some)
        .map_err(ExperimentError::Llm)
}

/// Scores the calibration floors that `records` do not hold yet, in parallel, appending each
/// record to `writer` as it is done; returns the new records.
fn score_calibration_floors(
    config: &ExperimentConfig,
    env: &RunEnv<'_>,
    dataset: &Dataset,
    floors: &[FloorId],
    records: &[FloorRecord],
    writer: &Mutex<JsonlWriter>,
    view: &ViewConfig,
) -> Result<Vec<FloorRecord>, ExperimentError> {
    let done: BTreeSet<(SplitPart, FloorKey)> =
        records.iter().map(|r| (r.part, r.floor.clone())).collect();
    let todo: Vec<&FloorId> = floors
        .iter()
        .filter(|f| !done.contains(&(SplitPart::Calibration, FloorKey::from(*f))))
        .collect();
    let bar = env.progress.bar("calibration floors", todo.len() as u64);
    let results: Vec<Result<FloorRecord, ExperimentError>> = todo
        .par_iter()
        .map(|id| {
            let rec = FloorScene::load(dataset, id, view)
                .map_err(|e| e.to_string())
                .and_then(|scene| {
                    score_floor(config, &scene, SplitPart::Calibration, env.scorer, None)
                })
                .unwrap_or_else(|e| failed_record(id, SplitPart::Calibration, e));
            lock(writer)?.append(&rec)?;
            bar.inc();
            Ok(rec)
        })
        .collect();
    bar.finish();
    results.into_iter().collect()
}

/// What the episodes of the test floors share.
struct EpisodeStep<'a> {
    config: &'a ExperimentConfig,
    env: &'a RunEnv<'a>,
    out: &'a Path,
    /// One predictor for every episode: the agent is not told the setting.
    predictor: &'a Predictor,
    ep_config: &'a EpisodeConfig,
    world: &'a WorldConfig,
    /// The floors whose first episode is recorded.
    recorded: BTreeSet<FloorKey>,
    writer: Mutex<JsonlWriter>,
    sweep_writer: Mutex<JsonlWriter>,
}

/// What a test floor gave: whether it was scored in this call, whether it failed so, and
/// what it ran.
type TestFloorResult = Result<(bool, bool, FloorRun), ExperimentError>;

/// What one test floor ran in this call.
#[derive(Debug, Default)]
struct FloorRun {
    /// Episodes run.
    episodes: usize,
    /// The sweep's work, when it ran.
    sweep: Option<SweepWork>,
}

impl EpisodeStep<'_> {
    /// Runs the embodied sweep of one loaded floor (when `sweep` gives its rules) and then its
    /// episodes `keys`, with one cache of drives for both; appends the sweep's record and each
    /// episode's outcome as they end (a failed sweep or episode is a record too).
    fn run_floor(
        &self,
        scene: &FloorScene,
        chair: &WheelchairModel,
        rec: &FloorRecord,
        keys: &[EpisodeKey],
        sweep: Option<&[SweepRule]>,
    ) -> Result<FloorRun, ExperimentError> {
        let key = &rec.floor;
        let grid = scene.grid(self.world, &grid_config());
        let drives = DriveCache::new();
        // One drive context for the sweep and the episodes: they share the floor's drives.
        let ctx = grid.as_ref().map(|grid| DriveContext {
            grid,
            chair,
            world: self.world,
            drives: Some(&drives),
        });
        let mut ran = FloorRun::default();
        if let Some(rules) = sweep {
            let result = match &ctx {
                Ok(ctx) => self.sweep_floor(scene, ctx, rec, rules),
                Err(e) => Err(agent::error_chain(*e)),
            };
            let record = match result {
                Ok(record) => record,
                Err(error) => SweepRecord {
                    floor: key.clone(),
                    rules: Vec::new(),
                    work: SweepWork::default(),
                    error: Some(error),
                },
            };
            lock(&self.sweep_writer)?.append(&record)?;
            ran.sweep = Some(record.work);
        }
        for (i, k) in keys.iter().enumerate() {
            let rule = SetRule {
                predictor: self.predictor,
                alpha: self.config.episodes.alpha,
            };
            let outcome = match &ctx {
                Ok(ctx) => {
                    let mut sink: Box<dyn EpisodeSink> = match self.env.sinks {
                        Some(open) if i == 0 && self.recorded.contains(key) => {
                            open(&self.out.join("recordings").join(k.file_stem()))?
                        }
                        _ => Box::new(NullSink),
                    };
                    let r = run_episode(
                        scene,
                        k.target,
                        k.setting,
                        self.env.scorer,
                        &RuleParser,
                        rule,
                        Some(ctx),
                        self.ep_config,
                        sink.as_mut(),
                    );
                    let r = match r {
                        Ok(o) => sink.finish().map(|()| o).map_err(Into::into),
                        Err(e) => Err(e),
                    };
                    r.unwrap_or_else(|e| failed_outcome(k, self.ep_config, rule, &e))
                }
                Err(e) => failed_outcome(k, self.ep_config, rule, e),
            };
            lock(&self.writer)?.append(&outcome)?;
            ran.episodes += 1;
        }
        Ok(ran)
    }

    /// The embodied sweep of one floor as its record, or why it could not run.
    fn sweep_floor(
        &self,
        scene: &FloorScene,
        ctx: &DriveContext<'_>,
        rec: &FloorRecord,
        rules: &[SweepRule],
    ) -> Result<SweepRecord, String> {
        let probs: Vec<Vec<f64>> = rec.rows.iter().map(InstructionRow::probs_f64).collect();
        let instructions = rec
            .rows
            .iter()
            .zip(&probs)
            .map(|(row, p)| {
                let target = *rec.regions.get(row.room).ok_or_else(|| {
                    format!("a row names room {} of {}", row.room, rec.regions.len())
                })?;
                Ok(SweepInstruction {
                    target,
                    setting: row.setting,
                    description: &row.description,
                    probs: p,
                })
            })
            .collect::<Result<Vec<_>, String>>()?;
        let swept = sweep_floor(
            scene,
            ctx,
            self.env.scorer,
            &RuleParser,
            &instructions,
            rules,
            self.ep_config,
        )
        .map_err(|e| agent::error_chain(&e))?;
        Ok(SweepRecord {
            floor: rec.floor.clone(),
            rules: rules
                .iter()
                .zip(swept.tallies)
                .map(|(rule, tallies)| SweepRuleRecord {
                    method: rule.name.clone(),
                    points: rule
                        .points
                        .iter()
                        .zip(tallies)
                        .map(|((alpha, _), settings)| SweepPointRecord {
                            alpha: *alpha,
                            settings,
                        })
                        .collect(),
                })
                .collect(),
            work: swept.work,
            error: None,
        })
    }
}

/// The rules of the embodied sweep: every configured conformal method at every alpha of the
/// sweep grid (calibrated on every setting pooled, as the agent is), Simple Set on the same
/// grid, No Help and top-k.
pub fn sweep_rules(
    config: &ExperimentConfig,
    calibration: &CalibrationFile,
) -> Result<Vec<SweepRule>, ExperimentError> {
    let alphas =
        agent::conformal::alpha_grid(config.episodes.sweep_alpha_step).map_err(|source| {
            ExperimentError::Parameter {
                field: "episodes.sweep_alpha_step",
                source,
            }
        })?;
    let mut rules = Vec::new();
    for method in config.conformal.parsed_methods()? {
        let c = calibration.calibration(method)?;
        let points = alphas
            .iter()
            .map(|&a| Ok((Some(a), SetFn::Conformal(c.predictor(a)?))))
            .collect::<Result<Vec<_>, ExperimentError>>()?;
        rules.push(SweepRule {
            name: method.name().to_string(),
            points,
        });
    }
    rules.push(SweepRule {
        name: SIMPLE_SET.into(),
        points: alphas
            .iter()
            .map(|&a| (Some(a), SetFn::SimpleSet(a)))
            .collect(),
    });
    rules.push(SweepRule {
        name: NO_HELP.into(),
        points: vec![(None, SetFn::NoHelp)],
    });
    rules.push(SweepRule {
        name: TOP_K.into(),
        points: vec![(None, SetFn::TopK(config.baselines.top_k))],
    });
    Ok(rules)
}

/// Refuses a split whose calibration or test floors include a training floor of the model, and
/// people who would speak the wording family of its training texts (both read from its
/// manifest's provenance; a model without one is not checked).
pub fn check_held_out(
    split: &agent::split::Split,
    scorer: &dyn Scorer,
    wording: agent::describe::Wording,
) -> Result<(), ExperimentError> {
    let Some(provenance) = scorer.provenance() else {
        return Ok(());
    };
    let model = scorer.name().to_string();
    if provenance.wording == Some(wording) {
        return Err(ExperimentError::TrainingWording { model, wording });
    }
    let trained = provenance
        .read_training_floors()
        .map_err(|e| ExperimentError::Provenance {
            model: model.clone(),
            source: Box::new(e),
        })?;
    for (part, floors) in [("calibration", &split.calibration), ("test", &split.test)] {
        let seen: Vec<String> = floors
            .iter()
            .filter(|f| trained.contains(f))
            .map(|f| f.to_string())
            .collect();
        if !seen.is_empty() {
            return Err(ExperimentError::TrainingFloors {
                model,
                part,
                floors: seen,
            });
        }
    }
    Ok(())
}

/// Removes the temporaries (`*.partial`) of [`crate::journal::write_atomic`] that a killed
/// run left in `dir` and its own sub-folders (figures, recordings); returns how many.
pub fn remove_partials(dir: &Path) -> Result<usize, ExperimentError> {
    let atomic = |e: atomicio::Error| {
        let path = e.path().to_path_buf();
        ExperimentError::io(&path, e.into_io())
    };
    let mut removed = atomicio::remove_partials(dir).map_err(atomic)?;
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(removed),
        Err(e) => return Err(ExperimentError::io(dir, e)),
    };
    for entry in entries {
        let entry = entry.map_err(|e| ExperimentError::io(dir, e))?;
        if entry.file_type().is_ok_and(|t| t.is_dir()) {
            removed += atomicio::remove_partials(&entry.path()).map_err(atomic)?;
        }
    }
    Ok(removed)
}

fn lock<T>(m: &Mutex<T>) -> Result<std::sync::MutexGuard<'_, T>, ExperimentError> {
    m.lock()
        .map_err(|_| ExperimentError::Mismatch("a worker panicked while writing records".into()))
}

impl From<SinkError> for ExperimentError {
    fn from(e: SinkError) -> Self {
        ExperimentError::Recorders(e)
    }
}

impl From<agent::episode::EpisodeError> for ExperimentError {
    fn from(e: agent::episode::EpisodeError) -> Self {
        ExperimentError::Episode(Box::new(e))
    }
}
