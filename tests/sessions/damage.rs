//! Damaged session files are named, by `replay --verify` (its four outcomes and exit codes,
//! docs/conventions.md), by `sessions`, and by the replay index: lines that are not events,
//! events out of order, arm events deleted, repeated or corrupted, data after the end, a second
//! session appended, loose versions, endless lines, files that are not regular files, and
//! terminal escapes in what the files hold. Built from the shipped example sessions.

use amps_lab::record::index::SessionIndex;
use amps_lab::record::reader::ReadError;
use amps_lab::record::verify::{VerifyError, verify};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_amps-lab");

/// A shipped session (with the simulated arm unless named otherwise), copied into `dir`.
fn shipped(dir: &Path, name: &str) -> PathBuf {
    let from = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("sessions")
        .join(format!("example-{name}.jsonl"));
    let to = dir.join(format!("{name}.jsonl"));
    std::fs::copy(from, &to).unwrap();
    to
}

pub(super) fn lines(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(String::from)
        .collect()
}

pub(super) fn write_lines(path: &Path, lines: &[String]) {
    std::fs::write(path, lines.join("\n") + "\n").unwrap();
}

/// The 0-based index of the `n`th line (0-based) whose event is `kind`.
pub(super) fn nth_of(lines: &[String], kind: &str, n: usize) -> usize {
    let prefix = format!("{{\"event\":\"{kind}\"");
    lines
        .iter()
        .enumerate()
        .filter(|(_, l)| l.starts_with(&prefix))
        .nth(n)
        .unwrap_or_else(|| panic!("no {kind} #{n}"))
        .0
}

fn amps(args: &[&str], file: &Path) -> Output {
    Command::new(BIN).args(args).arg(file).output().unwrap()
}

fn verify_cli(file: &Path) -> (Option<i32>, String, String) {
    let out = Command::new(BIN)
        .arg("replay")
        .arg(file)
        .arg("--verify")
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `verify` must call the file damaged at `line` (1-based), and so must `--verify` (exit 1,
/// naming the file and the line) and the index.
fn assert_damaged_at(path: &Path, line: u64, why: &str) {
    let stderr = assert_verify_damaged_at(path, line, why);
    assert!(stderr.contains(path.to_str().unwrap()), "{stderr}");
    let idx = SessionIndex::build(path).unwrap();
    let damage = idx.damage.expect("the index reports the damage");
    assert_eq!(damage.line, line, "{}", damage.message);
}

#[test]
fn the_four_outcomes_have_their_exit_codes() {
    let dir = tempfile::tempdir().unwrap();
    let file = shipped(dir.path(), "teach-paper-amps");
    let (code, stdout, _) = verify_cli(&file);
    assert_eq!(code, Some(0));
    assert!(
        stdout.starts_with("identical: ") && stdout.contains("40 steps, 2 episodes"),
        "{stdout}"
    );

    // Without its end: identical but incomplete.
    let mut l = lines(&file);
    l.pop();
    write_lines(&file, &l);
    let (code, stdout, _) = verify_cli(&file);
    assert_eq!(code, Some(3), "{stdout}");
    assert!(
        stdout.starts_with("identical but incomplete: ") && stdout.contains("without an end event"),
        "{stdout}"
    );

    // A cut-off last line is incomplete too, and named.
    let text = l.join("\n");
    std::fs::write(&file, &text[..text.len() - 30]).unwrap();
    let (code, stdout, _) = verify_cli(&file);
    assert_eq!(code, Some(3), "{stdout}");
    assert!(
        stdout.contains(&format!("line {} was cut off", l.len())),
        "{stdout}"
    );

    // A header alone verifies nothing: incomplete, not identical.
    write_lines(&file, &l[..1]);
    let (code, stdout, _) = verify_cli(&file);
    assert_eq!(code, Some(3), "{stdout}");
    assert!(stdout.contains(": 0 steps"), "{stdout}");

    // Another seed: well formed, not reproduced.
    let mut l = lines(&shipped(dir.path(), "teach-paper-amps"));
    l[0] = l[0].replacen("\"seed\":7", "\"seed\":8", 1);
    write_lines(&file, &l);
    let (code, stdout, _) = verify_cli(&file);
    assert_eq!(code, Some(4), "{stdout}");
    assert!(
        stdout.starts_with("different: ") && stdout.contains(file.to_str().unwrap()),
        "{stdout}"
    );
    // People count episodes and steps from 1.
    assert!(stdout.contains("(episode 1, step "), "{stdout}");
}

#[test]
fn a_garbage_middle_line_is_damage_naming_that_line() {
    let dir = tempfile::tempdir().unwrap();
    let file = shipped(dir.path(), "autoplay-seed-code-similarity");
    let mut l = lines(&file);
    l[29] = "hello, not JSON".into();
    write_lines(&file, &l);
    assert_damaged_at(&file, 30, "not JSON");
    // The index keeps what came before the damage, and `sessions` says where it is.
    let idx = SessionIndex::build(&file).unwrap();
    assert_eq!(idx.steps(), 28);
    let out = Command::new(BIN)
        .args(["sessions", "--json"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(out.status.success());
    let rows: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(rows[0]["status"], "damaged");
    assert_eq!(rows[0]["damaged_line"], 30);
    let out = amps(&["sessions"], dir.path());
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.contains("damaged at line 30"), "{table}");
}

#[test]
fn lines_that_are_not_events_are_damage_anywhere_but_last() {
    let dir = tempfile::tempdir().unwrap();
    let file = shipped(dir.path(), "autoplay-seed-code-similarity");
    let original = lines(&file);
    for (junk, why) in [
        ("", "empty line"),
        ("[1,2,3]", ""),
        ("{\"steps\":3}", "no \"event\" field"),
        ("{\"event\":\"step\",\"index\":5", "not JSON"),
    ] {
        let mut l = original.clone();
        l.insert(5, junk.into());
        write_lines(&file, &l);
        assert_damaged_at(&file, 6, why);
    }
}

#[test]
fn steps_out_of_order_are_damage() {
    let dir = tempfile::tempdir().unwrap();
    let file = shipped(dir.path(), "autoplay-seed-code-similarity");
    let original = lines(&file);
    // Repeated.
    let mut l = original.clone();
    l.insert(11, l[10].clone());
    write_lines(&file, &l);
    assert_damaged_at(&file, 12, "index 9 where index 10 comes next");
    // Missing.
    let mut l = original.clone();
    l.remove(10);
    write_lines(&file, &l);
    assert_damaged_at(&file, 11, "index 10 where index 9 comes next");
    // Swapped.
    let mut l = original;
    l.swap(10, 11);
    write_lines(&file, &l);
    assert_damaged_at(&file, 11, "index 10 where index 9 comes next");
}

#[test]
fn arm_events_deleted_repeated_or_corrupted_are_damage() {
    let dir = tempfile::tempdir().unwrap();
    let file = shipped(dir.path(), "autoplay-paper-best-action");
    let original = lines(&file);
    let arm = nth_of(&original, "arm", 3);
    // Deleted: the next step arrives while the arm event is due.
    let mut l = original.clone();
    l.remove(arm);
    write_lines(&file, &l);
    assert_damaged_at(&file, arm as u64 + 1, "arm event of the step on line");
    // Repeated.
    let mut l = original.clone();
    l.insert(arm, l[arm].clone());
    write_lines(&file, &l);
    assert_damaged_at(&file, arm as u64 + 2, "follows no step");
    // Corrupted: a joint angle that is not a number.
    let mut l = original.clone();
    l[arm] = l[arm].replacen("\"joints_deg\":[", "\"joints_deg\":[\"x\",", 1);
    write_lines(&file, &l);
    assert_damaged_at(&file, arm as u64 + 1, "joints_deg");
    // The last arm event deleted: the end comes while it is due.
    let mut l = original.clone();
    l.remove(l.len() - 2);
    write_lines(&file, &l);
    assert_damaged_at(&file, l.len() as u64, "arm event of the step on line");

    // An arm event in a session recorded without an arm.
    let file = shipped(dir.path(), "autoplay-seed-code-similarity");
    let mut l = lines(&file);
    l.insert(2, original[arm].replacen("\"steps\":4", "\"steps\":1", 1));
    write_lines(&file, &l);
    assert_damaged_at(&file, 3, "had no arm");
}

#[test]
fn nothing_may_follow_the_end() {
    let dir = tempfile::tempdir().unwrap();
    let file = shipped(dir.path(), "teach-paper-amps");
    let original = lines(&file);
    let end = original.len() as u64;
    for (tail, why) in [
        ("junk", "data after the end event"),
        ("{\"event\":\"heartbeat\"}", "data after the end event"),
        (
            original.last().unwrap().as_str(),
            "data after the end event",
        ),
        (original[0].as_str(), "a second session's header"),
    ] {
        let mut l = original.clone();
        l.push(tail.into());
        write_lines(&file, &l);
        assert_damaged_at(&file, end + 1, why);
    }
    // A whole second session appended: damage at its header.
    let mut l = original.clone();
    l.extend(original.iter().cloned());
    write_lines(&file, &l);
    assert_damaged_at(&file, end + 1, "second session");
    // Appended to a session that had no end: its header is not an event.
    let mut l = original[..original.len() - 1].to_vec();
    l.extend(original.iter().cloned());
    write_lines(&file, &l);
    assert_damaged_at(&file, end, "second session");
}

#[test]
fn versions_are_parsed_strictly_and_named() {
    let dir = tempfile::tempdir().unwrap();
    let file = shipped(dir.path(), "autoplay-seed-code-similarity");
    let original = lines(&file);
    for version in [
        "\"0.1\"",
        "\"1\"",
        "\"1.0.0\"",
        "\" 1.0\"",
        "1.0",
        "\"v1.0\"",
    ] {
        let mut l = original.clone();
        l[0] = l[0].replacen("\"version\":\"1.0\"", &format!("\"version\":{version}"), 1);
        write_lines(&file, &l);
        let e = verify(&file).unwrap_err().to_string();
        assert!(
            e.contains(file.to_str().unwrap()) && e.contains("version"),
            "{version}: {e}"
        );
        let (code, _, stderr) = verify_cli(&file);
        assert_eq!(code, Some(1), "{version}: {stderr}");
    }
    // A newer minor verifies; a newer major is refused naming both.
    let mut l = original.clone();
    l[0] = l[0].replacen("\"version\":\"1.0\"", "\"version\":\"1.12\"", 1);
    write_lines(&file, &l);
    assert!(!verify(&file).unwrap().incomplete);
    let mut l = original;
    l[0] = l[0].replacen("\"version\":\"1.0\"", "\"version\":\"2.0\"", 1);
    write_lines(&file, &l);
    let e = verify(&file).unwrap_err().to_string();
    assert!(e.contains("2.0") && e.contains("1.x"), "{e}");
}

#[test]
fn a_line_over_one_mebibyte_is_damage_found_without_reading_it_all() {
    let dir = tempfile::tempdir().unwrap();
    let file = shipped(dir.path(), "autoplay-seed-code-similarity");
    let mut l = lines(&file);
    // 64 MiB with no newline after line 3: the reader gives up after 1 MiB.
    l.truncate(3);
    let mut f = std::fs::File::create(&file).unwrap();
    f.write_all((l.join("\n") + "\n").as_bytes()).unwrap();
    let chunk = vec![b' '; 1 << 20];
    for _ in 0..64 {
        f.write_all(&chunk).unwrap();
    }
    drop(f);
    assert_damaged_at(&file, 4, "longer than 1048576 bytes");
    // A first line that never ends is no session.
    std::fs::write(&file, vec![b'{'; 3 << 20]).unwrap();
    let e = verify(&file).unwrap_err().to_string();
    assert!(
        e.contains("not an amps-lab session") && e.contains("longer"),
        "{e}"
    );
}

/// Run `args`, failing the test rather than hanging if it does not end in 20 s.
fn bounded(args: &[&str], path: &Path) -> Output {
    let mut child = Command::new(BIN)
        .args(args)
        .arg(path)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > Duration::from_secs(20) {
            child.kill().unwrap();
            panic!("{args:?} {} hangs", path.display());
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

#[test]
fn only_regular_files_are_opened() {
    let dir = tempfile::tempdir().unwrap();
    shipped(dir.path(), "teach-paper-amps");
    let fifo = dir.path().join("fifo.jsonl");
    let made = Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        crate::common::tool_missing("mkfifo", "only_regular_files_are_opened");
        return;
    }
    // `sessions` skips it, says so on stderr, and lists the rest.
    let out = bounded(&["sessions", "--json"], dir.path());
    assert!(out.status.success());
    let rows: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(rows.as_array().unwrap().len(), 1);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("skipped fifo.jsonl") && stderr.contains("FIFO"),
        "{stderr}"
    );
    // `replay --verify` refuses it.
    let out = bounded(&["replay", "--verify"], &fifo);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("FIFO") && stderr.contains("not a regular file"),
        "{stderr}"
    );
    // A device that never ends is refused before it is read.
    let out = bounded(&["replay", "--verify"], Path::new("/dev/zero"));
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("a device"));
}

#[test]
fn terminal_escapes_in_files_are_printed_escaped() {
    let dir = tempfile::tempdir().unwrap();
    let file = shipped(dir.path(), "autoplay-seed-code-similarity");
    let mut l = lines(&file);
    // An OSC that retitles the terminal, then a clear screen, in the header and in a line.
    let evil = "\\u001b]0;pwned\\u0007\\u001b[2J";
    l[0] = l[0].replacen("\"created\":\"", &format!("\"created\":\"{evil}"), 1);
    l[4] = l[4].replacen("\"chosen\":\"", &format!("\"chosen\":\"{evil}"), 1);
    write_lines(&file, &l);
    let out = amps(&["sessions"], dir.path());
    assert!(out.status.success());
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(
        !out.stdout.contains(&0x1b) && !out.stdout.contains(&0x07),
        "{table}"
    );
    assert!(table.contains("\\u{1b}]0;pwned\\u{7}"), "{table}");
    assert!(table.contains("damaged at line 5"), "{table}");
    // --verify finds the header's `created` is no time at all (line 1), and says so escaped.
    let out = amps(&["replay", "--verify"], &file);
    assert_eq!(out.status.code(), Some(1));
    assert!(!out.stderr.contains(&0x1b), "{:?}", out.stderr);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("line 1") && stderr.contains("\\u{1b}]0;pwned"),
        "{stderr}"
    );
    let mut l = lines(&shipped(dir.path(), "autoplay-seed-code-similarity"));
    l[4] = l[4].replacen("\"chosen\":\"", &format!("\"chosen\":\"{evil}"), 1);
    write_lines(&file, &l);
    let out = amps(&["replay", "--verify"], &file);
    assert_eq!(out.status.code(), Some(1));
    assert!(!out.stderr.contains(&0x1b), "{:?}", out.stderr);
    assert!(String::from_utf8_lossy(&out.stderr).contains("line 5"));
}

#[test]
fn a_closed_pipe_is_quiet_and_a_full_stdout_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let file = shipped(dir.path(), "teach-paper-amps");
    for args in [&["sessions"][..], &["replay", "--verify"]] {
        let target = if args[0] == "sessions" {
            dir.path()
        } else {
            file.as_path()
        };
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let out = Command::new(BIN)
            .args(args)
            .arg(target)
            .stdout(writer)
            .stderr(Stdio::piped())
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(0), "{args:?}");
        assert!(out.stderr.is_empty(), "{args:?}: {:?}", out.stderr);

        let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
            continue;
        };
        let out = Command::new(BIN)
            .args(args)
            .arg(target)
            .stdout(full)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        assert!(String::from_utf8_lossy(&out.stderr).contains("No space left"));
    }
}

/// `--verify` (the library call and the command) finds damage at `line`, saying `why`; the
/// command's stderr.
fn assert_verify_damaged_at(path: &Path, line: u64, why: &str) -> String {
    match verify(path) {
        Err(VerifyError::Read(ReadError::Damaged { line: l, what, .. })) => {
            assert_eq!(l, line, "{what}");
            assert!(what.contains(why), "{what}");
        }
        other => panic!("expected damage at line {line}, got {other:?}"),
    }
    let (code, stdout, stderr) = verify_cli(path);
    assert_eq!(code, Some(1), "{stdout}{stderr}");
    assert!(
        stderr.contains(&format!("damaged at line {line}")),
        "{stderr}"
    );
    stderr
}

/// `original` with line `index` (0-based) parsed, changed by `edit` and written back, into
/// `file`.
fn write_edited(
    file: &Path,
    original: &[String],
    index: usize,
    edit: &dyn Fn(&mut serde_json::Value),
) {
    let mut l = original.to_vec();
    let mut v: serde_json::Value = serde_json::from_str(&l[index]).unwrap();
    edit(&mut v);
    l[index] = v.to_string();
    write_lines(file, &l);
}

/// `--verify` checks what replay shows: an arm state no arm could be in (a gripper past
/// closed, a tool where its joints do not put it, a joint moved, a tool away from the cup's
/// cell) and header fields this build could not have written are damage, not `identical`.
#[test]
fn impossible_arm_states_and_header_fields_are_damage() {
    let dir = tempfile::tempdir().unwrap();
    let file = shipped(dir.path(), "autoplay-paper-best-action");
    let original = lines(&file);
    let arm = nth_of(&original, "arm", 3);
    let edit_arm = |edit: &dyn Fn(&mut serde_json::Value)| {
        write_edited(&file, &original, arm, &|v| edit(&mut v["state"]));
    };
    let at = arm as u64 + 1;
    edit_arm(&|s| s["gripper"] = 1e308.into());
    assert_verify_damaged_at(&file, at, "gripper");
    edit_arm(&|s| s["tool"]["x"] = 1e23.into());
    assert_verify_damaged_at(&file, at, "from where its joints put it");
    edit_arm(&|s| s["joints_deg"][2] = 1.5.into());
    assert_verify_damaged_at(&file, at, "from where its joints put it");
    edit_arm(&|s| s["joints_deg"][1] = 170.0.into());
    assert_verify_damaged_at(&file, at, "joint 2");
    // A state an arm could be in, but not after this step: the tool over another cell.
    let other = nth_of(&original, "arm", 9);
    let mut l = original.clone();
    let moved: serde_json::Value = serde_json::from_str(&original[other]).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&l[arm]).unwrap();
    if moved["state"]["tool"] != v["state"]["tool"] {
        v["state"] = moved["state"].clone();
        l[arm] = v.to_string();
        write_lines(&file, &l);
        assert_verify_damaged_at(&file, at, "where the step left the cup");
    }

    let edit_header =
        |edit: &dyn Fn(&mut serde_json::Value)| write_edited(&file, &original, 0, edit);
    edit_header(&|h| h["mode"] = "bogus".into());
    assert_verify_damaged_at(&file, 1, "'mode'");
    edit_header(&|h| h["mode"] = "\u{1b}[2J".into());
    assert_verify_damaged_at(&file, 1, "'mode'");
    edit_header(&|h| h["created"] = "garbage".into());
    assert_verify_damaged_at(&file, 1, "'created'");
    edit_header(&|h| h["arm"]["calibration"]["cell_length"] = (-1.0).into());
    assert_verify_damaged_at(&file, 1, "arm.calibration");
    edit_header(&|h| h["arm"]["calibration"]["grid"]["size"] = 99.into());
    assert_verify_damaged_at(&file, 1, "99×99 grid on the table for a 7×7 run");
    edit_header(&|h| h["config"]["episodes"] = 4_294_967_295u64.into());
    let (code, _, stderr) = verify_cli(&file);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains("episodes must be 1 to 1000000"), "{stderr}");
}

/// A simulated arm is deterministic: `--verify` moves it again and compares every recorded
/// state, so a state an arm could be in (a gripper half open, the tool turned, a status
/// that says moving) but not the one this arm was in is damage, named by line and field —
/// in the middle of an episode and at the file's last step, after the cup routines.
#[test]
fn a_simulated_arm_state_that_differs_from_its_resimulation_is_damage() {
    let dir = tempfile::tempdir().unwrap();
    let file = shipped(dir.path(), "autoplay-paper-best-action");
    let original = lines(&file);
    let edit_arm = |k: usize, edit: &dyn Fn(&mut serde_json::Value)| {
        let arm = nth_of(&original, "arm", k);
        write_edited(&file, &original, arm, &|v| edit(&mut v["state"]));
        arm as u64 + 1
    };
    let at = edit_arm(3, &|s| s["gripper"] = 0.3.into());
    let said = assert_verify_damaged_at(&file, at, "gripper: recorded 0.3, re-simulated 0.6");
    assert!(said.contains("arm state"), "{said}");
    let at = edit_arm(3, &|s| {
        let z = s["tool"]["theta_z"].as_f64().unwrap();
        s["tool"]["theta_z"] = (z + 40.0).into();
    });
    assert_verify_damaged_at(&file, at, "tool.theta_z: recorded 130");
    let at = edit_arm(3, &|s| {
        s["status"] = serde_json::json!({"status": "moving"})
    });
    assert_verify_damaged_at(&file, at, "status: recorded");
    // The last step's state: the cup routines of three episode ends were re-simulated.
    let last = original
        .iter()
        .filter(|l| l.contains(r#""event":"arm""#))
        .count()
        - 1;
    let at = edit_arm(last, &|s| s["gripper"] = 0.59.into());
    assert_verify_damaged_at(&file, at, "gripper: recorded 0.59");
    // Rounding-sized differences (the simulator's path dependence) are not damage.
    edit_arm(3, &|s| {
        let j = s["joints_deg"][0].as_f64().unwrap();
        s["joints_deg"][0] = (j + 1e-7).into();
    });
    assert!(verify(&file).is_ok());
}

/// Every string of the header is one a terminal can print as it is, and an `end` event that
/// says the run finished must agree with the header's episode count.
#[test]
fn header_strings_with_escapes_and_a_finished_end_short_of_the_episodes_are_caught() {
    let dir = tempfile::tempdir().unwrap();
    let file = shipped(dir.path(), "autoplay-paper-best-action");
    let original = lines(&file);
    let edit_header =
        |edit: &dyn Fn(&mut serde_json::Value)| write_edited(&file, &original, 0, edit);
    edit_header(&|h| h["config"]["profile"]["name"] = "paper\u{1b}[2J".into());
    let said = assert_verify_damaged_at(&file, 1, "'config.profile.name'");
    assert!(
        !said.contains('\u{1b}'),
        "the escape is printed escaped: {said:?}"
    );
    // 100 episodes in the header, 4 run, and an end that says "finished".
    edit_header(&|h| h["config"]["episodes"] = 100.into());
    let (code, stdout, stderr) = verify_cli(&file);
    // Exit 4: "different", as an end event whose counts the run does not reach.
    assert_eq!(code, Some(4), "{stdout}{stderr}");
    assert!(
        stdout.contains("has 4 of the header's 100 episodes (config.episodes)"),
        "{stdout}{stderr}"
    );
}
