//! Sessions taught by the simulated human hold its presses as a person's: each a key label
//! with its press time, credited by the driver as the console credits a key. `--verify`
//! reproduces the run from those inputs (the human's own presses are not made again), and
//! `recredit` reads them under another rule.

use amps_lab::driver::{Driver, Phase};
use amps_lab::feedback::LabelValue;
use amps_lab::human::HumanModel;
use amps_lab::learner::{Algorithm, Decision};
use amps_lab::live::{ArmSpec, LiveOptions, Mode, Recording, build_driver};
use amps_lab::profile::Profile;
use amps_lab::record::recredit::recredit;
use amps_lab::record::verify::{VerifyError, verify};
use amps_lab::record::{EndReason, Event, reader::SessionReader};
use amps_lab::session::{Input, Session, SessionConfig};
use amps_lab::teacher::{LabelSource, Teacher};
use amps_lab::timing::CreditRule;
use std::path::{Path, PathBuf};
use std::time::Duration;

const WINDOW: CreditRule = CreditRule::DelayWindow {
    min_ms: 200,
    max_ms: 1500,
};

fn config(credit: CreditRule, seed: u64) -> SessionConfig {
    let mut c = SessionConfig::new(Profile::paper(), Algorithm::Amps);
    c.profile.teacher = Teacher::SimulatedHuman(HumanModel::default());
    c.profile.credit = credit;
    c.episodes = 6;
    c.seed = seed;
    c
}

/// Headless autoplay as `autoplay --headless --arm none` runs it: virtual time at the
/// config's speed, recorded into `file`.
pub(super) fn record(c: SessionConfig, file: &Path) -> Driver {
    let opts = LiveOptions {
        arm: ArmSpec::None,
        cell_length: 0.03,
        calibrate_here: false,
        sim_faults: Default::default(),
        recording: Recording::File(file.into()),
    };
    let speed = c.speed;
    let mut d = build_driver(Mode::Autoplay, c, &opts, |_| unreachable!()).unwrap();
    d.set_virtual_pace(speed);
    while d.phase() != &Phase::Finished {
        d.tick(Duration::ZERO, 64);
    }
    d.finish(EndReason::Finished).unwrap().check().unwrap();
    d
}

/// The decisions, and each input as (press time, value, credited step).
fn read(path: &Path) -> (Vec<Decision>, Vec<(u64, LabelValue, u64)>) {
    let mut reader = SessionReader::open(path).unwrap();
    let (mut decisions, mut presses) = (Vec::new(), Vec::new());
    while let Some(e) = reader.next_event() {
        match e.unwrap().1 {
            Event::Step(s) => decisions.push(s.decision),
            Event::Input(a) => {
                let Input::Label { value, source } = a.input else {
                    panic!("the simulated human only presses + and -: {a:?}");
                };
                assert_eq!(source, LabelSource::Key);
                presses.push((
                    a.pressed.expect("a press time"),
                    value,
                    a.target.unwrap().index,
                ));
            }
            _ => {}
        }
    }
    (decisions, presses)
}

#[test]
fn its_presses_are_recorded_as_key_labels_with_their_times_and_the_file_verifies() {
    let dir = tempfile::tempdir().unwrap();
    for (credit, speed) in [(WINDOW, 1.0), (CreditRule::Immediate, 2.0)] {
        let file = dir.path().join(format!("{speed}.jsonl"));
        let mut c = config(credit, 3);
        c.speed = speed;
        let d = record(c.clone(), &file);
        let (decisions, presses) = read(&file);
        let labels = d.session().labels_given();
        assert!(labels > 30, "{labels} labels in six episodes");
        assert_eq!(presses.len() as u64, labels, "every label is a press");
        assert!(
            presses.windows(2).all(|w| w[0].0 <= w[1].0),
            "in time order"
        );
        // The recorded run is the batch run: handing the presses to the driver credits them
        // where the session itself would have.
        let mut batch = Session::new(c).unwrap();
        let mut batch_decisions = Vec::new();
        while let Some(out) = batch.step() {
            batch_decisions.push(out.decision);
        }
        assert_eq!(decisions, batch_decisions, "{credit}");
        assert_eq!(batch.labels_given(), labels);
        let report = verify(&file).unwrap();
        assert_eq!(report.inputs, labels);
        assert!(!report.incomplete);
    }
}

#[test]
fn verify_reads_its_presses_from_the_file_and_refuses_a_file_missing_one() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("human.jsonl");
    record(config(WINDOW, 5), &file);
    let text = std::fs::read_to_string(&file).unwrap();
    let press = text
        .lines()
        .position(|l| l.starts_with("{\"event\":\"input\""))
        .expect("an input line");
    let cut: String = text
        .lines()
        .enumerate()
        .filter(|&(i, _)| i != press)
        .map(|(_, l)| format!("{l}\n"))
        .collect();
    let damaged = dir.path().join("cut.jsonl");
    std::fs::write(&damaged, cut).unwrap();
    let e = verify(&damaged).unwrap_err();
    assert!(matches!(e, VerifyError::Mismatch { .. }), "{e}");
}

#[test]
fn recredit_reads_its_presses_under_another_rule() {
    let dir = tempfile::tempdir().unwrap();
    let source: PathBuf = dir.path().join("human.jsonl");
    record(config(WINDOW, 9), &source);
    let (decisions, presses) = read(&source);
    // Under the rule it was taught with: the same run.
    let same = dir.path().join("same.jsonl");
    recredit(&source, WINDOW, &same).unwrap();
    assert_eq!(read(&same), (decisions.clone(), presses.clone()));
    verify(&same).unwrap();
    // Immediately: the same presses, each on the step on screen when it came (never an
    // earlier one than the window gave), and a file that verifies.
    let now = dir.path().join("now.jsonl");
    let r = recredit(&source, CreditRule::Immediate, &now).unwrap();
    verify(&now).unwrap();
    let (_, moved) = read(&now);
    // The run goes another way from the first moved press, so it may end sooner or later
    // than the recorded steps: the presses it holds are the recorded ones from the start.
    assert!(moved.len() as u64 + r.dropped <= presses.len() as u64);
    assert!(
        moved.len() > presses.len() / 2,
        "{} of {}",
        moved.len(),
        presses.len()
    );
    let times = |p: &[(u64, LabelValue, u64)]| p.iter().map(|x| (x.0, x.1)).collect::<Vec<_>>();
    assert_eq!(times(&moved), times(&presses[..moved.len()]));
    assert!(
        moved.iter().zip(&presses).any(|(m, p)| m.2 > p.2),
        "a delay of 700 ms at one step per second: some presses land on the next step"
    );
}

/// Recorded by the build before the human's delays were drawn by inversion instead of
/// Box–Muller (`autoplay --headless --arm none --seed 5 --episodes 4`, the simulated human
/// watching 8 s and away 4 s on average, at 2 steps/s): its lapses, which the file does not
/// hold, are re-drawn from the human's stream between its delays, so the file verifies only
/// while a delay takes as many draws as it did.
#[test]
fn a_file_recorded_before_the_delay_sampler_changed_still_verifies() {
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/sessions/fixtures/simulated-human-lapses-1.2.jsonl");
    let (decisions, presses) = read(&file);
    assert!(
        decisions.iter().any(|d| !d.situation.attending)
            && decisions.iter().any(|d| d.situation.attending),
        "the person looks away and back"
    );
    let report = verify(&file).unwrap();
    assert_eq!(report.steps, decisions.len() as u64);
    assert_eq!(report.inputs, presses.len() as u64);
    assert!(!report.incomplete);
}
