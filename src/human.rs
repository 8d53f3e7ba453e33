//! A simulated human teacher: it judges what it saw (the oracle's judgement, wrong with
//! probability `1 − correctness`), labels only some steps (`label-rate`), presses after a
//! log-normal delay, and looks away and back as a two-state process; its presses go through
//! the session's credit rule in the session's virtual time (one step every `1/speed` s). It
//! draws from its own stream, so runs stay byte-identical whatever else draws. The model is
//! the one the credit rule assumes (docs/credit.md): the person reacts to a step's onset.

use crate::label::LabelValue;
use crate::rng::StreamRng;
use crate::timing::{CreditRule, TimedStep, Timeline, rounded_ms};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// The simulated human's parameters (`teacher = { kind = "simulated-human", … }`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub struct HumanModel {
    /// The probability that a label agrees with the oracle.
    pub correctness: f64,
    /// The probability that an attended step is labelled at all.
    pub label_rate: f64,
    /// The reaction delay from a step's onset to the press, log-normal.
    pub delay_ms: DelayModel,
    /// Attention: spells of watching and of looking away, each exponentially long.
    pub lapses: Lapses,
}

/// A log-normal delay given by its mean and standard deviation, ms.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub struct DelayModel {
    pub mean: f64,
    pub sd: f64,
}

/// The mean lengths of attention's two states, in seconds; `away-s = 0` never looks away.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub struct Lapses {
    pub attending_s: f64,
    pub away_s: f64,
}

impl Default for HumanModel {
    /// A plausible person: right nine times in ten, labels six steps in ten, reacts in
    /// 700 ± 300 ms, watches for a minute at a time and looks away for ten seconds.
    fn default() -> Self {
        HumanModel {
            correctness: 0.9,
            label_rate: 0.6,
            delay_ms: DelayModel {
                mean: 700.0,
                sd: 300.0,
            },
            lapses: Lapses {
                attending_s: 60.0,
                away_s: 10.0,
            },
        }
    }
}

impl HumanModel {
    pub fn validate(&self) -> Result<(), String> {
        let unit = |what: &str, p: f64| {
            if (0.0..=1.0).contains(&p) {
                Ok(())
            } else {
                Err(format!("simulated-human {what} {p} must be in [0, 1]"))
            }
        };
        unit("correctness", self.correctness)?;
        unit("label-rate", self.label_rate)?;
        let d = self.delay_ms;
        if !(d.mean > 0.0 && d.mean <= 60_000.0 && d.sd >= 0.0 && d.sd <= 60_000.0) {
            return Err(format!(
                "simulated-human delay-ms mean {} must be in (0, 60000] and sd {} in [0, 60000]",
                d.mean, d.sd
            ));
        }
        let l = self.lapses;
        if !(l.attending_s > 0.0
            && l.attending_s.is_finite()
            && l.away_s >= 0.0
            && l.away_s.is_finite())
        {
            return Err(format!(
                "simulated-human lapses attending-s {} must be > 0 and away-s {} ≥ 0",
                l.attending_s, l.away_s
            ));
        }
        Ok(())
    }

    /// The log-normal's μ and σ from the delay's mean and standard deviation.
    fn log_normal(&self) -> (f64, f64) {
        let DelayModel { mean, sd } = self.delay_ms;
        let s2 = (1.0 + (sd / mean).powi(2)).ln();
        (mean.ln() - s2 / 2.0, s2.sqrt())
    }

    /// The share of this person's presses that `rule` credits to the step they judged, when
    /// steps come `1/rate` s apart: each press comes this model's delay after the judged
    /// step's onset (the model of docs/credit.md), and the rule reads it against the steps on
    /// screen by then. Integrated over the delay's density (no draws), so it is the same
    /// number everywhere. Steps shorter than a millisecond, the resolution of session time,
    /// cannot be told apart by any rule: none is credited right.
    pub fn credited_share(&self, rule: CreditRule, rate: f64) -> f64 {
        let period = 1000.0 / rate;
        if period.is_nan() || period < 1.0 || period.is_infinite() {
            return 0.0;
        }
        let (mu, sigma) = self.log_normal();
        let onset = |k: u64| (k as f64 * period).round() as u64;
        // The judged step comes late enough that a window never reaches before the first.
        let lead = (rule.horizon_ms() as f64 / period).ceil() as u64 + 1;
        // The delay's density in log space, on a grid of z from -6 to 6.
        const POINTS: u32 = 600;
        let (mut hit, mut total) = (0.0, 0.0);
        for i in 0..POINTS {
            let z = -6.0 + 12.0 * (f64::from(i) + 0.5) / f64::from(POINTS);
            let weight = (-z * z / 2.0).exp();
            let press = onset(lead) + (mu + sigma * z).exp().round() as u64;
            // Only the steps the rule can reach back to from the press.
            let mut timeline = Timeline::new(rule);
            let first = (press.saturating_sub(rule.horizon_ms()) as f64 / period).floor() as u64;
            for k in first.saturating_sub(1)..=((press as f64 / period).floor() as u64 + 1) {
                if onset(k) > press {
                    break;
                }
                timeline.push(timed(k, onset(k)));
            }
            total += weight;
            if timeline
                .credited(rule, press, None)
                .is_some_and(|s| s.target.index == lead)
            {
                hit += weight;
            }
        }
        hit / total
    }
}

/// Step `k` of a run of identical steps, on screen from `start` ms.
fn timed(k: u64, start: u64) -> TimedStep {
    use crate::task::{Action, Cell};
    TimedStep {
        target: crate::timing::StepRef {
            index: k,
            cell: Cell::new(0, 0),
            action: Action::Right,
        },
        episode: 0,
        step: k as u32,
        start,
    }
}

/// A press to come: when, and what it says.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Press {
    at: u64,
    value: LabelValue,
}

/// The simulated human during a run: its attention, its presses still to come, and the steps
/// they can land on.
#[derive(Debug, Clone)]
pub struct SimulatedHuman {
    model: HumanModel,
    mu: f64,
    sigma: f64,
    rule: CreditRule,
    rng: StreamRng,
    attending: bool,
    /// When attention next changes, ms.
    next_switch: f64,
    /// In order of press time.
    presses: VecDeque<Press>,
    timeline: Timeline,
}

impl SimulatedHuman {
    pub fn new(model: HumanModel, rule: CreditRule, mut rng: StreamRng) -> SimulatedHuman {
        let (mu, sigma) = model.log_normal();
        let first = exponential(&mut rng, model.lapses.attending_s * 1000.0);
        SimulatedHuman {
            model,
            mu,
            sigma,
            rule,
            rng,
            attending: true,
            next_switch: first,
            presses: VecDeque::new(),
            timeline: Timeline::new(rule),
        }
    }

    /// Whether the person was watching when last asked.
    pub fn attending(&self) -> bool {
        self.attending
    }

    /// Whether the person watches at `now` ms (times only move forward).
    pub fn attending_at(&mut self, now: u64) -> bool {
        let l = self.model.lapses;
        if l.away_s == 0.0 {
            return true;
        }
        while self.next_switch <= now as f64 {
            self.attending = !self.attending;
            let mean = if self.attending {
                l.attending_s
            } else {
                l.away_s
            };
            self.next_switch += exponential(&mut self.rng, mean * 1000.0);
        }
        self.attending
    }

    /// The presses made by `now` ms, each with the step the credit rule gives it (in press
    /// order; a press no step was on screen for is dropped).
    pub fn presses_until(&mut self, now: u64, mut land: impl FnMut(TimedStep, LabelValue)) {
        while self.presses.front().is_some_and(|p| p.at <= now) {
            let p = self.presses.pop_front().expect("just seen");
            if let Some(step) = self.timeline.credited(self.rule, p.at, None) {
                land(step, p.value);
            }
        }
    }

    /// The presses made by `now` ms, with their times, in press order, for someone else to
    /// credit (a driver, as it credits a person's).
    pub fn take_presses_until(&mut self, now: u64, mut press: impl FnMut(u64, LabelValue)) {
        while self.presses.front().is_some_and(|p| p.at <= now) {
            let p = self.presses.pop_front().expect("just seen");
            press(p.at, p.value);
        }
    }

    /// A step was taken, shown from `step.start`: the person may judge it (if watching when it
    /// began) with the oracle's verdict `truth`, and press later.
    pub fn saw(&mut self, step: TimedStep, watching: bool, truth: LabelValue) {
        self.timeline.push(step);
        if !watching || self.rng.uniform() >= self.model.label_rate {
            return;
        }
        let value = if self.rng.uniform() < self.model.correctness {
            truth
        } else if truth == LabelValue::Good {
            LabelValue::Bad
        } else {
            LabelValue::Good
        };
        let delay = (self.mu + self.sigma * standard_normal(&mut self.rng)).exp();
        let press = Press {
            at: step.start + rounded_ms(delay),
            value,
        };
        // Mostly after every press to come: in press order either way.
        match self.presses.back() {
            Some(last) if last.at > press.at => {
                let place = self.presses.partition_point(|q| q.at <= press.at);
                self.presses.insert(place, press);
            }
            _ => self.presses.push_back(press),
        }
    }
}

/// Exponential with this mean.
fn exponential(rng: &mut StreamRng, mean: f64) -> f64 {
    -mean * (1.0 - rng.uniform()).ln()
}

/// Standard normal (Box–Muller, one of the pair).
pub fn standard_normal(rng: &mut StreamRng) -> f64 {
    let u = 1.0 - rng.uniform();
    let v = rng.uniform();
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Stream;

    #[test]
    fn delays_have_the_mean_and_spread_asked_for_and_lapses_their_share() {
        let model = HumanModel::default();
        let mut h = SimulatedHuman::new(
            model,
            CreditRule::Immediate,
            StreamRng::new(3, 0, Stream::Human),
        );
        let n = 40_000;
        let d: Vec<f64> = (0..n)
            .map(|_| (h.mu + h.sigma * standard_normal(&mut h.rng)).exp())
            .collect();
        let mean = d.iter().sum::<f64>() / n as f64;
        let sd = (d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
        assert!((mean - 700.0).abs() < 10.0, "{mean}");
        assert!((sd - 300.0).abs() < 15.0, "{sd}");
        // Watching 60 s and away 10 s on average: away 1/7 of the time.
        let away = (0..200_000u64).filter(|t| !h.attending_at(t * 100)).count();
        let share = away as f64 / 200_000.0;
        assert!((share - 1.0 / 7.0).abs() < 0.03, "{share}");
    }

    #[test]
    fn immediate_credit_is_right_for_the_presses_faster_than_a_step() {
        // Under immediate credit a press is right when its delay is shorter than a step: the
        // log-normal's CDF at the step's length. Reference values from Python's standard
        // library, for the default 700 ± 300 ms (μ = ln 700 − s²/2, σ² = s² = ln(1 + (3/7)²)):
        //   from math import log, sqrt, erf
        //   s2 = log(1 + (300/700)**2); mu = log(700) - s2/2
        //   cdf = lambda x: 0.5 * (1 + erf((log(x) - mu) / sqrt(2 * s2)))
        //   [cdf(p) for p in (2000, 1000, 500, 250)]
        let model = HumanModel::default();
        for (rate, reference) in [
            (0.5, 0.997_127),
            (1.0, 0.858_568),
            (2.0, 0.269_584),
            (4.0, 0.010_666),
        ] {
            let share = model.credited_share(CreditRule::Immediate, rate);
            assert!(
                (share - reference).abs() < 0.005,
                "{rate}/s: {share} vs {reference}"
            );
        }
        assert_eq!(
            model.credited_share(CreditRule::Immediate, f64::INFINITY),
            0.0
        );
    }

    #[test]
    fn a_window_matched_to_the_person_keeps_most_presses_right_where_immediate_fails() {
        let model = HumanModel::default();
        let window = CreditRule::DelayWindow {
            min_ms: 200,
            max_ms: 1000,
        };
        let at = |rule, rate| model.credited_share(rule, rate);
        // The window credits the step on screen longest in it: the judged one when the delay
        // is over its middle (600 ms), the one before otherwise, whatever the speed while a
        // step outlasts the window's spread. Immediate credit fails once steps are shorter
        // than most delays.
        for rate in [1.0, 3.0] {
            assert!(at(window, rate) > 0.5, "{rate}/s: {}", at(window, rate));
        }
        assert!(at(CreditRule::Immediate, 3.0) < 0.1);
        assert!(at(CreditRule::Immediate, 2.0) < 0.5);
        // Faster still, the window spans several steps and cannot tell them apart.
        assert!(at(window, 8.0) < 0.5, "{}", at(window, 8.0));
    }
}
