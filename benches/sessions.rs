//! Session files: what recording adds per step, and how fast a recording verifies.

use amps_lab::driver::Driver;
use amps_lab::learner::Algorithm;
use amps_lab::profile::Profile;
use amps_lab::record::verify::verify;
use amps_lab::record::writer::Recorder;
use amps_lab::record::{ArmInfo, EndReason, Header};
use amps_lab::session::{Session, SessionConfig};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

fn config(episodes: u32) -> SessionConfig {
    let mut c = SessionConfig::new(Profile::paper(), Algorithm::Similarity);
    c.episodes = episodes;
    c
}

fn header(c: &SessionConfig) -> Header {
    Header::new(
        "autoplay",
        c.clone(),
        ArmInfo {
            kind: amps_lab::arm::ArmKind::None,
            address: None,
            calibration: None,
        },
    )
}

fn record(path: &Path, episodes: u32) -> u64 {
    let c = config(episodes);
    let rec = Recorder::create(path, &header(&c)).unwrap();
    let mut d = Driver::new(Session::new(c).unwrap(), None, Some(rec));
    while d.tick(Duration::ZERO, 100_000).steps > 0 {}
    let steps = d.session().steps_taken();
    d.finish(EndReason::Finished);
    steps
}

fn recording(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let mut g = c.benchmark_group("recording");
    g.throughput(Throughput::Elements(1));
    g.bench_function("step without recording", |b| {
        let mut s = Session::new(config(u32::MAX)).unwrap();
        b.iter(|| black_box(s.step().map(|o| o.reward)));
    });
    let mut files = 0;
    g.bench_function("step and record it", |b| {
        let c = config(u32::MAX);
        files += 1;
        let mut rec = Recorder::create(
            &dir.path().join(format!("bench-{files}.jsonl")),
            &header(&c),
        )
        .unwrap();
        let mut s = Session::new(c).unwrap();
        b.iter(|| {
            let out = s.step().unwrap();
            rec.write_step(out);
        });
    });
    g.finish();
}

fn verification(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("verify.jsonl");
    let steps = record(&path, 10_000);
    let mut g = c.benchmark_group("verify");
    g.throughput(Throughput::Elements(steps));
    g.sample_size(10);
    g.bench_function(format!("{steps} steps"), |b| {
        b.iter(|| verify(&path).unwrap())
    });
    g.finish();
}

criterion_group!(benches, recording, verification);
criterion_main!(benches);
