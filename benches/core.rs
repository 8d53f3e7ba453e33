//! Learner throughput: steps per second per algorithm and profile, on 7×7 and 200×200 grids,
//! in the paper's regime (runs of 50 episodes of at most 40 steps), and the paper's whole
//! experiment. Session construction is outside the timed region of the step figures, so they
//! are the cost of a step; `setup` times the construction itself.

use amps_lab::experiment::{ExperimentSpec, run_all};
use amps_lab::learner::Algorithm;
use amps_lab::profile::ProfileName;
use amps_lab::session::{Session, SessionConfig};
use amps_lab::teacher::Teacher;
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::time::{Duration, Instant};

mod teachers;

/// Runs cycled through, so each measurement sees the same mix of runs.
const RUNS: u64 = 32;

fn session(profile: ProfileName, algorithm: Algorithm, grid: u16, run: u64) -> Session {
    let mut c = SessionConfig::new(profile.profile(), algorithm);
    c.grid = grid;
    c.run = run;
    Session::new(c).unwrap()
}

/// The mean steps of a run over the cycled runs: the throughput unit of one iteration.
fn mean_steps(make: impl Fn(u64) -> Session) -> Throughput {
    let total: u64 = (0..RUNS)
        .map(|r| {
            make(r)
                .run_to_end()
                .iter()
                .map(|e| u64::from(e.steps))
                .sum::<u64>()
        })
        .sum();
    Throughput::Elements(total / RUNS)
}

/// The time `iters` runs take to run to their end, cycling through [`RUNS`] runs made by
/// `make` (outside the timed region).
fn time_runs(iters: u64, make: impl Fn(u64) -> Session) -> Duration {
    let mut spent = Duration::ZERO;
    for i in 0..iters {
        let mut s = make(i % RUNS);
        let t = Instant::now();
        s.run_to_end();
        spent += t.elapsed();
    }
    spent
}

fn steps(c: &mut Criterion) {
    for profile in ProfileName::ALL {
        let mut g = c.benchmark_group(format!("steps/{profile}"));
        for algorithm in Algorithm::ALL {
            for grid in [7u16, 200] {
                g.throughput(mean_steps(|run| session(profile, algorithm, grid, run)));
                g.bench_with_input(
                    BenchmarkId::new(algorithm.as_str(), format!("{grid}x{grid}")),
                    &grid,
                    |b, &grid| {
                        b.iter_custom(|iters| {
                            time_runs(iters, |run| session(profile, algorithm, grid, run))
                        });
                    },
                );
            }
        }
        g.finish();
    }
}

fn paper_experiment(c: &mut Criterion) {
    let spec = ExperimentSpec::paper(ProfileName::Paper.profile());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    c.bench_function("paper-experiment/3x15x50 one thread", |b| {
        b.iter(|| pool.install(|| run_all(&spec, &|| {}).unwrap()))
    });
}

/// A step taught by the simulated human against one taught by the oracle ([`teachers`]'s
/// pairs): `oracle` / `simulated-human` for the default pair, `watching/…` like with like.
/// The ratio itself, robust to the machine's swings, is `cargo bench --bench teacher_ratio`.
fn teacher_steps(c: &mut Criterion) {
    let mut g = c.benchmark_group("teacher-step/paper-amps-7x7");
    for pair in teachers::pairs() {
        for (who, teacher) in [("oracle", Teacher::Oracle), ("simulated-human", pair.human)] {
            let name = match pair.name {
                "default" => who.to_string(),
                other => format!("{other}/{who}"),
            };
            let make = |run| teachers::session(pair, teacher, run);
            g.throughput(mean_steps(make));
            g.bench_function(name, |b| b.iter_custom(|iters| time_runs(iters, make)));
        }
    }
    g.finish();
}

/// Making a run's session: an experiment makes one per run, thousands per second.
fn setup(c: &mut Criterion) {
    let spec = ExperimentSpec::paper(ProfileName::Paper.profile());
    for algorithm in [Algorithm::Amps, Algorithm::Similarity] {
        c.bench_function(&format!("setup/{algorithm}"), |b| {
            b.iter(|| Session::new(spec.session(algorithm, 3)).unwrap())
        });
    }
}

criterion_group!(benches, steps, paper_experiment, setup, teacher_steps);
criterion_main!(benches);
