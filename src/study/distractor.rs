//! The distractor task as both a simulated and a real participant meet it: on the protocol's
//! schedule a number appears, to be added to the one before (0 before the first). What comes
//! due when is decided here once; who answers (the simulated person's draws, or the keys) is
//! the caller's.

use super::DistractorSchedule;
use crate::rng::StreamRng;

/// One distractor task as it happened (a row of `distractor.csv`).
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Task {
    pub shown_ms: u64,
    pub answered_ms: u64,
    pub number: u32,
    pub expected: u32,
    /// `None`: the condition ended before it was answered.
    pub answer: Option<u32>,
}

/// A task on screen, not answered yet.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shown {
    pub shown_ms: u64,
    pub number: u32,
    pub expected: u32,
}

impl Shown {
    /// The task as answered (or cut short) at `at` ms.
    pub fn answered(self, at: u64, answer: Option<u32>) -> Task {
        Task {
            shown_ms: self.shown_ms,
            answered_ms: at,
            number: self.number,
            expected: self.expected,
            answer,
        }
    }
}

/// The schedule of one participant's tasks and the running sum they add to.
#[derive(Debug, Clone)]
pub struct DistractorTasks {
    schedule: Option<DistractorSchedule>,
    rng: StreamRng,
    /// The next scheduled appearance in this condition, counted from 0.
    next: u64,
    previous: u32,
}

impl DistractorTasks {
    /// Tasks on `schedule` (none without one), their numbers drawn from `rng`.
    pub fn new(schedule: Option<DistractorSchedule>, rng: StreamRng) -> DistractorTasks {
        DistractorTasks {
            schedule,
            rng,
            next: 0,
            previous: 0,
        }
    }

    /// A new condition: its tasks start on the schedule afresh; the sum runs on.
    pub fn start_condition(&mut self) {
        self.next = 0;
    }

    /// With no task on screen at `t` ms: the task that comes due by then, if one does. A task
    /// that came due while the one before was on screen appears now.
    pub fn due(&mut self, t: u64) -> Option<Shown> {
        let s = self.schedule?;
        if s.onset_ms(self.next) > t {
            return None;
        }
        self.next += 1;
        let number = 1 + self.rng.below(9);
        let expected = number + self.previous;
        self.previous = number;
        Some(Shown {
            shown_ms: t,
            number,
            expected,
        })
    }

    /// The stream the numbers come from (a simulated person's answers draw from it too).
    pub fn rng(&mut self) -> &mut StreamRng {
        &mut self.rng
    }
}
