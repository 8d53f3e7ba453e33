//! `amps-lab reproduce` at its default size (1000 runs × 3 algorithms × 2 profiles, with the
//! paper's raw data and every statistic), and the drawing of its five figures.

use amps_lab::reproduce::reproduce;
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn reproduction(c: &mut Criterion) {
    let mut group = c.benchmark_group("reproduce");
    group.sample_size(10);
    group.bench_function("1000 runs, both profiles", |b| {
        b.iter(|| reproduce(black_box(1000), None).expect("reproduction"))
    });
    let r = reproduce(200, None).expect("reproduction");
    group.bench_function("five figures, SVG and PNG", |b| {
        b.iter(|| r.figures().expect("figures"))
    });
    group.finish();
}

criterion_group!(benches, reproduction);
criterion_main!(benches);
