//! End-to-end tests of the `swpc` program, run as a user runs it. One module per subcommand.

mod scenes_info;
mod scenes_generate;
mod conformal;
mod episode;
mod experiment;
mod render;
mod replay;
mod score;
mod util;
