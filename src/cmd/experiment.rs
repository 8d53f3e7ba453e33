//! `amps-lab experiment`: run, print the table and the statistics, write the files.

use crate::cmd::args::{RunArgs, ThreadArgs};
use crate::cmd::output::{progress_bar, writable_dir};
use crate::cmd::{Interrupted, UsageError};
use crate::experiment::output::{CurveRows, Statistics, Summary, render_table, statistics, table};
use crate::experiment::plot::learning_curves;
use crate::experiment::staged::Staged;
use crate::experiment::{Ended, ExperimentSpec, Summariser, parse_algorithms, run_in_order};
use anyhow::Context as _;
use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::Ordering;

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
    #[command(flatten)]
    pub threads: ThreadArgs,
    /// Folder for curves.csv, summary.json, learning-curves.svg and learning-curves.png.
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

pub fn run(args: ExperimentArgs) -> anyhow::Result<()> {
    let spec = args.spec()?;
    writable_dir(&args.out)?;
    crate::experiment::staged::note_leftovers(&[&args.out]);
    let signals =
        crate::signals::StopSignal::install().context("cannot install signal handlers")?;
    let stop = Arc::clone(signals.flag());
    let bar = progress_bar(u64::from(spec.runs) * spec.algorithms.len() as u64, "runs");
    // curves.csv is written as the runs finish, in order; the summary keeps only their scores.
    let mut staged = Staged::new(&args.out);
    let mut curves = staged.create("curves.csv")?;
    let mut header = Vec::new();
    CurveRows::header(&mut header);
    curves.write_all(&header)?;
    let rows = CurveRows::new(spec.variant(), &spec.algorithms)?;
    let mut summariser = Summariser::new(&spec.algorithms);
    let ended = args.threads.pool()?.install(|| {
        run_in_order(
            &spec,
            &|| bar.inc(1),
            &stop,
            |r| {
                let mut bytes = Vec::with_capacity(r.episodes.len() * 72);
                rows.append(&mut bytes, &r);
                (r, bytes)
            },
            |(r, bytes)| {
                summariser.add(&r);
                curves.write_all(&bytes).map_err(anyhow::Error::from)
            },
        )
    });
    bar.finish_and_clear();
    let ended = ended?;
    // From here the files are written whatever signal comes: they are whole or not at all.
    if ended == Ended::Stopped || stop.load(Ordering::Relaxed) {
        return Err(Interrupted {
            signal: signals.received().unwrap_or(signal_hook::consts::SIGINT),
            what: "no files written".into(),
        }
        .into());
    }
    staged.finish(curves)?;

    let summaries = summariser.finish();
    let stats = if args.no_stats {
        Statistics {
            per_run: None,
            paper_aggregation: None,
            notes: vec!["skipped (--no-stats)".into()],
        }
    } else {
        statistics(&summaries)
    };

    let summary = Summary {
        program: "amps-lab",
        version: env!("CARGO_PKG_VERSION"),
        parameters: &spec,
        table: table(&summaries),
        statistics: &stats,
    };
    let mut json = serde_json::to_vec_pretty(&summary)?;
    json.push(b'\n');
    staged.bytes("summary.json", &json)?;
    let figure = learning_curves(&spec, &summaries)
        .render()
        .context("cannot draw the figure")?;
    staged.figure("learning-curves", &figure)?;
    staged.commit()?;
    let mut out = crate::cmd::output::stdout();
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
        "wrote {}/{{curves.csv, summary.json, learning-curves.svg, learning-curves.png}}",
        args.out.display()
    )?;
    Ok(())
}
