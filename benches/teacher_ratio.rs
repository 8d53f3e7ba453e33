//! What a step taught by the simulated human costs against one taught by the oracle, as one
//! ratio (the target: at most 1.2). Criterion times the two in separate measurements, and on
//! a shared machine their figures swing by a third between runs of the same binary; here the
//! two teachers' runs take turns, 32 runs each, 400 times, and the ratio is of the totals, so
//! a swing in the machine's speed falls on both. `watching` is like with like: both always
//! watching, a label on every step, always right, the human pressing within the step; the
//! `default` pair is the oracle under the paper's attention schedule against the default
//! human, who watches more (and watched steps cost more).

use amps_lab::attention::AttentionSchedule;
use amps_lab::human::{DelayModel, HumanModel, Lapses};
use amps_lab::learner::Algorithm;
use amps_lab::profile::ProfileName;
use amps_lab::session::{Session, SessionConfig};
use amps_lab::teacher::Teacher;
use amps_lab::timing::CreditRule;
use std::time::{Duration, Instant};

/// AMPS on the paper's 7×7 task at 2 steps/s, as the `teacher-step` benches run it.
fn session(teacher: Teacher, credit: CreditRule, always: bool, run: u64) -> Session {
    let mut c = SessionConfig::new(ProfileName::Paper.profile(), Algorithm::Amps);
    c.profile.teacher = teacher;
    c.profile.credit = credit;
    if always {
        c.profile.attention = AttentionSchedule::always();
    }
    c.speed = 2.0;
    c.run = run;
    Session::new(c).unwrap()
}

fn main() {
    let prompt = Teacher::SimulatedHuman(HumanModel {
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
    });
    let window = CreditRule::DelayWindow {
        min_ms: 200,
        max_ms: 1000,
    };
    let pairs = [
        ("watching", prompt, CreditRule::Immediate, true),
        (
            "default",
            Teacher::SimulatedHuman(HumanModel::default()),
            window,
            false,
        ),
    ];
    for (name, human, credit, always) in pairs {
        // (time, steps) for the oracle and the human.
        let mut totals = [(Duration::ZERO, 0u64); 2];
        for round in 0..400 {
            for (total, teacher) in totals.iter_mut().zip([Teacher::Oracle, human]) {
                for r in 0..32 {
                    let mut s = session(teacher, credit, always, r + 32 * (round % 4));
                    let t = Instant::now();
                    let episodes = s.run_to_end();
                    total.0 += t.elapsed();
                    total.1 += episodes.iter().map(|e| u64::from(e.steps)).sum::<u64>();
                }
            }
        }
        let [oracle, human] = totals.map(|(t, steps)| steps as f64 / t.as_secs_f64() / 1e6);
        println!(
            "{name}: oracle {oracle:.2} M steps/s, simulated human {human:.2} M steps/s: \
             the human's step costs {:.3}× the oracle's",
            oracle / human
        );
    }
}
