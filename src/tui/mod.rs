//! The teaching console: live keyboard teaching (`teach`), oracle autoplay (`autoplay`) and
//! session replay (`replay FILE`) in one terminal screen. The step loop, the learner, the arm
//! and the session files are the library's; this module maps keys to intents, draws state,
//! and owns the terminal: one event loop runs every console.

pub mod app;
pub mod keys;
pub mod replay;
mod replay_view;
pub mod theme;
pub mod view;

use crate::driver::Driver;
use crate::record::writer::RecorderStatus;
use app::{App, AppOptions, Mode};
use crossterm::event::{self, Event, KeyEvent, KeyEventKind};
use replay::Replay;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, mpsc};
use std::time::{Duration, Instant};
use theme::Theme;

/// How a console looks and runs.
#[derive(Debug, Clone)]
pub struct ConsoleOptions {
    /// Steps per second (`f64::INFINITY` for top speed).
    pub speed: f64,
    /// Start paused.
    pub paused: bool,
    pub theme: Theme,
    /// The log file (default `$XDG_STATE_HOME/amps-lab/amps-lab.log`).
    pub log: Option<PathBuf>,
}

/// Why a console ended other than by the operator's choice.
#[derive(Debug, thiserror::Error)]
pub enum ConsoleError {
    #[error("the terminal stopped answering: {0}")]
    Terminal(#[from] std::io::Error),
    #[error("the terminal went away")]
    Gone,
}

/// The console for a mode around a built driver, without touching the terminal.
pub fn build_app(mode: Mode, driver: Driver, console: &ConsoleOptions) -> App {
    App::new(
        mode,
        driver,
        AppOptions {
            speed: console.speed,
            paused: console.paused,
            theme: console.theme.clone(),
        },
    )
}

/// `amps-lab replay FILE` on screen, until the operator quits or a signal arrives.
pub fn run_replay(mut replay: Replay, console: &ConsoleOptions) -> Result<(), ConsoleError> {
    let log = init_logging(console.log.as_deref());
    tracing::info!(file = %replay.path().display(), steps = replay.steps(), log = ?log, "replay starting");
    let stop = stop_flag()?;
    let result = in_terminal(&mut replay, &stop);
    tracing::info!(step = replay.step, "replay closed");
    result
}

fn log_path(explicit: Option<&Path>) -> Option<PathBuf> {
    if let Some(p) = explicit {
        return Some(p.to_path_buf());
    }
    let state = std::env::var_os("XDG_STATE_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".local/state")))?;
    Some(state.join("amps-lab").join("amps-lab.log"))
}

/// Log to a file, never to the screen being drawn. A log that cannot be opened is skipped.
fn init_logging(explicit: Option<&Path>) -> Option<PathBuf> {
    let path = log_path(explicit)?;
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).ok()?;
    }
    let file = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .ok()?;
    tracing_subscriber::fmt()
        .with_writer(std::sync::Mutex::new(file))
        .with_ansi(false)
        .with_max_level(tracing::Level::INFO)
        .try_init()
        .ok()?;
    Some(path)
}

/// One frame at 30 fps.
const FRAME: Duration = Duration::from_nanos(33_333_333);

/// A flag that SIGTERM, SIGINT and SIGHUP raise, so every console ends through its own
/// clean-up.
fn stop_flag() -> std::io::Result<Arc<AtomicBool>> {
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [
        signal_hook::consts::SIGTERM,
        signal_hook::consts::SIGINT,
        signal_hook::consts::SIGHUP,
    ] {
        signal_hook::flag::register(sig, Arc::clone(&stop))?;
    }
    Ok(stop)
}

/// Run a screen on the alternate screen until it quits or `stop` is raised; the terminal is
/// restored however the loop ends.
fn in_terminal(screen: &mut impl Screen, stop: &AtomicBool) -> Result<(), ConsoleError> {
    // Other hooks first, then ratatui's: it restores the terminal on panic.
    let mut terminal = ratatui::init();
    let result = event_loop(&mut terminal, screen, stop);
    // Not `ratatui::restore()`: it prints its error to stderr, which panics when the terminal
    // has hung up, and the session must still be finalised then. For the same reason a dead
    // terminal is not dropped: its `Drop` would print to it too.
    if ratatui::try_restore().is_err() {
        std::mem::forget(terminal);
    }
    result
}

/// What the event loop runs: a console's state, fed keys and time, drawn as a pure function.
trait Screen {
    fn handle_key(&mut self, key: KeyEvent);
    fn should_quit(&self) -> bool;
    /// Let `elapsed` wall time pass.
    fn tick(&mut self, elapsed: Duration);
    /// Whether one more tick within this frame would do more work (top speed).
    fn wants_more(&self) -> bool;
    fn draw(&self, frame: &mut ratatui::Frame);
}

/// A live console, logging each episode as it ends.
struct Live<'a> {
    app: &'a mut App,
    episodes_logged: usize,
}

impl Screen for Live<'_> {
    fn handle_key(&mut self, key: KeyEvent) {
        self.app.handle_key(key);
    }
    fn should_quit(&self) -> bool {
        self.app.should_quit()
    }
    fn tick(&mut self, elapsed: Duration) {
        self.app.tick(elapsed);
        let sums = self.app.driver().session().summaries();
        for e in &sums[self.episodes_logged..] {
            tracing::info!(
                episode = e.episode,
                score = e.score,
                steps = e.steps,
                reached = e.reached,
                attended = e.attended,
                labels = e.labels,
                "episode end"
            );
        }
        self.episodes_logged = sums.len();
    }
    fn wants_more(&self) -> bool {
        self.app.wants_more()
    }
    fn draw(&self, frame: &mut ratatui::Frame) {
        view::draw(frame, self.app);
    }
}

impl Screen for Replay {
    fn handle_key(&mut self, key: KeyEvent) {
        Replay::handle_key(self, key);
    }
    fn should_quit(&self) -> bool {
        Replay::should_quit(self)
    }
    fn tick(&mut self, elapsed: Duration) {
        Replay::tick(self, elapsed);
    }
    fn wants_more(&self) -> bool {
        false
    }
    fn draw(&self, frame: &mut ratatui::Frame) {
        frame.render_widget(self, frame.area());
    }
}

/// A live console on screen until the operator quits, the session ends or a signal arrives;
/// the session is finalised however it ends. Returns the recording's final state beside how
/// the console ended.
pub fn run_live(
    mut app: App,
    console: &ConsoleOptions,
) -> (Option<RecorderStatus>, Result<(), ConsoleError>) {
    let log = init_logging(console.log.as_deref());
    tracing::info!(mode = app.mode.name(), log = ?log, "console starting");
    let mut interrupted = true;
    let result = stop_flag().map_err(ConsoleError::from).and_then(|stop| {
        let r = in_terminal(
            &mut Live {
                app: &mut app,
                episodes_logged: 0,
            },
            &stop,
        );
        // A terminal that failed or went away ends the session as an interruption too:
        // its read error can arrive before the hang-up signal does, and the operator
        // did not quit.
        interrupted = stop.load(Ordering::Relaxed) || r.is_err();
        r
    });
    app.finish(interrupted);
    let recording = app.recording();
    let s = app.driver().session();
    tracing::info!(
        episodes = s.summaries().len(),
        steps = s.steps_taken(),
        labels = s.labels_given(),
        "console closed"
    );
    (recording, result)
}

/// Terminal events, read on their own thread: crossterm's reader can spin without returning
/// on a terminal that hung up, and the loop must still see the stop flag, finalise the
/// session and exit. The thread ends with the process.
fn terminal_events() -> mpsc::Receiver<std::io::Result<Event>> {
    let (tx, rx) = mpsc::sync_channel(64);
    std::thread::Builder::new()
        .name("terminal-input".into())
        .spawn(move || {
            loop {
                let ev = event::read();
                let failed = ev.is_err();
                if tx.send(ev).is_err() || failed {
                    break;
                }
            }
        })
        .expect("spawning the terminal input thread");
    rx
}

/// Draw, wait for a key or the next tick, update. Steps never hold up a frame: at top speed
/// a tick takes steps for most of a frame, then the screen is drawn again.
fn event_loop(
    terminal: &mut ratatui::DefaultTerminal,
    screen: &mut impl Screen,
    stop: &AtomicBool,
) -> Result<(), ConsoleError> {
    let events = terminal_events();
    let mut last_tick = Instant::now();
    let mut next_tick = last_tick + FRAME;
    loop {
        terminal.draw(|f| screen.draw(f))?;
        loop {
            let timeout = next_tick.saturating_duration_since(Instant::now());
            match events.recv_timeout(timeout) {
                Ok(Ok(Event::Key(key))) if key.kind != KeyEventKind::Release => {
                    screen.handle_key(key)
                }
                Ok(Ok(_)) | Err(mpsc::RecvTimeoutError::Timeout) => {}
                Ok(Err(e)) => return Err(ConsoleError::Terminal(e)),
                Err(mpsc::RecvTimeoutError::Disconnected) => return Err(ConsoleError::Gone),
            }
            if stop.load(Ordering::Relaxed) || screen.should_quit() {
                return Ok(());
            }
            if Instant::now() >= next_tick {
                break;
            }
        }
        let now = Instant::now();
        screen.tick(now - last_tick);
        let work_until = now + FRAME.mul_f64(0.6);
        while screen.wants_more() && Instant::now() < work_until {
            screen.tick(Duration::ZERO);
        }
        last_tick = now;
        next_tick = (next_tick + FRAME).max(Instant::now());
    }
}
