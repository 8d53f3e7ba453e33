//! The command layer: one file per subcommand, holding its clap arguments and its `run`.

pub mod replay;
pub mod sessions;
