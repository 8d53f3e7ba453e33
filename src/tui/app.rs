//! The console's state and how intents and time change it. Pure data plus the step engine: no
//! terminal, no clock (elapsed time is passed in), so key sequences are tested directly.

use super::engine::{Engine, Phase, TickReport};
use super::keys::{self, Intent};
use super::theme::Theme;
use crate::feedback::LabelValue;
use crate::rng::{Stream, StreamRng};
use crate::session::{Input, InputError};
use crate::teacher::{LabelSource, StepView, Teacher};
use crossterm::event::KeyEvent;
use std::time::Duration;

/// What the console is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Live teaching: labels come from the keys, the operator owns attention.
    Teach,
    /// The profile's (or the chosen) teacher labels on its attention schedule; the viewer can
    /// still pause, step, change speed and override attention for the episode.
    Autoplay,
}

impl Mode {
    pub const fn name(self) -> &'static str {
        match self {
            Mode::Teach => "TEACH",
            Mode::Autoplay => "AUTOPLAY",
        }
    }
}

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
    engine: Engine,
    pub speed_index: usize,
    pub paused: bool,
    pub help: bool,
    pub overlay: bool,
    /// Teaching: the oracle labels each attended step.
    pub oracle_assist: bool,
    pub theme: Theme,
    /// The session file being written, for the status bar.
    pub recording: Option<String>,
    quit: bool,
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
    pub recording: Option<String>,
}

impl App {
    pub fn new(mode: Mode, engine: Engine, opts: AppOptions) -> App {
        App {
            mode,
            engine,
            speed_index: speed_index(opts.speed),
            paused: opts.paused,
            help: false,
            overlay: false,
            oracle_assist: false,
            theme: opts.theme,
            recording: opts.recording,
            quit: false,
            step_credit: 0.0,
            single_step: false,
            notice: None,
        }
    }

    pub fn engine(&self) -> &Engine {
        &self.engine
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
        self.speed().is_infinite() && !self.paused && matches!(self.engine.phase(), Phase::Idle)
    }

    fn say(&mut self, msg: impl Into<String>) {
        self.notice = Some((msg.into(), NOTICE_TICKS));
    }

    /// A key press.
    pub fn handle_key(&mut self, key: KeyEvent) {
        if let Some(intent) = keys::intent_for(key, self.teaching()) {
            self.apply(intent);
        }
    }

    /// Carry out an intent. Session inputs are queued and applied between steps.
    pub fn apply(&mut self, intent: Intent) {
        match intent {
            Intent::ToggleAttention => {
                let on = !self.engine.session().attending();
                self.engine.queue(Input::Attention { on });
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
                self.oracle_assist = !self.oracle_assist;
                self.say(if self.oracle_assist {
                    "the oracle labels attended steps"
                } else {
                    "labels come from the keys"
                });
            }
            Intent::StopArm => {
                self.engine.stop_arm();
                self.paused = true;
                self.say("arm stopped; r recovers");
            }
            Intent::Recover => match self.engine.recover() {
                Ok(()) => self.say("recovered"),
                Err(e) => self.say(e),
            },
            Intent::ToggleOverlay => self.overlay = !self.overlay,
            Intent::ToggleHelp => self.help = !self.help,
            Intent::Quit => self.quit = true,
        }
    }

    fn label(&mut self, value: LabelValue) {
        if self.mode == Mode::Teach {
            self.engine.queue(Input::Label {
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
        let mut budget = if self.paused {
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
        // The arm's clock runs faster with the step rate, so moves keep up.
        let mut arm_elapsed = elapsed.mul_f64(if rate.is_infinite() {
            1e4
        } else {
            rate.max(1.0)
        });
        let mut committed = 0;
        loop {
            let run = budget > 0;
            // One step per engine call, so an oracle label lands on the step it judges.
            let report = self
                .engine
                .tick(std::mem::take(&mut arm_elapsed), run, u32::from(run));
            committed += report.outcomes.len() as u32;
            if report.started > 0 {
                self.single_step = false;
            }
            budget = budget.saturating_sub(report.started);
            self.absorb(&report);
            if budget == 0 || report.started == 0 || !matches!(self.engine.phase(), Phase::Idle) {
                break;
            }
        }
        committed
    }

    /// Turn a tick's report into notices and oracle labels.
    fn absorb(&mut self, report: &TickReport) {
        for applied in &report.applied {
            match applied {
                Ok(a) => {
                    if let (Input::Label { value, .. }, Some(t)) = (a.input, a.target) {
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
                        if !self.oracle_assist {
                            self.say(msg);
                        }
                    }
                }
                Err(InputError::NothingToLabel) => self.say("no step yet: nothing to label"),
                Err(e) => self.say(e.to_string()),
            }
        }
        if let Some(f) = &report.fault {
            self.paused = true;
            self.say(format!("arm fault: {f}; r recovers"));
        }
        if self.oracle_assist && self.mode == Mode::Teach {
            let session = self.engine.session();
            let grid = session.grid();
            let verdicts: Vec<LabelValue> = report
                .outcomes
                .iter()
                .filter(|o| o.decision.attending)
                .flat_map(|o| {
                    let view = StepView {
                        cell: o.decision.cell,
                        action: o.decision.chosen,
                        next: o.next,
                        q_before: o.q_before,
                        q_after: o.q_after,
                    };
                    // The oracle draws nothing; the stream only satisfies the signature.
                    let mut rng = StreamRng::new(0, 0, Stream::Teacher);
                    Teacher::Oracle
                        .judge(grid, &view, session.learner().memory(), &mut rng)
                        .iter()
                        .collect::<Vec<_>>()
                })
                .collect();
            for value in verdicts {
                self.engine.queue(Input::Label {
                    value,
                    source: LabelSource::Key,
                });
            }
        }
    }
}
