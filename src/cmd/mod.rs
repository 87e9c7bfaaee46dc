//! One module per subcommand; each parses its own arguments and prints its own output.

pub mod conformal;
pub mod dataset;
pub mod episode;
pub mod experiment;
pub mod merge;
pub mod render;
pub mod replay;
pub mod scenes;
pub mod score;
