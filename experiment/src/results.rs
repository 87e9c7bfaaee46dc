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
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use agent::baselines::{no_help, simple_set, top_k};
use agent::conformal::{
    Calibration, ConformalError, Decision, Method, PredictionSet, SetMetrics, alpha_grid, sweep,
};
use agent::describe::Setting;
use agent::episode::EpisodeOutcome;
use agent::split::SplitPart;
use agent::user::stable_hash;

use crate::ExperimentError;
use crate::config::ExperimentConfig;
use crate::journal::{FloorRecord, LlmAnswer};

use crate::diagnostics::diagnostics;
pub use crate::diagnostics::{
    Diagnostics, FloorResplits, FloorSizeCoverage, FloorSizeGroup, GroupStat, MethodCoverage,
    PairResplits, SettingDiagnostics, SizeStat,
};
pub use crate::summary::{is_navigation_failure, summarize_episodes, summary_table};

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
    /// Share of empty sets (counted in the help rate: the agent asks an open question).
    pub empty_rate: f64,
    /// Share of instructions on which the agent acts alone on a wrong room.
    pub unassisted_error: f64,
}

impl CurveRow {
    pub(crate) fn new(method: &str, setting: &str, alpha: Option<f64>, m: &SetMetrics) -> CurveRow {
        CurveRow {
            method: method.into(),
            setting: setting.into(),
            alpha,
            success: m.success_rate,
            help_rate: m.help_rate,
            avg_set_size: m.avg_set_size,
            normalized_set_size: m.avg_normalized_set_size,
            coverage: m.coverage(),
            empty_rate: m.empty_rate,
            unassisted_error: m.unassisted_error_rate,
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
    /// Share of empty sets (counted in the help rate).
    pub empty_rate: f64,
    /// Share of instructions on which the agent acts alone on a wrong room (the loss
    /// `ask-when-unsure` keeps under alpha).
    pub unassisted_error: f64,
    /// The LLM baselines: calls that failed, each counted as help without success (an open
    /// question names no room).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failed_calls: Option<usize>,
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
            empty_rate: row.empty_rate,
            unassisted_error: row.unassisted_error,
            failed_calls: None,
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
            empty_rate: f64::NAN,
            unassisted_error: f64::NAN,
            failed_calls: None,
        }
    }
}

/// The operating points the paper quotes, read off our curves (average over the settings).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Comparisons {
    /// No Help's success.
    pub no_help_success: f64,
    /// Per conformal method, Simple Set and No Help: the best success with normalized set size
    /// at most 0.13 (the paper's Prompt Set size, where it reports CP at 53%).
    pub success_at_normalized_size_0_13: BTreeMap<String, f64>,
    /// Per conformal method, Simple Set and No Help: the best success with help rate at most
    /// 0.15 (the paper's Prompt Set help rate, where it reports CP at 31%). No method whose
    /// question ends in the right room can exceed No Help's success + 0.15.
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
    /// Share whose chair reached the intended room without a collision.
    pub collision_free_task_success: f64,
    /// Share of episodes whose first set held the intended room.
    pub first_set_coverage: f64,
    /// Recognition among the episodes whose first set held the intended room (`null`: none).
    pub recognition_when_covered: Option<f64>,
    /// Recognition among the episodes whose first set missed it (`null`: none).
    pub recognition_when_missed: Option<f64>,
    /// Mean options read out per question, an open question reading none (`null`: no
    /// question).
    pub mean_options_per_question: Option<f64>,
    /// Share of episodes with a set formed after the first (a re-score once the person added
    /// detail): those sets are uncalibrated, and no guarantee is claimed for them.
    pub rescored_share: f64,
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
    /// The embodied sweep (absent when it did not run).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub embodied: Option<crate::embodied::EmbodiedResults>,
}

/// The calibration scores of every method (`calibration.json`), enough to form sets at any
/// alpha later (`swpc episode`).
///
/// The agent does not hear the description setting (detailed, brief, ambiguous: a label of the
/// benchmark), so its calibration pools the calibration pairs of every setting. The
/// calibrations of the settings one by one are kept as a diagnostic only.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CalibrationFile {
    /// The configuration fingerprint.
    pub config_fingerprint: String,
    /// Per method name, the non-conformity scores of the calibration pairs of every setting,
    /// ascending: the calibration the agent uses. A method that offers a set when it asks
    /// (`ask-when-unsure`) also has the LAC scores of those sets under `<name>.offer`.
    pub pooled: BTreeMap<String, Vec<f64>>,
    /// Diagnostic only: per setting, per method name, the scores of that setting's pairs
    /// (absent from the calibration shipped beside a model).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub per_setting: BTreeMap<Setting, BTreeMap<String, Vec<f64>>>,
}

/// The key of the LAC scores of the sets a method offers when it asks, beside its own scores
/// ([`Method::offers_a_set`]).
fn offer_key(method: Method) -> String {
    format!("{}.offer", method.name())
}

/// Puts the scores of `c` (and of its offered sets) into `map` under its method's name.
fn insert_scores(map: &mut BTreeMap<String, Vec<f64>>, c: &Calibration) {
    map.insert(c.method().name().to_string(), c.scores().to_vec());
    if let Some(offer) = c.offer_scores() {
        map.insert(offer_key(c.method()), offer.to_vec());
    }
}

/// The calibration of `method` from the scores of `map`; `what` names them in the error.
fn calibration_of(
    map: Option<&BTreeMap<String, Vec<f64>>>,
    method: Method,
    what: &str,
) -> Result<Calibration, ExperimentError> {
    let get = |key: &str| {
        map.and_then(|m| m.get(key)).cloned().ok_or_else(|| {
            ExperimentError::Config(format!("the calibration file has no {key} scores{what}"))
        })
    };
    let scores = get(method.name())?;
    Ok(if method.offers_a_set() {
        Calibration::with_offer(method, scores, get(&offer_key(method))?)?
    } else {
        Calibration::from_scores(method, scores)?
    })
}

impl CalibrationFile {
    /// The calibration of `method` the agent uses: every setting's pairs pooled.
    pub fn calibration(&self, method: Method) -> Result<Calibration, ExperimentError> {
        calibration_of(Some(&self.pooled), method, "")
    }

    /// Diagnostic only: the calibration of `method` on the pairs of one setting, which the
    /// agent cannot choose (it does not know the setting).
    pub fn setting_calibration(
        &self,
        setting: Setting,
        method: Method,
    ) -> Result<Calibration, ExperimentError> {
        calibration_of(
            self.per_setting.get(&setting),
            method,
            &format!(" for the {} setting", setting.name()),
        )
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

pub(crate) fn seed_for(seed: u64, what: &str, method: &str, setting: Setting) -> u64 {
    seed_for_group(seed, what, method, setting.name())
}

/// The seed of `what` for `method` in a group of rows named `group` (a setting's name, or
/// [`POOLED`]).
pub(crate) fn seed_for_group(seed: u64, what: &str, method: &str, group: &str) -> u64 {
    stable_hash(&[
        &seed.to_le_bytes(),
        what.as_bytes(),
        method.as_bytes(),
        group.as_bytes(),
    ])
}

pub(crate) fn rng_for(seed: u64, what: &str, method: &str, setting: Setting) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed_for(seed, what, method, setting))
}

/// The name of the group of every setting's rows together, in seeds.
pub const POOLED: &str = "pooled";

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

/// Fits every configured method on the calibration floors: on every setting's pairs pooled
/// (the agent's calibration), and on each setting's alone (a diagnostic).
pub fn calibrate(
    config: &ExperimentConfig,
    records: &[FloorRecord],
) -> Result<CalibrationFile, ExperimentError> {
    let cal = usable(records, SplitPart::Calibration);
    let mut methods = config.conformal.parsed_methods()?;
    let episode_method = config.conformal.method(&config.episodes.method)?;
    if !methods.contains(&episode_method) {
        methods.push(episode_method);
    }
    let mut per_setting = BTreeMap::new();
    let mut all = SettingRows::default();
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
            insert_scores(&mut per_method, &c);
        }
        per_setting.insert(setting, per_method);
        all.probs.extend(rows.probs);
        all.labels.extend(rows.labels);
    }
    let mut pooled = BTreeMap::new();
    for method in &methods {
        let seed = seed_for_group(config.seed, "calibrate", method.name(), POOLED);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let c = Calibration::fit(*method, &all.probs, &all.labels, &mut rng)?;
        insert_scores(&mut pooled, &c);
    }
    Ok(CalibrationFile {
        config_fingerprint: config.fingerprint(),
        pooled,
        per_setting,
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
        let cal_pairs: usize = cal
            .iter()
            .map(|r| r.rows.iter().filter(|x| x.setting == setting).count())
            .sum();
        data.calibration_pairs.insert(name.into(), cal_pairs);
        let mut per_method = BTreeMap::new();
        for method in &methods {
            // The agent's calibration (every setting pooled) on this setting's instructions.
            let c = calibration.calibration(*method)?;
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
                    let failed = answers
                        .iter()
                        .filter(|a| matches!(a, Some(LlmAnswer::Failed(_))))
                        .count();
                    per_method.insert(
                        method.into(),
                        MethodResult {
                            failed_calls: Some(failed),
                            ..MethodResult::ok(&row, n, None)
                        },
                    );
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
    let diagnostics = diagnostics(config, calibration, &cal, &test, &settings[AVERAGE], alpha)?;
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
        embodied: None,
    };
    Ok((results, curves))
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
                empty_rate: mean(|r| r.empty_rate),
                unassisted_error: mean(|r| r.unassisted_error),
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
                empty_rate: mean(|r| r.empty_rate),
                unassisted_error: mean(|r| r.unassisted_error),
                failed_calls: all.iter().map(|r| r.failed_calls).sum::<Option<usize>>(),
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
    let names = methods
        .iter()
        .map(Method::name)
        .chain([SIMPLE_SET, NO_HELP]);
    for name in names {
        c.success_at_normalized_size_0_13.insert(
            name.into(),
            best_success(curves, name, |r| r.normalized_set_size <= 0.13),
        );
        c.success_at_help_rate_0_15.insert(
            name.into(),
            best_success(curves, name, |r| r.help_rate <= 0.15),
        );
        if let Some((h, _)) = simple_help
            && name != SIMPLE_SET
            && name != NO_HELP
        {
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
