//! Session files: what recording adds per step, how fast a recording verifies and a session
//! resumes, and how soon a headless run stops on SIGINT with its file finalised.

use amps_lab::driver::Driver;
use amps_lab::learner::Algorithm;
use amps_lab::live::Resumed;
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

/// `--resume`'s rebuild of a 100,000-step session (the target is under a second).
fn resumption(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("resume.jsonl");
    // Paper episodes end early once learnt: enough of them for 100,000 steps.
    let mut episodes = 2_500;
    while record(&path, episodes) < 100_000 {
        std::fs::remove_file(&path).unwrap();
        episodes *= 2;
    }
    let steps = verify(&path).unwrap().steps;
    let mut g = c.benchmark_group("resume");
    g.throughput(Throughput::Elements(steps));
    g.sample_size(10);
    g.bench_function(format!("rebuild {steps} steps"), |b| {
        b.iter(|| Resumed::open(&path, amps_lab::live::Mode::Autoplay, 1).unwrap())
    });
    g.finish();
}

/// From SIGINT to the exit of `autoplay --headless` with its recording finalised (the target
/// is 100 ms). Measures the real binary, mid-run.
fn interruption(c: &mut Criterion) {
    use std::io::{BufRead, BufReader};
    use std::process::{Command, Stdio};
    use std::time::Instant;
    let dir = tempfile::tempdir().unwrap();
    let mut g = c.benchmark_group("interrupt");
    g.sample_size(10);
    g.bench_function("SIGINT to exit, headless autoplay", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                let mut child = Command::new(env!("CARGO_BIN_EXE_amps-lab"))
                    .args([
                        "autoplay",
                        "--headless",
                        "--arm",
                        "none",
                        "--episodes",
                        "100000000",
                    ])
                    .arg("--sessions-dir")
                    .arg(dir.path())
                    .stdout(Stdio::piped())
                    .stderr(Stdio::null())
                    .spawn()
                    .unwrap();
                // Running: it has printed its first episode.
                let mut out = BufReader::new(child.stdout.take().unwrap());
                out.read_line(&mut String::new()).unwrap();
                let drain =
                    std::thread::spawn(move || std::io::copy(&mut out, &mut std::io::sink()));
                // Timed from when `kill` has delivered the signal.
                let kill = Command::new("kill")
                    .args(["-INT", &child.id().to_string()])
                    .status()
                    .unwrap();
                assert!(kill.success());
                let sent = Instant::now();
                child.wait().unwrap();
                total += sent.elapsed();
                drain.join().unwrap().unwrap();
            }
            total
        })
    });
    g.finish();
}

/// `teacher-fit` on a million steps taught by the simulated human (its presses as a person's,
/// through the driver), read into the fit's observations as a file's events are: the fit with
/// its bootstrap intervals, not the reading of the file (measured by `verification` above).
/// Target: under 2 s.
fn teacher_fitting(c: &mut Criterion) {
    use amps_lab::human::HumanModel;
    use amps_lab::task::Grid;
    use amps_lab::teacher::Teacher;
    use amps_lab::teacher_fit::Observer;
    let mut config = config(1);
    config.profile.teacher = Teacher::SimulatedHuman(HumanModel::default());
    config.profile.credit = amps_lab::timing::CreditRule::DelayWindow {
        min_ms: 200,
        max_ms: 1000,
    };
    config.episodes = 1_000_000;
    let mut observer = Observer::new();
    observer.begin(Grid::new(config.grid).unwrap());
    let mut d = Driver::new(Session::new(config).unwrap(), None, None);
    d.set_virtual_pace(1.0);
    while d.session().steps_taken() < 1_000_000 {
        // A tick's step, then the presses it applied: the order of a recording's lines.
        let report = d.tick(Duration::ZERO, 1);
        if report.steps == 1 {
            observer.step(d.last_outcome().unwrap());
        }
        for a in &report.applied {
            observer.input(&a.applied);
        }
    }
    let fit = observer.clone().fit().unwrap();
    eprintln!(
        "teacher-fit of {} steps ({} key labels): {} passes over the presses",
        fit.steps, fit.labels, fit.iterations
    );
    let mut g = c.benchmark_group("teacher-fit");
    g.sample_size(10);
    g.throughput(Throughput::Elements(1_000_000));
    g.bench_function("1M steps", |b| {
        b.iter_batched(
            || observer.clone(),
            |o| black_box(o.fit().unwrap()),
            criterion::BatchSize::LargeInput,
        )
    });
    g.finish();
}

criterion_group!(
    benches,
    recording,
    verification,
    resumption,
    interruption,
    teacher_fitting
);
criterion_main!(benches);
