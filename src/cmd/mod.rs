//! The command layer: each subcommand's clap arguments and its `run`.

pub mod gen3_serve;
