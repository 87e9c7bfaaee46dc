//! From scored records to the paper's numbers: calibration per setting, the alpha sweep of
//! every conformal method, every baseline, their average over the settings, the summary of
//! the embodied episodes, and coverage diagnostics of the episodes' method (its coverage over
//! random re-splits of the floors and of the pairs, by room type and by set size), which show
//! that the fixed split's coverage is one draw.
//!
//! Everything here is a pure function of the records (sorted by key before use) and the
//! configuration: the same records give byte-identical `results.json` and `curves.csv` however
//! many threads or shards produced them.

use std::collections::BTreeMap;

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::baselines::{no_help, simple_set, top_k};
use crate::conformal::{
    Calibration, ConformalError, Decision, Method, PredictionSet, SetMetrics, SizeBucket,
    SplitConfig, alpha_grid, coverage_by_group, coverage_by_set_size, coverage_over_splits, sweep,
};
use crate::describe::Setting;
use crate::episode::{EpisodeOutcome, FailureReason};
use crate::split::SplitPart;
use crate::user::stable_hash;

use super::ExperimentError;
use super::config::ExperimentConfig;
use super::records::{FloorRecord, LlmAnswer};

/// The setting name of the mean over the settings.
pub const AVERAGE: &str = "average";

/// The baselines' names, as in `curves.csv`.
pub const NO_HELP: &str = "no-help";
/// Simple Set.
pub const SIMPLE_SET: &str = "simple-set";
/// Top-k.
pub const TOP_K: &str = "top-k";
/// Prompt Set.
pub const PROMPT_SET: &str = "prompt-set";
/// Binary Set.
pub const BINARY_SET: &str = "binary-set";

/// One row of `curves.csv`: a method's metrics in one setting at one alpha (none for methods
/// without one).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CurveRow {
    /// The method.
    pub method: String,
    /// The setting, or `average`.
    pub setting: String,
    /// The error rate, for methods that have one.
    pub alpha: Option<f64>,
    /// Success rate.
    pub success: f64,
    /// Help rate.
    pub help_rate: f64,
    /// Mean set size.
    pub avg_set_size: f64,
    /// Mean set size over rooms on the floor.
    pub normalized_set_size: f64,
    /// Coverage (share of sets holding the intended room).
    pub coverage: f64,
}

impl CurveRow {
    fn new(method: &str, setting: &str, alpha: Option<f64>, m: &SetMetrics) -> CurveRow {
        CurveRow {
            method: method.into(),
            setting: setting.into(),
            alpha,
            success: m.success_rate,
            help_rate: m.help_rate,
            avg_set_size: m.avg_set_size,
            normalized_set_size: m.avg_normalized_set_size,
            coverage: m.coverage(),
        }
    }
}

/// A method's metrics at the chosen alpha (or its only operating point).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MethodResult {
    /// `ok`, or `not_run` (with `reason`) for a baseline that could not run.
    pub status: String,
    /// Why it did not run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// The error rate, for methods that have one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alpha: Option<f64>,
    /// q_hat at alpha, for conformal methods (`None` when infinite: a full or empty set).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub qhat: Option<f64>,
    /// Instructions evaluated.
    pub n: usize,
    /// Success rate.
    pub success: f64,
    /// Help rate.
    pub help_rate: f64,
    /// Mean set size.
    pub avg_set_size: f64,
    /// Mean normalized set size.
    pub normalized_set_size: f64,
    /// Coverage.
    pub coverage: f64,
}

impl MethodResult {
    fn ok(row: &CurveRow, n: usize, qhat: Option<f64>) -> MethodResult {
        MethodResult {
            status: "ok".into(),
            reason: None,
            alpha: row.alpha,
            qhat,
            n,
            success: row.success,
            help_rate: row.help_rate,
            avg_set_size: row.avg_set_size,
            normalized_set_size: row.normalized_set_size,
            coverage: row.coverage,
        }
    }

    fn not_run(reason: &str) -> MethodResult {
        MethodResult {
            status: "not_run".into(),
            reason: Some(reason.into()),
            alpha: None,
            qhat: None,
            n: 0,
            success: f64::NAN,
            help_rate: f64::NAN,
            avg_set_size: f64::NAN,
            normalized_set_size: f64::NAN,
            coverage: f64::NAN,
        }
    }
}

/// The operating points the paper quotes, read off our curves (average over the settings).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Comparisons {
    /// No Help's success.
    pub no_help_success: f64,
    /// Per conformal method: the best success with normalized set size at most 0.13 (the
    /// paper's Prompt Set size, where it reports CP at 53%).
    pub success_at_normalized_size_0_13: BTreeMap<String, f64>,
    /// Per conformal method: the best success with help rate at most 0.15 (the paper's Prompt
    /// Set help rate, where it reports CP at 31%).
    pub success_at_help_rate_0_15: BTreeMap<String, f64>,
    /// Per conformal method: the best success with the help rate of Simple Set at the chosen
    /// alpha, and Simple Set's own success there (a calibrated against an uncalibrated set).
    pub success_at_simple_set_help_rate: BTreeMap<String, f64>,
}

/// Sizes of the data behind the results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DataSummary {
    /// Calibration floors scored.
    pub calibration_floors: usize,
    /// Test floors scored.
    pub test_floors: usize,
    /// Rooms on the calibration floors.
    pub calibration_rooms: usize,
    /// Rooms on the test floors.
    pub test_rooms: usize,
    /// Calibration pairs per setting.
    pub calibration_pairs: BTreeMap<String, usize>,
    /// Test instructions per setting.
    pub test_instructions: BTreeMap<String, usize>,
    /// Floors that failed, with their reasons.
    pub failed_floors: BTreeMap<String, String>,
}

/// The summary of embodied episodes (one setting, or all).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeSummary {
    /// Episodes.
    pub n: usize,
    /// Share whose agent chose the intended room.
    pub recognition_success: f64,
    /// Share whose chair reached the room it chose.
    pub navigation_success: f64,
    /// Share whose chair reached the intended room.
    pub task_success: f64,
    /// Share in which the agent asked.
    pub help_rate: f64,
    /// Mean questions per episode.
    pub mean_questions: f64,
    /// Mean first-set size.
    pub mean_set_size: f64,
    /// Mean SPL.
    pub spl: f64,
    /// Mean path driven, metres.
    pub mean_path_length_m: f64,
    /// Mean collisions.
    pub mean_collisions: f64,
    /// Mean simulated drive time, seconds.
    pub mean_sim_time_s: f64,
    /// Episodes per failure reason.
    pub failure_reasons: BTreeMap<String, usize>,
}

/// Everything `results.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Results {
    /// The configuration fingerprint.
    pub config_fingerprint: String,
    /// The experiment's seed.
    pub seed: u64,
    /// The error rate the per-method results are given at.
    pub alpha: f64,
    /// The scorer's name.
    pub model: String,
    /// Data sizes.
    pub data: DataSummary,
    /// Per setting (and `average`), per method.
    pub settings: BTreeMap<String, BTreeMap<String, MethodResult>>,
    /// The paper's operating points.
    pub comparisons: Comparisons,
    /// Embodied episodes per setting and over all (`average`); absent when none ran.
    pub episodes: BTreeMap<String, EpisodeSummary>,
    /// Coverage diagnostics of the episodes' conformal method at `alpha` (empty in files
    /// written before they existed).
    #[serde(default)]
    pub diagnostics: Diagnostics,
}

/// Coverage diagnostics of one conformal method at one alpha: how far the fixed split's
/// coverage is from its mean over random re-splits (pairs are clustered by floor, so the fixed
/// split is one draw of many), and where the sets cover (by room type, by set size).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Diagnostics {
    /// The method (`episodes.method`).
    pub method: String,
    /// The error rate (the results' `alpha`).
    pub alpha: f64,
    /// Re-splits of each kind asked for (`conformal.resplits`; 0: none were run).
    pub resplits: usize,
    /// Per setting, by name.
    pub settings: BTreeMap<String, SettingDiagnostics>,
}

/// The diagnostics of one setting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SettingDiagnostics {
    /// Calibration pairs of the fixed split.
    pub calibration_pairs: usize,
    /// Test pairs of the fixed split.
    pub test_pairs: usize,
    /// Coverage on the fixed split's test floors (as in the per-method results).
    pub fixed_coverage: f64,
    /// Coverage over random re-splits of the pooled calibration and test floors into halves
    /// of the real split's floor counts; absent when re-splits are disabled.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub floor_resplits: Option<FloorResplits>,
    /// Coverage over random re-splits of the pooled pairs (calibration pairs as many as in the
    /// real split), ignoring floors; absent when re-splits are disabled.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pair_resplits: Option<PairResplits>,
    /// Coverage on the fixed split's test pairs by the intended room's type code.
    pub by_room_type: BTreeMap<String, GroupStat>,
    /// Coverage on the fixed split's test pairs by set size (sizes 0, 1, 2, 3, 4-5, 6-10, 11+).
    pub by_set_size: Vec<SizeStat>,
}

/// Coverage over re-splits of the floors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FloorResplits {
    /// Re-splits evaluated.
    pub repeats: usize,
    /// Floors calibrated on in each re-split (the real split's calibration floors).
    pub calibration_floors: usize,
    /// Floors tested on in each re-split (the real split's test floors).
    pub test_floors: usize,
    /// Mean coverage.
    pub mean: f64,
    /// Sample standard deviation of the coverage (divisor repeats - 1; 0 for one re-split).
    pub sd: f64,
    /// Smallest coverage.
    pub min: f64,
    /// Largest coverage.
    pub max: f64,
}

/// Coverage over re-splits of the pairs (`conformal::coverage_over_splits`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairResplits {
    /// Re-splits evaluated.
    pub repeats: usize,
    /// Calibration pairs in each re-split.
    pub n_calib: usize,
    /// Test pairs in each re-split.
    pub n_test: usize,
    /// Mean coverage.
    pub mean: f64,
    /// Sample variance of the coverage.
    pub variance: f64,
    /// Its square root.
    pub sd: f64,
    /// Smallest coverage.
    pub min: f64,
    /// Largest coverage.
    pub max: f64,
    /// The variance theory predicts for exchangeable pairs (Beta of the calibration draw plus
    /// the binomial noise of the test pairs).
    pub expected_variance: f64,
    /// Its square root.
    pub expected_sd: f64,
}

/// Coverage of one group of test pairs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroupStat {
    /// Test pairs in the group.
    pub n: usize,
    /// Share whose set holds the intended room.
    pub coverage: f64,
    /// Mean set size.
    pub avg_set_size: f64,
}

/// Coverage of the test sets whose size lies in one range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SizeStat {
    /// Smallest size of the range.
    pub min_size: usize,
    /// Largest size of the range (`null`: no upper end).
    pub max_size: Option<usize>,
    /// Test sets of these sizes.
    pub n: usize,
    /// Their coverage (`null` when there are none).
    pub coverage: Option<f64>,
}

/// The calibration scores of every method and setting (`calibration.json`), enough to form
/// sets at any alpha later (`swpc episode`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CalibrationFile {
    /// The configuration fingerprint.
    pub config_fingerprint: String,
    /// Per setting, per method name, the non-conformity scores, ascending.
    pub scores: BTreeMap<Setting, BTreeMap<String, Vec<f64>>>,
}

impl CalibrationFile {
    /// The calibration of `method` in `setting`.
    pub fn calibration(
        &self,
        setting: Setting,
        method: Method,
    ) -> Result<Calibration, ExperimentError> {
        let scores = self
            .scores
            .get(&setting)
            .and_then(|m| m.get(method.name()))
            .ok_or_else(|| {
                ExperimentError::Config(format!(
                    "the calibration file has no {} scores for the {} setting",
                    method.name(),
                    setting.name()
                ))
            })?;
        Ok(Calibration::from_scores(method, scores.clone())?)
    }
}

/// One setting's labelled rows.
#[derive(Debug, Default)]
struct SettingRows {
    probs: Vec<Vec<f64>>,
    labels: Vec<usize>,
    prompt: Vec<Option<LlmAnswer>>,
    binary: Vec<Option<LlmAnswer>>,
}

fn rows_of(records: &[&FloorRecord], setting: Setting) -> SettingRows {
    let mut out = SettingRows::default();
    for rec in records {
        for row in rec.rows.iter().filter(|r| r.setting == setting) {
            out.probs.push(row.probs_f64());
            out.labels.push(row.room);
            out.prompt.push(row.prompt_set.clone());
            out.binary.push(row.binary_set.clone());
        }
    }
    out
}

fn seed_for(seed: u64, what: &str, method: &str, setting: Setting) -> u64 {
    stable_hash(&[
        &seed.to_le_bytes(),
        what.as_bytes(),
        method.as_bytes(),
        setting.name().as_bytes(),
    ])
}

fn rng_for(seed: u64, what: &str, method: &str, setting: Setting) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed_for(seed, what, method, setting))
}

/// Sorted, deduplicated, error-free records of one part.
fn usable(records: &[FloorRecord], part: SplitPart) -> Vec<&FloorRecord> {
    let mut v: Vec<&FloorRecord> = records
        .iter()
        .filter(|r| r.part == part && r.error.is_none())
        .collect();
    v.sort_by(|a, b| a.floor.cmp(&b.floor));
    v.dedup_by(|a, b| a.floor == b.floor);
    v
}

/// Fits every configured method on the calibration floors of every setting.
pub fn calibrate(
    config: &ExperimentConfig,
    records: &[FloorRecord],
) -> Result<CalibrationFile, ExperimentError> {
    let cal = usable(records, SplitPart::Calibration);
    let mut scores = BTreeMap::new();
    let mut methods = config.conformal.parsed_methods()?;
    let episode_method = config.conformal.method(&config.episodes.method)?;
    if !methods.contains(&episode_method) {
        methods.push(episode_method);
    }
    for &setting in &config.settings {
        let rows = rows_of(&cal, setting);
        if rows.probs.is_empty() {
            return Err(ExperimentError::NoData(format!(
                "no calibration instructions in the {} setting (every calibration floor failed?)",
                setting.name()
            )));
        }
        let mut per_method = BTreeMap::new();
        for method in &methods {
            let mut rng = rng_for(config.seed, "calibrate", method.name(), setting);
            let c = Calibration::fit(*method, &rows.probs, &rows.labels, &mut rng)?;
            per_method.insert(method.name().to_string(), c.scores().to_vec());
        }
        scores.insert(setting, per_method);
    }
    Ok(CalibrationFile {
        config_fingerprint: config.fingerprint(),
        scores,
    })
}

fn llm_decision(answer: &Option<LlmAnswer>, k: usize) -> Option<Decision> {
    match answer.as_ref()? {
        LlmAnswer::Set(rooms) => Some(
            PredictionSet::new(rooms.clone(), k)
                .map(|s| s.decision())
                .unwrap_or(Decision::AskOpen),
        ),
        // A failed call names no room: it is counted as an open question (help, no success).
        LlmAnswer::Failed(_) => Some(Decision::AskOpen),
    }
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// The curves and per-method results of the test floors.
pub fn evaluate(
    config: &ExperimentConfig,
    calibration: &CalibrationFile,
    records: &[FloorRecord],
    episodes: &[EpisodeOutcome],
    model: &str,
) -> Result<(Results, Vec<CurveRow>), ExperimentError> {
    let test = usable(records, SplitPart::Test);
    let cal = usable(records, SplitPart::Calibration);
    let alphas = alpha_grid(config.conformal.alpha_step)?;
    let alpha = config.episodes.alpha;
    let methods = config.conformal.parsed_methods()?;
    let mut curves: Vec<CurveRow> = Vec::new();
    let mut settings: BTreeMap<String, BTreeMap<String, MethodResult>> = BTreeMap::new();
    let mut data = DataSummary {
        calibration_floors: cal.len(),
        test_floors: test.len(),
        calibration_rooms: cal.iter().map(|r| r.regions.len()).sum(),
        test_rooms: test.iter().map(|r| r.regions.len()).sum(),
        calibration_pairs: BTreeMap::new(),
        test_instructions: BTreeMap::new(),
        failed_floors: records
            .iter()
            .filter_map(|r| r.error.as_ref().map(|e| (r.floor.to_string(), e.clone())))
            .collect(),
    };
    for &setting in &config.settings {
        let name = setting.name();
        let rows = rows_of(&test, setting);
        if rows.probs.is_empty() {
            return Err(ExperimentError::NoData(format!(
                "no test instructions in the {name} setting (every test floor failed?)"
            )));
        }
        let n = rows.probs.len();
        data.test_instructions.insert(name.into(), n);
        let ks: Vec<usize> = rows.probs.iter().map(Vec::len).collect();
        let mut per_method = BTreeMap::new();
        for method in &methods {
            let c = calibration.calibration(setting, *method)?;
            data.calibration_pairs.insert(name.into(), c.n());
            let mut rng = rng_for(config.seed, "sweep", method.name(), setting);
            let points = sweep(&c, &rows.probs, &rows.labels, &alphas, &mut rng)?;
            for p in &points {
                curves.push(CurveRow::new(
                    method.name(),
                    name,
                    Some(p.alpha),
                    &p.metrics,
                ));
            }
            let mut rng = rng_for(config.seed, "sweep", method.name(), setting);
            let at = sweep(&c, &rows.probs, &rows.labels, &[alpha], &mut rng)?;
            let p = &at[0];
            let row = CurveRow::new(method.name(), name, Some(alpha), &p.metrics);
            per_method.insert(
                method.name().to_string(),
                MethodResult::ok(&row, n, finite(p.quantile.qhat)),
            );
        }
        // The metrics of a set baseline's sets on the rows.
        let set_metrics = |set_of: &dyn Fn(&[f64]) -> Result<PredictionSet, ConformalError>| {
            let sets = rows
                .probs
                .iter()
                .map(|p| set_of(p))
                .collect::<Result<Vec<_>, _>>()?;
            SetMetrics::from_sets(&sets, &rows.labels)
        };
        // Simple Set over the same grid.
        for &a in &alphas {
            let m = set_metrics(&|p| simple_set(p, a))?;
            curves.push(CurveRow::new(SIMPLE_SET, name, Some(a), &m));
        }
        let m = set_metrics(&|p| simple_set(p, alpha))?;
        let row = CurveRow::new(SIMPLE_SET, name, Some(alpha), &m);
        per_method.insert(SIMPLE_SET.into(), MethodResult::ok(&row, n, None));
        // No Help and top-k: one operating point each.
        let decisions = rows
            .probs
            .iter()
            .map(|p| no_help(p))
            .collect::<Result<Vec<_>, _>>()?;
        let m = SetMetrics::from_decisions(&decisions, &rows.labels, &ks)?;
        let row = CurveRow::new(NO_HELP, name, None, &m);
        per_method.insert(NO_HELP.into(), MethodResult::ok(&row, n, None));
        curves.push(row);
        let m = set_metrics(&|p| top_k(p, config.baselines.top_k))?;
        let row = CurveRow::new(TOP_K, name, None, &m);
        per_method.insert(TOP_K.into(), MethodResult::ok(&row, n, None));
        curves.push(row);
        // The LLM baselines, when their answers were collected.
        for (method, answers) in [(PROMPT_SET, &rows.prompt), (BINARY_SET, &rows.binary)] {
            let decisions: Option<Vec<Decision>> = answers
                .iter()
                .zip(&ks)
                .map(|(a, &k)| llm_decision(a, k))
                .collect();
            match decisions {
                Some(d) => {
                    let m = SetMetrics::from_decisions(&d, &rows.labels, &ks)?;
                    let row = CurveRow::new(method, name, None, &m);
                    per_method.insert(method.into(), MethodResult::ok(&row, n, None));
                    curves.push(row);
                }
                None => {
                    per_method.insert(
                        method.into(),
                        MethodResult::not_run(
                            "no LLM server configured (baselines.llm_base_url is empty)",
                        ),
                    );
                }
            }
        }
        settings.insert(name.into(), per_method);
    }
    let averaged = average_curves(&curves, config.settings.len());
    curves.extend(averaged);
    settings.insert(AVERAGE.into(), average_results(&settings));
    let comparisons = comparisons(&curves, &methods, alpha);
    let diagnostics = diagnostics(config, calibration, &cal, &test, alpha)?;
    let results = Results {
        config_fingerprint: config.fingerprint(),
        seed: config.seed,
        alpha,
        model: model.to_string(),
        data,
        settings,
        comparisons,
        episodes: summarize_episodes(episodes),
        diagnostics,
    };
    Ok((results, curves))
}

/// One floor's rows of one setting: probabilities, intended rooms and their type codes.
#[derive(Debug, Default)]
struct FloorRows {
    probs: Vec<Vec<f64>>,
    labels: Vec<usize>,
    types: Vec<String>,
}

fn floor_rows(rec: &FloorRecord, setting: Setting) -> FloorRows {
    let mut out = FloorRows::default();
    for row in rec.rows.iter().filter(|r| r.setting == setting) {
        out.probs.push(row.probs_f64());
        out.labels.push(row.room);
        out.types.push(
            rec.labels
                .get(row.room)
                .cloned()
                .unwrap_or_else(|| "unknown".into()),
        );
    }
    out
}

/// The rows of many floors, in order, as one list.
fn flatten(floors: &[FloorRows]) -> (Vec<&[f64]>, Vec<usize>) {
    let probs = floors
        .iter()
        .flat_map(|f| f.probs.iter().map(Vec::as_slice))
        .collect();
    let labels = floors
        .iter()
        .flat_map(|f| f.labels.iter().copied())
        .collect();
    (probs, labels)
}

/// Mean, sample standard deviation, min and max of a non-empty list.
fn spread(xs: &[f64]) -> (f64, f64, f64, f64) {
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let sd = if xs.len() > 1 {
        (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        0.0
    };
    let min = xs.iter().copied().fold(f64::INFINITY, f64::min);
    let max = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (mean, sd, min, max)
}

/// Coverage over `repeats` random re-splits of `floors` into `n_cal` calibration floors and
/// the rest as test floors. Every shuffle, fit and randomised draw comes from `rng`, in order.
/// A re-split whose calibration or test half has no pair is skipped; `None` when none is left.
fn floor_resplits(
    method: Method,
    alpha: f64,
    floors: &[FloorRows],
    n_cal: usize,
    repeats: usize,
    rng: &mut ChaCha8Rng,
) -> Result<Option<FloorResplits>, ConformalError> {
    if repeats == 0 || n_cal == 0 || n_cal >= floors.len() {
        return Ok(None);
    }
    let mut idx: Vec<usize> = (0..floors.len()).collect();
    let mut per_split = Vec::with_capacity(repeats);
    for _ in 0..repeats {
        idx.shuffle(rng);
        let (cal, test) = idx.split_at(n_cal);
        let cal_probs: Vec<&[f64]> = cal
            .iter()
            .flat_map(|&f| floors[f].probs.iter().map(Vec::as_slice))
            .collect();
        let cal_labels: Vec<usize> = cal
            .iter()
            .flat_map(|&f| floors[f].labels.iter().copied())
            .collect();
        let n_test: usize = test.iter().map(|&f| floors[f].labels.len()).sum();
        if cal_probs.is_empty() || n_test == 0 {
            continue;
        }
        let predictor = Calibration::fit(method, &cal_probs, &cal_labels, rng)?.predictor(alpha)?;
        let mut covered = 0usize;
        for &f in test {
            for (p, &label) in floors[f].probs.iter().zip(&floors[f].labels) {
                covered += usize::from(predictor.predict(p, rng)?.contains(label));
            }
        }
        per_split.push(covered as f64 / n_test as f64);
    }
    if per_split.is_empty() {
        return Ok(None);
    }
    let (mean, sd, min, max) = spread(&per_split);
    Ok(Some(FloorResplits {
        repeats: per_split.len(),
        calibration_floors: n_cal,
        test_floors: floors.len() - n_cal,
        mean,
        sd,
        min,
        max,
    }))
}

/// The coverage diagnostics of the episodes' method at `alpha`, per setting: the fixed split
/// (the sets of the per-method results, drawn from the same seeded RNG), re-splits of the
/// floors and of the pairs, and coverage by room type and by set size. A pure function of the
/// sorted records, the calibration and the seed.
fn diagnostics(
    config: &ExperimentConfig,
    calibration: &CalibrationFile,
    cal: &[&FloorRecord],
    test: &[&FloorRecord],
    alpha: f64,
) -> Result<Diagnostics, ExperimentError> {
    let method = config.conformal.method(&config.episodes.method)?;
    let name = method.name();
    let repeats = config.conformal.resplits;
    let mut settings = BTreeMap::new();
    for &setting in &config.settings {
        // Calibration floors, then test floors, each in key order.
        let n_cal_floors = cal.len();
        let pooled: Vec<FloorRows> = cal
            .iter()
            .chain(test)
            .map(|r| floor_rows(r, setting))
            .collect();
        let (cal_floors, test_floors) = pooled.split_at(n_cal_floors);
        let (cal_probs, _) = flatten(cal_floors);
        let (test_probs, test_labels) = flatten(test_floors);
        let test_types: Vec<&str> = test_floors
            .iter()
            .flat_map(|f| f.types.iter().map(String::as_str))
            .collect();
        // The fixed split: the same sets as the per-method results (one draw per test row, in
        // order, from the sweep's RNG).
        let predictor = calibration.calibration(setting, method)?.predictor(alpha)?;
        let mut rng = rng_for(config.seed, "sweep", name, setting);
        let sets = predictor.predict_all(&test_probs, &mut rng)?;
        let fixed = SetMetrics::from_sets(&sets, &test_labels)?;
        let by_room_type = coverage_by_group(&sets, &test_labels, &test_types)?
            .into_iter()
            .map(|(t, g)| {
                (
                    t.to_string(),
                    GroupStat {
                        n: g.n,
                        coverage: g.coverage,
                        avg_set_size: g.avg_set_size,
                    },
                )
            })
            .collect();
        let by_set_size =
            coverage_by_set_size(&sets, &test_labels, &SizeBucket::default_buckets())?
                .into_iter()
                .map(|s| SizeStat {
                    min_size: s.bucket.min,
                    max_size: s.bucket.max,
                    n: s.n,
                    coverage: s.coverage,
                })
                .collect();
        // Re-splits of the floors.
        let mut rng = rng_for(config.seed, "floor-resplits", name, setting);
        let floor_resplits =
            floor_resplits(method, alpha, &pooled, n_cal_floors, repeats, &mut rng)?;
        // Re-splits of the pairs, as many calibration pairs as the fixed split has.
        let pair_resplits = if repeats == 0 || cal_probs.is_empty() || test_probs.is_empty() {
            None
        } else {
            let (probs, labels) = flatten(&pooled);
            let split = coverage_over_splits(
                method,
                &probs,
                &labels,
                SplitConfig {
                    n_calib: cal_probs.len(),
                    repeats,
                    alpha,
                    seed: seed_for(config.seed, "pair-resplits", name, setting),
                },
            )?;
            Some(PairResplits {
                repeats: split.repeats,
                n_calib: split.n_calib,
                n_test: split.n_test,
                mean: split.mean,
                variance: split.variance,
                sd: split.variance.sqrt(),
                min: split.min,
                max: split.max,
                expected_variance: split.expected_variance,
                expected_sd: split.expected_variance.sqrt(),
            })
        };
        settings.insert(
            setting.name().to_string(),
            SettingDiagnostics {
                calibration_pairs: cal_probs.len(),
                test_pairs: test_probs.len(),
                fixed_coverage: fixed.coverage(),
                floor_resplits,
                pair_resplits,
                by_room_type,
                by_set_size,
            },
        );
    }
    Ok(Diagnostics {
        method: name.to_string(),
        alpha,
        resplits: repeats,
        settings,
    })
}

/// The mean over settings of every (method, alpha) that every setting has, in the order the
/// rows first appear.
fn average_curves(curves: &[CurveRow], settings: usize) -> Vec<CurveRow> {
    // A curve point's key: the method and the bits of its alpha.
    type Key = (String, Option<u64>);
    let mut groups: Vec<(Key, Vec<&CurveRow>)> = Vec::new();
    let mut index: BTreeMap<Key, usize> = BTreeMap::new();
    for row in curves {
        let key = (row.method.clone(), row.alpha.map(f64::to_bits));
        match index.get(&key) {
            Some(&i) => groups[i].1.push(row),
            None => {
                index.insert(key.clone(), groups.len());
                groups.push((key, vec![row]));
            }
        }
    }
    groups
        .into_iter()
        .filter(|(_, rows)| rows.len() == settings)
        .map(|((method, _), rows)| {
            let n = rows.len() as f64;
            let mean = |f: fn(&CurveRow) -> f64| rows.iter().map(|r| f(r)).sum::<f64>() / n;
            CurveRow {
                method,
                setting: AVERAGE.into(),
                alpha: rows[0].alpha,
                success: mean(|r| r.success),
                help_rate: mean(|r| r.help_rate),
                avg_set_size: mean(|r| r.avg_set_size),
                normalized_set_size: mean(|r| r.normalized_set_size),
                coverage: mean(|r| r.coverage),
            }
        })
        .collect()
}

fn average_results(
    settings: &BTreeMap<String, BTreeMap<String, MethodResult>>,
) -> BTreeMap<String, MethodResult> {
    let mut out = BTreeMap::new();
    let Some(first) = settings.values().next() else {
        return out;
    };
    for (method, r0) in first {
        let all: Vec<&MethodResult> = settings.values().filter_map(|s| s.get(method)).collect();
        if all.iter().any(|r| r.status != "ok") || all.len() != settings.len() {
            out.insert(method.clone(), r0.clone());
            continue;
        }
        let k = all.len() as f64;
        let mean = |f: fn(&MethodResult) -> f64| all.iter().map(|r| f(r)).sum::<f64>() / k;
        out.insert(
            method.clone(),
            MethodResult {
                status: "ok".into(),
                reason: None,
                alpha: r0.alpha,
                qhat: None,
                n: all.iter().map(|r| r.n).sum(),
                success: mean(|r| r.success),
                help_rate: mean(|r| r.help_rate),
                avg_set_size: mean(|r| r.avg_set_size),
                normalized_set_size: mean(|r| r.normalized_set_size),
                coverage: mean(|r| r.coverage),
            },
        );
    }
    out
}

/// The best success among a method's average-curve points that satisfy `ok` (0 when none do).
pub fn best_success(curves: &[CurveRow], method: &str, ok: impl Fn(&CurveRow) -> bool) -> f64 {
    curves
        .iter()
        .filter(|r| r.setting == AVERAGE && r.method == method && ok(r))
        .map(|r| r.success)
        .fold(0.0, f64::max)
}

fn comparisons(curves: &[CurveRow], methods: &[Method], alpha: f64) -> Comparisons {
    let avg = |method: &str| {
        curves.iter().find(|r| {
            r.setting == AVERAGE && r.method == method && r.alpha.is_none_or(|a| a == alpha)
        })
    };
    let no_help_success = avg(NO_HELP).map_or(f64::NAN, |r| r.success);
    let simple_help = curves
        .iter()
        .find(|r| r.setting == AVERAGE && r.method == SIMPLE_SET && r.alpha == Some(alpha))
        .map(|r| (r.help_rate, r.success));
    let mut c = Comparisons {
        no_help_success,
        success_at_normalized_size_0_13: BTreeMap::new(),
        success_at_help_rate_0_15: BTreeMap::new(),
        success_at_simple_set_help_rate: BTreeMap::new(),
    };
    for m in methods {
        let name = m.name();
        c.success_at_normalized_size_0_13.insert(
            name.into(),
            best_success(curves, name, |r| r.normalized_set_size <= 0.13),
        );
        c.success_at_help_rate_0_15.insert(
            name.into(),
            best_success(curves, name, |r| r.help_rate <= 0.15),
        );
        if let Some((h, _)) = simple_help {
            c.success_at_simple_set_help_rate.insert(
                name.into(),
                best_success(curves, name, |r| r.help_rate <= h),
            );
        }
    }
    if let Some((_, s)) = simple_help {
        c.success_at_simple_set_help_rate
            .insert(SIMPLE_SET.into(), s);
    }
    c
}

fn summary_of(eps: &[&EpisodeOutcome]) -> EpisodeSummary {
    let n = eps.len();
    let nf = n.max(1) as f64;
    let share = |f: fn(&EpisodeOutcome) -> bool| eps.iter().filter(|e| f(e)).count() as f64 / nf;
    let mean = |f: fn(&EpisodeOutcome) -> f64| eps.iter().map(|e| f(e)).sum::<f64>() / nf;
    let mut failure_reasons = BTreeMap::new();
    for e in eps {
        *failure_reasons
            .entry(e.failure_reason.name().to_string())
            .or_insert(0) += 1;
    }
    EpisodeSummary {
        n,
        recognition_success: share(|e| e.recognition_success),
        navigation_success: share(|e| e.navigation_success),
        task_success: share(|e| e.task_success),
        help_rate: share(|e| e.asked_help),
        mean_questions: mean(|e| e.questions as f64),
        mean_set_size: mean(|e| e.set_size as f64),
        spl: mean(|e| e.spl),
        mean_path_length_m: mean(|e| e.path_length_m),
        mean_collisions: mean(|e| e.collisions as f64),
        mean_sim_time_s: mean(|e| e.sim_time_s),
        failure_reasons,
    }
}

/// Episode summaries per setting and over all of them (`average`), from episodes sorted by key.
pub fn summarize_episodes(episodes: &[EpisodeOutcome]) -> BTreeMap<String, EpisodeSummary> {
    let mut sorted: Vec<&EpisodeOutcome> = episodes.iter().collect();
    sorted.sort_by_key(|e| e.key());
    sorted.dedup_by_key(|e| e.key());
    let mut out = BTreeMap::new();
    if sorted.is_empty() {
        return out;
    }
    for setting in Setting::ALL {
        let eps: Vec<&EpisodeOutcome> = sorted
            .iter()
            .copied()
            .filter(|e| e.setting == setting)
            .collect();
        if !eps.is_empty() {
            out.insert(setting.name().to_string(), summary_of(&eps));
        }
    }
    out.insert(AVERAGE.into(), summary_of(&sorted));
    out
}

/// Whether an episode's failure is one of navigation (the drive, not the decision).
pub fn is_navigation_failure(reason: FailureReason) -> bool {
    matches!(
        reason,
        FailureReason::NoPath | FailureReason::CollisionStop | FailureReason::Timeout
    )
}

fn pct(x: f64) -> String {
    if x.is_finite() {
        format!("{:5.1}%", 100.0 * x)
    } else {
        "    -".into()
    }
}

fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x:6.2}")
    } else {
        "     -".into()
    }
}

/// The summary's lines on the diagnostics: the fixed split's coverage against its mean over
/// re-splits of the floors and of the pairs, per setting (nothing when there are none).
fn diagnostics_lines(d: &Diagnostics) -> String {
    let mut s = String::new();
    if d.settings.is_empty() {
        return s;
    }
    let floors = d
        .settings
        .values()
        .find_map(|x| x.floor_resplits.as_ref())
        .map(|f| f.calibration_floors + f.test_floors);
    match floors {
        Some(n) => s.push_str(&format!(
            "\nCoverage of {} at alpha {}: the fixed split is one draw; {} random re-splits of the \
             {n} floors (and of their pairs):\n",
            d.method, d.alpha, d.resplits
        )),
        None => s.push_str(&format!(
            "\nCoverage of {} at alpha {} on the fixed split (re-splits disabled):\n",
            d.method, d.alpha
        )),
    }
    let join = |f: &dyn Fn(&SettingDiagnostics) -> Option<String>| -> Option<String> {
        let parts: Vec<String> = d
            .settings
            .iter()
            .filter_map(|(name, x)| f(x).map(|v| format!("{name} {v}")))
            .collect();
        (!parts.is_empty()).then(|| parts.join(", "))
    };
    if let Some(line) = join(&|x| Some(pct(x.fixed_coverage).trim().to_string())) {
        s.push_str(&format!("  fixed split:     {line}\n"));
    }
    if let Some(line) = join(&|x| {
        x.floor_resplits.as_ref().map(|f| {
            format!(
                "{} (sd {}, {} to {})",
                pct(f.mean).trim(),
                pct(f.sd).trim(),
                pct(f.min).trim(),
                pct(f.max).trim()
            )
        })
    }) {
        s.push_str(&format!("  floor re-splits: {line}\n"));
    }
    if let Some(line) = join(&|x| {
        x.pair_resplits.as_ref().map(|p| {
            format!(
                "{} (sd {}, theory {})",
                pct(p.mean).trim(),
                pct(p.sd).trim(),
                pct(p.expected_sd).trim()
            )
        })
    }) {
        s.push_str(&format!("  pair re-splits:  {line}\n"));
    }
    s
}

/// The table `swpc experiment` prints: every method at the chosen alpha (average over the
/// settings), the paper's operating points, the episodes' method's coverage on the fixed split
/// against re-splits, and the embodied episodes.
pub fn summary_table(r: &Results) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "SwPC experiment: {} test floors ({} rooms), {} calibration floors ({} rooms), model {}\n",
        r.data.test_floors,
        r.data.test_rooms,
        r.data.calibration_floors,
        r.data.calibration_rooms,
        r.model
    ));
    s.push_str(&format!(
        "\nAverage over settings, alpha = {} for methods that have one:\n",
        r.alpha
    ));
    s.push_str("method        success  help    set size  norm size  coverage\n");
    if let Some(avg) = r.settings.get(AVERAGE) {
        for (name, m) in avg {
            if m.status != "ok" {
                s.push_str(&format!(
                    "{name:<12}  not run: {}\n",
                    m.reason.as_deref().unwrap_or("")
                ));
                continue;
            }
            s.push_str(&format!(
                "{name:<12}  {}  {}  {}    {}     {}\n",
                pct(m.success),
                pct(m.help_rate),
                num(m.avg_set_size),
                num(m.normalized_set_size),
                pct(m.coverage)
            ));
        }
    }
    s.push_str("\nPer setting (success / help):\n");
    for (setting, methods) in r.settings.iter().filter(|(k, _)| k.as_str() != AVERAGE) {
        let parts: Vec<String> = methods
            .iter()
            .filter(|(_, m)| m.status == "ok")
            .map(|(name, m)| {
                format!(
                    "{name} {} / {}",
                    pct(m.success).trim(),
                    pct(m.help_rate).trim()
                )
            })
            .collect();
        s.push_str(&format!("  {setting:<10} {}\n", parts.join(", ")));
    }
    let c = &r.comparisons;
    s.push_str("\nThe paper's operating points (paper: No Help ~12%; CP 53% at normalized size 0.13, 31% at 15% help):\n");
    s.push_str(&format!(
        "  No Help success: {}\n",
        pct(c.no_help_success).trim()
    ));
    for (m, v) in &c.success_at_normalized_size_0_13 {
        let h = c
            .success_at_help_rate_0_15
            .get(m)
            .copied()
            .unwrap_or(f64::NAN);
        s.push_str(&format!(
            "  {m:<10} success at normalized size <= 0.13: {}; at help rate <= 15%: {}\n",
            pct(*v).trim(),
            pct(h).trim()
        ));
    }
    s.push_str(&diagnostics_lines(&r.diagnostics));
    if let Some(ep) = r.episodes.get(AVERAGE) {
        s.push_str(&format!(
            "\nEmbodied episodes ({}): recognition {}, navigation {}, task {}, help {}, \
             questions {:.2}, SPL {:.3}, path {:.1} m, collisions {:.2}, sim time {:.1} s\n",
            ep.n,
            pct(ep.recognition_success).trim(),
            pct(ep.navigation_success).trim(),
            pct(ep.task_success).trim(),
            pct(ep.help_rate).trim(),
            ep.mean_questions,
            ep.spl,
            ep.mean_path_length_m,
            ep.mean_collisions,
            ep.mean_sim_time_s
        ));
        let reasons: Vec<String> = ep
            .failure_reasons
            .iter()
            .map(|(k, v)| format!("{k} {v}"))
            .collect();
        s.push_str(&format!("  outcomes: {}\n", reasons.join(", ")));
    }
    if !r.data.failed_floors.is_empty() {
        s.push_str(&format!(
            "\n{} floor(s) failed:\n",
            r.data.failed_floors.len()
        ));
        for (f, e) in &r.data.failed_floors {
            s.push_str(&format!("  {f}: {e}\n"));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `count` floors of 4 rooms, one row per room, the intended room the most likely.
    fn floors(count: usize) -> Vec<FloorRows> {
        (0..count)
            .map(|f| {
                let mut out = FloorRows::default();
                for room in 0..4 {
                    let top = 0.4 + 0.05 * ((f + room) % 7) as f64;
                    let rest = (1.0 - top) / 3.0;
                    let p: Vec<f64> = (0..4).map(|j| if j == room { top } else { rest }).collect();
                    out.probs.push(p);
                    out.labels.push(room);
                    out.types.push("b".into());
                }
                out
            })
            .collect()
    }

    #[test]
    fn floor_resplits_are_seeded_and_can_be_disabled() {
        let fl = floors(10);
        let run = |seed: u64, repeats: usize| {
            let mut rng = rng_for(seed, "floor-resplits", "lac", Setting::Brief);
            floor_resplits(Method::Lac, 0.1, &fl, 5, repeats, &mut rng).unwrap()
        };
        let a = run(0, 30).unwrap();
        assert_eq!(Some(&a), run(0, 30).as_ref());
        assert_eq!((a.repeats, a.calibration_floors, a.test_floors), (30, 5, 5));
        assert!(a.min <= a.mean && a.mean <= a.max && a.sd >= 0.0, "{a:?}");
        assert!(run(0, 0).is_none());
        let mut rng = rng_for(0, "floor-resplits", "lac", Setting::Brief);
        assert!(
            floor_resplits(Method::Lac, 0.1, &fl, 10, 5, &mut rng)
                .unwrap()
                .is_none()
        );
        assert_eq!(spread(&[1.0, 3.0]), (2.0, 2f64.sqrt(), 1.0, 3.0));
    }
}
