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

pub mod calibrated;
pub mod config;
pub mod contender;
pub mod curves;
pub mod dataset;
mod diagnostics;
mod draws;
pub mod embodied;
pub mod episodes;
mod error;
pub mod figures;
pub mod journal;
pub mod layout;
pub mod lock;
pub mod provenance;
pub mod report;
pub mod results;
pub mod runner;
pub mod scoring;
pub mod shard;
mod summary;

pub use config::ExperimentConfig;
pub use contender::Contender;
pub use error::ExperimentError;
pub use journal::{FloorKey, FloorRecord, InstructionRow};
pub use report::{CurveRow, Results};
pub use shard::{ShardSpec, merge};
