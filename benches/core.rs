//! Learner throughput: steps per second per algorithm and profile, on 7×7 and 200×200 grids,
//! and the paper's whole experiment.

use amps_lab::experiment::{ExperimentSpec, run_all};
use amps_lab::learner::Algorithm;
use amps_lab::profile::ProfileName;
use amps_lab::session::{Session, SessionConfig};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

const STEPS: u64 = 100_000;

fn session(profile: ProfileName, algorithm: Algorithm, grid: u16) -> Session {
    let mut c = SessionConfig::new(profile.profile(), algorithm);
    c.grid = grid;
    c.episodes = u32::MAX;
    Session::new(c).unwrap()
}

fn steps(c: &mut Criterion) {
    for profile in ProfileName::ALL {
        let mut g = c.benchmark_group(format!("steps/{profile}"));
        g.throughput(Throughput::Elements(STEPS));
        for algorithm in Algorithm::ALL {
            for grid in [7u16, 200] {
                g.bench_with_input(
                    BenchmarkId::new(algorithm.as_str(), format!("{grid}x{grid}")),
                    &grid,
                    |b, &grid| {
                        b.iter_batched_ref(
                            || {
                                // Warm the run up past its first episodes so the tables hold labels.
                                let mut s = session(profile, algorithm, grid);
                                for _ in 0..2_000 {
                                    s.step();
                                }
                                s
                            },
                            |s| {
                                for _ in 0..STEPS {
                                    black_box(s.step().map(|o| o.reward));
                                }
                            },
                            criterion::BatchSize::LargeInput,
                        );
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

criterion_group!(benches, steps, paper_experiment);
criterion_main!(benches);
