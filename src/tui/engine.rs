//! The step choreography the console drives until `crate::driver::Driver` lands: decide, push
//! the arm, poll, commit, with queued inputs applied between steps. Its API mirrors the
//! Driver's so the console switches by replacing this file.

use crate::arm::{Arm, ArmFault, ArmState, Progress, RoutineStep};
use crate::session::{Applied, Input, InputError, Session, StepOutcome};
use crate::task::Cell;
use std::collections::VecDeque;
use std::time::Duration;

/// What the step loop is doing.
#[derive(Debug, Clone, PartialEq)]
pub enum Phase {
    /// Between steps.
    Idle,
    /// The arm is executing the decided step.
    Moving { fraction: f64 },
    /// The arm failed or was stopped; waiting for [`Engine::recover`].
    Faulted { reason: String },
    /// Every episode has run.
    Finished,
}

/// What one tick did.
#[derive(Debug, Clone, Default)]
pub struct TickReport {
    /// Inputs applied this tick, in order, with what they did.
    pub applied: Vec<Result<Applied, InputError>>,
    /// Steps started this tick (committed at once without an arm).
    pub started: u32,
    /// Steps committed this tick.
    pub outcomes: Vec<StepOutcome>,
    /// A fault that stopped the arm this tick.
    pub fault: Option<ArmFault>,
}

/// The session, an optional arm, and the queue of operator inputs.
#[derive(Debug)]
pub struct Engine {
    session: Session,
    arm: Option<ArmSlot>,
    queue: VecDeque<Input>,
    trail: Vec<Cell>,
    last: Option<StepOutcome>,
    phase: Phase,
}

/// `Box<dyn Arm>` with a Debug impl.
struct ArmSlot(Box<dyn Arm>);

impl std::fmt::Debug for ArmSlot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Arm({})", self.0.kind())
    }
}

impl Engine {
    pub fn new(session: Session, arm: Option<Box<dyn Arm>>) -> Engine {
        let trail = vec![session.cell()];
        let phase = if session.is_finished() {
            Phase::Finished
        } else {
            Phase::Idle
        };
        Engine {
            session,
            arm: arm.map(ArmSlot),
            queue: VecDeque::new(),
            trail,
            last: None,
            phase,
        }
    }

    pub fn session(&self) -> &Session {
        &self.session
    }
    pub fn phase(&self) -> &Phase {
        &self.phase
    }
    pub fn last_outcome(&self) -> Option<&StepOutcome> {
        self.last.as_ref()
    }
    /// Cells the cup has been in this episode, the current one last.
    pub fn trail(&self) -> &[Cell] {
        &self.trail
    }
    pub fn arm_state(&self) -> Option<ArmState> {
        self.arm.as_ref().map(|a| a.0.state())
    }
    pub fn arm_kind(&self) -> Option<&'static str> {
        self.arm.as_ref().map(|a| a.0.kind())
    }

    /// Apply `input` at the next point between steps.
    pub fn queue(&mut self, input: Input) {
        self.queue.push_back(input);
    }

    /// Advance the arm by `elapsed`, apply queued inputs between steps, and (when `run`) start
    /// at most `max_steps` steps. Without an arm a step completes as soon as it starts.
    pub fn tick(&mut self, elapsed: Duration, run: bool, max_steps: u32) -> TickReport {
        let mut report = TickReport::default();
        let mut started = 0;
        let mut elapsed = Some(elapsed);
        loop {
            if matches!(self.phase, Phase::Moving { .. }) {
                let Some(arm) = self.arm.as_mut() else {
                    break;
                };
                match arm.0.poll(elapsed.take().unwrap_or_default()) {
                    Progress::Moving { fraction } => {
                        self.phase = Phase::Moving { fraction };
                        break;
                    }
                    Progress::Done | Progress::Idle => self.commit(&mut report),
                    Progress::Failed(fault) => {
                        self.phase = Phase::Faulted {
                            reason: fault.to_string(),
                        };
                        report.fault = Some(fault);
                        break;
                    }
                }
            }
            if !matches!(self.phase, Phase::Idle) {
                break;
            }
            while let Some(input) = self.queue.pop_front() {
                report.applied.push(self.session.apply(input));
            }
            if !run || started >= max_steps {
                break;
            }
            let Some(d) = self.session.decide() else {
                self.phase = Phase::Finished;
                break;
            };
            let step = RoutineStep::Push {
                from: d.cell,
                action: d.chosen,
            };
            started += 1;
            report.started = started;
            match self.arm.as_mut() {
                None => self.commit(&mut report),
                Some(arm) => match arm.0.begin(step) {
                    Ok(()) => self.phase = Phase::Moving { fraction: 0.0 },
                    Err(e) => {
                        self.phase = Phase::Faulted {
                            reason: e.to_string(),
                        };
                        break;
                    }
                },
            }
        }
        if self.session.is_finished() && matches!(self.phase, Phase::Idle) {
            self.phase = Phase::Finished;
        }
        report
    }

    fn commit(&mut self, report: &mut TickReport) {
        self.phase = Phase::Idle;
        if let Some(out) = self.session.commit() {
            if out.episode_end.is_some() {
                self.trail.clear();
                self.trail.push(self.session.cell());
            } else {
                self.trail.push(out.next);
            }
            self.last = Some(out);
            report.outcomes.push(out);
        }
    }

    /// Stop the arm now.
    pub fn stop_arm(&mut self) {
        if let Some(arm) = self.arm.as_mut() {
            arm.0.stop();
        }
    }

    /// After a fault: clear it and try the failed step again (the session keeps its pending
    /// decision until a commit, so the same push is retried).
    pub fn recover(&mut self) -> Result<(), String> {
        if !matches!(self.phase, Phase::Faulted { .. }) {
            return Err("nothing to recover from".into());
        }
        if let Some(arm) = self.arm.as_mut() {
            arm.0.clear_faults().map_err(|e| e.to_string())?;
        }
        self.phase = Phase::Idle;
        Ok(())
    }
}
