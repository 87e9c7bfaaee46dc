//! `swpc episode`: one episode on one floor, its outcome printed as JSON.

use std::path::PathBuf;

use agent::describe::Setting;
use agent::episode::{DriveContext, EpisodeConfig, FloorScene, SetRule, grid_config, run_episode};
use agent::instruct::RuleParser;
use anyhow::{Context, Result, bail};
use clap::Args;
use experiment::results::CalibrationFile;
use experiment::{ExperimentConfig, runner};
use sim::{WheelchairConfig, WheelchairModel, WorldConfig};

use super::experiment::{open_scorer, resolve};

/// Arguments of `swpc episode`.
#[derive(Debug, Args)]
pub struct EpisodeArgs {
    /// A scan folder (or a folder holding one scan).
    #[arg(long)]
    pub scene: PathBuf,
    /// The level (floor) of the scan.
    #[arg(long)]
    pub level: usize,
    /// The intended room's region index.
    #[arg(long)]
    pub target: usize,
    /// The instruction's level of detail: detailed, brief or ambiguous.
    #[arg(long, default_value = "ambiguous")]
    pub setting: String,
    /// The seed of the simulated user.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// The error rate of the conformal set.
    #[arg(long, default_value_t = 0.1)]
    pub alpha: f64,
    /// The conformal method: lac, lac-plus1, aps or raps.
    #[arg(long, default_value = "lac")]
    pub method: String,
    /// The calibration scores (`calibration.json` of `swpc experiment`).
    #[arg(long, default_value = "runs/experiment/calibration.json")]
    pub calibration: PathBuf,
    /// The model manifest. Default: the bundled room-CLIP model.
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Decide and talk only; do not drive.
    #[arg(long)]
    pub no_drive: bool,
    /// Simulated time the drive may take, seconds.
    #[arg(long, default_value_t = 180.0)]
    pub max_sim_time_s: f64,
    /// Write a Rerun recording here.
    #[arg(long)]
    pub rrd: Option<PathBuf>,
    /// Write an MCAP recording here.
    #[arg(long)]
    pub mcap: Option<PathBuf>,
}

/// Runs `swpc episode`.
pub fn run(args: EpisodeArgs) -> Result<()> {
    let setting = Setting::from_name(&args.setting).with_context(|| {
        format!(
            "--setting {:?}: expected detailed, brief or ambiguous",
            args.setting
        )
    })?;
    let mut config = ExperimentConfig::default();
    if let Some(m) = &args.model {
        config.model.manifest = m.clone();
    }
    let method = config.conformal.method(&args.method)?;
    let text = std::fs::read_to_string(&args.calibration).with_context(|| {
        format!(
            "reading the calibration {} (run `swpc experiment` first, or pass --calibration)",
            args.calibration.display()
        )
    })?;
    let calibration: CalibrationFile = serde_json::from_str(&text)
        .with_context(|| format!("parsing {}", args.calibration.display()))?;
    let predictor = calibration
        .calibration(setting, method)?
        .predictor(args.alpha)?;
    let (dataset, id) = super::open_one_scan(&args.scene, args.level)?;
    let scene = FloorScene::load(&dataset, &id, &runner::view_config(&config))?;
    if scene.position_of(args.target).is_none() {
        let regions: Vec<usize> = scene.floor.regions.iter().map(|r| r.index).collect();
        bail!(
            "region {} is not on {id} (its regions: {regions:?})",
            args.target
        );
    }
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
    let chair = WheelchairModel::from_file(&ep.urdf, &WheelchairConfig::default())
        .with_context(|| format!("loading the wheelchair {}", ep.urdf.display()))?;
    let ctx = DriveContext {
        grid: &grid,
        chair: &chair,
        world: &world,
    };
    let mut sink = record::open_sinks(args.rrd.as_deref(), args.mcap.as_deref())?;
    let rule = SetRule {
        predictor: &predictor,
        alpha: args.alpha,
    };
    let outcome = run_episode(
        &scene,
        args.target,
        setting,
        &scorer,
        &RuleParser,
        rule,
        Some(&ctx),
        &ep,
        sink.as_mut(),
    )?;
    sink.finish()?;
    println!("{}", serde_json::to_string_pretty(&outcome)?);
    Ok(())
}
