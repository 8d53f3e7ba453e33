//! The console's state and how intents and time change it: view settings plus the
//! [`Driver`] that runs the step loop. No terminal (keys arrive as [`Press`]es, translated at
//! the edge), no clock (elapsed time is passed in), so key sequences are tested directly.
//!
//! Every key is answered in the frame drawn after it: a request the arm must finish a move
//! for is queued in the driver, and the screen shows it as pending (from the driver's queue)
//! until it applies, then confirms it.

use super::keys::{Console, Intent, Press};
use super::layout::{Button, MIN_HEIGHT, MIN_WIDTH, button_at};
use super::options::ConsoleOptions;
use super::pacing::{Notice, Pace};
use super::theme::Theme;
use super::words::{label_text, target_text};
use crate::arm::{ArmFault, RoutineStep};
use crate::driver::{ArmTime, Driver, Phase, Request, TickReport};
use crate::feedback::LabelValue;
use crate::human::HumanModel;
use crate::plural::count;
use crate::record::EndReason;
use crate::record::writer::RecorderStatus;
use crate::session::{Input, InputError};
use crate::teacher::{LabelSource, Teacher};
use std::time::Duration;

pub use crate::live::Mode;

/// More lines than the help has (its key rows and notes), to bound its scroll.
const HELP_LINES_MAX: u16 = super::keys::KEYS.len() as u16 + 12;

/// The console.
#[derive(Debug)]
pub struct App {
    pub mode: Mode,
    driver: Driver,
    pace: Pace,
    pub paused: bool,
    pub help: bool,
    /// How many lines the help is scrolled down (the view stops at its last line).
    pub help_scroll: u16,
    pub overlay: bool,
    pub theme: Theme,
    quit: bool,
    /// `q` was pressed on a session with labels: the next key decides.
    pub confirm_quit: bool,
    /// The terminal is below the minimum size: nothing new starts until it grows.
    pub too_small: bool,
    /// Pause after each episode with its summary (`--pause-between-episodes`).
    pub pause_between_episodes: bool,
    /// The participant view: grid, arm, attention and good/bad buttons, no internals.
    pub participant: bool,
    /// In a study (`study run`): the name the participant knows this robot by ("Robot A");
    /// only the label keys are theirs.
    pub study_robot: Option<String>,
    /// The terminal's size as last reported (for mouse clicks on the participant's buttons).
    size: (u16, u16),
    /// The labels the session had when this console opened (a resumed session's parent's).
    labels_before: u64,
    /// The recording's final state, once [`App::finish`] closed it.
    closed: Option<RecorderStatus>,
    single_step: bool,
    /// Whether to run again once a fault or stop is recovered (the state before it).
    run_after_recover: Option<bool>,
    notice: Notice,
    /// The share of a typical person's presses the credit rule in force would credit to
    /// another step than the one judged, at the speed in force (teaching only).
    presses_missed: f64,
}

impl App {
    /// A console for `mode` around a built driver, without touching the terminal. The
    /// participant view is for teaching only.
    pub fn new(mode: Mode, driver: Driver, opts: &ConsoleOptions) -> App {
        let labels_before = driver.session().labels_given();
        App {
            mode,
            driver,
            pace: Pace::new(opts.speed),
            paused: opts.paused,
            help: false,
            help_scroll: 0,
            overlay: false,
            theme: opts.theme.clone(),
            quit: false,
            confirm_quit: false,
            too_small: false,
            pause_between_episodes: opts.pause_between_episodes,
            participant: opts.participant && mode == Mode::Teach,
            study_robot: None,
            size: (0, 0),
            labels_before,
            closed: None,
            single_step: false,
            run_after_recover: None,
            notice: Notice::default(),
            presses_missed: 0.0,
        }
        .with_credit_check()
    }

    /// Work out [`App::presses_missed`] for the speed in force: the simulated human's default
    /// delays read by the session's credit rule (`HumanModel::credited_share`).
    fn with_credit_check(mut self) -> App {
        self.check_credit();
        self
    }
    fn check_credit(&mut self) {
        self.presses_missed = if self.teaching() {
            1.0 - HumanModel::default().credited_share(self.driver.credit(), self.speed())
        } else {
            0.0
        };
    }

    /// The participant view of a study, for the robot the participant knows as `name`: only
    /// the label keys are theirs (attention is measured, the pace is the condition's).
    pub fn in_study(mut self, name: String) -> App {
        self.participant = self.mode == Mode::Teach;
        self.study_robot = Some(name);
        self
    }

    /// Running at this speed, the credit rule in force would put most of a typical person's
    /// presses on another step than the one they judged: the share it would, if so. Paused,
    /// steps come one at a time whatever the speed, so nothing is said; nor in a study, where
    /// the speed is the condition's and not the participant's to change.
    pub fn presses_mostly_missed(&self) -> Option<f64> {
        (!self.paused && self.study_robot.is_none() && self.presses_missed > 0.5)
            .then_some(self.presses_missed)
    }

    /// Hold the session, or let it go on, for someone other than the keys (a study's
    /// experimenter): no step starts while held, and the screen says paused.
    pub fn hold(&mut self, on: bool) {
        self.paused = on;
        self.pace.reset();
    }

    /// Record attention as the program measured it (a study's distractor took the
    /// participant's eyes, or gave them back), applied between steps like a key's.
    pub fn measure_attention(&mut self, on: bool) {
        self.driver.queue(Request::Input(Input::Attention { on }));
    }

    pub fn driver(&self) -> &Driver {
        &self.driver
    }
    /// The recording, live or (after [`App::finish`]) closed.
    pub fn recording(&self) -> Option<RecorderStatus> {
        self.closed
            .clone()
            .or_else(|| self.driver.recorder_status())
    }
    /// Teaching: the oracle labels attended steps instead of the keys (once the queued
    /// requests apply).
    pub fn oracle_assist(&self) -> bool {
        self.mode == Mode::Teach && self.driver.teacher_after_queue() == Teacher::Oracle
    }
    pub fn speed(&self) -> f64 {
        self.pace.rate()
    }
    pub fn should_quit(&self) -> bool {
        self.quit
    }
    pub fn notice(&self) -> Option<&str> {
        self.notice.get()
    }
    /// The console keys are pressed in.
    pub fn console(&self) -> Console {
        if self.study_robot.is_some() {
            Console::Study
        } else if self.participant {
            Console::Participant
        } else {
            self.mode.into()
        }
    }
    /// Labels given since this console opened: what quitting now would leave behind here.
    pub fn labels_this_sitting(&self) -> u64 {
        self.driver
            .session()
            .labels_given()
            .saturating_sub(self.labels_before)
    }
    pub fn teaching(&self) -> bool {
        self.mode == Mode::Teach
    }
    /// The arm was stopped on purpose (`x`), not faulted.
    pub fn stopped(&self) -> bool {
        matches!(
            self.driver.phase(),
            Phase::Faulted {
                fault: ArmFault::Stopped
            }
        )
    }
    /// Whether the next tick wants to take more steps than one call allows (top speed).
    pub fn wants_more(&self) -> bool {
        self.speed().is_infinite()
            && !self.paused
            && !self.too_small
            && matches!(self.driver.phase(), Phase::Ready)
    }

    fn say(&mut self, msg: impl Into<String>) {
        self.notice.say(msg);
    }

    /// The terminal's size: below the minimum the session pauses (nobody can see the arm).
    pub fn resize(&mut self, width: u16, height: u16) {
        self.too_small = width < MIN_WIDTH || height < MIN_HEIGHT;
        self.size = (width, height);
    }

    /// A mouse click at column `x`, row `y`: the participant view's good/bad buttons.
    pub fn click(&mut self, x: u16, y: u16) {
        if !self.participant || self.confirm_quit {
            return;
        }
        match button_at(self.size.0, self.size.1, x, y) {
            Some(Button::Good) => self.apply(Intent::LabelGood),
            Some(Button::Bad) => self.apply(Intent::LabelBad),
            None => {}
        }
    }

    /// A key press. While the quit question is open the key answers it.
    pub fn press(&mut self, press: Press) {
        if self.confirm_quit {
            self.confirm_quit = false;
            match press {
                Press::Intent(Intent::Quit | Intent::QuitNow) | Press::Char('y' | 'Y') => {
                    self.quit = true;
                }
                _ => self.say("not quitting: the session goes on"),
            }
            return;
        }
        if self.help {
            self.help_key(press);
            return;
        }
        if let Press::Intent(intent) = press {
            self.apply(intent);
        }
    }

    /// While the help is open only scrolling, closing it and `^C` do anything: a key meant
    /// for the session must not act unseen beneath it.
    fn help_key(&mut self, press: Press) {
        const PAGE: u16 = 10;
        match press {
            Press::Down | Press::Char('j') => self.help_scroll = self.help_scroll.saturating_add(1),
            Press::Up | Press::Char('k') => self.help_scroll = self.help_scroll.saturating_sub(1),
            Press::PageDown => self.help_scroll = self.help_scroll.saturating_add(PAGE),
            Press::PageUp => self.help_scroll = self.help_scroll.saturating_sub(PAGE),
            Press::Intent(Intent::ToggleHelp | Intent::Close) => {
                self.help = false;
                self.help_scroll = 0;
            }
            Press::Intent(Intent::QuitNow) => self.quit = true,
            _ => {}
        }
        // Past the help's last line is nowhere: never more than its every line.
        self.help_scroll = self.help_scroll.min(HELP_LINES_MAX);
    }

    /// Carry out an intent. Session inputs are queued and applied between steps.
    pub fn apply(&mut self, intent: Intent) {
        match intent {
            Intent::ToggleAttention => self.driver.queue(Request::ToggleAttention),
            Intent::LabelGood => self.label(LabelValue::Good),
            Intent::LabelBad => self.label(LabelValue::Bad),
            Intent::Undo => self.undo(),
            Intent::TogglePause | Intent::StepOnce if self.blocked().is_some() => {
                let why = self.blocked().unwrap_or_default();
                self.say(why);
            }
            Intent::TogglePause => {
                self.paused = !self.paused;
                self.pace.reset();
            }
            Intent::StepOnce => {
                self.paused = true;
                self.single_step = true;
            }
            Intent::Slower => {
                if let Err(why) = self.pace.slower() {
                    self.say(why);
                }
                self.check_credit();
            }
            Intent::Faster => {
                if let Err(why) = self.pace.faster() {
                    self.say(why);
                }
                self.check_credit();
            }
            Intent::ToggleOracleAssist => {
                if self.mode == Mode::Teach {
                    self.driver.queue(Request::ToggleOracle);
                }
            }
            // Only a move can be stopped; running without one, `x` pauses and says so.
            Intent::StopArm if matches!(self.driver.phase(), Phase::Moving { .. }) => {
                self.run_after_recover.get_or_insert(!self.paused);
                self.paused = true;
                self.driver.stop_arm();
                self.say("stopped: r resumes the episode where it stopped");
            }
            Intent::StopArm if !self.paused && self.blocked().is_none() => {
                self.paused = true;
                self.say("paused: the arm was not moving, nothing to stop; space runs");
            }
            Intent::StopArm => self.say("nothing to stop: the arm is not moving"),
            Intent::Recover => self.recover(),
            Intent::ToggleOverlay => self.overlay = !self.overlay,
            // Moving through a recording: a live session only goes forward.
            Intent::StepBack
            | Intent::PreviousEpisode
            | Intent::NextEpisode
            | Intent::GoToEpisode
            | Intent::FirstStep
            | Intent::LastStep => {}
            Intent::ToggleHelp => self.help = !self.help,
            // Esc closes things; with nothing open it says what quits rather than quit.
            Intent::Close if self.help => self.help = false,
            Intent::Close => self.say("nothing to close: q quits"),
            Intent::Quit => {
                if self.labels_this_sitting() > 0 && !self.driver.session().is_finished() {
                    self.confirm_quit = true;
                } else {
                    self.quit = true;
                }
            }
            Intent::QuitNow => self.quit = true,
        }
    }

    /// Why running or stepping cannot happen now, if it cannot.
    fn blocked(&self) -> Option<String> {
        match self.driver.phase() {
            Phase::Faulted { .. } if self.stopped() => {
                Some("the arm is stopped: r resumes the episode".into())
            }
            Phase::Faulted { .. } => {
                Some("the arm is in fault: r recovers (the episode restarts)".into())
            }
            Phase::Finished => Some("every episode has run: q quits".into()),
            _ if self.too_small => Some("paused until the terminal is large enough".into()),
            _ => None,
        }
    }

    fn label(&mut self, value: LabelValue) {
        if self.mode != Mode::Teach {
            return;
        }
        if self.driver.label_target().is_none() {
            self.say("no step yet: nothing to label");
            return;
        }
        self.driver.queue(Request::Input(Input::Label {
            value,
            source: LabelSource::Key,
        }));
    }

    fn undo(&mut self) {
        if self.mode != Mode::Teach {
            return;
        }
        if let Some(v) = self.driver.undo_label() {
            self.say(format!("withdrew the pending {}", label_text(v)));
        }
    }

    fn recover(&mut self) {
        if !matches!(
            self.driver.phase(),
            Phase::Faulted { .. } | Phase::Waiting { .. }
        ) {
            self.say("nothing to recover: the arm is fine");
            return;
        }
        let stopped = self.stopped();
        match self.driver.recover() {
            Ok(()) => {
                self.paused = !self.run_after_recover.take().unwrap_or(false);
                let what = if stopped {
                    format!(
                        "resuming: the arm grips the cup at {} and the episode goes on",
                        self.driver.session().cell()
                    )
                } else {
                    format!(
                        "recovering: the episode restarts at the start as attempt {}",
                        self.driver.session().attempt() + 1
                    )
                };
                let then = if self.paused {
                    "paused, space runs"
                } else {
                    "running"
                };
                self.say(format!("{what}; {then}"));
            }
            Err(e) => self.say(format!("cannot recover: {e}")),
        }
    }

    /// Let `elapsed` wall time pass: the arm moves (faster at higher speeds) and as many steps
    /// start as the speed allows. Returns the steps committed.
    pub fn tick(&mut self, elapsed: Duration) -> u32 {
        self.notice.tick();
        let rate = self.speed();
        let allowance = if self.too_small {
            0
        } else if self.paused {
            u32::from(self.single_step)
        } else {
            self.pace.steps(elapsed)
        };
        // The simulated arm's clock runs faster with the step rate, so moves keep up.
        self.driver.set_arm_time(if rate.is_infinite() {
            ArmTime::Instant
        } else {
            ArmTime::Scaled(rate.max(1.0))
        });
        self.driver
            .set_stop_at_episode_end(self.pause_between_episodes);
        self.driver.set_speed(rate);
        let was_faulted = matches!(self.driver.phase(), Phase::Faulted { .. });
        let episodes_before = self.driver.session().summaries().len();
        let report = self.driver.tick(elapsed, allowance);
        let pushing = matches!(
            self.driver.phase(),
            Phase::Moving {
                step: RoutineStep::Push { .. },
                ..
            }
        );
        if report.steps > 0 || pushing {
            self.single_step = false;
        }
        self.episode_cue(episodes_before);
        self.absorb(&report);
        if let Phase::Faulted { fault } = self.driver.phase()
            && !was_faulted
        {
            self.run_after_recover.get_or_insert(!self.paused);
            self.paused = true;
            if *fault == ArmFault::Stopped {
                self.say("stopped: r resumes the episode where it stopped");
            } else {
                self.say(format!(
                    "arm fault: {fault}; r recovers (the episode restarts)"
                ));
            }
        }
        report.steps
    }

    /// When an episode ends: say how (goal or time-out) and, if asked, pause on it.
    fn episode_cue(&mut self, episodes_before: usize) {
        let s = self.driver.session();
        let Some(e) = s.summaries()[episodes_before..].last().copied() else {
            return;
        };
        let mut msg = if e.reached {
            format!(
                "ep {}: goal reached in {} steps, score {}",
                e.episode + 1,
                e.steps,
                e.score
            )
        } else {
            format!("ep {}: timed out after {} steps", e.episode + 1, e.steps)
        };
        msg.push_str(&format!(", {}", count(e.labels, "label")));
        if self.pause_between_episodes && !s.is_finished() {
            self.paused = true;
            msg.push_str("; paused, space starts the next");
        }
        self.say(msg);
    }

    /// Turn a tick's report into notices: each label is confirmed with where it landed.
    fn absorb(&mut self, report: &TickReport) {
        let mut confirmed: Vec<String> = Vec::new();
        for a in &report.applied {
            match (a.applied.input, a.label) {
                (Input::Label { value, .. }, Some((_, t))) => {
                    let mut msg = format!("{} → {}", label_text(value), target_text(&t));
                    if a.applied.attention_turned_on {
                        msg.push_str(" (the label turned ATTENTION ON)");
                    }
                    confirmed.push(msg);
                }
                (Input::LabelUndone, Some((value, t))) => {
                    confirmed.push(format!(
                        "took back {} from {}",
                        label_text(value),
                        target_text(&t)
                    ));
                }
                (Input::Teacher { teacher }, _) => {
                    confirmed.push(if teacher == Teacher::Oracle {
                        "the oracle labels attended steps (o hands back to the keys)".into()
                    } else {
                        "labels come from the keys".into()
                    });
                }
                _ => {}
            }
        }
        if !confirmed.is_empty() {
            self.say(merge_repeats(&confirmed));
        }
        for (_, e) in &report.refused {
            match e {
                InputError::NothingToLabel => self.say("no step yet: nothing to label"),
                e => self.say(e.to_string()),
            }
        }
    }

    /// End the session (quit, interrupt, or the last episode): the arm stops and the session
    /// file gets its end line. Safe to call more than once.
    pub fn finish(&mut self, interrupted: bool) -> Option<RecorderStatus> {
        let reason = if interrupted {
            EndReason::Interrupted
        } else if self.driver.session().is_finished() {
            EndReason::Finished
        } else {
            EndReason::Quit
        };
        let status = self.driver.finish(reason);
        if status.is_some() {
            self.closed.clone_from(&status);
        }
        status
    }
}

/// Confirmations joined with " · ", with presses landing on one step said once:
/// `+1 +1 → ep 1 step 27 (1,3) ↓`, not `+1 → ep 1 step 27 (1,3) ↓ · +1 → ep 1 step 27 …`.
fn merge_repeats(confirmed: &[String]) -> String {
    let mut merged: Vec<String> = Vec::new();
    for c in confirmed {
        let place = c.split_once(" → ").map(|(_, p)| p);
        let same = merged
            .last()
            .and_then(|m| m.split_once(" → "))
            .is_some_and(|(_, p)| Some(p) == place);
        match (same, c.split_once(" → ")) {
            (true, Some((label, _))) => {
                let last = merged.last_mut().expect("checked");
                let (labels, place) = last.split_once(" → ").expect("checked");
                *last = format!("{labels} {label} → {place}");
            }
            _ => merged.push(c.clone()),
        }
    }
    merged.join(" · ")
}
