//! The teacher pairs that `core`'s `teacher-step` group and `teacher_ratio` time: a step
//! taught by the simulated human against one taught by the oracle (AMPS, `paper`, 7×7, at
//! 2 steps/s; the target is at most 20% more). Written once, so the two benches time the
//! same runs.

use amps_lab::attention::AttentionSchedule;
use amps_lab::human::{DelayModel, HumanModel, Lapses};
use amps_lab::learner::Algorithm;
use amps_lab::profile::ProfileName;
use amps_lab::session::{Session, SessionConfig};
use amps_lab::teacher::Teacher;
use amps_lab::timing::CreditRule;

/// A simulated human and the oracle it is timed against, alike in all else.
#[derive(Clone, Copy)]
pub struct Pair {
    pub name: &'static str,
    pub human: Teacher,
    pub credit: CreditRule,
    /// Both always watching (else the profile's schedule, which the human's attention
    /// replaces).
    pub always: bool,
}

/// `default`: the default human under a 200–1000 ms window against the oracle on the paper's
/// schedule (11 episodes in 50); not like with like, as the human watches most of the time
/// and watched steps cost more (labels, the shaped policy). `watching`: like with like, both
/// always watching, and a human that labels every step, is always right and presses within
/// the step (100 ± 30 ms, credited immediately): what is left is the human's own cost.
pub fn pairs() -> [Pair; 2] {
    let prompt = HumanModel {
        correctness: 1.0,
        label_rate: 1.0,
        delay_ms: DelayModel {
            mean: 100.0,
            sd: 30.0,
        },
        lapses: Lapses {
            attending_s: 60.0,
            away_s: 0.0,
        },
    };
    [
        Pair {
            name: "default",
            human: Teacher::SimulatedHuman(HumanModel::default()),
            credit: CreditRule::DelayWindow {
                min_ms: 200,
                max_ms: 1000,
            },
            always: false,
        },
        Pair {
            name: "watching",
            human: Teacher::SimulatedHuman(prompt),
            credit: CreditRule::Immediate,
            always: true,
        },
    ]
}

/// Run `run` of the pair's session taught by `teacher` (the pair's human or the oracle).
pub fn session(pair: Pair, teacher: Teacher, run: u64) -> Session {
    let mut c = SessionConfig::new(ProfileName::Paper.profile(), Algorithm::Amps);
    c.profile.teacher = teacher;
    c.profile.credit = pair.credit;
    if pair.always {
        c.profile.attention = AttentionSchedule::always();
    }
    c.speed = 2.0;
    c.run = run;
    Session::new(c).unwrap()
}
