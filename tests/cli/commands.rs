//! The command line as a user meets it: determinism of results across thread counts, and one
//! clear line with the right exit code for every kind of bad input.

use assert_cmd::Command;
use std::path::Path;

fn amps() -> Command {
    Command::cargo_bin("amps-lab").unwrap()
}

fn experiment(out: &Path, threads: &str) {
    amps()
        .args([
            "experiment",
            "--runs",
            "6",
            "--seed",
            "42",
            "--threads",
            threads,
            "--out",
        ])
        .arg(out)
        .assert()
        .success();
}

#[test]
fn experiment_outputs_are_byte_identical_for_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("one"), dir.path().join("two"));
    experiment(&a, "1");
    experiment(&b, "2");
    for f in [
        "curves.csv",
        "summary.json",
        "learning-curves.svg",
        "learning-curves.png",
    ] {
        let (x, y) = (
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
        );
        assert!(!x.is_empty());
        assert_eq!(x, y, "{f} differs between --threads 1 and 2");
    }
    let csv = std::fs::read_to_string(a.join("curves.csv")).unwrap();
    assert!(csv.starts_with(
        "variant,algorithm,run,episode,attended,attended_steps,steps,reached,return,score,labels,"
    ));
    assert_eq!(csv.lines().count(), 1 + 3 * 6 * 50);
    let png = std::fs::read(a.join("learning-curves.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n") && png.len() > 10_000);
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["parameters"]["runs"], 6);
    assert_eq!(summary["table"].as_array().unwrap().len(), 3);
    assert!(summary["statistics"]["per_run"]["anova"]["p"].is_number());
}

#[test]
fn experiment_prints_the_table_in_the_papers_terms() {
    let dir = tempfile::tempdir().unwrap();
    let out = amps()
        .args([
            "experiment",
            "--profile",
            "seed-code",
            "--runs",
            "5",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    for s in [
        "profile seed-code",
        "score per run M (SD)",
        "paper AUC M (SD)",
        "Best Action",
        "Tukey HSD",
        "Games–Howell",
    ] {
        assert!(text.contains(s), "missing {s}:\n{text}");
    }
}

/// Bad input: one line on stderr, exit code 2 for usage errors and 1 for other failures.
fn fails(args: &[&str], code: i32, needle: &str) {
    let out = amps().args(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "{args:?}: {err}");
    assert!(
        err.contains(needle),
        "{args:?}: expected '{needle}' in: {err}"
    );
    assert!(!err.contains("panicked"), "{args:?}: {err}");
}

#[test]
fn bad_experiment_flags_are_usage_errors() {
    let out = tempfile::tempdir().unwrap();
    let o = out.path().to_str().unwrap();
    fails(
        &["experiment", "--algorithms", "amps,bogus", "--out", o],
        2,
        "bogus",
    );
    fails(
        &["experiment", "--profile", "nonsense", "--out", o],
        2,
        "nonsense",
    );
    fails(
        &["experiment", "--teacher", "robot", "--out", o],
        2,
        "robot",
    );
    fails(&["experiment", "--runs", "0", "--out", o], 2, "runs");
    fails(&["experiment", "--grid", "1", "--out", o], 2, "grid");
    fails(
        &["experiment", "--max-steps", "0", "--out", o],
        2,
        "max-steps",
    );
    fails(&["experiment", "--attention", "5-2", "--out", o], 2, "5-2");
    // A thread count far beyond any machine is a typo, refused before anything starts.
    for n in ["257", "100000", "-1"] {
        fails(&["experiment", "--threads", n, "--out", o], 2, "--threads");
        fails(
            &["sweep", "design.toml", "--threads", n, "--out", o],
            2,
            "--threads",
        );
    }
    fails(
        &["experiment", "--teacher", "human", "--out", o],
        2,
        "human",
    );
    fails(
        &["experiment", "--out", "/dev/null/results"],
        1,
        "/dev/null/results",
    );
}

#[test]
fn bad_stats_input_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let ok = write("ok.csv", "g,v\na,1\na,2\na,4\nb,3\nb,5\nb,9\n");
    fails(
        &["stats", &ok, "--group", "grp", "--value", "v"],
        2,
        r#"the columns are "g", "v""#,
    );
    fails(
        &[
            "stats",
            &write("nan.csv", "g,v\na,1\na,x\nb,3\nb,4\n"),
            "--group",
            "g",
            "--value",
            "v",
        ],
        1,
        "line 3",
    );
    fails(
        &[
            "stats",
            &write("one.csv", "g,v\na,1\nb,3\nb,4\n"),
            "--group",
            "g",
            "--value",
            "v",
        ],
        2,
        "a",
    );
    fails(
        &[
            "stats",
            &write("empty.csv", ""),
            "--group",
            "g",
            "--value",
            "v",
        ],
        1,
        "empty",
    );
    fails(
        &["stats", "/nonexistent.csv", "--group", "g", "--value", "v"],
        1,
        "/nonexistent.csv",
    );
    amps()
        .args(["stats", &ok, "--group", "g", "--value", "v", "--json"])
        .assert()
        .success();
}

#[test]
fn bad_session_files_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("x.jsonl");
    std::fs::write(&p, "hello\n").unwrap();
    fails(
        &["replay", p.to_str().unwrap(), "--verify"],
        1,
        "not an amps-lab session file",
    );
    fails(&["autoplay", "--headless", "--arm", "robot"], 2, "robot");
    fails(
        &["autoplay", "--headless", "--algorithm", "nope"],
        2,
        "nope",
    );
}

#[test]
fn sessions_lists_the_shipped_examples() {
    let out = amps()
        .args([
            "sessions",
            concat!(env!("CARGO_MANIFEST_DIR"), "/sessions"),
            "--json",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let rows: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = rows.as_array().unwrap();
    assert!(rows.len() >= 3);
    assert!(
        rows.iter()
            .any(|r| r["mode"] == "teach" && r["labels"].as_u64().unwrap() > 0)
    );
    assert!(rows.iter().all(|r| r["status"] == "finished"));
}

/// The recorded header's session configuration of the one session file in `dir`.
fn recorded_config(dir: &Path) -> serde_json::Value {
    let files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(files.len(), 1, "{files:?}");
    let text = std::fs::read_to_string(&files[0]).unwrap();
    let header: serde_json::Value = serde_json::from_str(text.lines().next().unwrap()).unwrap();
    header["config"].clone()
}

#[test]
fn set_reaches_autoplay_and_its_recording() {
    let out = amps()
        .args(["autoplay", "--headless", "--no-record"])
        .args(["--set", "alpha=0.5", "--episodes", "2"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(
        text.lines().filter(|l| l.starts_with("episode")).count(),
        2,
        "{text}"
    );

    let dir = tempfile::tempdir().unwrap();
    amps()
        .args(["autoplay", "--headless", "--episodes", "2", "--grid", "5"])
        .args([
            "--set",
            "alpha=0.5",
            "--set",
            "max-steps=auto",
            "--set",
            "seed=7",
        ])
        .arg("--sessions-dir")
        .arg(dir.path())
        .assert()
        .success();
    let config = recorded_config(dir.path());
    assert_eq!(config["profile"]["alpha"], 0.5);
    assert_eq!(config["profile"]["name"], "paper+alpha=0.5");
    assert_eq!(
        (&config["max-steps"], &config["seed"]),
        (&28.into(), &7.into())
    );
}

#[test]
fn a_bad_set_on_a_live_command_names_the_field_and_lists_the_valid_ones() {
    for needle in [
        "unknown field 'nosuch'",
        "grid, episodes, max-steps, seed",
        "alpha",
    ] {
        fails(
            &["autoplay", "--headless", "--no-record", "--set", "nosuch=1"],
            2,
            needle,
        );
    }
    // An experiment's run parameters are not a live session's.
    fails(
        &["autoplay", "--headless", "--no-record", "--set", "runs=3"],
        2,
        "unknown field 'runs'",
    );
    fails(
        &["autoplay", "--headless", "--no-record", "--set", "alpha=2"],
        2,
        "alpha",
    );
    if cfg!(feature = "tui") {
        fails(
            &["teach", "--no-record", "--set", "teacher=oracle"],
            2,
            "the teacher is you",
        );
    }
    // `auto` is accepted everywhere a step limit is.
    amps()
        .args(["autoplay", "--headless", "--no-record", "--episodes", "1"])
        .args(["--max-steps", "auto"])
        .assert()
        .success();
}

/// The names in a folder, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn a_bad_out_fails_before_any_run() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("results");
    std::fs::write(&file, "a file").unwrap();
    // A run this long would take hours: the error comes first.
    let out = amps()
        .args(["experiment", "--runs", "100000", "--out"])
        .arg(&file)
        .timeout(std::time::Duration::from_secs(20))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("is not a folder"), "{err}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "a file");
    // As root a read-only folder is writable anyway; for anyone else it is refused up front.
    let locked = dir.path().join("locked");
    std::fs::create_dir(&locked).unwrap();
    std::fs::write(locked.join("summary.json"), "old").unwrap();
    let mut perms = std::fs::metadata(&locked).unwrap().permissions();
    perms.set_readonly(true);
    std::fs::set_permissions(&locked, perms.clone()).unwrap();
    if std::fs::write(locked.join("probe"), "").is_err() {
        let out = amps()
            .args(["experiment", "--runs", "100000", "--out"])
            .arg(&locked)
            .timeout(std::time::Duration::from_secs(20))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(err.contains("cannot write in"), "{err}");
        assert_eq!(names(&locked), ["summary.json"]);
    }
    #[allow(clippy::permissions_set_readonly_false)]
    perms.set_readonly(false);
    std::fs::set_permissions(&locked, perms).unwrap();
}

#[test]
fn old_results_are_replaced_whole_or_left_untouched() {
    let dir = tempfile::tempdir().unwrap();
    let results = dir.path();
    std::fs::write(results.join("summary.json"), "old").unwrap();
    // A file that cannot be put in place (here a folder in its way) fails the whole write.
    std::fs::create_dir(results.join("learning-curves.svg")).unwrap();
    let run = || {
        amps()
            .args(["experiment", "--runs", "2", "--episodes", "3", "--out"])
            .arg(results)
            .output()
            .unwrap()
    };
    let out = run();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("learning-curves.svg"), "{err}");
    assert_eq!(names(results), ["learning-curves.svg", "summary.json"]);
    assert_eq!(
        std::fs::read_to_string(results.join("summary.json")).unwrap(),
        "old"
    );
    std::fs::remove_dir(results.join("learning-curves.svg")).unwrap();
    let out = run();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        names(results),
        [
            "curves.csv",
            "learning-curves.png",
            "learning-curves.svg",
            "summary.json"
        ]
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(results.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["parameters"]["runs"], 2);
}

#[test]
fn an_interrupted_experiment_writes_nothing() {
    crate::sweep_signals::stop_signals_at_default_in_children();
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("summary.json"), "old").unwrap();
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("amps-lab"))
        .args(["experiment", "--runs", "100000", "--out"])
        .arg(dir.path())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    crate::sweep_signals::wait_until_catching(child.id(), signal_hook::consts::SIGINT);
    let sent = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let start = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > std::time::Duration::from_secs(60) {
            child.kill().unwrap();
            panic!("still running 60 s after SIGINT");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert_eq!(
        err.trim(),
        "amps-lab: interrupted by SIGINT: no files written"
    );
    assert_eq!(names(dir.path()), ["summary.json"]);
    assert_eq!(
        std::fs::read_to_string(dir.path().join("summary.json")).unwrap(),
        "old"
    );
}

#[test]
fn an_edited_profile_is_never_reported_under_a_built_in_name() {
    let dir = tempfile::tempdir().unwrap();
    let out = amps()
        .args(["experiment", "--profile", "seed-code", "--set", "alpha=0.3"])
        .args(["--runs", "2", "--episodes", "3", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.starts_with("profile seed-code+alpha=0.3 ·"), "{text}");
    let curves = std::fs::read_to_string(dir.path().join("curves.csv")).unwrap();
    assert!(
        curves
            .lines()
            .skip(1)
            .all(|l| l.starts_with("seed-code+alpha=0.3,"))
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        summary["parameters"]["base"]["profile"]["name"],
        "seed-code+alpha=0.3"
    );
}

/// A disk that fills while curves.csv is being written (a 1 MiB tmpfs; mounting one needs
/// root, so elsewhere the test says so and passes): the error names the file, and the folder
/// is left as it was, with no partial file in it.
#[test]
fn a_disk_that_fills_during_the_runs_leaves_the_folder_as_it_was() {
    let dir = tempfile::tempdir().unwrap();
    let mounted = std::process::Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=1m", "tmpfs"])
        .arg(dir.path())
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        crate::common::tool_missing(
            "a tmpfs mount (root)",
            "a_disk_that_fills_during_the_runs_leaves_the_folder_as_it_was",
        );
        return;
    }
    std::fs::write(dir.path().join("summary.json"), "old").unwrap();
    // About 6 MB of curves.csv.
    let out = amps()
        .args(["experiment", "--runs", "300", "--threads", "1", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    let names_after = names(dir.path());
    let _ = std::process::Command::new("umount")
        .arg(dir.path())
        .status();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("curves.csv") && err.contains("No space left"),
        "{err}"
    );
    assert_eq!(names_after, ["summary.json"]);
}

#[test]
fn study_plan_prints_each_participants_order_under_neutral_names() {
    let out = amps()
        .args([
            "study",
            "plan",
            "docs/studies/attention-lapses.toml",
            "--participants",
            "12",
        ])
        .assert()
        .success();
    let text = String::from_utf8_lossy(&out.get_output().stdout).into_owned();
    let lines: Vec<&str> = text.lines().collect();
    assert!(
        lines[1].starts_with("participant") && lines[1].contains("Robot C"),
        "{text}"
    );
    assert!(
        lines[2].starts_with("P01") && lines[13].starts_with("P12"),
        "{text}"
    );
    assert!(text.contains("2 complete blocks"), "{text}");
    let out = amps()
        .args([
            "study",
            "plan",
            "docs/studies/attention-lapses.toml",
            "--participants",
            "4",
            "--json",
        ])
        .assert()
        .success();
    let v: serde_json::Value = serde_json::from_slice(&out.get_output().stdout).unwrap();
    assert_eq!(v["participants"][3]["id"], "P04");
    assert_eq!(v["counterbalance"], "latin-square");
    // A missing protocol is a usage error naming it.
    let out = amps()
        .args(["study", "plan", "missing.toml", "--participants", "2"])
        .assert()
        .code(2);
    assert!(String::from_utf8_lossy(&out.get_output().stderr).contains("missing.toml"));
}

/// Sizes that used to abort the process (exit 134, "memory allocation … failed") or grow
/// memory for minutes are usage errors that state the limit, before anything runs.
#[test]
fn sizes_past_their_limits_are_usage_errors_that_state_the_limit() {
    let out = tempfile::tempdir().unwrap();
    let o = out.path().join("o");
    let o = o.to_str().unwrap();
    fails(
        &["experiment", "--runs", "4294967295", "--out", o],
        2,
        "runs must be 1 to 1000000, got 4294967295",
    );
    fails(
        &[
            "experiment",
            "--runs",
            "1",
            "--set",
            "episodes=4294967295",
            "--out",
            o,
        ],
        2,
        "at most 200 MB",
    );
    fails(
        &[
            "experiment",
            "--runs",
            "1",
            "--set",
            "episodes=1000001",
            "--algorithms",
            "amps",
            "--out",
            o,
        ],
        2,
        "episodes must be 1 to 1000000",
    );
    fails(
        &[
            "autoplay",
            "--headless",
            "--no-record",
            "--arm",
            "none",
            "--episodes",
            "4294967295",
        ],
        2,
        "episodes must be 1 to 1000000",
    );
    let dir = tempfile::tempdir().unwrap();
    let runs = dir.path().join("runs.toml");
    std::fs::write(
        &runs,
        "algorithms = [\"amps\"]\nruns = 4294967295\n[[part]]\nname = \"p\"\nmode = \"one-at-a-time\"\n\
         factor = [{ field = \"grid\", levels = [5] }]\n",
    )
    .unwrap();
    fails(
        &["sweep", runs.to_str().unwrap(), "--out", o],
        2,
        "runs must be 1 to 1000000",
    );
    // 8 factorial factors of 10 levels: 10⁸ cells.
    let factor = format!(
        "{{ field = \"seed\", levels = [{}] }}",
        (0..10)
            .map(|i| i.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    let cells = dir.path().join("cells.toml");
    std::fs::write(
        &cells,
        format!(
            "algorithms = [\"amps\"]\nruns = 1\n[[part]]\nname = \"p\"\nmode = \"factorial\"\nfactor = [{}]\n",
            vec![factor; 8].join(", ")
        ),
    )
    .unwrap();
    fails(
        &["sweep", cells.to_str().unwrap(), "--out", o],
        2,
        "its factors make 100000000 cells; a sweep part has at most 10000",
    );
}
