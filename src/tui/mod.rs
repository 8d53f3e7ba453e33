//! The teaching console: live keyboard teaching (`teach`), oracle autoplay (`autoplay`) and
//! session replay (`replay FILE`) in one terminal screen. The step loop, the learner, the arm
//! and the session files are the library's; this module maps keys to intents, draws state,
//! and owns the terminal: one event loop runs every console.

pub mod app;
pub mod event_loop;
pub mod keys;
pub mod layout;
mod options;
pub mod pacing;
pub mod replay;
pub mod study;
mod terminal;
pub mod theme;
pub mod view;
pub mod words;

use crate::record::writer::RecorderStatus;
use app::App;
pub use event_loop::{EventSource, Live, LoopError, Polled, Screen, run};
pub use options::ConsoleOptions;
use replay::Replay;
use std::sync::atomic::Ordering;
use terminal::{in_terminal, init_logging, stop_flag};

/// `amps-lab replay FILE` on screen, until the operator quits or a signal arrives.
pub fn run_replay(mut replay: Replay, console: &ConsoleOptions) -> Result<(), LoopError> {
    let log = init_logging(console.log.as_deref());
    tracing::info!(file = %replay.path().display(), steps = replay.steps(), log = ?log, "replay starting");
    let stop = stop_flag()?;
    let result = in_terminal(&mut replay, &stop);
    tracing::info!(step = replay.step, "replay closed");
    result
}

/// A live console on screen until the operator quits, the session ends or a signal arrives;
/// the session is finalised however it ends. Returns the recording's final state beside how
/// the console ended.
pub fn run_live(
    mut app: App,
    console: &ConsoleOptions,
) -> (Option<RecorderStatus>, Result<(), LoopError>) {
    let log = init_logging(console.log.as_deref());
    tracing::info!(mode = app.mode.name(), log = ?log, "console starting");
    let mut interrupted = true;
    let result = stop_flag().map_err(LoopError::from).and_then(|stop| {
        let r = in_terminal(&mut Live::new(&mut app), &stop);
        // A terminal that failed or went away ends the session as an interruption too: its
        // read error can arrive before the hang-up signal does, and the operator did not quit.
        interrupted = stop.load(Ordering::Relaxed) || r.is_err();
        r
    });
    app.finish(interrupted);
    let s = app.driver().session();
    tracing::info!(
        episodes = s.summaries().len(),
        steps = s.steps_taken(),
        labels = s.labels_given(),
        "console closed"
    );
    (app.recording(), result)
}

/// A participant's study on screen until it ends, the experimenter stops it, or a signal
/// arrives; a block under way is closed however it ends. Returns how it ended beside how the
/// console ended.
pub fn run_study(
    mut study: study::StudyConsole,
    console: &ConsoleOptions,
) -> (study::Ended, Result<(), LoopError>) {
    let log = init_logging(console.log.as_deref());
    tracing::info!(participant = %study.folder().dir().display(), log = ?log, "study starting");
    let result = stop_flag()
        .map_err(LoopError::from)
        .and_then(|stop| in_terminal(&mut study, &stop));
    study.stop();
    let ended = study.ended().cloned().expect("stop ends the study");
    tracing::info!(?ended, "study closed");
    (ended, result)
}
