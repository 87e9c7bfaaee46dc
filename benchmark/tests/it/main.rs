//! The benchmark's integration tests as one test binary, so that the heavy dependencies are
//! linked once: the bundled model scores a floor it never saw, and reusing work in episodes and
//! sweeps changes no outcome.

#![allow(clippy::unwrap_used)]

#[path = "../../../agent/tests/scorer_common/mod.rs"]
mod scorer_common;

mod drive_cache;
mod real_scan;
mod scorer_floor;
mod start_pose;
