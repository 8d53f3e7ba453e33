//! What a step taught by the simulated human costs against one taught by the oracle, as one
//! ratio (the target: at most 1.2). Criterion times the two in separate measurements, and on
//! a shared machine their figures swing by a third between runs of the same binary; here the
//! two teachers' runs take turns, 32 runs each, 400 times, and the ratio is of the totals, so
//! a swing in the machine's speed falls on both. The pairs are `core`'s `teacher-step` ones
//! (`benches/teachers`).

use amps_lab::teacher::Teacher;
use std::time::{Duration, Instant};

mod teachers;

fn main() {
    for pair in teachers::pairs().into_iter().rev() {
        // (time, steps) for the oracle and the human.
        let mut totals = [(Duration::ZERO, 0u64); 2];
        for round in 0..400 {
            for (total, teacher) in totals.iter_mut().zip([Teacher::Oracle, pair.human]) {
                for r in 0..32 {
                    let mut s = teachers::session(pair, teacher, r + 32 * (round % 4));
                    let t = Instant::now();
                    let episodes = s.run_to_end();
                    total.0 += t.elapsed();
                    total.1 += episodes.iter().map(|e| u64::from(e.steps)).sum::<u64>();
                }
            }
        }
        let [oracle, human] = totals.map(|(t, steps)| steps as f64 / t.as_secs_f64() / 1e6);
        println!(
            "{}: oracle {oracle:.2} M steps/s, simulated human {human:.2} M steps/s: \
             the human's step costs {:.3}× the oracle's",
            pair.name,
            oracle / human
        );
    }
}
