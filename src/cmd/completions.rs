//! `amps-lab completions SHELL`: a completion script for the shell, on stdout.

use clap::CommandFactory as _;
use std::io::Write as _;

/// Print a shell completion script.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// bash, zsh, fish, elvish or powershell.
    pub shell: clap_complete::Shell,
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    let mut script = Vec::new();
    clap_complete::generate(
        args.shell,
        &mut super::Cli::command(),
        "amps-lab",
        &mut script,
    );
    std::io::stdout().lock().write_all(&script)?;
    Ok(())
}
