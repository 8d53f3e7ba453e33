//! The screen, drawn from [`App`] alone: no mutation, no clock, so every frame is a snapshot
//! of state. One file per panel; each takes a plain view of what it draws, so the replay
//! screen (`replay.rs`) draws a recorded step with the same widgets.
//!
//! Every size from the minimum up lays out without cutting a word: text that does not fit
//! is shortened at a word boundary with "…" ([`fit`]), the status bar and the hints drop
//! their least important items first, and the grid scrolls to keep the cup in view.
//!
//! This file only names the panels and picks the screen; the panels import one another and
//! [`parts`], never this file, so no two files import each other.

mod arm;
mod curve;
mod decision;
mod grid;
mod help;
mod live;
mod now;
mod participant;
mod parts;
mod replay;
mod status;
mod study;

pub use arm::side_view;
pub use parts::fit;

use super::app::App;
use ratatui::Frame;

/// Draw the whole screen: the participant's or the operator's, with the help over it.
pub fn draw(frame: &mut Frame, app: &App) {
    let area = frame.area();
    let buf = frame.buffer_mut();
    if app.participant {
        if parts::clear(&app.theme, area, buf) {
            participant::draw(app, area, buf);
        }
    } else {
        live::draw(app, area, buf);
    }
    help::live_help(app, area, buf);
}

/// Draw a study participant's screen (`study run`).
pub fn draw_study(frame: &mut Frame, study: &super::study::StudyConsole) {
    let area = frame.area();
    study::draw(study, area, frame.buffer_mut());
}
