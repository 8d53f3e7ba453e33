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

use crate::cli::UsageError;
use crate::cmd::replay::ReplayArgs;
use crate::live::LiveArgs;
use anyhow::Context;
use app::{App, AppOptions, Mode};
use clap::Parser;
use crossterm::event::{self, Event, KeyEvent, KeyEventKind};
use replay::Replay;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, mpsc};
use std::time::{Duration, Instant};
use theme::Theme;

/// How the console looks and runs (the session's own options are [`LiveArgs`]).
#[derive(Debug, Clone, clap::Args)]
pub struct ConsoleArgs {
    /// Steps per second, or `max` (default: 1 when teaching, 8 in autoplay).
    #[arg(long, value_parser = parse_speed)]
    pub speed: Option<f64>,
    /// Start paused.
    #[arg(long)]
    pub paused: bool,
    /// Colour theme: default, light, high-contrast, colour-blind, monochrome, or a .toml
    /// path. `NO_COLOR` forces monochrome.
    #[arg(long)]
    pub theme: Option<String>,
    /// Log file (default `$XDG_STATE_HOME/amps-lab/amps-lab.log`).
    #[arg(long)]
    pub log: Option<PathBuf>,
}

/// `amps-lab teach`: live keyboard teaching.
#[derive(Debug, Clone, clap::Args)]
pub struct TeachArgs {
    #[command(flatten)]
    pub live: LiveArgs,
    #[command(flatten)]
    pub console: ConsoleArgs,
}

#[derive(Parser)]
struct DefaultTeach {
    #[command(flatten)]
    args: TeachArgs,
}

impl Default for TeachArgs {
    /// What `amps-lab` with no subcommand runs: every flag at its default.
    fn default() -> Self {
        DefaultTeach::parse_from(["amps-lab"]).args
    }
}

fn parse_speed(s: &str) -> Result<f64, String> {
    if s == "max" {
        return Ok(f64::INFINITY);
    }
    match s.parse::<f64>() {
        Ok(v) if v > 0.0 && v.is_finite() => Ok(v),
        _ => Err(format!(
            "'{s}' is not a speed (steps per second > 0, or max)"
        )),
    }
}

/// Build the console for a mode without touching the terminal: the driver (session, arm,
/// recorder) from [`LiveArgs`], and the theme.
pub fn build_app(
    mode: Mode,
    live: &LiveArgs,
    console: &ConsoleArgs,
    no_color: bool,
) -> Result<App, anyhow::Error> {
    let theme = Theme::select(console.theme.as_deref(), no_color)
        .map_err(|e| UsageError::new(format!("--theme: {e}")))?;
    let driver = live.driver(mode, || crate::live::prompt_password(&live.arm))?;
    let default_speed = match mode {
        Mode::Teach => 1.0,
        Mode::Autoplay => 8.0,
    };
    Ok(App::new(
        mode,
        driver,
        AppOptions {
            speed: console.speed.unwrap_or(default_speed),
            paused: console.paused,
            theme,
        },
    ))
}

fn no_color() -> bool {
    std::env::var_os("NO_COLOR").is_some_and(|v| !v.is_empty())
}

/// `amps-lab teach` (and `amps-lab` with no subcommand), or `amps-lab autoplay`.
pub fn run(mode: Mode, live: &LiveArgs, console: &ConsoleArgs) -> anyhow::Result<()> {
    let app = build_app(mode, live, console, no_color())?;
    run_console(app, console)
}

/// `amps-lab replay FILE`: index the file and play it back. A file that cannot be read is
/// reported before the screen changes.
pub fn run_replay(args: &ReplayArgs) -> anyhow::Result<()> {
    let mut replay = Replay::open(args, no_color())?;
    let log = init_logging(None);
    tracing::info!(file = %args.file.display(), steps = replay.steps(), log = ?log, "replay starting");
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
fn stop_flag() -> anyhow::Result<Arc<AtomicBool>> {
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [
        signal_hook::consts::SIGTERM,
        signal_hook::consts::SIGINT,
        signal_hook::consts::SIGHUP,
    ] {
        signal_hook::flag::register(sig, Arc::clone(&stop))
            .context("installing the signal handlers")?;
    }
    Ok(stop)
}

/// Run a screen on the alternate screen until it quits or `stop` is raised; the terminal is
/// restored however the loop ends.
fn in_terminal(screen: &mut impl Screen, stop: &AtomicBool) -> anyhow::Result<()> {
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

fn run_console(mut app: App, console: &ConsoleArgs) -> anyhow::Result<()> {
    let log = init_logging(console.log.as_deref());
    tracing::info!(mode = app.mode.name(), log = ?log, "console starting");
    let stop = stop_flag()?;
    let result = in_terminal(
        &mut Live {
            app: &mut app,
            episodes_logged: 0,
        },
        &stop,
    );
    // A terminal that failed or went away ends the session as an interruption too: its
    // read error can arrive before the hang-up signal does, and the operator did not quit.
    let recording = app.finish(stop.load(Ordering::Relaxed) || result.is_err());
    let s = app.driver().session();
    tracing::info!(
        episodes = s.summaries().len(),
        steps = s.steps_taken(),
        labels = s.labels_given(),
        "console closed"
    );
    if let Some(r) = recording {
        // The terminal may be gone (a hang-up): never panic on a closed stderr.
        let mut err = std::io::stderr();
        let _ = match r.error {
            None => writeln!(err, "session recorded to {}", r.path.display()),
            Some(e) => writeln!(err, "session file {}: {e}", r.path.display()),
        };
    }
    result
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
) -> anyhow::Result<()> {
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
                Ok(Err(e)) => {
                    return Err(anyhow::Error::new(e).context("the terminal stopped answering"));
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    anyhow::bail!("the terminal went away")
                }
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
