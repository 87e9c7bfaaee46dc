//! `swpc episode`: one episode on one floor, its outcome printed as JSON.

use std::path::PathBuf;

use agent::episode::{
    DriveContext, EpisodeConfig, FloorScene, Person, SetRule, grid_config, load_wheelchair,
    run_episode_with,
};
use agent::instruct::RuleParser;
use anyhow::{Context, Result, bail};
use clap::Args;
use experiment::results::CalibrationFile;
use experiment::{ExperimentConfig, runner};
use sim::WorldConfig;

use super::args::{MethodName, ModelArgs, SceneArgs, SettingName};
use super::experiment::open_scorer;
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
    /// The seed of the simulated user.
    #[arg(long, default_value_t = 0, value_parser = super::args::whole::<u64>)]
    pub seed: u64,
    /// The error rate of the conformal set, in [0, 1].
    #[arg(long, default_value_t = 0.1, value_parser = super::args::alpha)]
    pub alpha: f64,
    /// The conformal method (with the experiment's RAPS parameters); the paper's rule by
    /// default.
    #[arg(long, value_enum, default_value_t = MethodName::LacPlus1)]
    pub method: MethodName,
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
    /// Simulated time the drive may take, seconds (> 0).
    #[arg(
        long,
        default_value_t = 180.0,
        value_parser = super::args::positive_seconds
    )]
    pub max_sim_time_s: f64,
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

/// Runs `swpc episode`.
pub fn run(args: EpisodeArgs) -> Result<()> {
    let setting = args.setting.into();
    let mut config = ExperimentConfig::default();
    config.model.manifest = args.model.manifest();
    // Named first: the default calibration is found beside the manifest.
    if !resolve(&config.model.manifest).is_file() {
        bail!("--model {}: no such file", config.model.manifest.display());
    }
    let method = config.conformal.method(args.method.name())?;
    // The scene first: a wrong --scene, --level or --target is named before anything else.
    let (dataset, id) = super::open_one_scan(&args.scene.scene, args.scene.level)?;
    let scene = FloorScene::load(&dataset, &id, &runner::view_config(&config))?;
    let Some(room) = scene.position_of(args.target) else {
        let regions: Vec<usize> = scene.floor.regions.iter().map(|r| r.index).collect();
        bail!(
            "--target {}: region {} is not on {id} (its regions: {regions:?})",
            args.target,
            args.target
        );
    };
    let calibration_path = args.calibration.clone().unwrap_or_else(|| {
        let manifest = args.model.manifest();
        manifest
            .parent()
            .unwrap_or(std::path::Path::new("."))
            .join("calibration.json")
    });
    let text = std::fs::read_to_string(&calibration_path).with_context(|| {
        format!(
            "reading the calibration {} (run `swpc experiment` and pass --calibration \
             runs/experiment/calibration.json)",
            calibration_path.display()
        )
    })?;
    let calibration: CalibrationFile = serde_json::from_str(&text)
        .with_context(|| format!("parsing the calibration {}", calibration_path.display()))?;
    let predictor = calibration
        .calibration(method)
        .with_context(|| format!("--calibration {}", calibration_path.display()))?
        .predictor(args.alpha)?;
    let scorer = open_scorer(&config)?;
    let ep = EpisodeConfig {
        seed: args.seed,
        drive: !args.no_drive,
        max_sim_time_s: args.max_sim_time_s,
        urdf: resolve(&EpisodeConfig::default().urdf),
        ..EpisodeConfig::default()
    };
    let world = WorldConfig::default();
    let grid = scene.grid(&world, &grid_config())?;
    let chair = load_wheelchair(&ep)?;
    let ctx = DriveContext {
        grid: &grid,
        chair: &chair,
        world: &world,
        drives: None,
    };
    let mut sink = record::open_sinks(args.rrd.as_deref(), args.mcap.as_deref())?;
    let rule = SetRule {
        predictor: &predictor,
        alpha: args.alpha,
    };
    // The person: the simulated one, who means `--target`, or one at the keyboard.
    let mut simulated;
    let mut typing;
    let map;
    let person = match args.user {
        UserKind::Simulated => {
            simulated = scene.person(room, setting, &ep.user, ep.seed);
            Person {
                user: &mut simulated,
                map: None,
            }
        }
        UserKind::Terminal => {
            typing = TerminalUser::new(std::io::stdin().lock(), std::io::stderr());
            map = LetteredMap::new(args.map_dir.clone());
            Person {
                user: &mut typing,
                map: Some(&map),
            }
        }
    };
    let outcome = run_episode_with(
        &scene,
        args.target,
        setting,
        person,
        &scorer,
        &RuleParser,
        rule,
        Some(&ctx),
        &ep,
        sink.as_mut(),
    )?;
    sink.finish()?;
    super::println(&serde_json::to_string_pretty(&outcome)?)
}
