//! `teacher-fit` gives back the simulated human it is fitted to: sessions recorded by the
//! simulated human with known parameters (its presses recorded as a person's) recover them.

use super::simulated_human::record;
use amps_lab::driver::{Driver, Phase};
use amps_lab::human::{DelayModel, HumanModel, Lapses};
use amps_lab::learner::Algorithm;
use amps_lab::profile::Profile;
use amps_lab::session::{Session, SessionConfig};
use amps_lab::task::Grid;
use amps_lab::teacher::Teacher;
use amps_lab::teacher_fit::{Estimate, FitError, Observer, TeacherFit, fit_files};
use amps_lab::timing::CreditRule;
use std::path::PathBuf;
use std::time::Duration;

/// Not the defaults, so that a fit that returned them would fail.
const KNOWN: HumanModel = HumanModel {
    correctness: 0.8,
    label_rate: 0.45,
    delay_ms: DelayModel {
        mean: 900.0,
        sd: 400.0,
    },
    lapses: Lapses {
        attending_s: 40.0,
        away_s: 8.0,
    },
};

/// A session of `episodes` episodes by the simulated human at one step per second, under a
/// window that a 900 ms delay often falls outside of.
fn known(seed: u64, episodes: u32) -> SessionConfig {
    let mut c = SessionConfig::new(Profile::paper(), Algorithm::Amps);
    c.profile.teacher = Teacher::SimulatedHuman(KNOWN);
    c.profile.credit = CreditRule::DelayWindow {
        min_ms: 200,
        max_ms: 1000,
    };
    c.episodes = episodes;
    c.seed = seed;
    c
}

/// The session `c` read into `observer` as `teacher-fit` reads its recording, but from the
/// driver that would record it (`--arm none`, virtual time at the config's speed): each tick's
/// step, then the inputs it applied (the presses of the steps before), the order of the
/// file's lines. No file is written and read
/// back, which was most of the round trip's time in a debug build;
/// `a_file_is_fitted_as_its_session_observed_in_memory` holds the two readings equal.
fn observe(observer: &mut Observer, c: SessionConfig) {
    observer.begin(
        Grid::new(c.grid)
            .unwrap()
            .with_wall_bumps(c.profile.wall_bumps),
    );
    let speed = c.speed;
    let mut d = Driver::new(Session::new(c).unwrap(), None, None);
    d.set_virtual_pace(speed);
    while d.phase() != &Phase::Finished {
        let report = d.tick(Duration::ZERO, 1);
        if report.steps == 1 {
            observer.step(d.last_outcome().unwrap());
        }
        for a in &report.applied {
            observer.input(&a.applied);
        }
    }
    observer.end();
}

#[test]
fn a_file_is_fitted_as_its_session_observed_in_memory() {
    let dir = tempfile::tempdir().unwrap();
    let files: Vec<PathBuf> = (0..2)
        .map(|seed| {
            let file = dir.path().join(format!("{seed}.jsonl"));
            record(known(seed, 12), &file);
            file
        })
        .collect();
    let mut observer = Observer::new();
    (0..2).for_each(|seed| observe(&mut observer, known(seed, 12)));
    assert_eq!(observer.fit().unwrap(), fit_files(&files).unwrap());
}

fn near(e: Estimate, truth: f64, within: f64, what: &str) {
    assert!(
        (e.value - truth).abs() <= within,
        "{what}: {} is not within {within} of {truth}",
        e.value
    );
    assert!(e.low <= e.value && e.value <= e.high, "{what}: {e:?}");
}

/// The acceptance at its full size: 20 sessions of 50 episodes (about 20 000 steps).
#[test]
fn twenty_sessions_by_a_known_human_give_its_parameters_back() {
    let mut observer = Observer::new();
    (0..20).for_each(|seed| observe(&mut observer, known(seed, 50)));
    let fit: TeacherFit = observer.clone().fit().unwrap();
    near(fit.correctness, KNOWN.correctness, 0.05, "correctness");
    near(fit.label_rate, KNOWN.label_rate, 0.05, "label rate");
    near(fit.delay_mean, KNOWN.delay_ms.mean, 100.0, "mean delay");
    near(fit.delay_sd, KNOWN.delay_ms.sd, 100.0, "delay sd");
    near(fit.attending_s, KNOWN.lapses.attending_s, 8.0, "watching");
    near(fit.away_s, KNOWN.lapses.away_s, 2.0, "looking away");
    // The window credits many of these presses to the step after the one judged: read
    // through it, the teacher looks less often right than it is.
    assert!(
        fit.agreement_credited < fit.correctness.value - 0.05,
        "{fit:?}"
    );
    // The intervals are about the data: the truth is inside them.
    for (e, truth, what) in [
        (fit.label_rate, KNOWN.label_rate, "label rate"),
        (fit.correctness, KNOWN.correctness, "correctness"),
        (fit.delay_mean, KNOWN.delay_ms.mean, "mean delay"),
        (fit.delay_sd, KNOWN.delay_ms.sd, "delay sd"),
    ] {
        assert!(
            e.low <= truth && truth <= e.high,
            "{what}: {e:?} misses {truth}"
        );
    }
    // The teacher file is that teacher, and the same every time.
    let text = fit.teacher_toml();
    let teacher: Teacher = toml::from_str(&text).unwrap();
    assert_eq!(teacher, Teacher::SimulatedHuman(fit.model()));
    assert_eq!(observer.fit().unwrap().teacher_toml(), text);
}

/// The intervals say how far a fit can be from the truth: over 24 sets of 5 sessions by the
/// known human, each set's 95% intervals hold the truth in most sets, and they are as wide as
/// the estimates' spread from set to set says they must be. A bootstrap that held each press's
/// shares of its candidates at the fit gave the delay intervals about a quarter as wide,
/// which held its truth in 8 of these 24 sets (docs/credit.md).
#[test]
fn the_intervals_are_as_wide_as_the_fits_spread_from_set_to_set() {
    const SETS: u64 = 24;
    let fits: Vec<TeacherFit> = (0..SETS)
        .map(|set| {
            let mut observer = Observer::new();
            (set * 5..set * 5 + 5).for_each(|seed| observe(&mut observer, known(seed, 50)));
            observer.fit().unwrap()
        })
        .collect();
    let truths = [
        (KNOWN.delay_ms.mean, "mean delay"),
        (KNOWN.delay_ms.sd, "delay sd"),
        (KNOWN.correctness, "correctness"),
    ];
    for (i, (truth, what)) in truths.into_iter().enumerate() {
        let e: Vec<Estimate> = fits
            .iter()
            .map(|f| [f.delay_mean, f.delay_sd, f.correctness][i])
            .collect();
        let covered = e
            .iter()
            .filter(|e| e.low <= truth && truth <= e.high)
            .count();
        assert!(
            covered >= 20,
            "{what}: {covered} of {SETS} intervals hold {truth}"
        );
        let n = SETS as f64;
        let mean = e.iter().map(|e| e.value).sum::<f64>() / n;
        let spread = (e.iter().map(|e| (e.value - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        let half_width = e.iter().map(|e| (e.high - e.low) / 2.0).sum::<f64>() / n;
        let ratio = half_width / (1.96 * spread);
        assert!(
            (0.6..1.6).contains(&ratio),
            "{what}: intervals ±{half_width:.4} on average, where the fits' spread ({spread:.4}) \
             asks for ±{:.4}",
            1.96 * spread
        );
    }
}

/// `human`'s session of `episodes` episodes at one step per second, credited immediately.
fn by(human: HumanModel, seed: u64, episodes: u32) -> SessionConfig {
    let mut c = known(seed, episodes);
    c.profile.teacher = Teacher::SimulatedHuman(human);
    c.profile.credit = CreditRule::Immediate;
    c
}

/// A person who labels every step watched, always rightly, fits to a correctness of 1 in
/// every resample: the interval says how far below 1 that many presses allow, not
/// `[1.000, 1.000]`. (Its label rate is not at 1: the press on the session's last step comes
/// after the session has ended.)
#[test]
fn a_teacher_who_labels_every_step_rightly_is_not_reported_certain_to_be_right() {
    let flawless = HumanModel {
        correctness: 1.0,
        label_rate: 1.0,
        delay_ms: DelayModel {
            mean: 300.0,
            sd: 60.0,
        },
        lapses: Lapses {
            attending_s: 60.0,
            away_s: 0.0,
        },
    };
    let mut observer = Observer::new();
    observe(&mut observer, by(flawless, 3, 6));
    let fit = observer.fit().unwrap();
    assert!(
        fit.correctness_at_bound && !fit.label_rate_at_bound,
        "{fit:?}"
    );
    assert_eq!(fit.labels + 1, fit.watched, "{fit:?}");
    assert!(fit.label_rate.low < fit.label_rate.value, "{fit:?}");
    let c = fit.correctness;
    assert!(c.high == 1.0 && c.low < 1.0 && c.low > 0.95, "{c:?}");
    let report = fit.report();
    assert!(
        report.ends_with(
            "; correctness at its bound: the values a likelihood-ratio test does not reject"
        ),
        "{report}"
    );
    assert!(!report.contains("[1.000, 1.000]"), "{report}");
}

/// A person who looked away and was not seen to look back before the recording ended: the
/// spell away has no estimate (its likeliest length is unbounded) and is said to be so, with
/// the least it can be, where it read as a spell of e¹² s.
#[test]
fn a_look_away_never_seen_to_end_is_said_to_be_so() {
    let gone = HumanModel {
        lapses: Lapses {
            attending_s: 15.0,
            away_s: 1.0e6,
        },
        ..KNOWN
    };
    let mut observer = Observer::new();
    observe(&mut observer, by(gone, 5, 12));
    let fit = observer.fit().unwrap();
    assert_eq!(fit.changes, [1, 0], "{fit:?}");
    assert!(fit.away_seen_s > 10.0, "{fit:?}");
    let report = fit.report();
    let line = report
        .lines()
        .find(|l| l.starts_with("looking away"))
        .unwrap();
    let least = fit.away_seen_s / -(0.05f64.ln());
    assert_eq!(
        line,
        format!(
            "looking away   never seen to look back in {:.0} s away: a mean spell of {least:.1} \
             s or more (95%)",
            fit.away_seen_s
        )
    );
    assert!(report.contains("(1 looks away seen)"), "{report}");
}

#[test]
fn files_it_cannot_fit_are_named() {
    let shipped = |name: &str| {
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("sessions")
            .join(name)
    };
    // A 1.0 file has no times.
    let e = fit_files(&[shipped("example-teach-paper-amps.jsonl")]).unwrap_err();
    assert!(matches!(e, FitError::NoTimes { .. }), "{e}");
    assert!(e.to_string().contains("1.2"), "{e}");
    // The oracle presses no keys.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("oracle.jsonl");
    let mut c = SessionConfig::new(Profile::paper(), Algorithm::Amps);
    c.episodes = 2;
    record(c, &file);
    let e = fit_files(&[file]).unwrap_err();
    assert!(matches!(e, FitError::NoLabels), "{e}");
    // Not a session at all.
    let junk = dir.path().join("junk.jsonl");
    std::fs::write(&junk, "not json\n").unwrap();
    assert!(matches!(fit_files(&[junk]).unwrap_err(), FitError::Read(_)));
    // The shipped timed teaching session is a person's: it fits.
    let fit = fit_files(&[shipped("example-teach-timed-paper-amps.jsonl")]).unwrap();
    assert_eq!(fit.labels, 6);
}
