//! The `stats` subcommand: the tests of [`super::analyze`] on two columns of any CSV file.

use super::{ColumnsError, StatsError, analyze, read_groups};
use crate::cmd::UsageError;
use std::io::Write;
use std::path::PathBuf;

/// Compare groups in a CSV file: one-way and Welch's ANOVA, Levene's test, Tukey HSD and
/// Games–Howell.
#[derive(Debug, clap::Args)]
pub struct StatsArgs {
    /// CSV file with a header row.
    pub file: PathBuf,
    /// Column whose value names each row's group (groups keep their order of first appearance).
    #[arg(long)]
    pub group: String,
    /// Column holding the numeric observations.
    #[arg(long)]
    pub value: String,
    /// Print one JSON object instead of the text report.
    #[arg(long)]
    pub json: bool,
}

/// Runs `amps-lab stats`. A missing column or too few groups/values is a [`UsageError`]
/// (the invocation names the wrong thing); unreadable or malformed files are ordinary errors.
pub fn run(args: StatsArgs) -> anyhow::Result<()> {
    let groups = read_groups(&args.file, &args.group, &args.value).map_err(|e| match e {
        ColumnsError::MissingColumn { .. } => UsageError::new(e.to_string()).into(),
        other => anyhow::Error::new(other),
    })?;
    let analysis = analyze(&groups).map_err(|e| match e {
        StatsError::TooFewGroups { .. } | StatsError::TooFewValues { .. } => {
            UsageError::new(format!("{}: {e}", args.file.display())).into()
        }
        other => anyhow::Error::new(other),
    })?;
    let mut out = std::io::stdout().lock();
    if args.json {
        serde_json::to_writer_pretty(&mut out, &analysis)?;
        writeln!(out)?;
    } else {
        writeln!(
            out,
            "{}: \"{}\" by \"{}\"\n",
            args.file.display(),
            args.value,
            args.group
        )?;
        write!(out, "{analysis}")?;
    }
    Ok(())
}
