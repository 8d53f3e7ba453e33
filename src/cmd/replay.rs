//! `amps-lab replay FILE [--verify]`: the arguments, and the headless verification's one line
//! and exit code (docs/conventions.md: identical 0, damaged 1, identical but incomplete 3,
//! different 4). The console replay lives in `tui::run_replay`.

use crate::record::escape_controls;
use crate::record::verify::{VerifyError, VerifyReport, verify};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

/// Play a recorded session back in the console, or verify it headlessly.
#[derive(Debug, clap::Args)]
pub struct ReplayArgs {
    /// The session file (JSON Lines).
    pub file: PathBuf,
    /// Re-run the learner on the recorded inputs and compare every decision; no terminal.
    /// Exits 0 identical, 1 damaged, 3 identical but incomplete, 4 different.
    #[arg(long)]
    pub verify: bool,
    /// Steps per second when playing.
    #[arg(long, default_value_t = 4.0)]
    pub speed: f64,
    /// Colour theme: a name from themes/ or a TOML file.
    #[arg(long, default_value = "default")]
    pub theme: String,
}

/// The exit code of a file that verifies but stops without an `end` event.
const INCOMPLETE: u8 = 3;
/// The exit code of a well-formed file the learner does not reproduce.
const DIFFERENT: u8 = 4;

/// Verify and print one line on stdout; a file that is not a valid session is an error (exit 1,
/// named by the caller on stderr).
pub fn run_verify(args: &ReplayArgs) -> anyhow::Result<ExitCode> {
    let file = escape_controls(&args.file.to_string_lossy()).into_owned();
    let (line, code) = match verify(&args.file) {
        Ok(report) => outcome(&file, &report),
        Err(e @ VerifyError::Mismatch { .. }) => (format!("different: {e}"), DIFFERENT),
        Err(e) => return Err(e.into()),
    };
    let mut out = std::io::stdout().lock();
    writeln!(out, "{line}")?;
    out.flush()?;
    Ok(ExitCode::from(code))
}

/// The line and exit code of a verification that reproduced every step.
fn outcome(file: &str, r: &VerifyReport) -> (String, u8) {
    let counts = format!(
        "{} steps, {} episodes, {} inputs, {} failed steps",
        r.steps, r.episodes, r.inputs, r.failed_steps
    );
    if !r.incomplete {
        return (format!("identical: {file}: {counts}"), 0);
    }
    let why = match r.truncated_line {
        Some(line) => format!("line {line} was cut off mid-write and left out"),
        None => "the file stops without an end event".into(),
    };
    (
        format!("identical but incomplete: {file}: {counts}; {why}"),
        INCOMPLETE,
    )
}
