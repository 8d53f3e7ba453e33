//! The command layer: one file per subcommand, holding its clap arguments and its `run`.

pub mod experiment;
pub mod sweep;
