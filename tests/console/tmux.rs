//! End to end: the real binary in a tmux pane (120×40, and 80×24 where the small screen is
//! the point), driven by keys and read back with `tmux capture-pane`. Only what needs a real
//! terminal is here (the alternate screen restored, signals, a hang-up, the binary's files);
//! timing and frames are the scripted loop's tests, in virtual time. Every wait polls the pane
//! for a condition with a generous deadline. Without tmux these tests are skipped with a
//! notice, and fail when `AMPS_REQUIRE_TOOLS=1` (as CI sets it).
#![cfg(feature = "tui")]

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_amps-lab");

/// A private tmux server, killed when the test ends however it ends.
struct Tmux {
    socket: String,
}

impl Tmux {
    fn start(name: &str, dir: &Path, args: &str) -> Option<Tmux> {
        Tmux::start_sized(name, dir, args, (120, 40))
    }

    fn start_sized(name: &str, dir: &Path, args: &str, (w, h): (u16, u16)) -> Option<Tmux> {
        if Command::new("tmux").arg("-V").output().is_err() {
            assert!(
                std::env::var_os("AMPS_REQUIRE_TOOLS").is_none_or(|v| v != "1"),
                "tmux is not installed and AMPS_REQUIRE_TOOLS=1: the console test {name} cannot run"
            );
            eprintln!("tmux is not installed: skipping the end-to-end console test {name}");
            return None;
        }
        let t = Tmux {
            socket: format!("amps-tui-{name}-{}", std::process::id()),
        };
        // The pane outlives the program, so its exit code and the restored screen can be read.
        let script = format!(
            "cd '{}' && env XDG_STATE_HOME='{}/state' NO_COLOR= TERM=xterm-256color '{BIN}' {args}; echo \"EXIT=$?\"; sleep 600",
            dir.display(),
            dir.display()
        );
        let ok = t
            .cmd(&[
                "new-session",
                "-d",
                "-x",
                &w.to_string(),
                "-y",
                &h.to_string(),
                &script,
            ])
            .status
            .success();
        assert!(ok, "tmux new-session failed");
        Some(t)
    }

    fn cmd(&self, args: &[&str]) -> std::process::Output {
        Command::new("tmux")
            .arg("-L")
            .arg(&self.socket)
            .args(args)
            .output()
            .expect("tmux runs")
    }

    fn keys(&self, keys: &[&str]) {
        let mut args = vec!["send-keys", "-t", "0"];
        args.extend_from_slice(keys);
        assert!(self.cmd(&args).status.success());
    }

    /// The pane, captured until two captures running agree (four at most): one taken while
    /// the program writes a frame shows it half drawn, part new and part old (under load, a
    /// capture of the study's first task lacked what the rest of its frame shows). A screen
    /// that never stands still gives its last capture.
    fn pane(&self) -> String {
        let capture = || {
            String::from_utf8_lossy(&self.cmd(&["capture-pane", "-p", "-t", "0"]).stdout)
                .into_owned()
        };
        let mut last = capture();
        for _ in 0..3 {
            let next = capture();
            if next == last {
                break;
            }
            last = next;
        }
        last
    }

    fn format(&self, f: &str) -> String {
        String::from_utf8_lossy(&self.cmd(&["display-message", "-p", "-t", "0", f]).stdout)
            .trim()
            .to_string()
    }

    /// Poll the pane until `done` holds for it, at most `secs` (generous: the machine may be
    /// loaded); the pane then, or a failure naming `what` with the pane.
    fn poll(&self, what: &str, secs: u64, mut done: impl FnMut(&str) -> bool) -> String {
        let end = Instant::now() + Duration::from_secs(secs);
        loop {
            let p = self.pane();
            if done(&p) {
                return p;
            }
            assert!(
                Instant::now() < end,
                "waited {secs}s for {what}; the pane:\n{p}"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    /// Wait until the pane shows `text`.
    fn wait_for(&self, text: &str, secs: u64) -> String {
        self.poll(&format!("{text:?}"), secs, |p| p.contains(text))
    }

    /// Wait until one frame shows every one of `texts`: what a test asserts of a frame is
    /// waited for as a whole, not one string and then the rest of a capture that may be half
    /// drawn, or a frame before the rest arrives.
    fn wait_for_all(&self, texts: &[&str], secs: u64) -> String {
        self.poll(&format!("{texts:?} together"), secs, |p| {
            texts.iter().all(|t| p.contains(t))
        })
    }

    /// Wait until the pane no longer shows `text`.
    fn wait_gone(&self, text: &str, secs: u64) -> String {
        self.poll(&format!("{text:?} to go"), secs, |p| !p.contains(text))
    }

    /// Wait until `done` holds (something outside the pane, such as the session file).
    fn wait_until(&self, what: &str, secs: u64, mut done: impl FnMut() -> bool) {
        self.poll(what, secs, |_| done());
    }

    /// The program exited 0 and left the terminal as it found it.
    fn assert_clean_exit(&self) -> String {
        let p = self.wait_for("EXIT=", 30);
        assert!(p.contains("EXIT=0"), "{p}");
        assert_eq!(
            self.format("#{alternate_on}"),
            "0",
            "left the alternate screen"
        );
        assert_eq!(
            self.format("#{cursor_flag}"),
            "1",
            "the cursor is visible again"
        );
        assert!(
            !p.contains("ATTENTION"),
            "the console is gone from the screen:\n{p}"
        );
        p
    }

    /// The pid of the program (the pane's shell's child).
    fn program_pid(&self) -> u32 {
        let shell = self.format("#{pane_pid}");
        let children = std::fs::read_to_string(format!("/proc/{shell}/task/{shell}/children"))
            .expect("linux /proc");
        children
            .split_whitespace()
            .next()
            .and_then(|p| p.parse().ok())
            .expect("the program runs")
    }
}

impl Drop for Tmux {
    fn drop(&mut self) {
        let _ = self.cmd(&["kill-server"]);
    }
}

fn session_file(dir: &Path) -> String {
    let entries: Vec<_> = std::fs::read_dir(dir.join("sessions"))
        .expect("a sessions folder")
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(entries.len(), 1, "{entries:?}");
    std::fs::read_to_string(&entries[0]).unwrap()
}

/// The arm panel shows the simulated Gen3's six joint angles and its tool position.
fn assert_arm_panel(pane: &str) {
    assert!(pane.contains("Arm · sim"), "{pane}");
    for j in ["J1", "J2", "J3", "J4", "J5", "J6"] {
        assert!(pane.contains(j), "{j} missing:\n{pane}");
    }
    assert!(pane.contains('°') && pane.contains("tool x"), "{pane}");
}

#[test]
fn teach_attention_labels_help_and_quit() {
    let dir = tempfile::tempdir().unwrap();
    let Some(t) = Tmux::start("teach", dir.path(), "teach --paused") else {
        return;
    };
    let p = t.wait_for_all(
        &[
            "ATTENTION ON",
            "TEACH",
            "◎",
            "● cup",
            "labels 0",
            "No step yet",
            "tool x",
        ],
        20,
    );
    assert_arm_panel(&p);

    let joints = |p: &str| -> String {
        p.lines()
            .filter(|l| l.contains("J1") || l.contains("J2") || l.contains("J3"))
            .map(|l| l.rsplit('│').nth(1).unwrap_or_default().to_string())
            .collect()
    };
    let before = joints(&t.wait_for("holding", 20));
    t.keys(&["."]);
    t.wait_for("from (0,0)", 30);
    t.wait_for("ep 1 step 1 at (0,0)", 30);
    // Two moves from the start cell, half each.
    let p = t.wait_for_all(
        &[
            "holding", "Pr_q", "Pr_c", "AMPS", "boost", "final", "▶", "0.500",
        ],
        20,
    );
    assert_ne!(joints(&p), before, "the arm moved:\n{p}");
    assert_arm_panel(&p);

    t.keys(&["+"]);
    t.wait_for("labels 1", 30);
    t.keys(&["a"]);
    t.wait_for("ATTENTION OFF", 30);
    t.keys(&["."]);
    t.wait_for("step 2 at", 30);
    t.keys(&["-"]);
    t.wait_for_all(&["labels 2", "ATTENTION ON", "turned ATTENTION ON"], 30);

    t.keys(&["?"]);
    t.wait_for_all(&["Keys · TEACH", "toggle the teacher's attention"], 30);
    t.keys(&["?"]);
    let p = t.wait_gone("Keys · TEACH", 30);
    assert_arm_panel(&p);

    t.keys(&["q"]);
    t.wait_for("Quit? 2 labels given", 30);
    t.keys(&["y"]);
    let p = t.assert_clean_exit();
    assert!(p.contains("session recorded to sessions/"), "{p}");
    let file = session_file(dir.path());
    assert!(file.lines().next().unwrap().contains("\"mode\":\"teach\""));
    assert!(
        file.trim_end()
            .lines()
            .last()
            .unwrap()
            .contains("\"reason\":\"quit\""),
        "{file}"
    );
    assert_eq!(file.matches("\"source\":\"key\"").count(), 2, "{file}");
}

#[test]
fn autoplay_at_top_speed_reaches_the_goal_late_and_ctrl_c_quits() {
    let dir = tempfile::tempdir().unwrap();
    let Some(t) = Tmux::start("autoplay", dir.path(), "autoplay --speed max --no-record") else {
        return;
    };
    // Generous: a loaded machine once took over a minute for 30 episodes of a debug build.
    let p = t.wait_for_all(
        &[
            "FINISHED",
            "AUTOPLAY",
            "ep 50/50 done",
            "last: ep 50 score",
            "speed max",
        ],
        300,
    );
    assert!(!p.contains("(timed out)"), "{p}");
    t.keys(&["C-c"]);
    let p = t.assert_clean_exit();
    assert!(!p.contains("session recorded"), "--no-record: {p}");
    assert!(!dir.path().join("sessions").exists());
}

#[test]
fn sigterm_restores_the_terminal_and_closes_the_session_file() {
    let dir = tempfile::tempdir().unwrap();
    let Some(t) = Tmux::start("sigterm", dir.path(), "teach --speed 4") else {
        return;
    };
    t.wait_for("ATTENTION ON", 20);
    t.wait_for("Decision · ep 1 step", 20);
    let pid = t.program_pid();
    let ok = Command::new("kill")
        .args(["-TERM", &pid.to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok);
    t.assert_clean_exit();
    let file = session_file(dir.path());
    assert!(
        file.trim_end()
            .lines()
            .last()
            .unwrap()
            .contains("\"reason\":\"interrupted\""),
        "{file}"
    );
}

#[test]
fn a_terminal_that_hangs_up_ends_the_console_and_finalises_the_session() {
    let dir = tempfile::tempdir().unwrap();
    let Some(t) = Tmux::start("hangup", dir.path(), "teach --speed 8") else {
        return;
    };
    t.wait_for("Decision · ep 1 step", 20);
    let pid = t.program_pid();
    // The terminal goes away under the program (an SSH drop, a closed window).
    let _ = t.cmd(&["kill-server"]);
    let end = Instant::now() + Duration::from_secs(10);
    while Path::new(&format!("/proc/{pid}")).exists() {
        assert!(Instant::now() < end, "the console outlived its terminal");
        std::thread::sleep(Duration::from_millis(50));
    }
    let file = session_file(dir.path());
    let last = file.trim_end().lines().last().unwrap().to_string();
    assert!(last.contains("\"reason\":\"interrupted\""), "{last}");
}

/// The step the replay's status bar shows (`step K/N`).
fn replay_step(pane: &str) -> u64 {
    shown_replay_step(pane).unwrap_or_else(|| panic!("no replay step on the screen:\n{pane}"))
}

/// The replay's step on the screen, if one is shown.
fn shown_replay_step(pane: &str) -> Option<u64> {
    pane.lines()
        .find_map(|l| l.trim_start().strip_prefix("step "))
        .and_then(|rest| rest.split('/').next())
        .and_then(|k| k.parse().ok())
}

#[test]
fn replay_plays_steps_back_jumps_to_an_episode_and_quits() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(BIN)
        .current_dir(dir.path())
        .args([
            "autoplay",
            "--headless",
            "--episodes",
            "3",
            "--arm",
            "none",
            "--record",
            "three.jsonl",
        ])
        .output()
        .unwrap();
    assert!(out.status.success(), "{out:?}");
    let recorded = std::fs::read(dir.path().join("three.jsonl")).unwrap();
    let Some(t) = Tmux::start("replay", dir.path(), "replay three.jsonl --speed 8") else {
        return;
    };
    t.wait_for_all(
        &[
            "▶ playing",
            "REPLAY",
            "three.jsonl",
            "autoplay · paper · AMPS · seed 0",
            "ended: finished",
            "No arm",
        ],
        20,
    );
    // Step 5 or later: at 8 steps a second a step is on the screen for 125 ms, which a slow
    // capture of the pane can miss (ep 1 runs to its 40 steps, so the pause lands in it).
    t.poll("the replay at step 5 or later", 20, |p| {
        shown_replay_step(p).is_some_and(|k| k >= 5)
    });
    t.keys(&["Space"]);
    let p = t.wait_for("❚❚ paused", 30);
    let k = replay_step(&p);
    assert!(k >= 5, "{p}");

    t.keys(&[","]);
    t.wait_for_all(
        &[
            &format!("step {}/", k - 1),
            &format!("Decision · ep 1 step {} at", k - 1),
        ],
        30,
    );

    t.keys(&["g", "3"]);
    t.wait_for("go to episode (1-3): 3", 30);
    t.keys(&["Enter"]);
    // The curve shows the two episodes before.
    t.wait_for_all(
        &[
            "ep 3/3 step 1/40",
            "Decision · ep 3 step 1 at (0,0)",
            "goal reached",
        ],
        30,
    );

    t.keys(&["End"]);
    t.wait_for_all(&["■ at the end", "last: ep 3 score"], 30);

    t.keys(&["q"]);
    let p = t.assert_clean_exit();
    assert!(!p.contains("REPLAY"), "{p}");
    assert_eq!(
        std::fs::read(dir.path().join("three.jsonl")).unwrap(),
        recorded,
        "replay leaves the file as it was"
    );
}

/// The session file's lines so far (one per event).
fn recorded_lines(dir: &Path) -> usize {
    session_file(dir).lines().count()
}

#[test]
fn keys_during_arm_moves_are_shown_pending_then_applied() {
    let dir = tempfile::tempdir().unwrap();
    // One step per episode: every step is followed by the return-and-grip. Long cells make
    // a push last seconds, so the pane is read well before it ends.
    let Some(t) = Tmux::start(
        "pending",
        dir.path(),
        "teach --paused --max-steps 1 --grid 4 --cell-length 0.12",
    ) else {
        return;
    };
    t.wait_for("holding", 30);
    // Three presses during one push: attention flips once; pending is shown before the move ends.
    t.keys(&["."]);
    t.wait_for("(this push)", 30);
    t.keys(&["a", "a", "a"]);
    // Pending, and not yet applied.
    t.wait_for_all(&["attention OFF ", "ATTENTION ON"], 30);
    t.wait_for_all(&["ATTENTION OFF", "Decision · ep 1 step 1 at (0,0)"], 30);
    // A label during the return-and-grip lands where the screen says it will.
    t.wait_for("ep 2/50 starting", 30);
    t.poll("the label's target during the return-and-grip", 30, |p| {
        p.contains("+/- → ep 1 step 1 (0,0)")
            && ["carrying back", "releasing", "gripping", "holding"]
                .iter()
                .any(|phase| p.contains(phase))
    });
    t.keys(&["+"]);
    t.wait_for_all(&["+1 → ep 1 step 1 (0,0)", "labels 1", "ATTENTION ON"], 30);
    t.keys(&["u"]);
    t.wait_for_all(&["took back +1 from ep 1 step 1 (0,0)", "labels 0"], 30);
    t.keys(&["q"]);
    t.assert_clean_exit();
    let file = session_file(dir.path());
    assert!(file.contains("\"input\":\"label-undone\""), "{file}");
}

#[test]
fn escape_closes_help_and_q_with_labels_asks_first() {
    let dir = tempfile::tempdir().unwrap();
    let Some(t) = Tmux::start("quit", dir.path(), "teach --paused --arm none") else {
        return;
    };
    t.wait_for("ATTENTION ON", 20);
    t.keys(&["?"]);
    t.wait_for("Keys · TEACH", 30);
    t.keys(&["Escape"]);
    let p = t.wait_gone("Keys · TEACH", 30);
    assert!(
        p.contains("TEACH") && !p.contains("EXIT="),
        "still running:\n{p}"
    );
    t.keys(&["."]);
    t.wait_for("Decision · ep 1 step 1 at", 30);
    t.keys(&["+"]);
    t.wait_for("labels 1", 30);
    t.keys(&["q"]);
    t.wait_for("Quit? 1 label given", 30);
    t.keys(&["a"]);
    let p = t.wait_for("not quitting", 30);
    assert!(!p.contains("EXIT="), "{p}");
    t.keys(&["q", "q"]);
    t.assert_clean_exit();
}

#[test]
fn flags_without_a_subcommand_start_the_console() {
    let dir = tempfile::tempdir().unwrap();
    let Some(t) = Tmux::start("light", dir.path(), "--theme light --speed 2 --arm none") else {
        return;
    };
    t.wait_for_all(&["TEACH", "speed 2/s"], 20);
    t.keys(&["C-c"]);
    t.assert_clean_exit();
}

#[test]
fn at_80_by_24_the_bars_keep_what_matters_and_too_small_pauses() {
    let dir = tempfile::tempdir().unwrap();
    let Some(t) = Tmux::start_sized("small", dir.path(), "teach --arm none --speed 8", (80, 24))
    else {
        return;
    };
    t.wait_for_all(
        &[
            "Decision · ep 1 step",
            "TEACH",
            "ATTENTION ON",
            "speed 8/s",
            "running",
            "? help",
            "q quit",
            "final",
        ],
        20,
    );
    assert!(
        t.cmd(&["resize-window", "-t", "0", "-x", "60", "-y", "20"])
            .status
            .success()
    );
    t.wait_for("Paused until it is larger.", 30);
    // That no step is taken while small is the scripted loop's test (in virtual time); here
    // the real terminal's resize reaches the console both ways.
    let lines = recorded_lines(dir.path());
    assert!(
        t.cmd(&["resize-window", "-t", "0", "-x", "80", "-y", "24"])
            .status
            .success()
    );
    t.wait_for("? help", 30);
    t.wait_until("steps again once grown", 10, || {
        recorded_lines(dir.path()) > lines
    });
    t.keys(&["C-c"]);
    t.assert_clean_exit();
}

#[test]
fn at_80_by_24_x_idle_claims_no_stop_o_shows_the_oracle_and_the_help_scrolls() {
    let dir = tempfile::tempdir().unwrap();
    let Some(t) = Tmux::start_sized(
        "operator",
        dir.path(),
        "teach --paused --speed 16",
        (80, 24),
    ) else {
        return;
    };
    // One step taken and the arm holding still after it, paused.
    t.wait_for("ATTENTION ON", 30);
    t.keys(&["."]);
    t.poll("step 1 taken and the arm holding", 60, |p| {
        p.contains("Decision · ep 1 step 1 at") && p.contains("· taken") && p.contains("holding")
    });
    // x with the arm holding still: no stop is claimed.
    t.keys(&["x"]);
    let p = t.wait_for_all(&["nothing to stop: the arm is not moving", "❚❚ paused"], 30);
    assert!(!p.contains("STOPPED"), "{p}");
    // o: the status bar says the oracle labels, beside the speed.
    t.keys(&["o"]);
    let p = t.wait_for("│ oracle", 30);
    let bar = p.lines().find(|l| l.contains("speed ")).unwrap_or_default();
    assert!(bar.contains("│ oracle"), "{p}");
    // ?: the help has single corners, scrolls with j and PgDn, and holds other keys.
    t.keys(&["?"]);
    let p = t.poll("the help's first page", 30, |p| {
        p.contains("↓ j PgDn: more") && p.lines().next().unwrap_or_default().starts_with("┌ Keys")
    });
    assert!(!p.contains("┌┌") && !p.contains("┐┐"), "{p}");
    t.keys(&["a", "PageDown", "j", "j"]);
    t.wait_for_all(&["↑ k PgUp: back to the top", "Each press counts"], 30);
    t.keys(&["Escape"]);
    // A whole frame without the help (a capture can catch one half drawn): the `a` pressed
    // under it did nothing, so attention is on with no change pending.
    let p = t.poll("the help closed", 30, |p| {
        !p.contains("Keys · TEACH") && p.contains("│ speed ") && p.contains("q quit")
    });
    assert!(
        p.contains("ATTENTION ON") && !p.contains("attention OFF"),
        "a pressed under the help did nothing:\n{p}"
    );
    t.keys(&["q"]);
    t.assert_clean_exit();
}

#[test]
fn at_an_episodes_end_the_grid_shows_the_cup_where_the_arm_releases_it_and_marks_the_goal() {
    use crate::support::{grid_cells, grid_title};
    let dir = tempfile::tempdir().unwrap();
    let Some(t) = Tmux::start(
        "episode-end",
        dir.path(),
        "autoplay --speed 2 --grid 3 --no-record",
    ) else {
        return;
    };
    // Each capture is one frame: what the arm panel says and what the grid draws agree in it.
    let p = t.poll("the release at the goal", 120, |p| {
        p.contains("releasing at (2,2)")
    });
    let cells = grid_cells(&p);
    assert_eq!(cells.len(), 3, "{p}");
    assert_eq!(
        cells[2][2], '●',
        "the cup on the goal while the arm releases it:\n{p}"
    );
    assert!(grid_title(&p).contains("goal reached"), "{p}");
    // Once the arm has the cup back on the start cell, the goal keeps its mark.
    let p = t.poll("the cup back at the start with the goal marked", 60, |p| {
        grid_title(p).contains("goal reached") && grid_cells(p).first().map(|r| r[0]) == Some('●')
    });
    assert_eq!(grid_cells(&p)[2][2], '★', "{p}");
    t.keys(&["C-c"]);
    t.assert_clean_exit();
}

/// The number a study's distractor task shows (the grid panel's only all-digit line).
fn task_number(pane: &str) -> u32 {
    shown_task_number(pane).unwrap_or_else(|| panic!("no task number:\n{pane}"))
}

fn shown_task_number(pane: &str) -> Option<u32> {
    pane.lines()
        .filter_map(|l| l.split('│').nth(1))
        .map(str::trim)
        .find(|c| !c.is_empty() && c.chars().all(|ch| ch.is_ascii_digit()))
        .and_then(|c| c.parse().ok())
}

/// The pane once a distractor task is up with attention off and `also` holds, its number read
/// alike in two polls running: a capture can catch a frame half drawn (the task there and the
/// rest of the frame not yet, or a number's first digits).
fn task_shown(t: &Tmux, what: &str, also: impl Fn(&str) -> bool) -> String {
    let mut last = None;
    t.poll(what, 20, |p| {
        let up = p.contains("A number") && p.contains("ATTENTION OFF") && also(p);
        let number = shown_task_number(p).filter(|_| up);
        let settled = number.is_some() && number == last;
        last = number;
        settled
    })
}

#[test]
fn study_run_takes_a_scripted_participant_through_two_blind_conditions_then_analyze_reads_it() {
    let dir = tempfile::tempdir().unwrap();
    // The scripted study's protocol with a task at the start of each condition; at 1 step/s
    // the goal is at least 12 s away, far longer than the answer takes.
    let protocol = crate::study::PROTOCOL
        .replace("speed=4", "speed=1")
        .replace("max-steps=12", "max-steps=14")
        .replace("first-s = 1", "first-s = 0");
    std::fs::write(dir.path().join("protocol.toml"), protocol).unwrap();
    let Some(t) = Tmux::start(
        "study",
        dir.path(),
        "study run protocol.toml --participant P01 --out study --arm none",
    ) else {
        return;
    };
    let mut panes = Vec::new();
    let mut seen = |p: String| {
        panes.push(p.clone());
        p
    };
    seen(t.wait_for_all(
        &["Press Enter to begin", "Teach two robots to push a cup."],
        30,
    ));
    t.keys(&["Enter"]);
    seen(t.wait_for("Next: Robot A", 20));
    t.keys(&["Enter"]);
    // The task turns attention off until it is answered (the right sum: the first adds 0).
    let p = seen(task_shown(&t, "the first task", |p| {
        p.contains("Robot A · episode 1 of 1")
    }));
    let first = task_number(&p);
    t.keys(&[&first.to_string(), "Enter"]);
    seen(t.poll("the task answered and attention on", 20, |p| {
        !p.contains("A number") && p.contains("ATTENTION ON") && p.contains("Robot A")
    }));
    seen(t.wait_for("Question 1 of 1", 60));
    t.keys(&["3", "Enter"]);
    seen(t.wait_for("Next: Robot B", 20));
    t.keys(&["Enter"]);
    let p = seen(task_shown(&t, "the second task", |_| true));
    let second = task_number(&p);
    // The experimenter pauses: the participant's screen says so, and then goes on.
    t.keys(&["C-p"]);
    seen(t.wait_for("❚❚ paused", 20));
    t.keys(&["C-p"]);
    seen(t.wait_gone("❚❚ paused", 20));
    t.keys(&[&(first + second).to_string(), "Enter"]);
    seen(t.wait_gone("A number", 20));
    seen(t.poll("the question about Robot B", 60, |p| {
        p.contains("Question 1 of 1") && p.contains("About Robot B")
    }));
    t.keys(&["5", "Enter"]);
    seen(t.wait_for("Which robot did you like best?", 20));
    t.keys(&["a", "Enter"]);
    seen(t.wait_for("Thank you", 20));
    t.keys(&["Enter"]);
    let p = t.wait_for("EXIT=", 30);
    assert!(p.contains("EXIT=0") && p.contains("is complete"), "{p}");
    for (i, p) in panes.iter().enumerate() {
        crate::participant::assert_frame_hides_internals(p, i);
        for id in ["amps", "similarity"] {
            assert!(!p.contains(id), "{id} in pane {i}:\n{p}");
        }
    }

    // `study analyze` reads the folder: both sums right.
    let out = dir.path().join("study");
    let analyze = Command::new(BIN)
        .args(["study", "analyze"])
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&analyze.stdout);
    assert!(
        analyze.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&analyze.stderr)
    );
    let accuracy = stdout
        .lines()
        .find(|l| l.starts_with("distractor-accuracy"))
        .unwrap_or_else(|| panic!("{stdout}"));
    assert_eq!(
        accuracy.split_whitespace().nth(1),
        Some("1.0000"),
        "{accuracy}"
    );
    // The complete folder is never run again.
    let again = Command::new(BIN)
        .current_dir(dir.path())
        .args([
            "study",
            "run",
            "protocol.toml",
            "--participant",
            "P01",
            "--out",
            "study",
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&again.stderr);
    assert_eq!(again.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("is complete") && stderr.contains("never overwritten"),
        "{stderr}"
    );
}
