//! The participant view (`teach --participant`) as a participant meets it, in virtual time:
//! `space` pauses and the screen says so, speed changes are shown, `?` lists the
//! participant's own keys, and at 80×24 the help scrolls and holds every other key. No frame
//! ever shows the learner's internals: an algorithm's name, τ, Q or δ.

use crate::support::*;
use amps_lab::learner::Algorithm;
use amps_lab::tui::app::App;

fn participant(args: &[&str]) -> App {
    let mut argv = vec!["--participant"];
    argv.extend_from_slice(args);
    teach(&argv)
}

/// What a participant must never see, in any frame: every algorithm's name, the operator's
/// console name and the learner's symbols (τ, δ, Q as a word, Pr_q and Pr_c).
pub(crate) fn assert_no_internals(frames: &Script) {
    for shot in frames.shots() {
        assert_frame_hides_internals(&shot.text, shot.at);
    }
}

/// One frame (or a tmux pane), drawn at `at`, shows nothing of the learner's internals.
pub(crate) fn assert_frame_hides_internals(f: &str, at: impl std::fmt::Debug) {
    for a in Algorithm::ALL {
        assert!(!f.contains(a.title()), "{:?} at {at:?}\n{f}", a.title());
    }
    for hidden in [
        "AMPS", "τ", "δ", "Pr_q", "Pr_c", "TEACH", "oracle", "overlay",
    ] {
        assert!(!f.contains(hidden), "{hidden:?} at {at:?}\n{f}");
    }
    let q_word = f
        .split(|c: char| !c.is_alphanumeric() && c != '_')
        .any(|w| w == "Q");
    assert!(!q_word, "Q at {at:?}\n{f}");
}

/// The participant's status line (the second last row).
fn status(frame: &str) -> &str {
    let lines: Vec<&str> = frame.lines().collect();
    lines[lines.len() - 2]
}

#[test]
fn space_pauses_and_the_participants_screen_says_paused() {
    let mut app = participant(&["--speed", "2"]);
    let s = Script::new()
        .until("step 2", ms(30_000))
        .key(key(' '))
        .advance(ms(3_000))
        .key(key(' '))
        .until("step 3", ms(30_000))
        .run_live(&mut app);
    assert!(status(s.before(1)).contains("▶ running"), "{}", s.before(1));
    let paused = s.answer(1);
    assert!(status(paused).contains("❚❚ paused"), "{paused}");
    // Paused means paused: three seconds at 2 steps/s and no step was taken.
    let later = s.before(2);
    assert!(status(later).contains("❚❚ paused"), "{later}");
    assert!(!later.contains("step 3"), "no step while paused: {later}");
    assert!(status(s.answer(2)).contains("▶ running"), "{}", s.answer(2));
    assert_no_internals(&s);
}

#[test]
fn speed_changes_are_shown_on_the_participants_screen() {
    let mut app = participant(&["--speed", "2"]);
    let s = Script::new()
        .advance(ms(500))
        .key(key('>'))
        .advance(ms(500))
        .key(key('<'))
        .key(key('<'))
        .advance(ms(500))
        .run_live(&mut app);
    assert!(status(s.before(1)).contains("speed 2/s"), "{}", s.before(1));
    assert!(status(s.answer(1)).contains("speed 4/s"), "{}", s.answer(1));
    assert!(status(s.answer(2)).contains("speed 2/s"), "{}", s.answer(2));
    assert!(status(s.answer(3)).contains("speed 1/s"), "{}", s.answer(3));
    assert_no_internals(&s);
}

#[test]
fn question_mark_lists_the_participants_own_keys() {
    let mut app = participant(&["--paused"]);
    let s = Script::new().keys("..?").run_live(&mut app);
    let help = s.last();
    assert!(help.contains("Keys · ? or Esc closes"), "{help}");
    for (key, what) in [
        ("a", "attention"),
        ("+ =", "good"),
        ("-", "bad"),
        ("u", "undo"),
    ] {
        assert!(
            help.lines()
                .any(|l| l.contains(&format!(" {key} ")) && l.contains(what)),
            "{key} {what}\n{help}"
        );
    }
    assert!(
        help.contains("Credit: a press is for"),
        "the credit rule in one line: {help}"
    );
    // The operator's tools are not the participant's: not listed, and their keys do nothing.
    assert!(
        !help.contains("the oracle") && !help.contains("per-cell"),
        "{help}"
    );
    let s = Script::new().keys("?ov").run_live(&mut app);
    assert!(!s.last().contains("Grid · overlay"), "{}", s.last());
    assert!(!app.overlay && !app.oracle_assist());
    assert_no_internals(&s);
}

#[test]
fn at_80_by_24_the_help_scrolls_and_holds_every_other_key() {
    let mut app = participant(&["--paused"]);
    let s = Script::new()
        .sized(80, 24)
        .keys(".?")
        .keys("a ")
        .key(crossterm::event::KeyEvent::from(
            crossterm::event::KeyCode::PageDown,
        ))
        .keys("jjjjjjjjjj")
        .run_live(&mut app);
    let open = s.answer(2);
    assert!(open.contains("Keys · ? or Esc closes"), "{open}");
    // Scrolled as far as it goes, every line of it has been on screen whole, its first key
    // and its last note.
    assert!(open.contains("toggle the teacher's attention"), "{open}");
    assert!(
        s.last()
            .contains("Each press counts; u takes back the latest. Numbers count from 1."),
        "{}",
        s.last()
    );
    // a and space were held by the help: once it closes, attention is still on, the session
    // still paused, and nothing is pending.
    let s2 = Script::new().sized(80, 24).keys("?").run_live(&mut app);
    let closed = s2.last();
    assert!(
        closed.contains("ATTENTION ON") && closed.contains("❚❚ paused"),
        "{closed}"
    );
    assert!(
        !closed.contains("attention OFF"),
        "nothing queued beneath: {closed}"
    );
    assert!(app.driver().session().attending() && app.paused);
    assert_no_internals(&s2);
    assert_no_internals(&s);
}
