//! One episode: the simulated user's instruction, the clarification dialogue, the plan and the
//! drive of the wheelchair into the chosen room, and its outcome.
//!
//! A [`FloorScene`] is loaded once per floor (rooms, facts, meshes, rendered views) and shared
//! by the floor's episodes. Episodes are built in one place: an [`EpisodeSetup`] (the run's
//! configuration and chair) gives the [`FloorEpisodes`] of a floor, which run its episodes
//! ([`FloorEpisodes::run`]) and its sweep ([`FloorEpisodes::sweep`]). The chair starts at a deterministic free
//! cell ([`FloorScene::start_pose`]: in the entryway or hallway nearest the level's centre,
//! parked where the chair's footprint can leave from), so an
//! episode depends only on the floor, the target room, the setting and the seed.

mod drives;
mod outcome;
mod rule;
mod run;
mod scene;
mod setup;
pub mod sweep;

pub use drives::{
    ContactPlace, DOORWAY_REACH_M, DriveCache, DriveStats, SurveyDrive, contact_place,
    drive_config, survey_floor,
};
pub use outcome::{EpisodeKey, EpisodeOutcome, FailureReason, spl};
pub use rule::{SetFn, SetRule};
pub use run::{Agent, EpisodeConfig, OptionsMap, Person};
pub use scene::{FloorScene, START_HEADINGS};
pub use setup::{EpisodeSetup, FloorEpisodes};

/// Why an episode could not run (as opposed to a task that failed, which is an outcome).
#[derive(Debug, thiserror::Error)]
pub enum EpisodeError {
    /// The floor is not usable for an episode (no rooms, no free cell to start from, a
    /// region that is not on it).
    #[error("floor {floor}: {message}")]
    Floor {
        /// The floor.
        floor: String,
        /// What is wrong.
        message: String,
    },
    /// The floor's files could not be read.
    #[error("floor {floor}: {what}")]
    Scenes {
        /// The floor.
        floor: String,
        /// What was being read ("loading the floor", "reading a region mesh").
        what: &'static str,
        /// The cause (boxed: it is large, and errors are rare).
        #[source]
        source: Box<scenes::Error>,
    },
    /// The floor's annotation sidecar could not be read.
    #[error("floor {floor}: reading annotations")]
    Annotations {
        /// The floor.
        floor: String,
        /// The cause.
        #[source]
        source: Box<crate::describe::AnnotationError>,
    },
    /// The simulation of the floor failed: its grid, its physics world, the chair's placement
    /// or a rendering.
    #[error("floor {floor}: {what}")]
    Sim {
        /// The floor.
        floor: String,
        /// What was being done ("building the occupancy grid", "placing the wheelchair").
        what: &'static str,
        /// The cause (boxed: it is large, and errors are rare).
        #[source]
        source: Box<sim::SimError>,
    },
    /// The wheelchair's URDF could not be loaded.
    #[error("loading the wheelchair {}", path.display())]
    Wheelchair {
        /// The URDF file.
        path: std::path::PathBuf,
        /// The loader's error.
        #[source]
        source: Box<sim::SimError>,
    },
    /// The dialogue failed (the scorer or the set).
    #[error("dialogue")]
    Dialogue(#[from] agent::dialogue::DialogueError),
    /// The drive could not run.
    #[error("drive")]
    Drive(#[from] agent::nav::NavError),
    /// A recorder rejected an event or could not write.
    #[error("recording")]
    Record(#[from] episode_events::SinkError),
}
