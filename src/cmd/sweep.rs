//! `amps-lab sweep DESIGN.toml --out DIR [--shard K/N]`: expand the design, run the cells not
//! already in `DIR/cells/` (only the K-th share of them with `--shard`), and write the tables
//! and figures (not with `--shard`: a plain run assembles them once every share is cached).

use crate::cmd::UsageError;
use crate::cmd::args::ThreadArgs;
use crate::cmd::output::progress_bar;
use crate::experiment::Ended;
use crate::experiment::sweep::output::render_comparisons;
use crate::experiment::sweep::{Design, Shard, Sweep};
use crate::plural::count;
use crate::profile::{split_assignment, toml_value};
use crate::signals::{Interrupted, StopSignal};
use anyhow::Context as _;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Ablations and sweeps in one command: a design file's factors over any profile field or run
/// parameter, one at a time or factorial; paired comparisons against a reference algorithm.
#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// The design file (TOML; see docs/sweeps/README.md).
    pub design: PathBuf,
    /// Folder for runs.csv, comparisons.csv, summary.json, `figures/` and the cell cache
    /// `cells/`.
    #[arg(long, default_value = "sweep")]
    pub out: PathBuf,
    /// Set a profile field or run parameter in every part's base, VALUE as TOML (repeatable).
    #[arg(long = "set", value_name = "FIELD=VALUE")]
    pub set: Vec<String>,
    /// Compute only the K-th of N shares of the distinct cells into the cell cache (a folder
    /// N processes on several machines may share) and write no tables; a run without
    /// --shard afterwards assembles every table and figure from the cache.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<Shard>,
    #[command(flatten)]
    pub threads: ThreadArgs,
}

pub fn run(args: SweepArgs) -> anyhow::Result<()> {
    let text = crate::files::read_text(&args.design, crate::files::MAX_TEXT_FILE)
        .with_context(|| format!("cannot read {}", args.design.display()))?;
    let usage = |e: String| UsageError::new(format!("{}: {e}", args.design.display()));
    let mut design = Design::from_toml(&text).map_err(|e| usage(e.to_string()))?;
    for s in &args.set {
        let (field, value) =
            split_assignment(s).map_err(|e| UsageError::new(format!("--set: {e}")))?;
        design.set_everywhere(field, &toml_value(value));
    }
    let dir = args.design.parent().unwrap_or(Path::new("."));
    let cells = design.cells(dir).map_err(|e| usage(e.to_string()))?;

    let mut sweep = Sweep::new(design, cells, &args.out.join("cells"), args.shard)?;
    let figures = args.out.join("figures");
    crate::experiment::staged::note_leftovers(&[&args.out, sweep.cache_dir(), &figures]);
    let (share, to_run) = (sweep.share(), sweep.to_run());
    let signals = StopSignal::install().context("cannot install signal handlers")?;
    let bar = progress_bar(sweep.runs_to_do(), "runs");
    let pool = args.threads.pool()?;
    let ran = pool.install(|| sweep.run(&|| bar.inc(1), signals.flag()));
    bar.finish_and_clear();
    if ran? == Ended::Stopped {
        let left = sweep.to_run();
        return Err(Interrupted {
            signal: signals.received().unwrap_or(signal_hook::consts::SIGINT),
            what: format!(
                "{} of {} done and kept in {}; {left} not run and no tables written (the \
                 same command runs the {left} left)",
                share - left,
                count(share as u64, "cell"),
                sweep.cache_dir().display()
            ),
        }
        .into());
    }
    // From here the tables are written whatever signal comes: whole or not at all.
    let mut out = crate::cmd::output::stdout();
    if let Some(shard) = args.shard {
        writeln!(
            out,
            "shard {shard}: {share} of {} distinct cells: {to_run} run now, {} already done; wrote {}",
            sweep.distinct(),
            share - to_run,
            sweep.cache_dir().display()
        )?;
        return Ok(());
    }
    let written = pool.install(|| sweep.write(&args.out))?;
    write!(
        out,
        "{}",
        render_comparisons(&sweep.cells, &written.comparisons, sweep.design.reference)
    )?;
    writeln!(
        out,
        "{} ({} distinct): {to_run} run now, {} already done; wrote {}/{{runs.csv, comparisons.csv, summary.json}} and {} in {}",
        count(sweep.cells.len() as u64, "cell"),
        sweep.distinct(),
        share - to_run,
        args.out.display(),
        count(written.figures as u64, "figure"),
        args.out.join("figures").display()
    )?;
    Ok(())
}
