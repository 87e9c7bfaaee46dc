//! The benchmark around the SwPC agent: everything a deployed agent does not have.
//!
//! - [`person`]: the simulated person in the chair, who means one room, says where to go and
//!   answers the agent's questions through the agent's [`agent::dialogue::User`] seam, from what
//!   they know of their room and the words they hear;
//! - [`describe`]: what the annotations say about each room ([`describe::RoomFacts`]) and the
//!   person's descriptions at the paper's settings, in two wording families;
//! - [`episode`]: a floor loaded once, one episode (the dialogue, then the drive), the embodied
//!   sweep, kept drives, and outcomes measured against the intended room;
//! - [`split`]: the one deterministic split of floors into train, calibration and test;
//! - [`scorefile`], [`retrieval`]: scored descriptions as files, and where the intended room
//!   ranks;
//! - [`seed`]: the stable hash every draw is seeded from.
//!
//! The agent never reaches this crate: the intended room, an instruction's setting and the
//! annotations are the benchmark's, and the agent learns of them only what the person says.

pub mod describe;
pub mod episode;
pub mod perception;
pub mod person;
pub mod retrieval;
pub mod scorefile;
pub mod seed;
pub mod split;

#[cfg(test)]
mod dialogue_tests;
