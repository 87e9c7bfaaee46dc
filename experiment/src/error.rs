//! Why an experiment step failed: one error type for the experiment crate, with the file,
//! line or configuration key a user needs.

use std::path::{Path, PathBuf};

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
    /// The run folder holds a run, and the command asked neither to continue it nor to start
    /// it over.
    #[error(
        "{} holds {what}: continue it with --resume, start it over with --overwrite (which \
         deletes its records and results), or choose another --out",
        dir.display()
    )]
    RunExists {
        /// The run folder.
        dir: PathBuf,
        /// What it holds, in words.
        what: String,
    },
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
    /// The data folder is read by another run, and this one would have to change it.
    #[error(
        "{} is in use by another swpc run, which reads its dataset: {what}; wait for that run to \
         end, or choose another data folder (--data, data.dir)",
        dir.display()
    )]
    DataInUse {
        /// The data folder.
        dir: PathBuf,
        /// What this run would do to it, in words.
        what: String,
    },
    /// A generated dataset holds scans its generator did not make.
    #[error(
        "{} holds {count} scan(s) that swpc did not generate there ({}{}): they would enter the \
         split unseen; remove them, or put them in a folder of their own (--data DIR \
         --no-generate)",
        dir.display(),
        scans.join(", "),
        if *count > scans.len() { ", ..." } else { "" }
    )]
    ForeignScans {
        /// The data folder.
        dir: PathBuf,
        /// How many.
        count: usize,
        /// The first few of them.
        scans: Vec<String>,
    },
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
    Episode(#[source] Box<benchmark::episode::EpisodeError>),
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
        wording: benchmark::describe::Wording,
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
