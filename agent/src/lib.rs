//! The SwPC agent: conformal room sets (pure, IO-free), the vision-language scorer, descriptions
//! and instructions, the simulated user and the clarification dialogue, planning and driving,
//! episodes, experiments and their recorders.

pub mod baselines;
pub mod chat;
pub mod conformal;
pub mod describe;
pub mod dialogue;
pub mod episode;
pub mod experiment;
pub mod instruct;
pub mod nav;
pub mod record;
pub mod retrieval;
pub mod scorefile;
pub mod scorer;
pub mod split;
pub mod user;
