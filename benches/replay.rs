//! Opening and seeking a long recording: `SessionIndex::build` on a 1,000,000-step session
//! (targets: under a second and 300 MB) and `frame(k)` at random steps, and at the end of the
//! longest episode (target: under 10 ms). The session is recorded in the setup, with no arm.

use amps_lab::driver::Driver;
use amps_lab::learner::Algorithm;
use amps_lab::profile::ProfileName;
use amps_lab::record::index::SessionIndex;
use amps_lab::record::writer::Recorder;
use amps_lab::record::{ArmInfo, EndReason, Header};
use amps_lab::session::{Session, SessionConfig};
use criterion::{Criterion, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

const STEPS: u64 = 1_000_000;

/// Record an autoplay session of at least [`STEPS`] steps into `dir`.
fn record(dir: &Path) -> PathBuf {
    let mut c = SessionConfig::new(ProfileName::Paper.profile(), Algorithm::Amps);
    c.episodes = u32::MAX;
    c.seed = 1;
    let header = Header::new(
        "autoplay",
        c.clone(),
        ArmInfo {
            kind: amps_lab::arm::ArmKind::None,
            address: None,
            calibration: None,
        },
    );
    let path = dir.join("long.jsonl");
    let rec = Recorder::create(&path, &header).expect("a temp file");
    let mut d = Driver::new(Session::new(c).expect("a valid config"), None, Some(rec));
    while d.session().steps_taken() < STEPS {
        d.tick(Duration::ZERO, 1024);
    }
    d.finish(EndReason::Quit);
    path
}

/// A `/proc/self/status` field in MB (Linux), e.g. `VmHWM`, the peak resident set.
fn status_mb(field: &str) -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with(field))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

/// Peak memory of one index build: the peak resident set is reset first (Linux
/// `clear_refs`), so the figure is the process's baseline plus what the build needed.
fn report_memory(path: &Path) {
    let reset = std::fs::write("/proc/self/clear_refs", "5").is_ok();
    let before = status_mb("VmRSS");
    let idx = SessionIndex::build(path).expect("the recorded file indexes");
    let peak = status_mb("VmHWM");
    let heap = (idx.step_offsets.capacity() * 8
        + idx.episodes.capacity() * std::mem::size_of_val(&idx.episodes[0])) as f64
        / (1024.0 * 1024.0);
    let size = std::fs::metadata(path).map_or(0, |m| m.len()) as f64 / (1024.0 * 1024.0);
    eprintln!(
        "replay index: {} steps, {} episodes, file {size:.0} MB; index heap {heap:.1} MB; \
         resident before {:.1} MB, peak during build {:.1} MB{}",
        idx.steps(),
        idx.episodes.len(),
        before.unwrap_or(f64::NAN),
        peak.unwrap_or(f64::NAN),
        if reset {
            ""
        } else {
            " (peak not reset: includes the recording)"
        }
    );
}

fn replay(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("a temp dir");
    let path = record(dir.path());
    report_memory(&path);
    let idx = SessionIndex::build(&path).expect("the recorded file indexes");

    let mut g = c.benchmark_group("replay");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(20));
    g.bench_function("index 1M steps", |b| {
        b.iter(|| SessionIndex::build(black_box(&path)).expect("indexes"));
    });
    g.finish();

    let mut rng = Pcg64Mcg::seed_from_u64(7);
    let ks: Vec<u64> = (0..1000)
        .map(|_| {
            // A random episode, then a random step in it.
            let e = rng.random_range(0..idx.episodes.len() - 1);
            let (a, b) = (idx.episodes[e].first_step, idx.episodes[e + 1].first_step);
            rng.random_range(a..b)
        })
        .collect();
    let longest_end = idx
        .episodes
        .windows(2)
        .max_by_key(|w| w[1].first_step - w[0].first_step)
        .map_or(0, |w| w[1].first_step - 1);
    let mut g = c.benchmark_group("replay");
    let mut i = 0;
    g.bench_function("frame at a random episode", |b| {
        b.iter(|| {
            i = (i + 1) % ks.len();
            idx.frame(black_box(ks[i]))
                .expect("the step is in the file")
        });
    });
    g.bench_function("frame at the end of the longest episode", |b| {
        b.iter(|| {
            idx.frame(black_box(longest_end))
                .expect("the step is in the file")
        });
    });
    g.finish();
}

criterion_group!(benches, replay);
criterion_main!(benches);
