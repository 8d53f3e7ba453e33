//! `teacher-fit` as a user runs it: fit recorded sessions of the simulated human, write the
//! teacher file once, and teach with it through `--teacher FILE.toml`.

use assert_cmd::Command;
use predicates::prelude::PredicateBooleanExt;
use predicates::str::contains;
use std::path::Path;

fn amps() -> Command {
    Command::cargo_bin("amps-lab").unwrap()
}

fn record(file: &Path, seed: &str) {
    amps()
        .args([
            "autoplay",
            "--headless",
            "--arm",
            "none",
            "--teacher",
            "simulated-human",
            "--credit",
            "delay-window:200-1000",
            "--episodes",
            "8",
            "--seed",
            seed,
            "--record",
        ])
        .arg(file)
        .assert()
        .success();
}

#[test]
fn the_fitted_teacher_file_teaches_and_is_never_overwritten() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.jsonl"), dir.path().join("b.jsonl"));
    record(&a, "1");
    record(&b, "2");
    let out = dir.path().join("teacher.toml");
    let fit = |out: &Path| {
        amps()
            .arg("teacher-fit")
            .args([&a, &b])
            .arg("--out")
            .arg(out)
            .assert()
    };
    let said = fit(&out)
        .success()
        .stdout(contains("fitted 2 sessions"))
        .stdout(contains("label rate"))
        .stdout(contains("delay mean"))
        .stdout(contains("95% bootstrap intervals"))
        // The default person errs: its correctness is inside its bounds, by the bootstrap.
        .stdout(contains("likelihood-ratio").not())
        .get_output()
        .stdout
        .clone();
    // Byte-identical on another run.
    let again = dir.path().join("again.toml");
    assert_eq!(fit(&again).success().get_output().stdout, {
        let text = String::from_utf8(said).unwrap();
        text.replace("teacher.toml", "again.toml").into_bytes()
    });
    assert_eq!(std::fs::read(&out).unwrap(), std::fs::read(&again).unwrap());
    fit(&out).failure().stderr(contains("already exists"));
    // The file is a teacher.
    amps()
        .args(["autoplay", "--headless", "--arm", "none", "--no-record"])
        .args(["--episodes", "2", "--teacher"])
        .arg(&out)
        .assert()
        .success()
        .stdout(contains("episode   2"));
    let text = std::fs::read_to_string(&out).unwrap();
    let inline = text
        .lines()
        .find_map(|l| l.strip_prefix("# --set '"))
        .and_then(|l| l.strip_suffix('\''))
        .expect("the --set form");
    amps()
        .args(["autoplay", "--headless", "--arm", "none", "--no-record"])
        .args(["--episodes", "1", "--set", inline])
        .assert()
        .success();
}

#[test]
fn bad_teacher_files_and_sessions_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.toml");
    amps()
        .args(["autoplay", "--headless", "--no-record", "--teacher"])
        .arg(&missing)
        .assert()
        .code(2)
        .stderr(contains("missing.toml"));
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "kind = \"simulated-human\"\ncorrectness = 2\n").unwrap();
    amps()
        .args(["autoplay", "--headless", "--no-record", "--teacher"])
        .arg(&bad)
        .assert()
        .code(2)
        .stderr(contains("bad.toml"));
    let old = Path::new(env!("CARGO_MANIFEST_DIR")).join("sessions/example-teach-paper-amps.jsonl");
    amps()
        .arg("teacher-fit")
        .arg(&old)
        .arg("--out")
        .arg(dir.path().join("t.toml"))
        .assert()
        .failure()
        .stderr(contains("1.2"));
    amps().arg("teacher-fit").assert().code(2);
}

/// The shipped teaching session's six presses all disagree with the oracle on every step they
/// could be for: the fit puts the correctness at 0, where the bootstrap's interval would have
/// no width, and says what six presses allow instead; its operator never looked away, which
/// is said as such (the spells used to read 0.0 s).
#[test]
fn a_correctness_at_its_bound_is_not_reported_as_certain() {
    let dir = tempfile::tempdir().unwrap();
    let shipped =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("sessions/example-teach-timed-paper-amps.jsonl");
    let out = amps()
        .arg("teacher-fit")
        .arg(shipped)
        .arg("--out")
        .arg(dir.path().join("t.toml"))
        .assert()
        .success()
        .stdout(contains("6 key labels"))
        .stdout(contains("likelihood-ratio test"))
        // Nor is a person never seen to look away said to watch for 0 s.
        .stdout(contains("watching       never seen to look away in "))
        .stdout(contains("looking away   none seen"))
        .get_output()
        .stdout
        .clone();
    let text = String::from_utf8(out).unwrap();
    let line = text.lines().find(|l| l.starts_with("correctness")).unwrap();
    assert!(
        line.starts_with("correctness    0.000  [0.000, 0."),
        "{line}"
    );
    assert!(!line.contains("[0.000, 0.000]"), "{line}");
}
