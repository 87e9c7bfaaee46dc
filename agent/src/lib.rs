//! The SwPC agent: the vision-language scorer, descriptions and instructions, the person it talks
//! to (the `User` seam and the simulated person), the clarification dialogue on conformal sets,
//! planning and driving, and episodes that send their events to any `EpisodeSink`.
//!
//! The conformal core (`conformal`) and the episode events (`episode_events`) are crates of their
//! own; experiments, their reports and figures live in `experiment`, above this crate.

/// The conformal core, re-exported so that `agent::conformal` names the sets the agent acts on.
pub use conformal;

pub mod baselines;
pub mod chat;
pub mod describe;
pub mod dialogue;
pub mod episode;
pub mod instruct;
pub mod nav;
pub mod retrieval;
pub mod scorefile;
pub mod scorer;
pub mod split;
pub mod user;

pub use episode_events::error_chain;
