//! The embodied episodes of the experiment: how its configuration becomes the episodes'
//! setup and set rules (shared with `swpc episode`, so that an episode run alone is built as
//! the experiment builds it), which episodes each test floor runs, the embodied sweep's
//! rules, and the step of a shard that runs a floor's sweep and episodes.

use std::collections::BTreeSet;
use std::path::Path;
use std::sync::Mutex;

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

use agent::dialogue::Strategy;
use agent::instruct::RuleParser;
use benchmark::episode::sweep::{SweepInstruction, SweepRule, SweepWork};
use benchmark::episode::{
    Agent, EpisodeConfig, EpisodeKey, EpisodeSetup, FloorEpisodes, FloorScene, SetFn, SetRule,
};
use benchmark::seed::stable_hash;
use episode_events::{EpisodeSink, NullSink};

use crate::ExperimentError;
use crate::calibrated::CalibratedRule;
use crate::config::ExperimentConfig;
use crate::contender::Contender;
use crate::journal::FloorKey;
use crate::journal::{
    FloorRecord, InstructionRow, JsonlWriter, SweepPointRecord, SweepRecord, SweepRuleRecord,
};
use crate::report::CalibrationFile;
use crate::runner::{RunEnv, lock};

/// The episodes' configuration from the experiment's: its seed, `[user]`, `[dialogue]`,
/// `[episodes]` and `[physics]`.
pub fn episode_config(config: &ExperimentConfig) -> EpisodeConfig {
    EpisodeConfig {
        seed: config.seed,
        user: config.user.clone(),
        dialogue: config.dialogue.clone(),
        drive: true,
        max_sim_time_s: config.episodes.max_sim_time_s,
        urdf: config.episodes.urdf.clone(),
        world: config.physics.world(),
        ..EpisodeConfig::default()
    }
}

/// The setup of episodes as `config` describes them ([`episode_config`]), with `adjust`'s
/// changes on top (`swpc episode`'s flags), the chair loaded once.
///
/// # Errors
///
/// [`ExperimentError::Episode`] when the chair's URDF does not load.
pub fn setup(
    config: &ExperimentConfig,
    adjust: impl FnOnce(&mut EpisodeConfig),
) -> Result<EpisodeSetup, ExperimentError> {
    let mut c = episode_config(config);
    adjust(&mut c);
    Ok(EpisodeSetup::new(c)?)
}

/// The error rate of the episodes' set rule: `episodes.alpha` for a rule swept over alpha,
/// none for No Help and top-k.
pub fn episode_alpha(config: &ExperimentConfig) -> Option<f64> {
    config
        .episodes
        .method
        .swept()
        .then_some(config.episodes.alpha)
}

/// The set rule of `contender` at `alpha`: a conformal method calibrated by `calibration`
/// (every setting pooled, or by the detail of the description: the agent is not told the
/// setting), or a baseline.
///
/// # Errors
///
/// [`ExperimentError::Config`] for Prompt Set and Binary Set, whose sets come from the LLM
/// server's answer to each instruction and are not formed from the scores; calibration errors.
pub fn set_of(
    config: &ExperimentConfig,
    calibration: &CalibrationFile,
    contender: Contender,
    alpha: f64,
) -> Result<SetFn, ExperimentError> {
    match CalibratedRule::of(config, calibration, contender)? {
        Some(rule) => Ok(rule.set_fn(alpha)?),
        None => baseline_set(config, contender, alpha),
    }
}

/// The set rule of a baseline at `alpha` (used by Simple Set alone).
fn baseline_set(
    config: &ExperimentConfig,
    contender: Contender,
    alpha: f64,
) -> Result<SetFn, ExperimentError> {
    match contender {
        Contender::SimpleSet => Ok(SetFn::SimpleSet(alpha)),
        Contender::NoHelp => Ok(SetFn::NoHelp),
        Contender::TopK => Ok(SetFn::TopK(config.baselines.top_k)),
        c => Err(ExperimentError::Config(format!(
            "{c}: its sets come from the LLM server's answer to each instruction, not from the              scores, so episodes cannot run it; episodes run the conformal methods ({}) and the              baselines simple-set, no-help and top-k",
            Contender::names(Contender::conformal())
        ))),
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

/// What the episodes of the test floors share.
pub(crate) struct EpisodeStep<'a> {
    pub(crate) config: &'a ExperimentConfig,
    pub(crate) env: &'a RunEnv<'a>,
    pub(crate) out: &'a Path,
    /// The run's episodes: their configuration and the chair.
    pub(crate) setup: &'a EpisodeSetup,
    /// The episodes' set rule: one for every episode, as the agent is not told the setting.
    pub(crate) set: &'a SetFn,
    /// The floors whose first episode is recorded.
    pub(crate) recorded: BTreeSet<FloorKey>,
    pub(crate) writer: Mutex<JsonlWriter>,
    pub(crate) sweep_writer: Mutex<JsonlWriter>,
}

/// What one test floor ran in this call.
#[derive(Debug, Default)]
pub(crate) struct FloorRun {
    /// Episodes run.
    pub(crate) episodes: usize,
    /// The sweep's work, when it ran.
    pub(crate) sweep: Option<SweepWork>,
}

impl EpisodeStep<'_> {
    fn rule(&self) -> SetRule<'_> {
        SetRule {
            name: self.config.episodes.method.name(),
            alpha: episode_alpha(self.config),
            set: self.set,
        }
    }

    /// Runs the embodied sweep of one loaded floor (when `sweep` gives its rules) and then its
    /// episodes `keys`, with one cache of drives for both; appends the sweep's record and each
    /// episode's outcome as they end (a failed sweep or episode is a record too).
    pub(crate) fn run_floor(
        &self,
        scene: &FloorScene,
        rec: &FloorRecord,
        keys: &[EpisodeKey],
        sweep: Option<&[SweepRule]>,
    ) -> Result<FloorRun, ExperimentError> {
        let key = &rec.floor;
        // One set of the floor's episodes for the sweep and the episodes: they share its drives.
        let floor = self.setup.floor(scene);
        let agent = Agent {
            scorer: self.env.scorer,
            parser: &RuleParser,
        };
        let mut ran = FloorRun::default();
        if let Some(rules) = sweep {
            let result = match &floor {
                Ok(floor) => self.sweep_floor(floor, agent, rec, rules),
                Err(e) => Err(agent::error_chain(e)),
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
        let rule = self.rule();
        for (i, k) in keys.iter().enumerate() {
            let outcome = match &floor {
                Ok(floor) => {
                    let mut sink: Box<dyn EpisodeSink> = match self.env.sinks {
                        Some(open) if i == 0 && self.recorded.contains(key) => {
                            open(&self.out.join("recordings").join(k.file_stem()))?
                        }
                        _ => Box::new(NullSink),
                    };
                    let r = floor.run(k, agent, rule, None, sink.as_mut());
                    let r = match r {
                        Ok(o) => sink.finish().map(|()| o).map_err(Into::into),
                        Err(e) => Err(e),
                    };
                    r.unwrap_or_else(|e| self.setup.failed(k, rule, &e))
                }
                Err(e) => self.setup.failed(k, rule, e),
            };
            lock(&self.writer)?.append(&outcome)?;
            ran.episodes += 1;
        }
        Ok(ran)
    }

    /// The embodied sweep of one floor as its record, or why it could not run.
    fn sweep_floor(
        &self,
        floor: &FloorEpisodes<'_>,
        agent: Agent<'_>,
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
        let swept = floor
            .sweep(agent, &instructions, rules)
            .map_err(|e| agent::error_chain(&e))?;
        Ok(SweepRecord {
            floor: rec.floor.clone(),
            rules: rules
                .iter()
                .zip(swept.tallies)
                .map(|(rule, tallies)| SweepRuleRecord {
                    method: rule.name.clone(),
                    strategy: rule.strategy,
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
/// sweep grid (calibrated as the agent is: on every setting pooled, or by the detail of the
/// description), Simple Set on the same grid, No Help and top-k.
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
    for (contender, _) in config.conformal.contenders() {
        let rule = CalibratedRule::of(config, calibration, contender)?.ok_or_else(|| {
            ExperimentError::Config(format!("{contender} is not a conformal method"))
        })?;
        let points = alphas
            .iter()
            .map(|&a| Ok((Some(a), rule.set_fn(a)?)))
            .collect::<Result<Vec<_>, ExperimentError>>()?;
        rules.push(SweepRule {
            name: contender.name().to_string(),
            points,
            strategy: None,
        });
    }
    // The other dialogue strategy beside the configured one, for the paper's rule at the
    // episodes' alpha: the same instructions, sets and person, asked the other way.
    let paper = Contender::LacPlus1;
    if let Some(method) = paper.method(&config.conformal) {
        let other = match config.dialogue.strategy {
            Strategy::Narrow => Strategy::ReadAll,
            Strategy::ReadAll => Strategy::Narrow,
        };
        let alpha = config.episodes.alpha;
        rules.push(SweepRule {
            name: paper.name().to_string(),
            points: vec![(
                Some(alpha),
                SetFn::Conformal(calibration.calibration(method)?.predictor(alpha)?),
            )],
            strategy: Some(other),
        });
    }
    rules.push(SweepRule {
        strategy: None,
        name: Contender::SimpleSet.name().into(),
        points: alphas
            .iter()
            .map(|&a| (Some(a), SetFn::SimpleSet(a)))
            .collect(),
    });
    for c in [Contender::NoHelp, Contender::TopK] {
        rules.push(SweepRule {
            name: c.name().into(),
            points: vec![(None, baseline_set(config, c, 0.0)?)],
            strategy: None,
        });
    }
    Ok(rules)
}
