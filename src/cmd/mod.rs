//! One module per subcommand; each parses its own arguments and prints its own output.

pub mod scenes;
