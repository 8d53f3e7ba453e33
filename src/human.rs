//! A simulated human teacher: it judges what it saw (the oracle's judgement, wrong with
//! probability `1 − correctness`), labels only some steps (`label-rate`), presses after a
//! log-normal delay, and looks away and back as a two-state process; its presses go through
//! the session's credit rule in the session's virtual time (one step every `1/speed` s). It
//! draws from its own stream, so runs stay byte-identical whatever else draws. The model is
//! the one the credit rule assumes (docs/credit.md): the person reacts to a step's onset.

use crate::label::LabelValue;
use crate::rng::{StreamRng, uniform_threshold};
use crate::timing::{CreditRule, TimedStep, Timeline, rounded_ms};
use serde::{Deserialize, Serialize};
use std::sync::{Arc, Mutex};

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

    /// The log-normal's μ and σ from the delay's mean and standard deviation (`libm`'s log:
    /// every delay is drawn from them, so they must be the same bits on every machine).
    fn log_normal(&self) -> (f64, f64) {
        let DelayModel { mean, sd } = self.delay_ms;
        let s2 = libm::log(1.0 + (sd / mean).powi(2));
        (libm::log(mean) - s2 / 2.0, s2.sqrt())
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
            let weight = libm::exp(-z * z / 2.0);
            let press = onset(lead) + rounded_ms(libm::exp(mu + sigma * z));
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
    delays: Arc<DelayTable>,
    rule: CreditRule,
    rng: StreamRng,
    /// `label-rate` and `correctness` as thresholds on a draw's top 53 bits
    /// ([`uniform_threshold`]): the same tests as against the uniform, without its conversion.
    label_below: u64,
    right_below: u64,
    attending: bool,
    /// When attention next changes, ms.
    next_switch: f64,
    /// The presses to come are `presses[made..]`, in order of press time; the ones before
    /// `made` were made and go a batch at a time, as the credit timeline's steps do, so a
    /// press costs no ring buffer's wrapping.
    presses: Vec<Press>,
    made: usize,
    timeline: Timeline,
}

impl SimulatedHuman {
    pub fn new(model: HumanModel, rule: CreditRule, mut rng: StreamRng) -> SimulatedHuman {
        let (mu, sigma) = model.log_normal();
        let first = exponential(&mut rng, model.lapses.attending_s * 1000.0);
        SimulatedHuman {
            model,
            delays: DelayTable::shared(mu, sigma),
            rule,
            rng,
            label_below: uniform_threshold(model.label_rate),
            right_below: uniform_threshold(model.correctness),
            attending: true,
            next_switch: first,
            presses: Vec::new(),
            made: 0,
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
        while let Some(p) = self.press_made_by(now) {
            if let Some(step) = self.timeline.credited(self.rule, p.at, None) {
                land(step, p.value);
            }
        }
    }

    /// The presses made by `now` ms, with their times, in press order, for someone else to
    /// credit (a driver, as it credits a person's).
    pub fn take_presses_until(&mut self, now: u64, mut press: impl FnMut(u64, LabelValue)) {
        while let Some(p) = self.press_made_by(now) {
            press(p.at, p.value);
        }
    }

    /// A step was taken, shown from `step.start`: the person may judge it (if watching when it
    /// began) with the oracle's verdict `truth`, and press later.
    pub fn saw(&mut self, step: TimedStep, watching: bool, truth: LabelValue) {
        self.timeline.push(step);
        if !watching {
            return;
        }
        // Whether to label, whether rightly, and the delay (two draws, as [`standard_normal`]
        // takes), looked at together and taken as far as they are used.
        let ahead = self.rng.ahead();
        let [label, right, delay, _] = ahead.draws;
        if label >> 11 >= self.label_below {
            self.rng.take(&ahead, 1);
            return;
        }
        self.rng.take(&ahead, 4);
        let value = if right >> 11 < self.right_below {
            truth
        } else if truth == LabelValue::Good {
            LabelValue::Bad
        } else {
            LabelValue::Good
        };
        let press = Press {
            at: step.start + self.delays.at(delay >> 12),
            value,
        };
        if self.made >= 32 {
            self.presses.drain(..self.made);
            self.made = 0;
        }
        // Mostly after every press to come: in press order either way.
        match self.presses.last() {
            Some(last) if last.at > press.at => {
                let place = self.presses.partition_point(|q| q.at <= press.at);
                self.presses.insert(place.max(self.made), press);
            }
            _ => self.presses.push(press),
        }
    }

    /// The next press to come if it is made by `now` ms, taken.
    #[inline]
    fn press_made_by(&mut self, now: u64) -> Option<Press> {
        let p = *self.presses.get(self.made).filter(|p| p.at <= now)?;
        self.made += 1;
        Some(p)
    }
}

/// The reaction delay's distribution in whole milliseconds, tabled once per model: the
/// delay at draw `k` (of 2⁵², the midpoint `u = (k + ½)/2⁵²`) is the `d` whose interval
/// `[d − ½, d + ½)` holds the log-normal's quantile at `u`, which is where `u` falls among
/// the log-normal's distribution function at the half-milliseconds. So a delay is two
/// dependent loads instead of a quantile, an exponential and a rounding in a chain that held
/// up the learner's step behind it (docs/performance.md). The table spans five standard
/// deviations of the log each side (at most [`DelayTable::MOST_ENTRIES`] ms); the draws
/// beyond it (6 in 10⁷, but more for a model wider than the cap) are inverted as before.
#[derive(Debug)]
struct DelayTable {
    mu: f64,
    sigma: f64,
    /// The delay of the first entry, ms.
    first_ms: u64,
    /// The draws the table holds, `starts`' first and last (here, so a lookup's bounds test
    /// waits on no load from the vector).
    held: std::ops::Range<u64>,
    /// `starts[i]`: the first draw whose delay is `first_ms + i`; the last one ends the table.
    starts: Vec<u64>,
    /// For each `2^shift` draws from `b · 2^shift`, the entry the first of them falls in
    /// (clamped to the table): a lookup starts there and moves on a step or two at most, but
    /// in the tails, where delays are narrow and rarely drawn.
    guide: Vec<u16>,
    shift: u32,
}

impl DelayTable {
    /// The most delays one table holds: 64 s at millisecond resolution.
    const MOST_ENTRIES: u64 = 1 << 16;
    /// How far each side the table reaches, in standard deviations of the log.
    const REACH: f64 = 5.0;

    /// The table for the log-normal (`mu`, `sigma`), built once per process and model: an
    /// experiment's thousands of runs share it. Its contents are a function of the model
    /// alone, so sharing changes nothing but time.
    fn shared(mu: f64, sigma: f64) -> Arc<DelayTable> {
        static BUILT: Mutex<Vec<Arc<DelayTable>>> = Mutex::new(Vec::new());
        let mut built = BUILT
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        let same = |t: &&Arc<DelayTable>| {
            t.mu.to_bits() == mu.to_bits() && t.sigma.to_bits() == sigma.to_bits()
        };
        if let Some(t) = built.iter().find(same) {
            return Arc::clone(t);
        }
        let table = Arc::new(DelayTable::new(mu, sigma));
        // A sweep has a handful of delay models; forget the oldest past that.
        if built.len() == 16 {
            built.remove(0);
        }
        built.push(Arc::clone(&table));
        table
    }

    fn new(mu: f64, sigma: f64) -> DelayTable {
        const DRAWS: u64 = 1 << 52;
        let (first_ms, last_ms) = if sigma > 0.0 {
            let first = rounded_ms(crate::policy::exp(mu - Self::REACH * sigma));
            let last = rounded_ms(crate::policy::exp(mu + Self::REACH * sigma));
            (first, last.min(first + Self::MOST_ENTRIES - 1))
        } else {
            let only = rounded_ms(crate::policy::exp(mu));
            (only, only)
        };
        // The first draw whose delay is `d` or more: the first midpoint at or above the
        // distribution function at d − ½ (in the upper half from the complement, which
        // `erfc` gives to full precision there).
        let start = |d: u64| -> u64 {
            if d == 0 {
                return 0;
            }
            if sigma == 0.0 {
                return if d <= first_ms { 0 } else { DRAWS };
            }
            let z = (libm::log(d as f64 - 0.5) - mu) / sigma;
            let tail = 0.5 * libm::erfc(z.abs() * std::f64::consts::FRAC_1_SQRT_2);
            let scaled = tail * DRAWS as f64;
            if z <= 0.0 {
                (scaled - 0.5).ceil().max(0.0) as u64
            } else {
                DRAWS - ((scaled + 0.5).floor() as u64).min(DRAWS)
            }
        };
        // Rounding could in principle make two neighbours cross; never let them.
        let mut starts: Vec<u64> = (first_ms..=last_ms + 1).map(start).collect();
        for i in 1..starts.len() {
            starts[i] = starts[i].max(starts[i - 1]);
        }
        let entries = starts.len() - 1;
        // Two buckets or more to an entry: most lookups find their entry in the guide.
        let bits = (entries as u64).next_power_of_two().trailing_zeros() + 1;
        let shift = 52 - bits;
        let mut entry = 0;
        let guide = (0..1u64 << bits)
            .map(|b| {
                while entry + 1 < entries && starts[entry + 1] <= b << shift {
                    entry += 1;
                }
                entry as u16
            })
            .collect();
        DelayTable {
            mu,
            sigma,
            first_ms,
            held: starts[0]..starts[entries],
            starts,
            guide,
            shift,
        }
    }

    /// The delay at draw `k` (below 2⁵²), ms.
    #[inline]
    fn at(&self, k: u64) -> u64 {
        if !self.held.contains(&k) {
            return self.beyond(k);
        }
        let mut i = usize::from(self.guide[(k >> self.shift) as usize]);
        while self.starts[i + 1] <= k {
            i += 1;
        }
        self.first_ms + i as u64
    }

    /// A delay outside the table, by inverting at the draw; kept outside it, so delays stay
    /// monotone in the draw.
    #[cold]
    fn beyond(&self, k: u64) -> u64 {
        let u = (k as f64 + 0.5) * (1.0 / (1u64 << 52) as f64);
        let d = rounded_ms(crate::policy::exp(
            self.mu + self.sigma * inverse_normal_cdf(u),
        ));
        if k < self.starts[0] {
            d.min(self.first_ms.saturating_sub(1))
        } else {
            d.max(self.first_ms + (self.starts.len() - 1) as u64)
        }
    }
}

/// Exponential with this mean (`libm`'s log, the same on every machine).
fn exponential(rng: &mut StreamRng, mean: f64) -> f64 {
    -mean * libm::log(1.0 - rng.uniform())
}

/// Standard normal, by inverting its distribution function at a uniform draw: one of the
/// 2⁵² midpoints `(k + ½)/2⁵²`, so never 0 or 1 and symmetric about ½. It takes two draws,
/// as the Box–Muller pair before it did, so the draws that follow in the stream (attention's
/// lapses) are the ones that recordings made before hold, and those still verify.
pub fn standard_normal(rng: &mut StreamRng) -> f64 {
    let k = rng.next_u64() >> 12;
    rng.next_u64();
    inverse_normal_cdf((k as f64 + 0.5) * (1.0 / (1u64 << 52) as f64))
}

/// The standard normal's quantile at `p` in (0, 1): Wichura's algorithm AS 241 (Applied
/// Statistics 37, 1988), relative error about 1e-16, a rational function of `p` in the middle
/// 85% and of `√−ln p` in the tails. Plain IEEE arithmetic and `libm`'s log, where Box–Muller
/// needs a log and a cosine at every draw: the same bits on every machine, and faster. The
/// coefficients are written as published, to more digits than a double holds.
#[allow(clippy::excessive_precision)]
fn inverse_normal_cdf(p: f64) -> f64 {
    /// `c[0] + c[1] r + … + c[7] r⁷` by Estrin's scheme: three levels of products where
    /// Horner's rule chains seven, so the draw waits less.
    fn poly(c: &[f64; 8], r: f64) -> f64 {
        let r2 = r * r;
        let low = (c[0] + c[1] * r) + r2 * (c[2] + c[3] * r);
        let high = (c[4] + c[5] * r) + r2 * (c[6] + c[7] * r);
        low + (r2 * r2) * high
    }
    const CENTRAL_NUM: [f64; 8] = [
        3.387_132_872_796_366_608,
        133.141_667_891_784_377_45,
        1_971.590_950_306_551_442_7,
        13_731.693_765_509_461_125,
        45_921.953_931_549_871_457,
        67_265.770_927_008_700_853,
        33_430.575_583_588_128_105,
        2_509.080_928_730_122_672_7,
    ];
    const CENTRAL_DEN: [f64; 8] = [
        1.0,
        42.313_330_701_600_911_252,
        687.187_007_492_057_908_3,
        5_394.196_021_424_751_107_7,
        21_213.794_301_586_595_867,
        39_307.895_800_092_710_61,
        28_729.085_735_721_942_674,
        5_226.495_278_852_854_561,
    ];
    const NEAR_NUM: [f64; 8] = [
        1.423_437_110_749_683_577_34,
        4.630_337_846_156_545_295_9,
        5.769_497_221_460_691_405_5,
        3.647_848_324_763_204_605_04,
        1.270_458_252_452_368_382_58,
        0.241_780_725_177_450_611_77,
        0.022_723_844_989_269_184_583_3,
        7.745_450_142_783_414_076_4e-4,
    ];
    const NEAR_DEN: [f64; 8] = [
        1.0,
        2.053_191_626_637_758_821_87,
        1.676_384_830_183_803_849_4,
        0.689_767_334_985_100_004_55,
        0.148_103_976_427_480_074_59,
        0.015_198_666_563_616_457_196_6,
        5.475_938_084_995_344_946e-4,
        1.050_750_071_644_416_843_24e-9,
    ];
    const FAR_NUM: [f64; 8] = [
        6.657_904_643_501_103_777_2,
        5.463_784_911_164_114_369_9,
        1.784_826_539_917_291_335_8,
        0.296_560_571_828_504_891_23,
        0.026_532_189_526_576_123_093,
        0.001_242_660_947_388_078_438_6,
        2.711_555_568_743_487_578_15e-5,
        2.010_334_399_292_288_132_65e-7,
    ];
    const FAR_DEN: [f64; 8] = [
        1.0,
        0.599_832_206_555_887_937_69,
        0.136_929_880_922_735_805_31,
        0.014_875_361_290_850_614_852_5,
        7.868_691_311_456_132_591e-4,
        1.846_318_317_510_054_681_8e-5,
        1.421_511_758_316_445_888_7e-7,
        2.044_263_103_389_939_785_64e-15,
    ];
    let q = p - 0.5;
    if q.abs() <= 0.425 {
        let r = 0.180_625 - q * q;
        return q * poly(&CENTRAL_NUM, r) / poly(&CENTRAL_DEN, r);
    }
    let r = libm::sqrt(-libm::log(if q < 0.0 { p } else { 1.0 - p }));
    let x = if r <= 5.0 {
        poly(&NEAR_NUM, r - 1.6) / poly(&NEAR_DEN, r - 1.6)
    } else {
        poly(&FAR_NUM, r - 5.0) / poly(&FAR_DEN, r - 5.0)
    };
    if q < 0.0 { -x } else { x }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Stream;

    #[test]
    fn normal_quantiles_are_pythons_in_the_middle_and_both_tails() {
        // Python 3's statistics.NormalDist().inv_cdf(p), which implements AS 241 too: the
        // middle (|p − ½| ≤ 0.425), the near tail (√−ln p ≤ 5) and the far one; 2⁻⁵³ and
        // 1 − 2⁻⁵³ are the extreme midpoints `standard_normal` can draw.
        let reference: [(f64, f64); 12] = [
            (0.5, 0.0),
            (0.5 + f64::EPSILON, 5.565_832_849_343_535e-16),
            (0.6, 0.253_347_103_135_799_8),
            (0.9, 1.281_551_565_544_600_8),
            (0.925, 1.439_531_470_938_456),
            (0.07, -1.475_791_028_179_170_2),
            (0.01, -2.326_347_874_040_840_8),
            (1e-5, -4.264_890_793_922_825_6),
            (1e-10, -6.361_340_902_404_056),
            (0.999_999, 4.753_424_308_817_089),
            (f64::EPSILON / 2.0, -8.209_536_151_601_386),
            (1.0 - f64::EPSILON / 2.0, 8.209_536_151_601_386),
        ];
        for (p, z) in reference {
            let ours = inverse_normal_cdf(p);
            let apart = (ours.to_bits() as i64 - z.to_bits() as i64).unsigned_abs();
            assert!(apart <= 2 || ours == z, "p {p}: {ours} vs Python's {z}");
        }
        // Symmetric at the midpoints drawn (there `1 − p` is exact), and monotone across the
        // branches' seams.
        let two52 = (1u64 << 52) as f64;
        for k in [0u64, 1, 12_345, 1 << 40, 338_000_000_000_000, (1 << 51) - 1] {
            let p = (k as f64 + 0.5) / two52;
            assert_eq!(inverse_normal_cdf(p), -inverse_normal_cdf(1.0 - p), "{k}");
        }
        let mut last = f64::NEG_INFINITY;
        for i in 1..100_000 {
            let z = inverse_normal_cdf(f64::from(i) / 100_000.0);
            assert!(z > last, "{i}");
            last = z;
        }
    }

    #[test]
    fn a_normal_draw_takes_two_draws_as_box_muller_did() {
        // Attention's lapses come after it in the same stream: recordings made with the
        // Box–Muller sampler verify only if the count of draws stayed.
        let mut a = StreamRng::new(9, 2, Stream::Human);
        let mut b = a.clone();
        standard_normal(&mut a);
        b.next_u64();
        b.next_u64();
        assert_eq!(a.next_u64(), b.next_u64());
    }

    #[test]
    fn delays_have_the_mean_and_spread_asked_for_and_lapses_their_share() {
        let model = HumanModel::default();
        let mut h = SimulatedHuman::new(
            model,
            CreditRule::Immediate,
            StreamRng::new(3, 0, Stream::Human),
        );
        let n = 40_000;
        let mut draws = StreamRng::new(3, 1, Stream::Human);
        let d: Vec<f64> = (0..n)
            .map(|_| h.delays.at(draws.next_u64() >> 12) as f64)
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
    fn presses_come_in_press_order_and_none_is_lost_when_made_ones_are_cleared() {
        // Steps 100 ms apart and delays of 700 ± 300 ms: presses often overtake each other.
        let mut taken_as_made = SimulatedHuman::new(
            HumanModel::default(),
            CreditRule::Immediate,
            StreamRng::new(8, 0, Stream::Human),
        );
        let mut taken_at_end = taken_as_made.clone();
        let mut as_made = Vec::new();
        for k in 0..2_000u64 {
            let step = timed(k, k * 100);
            for h in [&mut taken_as_made, &mut taken_at_end] {
                h.saw(step, true, LabelValue::Good);
            }
            taken_as_made.take_presses_until(k * 100, |at, _| as_made.push(at));
        }
        taken_as_made.take_presses_until(u64::MAX, |at, _| as_made.push(at));
        let mut at_end = Vec::new();
        taken_at_end.take_presses_until(u64::MAX, |at, _| at_end.push(at));
        assert!(as_made.len() > 1_000, "{}", as_made.len());
        assert!(at_end.is_sorted());
        assert_eq!(as_made, at_end);
    }

    /// A model's table, and its delays as inversion gives them.
    fn table_and_inverse(mean: f64, sd: f64) -> (Arc<DelayTable>, impl Fn(u64) -> u64) {
        let model = HumanModel {
            delay_ms: DelayModel { mean, sd },
            ..HumanModel::default()
        };
        let (mu, sigma) = model.log_normal();
        let inverse = move |k: u64| {
            let u = (k as f64 + 0.5) / (1u64 << 52) as f64;
            rounded_ms(crate::policy::exp(mu + sigma * inverse_normal_cdf(u)))
        };
        (DelayTable::shared(mu, sigma), inverse)
    }

    #[test]
    fn each_tabled_delay_has_the_log_normals_probability() {
        // Python's statistics.NormalDist: the chance that the 700 ± 300 ms (and 100 ± 30)
        // delay rounds to d ms, from the first entry of the table to its far end:
        //   s2 = log(1 + (sd/mean)**2); n = NormalDist(log(mean) - s2/2, sqrt(s2))
        //   n.cdf(log(d + 0.5)) - n.cdf(log(d - 0.5))
        let reference = [
            (700.0, 300.0, 83, 4.653_020_613_254_455e-8),
            (700.0, 300.0, 500, 0.001_609_157_645_920_456),
            (700.0, 300.0, 700, 0.001_358_938_868_618_819_7),
            (700.0, 300.0, 1500, 7.739_265_688_866_404e-5),
            (700.0, 300.0, 5000, 7.488_407_671_729_647e-10),
            (100.0, 30.0, 40, 4.079_333_153_882_425e-4),
            (100.0, 30.0, 95, 0.014_298_800_168_275_505),
            (100.0, 30.0, 300, 2.353_261_876_697_487_8e-6),
        ];
        for (mean, sd, d, p) in reference {
            let (table, _) = table_and_inverse(mean, sd);
            let i = (d - table.first_ms) as usize;
            let ours = (table.starts[i + 1] - table.starts[i]) as f64 / (1u64 << 52) as f64;
            assert!(
                (ours - p).abs() < 1e-15 + p * 1e-9,
                "{mean}/{d}: {ours} vs {p}"
            );
        }
    }

    #[test]
    fn tabled_delays_are_the_inverted_ones_in_the_table_and_beyond() {
        let mut rng = StreamRng::new(4, 1, Stream::Human);
        for (mean, sd) in [
            (700.0, 300.0),
            (100.0, 30.0),
            (60_000.0, 60_000.0),
            (250.0, 0.0),
        ] {
            let (table, inverse) = table_and_inverse(mean, sd);
            // Where a draw falls well inside a delay's interval, both give it.
            for _ in 0..200_000 {
                let k = rng.next_u64() >> 12;
                assert_eq!(table.at(k), inverse(k), "{mean} ± {sd} at {k}");
            }
            // At every edge between two delays they may differ by the one millisecond
            // where the two ways of computing the edge (erfc there, AS 241 and exp here)
            // round a few draws apart, of the billions in a delay's share; 2¹⁶ draws either
            // side, they agree.
            let entries = table.starts.len() - 1;
            for w in table.starts.windows(3) {
                let (low, edge, high) = (w[0], w[1], w[2]);
                for k in [edge.saturating_sub(1), edge] {
                    let (t, i) = (table.at(k), inverse(k));
                    assert!(t.abs_diff(i) <= 1, "{mean} ± {sd} at {k}: {t} vs {i}");
                }
                for k in [edge.saturating_sub(1 << 16), edge + (1 << 16)] {
                    if low + (1 << 16) < k && k + (1 << 16) < high {
                        assert_eq!(table.at(k), inverse(k), "{mean} ± {sd} at {k}");
                    }
                }
            }
            // Monotone in the draw from one end of the draws to the other, across the
            // table's ends, where inversion takes over.
            let ends = [table.starts[0], table.starts[entries]];
            let mut draws: Vec<u64> = (0..52)
                .flat_map(|b| [1u64 << b, (1 << 52) - (1 << b)])
                .collect();
            draws.extend(ends.iter().flat_map(|&e| [e.saturating_sub(1), e, e + 1]));
            draws.retain(|&k| k < 1 << 52);
            draws.sort_unstable();
            let delays: Vec<u64> = draws.iter().map(|&k| table.at(k)).collect();
            assert!(delays.is_sorted(), "{mean} ± {sd}: {delays:?}");
        }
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
