//! End-to-end tests of the `swpc` program, run as a user runs it. One module per subcommand.

mod util;
