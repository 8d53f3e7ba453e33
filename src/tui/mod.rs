//! The teaching console: live keyboard teaching (`teach`), oracle autoplay (`autoplay`) and
//! session replay (`replay FILE`) in one terminal screen. The step loop, the learner, the arm
//! and the session files are the library's; this module maps keys to intents, draws state,
//! and owns the terminal: one event loop runs every console.

pub mod app;
pub mod keys;
pub mod pacing;
pub mod replay;
mod replay_view;
pub mod theme;
pub mod view;

use crate::driver::Driver;
use crate::record::writer::RecorderStatus;
use app::{App, AppOptions, Mode};
use crossterm::event::{self, Event, KeyEvent, KeyEventKind, MouseButton, MouseEventKind};
use ratatui::Terminal;
use ratatui::backend::Backend;
use ratatui::buffer::Buffer;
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
    /// Pause after each episode with a one-line summary (space starts the next).
    pub pause_between_episodes: bool,
    /// Teaching for a study participant: the grid, the arm, attention and good/bad buttons
    /// (clickable), with the learner's internals hidden.
    pub participant: bool,
}

/// The console for a mode around a built driver, without touching the terminal.
pub fn build_app(mode: Mode, driver: Driver, console: &ConsoleOptions) -> App {
    let mut app = App::new(
        mode,
        driver,
        AppOptions {
            speed: console.speed,
            paused: console.paused,
            theme: console.theme.clone(),
        },
    );
    app.pause_between_episodes = console.pause_between_episodes;
    app.participant = console.participant && mode == Mode::Teach;
    app
}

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
        let r = in_terminal(
            &mut Live {
                // A resumed session's earlier episodes were logged when they ran.
                episodes_logged: app.driver().session().summaries().len(),
                app: &mut app,
            },
            &stop,
        );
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

/// What waiting for a terminal event gave.
#[derive(Debug)]
pub enum Polled {
    Event(Event),
    /// Nothing within the timeout.
    Timeout,
    /// The source has ended: the terminal went away, or a script ran out.
    Closed,
}

/// Where the event loop's events come from and where its frames go, so a test can run the
/// real loop with a script: events in, frames out (bandwhich's `OsInputOutput` pattern).
pub trait EventSource {
    /// The next event, waiting at most `timeout`.
    fn next(&mut self, timeout: Duration) -> std::io::Result<Polled>;
    /// A frame was drawn (after every key, and once per tick).
    fn frame(&mut self, _screen: &Buffer) {}
}

/// The real terminal's events, read on their own thread: crossterm's reader can spin without
/// returning on a terminal that hung up, and the loop must still see the stop flag, finalise
/// the session and exit. The thread ends with the process.
struct TerminalEvents(mpsc::Receiver<std::io::Result<Event>>);

impl TerminalEvents {
    fn spawn() -> TerminalEvents {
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
        TerminalEvents(rx)
    }
}

impl EventSource for TerminalEvents {
    fn next(&mut self, timeout: Duration) -> std::io::Result<Polled> {
        match self.0.recv_timeout(timeout) {
            Ok(Ok(ev)) => Ok(Polled::Event(ev)),
            Ok(Err(e)) => Err(e),
            Err(mpsc::RecvTimeoutError::Timeout) => Ok(Polled::Timeout),
            Err(mpsc::RecvTimeoutError::Disconnected) => Ok(Polled::Closed),
        }
    }
}

/// Why the event loop stopped early.
#[derive(Debug, thiserror::Error)]
pub enum LoopError {
    #[error("the terminal stopped answering: {0}")]
    Terminal(#[from] std::io::Error),
    #[error("the terminal went away")]
    Closed,
}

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
fn in_terminal(screen: &mut impl Screen, stop: &AtomicBool) -> Result<(), LoopError> {
    // Other hooks first, then ratatui's: it restores the terminal on panic.
    let mut terminal = ratatui::init();
    let mouse = screen.wants_mouse();
    if mouse {
        // Best effort: without mouse capture the buttons' keys still work.
        let _ = crossterm::execute!(std::io::stdout(), event::EnableMouseCapture);
    }
    let result = event_loop(&mut terminal, screen, &mut TerminalEvents::spawn(), stop);
    if mouse {
        let _ = crossterm::execute!(std::io::stdout(), event::DisableMouseCapture);
    }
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
    /// The terminal's size, at the start and whenever it changes.
    fn resize(&mut self, _width: u16, _height: u16) {}
    /// A left click.
    fn click(&mut self, _x: u16, _y: u16) {}
    /// Whether clicks are wanted (mouse capture is on only then).
    fn wants_mouse(&self) -> bool {
        false
    }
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
    fn resize(&mut self, width: u16, height: u16) {
        self.app.resize(width, height);
    }
    fn click(&mut self, x: u16, y: u16) {
        self.app.click(x, y);
    }
    fn wants_mouse(&self) -> bool {
        self.app.participant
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

/// Run a live console's event loop on `terminal` with events from `events` until it quits,
/// `stop` is raised, or the events end. The terminal itself is not set up or restored: a test
/// passes a `TestBackend` and a script.
pub fn run_app<B: Backend>(
    app: &mut App,
    terminal: &mut Terminal<B>,
    events: &mut impl EventSource,
    stop: &AtomicBool,
) -> Result<(), LoopError>
where
    B::Error: Send + Sync + 'static,
{
    event_loop(
        terminal,
        &mut Live {
            episodes_logged: app.driver().session().summaries().len(),
            app,
        },
        events,
        stop,
    )
}

/// Draw, wait for a key or the next tick, update. A key is answered in the frame drawn right
/// after it; steps never hold up a frame: at top speed a tick takes steps for most of a
/// frame, then the screen is drawn again.
fn event_loop<B: Backend>(
    terminal: &mut Terminal<B>,
    screen: &mut impl Screen,
    events: &mut impl EventSource,
    stop: &AtomicBool,
) -> Result<(), LoopError>
where
    B::Error: Send + Sync + 'static,
{
    let size = terminal.size().map_err(std::io::Error::other)?;
    screen.resize(size.width, size.height);
    let mut last_tick = Instant::now();
    let mut next_tick = last_tick + FRAME;
    loop {
        let frame = terminal
            .draw(|f| screen.draw(f))
            .map_err(std::io::Error::other)?;
        events.frame(frame.buffer);
        loop {
            let timeout = next_tick.saturating_duration_since(Instant::now());
            let answered = match events.next(timeout)? {
                Polled::Event(Event::Key(key)) if key.kind != KeyEventKind::Release => {
                    screen.handle_key(key);
                    true
                }
                Polled::Event(Event::Resize(w, h)) => {
                    screen.resize(w, h);
                    true
                }
                Polled::Event(Event::Mouse(m))
                    if m.kind == MouseEventKind::Down(MouseButton::Left) =>
                {
                    screen.click(m.column, m.row);
                    true
                }
                Polled::Event(_) | Polled::Timeout => false,
                Polled::Closed => return Err(LoopError::Closed),
            };
            if stop.load(Ordering::Relaxed) || screen.should_quit() {
                return Ok(());
            }
            if answered || Instant::now() >= next_tick {
                break;
            }
        }
        let now = Instant::now();
        if now >= next_tick {
            screen.tick(now - last_tick);
            let work_until = now + FRAME.mul_f64(0.6);
            while screen.wants_more() && Instant::now() < work_until {
                screen.tick(Duration::ZERO);
            }
            last_tick = now;
            next_tick = (next_tick + FRAME).max(Instant::now());
        }
    }
}
