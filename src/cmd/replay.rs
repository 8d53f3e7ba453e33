//! `amps-lab replay FILE`: play a recorded session back in the console, or `--verify` it with
//! no screen.

use super::args::ConsoleArgs;
use super::config::UserConfig;
use std::path::PathBuf;

/// Play a recorded session back, or verify it.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// The session file (JSON Lines).
    pub file: PathBuf,
    /// Re-run the learner on the recorded inputs and compare every decision; no terminal.
    #[arg(long)]
    pub verify: bool,
    #[command(flatten)]
    pub console: ConsoleArgs,
}

/// The console's default speed in replay.
pub const DEFAULT_SPEED: f64 = 4.0;

pub fn run(args: Args, config: &UserConfig) -> anyhow::Result<()> {
    if args.verify {
        args.console
            .refuse(&[], "with --verify (it needs no screen)")?;
        return crate::record::cli::run_verify(&args.file);
    }
    #[cfg(feature = "tui")]
    {
        let console = args.console.options(config, DEFAULT_SPEED)?;
        // Read the file before the screen changes, so a bad file is reported plainly.
        let replay = crate::tui::replay::Replay::open(&args.file, &console)?;
        super::require_terminal("replay", "use --verify to check a session with no screen")?;
        Ok(crate::tui::run_replay(replay, &console)?)
    }
    #[cfg(not(feature = "tui"))]
    {
        let _ = config;
        Err(super::UsageError::new(
            "this build has no console (built without the `tui` feature); use --verify",
        )
        .into())
    }
}
