//! `amps-lab experiment`: run, print the table and the statistics, write the files.

use crate::cmd::UsageError;
use crate::cmd::args::RunArgs;
use crate::experiment::output::{
    Statistics, Summary, render_table, statistics, table, write_curves,
};
use crate::experiment::plot::render_svg;
use crate::experiment::{ExperimentSpec, parse_algorithms, run_all, summarise};
use anyhow::Context as _;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};

/// Headless batch runs that reproduce the paper's table and figure, and go past them.
#[derive(Debug, clap::Args)]
pub struct ExperimentArgs {
    #[command(flatten)]
    pub run: RunArgs,
    /// Comma-separated: q-learning, policy-shaping, amps, best-action, similarity.
    #[arg(long, default_value = "amps,best-action,similarity")]
    pub algorithms: String,
    /// Independent runs per algorithm.
    #[arg(long, default_value_t = 15)]
    pub runs: u32,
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
    /// The run arguments around the algorithms and the runs.
    fn spec(&self) -> Result<ExperimentSpec, UsageError> {
        let algorithms = parse_algorithms(&self.algorithms)
            .map_err(|e| UsageError::new(format!("--algorithms: {e}")))?;
        self.run.spec(algorithms, self.runs)
    }
}

/// A progress bar on stderr when it is a terminal, counting `total` items.
pub fn progress_bar(total: u64, unit: &str) -> indicatif::ProgressBar {
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    indicatif::ProgressBar::new(total).with_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{{spinner}} {{wide_bar}} {{pos}}/{{len}} {unit}  {{elapsed}} (eta {{eta}})"
        ))
        .expect("a valid template"),
    )
}

/// A worker pool of `threads` threads (0 = every core).
pub fn pool(threads: usize) -> anyhow::Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("cannot start worker threads")
}

/// Write `bytes` to `dir/name`, naming the file on failure.
pub fn write_file(dir: &Path, name: &str, bytes: &[u8]) -> anyhow::Result<()> {
    let path = dir.join(name);
    std::fs::write(&path, bytes).with_context(|| format!("cannot write {}", path.display()))
}

pub fn run(args: ExperimentArgs) -> anyhow::Result<()> {
    let spec = args.spec()?;
    let bar = progress_bar(u64::from(spec.runs) * spec.algorithms.len() as u64, "runs");
    let results = pool(args.threads)?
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
    let path = args.out.join("curves.csv");
    let file =
        std::fs::File::create(&path).with_context(|| format!("cannot write {}", path.display()))?;
    write_curves(file, spec.variant(), &results)
        .with_context(|| format!("cannot write {}", path.display()))?;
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
            spec.base.episodes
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
