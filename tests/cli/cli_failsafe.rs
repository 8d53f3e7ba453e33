//! The real binary where things go wrong around it: no terminal, a closed or full stdout,
//! signals, faults that never clear, flags that cannot work. Each ends with one clear line and
//! the right exit code, never a panic, and leaves no half-made file behind.

use assert_cmd::Command;
use std::io::{BufRead as _, BufReader};
use std::process::Stdio;

const BIN: &str = env!("CARGO_BIN_EXE_amps-lab");

fn amps() -> Command {
    Command::cargo_bin("amps-lab").unwrap()
}

/// The command's first line on stderr, asserting the exit code and that it did not panic.
fn fails(cmd: &mut Command, code: i32) -> String {
    failed(&cmd.output().unwrap(), code)
}

fn failed(out: &std::process::Output, code: i32) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(code), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    stderr.lines().next().unwrap_or_default().to_owned()
}

fn files_in(dir: &std::path::Path) -> usize {
    std::fs::read_dir(dir).map_or(0, |d| d.count())
}

/// Without a terminal a console cannot start; a build without the console says so instead.
#[cfg(feature = "tui")]
#[test]
fn the_consoles_need_a_terminal_and_say_what_to_run_instead() {
    let dir = tempfile::tempdir().unwrap();
    let sessions = dir.path().join("sessions");
    for (args, hint) in [
        (vec!["teach"], "autoplay --headless"),
        (vec![], "autoplay --headless"),
        (vec!["autoplay", "--episodes", "2"], "--headless"),
    ] {
        let err = fails(
            amps()
                .args(&args)
                .arg("--sessions-dir")
                .arg(&sessions)
                .write_stdin(""),
            1,
        );
        assert!(
            err.contains("needs a terminal") && err.contains(hint),
            "{err}"
        );
    }
    assert_eq!(files_in(&sessions), 0, "no recording is started");
    let shipped = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/sessions/example-teach-paper-amps.jsonl"
    );
    let err = fails(amps().args(["replay", shipped]).write_stdin(""), 1);
    assert!(err.contains("--verify"), "{err}");
}

#[cfg(not(feature = "tui"))]
#[test]
fn a_build_without_the_console_says_what_to_run_instead() {
    let shipped = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/sessions/example-teach-paper-amps.jsonl"
    );
    for (args, hint) in [
        (vec![], "see --help"),
        (
            vec!["autoplay", "--episodes", "2", "--no-record"],
            "--headless",
        ),
        (vec!["replay", shipped], "--verify"),
    ] {
        let err = fails(amps().args(&args).write_stdin(""), 2);
        assert!(err.contains("no console") && err.contains(hint), "{err}");
    }
}

/// A headless autoplay of `episodes` recording into `file`, its stdout and stderr piped.
fn spawn_headless(episodes: u32, file: &std::path::Path) -> std::process::Child {
    std::process::Command::new(BIN)
        .args([
            "autoplay",
            "--headless",
            "--episodes",
            &episodes.to_string(),
        ])
        .arg("--record")
        .arg(file)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

#[test]
fn a_closed_pipe_ends_headless_autoplay_quietly_with_its_file_finalised() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("piped.jsonl");
    let mut child = spawn_headless(5000, &file);
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    assert!(first.starts_with("episode   1 "), "{first}");
    // The reader goes away, as `| head -1` does.
    let out = child.wait_with_output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&file).unwrap();
    let last = text.lines().last().unwrap();
    assert!(
        last.contains("\"end\"") && last.contains("interrupted"),
        "{last}"
    );
    amps()
        .arg("replay")
        .arg(&file)
        .arg("--verify")
        .assert()
        .success();
}

/// The command run with its stdout on `/dev/full`, as a full disk is.
fn to_full_disk(args: &[&str]) -> std::process::Output {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    std::process::Command::new(BIN)
        .args(args)
        .stdout(full)
        .stderr(Stdio::piped())
        .output()
        .unwrap()
}

/// A full stdout is a failure that says it is stdout (it used to be the bare "No space left
/// on device", as if a file had filled the disk).
#[test]
fn a_full_stdout_is_an_error_not_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("results");
    for args in [
        &["arm", "pose", "--cell", "0,0"][..],
        &["autoplay", "--headless", "--no-record", "--episodes", "2"],
        &["experiment", "--runs", "1", "--out", out.to_str().unwrap()],
        &["completions", "bash"],
    ] {
        let err = failed(&to_full_disk(args), 1);
        assert!(
            err.contains("cannot write to stdout: No space left"),
            "{args:?}: {err}"
        );
    }
}

/// The signal rule (docs/conventions.md): SIGINT, SIGTERM and SIGHUP each end a headless run
/// with its file finalised as interrupted (it verifies), every episode line printed, a word on
/// stderr naming the signal, and exit code 128 + the signal. (SIGINT and SIGTERM used to exit
/// 0; SIGHUP killed the run with no `end` event.)
#[test]
fn stop_signals_end_a_headless_run_with_an_interrupted_file_that_verifies() {
    crate::sweep_signals::stop_signals_at_default_in_children();
    let dir = tempfile::tempdir().unwrap();
    for (signal, code) in [("INT", 130), ("TERM", 143), ("HUP", 129)] {
        let file = dir.path().join(format!("interrupted-{signal}.jsonl"));
        let mut child = spawn_headless(100_000, &file);
        let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
        // Episodes are printed as they end, long before the run does.
        assert!(lines.next().unwrap().unwrap().starts_with("episode   1 "));
        let pid = child.id().to_string();
        std::process::Command::new("kill")
            .args([&format!("-{signal}"), &pid])
            .status()
            .unwrap();
        let rest: Vec<String> = lines.map(Result::unwrap).collect();
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "SIG{signal}: {stderr}");
        assert!(
            stderr.contains(&format!("interrupted by SIG{signal}")),
            "{stderr}"
        );
        assert!(
            rest.last().unwrap().starts_with("interrupted after "),
            "{rest:?}"
        );
        let episodes = rest.iter().filter(|l| l.starts_with("episode")).count();
        assert!(episodes < 99_000, "stopped early: {episodes} more episodes");
        let text = std::fs::read_to_string(&file).unwrap();
        let end = text.lines().last().unwrap();
        assert!(
            end.contains("\"end\"") && end.contains("interrupted"),
            "{end}"
        );
        // Every episode the file ended was printed (none lost on stdout).
        let ended: u64 = serde_json::from_str::<serde_json::Value>(end).unwrap()["episodes"]
            .as_u64()
            .unwrap();
        assert_eq!(episodes as u64 + 1, ended, "SIG{signal}");
        amps()
            .arg("replay")
            .arg(&file)
            .arg("--verify")
            .assert()
            .success();
    }
}

#[test]
fn faults_that_never_clear_end_the_run_with_the_cause() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("faulty.jsonl");
    let err = fails(
        amps()
            .args([
                "autoplay",
                "--headless",
                // Nearly every grip misses (the simulator refuses a rate of 1); the run is
                // seeded, and ten misses in a row come in its first episode.
                "--sim-faults",
                "0.99,0",
                "--record",
            ])
            .arg(&file)
            .timeout(std::time::Duration::from_secs(60)),
        1,
    );
    assert!(
        err.contains("gave up in episode 1") && err.contains("the gripper missed the cup"),
        "{err}"
    );
    let text = std::fs::read_to_string(&file).unwrap();
    assert!(text.lines().last().unwrap().contains("\"end\""));
}

#[test]
fn flags_that_cannot_work_are_usage_errors_naming_the_flag() {
    for (args, needle) in [
        (
            vec!["autoplay", "--headless", "--speed", "2"],
            "--speed does nothing with --headless",
        ),
        (
            vec!["autoplay", "--headless", "--theme", "light", "--paused"],
            "--paused, --theme do nothing",
        ),
        (
            vec!["autoplay", "--headless", "--pause-between-episodes"],
            "--pause-between-episodes does nothing with --headless",
        ),
        // The participant view is for teaching: autoplay does not offer it.
        (
            vec!["autoplay", "--participant"],
            "unexpected argument '--participant'",
        ),
        (
            vec!["autoplay", "--headless", "--sim-faults", "1,0"],
            "below 1",
        ),
        (
            vec!["autoplay", "--headless", "--sim-faults", "0.1"],
            "MISS,ABORT",
        ),
        (
            vec!["autoplay", "--headless", "--attention", "1-5,60-70"],
            "names episode 60, but the run has 50 episodes",
        ),
        (
            vec!["autoplay", "--headless", "--attention", "0-4"],
            "count from 1",
        ),
        (
            vec!["autoplay", "--headless", "--grid", "200"],
            "--arm none",
        ),
        (
            vec![
                "autoplay",
                "--headless",
                "--arm",
                "none",
                "--cell-length",
                "0.05",
            ],
            "--cell-length",
        ),
        (vec!["autoplay", "--headless", "--calibrate-here"], "kortex"),
        (
            vec!["teach", "--no-record", "--teacher", "oracle"],
            "the teacher is you",
        ),
        (
            vec!["replay", "x.jsonl", "--verify", "--speed", "max"],
            "--speed does nothing with --verify",
        ),
    ] {
        if args[0] == "teach" && cfg!(not(feature = "tui")) {
            continue;
        }
        let dir = tempfile::tempdir().unwrap();
        let mut cmd = amps();
        cmd.args(&args).current_dir(dir.path());
        if args[0] == "autoplay" {
            cmd.arg("--no-record");
        }
        let err = fails(&mut cmd, 2);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn documented_forms_are_accepted() {
    amps()
        .args([
            "autoplay",
            "--headless",
            "--no-record",
            "--episodes",
            "2",
            "--sim-faults",
            "0.05,0.02",
        ])
        .assert()
        .success();
    let out = amps().args(["completions", "bash"]).output().unwrap();
    assert!(out.status.success());
    let script = String::from_utf8(out.stdout).unwrap();
    assert!(script.contains("amps-lab") && script.contains("autoplay"));
}

#[test]
fn the_user_config_file_sets_defaults_and_a_broken_one_is_named() {
    let home = tempfile::tempdir().unwrap();
    let dir = home.path().join("amps-lab");
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("config.toml");
    let runs = home.path().join("runs");
    std::fs::write(
        &config,
        format!("sessions-dir = \"{}\"\narm = \"none\"\n", runs.display()),
    )
    .unwrap();
    amps()
        .env("XDG_CONFIG_HOME", home.path())
        .args(["autoplay", "--headless", "--episodes", "1"])
        .assert()
        .success();
    assert_eq!(files_in(&runs), 1, "recorded where the config says");
    let file = std::fs::read_dir(&runs).unwrap().next().unwrap().unwrap();
    let header = std::fs::read_to_string(file.path()).unwrap();
    assert!(header.lines().next().unwrap().contains("\"kind\":\"none\""));
    std::fs::write(&config, "theme = \"light\"\nsped = 2\n").unwrap();
    let err = fails(
        amps()
            .env("XDG_CONFIG_HOME", home.path())
            .args(["autoplay", "--headless", "--no-record"]),
        1,
    );
    assert!(err.contains("line 2, key 'sped'"), "{err}");
}

/// Messages that named the wrong thing or hid a failure: `--help` into a full stdout is a
/// failure that says "stdout" (it exited 0), and `--set seed=` takes every seed `--seed` takes.
#[test]
fn help_into_a_full_stdout_fails_and_set_takes_every_seed() {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let out = std::process::Command::new(BIN)
        .arg("--help")
        .stdout(full)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("stdout"), "{stderr}");
    amps()
        .args(["autoplay", "--headless", "--no-record", "--arm", "none"])
        .args(["--episodes", "1", "--set", "seed=18446744073709551615"])
        .assert()
        .success();
}

/// A run killed with SIGKILL cannot remove its temporary `curves.csv`: the next run into the
/// folder names it, with the dead process, and leaves it (another machine's live files may
/// share a folder); a temporary file of a running process is not named.
#[test]
fn a_partial_file_left_by_a_killed_run_is_named_by_the_next_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let mut killed = std::process::Command::new(BIN)
        .args(["experiment", "--runs", "100000", "--threads", "1", "--out"])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let partial = || {
        std::fs::read_dir(&out).ok().and_then(|entries| {
            entries
                .filter_map(Result::ok)
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .find(|n| n.starts_with(".curves.csv.") && n.ends_with(".partial"))
        })
    };
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    let left = loop {
        if let Some(name) = partial() {
            break name;
        }
        assert!(std::time::Instant::now() < deadline, "no partial file");
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    killed.kill().unwrap();
    killed.wait().unwrap();
    // A live process's temporary file (this test's own id) is not named.
    let live = format!(".runs.csv.{}-0123456789abcdef.partial", std::process::id());
    std::fs::write(out.join(&live), "").unwrap();

    let o = amps()
        .args(["experiment", "--runs", "2", "--set", "episodes=3", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{o:?}");
    let err = String::from_utf8_lossy(&o.stderr);
    let pid = killed.id();
    assert!(
        err.contains(&format!(
            "{left} was left by process {pid}, which is not running"
        )),
        "{err}"
    );
    assert!(!err.contains(&live), "{err}");
    assert!(out.join(&left).exists(), "named, not removed");
}
