//! The paper's experiment: scored instructions on calibration and test floors, calibration,
//! the alpha sweep of every conformal method and every baseline, embodied episodes, and the
//! files and figures that report them.
//!
//! A run is split in two steps so that a batch can run as many processes:
//!
//! 1. [`runner::run_shard`] scores floors and drives episodes, appending one record a line to
//!    `floors.jsonl` and `episodes.jsonl` in its run folder (flushed per record, so a killed run
//!    resumes where it stopped). Shard K of N scores every calibration floor (each shard needs
//!    the same calibration to form the episodes' sets) and the test floors whose position in the
//!    sorted test split is K modulo N, with their episodes.
//! 2. [`shard::merge`] reads one or more run folders, checks that they are the shards of one
//!    configuration, sorts every record by key, and writes `results.json`, `curves.csv`,
//!    `calibration.json`, `episodes.jsonl` and the figures.
//!
//! An unsharded run is shard 0 of 1 followed by the merge of its own folder, so a sharded batch
//! and a single run produce byte-identical results by construction.

pub mod config;
pub mod curves;
mod diagnostics;
pub mod embodied;
pub mod figures;
pub mod journal;
pub mod lock;
pub mod results;
pub mod runner;
pub mod shard;
mod summary;

use std::path::{Path, PathBuf};

pub use config::ExperimentConfig;
pub use journal::{FloorKey, FloorRecord, InstructionRow};
pub use results::{CurveRow, Results};
pub use shard::{ShardSpec, merge};

/// Why an experiment step failed.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    /// A configuration value is wrong.
    #[error("configuration: {0}")]
    Config(String),
    /// Reading or writing a file failed.
    #[error("{}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A file is not in the expected format.
    #[error("{path}: {message}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong, with the line when known.
        message: String,
    },
    /// A line of a JSON Lines file is not a record of that file.
    #[error("{}:{line}: not a record of this file", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// The line, from 1.
        line: usize,
        /// The parser's error.
        #[source]
        source: serde_json::Error,
    },
    /// Run folders that cannot go together (another configuration, missing shards).
    #[error("{0}")]
    Mismatch(String),
    /// Not enough data for a step.
    #[error("no data: {0}")]
    NoData(String),
    /// The dataset could not be read or generated.
    #[error("dataset {}", dir.display())]
    Dataset {
        /// The dataset folder.
        dir: PathBuf,
        /// The cause (boxed: it is large, and errors are rare).
        #[source]
        source: Box<scenes::Error>,
    },
    /// The synthetic dataset could not be generated.
    #[error("generating the dataset {}", dir.display())]
    Generate {
        /// The dataset folder.
        dir: PathBuf,
        /// The cause (boxed: it is large, and errors are rare).
        #[source]
        source: Box<scenes::synth::SynthError>,
    },
    /// The dataset folder holds files that were not generated, and generation is on.
    #[error(
        "{0} holds files that swpc did not generate; to use them as they are, set \
         data.generate = false (or pass --data {0} --no-generate), or choose another data.dir"
    )]
    NotGenerated(String),
    /// The conformal core refused its input.
    #[error(transparent)]
    Conformal(#[from] agent::conformal::ConformalError),
    /// Another process is writing to the run folder.
    #[error(
        "{} is in use by {holder}: wait for it to finish, or choose another --out",
        dir.display()
    )]
    Locked {
        /// The run folder.
        dir: PathBuf,
        /// Who holds it, in words.
        holder: String,
    },
    /// A figure cannot be drawn from what it was given.
    #[error("figure: {0}")]
    Figure(String),
    /// The plotting library failed to draw a figure.
    #[error("drawing a figure")]
    Plot(#[source] Box<dyn std::error::Error + Send + Sync>),
    /// A conformal method's parameter in the configuration is refused.
    #[error("configuration: {field}")]
    Parameter {
        /// The configuration key ("conformal.raps_lambda").
        field: &'static str,
        /// Why.
        #[source]
        source: agent::conformal::ConformalError,
    },
    /// The LLM baselines cannot be set up from `baselines.llm_base_url`.
    #[error("configuration: baselines.llm_base_url")]
    Llm(#[source] agent::baselines::llm::LlmError),
    /// The episode recorders could not be opened or written.
    #[error("recording the episodes")]
    Recorders(#[source] episode_events::SinkError),
    /// An episode could not run.
    #[error("episode")]
    Episode(#[source] Box<agent::episode::EpisodeError>),
    /// Calibration or test floors include floors the model was trained on.
    #[error(
        "model {model} was trained on {} of the {part} floors ({}{}): calibration and test \
         floors must be floors it never saw; generate another dataset (data.seed) or run a \
         model trained without them",
        floors.len(),
        floors.iter().take(3).cloned().collect::<Vec<_>>().join(", "),
        if floors.len() > 3 { ", ..." } else { "" }
    )]
    TrainingFloors {
        /// The model's name.
        model: String,
        /// `calibration` or `test`.
        part: &'static str,
        /// The floors of that part the model was trained on.
        floors: Vec<String>,
    },
    /// The experiment's people would speak the wording the model was trained on.
    #[error(
        "model {model} was trained on descriptions in the {} wording, which the experiment's \
         people would speak: set [user.describe] wording to the other family, so that the \
         model is measured on wording it never saw",
        wording.name()
    )]
    TrainingWording {
        /// The model's name.
        model: String,
        /// The family of its training texts.
        wording: agent::describe::Wording,
    },
    /// The model's list of training floors could not be read.
    #[error("reading the training floors of model {model}")]
    Provenance {
        /// The model's name.
        model: String,
        /// The cause.
        #[source]
        source: Box<agent::scorer::ScorerError>,
    },
}

impl ExperimentError {
    /// An IO error on `path`.
    pub fn io(path: &Path, source: std::io::Error) -> ExperimentError {
        ExperimentError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}
