//! `amps-lab replay FILE --verify` and `amps-lab sessions [DIR]`.

use super::index::SessionIndex;
use super::verify::verify;
use anyhow::Context as _;
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Verify and print a one-line summary; a mismatch is an error (exit 1) naming the step.
pub fn run_verify(file: &Path) -> anyhow::Result<()> {
    let report = verify(file)?;
    let mut note = String::new();
    if let Some(line) = report.truncated_line {
        note.push_str(&format!(
            "; warning: line {line} was cut off mid-write and skipped"
        ));
    }
    if report.incomplete {
        note.push_str("; the file has no end event (the session did not finish cleanly)");
    }
    println!(
        "verified {}: {} steps, {} episodes, {} inputs, {} failed steps — identical{note}",
        file.display(),
        report.steps,
        report.episodes,
        report.inputs,
        report.failed_steps
    );
    Ok(())
}

/// List the recorded sessions in a folder.
#[derive(Debug, clap::Args)]
pub struct SessionsArgs {
    /// The folder to list.
    #[arg(default_value = "sessions")]
    pub dir: PathBuf,
    /// One JSON array instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// One line of the listing.
#[derive(Debug, Clone, Serialize)]
pub struct SessionRow {
    pub file: String,
    pub created: String,
    pub mode: String,
    pub profile: String,
    pub algorithm: String,
    pub arm: String,
    pub steps: u64,
    pub episodes: usize,
    pub labels: u64,
    pub final_score: Option<u32>,
    /// `finished`, `quit`, `interrupted`, or `incomplete` (no end event).
    pub status: String,
    /// Why the file could not be read, if it could not.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

fn row(path: &Path) -> SessionRow {
    let file = path
        .file_name()
        .map_or_else(String::new, |f| f.to_string_lossy().into_owned());
    match SessionIndex::build(path) {
        Ok(idx) => SessionRow {
            file,
            created: idx.header.created.clone(),
            mode: idx.header.mode.clone(),
            profile: idx.header.config.profile.name.clone(),
            algorithm: idx.header.config.algorithm.to_string(),
            arm: idx.header.arm.kind.to_string(),
            steps: idx.steps(),
            episodes: idx.finished_episodes().count(),
            labels: idx.labels(),
            final_score: idx.finished_episodes().last().map(|e| e.score),
            status: idx.end.map_or_else(
                || "incomplete".into(),
                |e| format!("{:?}", e.reason).to_lowercase(),
            ),
            error: None,
        },
        Err(e) => SessionRow {
            file,
            created: String::new(),
            mode: String::new(),
            profile: String::new(),
            algorithm: String::new(),
            arm: String::new(),
            steps: 0,
            episodes: 0,
            labels: 0,
            final_score: None,
            status: "unreadable".into(),
            error: Some(e.to_string()),
        },
    }
}

/// The session files of a folder, sorted by name (which starts with the date).
pub fn list(dir: &Path) -> anyhow::Result<Vec<SessionRow>> {
    let entries =
        std::fs::read_dir(dir).with_context(|| format!("cannot list {}", dir.display()))?;
    let mut paths: Vec<PathBuf> = entries
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "jsonl"))
        .collect();
    paths.sort();
    Ok(paths.iter().map(|p| row(p)).collect())
}

pub fn run_sessions(args: &SessionsArgs) -> anyhow::Result<()> {
    let rows = list(&args.dir)?;
    let mut out = std::io::stdout().lock();
    if args.json {
        serde_json::to_writer_pretty(&mut out, &rows)?;
        writeln!(out)?;
        return Ok(());
    }
    if rows.is_empty() {
        writeln!(out, "no session files (*.jsonl) in {}", args.dir.display())?;
        return Ok(());
    }
    writeln!(
        out,
        "{:<20}  {:<8}  {:<9}  {:<14}  {:<6}  {:>7}  {:>8}  {:>6}  {:>5}  {:<11}  file",
        "date",
        "mode",
        "profile",
        "algorithm",
        "arm",
        "steps",
        "episodes",
        "labels",
        "score",
        "status"
    )?;
    for r in &rows {
        writeln!(
            out,
            "{:<20}  {:<8}  {:<9}  {:<14}  {:<6}  {:>7}  {:>8}  {:>6}  {:>5}  {:<11}  {}",
            r.created,
            r.mode,
            r.profile,
            r.algorithm,
            r.arm,
            r.steps,
            r.episodes,
            r.labels,
            r.final_score.map_or_else(|| "-".into(), |s| s.to_string()),
            r.status,
            r.file
        )?;
        if let Some(e) = &r.error {
            writeln!(out, "    {e}")?;
        }
    }
    Ok(())
}
