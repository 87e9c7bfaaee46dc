//! The experiment's report as data: the types of `results.json`, `curves.csv`,
//! `embodied_curves.csv` and `calibration.json`. The modules that compute them (`results`,
//! `diagnostics`, `embodied`) and the one that prints them (`summary`) all sit above this one,
//! so none of them imports another's types.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use agent::conformal::{Calibration, GroupCalibration, Method, MondrianConfig, SetMetrics};
use agent::instruct::DetailGrouping;
use benchmark::describe::Setting;
use benchmark::episode::sweep::{EmbodiedTally, SweepWork};
use benchmark::perception::PerceptionTally;

use crate::ExperimentError;
use crate::contender::Contender;

/// The setting name of the mean over the settings.
pub const AVERAGE: &str = "average";

/// One row of `curves.csv`: a method's metrics in one setting at one alpha (none for methods
/// without one).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CurveRow {
    /// The method.
    pub method: Contender,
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
    pub(crate) fn new(
        method: Contender,
        setting: &str,
        alpha: Option<f64>,
        m: &SetMetrics,
    ) -> CurveRow {
        CurveRow {
            method,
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
    pub(crate) fn ok(row: &CurveRow, n: usize, qhat: Option<f64>) -> MethodResult {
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

    pub(crate) fn not_run(reason: &str) -> MethodResult {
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
    /// at most 0.13 (the paper's Prompt Set size, where it reports CP at 53%); `null` when the
    /// curve has no point there.
    pub success_at_normalized_size_0_13: BTreeMap<String, Option<f64>>,
    /// Per conformal method, Simple Set and No Help: the best success with help rate at most
    /// 0.15 (the paper's Prompt Set help rate, where it reports CP at 31%). No method whose
    /// question ends in the right room can exceed No Help's success + 0.15.
    pub success_at_help_rate_0_15: BTreeMap<String, Option<f64>>,
    /// Per conformal method: the best success with the help rate of Simple Set at the chosen
    /// alpha, and Simple Set's own success there (a calibrated against an uncalibrated set).
    pub success_at_simple_set_help_rate: BTreeMap<String, Option<f64>>,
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
    /// What the `.house` reader warned about on each floor that it warned on (real scans'
    /// quirks it accepted: see `docs/matterport3d.md`).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub reader_warnings: BTreeMap<String, Vec<String>>,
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
    pub embodied: Option<EmbodiedResults>,
    /// How often each kind of word the agent said of a test floor's room (its type, an object,
    /// an object's colour or material, read from the room's view) was true of it.
    #[serde(default)]
    pub perception: PerceptionTally,
}

/// Coverage diagnostics at one alpha: how far the fixed split's coverage is from its mean over
/// random re-splits (pairs are clustered by floor, so the fixed split is one draw of many), and
/// where the sets of the episodes' method cover (per setting, by room type, by set size).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Diagnostics {
    /// The episodes' method (`episodes.method`), which `settings` describes.
    pub method: String,
    /// The error rate (the results' `alpha`).
    pub alpha: f64,
    /// Re-splits of each kind asked for (`conformal.resplits`; 0: none were run).
    pub resplits: usize,
    /// Per conformal method, by name: its coverage with the agent's calibration (every
    /// setting's pairs pooled) on every setting's test pairs.
    pub coverage: BTreeMap<String, MethodCoverage>,
    /// The episodes' method per setting, by name.
    pub settings: BTreeMap<String, SettingDiagnostics>,
    /// The episodes' method and LAC with Mondrian calibration by floor size, against the
    /// marginal calibration, on the fixed split (every setting pooled); by method name.
    #[serde(default)]
    pub by_floor_size: BTreeMap<String, FloorSizeCoverage>,
    /// Every configured method calibrated by detail, by name: its groups and, per setting, its
    /// coverage and unassisted error beside its method calibrated on every pair pooled.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub by_detail: BTreeMap<String, DetailDiagnostics>,
}

/// A method calibrated by the detail of the description against the same method calibrated on
/// every pair pooled: the groups chosen on the calibration pairs, and per setting (which
/// neither rule is told) what each gives.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DetailDiagnostics {
    /// The method calibrated on every pair pooled that it is compared with.
    pub pooled: String,
    /// The count of the description its groups cut (`content-words`, `attribute-words`,
    /// `phrases`).
    pub measure: String,
    /// Its groups on the fixed split, in order.
    pub groups: Vec<DetailGroupStat>,
    /// Every count's best bins on the calibration pairs with their cross-validated cost (the
    /// lowest was chosen), in the order the counts are tried.
    pub candidates: Vec<DetailCandidate>,
    /// Per setting.
    pub settings: BTreeMap<String, DetailSettingStat>,
}

/// One group of descriptions of [`DetailDiagnostics`] on the fixed split.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DetailGroupStat {
    /// The group in words ("2-3 content words").
    pub label: String,
    /// Calibration pairs in the group.
    pub calibration_pairs: usize,
    /// Its q_hat at alpha (`null` when infinite, or when the group falls back to the pooled
    /// calibration).
    pub qhat: Option<f64>,
    /// Test pairs in the group, by setting (a diagnostic: the rule never sees the setting).
    pub test_pairs: BTreeMap<String, usize>,
    /// Coverage of its test pairs with the pooled calibration.
    pub pooled_coverage: f64,
    /// Coverage of its test pairs with the group's calibration.
    pub coverage: f64,
    /// Unassisted error of its test pairs with the pooled calibration.
    pub pooled_unassisted_error: f64,
    /// Unassisted error of its test pairs with the group's calibration.
    pub unassisted_error: f64,
}

/// One count's best grouping, chosen on the calibration pairs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DetailCandidate {
    /// The count (`content-words`, ...).
    pub measure: String,
    /// Its groups in words.
    pub groups: Vec<String>,
    /// The cross-validated cost of its groups (lower is better; see
    /// `conformal::choose_bins`).
    pub cv_loss: f64,
}

/// Coverage and unassisted error of one setting's test pairs under both calibrations.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DetailSettingStat {
    /// Test pairs of the fixed split in this setting.
    pub test_pairs: usize,
    /// Coverage with the pooled calibration (as in the per-method results).
    pub pooled_coverage: f64,
    /// Coverage with the calibration by detail.
    pub coverage: f64,
    /// Unassisted error with the pooled calibration.
    pub pooled_unassisted_error: f64,
    /// Unassisted error with the calibration by detail.
    pub unassisted_error: f64,
    /// The same over random re-splits of the floors, the groups chosen again on each
    /// re-split's calibration floors; absent when re-splits are disabled.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resplits: Option<DetailResplits>,
}

/// [`DetailSettingStat`] over re-splits of the floors: the spread of each figure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DetailResplits {
    /// Re-splits evaluated.
    pub repeats: usize,
    /// Coverage with the pooled calibration.
    pub pooled_coverage: Spread,
    /// Coverage with the calibration by detail.
    pub coverage: Spread,
    /// Unassisted error with the pooled calibration.
    pub pooled_unassisted_error: Spread,
    /// Unassisted error with the calibration by detail.
    pub unassisted_error: Spread,
}

/// Mean, sample standard deviation (divisor n - 1; 0 for one value), smallest and largest of a
/// figure over re-splits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation.
    pub sd: f64,
    /// Smallest.
    pub min: f64,
    /// Largest.
    pub max: f64,
}

/// Coverage on the fixed split with one q_hat per floor-size group (Mondrian), against the
/// marginal q_hat: whether calibrating by floor size closes the gap that larger test floors
/// open.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FloorSizeCoverage {
    /// Coverage with the marginal (pooled) calibration.
    pub marginal_coverage: f64,
    /// Coverage with a q_hat per floor-size group.
    pub mondrian_coverage: f64,
    /// Per group (`<= 30 rooms`, `31-45 rooms`, `> 45 rooms`).
    pub groups: BTreeMap<String, FloorSizeGroup>,
}

/// One floor-size group of [`FloorSizeCoverage`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FloorSizeGroup {
    /// Calibration pairs in the group.
    pub calibration_pairs: usize,
    /// Test pairs in the group.
    pub test_pairs: usize,
    /// Their coverage with the marginal calibration.
    pub marginal_coverage: f64,
    /// Their coverage with the group's own q_hat.
    pub mondrian_coverage: f64,
}

/// One method's coverage over every setting's pairs, with the pooled calibration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MethodCoverage {
    /// Calibration pairs of the fixed split, every setting.
    pub calibration_pairs: usize,
    /// Test pairs of the fixed split, every setting.
    pub test_pairs: usize,
    /// Coverage on the fixed split's test floors (the mean over the settings of the
    /// per-method results).
    pub fixed_coverage: f64,
    /// Coverage over random re-splits of the calibration and test floors into parts of the
    /// real split's floor counts; absent when re-splits are disabled.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub floor_resplits: Option<FloorResplits>,
    /// Coverage over random re-splits of the pairs (calibration pairs as many as in the real
    /// split), ignoring floors; absent when re-splits are disabled.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pair_resplits: Option<PairResplits>,
}

/// The diagnostics of the episodes' method in one setting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SettingDiagnostics {
    /// Test pairs of the fixed split in this setting.
    pub test_pairs: usize,
    /// Coverage on this setting's test pairs with the agent's (pooled) calibration, as in the
    /// per-method results.
    pub fixed_coverage: f64,
    /// Diagnostic only: the coverage with a calibration on this setting's pairs alone, which
    /// the agent cannot choose (it is not told the setting).
    pub own_calibration_coverage: f64,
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
    /// Mean unassisted error: the share of test pairs on which the agent acts alone on a wrong
    /// room (the loss `ask-when-unsure` keeps under alpha).
    pub unassisted_error_mean: f64,
    /// Largest unassisted error of a re-split.
    pub unassisted_error_max: f64,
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

/// One row of `embodied_curves.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EmbodiedRow {
    /// The first sets' metrics, as a row of `curves.csv`.
    pub first: CurveRow,
    /// Share of dialogues that ended on the intended room.
    pub recognition_success: f64,
    /// Share of episodes whose chair reached the intended room.
    pub task_success: f64,
    /// Share whose chair reached it without a collision.
    pub collision_free_task_success: f64,
    /// Mean SPL.
    pub spl: f64,
    /// Mean questions per instruction.
    pub questions_per_instruction: f64,
    /// Mean options read out per instruction.
    pub options_per_instruction: f64,
    /// Mean words the agent said per instruction.
    #[serde(default)]
    pub words_per_instruction: f64,
    /// The most options one question read out.
    #[serde(default)]
    pub max_options_read: usize,
    /// Among the episodes whose first set held the intended room, the share whose dialogue
    /// ended on it (NaN, written `null`, when no first set held it).
    #[serde(default)]
    pub recognition_when_covered: Option<f64>,
    /// Share of episodes that could not run (counted as failures).
    pub error_rate: f64,
}

impl EmbodiedRow {
    pub(crate) fn of(
        method: Contender,
        setting: &str,
        alpha: Option<f64>,
        t: &EmbodiedTally,
    ) -> Result<Self, ExperimentError> {
        let first = t.first_sets().finish("embodied sweep")?;
        let n = t.n as f64;
        Ok(EmbodiedRow {
            first: CurveRow::new(method, setting, alpha, &first),
            recognition_success: t.recognized as f64 / n,
            task_success: t.task_successes as f64 / n,
            collision_free_task_success: t.collision_free_successes as f64 / n,
            spl: t.spl_sum / n,
            questions_per_instruction: t.questions as f64 / n,
            options_per_instruction: t.options_read as f64 / n,
            words_per_instruction: t.words_spoken as f64 / n,
            max_options_read: t.max_options_read,
            recognition_when_covered: (t.covered > 0)
                .then(|| t.covered_recognized as f64 / t.covered as f64),
            error_rate: t.errors as f64 / n,
        })
    }

    /// The row as a row of `curves.csv` whose success is the task success (what the embodied
    /// figures draw).
    pub fn as_task_curve(&self) -> CurveRow {
        CurveRow {
            success: self.task_success,
            ..self.first.clone()
        }
    }
}

/// What `results.json` says of the embodied sweep.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EmbodiedResults {
    /// Test floors swept.
    pub floors: usize,
    /// Floors whose sweep failed, with the reason.
    pub failed_floors: BTreeMap<String, String>,
    /// The work of every floor's sweep, summed.
    pub work: SweepWork,
    /// Per method (average over the settings), the row at the experiment's alpha, or its one
    /// operating point.
    pub at_alpha: BTreeMap<String, EmbodiedRow>,
    /// Per method: the best task success with help rate at most 0.15 (`null`: the curve has
    /// no point there).
    pub task_success_at_help_rate_0_15: BTreeMap<String, Option<f64>>,
    /// Per method: the best task success with normalized set size at most 0.13 (`null`:
    /// the curve has no point there).
    pub task_success_at_normalized_size_0_13: BTreeMap<String, Option<f64>>,
    /// The paper's rule at the experiment's alpha under each dialogue strategy, by name: the
    /// configured one and the other, on the same instructions.
    #[serde(default)]
    pub strategies: BTreeMap<String, EmbodiedRow>,
}

/// The calibration scores of every method (`calibration.json`), enough to form sets at any
/// alpha later (`swpc episode`).
///
/// The agent does not hear the description setting (detailed, brief, ambiguous: a label of the
/// benchmark), so its calibration pools the calibration pairs of every setting. The
/// calibrations of the settings one by one are kept as a diagnostic only.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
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
    /// Per method calibrated by detail, by name (`lac-plus1-by-detail`): the grouping of the
    /// descriptions chosen on the calibration pairs and each group's scores (absent when no
    /// such method is configured).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub by_detail: BTreeMap<String, DetailCalibration>,
}

/// The calibration of a method by the detail of the description.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DetailCalibration {
    /// How descriptions are grouped.
    pub grouping: DetailGrouping,
    /// Every count's best grouping with its cross-validated cost on the calibration pairs; the
    /// cheapest is `grouping`.
    pub candidates: Vec<(DetailGrouping, f64)>,
    /// The scores of each group's calibration pairs (every setting pooled), ascending.
    pub groups: Vec<GroupScores>,
}

/// One group's calibration scores.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroupScores {
    /// The group (an index of the grouping's groups).
    pub group: usize,
    /// The method's scores, ascending.
    pub scores: Vec<f64>,
    /// For a method that offers a set when it asks, the LAC scores of its pairs, ascending.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offer: Option<Vec<f64>>,
}

impl DetailCalibration {
    /// The record of `calibration` grouped by `grouping`.
    pub(crate) fn new(
        grouping: DetailGrouping,
        candidates: Vec<(DetailGrouping, f64)>,
        calibration: &GroupCalibration<usize>,
    ) -> Self {
        DetailCalibration {
            grouping,
            candidates,
            groups: calibration
                .group_scores()
                .into_iter()
                .map(|(group, (scores, offer))| GroupScores {
                    group,
                    scores,
                    offer,
                })
                .collect(),
        }
    }
}

/// The key of the LAC scores of the sets a method offers when it asks, beside its own scores
/// ([`Method::offers_a_set`]).
fn offer_key(method: Method) -> String {
    format!("{}.offer", method.name())
}

/// Puts the scores of `c` (and of its offered sets) into `map` under its method's name.
pub(crate) fn insert_scores(map: &mut BTreeMap<String, Vec<f64>>, c: &Calibration) {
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

    /// The calibration by detail of `contender` (a method calibrated by detail, whose method is
    /// `method`): its grouping and each group's calibration, a group with fewer than
    /// `conformal.by_detail_min_group` pairs falling back to every pair pooled.
    pub fn detail_calibration(
        &self,
        contender: Contender,
        method: Method,
        conformal: &crate::config::ConformalConfig,
    ) -> Result<(DetailGrouping, GroupCalibration<usize>), ExperimentError> {
        let name = contender.name();
        let record = self.by_detail.get(name).ok_or_else(|| {
            ExperimentError::Config(format!(
                "the calibration file has no calibration by detail of {name} (calibrate it with \
                 `swpc experiment`, whose calibration.json has one for every method calibrated \
                 by detail it ran)"
            ))
        })?;
        let groups = record
            .groups
            .iter()
            .map(|g| (g.group, (g.scores.clone(), g.offer.clone())))
            .collect();
        let config = MondrianConfig {
            min_group_size: conformal.by_detail_min_group,
        };
        let calibration = GroupCalibration::from_group_scores(method, groups, config)?;
        Ok((record.grouping.clone(), calibration))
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

/// The name of the group of every setting's rows together, in seeds.
pub const POOLED: &str = "pooled";
