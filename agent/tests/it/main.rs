//! The agent's integration tests as one test binary, so that the heavy dependencies are linked
//! once. The ONNX Runtime scorer tests (`../scorer_onnxruntime.rs`) are a second binary: a
//! process chooses its model backend once, and these run the scorer on tract.

#![allow(clippy::unwrap_used)]

#[path = "../scorer_common/mod.rs"]
mod scorer_common;

mod conformal_llm;
mod nav_drive;
mod nav_plan;
mod scorer_tract;
