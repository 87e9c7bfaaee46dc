//! `swpc episode`: one episode on one floor, its outcome printed as JSON. The episode is built
//! as the experiment builds its episodes (`experiment::episodes::setup`), from the same
//! configuration: `--config FILE` honours every table the experiment honours, and the flags
//! change it on top.

use std::path::PathBuf;

use agent::instruct::RuleParser;
use anyhow::{Context, Result, bail};
use benchmark::episode::{Agent, EpisodeKey, FloorScene, Person, SetRule};
use clap::Args;
use experiment::ExperimentConfig;
use experiment::episodes::{self, episode_alpha, set_of};
use experiment::report::CalibrationFile;
use experiment::scoring::view_config;

use super::args::{MethodArg, ModelArgs, SceneArgs, SettingName};
use super::resolve;
use super::terminal::{LetteredMap, TerminalUser};

/// Who answers the agent (`--user`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum UserKind {
    /// The simulated person, who means `--target` and answers from the agent's words.
    Simulated,
    /// A person at the keyboard: the instruction and the answers are typed on standard input,
    /// the agent's questions appear on standard error; `map` shows the options on the floor map.
    Terminal,
}

/// Arguments of `swpc episode`.
#[derive(Debug, Args)]
pub struct EpisodeArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// The intended room's region index.
    #[arg(long, value_parser = super::args::whole::<usize>)]
    pub target: usize,
    /// The level of detail of the simulated person's instruction (the agent is not told it: its
    /// calibration pools every setting).
    #[arg(long, value_enum, default_value_t = SettingName::Ambiguous)]
    pub setting: SettingName,
    /// A TOML file of `swpc experiment`'s knobs (`swpc experiment --print-config`): the
    /// episode honours its seed and its `[user]`, `[dialogue]`, `[episodes]`, `[physics]`,
    /// `[conformal]`, `[baselines]` and `[model]` tables, as the experiment's episodes do.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// The seed of the simulated user (default: the configuration's, 0).
    #[arg(long, value_parser = super::args::whole::<u64>)]
    pub seed: Option<u64>,
    /// The error rate of the set rule, in [0, 1] (default: the configuration's
    /// `episodes.alpha`, 0.1).
    #[arg(long, value_parser = super::args::alpha)]
    pub alpha: Option<f64>,
    /// The set rule: a conformal method (with the configuration's parameters) or a baseline
    /// (default: the configuration's `episodes.method`, the paper's rule).
    #[arg(long, value_enum)]
    pub method: Option<MethodArg>,
    /// The calibration scores (`calibration.json` of `swpc experiment`). Default: the
    /// `calibration.json` beside the model's manifest (the bundled model ships one, computed by
    /// `swpc experiment` on its calibration floors).
    #[arg(long)]
    pub calibration: Option<PathBuf>,
    #[command(flatten)]
    pub model: ModelArgs,
    /// Decide and talk only; do not drive.
    #[arg(long)]
    pub no_drive: bool,
    /// Simulated time the drive may take, seconds, > 0 (default: the configuration's
    /// `episodes.max_sim_time_s`, 180).
    #[arg(long, value_parser = super::args::positive_seconds)]
    pub max_sim_time_s: Option<f64>,
    /// Write a Rerun recording here.
    #[arg(long)]
    pub rrd: Option<PathBuf>,
    /// Write an MCAP recording here.
    #[arg(long)]
    pub mcap: Option<PathBuf>,
    /// Who answers the agent's questions. With `terminal`, `--target` is the room the person
    /// at the keyboard means (the outcome's success is measured against it; the agent never
    /// sees it) and `--setting` is not used.
    #[arg(long, value_enum, default_value_t = UserKind::Simulated)]
    pub user: UserKind,
    /// Where the lettered floor maps go when the person at the keyboard types `map`.
    #[arg(long, default_value = "runs/episode-maps")]
    pub map_dir: PathBuf,
}

/// The experiment's configuration of the episode: `--config` (or the defaults) with the flags
/// on top.
fn config_of(args: &EpisodeArgs) -> Result<ExperimentConfig> {
    let mut config = match &args.config {
        Some(p) => {
            ExperimentConfig::read(p).with_context(|| format!("--config {}", p.display()))?
        }
        None => ExperimentConfig::default(),
    };
    if args.model.model.is_some() || args.config.is_none() {
        config.model.manifest = args.model.manifest();
    }
    if let Some(seed) = args.seed {
        config.seed = seed;
    }
    if let Some(alpha) = args.alpha {
        config.episodes.alpha = alpha;
    }
    if let Some(m) = args.method {
        config.episodes.method = m.0;
    }
    if let Some(t) = args.max_sim_time_s {
        config.episodes.max_sim_time_s = t;
    }
    config.episodes.urdf = resolve(&config.episodes.urdf);
    config.validate()?;
    Ok(config)
}

/// Runs `swpc episode`.
pub fn run(args: EpisodeArgs) -> Result<()> {
    let setting = args.setting.into();
    let config = config_of(&args)?;
    let manifest = resolve(&config.model.manifest);
    // Named first: the default calibration is found beside the manifest.
    super::check_input(
        &format!("--model {}", config.model.manifest.display()),
        &manifest,
    )?;
    if manifest.is_dir() {
        bail!(
            "--model {}: a folder, not a model manifest (model.toml)",
            config.model.manifest.display()
        );
    }
    // The scene first: a wrong --scene, --level or --target is named before anything else.
    let (dataset, id) = super::open_one_scan(&args.scene.scene, args.scene.level)?;
    let scene = FloorScene::load(&dataset, &id, &view_config(&config))?;
    if scene.position_of(args.target).is_none() {
        let regions: Vec<usize> = scene.floor.regions.iter().map(|r| r.index).collect();
        bail!(
            "--target {}: region {} is not on {id} (its regions: {regions:?})",
            args.target,
            args.target
        );
    }
    let method = config.episodes.method;
    let calibration = if method.is_conformal() {
        let path = args.calibration.clone().unwrap_or_else(|| {
            manifest
                .parent()
                .unwrap_or(std::path::Path::new("."))
                .join("calibration.json")
        });
        let text = experiment::layout::read_text(&path).with_context(|| {
            format!(
                "reading the calibration {} (run `swpc experiment` and pass --calibration \
                 runs/experiment/calibration.json)",
                path.display()
            )
        })?;
        serde_json::from_str(&text)
            .with_context(|| format!("parsing the calibration {}", path.display()))?
    } else {
        CalibrationFile::default()
    };
    let set =
        set_of(&config, &calibration, method, config.episodes.alpha).with_context(
            || match &args.calibration {
                Some(p) => format!("--method {method}, --calibration {}", p.display()),
                None => format!("--method {method}"),
            },
        )?;
    let scorer = super::open_scorer(&config.model.manifest, config.scorer_config())?;
    let setup = episodes::setup(&config, |ep| ep.drive = !args.no_drive)?;
    let floor = setup.floor(&scene)?;
    let mut sink = record::open_sinks(args.rrd.as_deref(), args.mcap.as_deref())?;
    let rule = SetRule {
        name: method.name(),
        alpha: episode_alpha(&config),
        set: &set,
    };
    let key = EpisodeKey {
        scan: id.scan_id.clone(),
        level: id.level,
        target: args.target,
        setting,
    };
    let agent = Agent {
        scorer: &scorer,
        parser: &RuleParser,
    };
    // The person: the simulated one, who means `--target`, or one at the keyboard.
    let mut typing;
    let map;
    let person = match args.user {
        UserKind::Simulated => None,
        UserKind::Terminal => {
            typing = TerminalUser::new(std::io::stdin().lock(), std::io::stderr());
            map = LetteredMap::new(args.map_dir.clone());
            Some(Person {
                user: &mut typing,
                map: Some(&map),
            })
        }
    };
    let outcome = floor.run(&key, agent, rule, person, sink.as_mut())?;
    sink.finish()?;
    super::println(&serde_json::to_string_pretty(&outcome)?)
}
