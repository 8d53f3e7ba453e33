//! `amps-lab sweep` stopped by a signal, as a user meets it: the cells finished are kept in the
//! cache and a rerun runs only the rest; a cell cut short is not taken as done; a signal the
//! shell started it ignoring (`nohup`, a background job) stays ignored; a part name that cannot
//! name its files fails before anything runs. The real binary is driven and every wait polls
//! for a condition (a cell's file appears, the process ends) with a generous deadline.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const RUNS: usize = 6;
const ALGORITHMS: usize = 2;
const CELLS: usize = 16;

/// One part of 16 distinct cells (the base and 15 seeds), each a few dozen runs' work.
fn seeds_design() -> String {
    let seeds: Vec<String> = (1..CELLS).map(|s| s.to_string()).collect();
    format!(
        "algorithms = [\"amps\", \"best-action\"]\nruns = {RUNS}\n\n[[part]]\nname = \"seeds\"\n\
         mode = \"one-at-a-time\"\nprofile = \"paper\"\nset = {{ episodes = 30 }}\n\
         factor = [{{ field = \"seed\", levels = [{}] }}]\n",
        seeds.join(", ")
    )
}

/// [`seeds_design`] with a 17th cell after the others that no test waits for: 200,000 runs of
/// each algorithm, minutes of work however fast the machine (a sweep stops between runs, so a
/// signal ends it in a moment). A signal sent once the first cell is cached thus always finds
/// the sweep running, where with the 16 alone an optimised build had finished them all in
/// 85 ms, before the signal came.
fn endless_design() -> String {
    seeds_design().replace(" }]\n", " }, { field = \"runs\", levels = [200000] }]\n")
}

/// The children these tests start must begin with the stop signals at their default: a test
/// runner started under `nohup` (SIGHUP ignored) or in a script's background (SIGINT ignored)
/// would hand that on, and the binary keeps what it inherits. A handler in this process is
/// reset to the default by `exec`, where an ignored signal stays ignored; it only sets a flag,
/// so this process goes on ignoring them in effect.
pub fn stop_signals_at_default_in_children() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        for signal in amps_lab::signals::ignored_stop_signals() {
            let unused = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
            signal_hook::flag::register(signal, unused).unwrap();
        }
    });
}

/// Waits (polling, with a generous deadline) until process `pid` catches `signal`: its handler
/// is in place, so a signal sent now is the program's to answer, however slowly a loaded
/// machine started it. Linux's `/proc/PID/status` lists the caught signals as `SigCgt`.
pub fn wait_until_catching(pid: u32, signal: i32) {
    let start = Instant::now();
    loop {
        let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
        let caught = status
            .lines()
            .find_map(|l| l.strip_prefix("SigCgt:"))
            .and_then(|mask| u64::from_str_radix(mask.trim(), 16).ok())
            .unwrap_or(0);
        if caught & (1 << (signal - 1)) != 0 {
            return;
        }
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "process {pid} never caught signal {signal}"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn binary() -> PathBuf {
    assert_cmd::cargo::cargo_bin("amps-lab")
}

/// The cached cells: `cells/KEY.json`, not the writers' hidden temporary files.
fn cached(out: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(out.join("cells")) else {
        return Vec::new();
    };
    let mut files: Vec<PathBuf> = entries
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let name = p.file_name().unwrap().to_string_lossy();
            name.ends_with(".json") && !name.starts_with('.')
        })
        .collect();
    files.sort();
    files
}

/// Poll until `done` holds, or fail after two minutes (a loaded machine is slow, not stuck).
fn wait_until(child: &mut Child, what: &str, mut done: impl FnMut(&mut Child) -> bool) {
    let start = Instant::now();
    while !done(child) {
        if start.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            panic!("gave up waiting for {what}");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn wait_for_cells(child: &mut Child, out: &Path, at_least: usize) {
    wait_until(child, &format!("{at_least} cached cells"), |child| {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the sweep ended before {at_least} cells were cached"
        );
        cached(out).len() >= at_least
    });
}

fn send(child: &Child, signal: &str) {
    let sent = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success(), "kill -{signal}");
}

/// The exit code and stderr of a child once it has ended.
fn ended(mut child: Child) -> (Option<i32>, String) {
    wait_until(&mut child, "the sweep to end", |c| {
        c.try_wait().unwrap().is_some()
    });
    let out = child.wait_with_output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn spawn(mut command: Command) -> Child {
    stop_signals_at_default_in_children();
    command
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn sweep(design: &Path, out: &Path) -> Command {
    let mut c = Command::new(binary());
    c.arg("sweep")
        .arg(design)
        .arg("--out")
        .arg(out)
        .args(["--threads", "1"]);
    c
}

/// Every cached cell is whole: all of its runs, for every algorithm.
fn assert_whole(out: &Path) {
    for file in cached(out) {
        let record: serde_json::Value =
            serde_json::from_slice(&std::fs::read(&file).unwrap()).unwrap();
        assert_eq!(
            record["rows"].as_array().unwrap().len(),
            RUNS * ALGORITHMS,
            "{}",
            file.display()
        );
    }
    let partial = std::fs::read_dir(out.join("cells"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".partial"))
        .count();
    assert_eq!(partial, 0, "no temporary file is left behind");
}

#[test]
fn a_signal_stops_a_sweep_keeping_the_cells_done_and_a_rerun_runs_the_rest() {
    let dir = tempfile::tempdir().unwrap();
    let design = dir.path().join("seeds.toml");
    std::fs::write(&design, endless_design()).unwrap();
    assert_ne!(endless_design(), seeds_design());
    let cheap = dir.path().join("cheap.toml");
    std::fs::write(&cheap, seeds_design()).unwrap();
    for (signal, code) in [("INT", 130), ("TERM", 143), ("HUP", 129)] {
        let out = dir.path().join(format!("out-{signal}"));
        let mut child = spawn(sweep(&design, &out));
        wait_for_cells(&mut child, &out, 1);
        send(&child, signal);
        let (exit, stderr) = ended(child);
        assert_eq!(exit, Some(code), "SIG{signal}: {stderr}");
        let done = cached(&out).len();
        assert!((1..=CELLS).contains(&done), "{stderr}");
        let left = CELLS + 1 - done;
        assert_eq!(
            stderr,
            format!(
                "amps-lab: interrupted by SIG{signal}: {done} of {} cells done and kept in \
                 {}; {left} not run and no tables written (the same command runs the {left} \
                 left)\n",
                CELLS + 1,
                out.join("cells").display()
            )
        );
        assert_whole(&out);
        assert!(!out.join("runs.csv").exists(), "no table is written");
        if signal == "INT" {
            // The design without its endless cell: the cells cached are read, the rest run.
            let rerun = sweep(&cheap, &out).output().unwrap();
            let stdout = String::from_utf8_lossy(&rerun.stdout);
            assert!(
                rerun.status.success(),
                "{}",
                String::from_utf8_lossy(&rerun.stderr)
            );
            assert!(
                stdout.contains(&format!("{} run now, {done} already done", CELLS - done)),
                "{stdout}"
            );
            let rows = std::fs::read_to_string(out.join("runs.csv")).unwrap();
            assert_eq!(rows.lines().count(), 1 + CELLS * RUNS * ALGORITHMS);
        }
    }
}

/// A shell starts a background job with SIGINT ignored and `nohup` starts its command with
/// SIGHUP ignored: the sweep keeps both ignored (the kernel discards them; it used to go on
/// caching cells after each), and still stops on SIGTERM, the signal it was not told to
/// ignore. Had it caught SIGINT or SIGHUP, the first would have stopped it and SIGTERM, a
/// second signal, ended it at once without its message; had it reset them to the default,
/// they would have killed it.
#[test]
fn signals_the_shell_ignored_stay_ignored() {
    let dir = tempfile::tempdir().unwrap();
    let design = dir.path().join("seeds.toml");
    std::fs::write(&design, endless_design()).unwrap();
    let out = dir.path().join("out");
    let mut shell = Command::new("sh");
    shell
        .args(["-c", "trap '' INT HUP; exec \"$0\" \"$@\""])
        .arg(binary())
        .arg("sweep")
        .arg(&design)
        .arg("--out")
        .arg(&out)
        .args(["--threads", "1"]);
    let mut child = spawn(shell);
    // A cell cached: the sweep set its handlers before it ran any.
    wait_for_cells(&mut child, &out, 1);
    let status = std::fs::read_to_string(format!("/proc/{}/status", child.id())).unwrap();
    let mask = |field: &str| {
        let hex = status.lines().find_map(|l| l.strip_prefix(field)).unwrap();
        u64::from_str_radix(hex.trim(), 16).unwrap()
    };
    let (ignored, caught) = (mask("SigIgn:"), mask("SigCgt:"));
    for (signal, number) in [("INT", 2), ("HUP", 1)] {
        let bit = 1u64 << (number - 1);
        assert!(
            ignored & bit != 0 && caught & bit == 0,
            "SIG{signal}: {status}"
        );
        send(&child, signal);
    }
    assert!(caught & (1 << (15 - 1)) != 0, "SIGTERM is caught: {status}");
    send(&child, "TERM");
    let (exit, stderr) = ended(child);
    assert_eq!(exit, Some(143), "{stderr}");
    assert!(
        stderr.starts_with("amps-lab: interrupted by SIGTERM: "),
        "{stderr}"
    );
    assert_whole(&out);
}

/// A part name is checked before any cell runs: one too long to name its figures' files (it
/// used to run every cell and then fail on "File name too long"), one with a control
/// character, two that make the same file name. Each is a usage error naming the part, and no
/// cell was run.
#[test]
fn a_bad_or_duplicate_part_name_fails_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    let long = "p".repeat(70_000);
    let cases = [
        (
            seeds_design().replace("name = \"seeds\"", &format!("name = \"{long}\"")),
            vec![
                "part 'pppppppppppppppppppppppppppppppppppppppp…'",
                "file names would be 70011 bytes, above 221",
                "its name has 70000 characters",
            ],
        ),
        (
            seeds_design().replace("name = \"seeds\"", "name = \"see\\nds\""),
            vec!["part name 'see\\nds' has a control character"],
        ),
        (
            format!(
                "{}{}",
                seeds_design(),
                seeds_design()
                    .split_once("[[part]]")
                    .map(|(_, p)| format!("[[part]]{}", p.replace("\"seeds\"", "\"seeds!\"")))
                    .unwrap()
            ),
            vec![
                "parts 'seeds' and 'seeds!' need different names: both would write figures/seeds-*",
            ],
        ),
    ];
    for (i, (text, needles)) in cases.iter().enumerate() {
        let design = dir.path().join(format!("bad-{i}.toml"));
        std::fs::write(&design, text).unwrap();
        let out = dir.path().join(format!("out-{i}"));
        let o = sweep(&design, &out).output().unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        for needle in needles {
            assert!(stderr.contains(needle), "expected {needle:?} in {stderr}");
        }
        assert!(
            stderr.len() < 400,
            "the name is not printed whole: {stderr}"
        );
        assert!(!out.exists(), "nothing ran: {}", out.display());
    }
}
