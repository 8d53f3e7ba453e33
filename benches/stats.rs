//! The studentized range distribution and the full analysis at the sizes the project uses
//! (15 runs per method, 50 episodes per method) and at a large size (10 000 per method).

use amps_lab::stats::{Group, StudentizedRange, analyze, q_crit};
use criterion::{Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use std::hint::black_box;

fn groups(per_group: usize) -> Vec<Group> {
    let mut rng = Pcg64Mcg::seed_from_u64(7);
    let mut uniform = move || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    [
        ("AMPS", 1.6, 0.5),
        ("Best Action", 10.6, 3.8),
        ("Similarity", 8.0, 2.3),
    ]
    .into_iter()
    .map(|(name, mean, sd)| {
        // Irwin–Hall: the sum of 12 uniforms minus 6 is close to a standard normal.
        let values = (0..per_group)
            .map(|_| mean + sd * ((0..12).map(|_| uniform()).sum::<f64>() - 6.0))
            .collect();
        Group::new(name, values)
    })
    .collect()
}

fn studentized_range(c: &mut Criterion) {
    let dist = StudentizedRange::new(3, 42.0).expect("valid parameters");
    c.bench_function("ptukey cdf q=3.5 k=3 df=42", |b| {
        b.iter(|| dist.cdf(black_box(3.5)))
    });
    c.bench_function("ptukey sf q=9.38 k=3 df=147", |b| {
        let dist = StudentizedRange::new(3, 147.0).expect("valid parameters");
        b.iter(|| dist.sf(black_box(9.376_691_627)))
    });
    c.bench_function("ptukey cdf q=3 k=3 df=inf", |b| {
        let dist = StudentizedRange::new(3, f64::INFINITY).expect("valid parameters");
        b.iter(|| dist.cdf(black_box(3.0)))
    });
    c.bench_function("q_crit 0.95 k=3 df=42", |b| {
        b.iter(|| q_crit(black_box(0.95), 3, 42.0))
    });
}

fn analysis(c: &mut Criterion) {
    for per_group in [15, 50, 10_000] {
        let data = groups(per_group);
        c.bench_function(&format!("analyze 3x{per_group}"), |b| {
            b.iter(|| analyze(black_box(&data)))
        });
    }
}

criterion_group!(benches, studentized_range, analysis);
criterion_main!(benches);
