//! Every knob of the experiment, as one TOML file (`swpc experiment --print-config` prints the
//! defaults; `--config FILE` reads one, with missing fields at their defaults).

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use agent::conformal::Method;
use agent::scorer::ScorerConfig;

use crate::contender::Contender;
use agent::dialogue::DialogueConfig;
use benchmark::describe::Setting;
use benchmark::person::UserConfig;
use benchmark::seed::stable_hash;
use benchmark::split::SplitConfig;

use sim::{SimError, WorldConfig};

use crate::ExperimentError;

/// Where the scenes come from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DataConfig {
    /// The dataset folder (Matterport3D layout). Default `runs/data`.
    pub dir: PathBuf,
    /// Whether to generate the synthetic dataset into `dir` when it is missing or was generated
    /// with other settings (checked by its manifest). False for a folder of real scans. Default
    /// true.
    pub generate: bool,
    /// Houses to generate. Default 100: the dataset the bundled model was trained on, so that
    /// the split (a function of the set of floors) keeps the model's training floors out of
    /// calibration and test. Another count reshuffles the split and needs a model trained on it.
    pub houses: usize,
    /// Seed of the generator. Default 0.
    pub seed: u64,
}

impl Default for DataConfig {
    fn default() -> Self {
        DataConfig {
            dir: PathBuf::from("runs/data"),
            generate: true,
            houses: 100,
            seed: 0,
        }
    }
}

/// The vision-language model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ModelConfig {
    /// The model manifest (TOML). Default `models/roomclip/model.toml`, the bundled model.
    pub manifest: PathBuf,
    /// Side of each rendered room view, pixels. Default 224.
    pub view_px: u32,
}

impl Default for ModelConfig {
    fn default() -> Self {
        ModelConfig {
            manifest: PathBuf::from("models/roomclip/model.toml"),
            view_px: 224,
        }
    }
}

/// The conformal methods and their sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ConformalConfig {
    /// The conformal methods, by name: `lac-plus1` (the paper's rule, the headline), `lac`,
    /// `lac-nonempty`, `aps`, `raps`, `ask-when-unsure`, and the paper's rule and
    /// ask-when-unsure calibrated by the detail of the description, `lac-plus1-by-detail` and
    /// `ask-when-unsure-by-detail`. Default all eight.
    pub methods: Vec<Contender>,
    /// Step of the alpha grid from 0 to 1. Default 0.01.
    pub alpha_step: f64,
    /// Whether APS and RAPS randomise (exact coverage) or include the crossing room
    /// (conservative). Default false.
    pub randomized: bool,
    /// RAPS penalty per room beyond `raps_k_reg`. Default 0.01.
    pub raps_lambda: f64,
    /// RAPS rooms without penalty. Default 2.
    pub raps_k_reg: usize,
    /// `ask-when-unsure`: the error rate of the paper's rule's sets it offers when it asks
    /// (alpha itself sets when it asks). Default 0.1.
    pub ask_offer_alpha: f64,
    /// Random re-splits behind the coverage diagnostics of `results.json`: the calibration and
    /// test floors pooled and split again into halves of the real split's floor counts, and
    /// the pooled pairs split again at the pair level, this many times each (seeded from
    /// `seed`). They show how far the fixed split's coverage is from the mean over splits.
    /// 0 disables both. Default 200.
    pub resplits: usize,
    /// The methods calibrated by detail: the fewest calibration pairs a group of descriptions
    /// may hold. Count of pairs; default 100.
    pub by_detail_min_group: usize,
    /// The methods calibrated by detail: the groups are chosen at `episodes.alpha` by
    /// cross-validation over this many folds of the calibration floors (a floor's pairs in one
    /// fold). Default 5; at least 2.
    pub by_detail_folds: usize,
}

impl Default for ConformalConfig {
    fn default() -> Self {
        ConformalConfig {
            methods: Contender::conformal().collect(),
            alpha_step: 0.01,
            randomized: false,
            raps_lambda: 0.01,
            raps_k_reg: 2,
            ask_offer_alpha: 0.1,
            resplits: 200,
            by_detail_min_group: 100,
            by_detail_folds: 5,
        }
    }
}

impl ConformalConfig {
    /// The conformal methods with this configuration's parameters, in the configuration's
    /// order, each once: a method calibrated both pooled and by detail is one method (each is
    /// checked to be a conformal method by [`ExperimentConfig::validate`]).
    pub fn parsed_methods(&self) -> Vec<Method> {
        let mut out: Vec<Method> = Vec::new();
        for m in self.methods.iter().filter_map(|c| c.method(self)) {
            if !out.contains(&m) {
                out.push(m);
            }
        }
        out
    }

    /// The configured conformal contenders with their methods, in the configuration's order.
    pub fn contenders(&self) -> Vec<(Contender, Method)> {
        self.methods
            .iter()
            .filter_map(|&c| c.method(self).map(|m| (c, m)))
            .collect()
    }
}

/// The baselines.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BaselineConfig {
    /// The k of the top-k baseline. Default 2.
    pub top_k: usize,
    /// Base URL of an OpenAI-compatible chat server for Prompt Set and Binary Set (e.g.
    /// `http://127.0.0.1:8080`). Empty: those baselines are reported as not run. Default empty.
    pub llm_base_url: String,
    /// Model name sent to the chat server. Default `llava`.
    pub llm_model: String,
    /// Limit on one chat request, seconds, at most 3600. Default 120.
    pub llm_timeout_s: f64,
    /// Failed chat requests in a row after which the run stops asking the server (a circuit
    /// breaker: a dead server costs this many timeouts, not one per instruction); the rest of
    /// the instructions are recorded as not asked. Default 5. (Written by `--print-config`, and
    /// so part of the fingerprint, only when set to another value: runs from before it existed
    /// keep their fingerprints.)
    #[serde(skip_serializing_if = "is_default_failures")]
    pub llm_max_failures_in_a_row: usize,
    /// The time all chat requests of a run may take together, seconds; once it is spent, the
    /// remaining instructions are recorded as not asked. Default 7200 (two hours). (Written
    /// only when set to another value, as `llm_max_failures_in_a_row`.)
    #[serde(skip_serializing_if = "is_default_budget")]
    pub llm_budget_s: f64,
}

/// The default of [`BaselineConfig::llm_max_failures_in_a_row`].
const LLM_MAX_FAILURES_IN_A_ROW: usize = 5;
/// The default of [`BaselineConfig::llm_budget_s`].
const LLM_BUDGET_S: f64 = 7200.0;

fn is_default_failures(n: &usize) -> bool {
    *n == LLM_MAX_FAILURES_IN_A_ROW
}

fn is_default_budget(s: &f64) -> bool {
    *s == LLM_BUDGET_S
}

impl Default for BaselineConfig {
    fn default() -> Self {
        BaselineConfig {
            top_k: 2,
            llm_base_url: String::new(),
            llm_model: "llava".into(),
            llm_timeout_s: 120.0,
            llm_max_failures_in_a_row: LLM_MAX_FAILURES_IN_A_ROW,
            llm_budget_s: LLM_BUDGET_S,
        }
    }
}

/// The embodied episodes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EpisodesConfig {
    /// Whether to run embodied episodes at all. Default true.
    pub enabled: bool,
    /// The error rate of the episodes' conformal sets. Default 0.1.
    pub alpha: f64,
    /// The set rule of the episodes: a conformal method (with the pooled calibration) or a
    /// baseline (`simple-set`, `no-help`, `top-k`; `prompt-set` and `binary-set` with an LLM
    /// server). Default `lac-plus1`, the paper's rule.
    pub method: Contender,
    /// Episodes per test floor, drawn without replacement from its (room, setting) pairs by a
    /// seeded shuffle; 0 runs every pair. Default 4. Each is written to `episodes.jsonl` with
    /// its transcript, and the first of a recorded floor to Rerun and MCAP.
    pub per_floor: usize,
    /// Whether to run the embodied sweep: every test instruction, under every conformal method
    /// at every alpha of the sweep grid and every baseline that names a room, through the
    /// dialogue with the simulated person and the drive (`embodied_curves.csv`). Default true.
    pub sweep: bool,
    /// Step of the embodied sweep's alpha grid from 0 to 1. Default 0.01, the recognition
    /// curves' grid. A point's tallies do not depend on the grid (a coarser one drops points
    /// and changes none), but the operating points read off the curves (help <= 15%) need the
    /// fine grid: at 0.05, APS and RAPS have no point between 0% and 15% help.
    pub sweep_alpha_step: f64,
    /// Simulated time an episode may drive before it times out, seconds. Default 180.
    pub max_sim_time_s: f64,
    /// Episodes to record (Rerun and MCAP files under `recordings/`): the first episode of each
    /// of the first `record` test floors. Default 0.
    pub record: usize,
    /// The wheelchair URDF. Default `models/wheelchair.urdf`.
    pub urdf: PathBuf,
}

impl Default for EpisodesConfig {
    fn default() -> Self {
        EpisodesConfig {
            enabled: true,
            alpha: 0.1,
            method: Contender::LacPlus1,
            per_floor: 4,
            sweep: true,
            sweep_alpha_step: 0.01,
            max_sim_time_s: 180.0,
            record: 0,
            urdf: PathBuf::from("models/wheelchair.urdf"),
        }
    }
}

/// The physics of the drives: the rapier world's time step and solver. The defaults are
/// converged: halving the step and doubling the solver iterations changes 0.14% of the
/// sweep's drive outcomes, while every cheaper setting measured changes 1% to 9% of them
/// (README, "Physics settings"). A cheaper setting is for a quick look, not for reported
/// figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PhysicsConfig {
    /// The fixed time step, seconds (the drive controller runs every step). Default 1/60.
    pub dt_s: f64,
    /// Solver iterations (substeps) per step. Default 4.
    pub solver_iterations: usize,
    /// PGS iterations inside each solver iteration. Default 2.
    pub pgs_iterations: usize,
    /// Whether rapier's continuous collision detection sweeps fast bodies between steps.
    /// Default false.
    pub continuous_collision: bool,
}

impl Default for PhysicsConfig {
    fn default() -> Self {
        let w = WorldConfig::default();
        PhysicsConfig {
            dt_s: w.dt_s,
            solver_iterations: w.solver_iterations,
            pgs_iterations: w.pgs_iterations,
            continuous_collision: w.continuous_collision,
        }
    }
}

impl PhysicsConfig {
    /// The world configuration of the drives: the defaults with these settings.
    pub fn world(&self) -> WorldConfig {
        WorldConfig {
            dt_s: self.dt_s,
            solver_iterations: self.solver_iterations,
            pgs_iterations: self.pgs_iterations,
            continuous_collision: self.continuous_collision,
            ..WorldConfig::default()
        }
    }
}

/// Every knob of `swpc experiment`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExperimentConfig {
    /// The experiment's seed: instructions, randomised methods and episode samples derive from
    /// it. Default 0.
    pub seed: u64,
    /// The settings to run, by name: the paper's `detailed`, `brief` and `ambiguous` (the
    /// default), and `floor-aware` (detailed, with the objects that set the room apart on its
    /// floor).
    pub settings: Vec<Setting>,
    /// The dataset.
    pub data: DataConfig,
    /// The split of floors (the paper's 43 test floors by default).
    pub split: SplitConfig,
    /// The model.
    pub model: ModelConfig,
    /// Conformal prediction.
    pub conformal: ConformalConfig,
    /// The baselines.
    pub baselines: BaselineConfig,
    /// The simulated user.
    pub user: UserConfig,
    /// The clarification dialogue.
    pub dialogue: DialogueConfig,
    /// The embodied episodes.
    pub episodes: EpisodesConfig,
    /// The physics of the drives.
    pub physics: PhysicsConfig,
}

impl Default for ExperimentConfig {
    fn default() -> Self {
        ExperimentConfig {
            seed: 0,
            settings: Setting::ALL.to_vec(),
            data: DataConfig::default(),
            split: SplitConfig::default(),
            model: ModelConfig::default(),
            conformal: ConformalConfig::default(),
            baselines: BaselineConfig::default(),
            user: UserConfig::default(),
            dialogue: DialogueConfig::default(),
            episodes: EpisodesConfig::default(),
            physics: PhysicsConfig::default(),
        }
    }
}

impl ExperimentConfig {
    /// The small run of `--quick`: a few houses of generator seed 1 (none of them the bundled
    /// model's training floors), a few test and calibration floors and one episode per test
    /// floor.
    pub fn quick() -> ExperimentConfig {
        let mut c = ExperimentConfig::default();
        c.data.dir = PathBuf::from("runs/data-quick");
        c.data.houses = 8;
        // Houses of another generator seed: floors the bundled model never saw (its training
        // floors are of seed 0, which a split of 8 houses would mix into calibration and test).
        c.data.seed = 1;
        c.split.test_floors = 5;
        c.split.calibration_floors = 5;
        c.episodes.per_floor = 1;
        // A smoke test: the embodied curves on a coarser grid.
        c.episodes.sweep_alpha_step = 0.05;
        c
    }

    /// The conformal method that the coverage diagnostics and the qualitative figure describe:
    /// the episodes' method when it is a conformal one, else the paper's rule.
    pub fn diagnosed_method(&self) -> Method {
        let c = if self.episodes.method.is_conformal() {
            self.episodes.method
        } else {
            Contender::LacPlus1
        };
        c.method(&self.conformal).unwrap_or(Method::LacPlus1)
    }

    /// How the experiment's scorer runs: one thread per operator, as floors run in parallel
    /// instead, and results must not depend on how many threads an operator used.
    pub fn scorer_config(&self) -> ScorerConfig {
        ScorerConfig {
            intra_threads: 1,
            ..ScorerConfig::default()
        }
    }

    /// Parses TOML; missing fields take their defaults.
    pub fn from_toml(text: &str, origin: &str) -> Result<ExperimentConfig, ExperimentError> {
        ExperimentConfig::from_toml_over(&ExperimentConfig::default(), text, origin)
    }

    /// Parses TOML over `base`: the fields the text sets replace `base`'s, the missing ones keep
    /// `base`'s values (`--quick --config FILE` is the quick run with the file's changes).
    pub fn from_toml_over(
        base: &ExperimentConfig,
        text: &str,
        origin: &str,
    ) -> Result<ExperimentConfig, ExperimentError> {
        let config_err = |e: &dyn std::fmt::Display| {
            ExperimentError::Config(format!("{origin}: {}", e.to_string().trim_end()))
        };
        // Parsed on its own first, over the defaults: the errors then name the line and the key
        // of the file.
        let alone: ExperimentConfig = toml::from_str(text).map_err(|e| config_err(&e))?;
        let c = if *base == ExperimentConfig::default() {
            alone
        } else {
            let mut merged = toml::Table::try_from(base).map_err(|e| config_err(&e))?;
            let file: toml::Table = toml::from_str(text).map_err(|e| config_err(&e))?;
            overlay(&mut merged, file);
            toml::Value::Table(merged)
                .try_into()
                .map_err(|e| config_err(&e))?
        };
        c.validate()?;
        Ok(c)
    }

    /// Reads a TOML file.
    pub fn read(path: &std::path::Path) -> Result<ExperimentConfig, ExperimentError> {
        ExperimentConfig::read_over(&ExperimentConfig::default(), path)
    }

    /// Reads a TOML file over `base` (see [`ExperimentConfig::from_toml_over`]).
    pub fn read_over(
        base: &ExperimentConfig,
        path: &std::path::Path,
    ) -> Result<ExperimentConfig, ExperimentError> {
        let text = crate::layout::read_text(path)?;
        ExperimentConfig::from_toml_over(base, &text, &path.display().to_string())
    }

    /// The configuration as TOML.
    pub fn to_toml(&self) -> String {
        // Serialising plain structs of numbers, strings and lists cannot fail.
        toml::to_string_pretty(self).unwrap_or_default()
    }

    /// The configuration with what changes no result cleared: recording and where files are
    /// found (and, for generated data, its folder: generated data is named by its houses and
    /// seed).
    fn result_settings(&self) -> ExperimentConfig {
        let mut c = self.clone();
        c.episodes.record = 0;
        c.episodes.urdf = PathBuf::new();
        c.model.manifest = PathBuf::new();
        if c.data.generate {
            c.data.dir = PathBuf::new();
        }
        c
    }

    /// A stable fingerprint of every setting that changes results (hex), written to each run
    /// folder so that resume and merge refuse to mix runs of different configurations.
    pub fn fingerprint(&self) -> String {
        format!(
            "{:016x}",
            stable_hash(&[self.result_settings().to_toml().as_bytes()])
        )
    }

    /// The settings that change results and differ between `self` and `other`, as
    /// `key: value in self, value in other` in key order (`seed: 9 here, 0 there`); empty when
    /// their fingerprints agree.
    pub fn differences(&self, other: &ExperimentConfig) -> Vec<String> {
        fn flatten(prefix: &str, value: &toml::Value, out: &mut BTreeMap<String, String>) {
            match value {
                toml::Value::Table(t) => {
                    for (k, v) in t {
                        let key = if prefix.is_empty() {
                            k.clone()
                        } else {
                            format!("{prefix}.{k}")
                        };
                        flatten(&key, v, out);
                    }
                }
                v => {
                    out.insert(prefix.to_string(), v.to_string());
                }
            }
        }
        let table = |c: &ExperimentConfig| {
            let mut out = BTreeMap::new();
            if let Ok(v) = toml::Value::try_from(c.result_settings()) {
                flatten("", &v, &mut out);
            }
            out
        };
        let (a, b) = (table(self), table(other));
        let keys: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
        let none = "(unset)".to_string();
        keys.into_iter()
            .filter(|k| a.get(*k) != b.get(*k))
            .map(|k| {
                format!(
                    "{k}: {} here, {} there",
                    a.get(k).unwrap_or(&none),
                    b.get(k).unwrap_or(&none)
                )
            })
            .collect()
    }

    /// Checks ranges and names: every value that sets a size, a count of work or a duration is
    /// checked against what a run can honour ([`limits`]), under its key, before any work.
    pub fn validate(&self) -> Result<(), ExperimentError> {
        let bad = |m: String| Err(ExperimentError::Config(m));
        for (key, p) in [
            (
                "user.describe.vague_phrase_prob",
                self.user.describe.vague_phrase_prob,
            ),
            ("user.describe.size_prob", self.user.describe.size_prob),
            ("user.describe.floor_prob", self.user.describe.floor_prob),
        ] {
            if !(0.0..=1.0).contains(&p) {
                return bad(format!("{key}: must be a probability in [0, 1], got {p}"));
            }
        }
        for (key, n, most) in [
            ("data.houses", self.data.houses, limits::HOUSES),
            ("split.test_floors", self.split.test_floors, limits::FLOORS),
            (
                "split.calibration_floors",
                self.split.calibration_floors,
                limits::FLOORS,
            ),
            (
                "conformal.resplits",
                self.conformal.resplits,
                limits::RESPLITS,
            ),
            (
                "conformal.raps_k_reg",
                self.conformal.raps_k_reg,
                limits::ROOMS,
            ),
            ("baselines.top_k", self.baselines.top_k, limits::ROOMS),
            (
                "dialogue.max_questions",
                self.dialogue.max_questions,
                limits::QUESTIONS,
            ),
            (
                "user.describe.max_detailed_objects",
                self.user.describe.max_detailed_objects,
                limits::OBJECTS,
            ),
            (
                "episodes.per_floor",
                self.episodes.per_floor,
                limits::EPISODES,
            ),
            ("episodes.record", self.episodes.record, limits::FLOORS),
        ] {
            if n > most {
                return bad(format!("{key}: must be at most {most}, got {n}"));
            }
        }
        if self.baselines.top_k == 0 {
            return bad("baselines.top_k: must be at least 1, got 0".into());
        }
        for (key, step) in [
            ("conformal.alpha_step", self.conformal.alpha_step),
            ("episodes.sweep_alpha_step", self.episodes.sweep_alpha_step),
        ] {
            if step.is_finite() && step > 0.0 && step < limits::ALPHA_STEP {
                return bad(format!(
                    "{key}: must be at least {} (a grid of {} points), got {step}",
                    limits::ALPHA_STEP,
                    (1.0 / limits::ALPHA_STEP).round() + 1.0
                ));
            }
        }
        if self.baselines.llm_timeout_s > limits::LLM_TIMEOUT_S {
            return bad(format!(
                "baselines.llm_timeout_s: must be at most {} s, got {}",
                limits::LLM_TIMEOUT_S,
                self.baselines.llm_timeout_s
            ));
        }
        if self.baselines.llm_max_failures_in_a_row == 0 {
            return bad("baselines.llm_max_failures_in_a_row: must be at least 1, got 0".into());
        }
        if !(self.baselines.llm_budget_s.is_finite() && self.baselines.llm_budget_s > 0.0) {
            return bad(format!(
                "baselines.llm_budget_s: must be a finite number of seconds > 0, got {}",
                self.baselines.llm_budget_s
            ));
        }
        if self.settings.is_empty() {
            return bad("settings: at least one setting is needed".into());
        }
        for &c in &self.conformal.methods {
            if !c.is_conformal() {
                return bad(format!(
                    "conformal.methods: {c} is a baseline, not a conformal method (expected {})",
                    Contender::names(Contender::conformal())
                ));
            }
        }
        if self.episodes.method.needs_llm() {
            return bad(format!(
                "episodes.method: {} forms its sets from the LLM server's answers, not from the \
                 scores, so episodes cannot run it (expected a conformal method, simple-set, \
                 no-help or top-k)",
                self.episodes.method
            ));
        }
        if self.conformal.by_detail_min_group == 0 {
            return bad("conformal.by_detail_min_group: a group needs at least one pair".into());
        }
        if self.conformal.by_detail_folds < 2 {
            return bad(format!(
                "conformal.by_detail_folds: the groups are chosen on held-out folds, so at least \
                 2 are needed, got {}",
                self.conformal.by_detail_folds
            ));
        }
        for method in self.conformal.parsed_methods() {
            let field = match method {
                Method::AskWhenUnsure { .. } => "conformal.ask_offer_alpha",
                _ => "conformal.raps_lambda",
            };
            method
                .validate()
                .map_err(|source| ExperimentError::Parameter { field, source })?;
        }
        agent::conformal::alpha_grid(self.conformal.alpha_step).map_err(|source| {
            ExperimentError::Parameter {
                field: "conformal.alpha_step",
                source,
            }
        })?;
        agent::conformal::alpha_grid(self.episodes.sweep_alpha_step).map_err(|source| {
            ExperimentError::Parameter {
                field: "episodes.sweep_alpha_step",
                source,
            }
        })?;
        if !(0.0..=1.0).contains(&self.episodes.alpha) {
            return bad(format!(
                "episodes.alpha: must be in [0, 1], got {}",
                self.episodes.alpha
            ));
        }
        // An infinite limit would be refused by every episode's drive, one failed episode at a
        // time: refused here, before any work, under the key the user wrote.
        if !(self.episodes.max_sim_time_s.is_finite() && self.episodes.max_sim_time_s > 0.0) {
            return bad(format!(
                "episodes.max_sim_time_s: must be a finite number of seconds > 0, got {}",
                self.episodes.max_sim_time_s
            ));
        }
        match self.physics.world().validate() {
            Ok(()) => {}
            Err(SimError::BadConfig {
                field,
                value,
                expected,
            }) => {
                let key = field.replacen("WorldConfig::", "physics.", 1);
                return bad(format!("{key}: expected {expected}, got {value}"));
            }
            Err(other) => return bad(format!("physics: {other}")),
        }
        // A drive that never arrives runs until this limit, step by step: bounded so that a
        // run's length can be read off its configuration.
        let steps = self.episodes.max_sim_time_s / self.physics.dt_s;
        if steps.is_finite() && steps > limits::DRIVE_STEPS {
            return bad(format!(
                "episodes.max_sim_time_s: a drive of up to {} s at physics.dt_s = {} s takes up \
                 to {steps:.0} steps; at most {} are allowed (the defaults take {:.0})",
                self.episodes.max_sim_time_s,
                self.physics.dt_s,
                limits::DRIVE_STEPS,
                EpisodesConfig::default().max_sim_time_s / WorldConfig::default().dt_s
            ));
        }
        if !(self.baselines.llm_timeout_s.is_finite() && self.baselines.llm_timeout_s > 0.0) {
            return bad(format!(
                "baselines.llm_timeout_s: must be a finite number of seconds > 0, got {}",
                self.baselines.llm_timeout_s
            ));
        }
        for (key, n) in [
            ("split.test_floors", self.split.test_floors),
            ("split.calibration_floors", self.split.calibration_floors),
        ] {
            if n == 0 {
                return bad(format!("{key}: must be at least 1, got 0"));
            }
        }
        if self.data.generate && self.data.houses == 0 {
            return bad("data.houses: must be at least 1 when data.generate is true, got 0".into());
        }
        if !(0.0..=1.0).contains(&self.user.error_rate) {
            return bad(format!(
                "user.error_rate: must be in [0, 1], got {}",
                self.user.error_rate
            ));
        }
        // Every room view of a floor is held at once, and the floors of every thread: past this
        // side the views of one large floor take gigabytes.
        if !(16..=limits::VIEW_PX).contains(&self.model.view_px) {
            return bad(format!(
                "model.view_px: must be 16 to {} pixels, got {}",
                limits::VIEW_PX,
                self.model.view_px
            ));
        }
        Ok(())
    }
}

/// The largest values a run can honour, for the knobs that set a size, a count of work or a
/// duration: each is far above what the paper's experiment uses, and far below what would
/// exhaust a machine's memory or run for days.
pub mod limits {
    /// Houses generated (`data.houses`; Matterport3D has 90).
    pub const HOUSES: usize = 10_000;
    /// Floors in a part of the split, and floors recorded.
    pub const FLOORS: usize = 100_000;
    /// Random re-splits of the coverage diagnostics (default 200).
    pub const RESPLITS: usize = 10_000;
    /// Rooms counted by a rule (`top_k`, RAPS's `k_reg`): more than any floor has.
    pub const ROOMS: usize = 10_000;
    /// Questions the agent may ask in one dialogue (default 3).
    pub const QUESTIONS: usize = 100;
    /// Objects a detailed description names (default 4).
    pub const OBJECTS: usize = 100;
    /// Episodes per test floor (default 4; 0 runs every instruction).
    pub const EPISODES: usize = 100_000;
    /// The finest alpha grid (1,001 points; the default step 0.01 has 101).
    pub const ALPHA_STEP: f64 = 0.001;
    /// One chat request, seconds.
    pub const LLM_TIMEOUT_S: f64 = 3600.0;
    /// Physics steps one drive may take (`episodes.max_sim_time_s / physics.dt_s`; the
    /// defaults take 10,800).
    pub const DRIVE_STEPS: f64 = 1_000_000.0;
    /// Side of a room view, pixels (default 224): 2048 px is 12 MiB a view.
    pub const VIEW_PX: u32 = 2048;
}

/// Sets every key of `top` in `base`, table by table: a table in both is merged, anything else
/// replaced.
fn overlay(base: &mut toml::Table, top: toml::Table) {
    for (key, value) in top {
        match (base.get_mut(&key), value) {
            (Some(toml::Value::Table(b)), toml::Value::Table(t)) => overlay(b, t),
            (_, value) => {
                base.insert(key, value);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use benchmark::describe::Wording;

    #[test]
    fn defaults_round_trip_through_toml() {
        let c = ExperimentConfig::default();
        let text = c.to_toml();
        let back = ExperimentConfig::from_toml(&text, "defaults").expect("valid");
        assert_eq!(back, c);
        assert!(text.contains("alpha_step = 0.01"), "{text}");
        assert!(text.contains("resplits = 200"), "{text}");
        assert_eq!(c.split.test_floors, 43);
        let mut off = c.clone();
        off.conformal.resplits = 0;
        let back = ExperimentConfig::from_toml(&off.to_toml(), "off").expect("valid");
        assert_eq!(back.conformal.resplits, 0);
        assert_ne!(off.fingerprint(), c.fingerprint());
    }

    #[test]
    fn partial_files_keep_defaults_and_bad_fields_are_named() {
        let c = ExperimentConfig::from_toml("seed = 7\n[episodes]\nalpha = 0.2\n", "x.toml")
            .expect("valid");
        assert_eq!(c.seed, 7);
        assert_eq!(c.episodes.alpha, 0.2);
        assert_eq!(c.conformal.alpha_step, 0.01);
        let err = ExperimentConfig::from_toml("[episodes]\nalpha = 2.0\n", "x.toml").unwrap_err();
        assert!(err.to_string().contains("episodes.alpha"), "{err}");
        let err = ExperimentConfig::from_toml("sed = 1\n", "x.toml").unwrap_err();
        assert!(err.to_string().contains("x.toml"), "{err}");
        let err = ExperimentConfig::from_toml("[conformal]\nmethods = [\"lacc\"]\n", "x.toml")
            .unwrap_err();
        assert!(err.to_string().contains("lacc"), "{err}");
    }

    #[test]
    fn partial_split_and_describe_tables_keep_defaults() {
        let c = ExperimentConfig::from_toml(
            "[split]\ntest_floors = 7\n[user.describe]\nsize_prob = 0.25\n",
            "x.toml",
        )
        .expect("partial tables are valid");
        assert_eq!(c.split.test_floors, 7);
        assert_eq!(c.split.calibration_floors, 43);
        assert_eq!(c.user.describe.size_prob, 0.25);
        assert_eq!(c.user.describe.vague_phrase_prob, 0.3);
        assert_eq!(c.user.describe.wording, Wording::Evaluation);
        let c = ExperimentConfig::from_toml(
            "settings = [\"floor-aware\", \"brief\"]\n[user.describe]\nwording = \"training\"\n",
            "x.toml",
        )
        .expect("the fourth setting and the training wording are valid");
        assert_eq!(c.settings, [Setting::FloorAware, Setting::Brief]);
        assert_eq!(c.user.describe.wording, Wording::Training);
        let err = ExperimentConfig::from_toml("settings = [\"floor\"]\n", "x.toml").unwrap_err();
        assert!(err.to_string().contains("floor-aware"), "{err}");
        let err = ExperimentConfig::from_toml("[split]\ntest_flors = 7\n", "x.toml").unwrap_err();
        assert!(err.to_string().contains("test_flors"), "{err}");
        let err = ExperimentConfig::from_toml("[split]\nseed = \"a\"\n", "x.toml").unwrap_err();
        assert!(err.to_string().contains("line 2"), "{err}");
    }

    #[test]
    fn a_file_over_the_quick_run_keeps_the_quick_values_it_does_not_set() {
        let quick = ExperimentConfig::quick();
        let c =
            ExperimentConfig::from_toml_over(&quick, "seed = 3\n[split]\ntest_floors = 2\n", "q")
                .expect("valid");
        assert_eq!(c.seed, 3);
        assert_eq!(c.split.test_floors, 2);
        assert_eq!(c.split.calibration_floors, quick.split.calibration_floors);
        assert_eq!(c.data.houses, quick.data.houses);
        assert_eq!(c.episodes.per_floor, quick.episodes.per_floor);
        let empty = ExperimentConfig::from_toml_over(&quick, "", "q").expect("valid");
        assert_eq!(empty, quick);
        let err = ExperimentConfig::from_toml_over(&quick, "[data]\nhouse = 1\n", "q").unwrap_err();
        assert!(err.to_string().contains("house"), "{err}");
    }

    #[test]
    fn values_every_floor_or_episode_would_refuse_are_refused_under_their_keys() {
        for (text, key) in [
            (
                "[episodes]\nmax_sim_time_s = inf\n",
                "episodes.max_sim_time_s",
            ),
            (
                "[episodes]\nmax_sim_time_s = -5.0\n",
                "episodes.max_sim_time_s",
            ),
            ("[model]\nview_px = 20000\n", "model.view_px"),
            ("[model]\nview_px = 8\n", "model.view_px"),
            ("[split]\ntest_floors = 0\n", "split.test_floors"),
            (
                "[split]\ncalibration_floors = 0\n",
                "split.calibration_floors",
            ),
            ("[data]\nhouses = 0\n", "data.houses"),
            (
                "[baselines]\nllm_timeout_s = 0.0\n",
                "baselines.llm_timeout_s",
            ),
            ("[physics]\ndt_s = 0.5\n", "physics.dt_s"),
            ("[physics]\ndt_s = nan\n", "physics.dt_s"),
            (
                "[physics]\nsolver_iterations = 0\n",
                "physics.solver_iterations",
            ),
            ("[physics]\npgs_iterations = 0\n", "physics.pgs_iterations"),
            ("[physics]\ndt_s = 1e-9\n", "physics.dt_s"),
            (
                "[physics]\nsolver_iterations = 1000000000\n",
                "physics.solver_iterations",
            ),
            (
                "[episodes]\nmax_sim_time_s = 1e9\n",
                "episodes.max_sim_time_s",
            ),
            ("[data]\nhouses = 1000000000000\n", "data.houses"),
            (
                "[user.describe]\nsize_prob = 1.5\n",
                "user.describe.size_prob",
            ),
            (
                "[user.describe]\nvague_phrase_prob = -0.1\n",
                "user.describe.vague_phrase_prob",
            ),
            ("[conformal]\nresplits = 1000000000\n", "conformal.resplits"),
            (
                "[conformal]\nalpha_step = 0.0000001\n",
                "conformal.alpha_step",
            ),
            (
                "[dialogue]\nmax_questions = 1000000\n",
                "dialogue.max_questions",
            ),
            ("[baselines]\ntop_k = 0\n", "baselines.top_k"),
            (
                "[baselines]\nllm_timeout_s = 1e300\n",
                "baselines.llm_timeout_s",
            ),
            (
                "[baselines]\nllm_budget_s = -1.0\n",
                "baselines.llm_budget_s",
            ),
            ("[model]\nview_px = 16384\n", "model.view_px"),
        ] {
            let err = ExperimentConfig::from_toml(text, "x.toml").unwrap_err();
            assert!(err.to_string().contains(key), "{text}: {err}");
        }
        // Real scans need no generated houses.
        ExperimentConfig::from_toml("[data]\nhouses = 0\ngenerate = false\n", "x.toml")
            .expect("valid");
    }

    #[test]
    fn the_physics_table_sets_the_drives_world_and_keeps_the_rest() {
        assert_eq!(
            ExperimentConfig::default().physics.world(),
            WorldConfig::default()
        );
        let c = ExperimentConfig::from_toml(
            "[physics]\ndt_s = 0.025\nsolver_iterations = 8\n",
            "x.toml",
        )
        .expect("valid");
        let w = c.physics.world();
        assert_eq!((w.dt_s, w.solver_iterations), (0.025, 8));
        let d = WorldConfig::default();
        assert_eq!(w.pgs_iterations, d.pgs_iterations);
        assert_eq!(w.band_max_m, d.band_max_m);
        assert_ne!(c.fingerprint(), ExperimentConfig::default().fingerprint());
        let err = ExperimentConfig::from_toml("[physics]\ndt_s = 0.5\n", "x.toml").unwrap_err();
        assert!(
            err.to_string()
                .contains("physics.dt_s: expected a time step in [0.0001, 0.1] seconds, got 0.5"),
            "{err}"
        );
    }

    #[test]
    fn differences_name_the_settings_that_change_results() {
        let a = ExperimentConfig::default();
        let mut b = a.clone();
        assert!(a.differences(&b).is_empty());
        b.seed = 9;
        b.episodes.alpha = 0.2;
        b.episodes.record = 3;
        assert_eq!(
            a.differences(&b),
            [
                "episodes.alpha: 0.1 here, 0.2 there",
                "seed: 0 here, 9 there"
            ]
        );
    }

    #[test]
    fn fingerprint_ignores_recording_only() {
        let a = ExperimentConfig::default();
        let mut b = a.clone();
        b.episodes.record = 3;
        assert_eq!(a.fingerprint(), b.fingerprint());
        b.seed = 1;
        assert_ne!(a.fingerprint(), b.fingerprint());
    }
}
