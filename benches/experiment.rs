//! `amps-lab experiment` at the size of issue 16's target (`--runs 3000 --threads 1`, the
//! `paper` profile, three algorithms, statistics included): the whole command from process
//! start to exit, and each phase after the runs on its own (the table of runs, the summary,
//! the statistics, `curves.csv`, the figure). The learner's own step rate is in `core`.

use amps_lab::experiment::output::{CurveRows, statistics};
use amps_lab::experiment::plot::learning_curves;
use amps_lab::experiment::{ExperimentSpec, run_all, summarise};
use amps_lab::profile::ProfileName;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::process::Command;

const RUNS: u32 = 3000;

fn spec() -> ExperimentSpec {
    ExperimentSpec {
        runs: RUNS,
        ..ExperimentSpec::paper(ProfileName::Paper.profile())
    }
}

/// The command as a user runs it; the throughput unit is the learner steps its curves.csv
/// counts, so criterion's rate is the target's rate.
fn command(c: &mut Criterion) {
    let out = tempfile::tempdir().expect("a temporary folder");
    let run = || {
        let status = Command::new(env!("CARGO_BIN_EXE_amps-lab"))
            .args(["experiment", "--runs", &RUNS.to_string(), "--threads", "1"])
            .arg("--out")
            .arg(out.path())
            .stdout(std::process::Stdio::null())
            .status()
            .expect("amps-lab runs");
        assert!(status.success());
    };
    run();
    let csv = std::fs::read_to_string(out.path().join("curves.csv")).expect("curves.csv");
    let steps: u64 = csv
        .lines()
        .skip(1)
        .map(|row| row.split(',').nth(6).and_then(|s| s.parse::<u64>().ok()))
        .map(|s| s.expect("a steps column"))
        .sum();
    let mut group = c.benchmark_group("experiment command");
    group.sample_size(10);
    group.throughput(Throughput::Elements(steps));
    group.bench_function("--runs 3000 --threads 1, process start to exit", |b| {
        b.iter(run)
    });
    group.finish();
}

/// What the command does after the runs, phase by phase, on the same results.
fn phases(c: &mut Criterion) {
    let spec = spec();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a pool");
    let results = pool.install(|| run_all(&spec, &|| {})).expect("runs");
    let summaries = summarise(&spec.algorithms, &results);
    let mut group = c.benchmark_group("experiment phases");
    group.sample_size(20);
    group.bench_function("summarise 9000 runs", |b| {
        b.iter(|| summarise(&spec.algorithms, &results))
    });
    group.bench_function("statistics", |b| b.iter(|| statistics(&summaries)));
    let mut buf = Vec::with_capacity(32 << 20);
    group.bench_function("curves.csv, 450,000 rows", |b| {
        b.iter(|| {
            buf.clear();
            let rows = CurveRows::new(spec.variant(), &spec.algorithms).expect("in memory");
            CurveRows::header(&mut buf);
            for r in &results {
                rows.append(&mut buf, r);
            }
            buf.len()
        })
    });
    group.bench_function("learning-curve figure, SVG and PNG", |b| {
        b.iter(|| learning_curves(&spec, &summaries).render().expect("drawn"))
    });
    group.finish();
}

criterion_group!(benches, command, phases);
criterion_main!(benches);
