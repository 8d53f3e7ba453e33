//! Whole-screen snapshots of the console on a TestBackend.
#![cfg(feature = "tui")]

mod tui_support;

use amps_lab::tui::theme::{SHIPPED, Theme};
use std::time::Duration;
use tui_support::*;

#[test]
fn teach_first_frame() {
    let app = teach(&[]);
    insta::assert_snapshot!(render(&app, 120, 40).backend());
}

#[test]
fn teach_after_a_good_label() {
    let mut app = teach(&["--paused"]);
    press(&mut app, ".....+");
    insta::assert_snapshot!(render(&app, 120, 40).backend());
}

#[test]
fn teach_after_a_bad_label() {
    let mut app = teach(&["--paused"]);
    press(&mut app, ".....-");
    insta::assert_snapshot!(render(&app, 120, 40).backend());
}

#[test]
fn teach_with_attention_off() {
    let mut app = teach(&["--paused"]);
    press(&mut app, "a...");
    insta::assert_snapshot!(render(&app, 120, 40).backend());
}

#[test]
fn help_overlay() {
    let mut app = teach(&[]);
    press(&mut app, "?");
    insta::assert_snapshot!(render(&app, 120, 40).backend());
}

#[test]
fn overlay_after_training() {
    let mut app = autoplay(&["--speed", "max"]);
    for _ in 0..4 {
        app.tick(Duration::from_millis(33));
    }
    press(&mut app, " v");
    insta::assert_snapshot!(render(&app, 120, 40).backend());
}

#[test]
fn arm_mid_move() {
    let mut app = teach_with_arm(&[]);
    app.tick(Duration::from_millis(300));
    app.tick(Duration::from_millis(300));
    press(&mut app, ".");
    app.tick(Duration::from_millis(400));
    insta::assert_snapshot!(render(&app, 120, 40).backend());
}

#[test]
fn too_small_terminal() {
    let app = teach(&[]);
    insta::assert_snapshot!(render(&app, 60, 20).backend());
}

#[test]
fn large_terminal() {
    let mut app = autoplay(&["--paused"]);
    press(&mut app, "........");
    insta::assert_snapshot!(render(&app, 160, 48).backend());
}

#[test]
fn one_frame_per_shipped_theme() {
    for (name, _) in SHIPPED {
        let mut app = teach(&["--paused", "--theme", name]);
        assert_eq!(app.theme, Theme::shipped(name).unwrap());
        press(&mut app, "..+");
        let t = render(&app, 80, 24);
        insta::assert_debug_snapshot!(format!("theme_{name}"), t.backend().buffer());
    }
}
