//! The teaching console: live keyboard teaching (`teach`) and oracle autoplay (`autoplay`) in
//! one terminal screen. The step loop, the learner and the arm are the library's; this module
//! maps keys to inputs, draws state, and owns the terminal.

pub mod app;
pub mod keys;
pub mod theme;
pub mod view;

use crate::arm::Arm;
use crate::arm::calibration::Calibration;
use crate::arm::sim::{SimArm, SimConfig};
use crate::attention::AttentionSchedule;
use crate::cli::UsageError;
use crate::driver::Driver;
use crate::learner::Algorithm;
use crate::profile::Profile;
use crate::record::writer::{Recorder, create_in};
use crate::record::{ArmInfo, Header};
use crate::session::{AttentionControl, Session, SessionConfig};
use crate::teacher::Teacher;
use anyhow::Context;
use app::{App, AppOptions, Mode};
use clap::Parser;
use crossterm::event::{self, Event, KeyEventKind};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};
use theme::Theme;

/// Options every console mode takes.
#[derive(Debug, Clone, clap::Args)]
pub struct ConsoleArgs {
    /// Learner profile: `paper`, `seed-code`, or the path of a .toml profile.
    #[arg(long, default_value = "paper")]
    pub profile: String,
    /// q-learning, policy-shaping, amps, best-action or similarity.
    #[arg(long, default_value = "amps")]
    pub algorithm: Algorithm,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Grid side length.
    #[arg(long, default_value_t = 7)]
    pub grid: u16,
    #[arg(long, default_value_t = 50)]
    pub episodes: u32,
    /// Steps before an episode times out.
    #[arg(long, default_value_t = 40)]
    pub max_steps: u32,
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
    /// The arm: `sim` (the simulated Gen3), `none` (the learner alone) or `kortex://HOST`.
    #[arg(long, default_value = "sim")]
    pub arm: String,
    /// Record the session to this file (default: a new file in `sessions/`).
    #[arg(long, conflicts_with = "no_record")]
    pub record: Option<PathBuf>,
    /// Do not record the session.
    #[arg(long)]
    pub no_record: bool,
    /// Log file (default `$XDG_STATE_HOME/amps-lab/amps-lab.log`).
    #[arg(long)]
    pub log: Option<PathBuf>,
}

/// `amps-lab teach`: live keyboard teaching.
#[derive(Debug, Clone, clap::Args)]
pub struct TeachArgs {
    #[command(flatten)]
    pub console: ConsoleArgs,
}

/// `amps-lab autoplay`: a scripted teacher labels on an attention schedule.
#[derive(Debug, Clone, clap::Args)]
pub struct AutoplayArgs {
    #[command(flatten)]
    pub console: ConsoleArgs,
    /// oracle, noisy-oracle[:C], seed-rule, human or none (default: the profile's).
    #[arg(long)]
    pub teacher: Option<Teacher>,
    /// paper, seed-code, always, never, p=PROB or ranges like 0-4,20-25 (default: the
    /// profile's).
    #[arg(long)]
    pub attention: Option<AttentionSchedule>,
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

/// The arm a `--arm` value names, placed over a `grid`-sized board.
pub fn open_arm(spec: &str, grid: u16) -> Result<Option<Box<dyn Arm>>, UsageError> {
    match spec {
        "sim" => {
            let cal = Calibration::centred(grid)
                .map_err(|e| UsageError::new(format!("--arm sim: {e}")))?;
            let arm = SimArm::new(SimConfig::new(cal))
                .map_err(|e| UsageError::new(format!("--arm sim: {e}")))?;
            Ok(Some(Box::new(arm)))
        }
        "none" => Ok(None),
        s if s.starts_with("kortex://") => Err(UsageError::new(format!(
            "--arm {s}: the console does not drive a Kortex arm yet (use --arm sim)"
        ))),
        s => Err(UsageError::new(format!(
            "--arm '{s}': unknown arm (expected sim, none or kortex://HOST)"
        ))),
    }
}

fn base_config(c: &ConsoleArgs) -> Result<SessionConfig, UsageError> {
    let profile =
        Profile::load(&c.profile).map_err(|e| UsageError::new(format!("--profile: {e}")))?;
    let mut cfg = SessionConfig::new(profile, c.algorithm);
    cfg.grid = c.grid;
    cfg.episodes = c.episodes;
    cfg.max_steps = c.max_steps;
    cfg.seed = c.seed;
    Ok(cfg)
}

/// The teach console's session: keys label, the operator owns attention.
pub fn teach_config(args: &TeachArgs) -> Result<SessionConfig, UsageError> {
    let mut cfg = base_config(&args.console)?;
    cfg.teacher = Teacher::Human;
    cfg.attention_control = AttentionControl::Operator;
    Ok(cfg)
}

/// The autoplay console's session: the teacher labels on the schedule.
pub fn autoplay_config(args: &AutoplayArgs) -> Result<SessionConfig, UsageError> {
    let mut cfg = base_config(&args.console)?;
    if let Some(t) = args.teacher {
        cfg.teacher = t;
    }
    if let Some(a) = &args.attention {
        cfg.attention = a.clone();
    }
    cfg.attention_control = AttentionControl::Schedule;
    Ok(cfg)
}

/// Where recordings go unless `--record` names a file.
pub const SESSIONS_DIR: &str = "sessions";

/// Build the console for a mode without touching the terminal: the session, the arm, the
/// recorder (unless `--no-record`) and the theme.
pub fn build_app(
    mode: Mode,
    cfg: SessionConfig,
    console: &ConsoleArgs,
    no_color: bool,
) -> Result<App, anyhow::Error> {
    let theme = Theme::select(console.theme.as_deref(), no_color)
        .map_err(|e| UsageError::new(format!("--theme: {e}")))?;
    let arm = open_arm(&console.arm, cfg.grid)?;
    let recorder = if console.no_record {
        None
    } else {
        let arm_info = ArmInfo {
            kind: arm.as_ref().map_or("none", |a| a.kind()).into(),
            address: None,
            calibration: None,
        };
        let header = Header::new(&mode.name().to_lowercase(), cfg.clone(), arm_info);
        Some(match &console.record {
            Some(path) => Recorder::create(path, &header)?,
            None => create_in(Path::new(SESSIONS_DIR), &header)?,
        })
    };
    let session = Session::new(cfg).map_err(|e| UsageError::new(e.to_string()))?;
    let default_speed = match mode {
        Mode::Teach => 1.0,
        Mode::Autoplay => 8.0,
    };
    Ok(App::new(
        mode,
        Driver::new(session, arm, recorder),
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

/// `amps-lab teach` (and `amps-lab` with no subcommand).
pub fn run_teach(args: TeachArgs) -> anyhow::Result<()> {
    let cfg = teach_config(&args)?;
    let app = build_app(Mode::Teach, cfg, &args.console, no_color())?;
    run_console(app, &args.console)
}

/// `amps-lab autoplay`.
pub fn run_autoplay(args: AutoplayArgs) -> anyhow::Result<()> {
    let cfg = autoplay_config(&args)?;
    let app = build_app(Mode::Autoplay, cfg, &args.console, no_color())?;
    run_console(app, &args.console)
}

fn log_path(console: &ConsoleArgs) -> Option<PathBuf> {
    if let Some(p) = &console.log {
        return Some(p.clone());
    }
    let state = std::env::var_os("XDG_STATE_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".local/state")))?;
    Some(state.join("amps-lab").join("amps-lab.log"))
}

/// Log to a file, never to the screen being drawn. A log that cannot be opened is skipped.
fn init_logging(console: &ConsoleArgs) -> Option<PathBuf> {
    let path = log_path(console)?;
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

fn run_console(mut app: App, console: &ConsoleArgs) -> anyhow::Result<()> {
    let log = init_logging(console);
    tracing::info!(mode = app.mode.name(), log = ?log, "console starting");
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [
        signal_hook::consts::SIGTERM,
        signal_hook::consts::SIGINT,
        signal_hook::consts::SIGHUP,
    ] {
        signal_hook::flag::register(sig, Arc::clone(&stop))
            .context("installing the signal handlers")?;
    }
    // Other hooks first, then ratatui's: it restores the terminal on panic.
    let mut terminal = ratatui::init();
    let result = event_loop(&mut terminal, &mut app, &stop);
    ratatui::restore();
    let recording = app.finish(stop.load(Ordering::Relaxed));
    let s = app.driver().session();
    tracing::info!(
        episodes = s.summaries().len(),
        steps = s.steps_taken(),
        labels = s.labels_given(),
        "console closed"
    );
    if let Some(r) = recording {
        match r.error {
            None => eprintln!("session recorded to {}", r.path.display()),
            Some(e) => eprintln!("session file {}: {e}", r.path.display()),
        }
    }
    result
}

/// Draw, wait for a key or the next tick, update. Steps never hold up a frame: at top speed
/// a tick takes steps for most of a frame, then the screen is drawn again.
fn event_loop(
    terminal: &mut ratatui::DefaultTerminal,
    app: &mut App,
    stop: &AtomicBool,
) -> anyhow::Result<()> {
    let mut last_tick = Instant::now();
    let mut next_tick = last_tick + FRAME;
    let mut episodes_logged = 0;
    loop {
        terminal.draw(|f| view::draw(f, app))?;
        loop {
            let timeout = next_tick.saturating_duration_since(Instant::now());
            if event::poll(timeout)?
                && let Event::Key(key) = event::read()?
                && key.kind != KeyEventKind::Release
            {
                app.handle_key(key);
            }
            if stop.load(Ordering::Relaxed) || app.should_quit() {
                return Ok(());
            }
            if Instant::now() >= next_tick {
                break;
            }
        }
        let now = Instant::now();
        app.tick(now - last_tick);
        let work_until = now + FRAME.mul_f64(0.6);
        while app.wants_more() && Instant::now() < work_until {
            app.tick(Duration::ZERO);
        }
        last_tick = now;
        next_tick = (next_tick + FRAME).max(Instant::now());
        let sums = app.driver().session().summaries();
        for e in &sums[episodes_logged..] {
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
        episodes_logged = sums.len();
    }
}
