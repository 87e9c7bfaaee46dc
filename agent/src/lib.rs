//! The SwPC agent, as a deployed one would be: the vision-language scorer, instruction parsing,
//! the clarification dialogue on conformal sets (talking to any [`dialogue::User`]), the
//! baselines, and planning and driving.
//!
//! What a deployed agent cannot have lives elsewhere: the benchmark's simulated person, the
//! annotations it knows its room by, episodes, sweeps and splits are in the `benchmark` crate,
//! above this one, which this crate never reaches. The conformal core (`conformal`) and the
//! episode events (`episode_events`) are crates of their own.

/// The conformal core, re-exported so that `agent::conformal` names the sets the agent acts on.
pub use conformal;

pub mod baselines;
pub mod chat;
pub mod dialogue;
pub mod instruct;
pub mod nav;
pub mod perceive;
pub mod scorer;

pub use episode_events::error_chain;
