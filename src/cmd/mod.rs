//! The command layer: one file per subcommand, each with its clap `Args` and its `run`.

pub mod reproduce;
