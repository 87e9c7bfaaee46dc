//! Episodes are built in one place: an [`EpisodeSetup`] holds what every episode of a run
//! shares (its configuration and the chair, loaded once), and [`EpisodeSetup::floor`] gives
//! the [`FloorEpisodes`] of one loaded floor (its grid and its kept drives), which run the
//! floor's episodes and its sweep. `swpc episode` and `swpc experiment` both go through here,
//! so that an episode run alone is built exactly as the experiment builds it.

use sim::{OccupancyGrid, WheelchairModel};

use episode_events::EpisodeSink;

use super::EpisodeError;
use super::drives::DriveCache;
use super::outcome::{EpisodeKey, EpisodeOutcome};
use super::rule::SetRule;
use super::run::{
    Agent, DriveContext, EpisodeConfig, Person, failed_outcome, load_wheelchair, run_one,
};
use super::scene::FloorScene;
use super::sweep::{FloorSweep, SweepInstruction, SweepRule, sweep_floor};

/// What every episode of a run shares: how episodes run and the wheelchair they drive.
#[derive(Debug)]
pub struct EpisodeSetup {
    config: EpisodeConfig,
    /// The chair, when episodes drive.
    chair: Option<WheelchairModel>,
}

impl EpisodeSetup {
    /// The setup of `config`, with its chair loaded from `config.urdf` when episodes drive.
    ///
    /// # Errors
    ///
    /// [`EpisodeError::Wheelchair`] naming the URDF when the chair does not load.
    pub fn new(config: EpisodeConfig) -> Result<EpisodeSetup, EpisodeError> {
        let chair = if config.drive {
            Some(load_wheelchair(&config)?)
        } else {
            None
        };
        Ok(EpisodeSetup { config, chair })
    }

    /// How the episodes run.
    pub fn config(&self) -> &EpisodeConfig {
        &self.config
    }

    /// The episodes of one loaded floor, whose drives are kept and shared by every episode and
    /// sweep run through it (an episode from a kept drive equals the episode run from scratch).
    ///
    /// # Errors
    ///
    /// [`EpisodeError::Sim`] when the floor's occupancy grid cannot be built.
    pub fn floor<'a>(&'a self, scene: &'a FloorScene) -> Result<FloorEpisodes<'a>, EpisodeError> {
        self.floor_with(scene, Some(DriveCache::new()))
    }

    /// The episodes of one loaded floor, each drive simulated from scratch: what kept drives
    /// are measured against.
    ///
    /// # Errors
    ///
    /// As [`EpisodeSetup::floor`].
    pub fn floor_from_scratch<'a>(
        &'a self,
        scene: &'a FloorScene,
    ) -> Result<FloorEpisodes<'a>, EpisodeError> {
        self.floor_with(scene, None)
    }

    fn floor_with<'a>(
        &'a self,
        scene: &'a FloorScene,
        drives: Option<DriveCache>,
    ) -> Result<FloorEpisodes<'a>, EpisodeError> {
        let grid = match self.chair {
            Some(_) => Some(scene.grid(&self.config.world, &self.config.grid)?),
            None => None,
        };
        Ok(FloorEpisodes {
            setup: self,
            scene,
            grid,
            drives,
        })
    }

    /// The record of an episode that could not run (a batch records it and goes on).
    pub fn failed(&self, key: &EpisodeKey, rule: SetRule<'_>, e: &EpisodeError) -> EpisodeOutcome {
        failed_outcome(key, &self.config, rule, e)
    }
}

/// The episodes of one floor: its grid and its kept drives, built once.
pub struct FloorEpisodes<'a> {
    setup: &'a EpisodeSetup,
    scene: &'a FloorScene,
    /// The floor's occupancy grid, when episodes drive.
    grid: Option<OccupancyGrid>,
    /// The drives kept for later episodes (`None`: every drive is simulated from scratch).
    drives: Option<DriveCache>,
}

impl std::fmt::Debug for FloorEpisodes<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FloorEpisodes")
            .field("floor", &self.scene.id)
            .finish_non_exhaustive()
    }
}

impl FloorEpisodes<'_> {
    /// The floor.
    pub fn scene(&self) -> &FloorScene {
        self.scene
    }

    /// The floor's occupancy grid, when episodes drive.
    pub fn grid(&self) -> Option<&OccupancyGrid> {
        self.grid.as_ref()
    }

    /// The floor's kept drives (`None` when every drive runs from scratch).
    pub fn drives(&self) -> Option<&DriveCache> {
        self.drives.as_ref()
    }

    fn context(&self) -> Option<DriveContext<'_>> {
        Some(DriveContext {
            grid: self.grid.as_ref()?,
            chair: self.setup.chair.as_ref()?,
            world: &self.setup.config.world,
            drives: self.drives.as_ref(),
        })
    }

    /// Runs the episode `key` of this floor: `person` (the simulated person who means
    /// `key.target` and speaks at `key.setting` when `None`) gives the instruction, the agent
    /// decides with `rule`, and, when episodes drive, the chair drives to the chosen room.
    /// `key.target` is the room the person means, which only the outcome's figures use; the
    /// agent learns it only from what the person says. Events go to `sink`. A task that fails
    /// is data in the outcome.
    ///
    /// # Errors
    ///
    /// [`EpisodeError`] when the episode could not run at all: the key names another floor or
    /// no room of this one, scoring fails, the chair cannot be placed, a recorder fails.
    pub fn run(
        &self,
        key: &EpisodeKey,
        agent: Agent<'_>,
        rule: SetRule<'_>,
        person: Option<Person<'_>>,
        sink: &mut dyn EpisodeSink,
    ) -> Result<EpisodeOutcome, EpisodeError> {
        let id = &self.scene.id;
        if key.scan != id.scan_id || key.level != id.level {
            return Err(EpisodeError::Floor {
                floor: id.to_string(),
                message: format!(
                    "episode {} is of another floor ({} level {})",
                    key.file_stem(),
                    key.scan,
                    key.level
                ),
            });
        }
        run_one(
            self.scene,
            self.context().as_ref(),
            &self.setup.config,
            key,
            (agent, rule, person),
            sink,
        )
    }

    /// The embodied sweep of this floor: every instruction under every rule at every point,
    /// through the dialogue with the simulated person and the drive (with this floor's kept
    /// drives). A dialogue or a drive that cannot run is counted as an error episode, and the
    /// sweep goes on.
    ///
    /// # Errors
    ///
    /// [`EpisodeError`] when episodes do not drive, a target is not a room of the floor, or
    /// scoring the person's answers fails.
    pub fn sweep(
        &self,
        agent: Agent<'_>,
        instructions: &[SweepInstruction<'_>],
        rules: &[SweepRule],
    ) -> Result<FloorSweep, EpisodeError> {
        let ctx = self.context().ok_or_else(|| EpisodeError::Floor {
            floor: self.scene.id.to_string(),
            message: "the embodied sweep drives, and these episodes do not".into(),
        })?;
        sweep_floor(
            self.scene,
            &ctx,
            agent,
            instructions,
            rules,
            &self.setup.config,
        )
    }
}
