//! Shared helpers for the console tests: apps built without a terminal, a scripted arm, key
//! presses, rendering into a TestBackend, and a scripted terminal in virtual time that runs
//! the real event loop.
#![allow(dead_code)]

use amps_lab::arm::{
    Arm, ArmError, ArmFault, ArmKind, ArmState, ArmStatus, Pose, Progress, RoutineStep,
};
use amps_lab::cmd::config::UserConfig;
use amps_lab::cmd::{Cli, Command};
use amps_lab::driver::Driver;
use amps_lab::tui::app::{App, Mode};
use amps_lab::tui::keys;
use amps_lab::tui::replay::Replay;
use amps_lab::tui::theme::Theme;
use amps_lab::tui::{self, ConsoleOptions};
use amps_lab::tui::{EventSource, LoopError, Polled};
use clap::Parser;
use crossterm::event::Event;
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::buffer::Buffer;
use std::collections::VecDeque;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

/// A console as `amps-lab teach ARGS…` would build it (learner only), from the real command
/// line parser.
pub fn teach(args: &[&str]) -> App {
    let Command::Teach(a) = parse("teach", args) else {
        unreachable!()
    };
    a.app(&UserConfig::default()).unwrap()
}

/// A console as `amps-lab autoplay ARGS…` would build it (learner only).
pub fn autoplay(args: &[&str]) -> App {
    let Command::Autoplay(a) = parse("autoplay", args) else {
        unreachable!()
    };
    let console = a
        .console
        .live_options(
            &UserConfig::default(),
            amps_lab::cmd::autoplay::DEFAULT_SPEED,
            &a.live_console,
            false,
        )
        .unwrap();
    App::new(
        Mode::Autoplay,
        a.driver(&UserConfig::default()).unwrap(),
        &console,
    )
}

fn parse(cmd: &str, args: &[&str]) -> Command {
    let mut argv = vec!["amps-lab", cmd, "--arm", "none", "--no-record"];
    argv.extend_from_slice(args);
    Cli::parse_from(argv).command.expect("a subcommand")
}

/// A teach console driving [`ScriptedArm`].
pub fn teach_with_arm(args: &[&str]) -> App {
    teach_with(ScriptedArm::default(), args)
}

/// A teach console driving `arm`, paused.
pub fn teach_with(arm: ScriptedArm, args: &[&str]) -> App {
    let Command::Teach(a) = parse("teach", args) else {
        unreachable!()
    };
    let control = amps_lab::session::AttentionControl::Operator;
    let config = a.run.config(
        a.algorithm,
        control,
        Some(amps_lab::teacher::Teacher::Human),
    );
    let opts = ConsoleOptions {
        paused: true,
        ..ConsoleOptions::new(1.0, Theme::default_theme())
    };
    driving(Mode::Teach, config.unwrap(), arm, &opts)
}

/// An autoplay console driving `arm`, running at `speed` steps per second.
pub fn autoplay_with(arm: ScriptedArm, speed: f64, args: &[&str]) -> App {
    let Command::Autoplay(a) = parse("autoplay", args) else {
        unreachable!()
    };
    let control = amps_lab::session::AttentionControl::Schedule;
    let config = a.run.config(a.algorithm, control, None);
    let opts = ConsoleOptions::new(speed, Theme::default_theme());
    driving(Mode::Autoplay, config.unwrap(), arm, &opts)
}

/// A console of `mode` on a session of `config` driving `arm`, unrecorded.
fn driving(
    mode: Mode,
    config: amps_lab::session::SessionConfig,
    arm: ScriptedArm,
    opts: &ConsoleOptions,
) -> App {
    let session = amps_lab::session::Session::new(config).unwrap();
    App::new(mode, Driver::new(session, Some(Box::new(arm)), None), opts)
}

/// The console options `amps-lab teach` starts with when no flag is given.
pub fn console_defaults() -> ConsoleOptions {
    amps_lab::cmd::args::ConsoleArgs::default()
        .options(&UserConfig::default(), amps_lab::cmd::teach::DEFAULT_SPEED)
        .unwrap()
}

/// The grid's cells as drawn (one row of symbols per grid row), read from the grid panel at
/// the screen's top left.
pub fn grid_cells(screen: &str) -> Vec<Vec<char>> {
    screen
        .lines()
        .skip(1)
        .take_while(|l| l.starts_with('│'))
        .map(|l| {
            let panel: String = l.chars().skip(1).take_while(|&c| c != '│').collect();
            panel
        })
        .take_while(|p| !p.contains("cup"))
        .map(|p| p.chars().filter(|c| !c.is_whitespace()).collect::<Vec<_>>())
        .filter(|r| !r.is_empty())
        .collect()
}

/// The first line of the grid panel (its title).
pub fn grid_title(screen: &str) -> String {
    let top = screen.lines().next().unwrap_or("");
    top.split('┐').next().unwrap_or("").to_owned()
}

/// What the arm panel says the arm is doing (its line naming a routine step), if any.
pub fn arm_doing(screen: &str) -> Option<&'static str> {
    [
        "releasing at",
        "gripping at",
        "carrying back",
        "pushing",
        "going home",
    ]
    .into_iter()
    .find(|w| screen.contains(w))
}

pub fn key(c: char) -> KeyEvent {
    KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE)
}

pub fn ctrl(c: char) -> KeyEvent {
    KeyEvent::new(KeyCode::Char(c), KeyModifiers::CONTROL)
}

/// A terminal key into a console's state, translated as the event loop translates it.
pub trait KeyIn {
    fn key_in(&mut self, key: KeyEvent);
}

impl KeyIn for App {
    fn key_in(&mut self, key: KeyEvent) {
        let press = keys::press_for(key, self.console());
        self.press(press);
    }
}

impl KeyIn for Replay {
    fn key_in(&mut self, key: KeyEvent) {
        self.press(keys::press_for(key, keys::Console::Replay));
    }
}

/// Press keys, ticking a frame after each so queued inputs apply.
pub fn press(app: &mut App, keys: &str) {
    for c in keys.chars() {
        app.key_in(key(c));
        app.tick(Duration::from_millis(33));
    }
}

pub fn render(app: &App, w: u16, h: u16) -> Terminal<TestBackend> {
    let mut t = Terminal::new(TestBackend::new(w, h)).unwrap();
    t.draw(|f| tui::view::draw(f, app)).unwrap();
    t
}

/// The screen's text, one line per row.
pub fn screen(app: &App, w: u16, h: u16) -> String {
    render(app, w, h).backend().to_string()
}

/// An arm whose pushes take one virtual second (other routine steps a tenth) and sweep the
/// joints between two poses; it can be told to fail the next push.
#[derive(Debug, Default)]
pub struct ScriptedArm {
    /// Elapsed and total virtual seconds of the move in progress.
    moving: Option<f64>,
    duration: f64,
    pub fail_next: bool,
    /// Fail this push (1-based, counted from the session's first) half-way, as `fail_next`.
    pub fail_push: Option<u32>,
    pushes_begun: u32,
    /// How long each step of the cup routine (not a push) takes, virtual seconds; 0.1 if unset.
    pub routine_secs: Option<f64>,
    fault: Option<ArmFault>,
    pushes: u32,
}

const FROM: [f64; 6] = [0.0, 15.0, -130.0, 0.0, 55.0, 90.0];
const TO: [f64; 6] = [20.0, 40.0, -100.0, 0.0, 60.0, 90.0];

impl Arm for ScriptedArm {
    fn kind(&self) -> ArmKind {
        ArmKind::Sim
    }
    fn begin(&mut self, step: RoutineStep) -> Result<(), ArmError> {
        if self.moving.is_some() {
            return Err(ArmError::Busy);
        }
        if let Some(f) = &self.fault {
            return Err(ArmError::Fault(f.clone()));
        }
        self.duration = if matches!(step, RoutineStep::Push { .. }) {
            self.pushes_begun += 1;
            if self.fail_push == Some(self.pushes_begun) {
                self.fail_next = true;
            }
            1.0
        } else {
            self.routine_secs.unwrap_or(0.1)
        };
        self.moving = Some(0.0);
        Ok(())
    }
    fn poll(&mut self, elapsed: Duration) -> Progress {
        let Some(t) = self.moving.as_mut() else {
            return match &self.fault {
                Some(f) => Progress::Failed(f.clone()),
                None => Progress::Idle,
            };
        };
        *t += elapsed.as_secs_f64();
        if self.fail_next && *t > 0.5 {
            self.fail_next = false;
            self.moving = None;
            let f = ArmFault::Aborted {
                reason: "scripted".into(),
            };
            self.fault = Some(f.clone());
            return Progress::Failed(f);
        }
        if *t >= self.duration {
            self.moving = None;
            self.pushes += 1;
            Progress::Done
        } else {
            Progress::Moving {
                fraction: *t / self.duration,
            }
        }
    }
    fn state(&self) -> ArmState {
        let f = self
            .moving
            .unwrap_or(if self.pushes % 2 == 1 { 1.0 } else { 0.0 });
        let mut joints = [0.0; 6];
        for i in 0..6 {
            joints[i] = FROM[i] + (TO[i] - FROM[i]) * f;
        }
        ArmState {
            joints_deg: joints,
            tool: Pose {
                x: 0.45 + 0.03 * f,
                y: 0.0,
                z: 0.05,
                theta_x: 180.0,
                theta_y: 0.0,
                theta_z: 90.0,
            },
            gripper: 0.6,
            status: match (&self.fault, self.moving) {
                (Some(f), _) => ArmStatus::Faulted {
                    reason: f.to_string(),
                },
                (None, Some(_)) => ArmStatus::Moving,
                (None, None) => ArmStatus::Idle,
            },
        }
    }
    fn stop(&mut self) {
        if self.moving.take().is_some() {
            self.fault = Some(ArmFault::Stopped);
        }
    }
    fn clear_faults(&mut self) -> Result<(), ArmError> {
        self.fault = None;
        Ok(())
    }
}

/// `ms` milliseconds.
pub fn ms(ms: u64) -> Duration {
    Duration::from_millis(ms)
}

/// One moment of a [`Script`].
enum Act {
    Event(Event),
    /// Let this much virtual time pass with no event.
    Advance(Duration),
    /// Let time pass until a drawn frame satisfies the test, failing past `within`.
    Until {
        what: String,
        test: Box<dyn Fn(&str) -> bool>,
        within: Duration,
    },
}

/// What the script is waiting for.
enum Waiting {
    /// Virtual time to reach this instant.
    Until(Duration),
    /// A frame to pass the test before the deadline.
    Screen {
        what: String,
        test: Box<dyn Fn(&str) -> bool>,
        deadline: Duration,
    },
}

/// A frame the loop drew: when (virtual time), after how many events, and its text.
#[derive(Debug, Clone)]
pub struct Shot {
    pub at: Duration,
    pub events: usize,
    pub text: String,
}

/// A scripted terminal in virtual time: the real event loop runs against it and every frame
/// is kept with its virtual time. Time passes only while the loop waits (or works, at a
/// fixed [`Script::WORK_COST`] per tick), so the frames are the same on any machine at any
/// load. Events arrive at exact virtual instants (at top speed, up to a frame's work later);
/// each is answered in the next frame.
///
/// ```ignore
/// let s = Script::new().advance(ms(400)).key(key('.')).until("step 2", ms(5000)).key(ctrl('c'));
/// let s = s.run_live(&mut app);
/// assert!(s.answer(1).contains("…"));
/// ```
pub struct Script {
    acts: VecDeque<Act>,
    now: Duration,
    waiting: Option<Waiting>,
    /// Events delivered so far, and the virtual time of each.
    delivered: Vec<Duration>,
    shots: Vec<Shot>,
    /// The scripted terminal's size.
    size: (u16, u16),
}

impl Default for Script {
    fn default() -> Script {
        Script::new()
    }
}

impl Script {
    /// Virtual time each extra tick of work costs at top speed (which works for 60% of a
    /// frame: four extra ticks of 256 steps).
    pub const WORK_COST: Duration = Duration::from_millis(5);
    /// The terminal's size in scripted runs.
    pub const SIZE: (u16, u16) = (120, 40);

    pub fn new() -> Script {
        Script {
            acts: VecDeque::new(),
            now: Duration::ZERO,
            waiting: None,
            delivered: Vec::new(),
            shots: Vec::new(),
            size: Self::SIZE,
        }
    }

    /// Run on a terminal of `w`×`h` instead of [`Script::SIZE`].
    pub fn sized(mut self, w: u16, h: u16) -> Script {
        self.size = (w, h);
        self
    }

    /// Let `d` of virtual time pass.
    pub fn advance(mut self, d: Duration) -> Script {
        self.acts.push_back(Act::Advance(d));
        self
    }
    /// A key press, now.
    pub fn key(mut self, k: crossterm::event::KeyEvent) -> Script {
        self.acts.push_back(Act::Event(Event::Key(k)));
        self
    }
    /// Key presses for each character, one after another at the same instant.
    pub fn keys(self, chars: &str) -> Script {
        chars.chars().fold(self, |s, c| s.key(key(c)))
    }
    /// The terminal reports a new size (the scripted backend keeps drawing at [`Script::SIZE`]).
    pub fn resize(mut self, w: u16, h: u16) -> Script {
        self.acts.push_back(Act::Event(Event::Resize(w, h)));
        self
    }
    /// Let time pass until the screen shows `text`, failing if it does not within `within`
    /// of virtual time.
    pub fn until(self, text: &str, within: Duration) -> Script {
        let t = text.to_owned();
        self.until_screen(text, move |s| s.contains(&t), within)
    }
    /// Let time pass until a frame passes `test` (`what` names it in the failure).
    pub fn until_screen(
        mut self,
        what: &str,
        test: impl Fn(&str) -> bool + 'static,
        within: Duration,
    ) -> Script {
        self.acts.push_back(Act::Until {
            what: what.to_owned(),
            test: Box::new(test),
            within,
        });
        self
    }

    /// Run a live console's real event loop on this script (a 120×40 TestBackend) until it
    /// quits or the script ends.
    pub fn run_live(mut self, app: &mut App) -> Script {
        let mut terminal = Terminal::new(TestBackend::new(self.size.0, self.size.1)).unwrap();
        let r = tui::run(
            &mut terminal,
            &mut tui::Live::new(app),
            &mut self,
            &AtomicBool::new(false),
        );
        self.ended(r)
    }
    /// Run any screen's real event loop on this script (a study participant's, say).
    pub fn run_screen(mut self, screen: &mut impl tui::Screen) -> Script {
        let mut terminal = Terminal::new(TestBackend::new(self.size.0, self.size.1)).unwrap();
        let r = tui::run(&mut terminal, screen, &mut self, &AtomicBool::new(false));
        self.ended(r)
    }
    /// Run a replay's real event loop on this script.
    pub fn run_replay(mut self, replay: &mut Replay) -> Script {
        let mut terminal = Terminal::new(TestBackend::new(self.size.0, self.size.1)).unwrap();
        let r = tui::run(&mut terminal, replay, &mut self, &AtomicBool::new(false));
        self.ended(r)
    }
    fn ended(self, r: Result<(), LoopError>) -> Script {
        match r {
            Ok(()) | Err(LoopError::Closed) => self,
            Err(e) => panic!("{e}"),
        }
    }

    /// Every frame drawn, in order.
    pub fn shots(&self) -> &[Shot] {
        &self.shots
    }
    /// The frame drawn right after the `n`th event (1-based): its answer.
    pub fn answer(&self, n: usize) -> &str {
        &self
            .shots
            .iter()
            .find(|s| s.events >= n)
            .unwrap_or_else(|| panic!("no frame after event {n}"))
            .text
    }
    /// The last frame drawn before the `n`th event (1-based).
    pub fn before(&self, n: usize) -> &str {
        &self
            .shots
            .iter()
            .rfind(|s| s.events < n)
            .unwrap_or_else(|| panic!("no frame before event {n}"))
            .text
    }
    /// The virtual time the `n`th event (1-based) arrived.
    pub fn when(&self, n: usize) -> Duration {
        self.delivered[n - 1]
    }
    /// The screen as it was at virtual time `t`: the last frame drawn at or before it.
    pub fn at(&self, t: Duration) -> &str {
        &self
            .shots
            .iter()
            .rfind(|s| s.at <= t)
            .unwrap_or_else(|| panic!("no frame by {t:?}"))
            .text
    }
    /// The last frame drawn.
    pub fn last(&self) -> &str {
        &self.shots.last().expect("a frame").text
    }
    /// The virtual time now (at the end of a run: when it ended).
    pub fn elapsed(&self) -> Duration {
        self.now
    }
}

/// A buffer's text, one line per row.
pub fn buffer_text(buf: &Buffer) -> String {
    let mut s = String::new();
    for y in 0..buf.area.height {
        for x in 0..buf.area.width {
            s.push_str(buf[(x, y)].symbol());
        }
        s.push('\n');
    }
    s
}

impl EventSource for Script {
    fn now(&self) -> Duration {
        self.now
    }

    fn next(&mut self, timeout: Duration) -> std::io::Result<Polled> {
        loop {
            match &self.waiting {
                Some(Waiting::Until(end)) => {
                    let end = *end;
                    self.now += timeout.min(end.saturating_sub(self.now));
                    if self.now >= end {
                        self.waiting = None;
                    }
                    return Ok(Polled::Timeout);
                }
                Some(Waiting::Screen { what, deadline, .. }) => {
                    if self.now > *deadline {
                        return Err(std::io::Error::other(format!(
                            "the screen did not show {what:?} by {:?} of virtual time; the last frame:\n{}",
                            self.now,
                            self.shots.last().map_or("", |s| s.text.as_str())
                        )));
                    }
                    self.now += timeout;
                    return Ok(Polled::Timeout);
                }
                None => {}
            }
            match self.acts.pop_front() {
                None => return Ok(Polled::Closed),
                Some(Act::Event(e)) => {
                    self.delivered.push(self.now);
                    return Ok(Polled::Event(e));
                }
                Some(Act::Advance(d)) => self.waiting = Some(Waiting::Until(self.now + d)),
                Some(Act::Until { what, test, within }) => {
                    if !self.shots.last().is_some_and(|s| test(&s.text)) {
                        self.waiting = Some(Waiting::Screen {
                            what,
                            test,
                            deadline: self.now + within,
                        });
                    }
                }
            }
        }
    }

    fn worked(&mut self) {
        self.now += Self::WORK_COST;
    }

    fn frame(&mut self, screen: &Buffer) {
        let text = buffer_text(screen);
        if let Some(Waiting::Screen { test, .. }) = &self.waiting
            && test(&text)
        {
            self.waiting = None;
        }
        self.shots.push(Shot {
            at: self.now,
            events: self.delivered.len(),
            text,
        });
    }
}
