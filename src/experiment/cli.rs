//! `amps-lab experiment`: run, print the table and the statistics, write the files.

use super::output::{Statistics, Summary, render_table, table, write_curves};
use super::plot::render_svg;
use super::{AlgorithmSummary, ExperimentSpec, run_all, summarise};
use crate::attention::AttentionSchedule;
use crate::cmd::UsageError;
use crate::learner::Algorithm;
use crate::profile::Profile;
use crate::stats::{Group, analyze};
use crate::teacher::Teacher;
use anyhow::Context as _;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};

/// Headless batch runs that reproduce the paper's table and figure, and go past them.
#[derive(Debug, clap::Args)]
pub struct ExperimentArgs {
    /// `paper`, `seed-code`, or a TOML profile file (see README).
    #[arg(long, default_value = "paper")]
    pub profile: String,
    /// Comma-separated: q-learning, policy-shaping, amps, best-action, similarity.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "amps,best-action,similarity"
    )]
    pub algorithms: Vec<Algorithm>,
    /// Independent runs per algorithm.
    #[arg(long, default_value_t = 15)]
    pub runs: u32,
    #[arg(long, default_value_t = 50)]
    pub episodes: u32,
    #[arg(long, default_value_t = 40)]
    pub max_steps: u32,
    /// Grid side length.
    #[arg(long, default_value_t = 7)]
    pub grid: u16,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// oracle, noisy-oracle[:C], seed-rule, none (default: the profile's: oracle for paper,
    /// seed-rule for seed-code).
    #[arg(long)]
    pub teacher: Option<Teacher>,
    /// paper, seed-code, always, never, p=PROB, or 0-based episode ranges like 0-4,20-25
    /// (default: the profile's).
    #[arg(long)]
    pub attention: Option<AttentionSchedule>,
    /// Worker threads (0 = every core). Results are identical for any value.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Folder for curves.csv, summary.json and learning-curves.svg.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
    /// Skip the statistics (faster for very many runs of one algorithm).
    #[arg(long)]
    pub no_stats: bool,
}

impl ExperimentArgs {
    fn spec(&self) -> anyhow::Result<ExperimentSpec> {
        let profile = Profile::load(&self.profile).map_err(|e| UsageError::new(e.to_string()))?;
        let mut algorithms = Vec::new();
        for a in &self.algorithms {
            if !algorithms.contains(a) {
                algorithms.push(*a);
            }
        }
        let spec = ExperimentSpec {
            algorithms,
            runs: self.runs,
            episodes: self.episodes,
            max_steps: self.max_steps,
            grid: self.grid,
            seed: self.seed,
            teacher: self.teacher.unwrap_or(profile.teacher),
            attention: self
                .attention
                .clone()
                .unwrap_or_else(|| profile.attention.clone()),
            profile,
        };
        spec.validate()
            .map_err(|e| UsageError::new(e.to_string()))?;
        Ok(spec)
    }
}

/// Statistics on per-run means and on the paper's aggregation; a test that cannot run is
/// explained in `notes` rather than failing the experiment.
pub fn statistics(summaries: &[AlgorithmSummary]) -> Statistics {
    let mut notes = Vec::new();
    let mut run = |what: &str, groups: Vec<Group>| match analyze(&groups) {
        Ok(a) => Some(a),
        Err(e) => {
            notes.push(format!("{what}: {e}"));
            None
        }
    };
    let per_run = run(
        "per-run scores",
        summaries
            .iter()
            .map(|s| Group::new(s.algorithm.title(), s.per_run_scores.clone()))
            .collect(),
    );
    let paper_aggregation = run(
        "paper aggregation",
        summaries
            .iter()
            .map(|s| Group::new(s.algorithm.title(), s.curve.clone()))
            .collect(),
    );
    Statistics {
        per_run,
        paper_aggregation,
        notes,
    }
}

fn write_file(dir: &Path, name: &str, bytes: &[u8]) -> anyhow::Result<()> {
    let path = dir.join(name);
    std::fs::write(&path, bytes).with_context(|| format!("cannot write {}", path.display()))
}

pub fn run(args: ExperimentArgs) -> anyhow::Result<()> {
    let spec = args.spec()?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads)
        .build()
        .context("cannot start worker threads")?;
    let total = u64::from(spec.runs) * spec.algorithms.len() as u64;
    let bar = if std::io::stderr().is_terminal() {
        indicatif::ProgressBar::new(total).with_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} {wide_bar} {pos}/{len} runs  {elapsed} (eta {eta})",
            )
            .expect("a valid template"),
        )
    } else {
        indicatif::ProgressBar::hidden()
    };
    let results = pool
        .install(|| run_all(&spec, &|| bar.inc(1)))
        .map_err(|e| UsageError::new(e.to_string()))?;
    bar.finish_and_clear();

    let summaries = summarise(&spec.algorithms, &results);
    let stats = if args.no_stats {
        Statistics {
            per_run: None,
            paper_aggregation: None,
            notes: vec!["skipped (--no-stats)".into()],
        }
    } else {
        statistics(&summaries)
    };

    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let mut curves = Vec::with_capacity(results.len() * spec.episodes as usize * 40);
    write_curves(&mut curves, &results)?;
    write_file(&args.out, "curves.csv", &curves)?;
    let summary = Summary {
        program: "amps-lab",
        version: env!("CARGO_PKG_VERSION"),
        parameters: &spec,
        table: table(&summaries),
        statistics: &stats,
    };
    let mut json = serde_json::to_vec_pretty(&summary)?;
    json.push(b'\n');
    write_file(&args.out, "summary.json", &json)?;
    let svg = render_svg(&spec, &summaries)
        .map_err(|e| anyhow::anyhow!("cannot draw the figure: {e}"))?;
    write_file(&args.out, "learning-curves.svg", svg.as_bytes())?;

    let mut out = std::io::stdout().lock();
    write!(out, "{}", render_table(&spec, &summaries))?;
    if let Some(a) = &stats.per_run {
        writeln!(
            out,
            "\nStatistics on per-run mean scores (n = {} per algorithm):\n{a}",
            spec.runs
        )?;
    }
    if let Some(a) = &stats.paper_aggregation {
        writeln!(
            out,
            "Statistics on the paper's aggregation (n = {} run-averaged episodes):\n{a}",
            spec.episodes
        )?;
    }
    for n in &stats.notes {
        writeln!(out, "note: {n}")?;
    }
    writeln!(
        out,
        "wrote {}/{{curves.csv, summary.json, learning-curves.svg}}",
        args.out.display()
    )?;
    Ok(())
}
