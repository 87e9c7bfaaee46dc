//! End-to-end tests of the `swpc` program, run as a user runs it. One module per subcommand.

#![allow(clippy::unwrap_used)]

mod backend;
mod bad_inputs;
mod conformal;
mod episode;
mod experiment;
mod fuzz_seeds;
mod kills;
mod real_scans;
mod render;
mod replay;
mod scenes_generate;
mod scenes_info;
mod score;
mod tiny_onnx;
mod util;
