//! `study run`: a participant taken through a protocol, in virtual time on the real event
//! loop. The screens in order (instructions, each condition under its neutral name, the
//! distractor that turns attention off until it is answered, the questionnaire, the ranking,
//! the thank-you), the experimenter's keys (pause, skip, abort) unseen, resuming a stopped
//! participant, and the folder `study analyze` reads. No frame names an algorithm or the
//! learner's internals.

use crate::participant::assert_no_internals;
use crate::support::*;
use amps_lab::cmd::study::{RunConsole, StudyCommand};
use amps_lab::cmd::{Cli, Command};
use amps_lab::record::Event;
use amps_lab::record::reader::SessionReader;
use amps_lab::session::Input;
use amps_lab::study::folder::Manifest;
use amps_lab::tui::study::{Ended, StudyConsole};
use clap::Parser;
use crossterm::event::{KeyCode, KeyEvent};
use std::path::Path;

/// Two short conditions (one episode of at most 12 steps at 4 steps/s), a task 1 s into each,
/// one 7-point question.
pub(crate) const PROTOCOL: &str = r#"
name = "scripted"
instructions = "Teach two robots to push a cup."

[distractor]
first-s = 1
every-s = 600

[[condition]]
id = "amps"
algorithm = "amps"
episodes = 1
set = ["speed=4", "max-steps=12"]

[[condition]]
id = "similarity"
algorithm = "similarity"
episodes = 1
set = ["speed=4", "max-steps=12"]

[[question]]
id = "robot-learned"
text = "The robot learned what I taught it."
points = 7
"#;

fn enter() -> KeyEvent {
    KeyEvent::from(KeyCode::Enter)
}

fn write_protocol(dir: &Path, text: &str) -> std::path::PathBuf {
    let path = dir.join("protocol.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// `amps-lab study run PROTOCOL --participant ID --out DIR --arm none EXTRA…`, as the
/// command builds it (without a terminal).
fn run_console(
    protocol: &Path,
    out: &Path,
    id: &str,
    extra: &[&str],
) -> anyhow::Result<RunConsole> {
    let mut argv = vec![
        "amps-lab".to_owned(),
        "study".into(),
        "run".into(),
        protocol.display().to_string(),
        "--participant".into(),
        id.into(),
        "--out".into(),
        out.display().to_string(),
        "--arm".into(),
        "none".into(),
    ];
    argv.extend(extra.iter().map(|s| (*s).to_owned()));
    let Some(Command::Study(a)) = Cli::parse_from(argv).command else {
        unreachable!()
    };
    let StudyCommand::Run(a) = a.command else {
        unreachable!()
    };
    RunConsole::new(&a, || Ok(()))
}

fn study(protocol: &Path, out: &Path, id: &str, extra: &[&str]) -> StudyConsole {
    run_console(protocol, out, id, extra).unwrap().study
}

/// The condition ids must not reach the participant either.
fn assert_blind(s: &Script) {
    assert_no_internals(s);
    for shot in s.shots() {
        for id in ["amps", "similarity"] {
            assert!(
                !shot.text.contains(id),
                "{id} at {:?}\n{}",
                shot.at,
                shot.text
            );
        }
    }
}

/// `(on, pressed)` of every attention input of a session file.
fn attention_inputs(path: &Path) -> Vec<(bool, u64)> {
    let mut reader = SessionReader::open(path).unwrap();
    let mut found = Vec::new();
    while let Some(event) = reader.next_event() {
        if let Event::Input(a) = event.unwrap().1
            && let Input::Attention { on } = a.input
        {
            found.push((on, a.pressed.expect("a press time")));
        }
    }
    found
}

fn csv_rows(path: &Path) -> Vec<Vec<String>> {
    csv::Reader::from_path(path)
        .unwrap()
        .records()
        .map(|r| r.unwrap().iter().map(str::to_owned).collect())
        .collect()
}

#[test]
fn a_participant_meets_both_robots_under_neutral_names_and_leaves_a_folder_analyze_reads() {
    let dir = tempfile::tempdir().unwrap();
    let protocol = write_protocol(dir.path(), PROTOCOL);
    let out = dir.path().join("study");
    let mut study = study(&protocol, &out, "P01", &[]);
    let s = Script::new()
        .until("Press Enter to begin", ms(1_000))
        .key(enter()) // 1
        .until("Next: Robot A", ms(1_000))
        .key(enter()) // 2
        .until("A number", ms(5_000))
        .advance(ms(400))
        .keys("5") // 3
        .key(enter()) // 4
        .until("Question 1 of 1", ms(60_000))
        .keys("4") // 5
        .key(enter()) // 6
        .until("Next: Robot B", ms(1_000))
        .key(enter()) // 7
        .until("A number", ms(5_000))
        .keys("7") // 8
        .key(enter()) // 9
        .until("Question 1 of 1", ms(60_000))
        .key(KeyEvent::from(KeyCode::Right)) // 10: the middle, 4
        .key(KeyEvent::from(KeyCode::Right)) // 11: 5
        .key(enter()) // 12
        .until("Which robot did you like best?", ms(1_000))
        .keys("b") // 13
        .key(enter()) // 14
        .until("Thank you", ms(1_000))
        .key(enter()) // 15
        .run_screen(&mut study);
    let folder = out.join("P01");
    assert_eq!(study.ended(), Some(&Ended::Complete(folder.clone())));

    // The instructions are the protocol's; Robot A is named on its screen.
    assert!(
        s.before(1).contains("Teach two robots to push a cup."),
        "{}",
        s.before(1)
    );
    let task = s.before(3);
    assert!(task.contains("Robot A · episode 1 of 1"), "{task}");
    // While the task is on screen, attention is off; typing shows; answered, it is on again.
    assert!(
        task.contains("A number") && task.contains("ATTENTION OFF"),
        "{task}"
    );
    assert!(s.answer(3).contains("▸ 5_"), "{}", s.answer(3));
    let after = s.at(s.when(4) + ms(300));
    assert!(
        !after.contains("A number") && after.contains("ATTENTION ON"),
        "{after}"
    );
    assert!(
        s.before(8).contains("Robot B · episode 1 of 1"),
        "{}",
        s.before(8)
    );
    assert!(s.answer(5).contains("About Robot A"), "{}", s.answer(5));
    assert!(s.answer(11).contains("About Robot B"), "{}", s.answer(11));
    assert!(s.answer(13).contains("1. Robot B"), "{}", s.answer(13));
    assert_blind(&s);

    // The folder: exactly the format `study simulate` writes, with the questionnaire and the
    // preference the person gave, and the journal gone.
    let manifest = Manifest::read_checked(&folder).unwrap();
    assert_eq!((manifest.participant.as_str(), manifest.number), ("P01", 1));
    assert!(manifest.simulated.is_none());
    let names: Vec<&str> = manifest.files.iter().map(|f| f.name.as_str()).collect();
    let order: Vec<&str> = manifest
        .conditions
        .iter()
        .map(|c| c.condition.as_str())
        .collect();
    let sessions: Vec<String> = order
        .iter()
        .enumerate()
        .map(|(i, c)| format!("{}-{c}.jsonl", i + 1))
        .collect();
    let mut expected = vec![
        "distractor.csv",
        "order.csv",
        "preference.csv",
        "protocol.toml",
        "questionnaire.csv",
    ];
    expected.extend(sessions.iter().map(String::as_str));
    expected.sort_unstable();
    assert_eq!(names, expected);
    assert!(!folder.join("progress.jsonl").exists());

    // Each task: shown 1 s into its condition (to a frame), answered as typed; the session
    // holds attention OFF at its appearance and ON at its answer.
    let tasks = csv_rows(&folder.join("distractor.csv"));
    assert_eq!(tasks.len(), 2, "{tasks:?}");
    // The first was answered 0.4 s after it appeared, the second at once.
    let answers = [("5", &sessions[0], 400..434), ("7", &sessions[1], 0..1)];
    for (row, (answer, session, took)) in tasks.iter().zip(answers) {
        let shown: u64 = row[2].parse().unwrap();
        let answered: u64 = row[3].parse().unwrap();
        assert!((1_000..1_034).contains(&shown), "{row:?}");
        assert!(took.contains(&(answered - shown)), "{row:?}");
        assert_eq!(row[6], answer);
        assert_eq!(
            attention_inputs(&folder.join(session)),
            vec![(false, shown), (true, answered)]
        );
    }
    // The first task's sum starts from 0; the second adds the first's number.
    let number = |r: &Vec<String>| r[4].parse::<u32>().unwrap();
    assert_eq!(tasks[0][5].parse::<u32>().unwrap(), number(&tasks[0]));
    assert_eq!(
        tasks[1][5].parse::<u32>().unwrap(),
        number(&tasks[0]) + number(&tasks[1])
    );
    assert_eq!(
        csv_rows(&folder.join("questionnaire.csv")),
        vec![
            vec![order[0].to_owned(), "robot-learned".into(), "4".into()],
            vec![order[1].to_owned(), "robot-learned".into(), "5".into()],
        ]
    );
    assert_eq!(
        csv_rows(&folder.join("preference.csv")),
        vec![
            vec!["1".to_owned(), order[1].to_owned()],
            vec!["2".to_owned(), order[0].to_owned()]
        ]
    );
    // `study analyze` reads it: every session verifies, the measures are the person's.
    let analysis = amps_lab::study::analyze::analyze(&out).unwrap();
    assert_eq!(analysis.participants.len(), 1);
    assert_eq!(analysis.simulated, 0);
}

#[test]
fn the_experimenters_pause_stops_the_studys_clock_and_the_screen_says_paused() {
    let dir = tempfile::tempdir().unwrap();
    let protocol = write_protocol(dir.path(), PROTOCOL);
    let mut study = study(&protocol, &dir.path().join("study"), "P01", &[]);
    let s = Script::new()
        .key(enter())
        .key(enter()) // 2: Robot A starts
        .advance(ms(500))
        .key(ctrl('p')) // 3
        .advance(ms(5_000))
        .keys("+-") // 4, 5: held, they do nothing
        .key(ctrl('p')) // 6
        .until("A number", ms(2_000))
        .run_screen(&mut study);
    let paused = s.answer(3);
    assert!(paused.contains("❚❚ paused"), "{paused}");
    // Five seconds paused: the grid stood still, no task came due (it is due 1 s in), and
    // the keys did nothing.
    let later = s.before(6);
    let grid = |f: &str| grid_cells(f);
    assert_eq!(grid(paused), grid(later), "{paused}\n{later}");
    assert!(
        later.contains("❚❚ paused") && !later.contains("A number"),
        "{later}"
    );
    assert!(!later.contains("pending"), "{later}");
    // Going on, the task comes about half a second later: the pause did not count.
    let shown = s
        .shots()
        .iter()
        .find(|f| f.text.contains("A number"))
        .unwrap();
    let since = shown.at - s.when(6);
    assert!(since >= ms(400) && since <= ms(600), "{since:?}");
    assert_blind(&s);
}

#[test]
fn skip_and_abort_are_the_experimenters_and_resume_goes_on_at_the_condition_not_finished() {
    let dir = tempfile::tempdir().unwrap();
    let protocol = write_protocol(dir.path(), PROTOCOL);
    let out = dir.path().join("study");
    let mut first = study(&protocol, &out, "P02", &[]);
    // Robot A skipped by the experimenter, its question answered; Robot B stopped mid-way.
    let s = Script::new()
        .key(enter())
        .key(enter())
        .advance(ms(300))
        .key(ctrl('n'))
        .until("Question 1 of 1", ms(1_000))
        .keys("3")
        .key(enter())
        .until("Next: Robot B", ms(1_000))
        .key(enter())
        .advance(ms(600))
        .key(ctrl('c'))
        .run_screen(&mut first);
    assert_blind(&s);
    assert!(matches!(first.ended(), Some(Ended::Stopped(at)) if at.contains("Robot B")));
    drop(first);
    let folder = out.join("P02");
    assert!(!folder.join("manifest.json").exists());
    let b = {
        let order = std::fs::read_to_string(folder.join("progress.jsonl")).unwrap();
        if order.contains("\"amps\"") {
            "similarity"
        } else {
            "amps"
        }
    };
    let interrupted = folder.join(format!("2-{b}.jsonl"));
    assert!(interrupted.exists());
    // A crash cut the journal's last line short: that line was never done.
    let mut journal = std::fs::OpenOptions::new()
        .append(true)
        .open(folder.join("progress.jsonl"))
        .unwrap();
    std::io::Write::write_all(&mut journal, b"{\"done\":\"preference\",\"rank").unwrap();
    drop(journal);

    // Not resuming, the folder is refused; resuming goes on at Robot B, from its start.
    let e = run_console(&protocol, &out, "P02", &[])
        .unwrap_err()
        .to_string();
    assert!(e.contains("--resume continues it"), "{e}");
    let mut again = study(&protocol, &out, "P02", &["--resume"]);
    let s = Script::new()
        .until("Welcome back", ms(1_000))
        .key(enter())
        .until("Next: Robot B", ms(1_000))
        .key(enter())
        .until("A number", ms(5_000))
        .keys("9")
        .key(enter())
        .until("Question 1 of 1", ms(60_000))
        .keys("6")
        .key(enter())
        .until("Which robot", ms(1_000))
        .keys("a")
        .key(enter())
        .until("Thank you", ms(1_000))
        .key(enter())
        .run_screen(&mut again);
    assert_blind(&s);
    assert!(matches!(again.ended(), Some(Ended::Complete(_))));
    let manifest = Manifest::read_checked(&folder).unwrap();
    let skipped: Vec<bool> = manifest.conditions.iter().map(|c| c.skipped).collect();
    assert_eq!(skipped, vec![true, false]);
    // The interrupted attempt is kept and listed; the new session is complete.
    let kept = format!("2-{b}.interrupted.jsonl");
    assert!(
        manifest.files.iter().any(|f| f.name == kept),
        "{:?}",
        manifest.files
    );
    // Robot B's one task is the resumed attempt's; the skipped Robot A had none yet.
    let tasks = csv_rows(&folder.join("distractor.csv"));
    assert_eq!(tasks.len(), 1, "{tasks:?}");
    assert_eq!((tasks[0][0].as_str(), tasks[0][6].as_str()), ("2", "9"));
    let analysis = amps_lab::study::analyze::analyze(&out).unwrap();
    assert_eq!(analysis.participants.len(), 1);
    // The skipped condition's learning measures are left out; its answer is kept.
    let p = &analysis.participants[0];
    let a = analysis.conditions.iter().position(|c| c != b).unwrap();
    assert_eq!(p.values[0][a], None, "score of the skipped condition");
    assert_eq!(p.values[6][a], Some(3.0), "its answer");

    // Complete now: never overwritten, resumed or not.
    for extra in [&[][..], &["--resume"][..]] {
        let e = run_console(&protocol, &out, "P02", extra)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("is complete") && e.contains("never overwritten"),
            "{e}"
        );
    }
}

#[test]
fn a_bad_pseudonym_and_a_resume_with_nothing_to_resume_are_refused_before_anything_is_made() {
    let dir = tempfile::tempdir().unwrap();
    let protocol = write_protocol(dir.path(), PROTOCOL);
    let out = dir.path().join("study");
    for id in ["Alice", "P7", "P007", "P00", "p07", "P-1"] {
        let e = run_console(&protocol, &out, id, &[])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("not a pseudonym") && e.contains("never a name"),
            "{id}: {e}"
        );
    }
    let e = run_console(&protocol, &out, "P03", &["--resume"])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("nothing to resume") && e.contains("does not exist"),
        "{e}"
    );
    std::fs::create_dir_all(out.join("P04")).unwrap();
    let e = run_console(&protocol, &out, "P04", &["--resume"])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("nothing to resume") && e.contains("progress.jsonl"),
        "{e}"
    );
    assert!(!out.join("P03").exists(), "a refusal makes no folder");
    // A practice block is a protocol key of its own, bounded.
    let bad = write_protocol(
        dir.path(),
        &PROTOCOL.replace(
            "name = \"scripted\"",
            "name = \"scripted\"\npractice-episodes = 50",
        ),
    );
    let e = run_console(&bad, &out, "P05", &[]).unwrap_err().to_string();
    assert!(e.contains("practice-episodes 50"), "{e}");
}

#[test]
fn on_a_tiny_terminal_the_study_waits_and_its_clock_stands_still() {
    let dir = tempfile::tempdir().unwrap();
    let protocol = write_protocol(dir.path(), PROTOCOL);
    let mut study = study(&protocol, &dir.path().join("study"), "P01", &[]);
    let s = Script::new()
        .sized(60, 20)
        .key(enter())
        .advance(ms(2_000))
        .run_screen(&mut study);
    let small = s.last();
    assert!(
        small.contains("Terminal too small") && small.contains("Enlarge it to go on."),
        "{small}"
    );
    assert!(!small.contains("q to quit"), "no q in a study: {small}");
    // Enter did nothing while it was too small: still the instructions once it grows.
    let s = Script::new()
        .key(enter()) // 1: now the instructions go
        .key(enter()) // 2: Robot A
        .advance(ms(300))
        .resize(60, 20) // 3
        .advance(ms(5_000))
        .resize(120, 40) // 4
        .until("A number", ms(2_000))
        .run_screen(&mut study);
    assert!(s.answer(1).contains("Next: Robot A"), "{}", s.answer(1));
    let shown = s
        .shots()
        .iter()
        .find(|f| f.text.contains("A number"))
        .unwrap();
    let since = shown.at - s.when(4);
    assert!(
        since >= ms(600) && since <= ms(800),
        "the task waited: {since:?}"
    );
}

#[test]
fn a_practice_block_comes_first_is_not_recorded_and_is_not_repeated_on_resume() {
    let dir = tempfile::tempdir().unwrap();
    let protocol = write_protocol(
        dir.path(),
        &PROTOCOL.replace(
            "name = \"scripted\"",
            "name = \"scripted\"\npractice-episodes = 1",
        ),
    );
    let out = dir.path().join("study");
    let mut first = study(&protocol, &out, "P01", &[]);
    let s = Script::new()
        .key(enter())
        .until("a practice robot", ms(1_000))
        .key(enter()) // 2
        .until("A number", ms(5_000)) // the practice has the distractor too
        .keys("1")
        .key(enter())
        .until("Practice robot · episode 1 of 1", ms(1_000))
        .key(ctrl('n')) // 5
        .until("Next: Robot A", ms(1_000))
        .key(ctrl('c'))
        .run_screen(&mut first);
    assert!(
        s.before(5).contains("Practice robot · episode 1 of 1"),
        "{}",
        s.before(5)
    );
    assert_blind(&s);
    let files: Vec<String> = std::fs::read_dir(out.join("P01"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        files
            .iter()
            .all(|f| !f.ends_with(".jsonl") || f == "progress.jsonl"),
        "{files:?}"
    );
    let mut again = study(&protocol, &out, "P01", &["--resume"]);
    let s = Script::new()
        .until("Welcome back", ms(1_000))
        .key(enter())
        .run_screen(&mut again);
    assert!(s.answer(1).contains("Next: Robot A"), "{}", s.answer(1));
}

#[test]
fn in_a_study_only_the_label_keys_are_the_participants_and_ctrl_letters_the_experimenters() {
    use amps_lab::tui::keys::{Console, EXPERIMENTER_KEYS, Experimenter, Intent, Press, press_for};
    use strum::IntoEnumIterator as _;
    for e in Experimenter::iter() {
        let (c, _, _) = EXPERIMENTER_KEYS.iter().find(|(_, k, _)| *k == e).unwrap();
        assert_eq!(press_for(ctrl(*c), Console::Study), Press::Experimenter(e));
        assert!(!matches!(
            press_for(ctrl(*c), Console::Participant),
            Press::Experimenter(_)
        ));
    }
    for (k, intent) in [
        ('+', Intent::LabelGood),
        ('-', Intent::LabelBad),
        ('u', Intent::Undo),
    ] {
        assert_eq!(press_for(key(k), Console::Study), Press::Intent(intent));
    }
    // Attention, pausing, speed, help and quitting are not the participant's in a study.
    for k in ['a', ' ', 'p', '<', '>', '?', 'q', 'o', 'v', 'x'] {
        assert_eq!(press_for(key(k), Console::Study), Press::Char(k), "{k:?}");
    }
    assert_eq!(
        press_for(KeyEvent::from(KeyCode::Left), Console::Study),
        Press::Left
    );
}
