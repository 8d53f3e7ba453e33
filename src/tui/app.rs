//! The console's state and how intents and time change it: view settings plus the
//! [`Driver`] that runs the step loop. No terminal, no clock (elapsed time is passed in), so
//! key sequences are tested directly.

use super::keys::{self, Intent};
use super::theme::Theme;
use crate::arm::RoutineStep;
use crate::driver::{ArmTime, Driver, Phase, TickReport};
use crate::feedback::LabelValue;
use crate::record::EndReason;
use crate::record::writer::RecorderStatus;
use crate::session::{Input, InputError};
use crate::teacher::{LabelSource, Teacher};
use crossterm::event::KeyEvent;
use std::time::Duration;

pub use crate::live::Mode;

/// Step rates the slower/faster keys move between, in steps per second; the last is "as fast
/// as the learner goes".
pub const SPEEDS: [f64; 16] = [
    0.25,
    0.5,
    1.0,
    2.0,
    4.0,
    8.0,
    16.0,
    32.0,
    64.0,
    128.0,
    256.0,
    512.0,
    1024.0,
    4096.0,
    16384.0,
    f64::INFINITY,
];

/// Steps a single call to [`App::tick`] takes at top speed; the event loop calls again while
/// its frame budget lasts.
pub const MAX_CHUNK: u32 = 256;

/// How long a notice stays, in ticks (~3 s at 30 fps).
const NOTICE_TICKS: u32 = 90;

/// The index in [`SPEEDS`] closest to a requested rate.
pub fn speed_index(rate: f64) -> usize {
    if rate.is_infinite() {
        return SPEEDS.len() - 1;
    }
    SPEEDS
        .iter()
        .enumerate()
        .min_by(|a, b| {
            let da = (a.1.log2() - rate.log2()).abs();
            let db = (b.1.log2() - rate.log2()).abs();
            da.total_cmp(&db)
        })
        .map_or(2, |(i, _)| i)
}

/// A speed as the status bar writes it.
pub fn speed_label(rate: f64) -> String {
    if rate.is_infinite() {
        "max".into()
    } else if rate < 1.0 {
        format!("{rate}/s")
    } else {
        format!("{rate:.0}/s")
    }
}

/// The console.
#[derive(Debug)]
pub struct App {
    pub mode: Mode,
    driver: Driver,
    pub speed_index: usize,
    pub paused: bool,
    pub help: bool,
    pub overlay: bool,
    pub theme: Theme,
    quit: bool,
    /// The recording's final state, once [`App::finish`] closed it.
    closed: Option<RecorderStatus>,
    step_credit: f64,
    single_step: bool,
    notice: Option<(String, u32)>,
}

/// How a console starts.
#[derive(Debug, Clone)]
pub struct AppOptions {
    /// Steps per second (`f64::INFINITY` for top speed).
    pub speed: f64,
    pub paused: bool,
    pub theme: Theme,
}

impl App {
    pub fn new(mode: Mode, driver: Driver, opts: AppOptions) -> App {
        App {
            mode,
            driver,
            speed_index: speed_index(opts.speed),
            paused: opts.paused,
            help: false,
            overlay: false,
            theme: opts.theme,
            quit: false,
            closed: None,
            step_credit: 0.0,
            single_step: false,
            notice: None,
        }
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
    /// Teaching: the oracle labels attended steps instead of the keys.
    pub fn oracle_assist(&self) -> bool {
        self.mode == Mode::Teach && self.driver.session().teacher() == Teacher::Oracle
    }
    pub fn speed(&self) -> f64 {
        SPEEDS[self.speed_index]
    }
    pub fn should_quit(&self) -> bool {
        self.quit
    }
    pub fn notice(&self) -> Option<&str> {
        self.notice.as_ref().map(|(s, _)| s.as_str())
    }
    pub fn teaching(&self) -> bool {
        self.mode == Mode::Teach
    }
    /// Whether the next tick wants to take more steps than one call allows (top speed).
    pub fn wants_more(&self) -> bool {
        self.speed().is_infinite() && !self.paused && matches!(self.driver.phase(), Phase::Ready)
    }

    fn say(&mut self, msg: impl Into<String>) {
        self.notice = Some((msg.into(), NOTICE_TICKS));
    }

    /// A key press.
    pub fn handle_key(&mut self, key: KeyEvent) {
        if let Some(intent) = keys::intent_for(key, self.mode.into()) {
            self.apply(intent);
        }
    }

    /// Carry out an intent. Session inputs are queued and applied between steps.
    pub fn apply(&mut self, intent: Intent) {
        match intent {
            Intent::ToggleAttention => {
                let on = !self.driver.session().attending();
                self.driver.queue(Input::Attention { on });
            }
            Intent::LabelGood => self.label(LabelValue::Good),
            Intent::LabelBad => self.label(LabelValue::Bad),
            Intent::TogglePause => {
                self.paused = !self.paused;
                self.step_credit = 0.0;
            }
            Intent::StepOnce => {
                self.paused = true;
                self.single_step = true;
            }
            Intent::Slower => self.speed_index = self.speed_index.saturating_sub(1),
            Intent::Faster => self.speed_index = (self.speed_index + 1).min(SPEEDS.len() - 1),
            Intent::ToggleOracleAssist => {
                if self.mode == Mode::Teach {
                    let teacher = if self.oracle_assist() {
                        Teacher::Human
                    } else {
                        Teacher::Oracle
                    };
                    self.driver.queue(Input::Teacher { teacher });
                }
            }
            Intent::StopArm => {
                self.driver.stop_arm();
                self.paused = true;
                self.say("arm stopped; r recovers");
            }
            Intent::Recover => match self.driver.recover() {
                Ok(()) => self.say("recovering: the episode restarts from the start cell"),
                Err(e) => self.say(format!("cannot recover: {e}")),
            },
            Intent::ToggleOverlay => self.overlay = !self.overlay,
            // Moving through a recording: a live session only goes forward.
            Intent::StepBack
            | Intent::PreviousEpisode
            | Intent::NextEpisode
            | Intent::GoToEpisode
            | Intent::FirstStep
            | Intent::LastStep => {}
            Intent::ToggleHelp => self.help = !self.help,
            Intent::Quit => self.quit = true,
        }
    }

    fn label(&mut self, value: LabelValue) {
        if self.mode == Mode::Teach {
            self.driver.queue(Input::Label {
                value,
                source: LabelSource::Key,
            });
        }
    }

    /// Let `elapsed` wall time pass: the arm moves (faster at higher speeds) and as many steps
    /// start as the speed allows. Returns the steps committed.
    pub fn tick(&mut self, elapsed: Duration) -> u32 {
        if let Some((_, left)) = self.notice.as_mut() {
            *left = left.saturating_sub(1);
            if *left == 0 {
                self.notice = None;
            }
        }
        let rate = self.speed();
        let allowance = if self.paused {
            u32::from(self.single_step)
        } else if rate.is_infinite() {
            MAX_CHUNK
        } else {
            // Credit never exceeds one frame's worth, so a long pause is not a burst.
            self.step_credit =
                (self.step_credit + elapsed.as_secs_f64() * rate).min((rate / 30.0).max(1.0));
            let n = self.step_credit.floor();
            self.step_credit -= n;
            n as u32
        };
        // The simulated arm's clock runs faster with the step rate, so moves keep up.
        self.driver.set_arm_time(if rate.is_infinite() {
            ArmTime::Instant
        } else {
            ArmTime::Scaled(rate.max(1.0))
        });
        let was_faulted = matches!(self.driver.phase(), Phase::Faulted { .. });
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
        self.absorb(&report);
        if let Phase::Faulted { fault } = self.driver.phase()
            && !was_faulted
        {
            let msg = format!("arm fault: {fault}; r recovers");
            self.paused = true;
            self.say(msg);
        }
        report.steps
    }

    /// Turn a tick's report into notices.
    fn absorb(&mut self, report: &TickReport) {
        for a in &report.applied {
            match (a.input, a.target) {
                (Input::Label { value, .. }, Some(t)) => {
                    let verdict = if value == LabelValue::Good {
                        "good"
                    } else {
                        "bad"
                    };
                    let mut msg =
                        format!("step {} {} {}: {verdict}", t.index + 1, t.cell, t.action);
                    if a.attention_turned_on {
                        msg.push_str(" (the label turned ATTENTION ON)");
                    }
                    self.say(msg);
                }
                (Input::Teacher { teacher }, _) => self.say(if teacher == Teacher::Oracle {
                    "the oracle labels attended steps (o hands back to the keys)"
                } else {
                    "labels come from the keys"
                }),
                _ => {}
            }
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
