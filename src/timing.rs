//! Time in a session and the credit rule that turns a key press's time into the step its
//! label is for. Times are whole milliseconds since the session's start, from whatever clock
//! the caller runs (the console's, or a virtual one for runs without a screen): nothing here
//! reads a clock. See docs/credit.md for the model.

use crate::task::{Action, Cell};
use serde::{Deserialize, Serialize};

/// A committed step a label can refer to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct StepRef {
    pub index: u64,
    pub cell: Cell,
    pub action: Action,
}

/// When a step's decision was shown and when its move started and ended, in ms since the
/// session's start. Recorded as `[shown, start, end]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(from = "[u64; 3]", into = "[u64; 3]")]
pub struct StepTime {
    pub shown: u64,
    pub start: u64,
    pub end: u64,
}

impl From<[u64; 3]> for StepTime {
    fn from([shown, start, end]: [u64; 3]) -> Self {
        StepTime { shown, start, end }
    }
}
impl From<StepTime> for [u64; 3] {
    fn from(t: StepTime) -> Self {
        [t.shown, t.start, t.end]
    }
}

impl StepTime {
    /// Why these times cannot be one step's, if they cannot: they must not go backwards.
    pub fn disorder(&self) -> Option<String> {
        if self.start < self.shown {
            Some(format!(
                "the move starts at {} ms, before its decision was shown at {} ms",
                self.start, self.shown
            ))
        } else if self.end < self.start {
            Some(format!(
                "the move ends at {} ms, before it started at {} ms",
                self.end, self.start
            ))
        } else {
            None
        }
    }
}

/// A session's length as people read it: `42.5s`, `12m05s`, `1h02m`.
pub fn duration_text(ms: u64) -> String {
    let s = ms / 1000;
    match s {
        0..60 => format!("{:.1}s", ms as f64 / 1000.0),
        60..3600 => format!("{}m{:02}s", s / 60, s % 60),
        _ => format!("{}h{:02}m", s / 3600, s % 3600 / 60),
    }
}

/// `x.round() as u64`, the same for every `x`, by integer conversions: below 2^52 the whole
/// part and the fraction are exact, and on the baseline x86-64 target `f64::round` is a
/// library call, which was a large share of a virtual-time step (`teacher-step` bench).
#[inline]
pub fn rounded_ms(x: f64) -> u64 {
    if (0.0..4_503_599_627_370_496.0).contains(&x) {
        let whole = x as i64;
        (whole + i64::from(x - whole as f64 >= 0.5)) as u64
    } else {
        x.round() as u64
    }
}

/// The longest delay a credit window may allow, ms: a minute is far beyond any reaction.
pub const MAX_DELAY_MS: u64 = 60_000;

/// Which step a label given with a key is for. Recorded in the profile (`credit`); a file
/// without it (1.0, 1.1) means [`CreditRule::Immediate`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum CreditRule {
    /// The push in progress when the key was pressed, else the step just taken.
    #[default]
    Immediate,
    /// The step that was on screen for the largest part of `[press − max, press − min]`
    /// (TAMER's credit under a delay spread evenly over the window; ties go to the later step).
    #[serde(rename_all = "kebab-case")]
    DelayWindow { min_ms: u64, max_ms: u64 },
}

impl CreditRule {
    pub fn validate(&self) -> Result<(), String> {
        match *self {
            CreditRule::Immediate => Ok(()),
            CreditRule::DelayWindow { min_ms, max_ms } if min_ms > max_ms => Err(format!(
                "a delay window's min-ms ({min_ms}) must not exceed its max-ms ({max_ms})"
            )),
            CreditRule::DelayWindow { max_ms, .. } if max_ms > MAX_DELAY_MS => Err(format!(
                "a delay window's max-ms ({max_ms}) must be at most {MAX_DELAY_MS}"
            )),
            CreditRule::DelayWindow { .. } => Ok(()),
        }
    }

    /// The longest delay the rule looks back over.
    pub fn horizon_ms(&self) -> u64 {
        match *self {
            CreditRule::Immediate => 0,
            CreditRule::DelayWindow { max_ms, .. } => max_ms,
        }
    }
}

impl std::fmt::Display for CreditRule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CreditRule::Immediate => f.write_str("immediate"),
            CreditRule::DelayWindow { min_ms, max_ms } => {
                write!(f, "delay-window:{min_ms}-{max_ms}")
            }
        }
    }
}

impl std::str::FromStr for CreditRule {
    type Err = String;
    /// `immediate`, or `delay-window:MIN-MAX` in ms (`delay-window:200-1000`).
    fn from_str(s: &str) -> Result<Self, String> {
        let usage = || {
            format!(
                "'{s}' is not a credit rule: use immediate or delay-window:MIN-MAX (ms), e.g. delay-window:200-1000"
            )
        };
        let rule = match s.split_once(':') {
            None if s == "immediate" => CreditRule::Immediate,
            Some(("delay-window", range)) => {
                let (min, max) = range.split_once('-').ok_or_else(usage)?;
                CreditRule::DelayWindow {
                    min_ms: min.trim().parse().map_err(|_| usage())?,
                    max_ms: max.trim().parse().map_err(|_| usage())?,
                }
            }
            _ => return Err(usage()),
        };
        rule.validate()?;
        Ok(rule)
    }
}

/// A committed (or, for display, an in-progress) step as a label can land on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TimedStep {
    pub target: StepRef,
    /// 0-based episode and step within it.
    pub episode: u32,
    pub step: u32,
    /// When its move started (without an arm: when it was taken). It is on screen from then
    /// until the next step's move starts.
    pub start: u64,
}

/// The recent steps a press can still be credited to, oldest first. The driver and
/// `--verify` build it the same way, so both credit a press alike.
#[derive(Debug, Clone, Default)]
pub struct Timeline {
    /// The steps kept are those from `first` on; the ones before it left the window and are
    /// removed a batch at a time, so a step's push costs no shuffle and the kept steps stay
    /// one slice for [`Timeline::credited`] to read (a simulated human credits every step).
    /// A horizon of 0 keeps one step, overwritten in place.
    steps: Vec<TimedStep>,
    first: usize,
    horizon: u64,
}

/// Dropped steps removed at once, when this many have left the window.
const DROPPED_BATCH: usize = 32;

impl PartialEq for Timeline {
    fn eq(&self, other: &Self) -> bool {
        self.kept() == other.kept() && self.horizon == other.horizon
    }
}

impl Timeline {
    /// A timeline that keeps what `rule` can reach back to.
    pub fn new(rule: CreditRule) -> Timeline {
        Timeline {
            steps: Vec::new(),
            first: 0,
            horizon: rule.horizon_ms(),
        }
    }

    fn kept(&self) -> &[TimedStep] {
        &self.steps[self.first..]
    }

    /// Add a committed step. A press is never earlier than the latest step's start (inputs are
    /// applied before the next step starts), so steps that left the screen more than the rule's
    /// horizon before it are dropped.
    #[inline]
    pub fn push(&mut self, step: TimedStep) {
        // A rule that reaches back to nothing (`immediate`) keeps just the latest step, in one
        // slot overwritten: a simulated human pushes every step.
        if self.horizon == 0 {
            match self.steps.first_mut() {
                Some(only) => *only = step,
                None => self.steps.push(step),
            }
            return;
        }
        if self.first >= DROPPED_BATCH {
            self.steps.drain(..self.first);
            self.first = 0;
        }
        self.steps.push(step);
        let cutoff = step.start.saturating_sub(self.horizon);
        while self.first + 1 < self.steps.len() && self.steps[self.first + 1].start <= cutoff {
            self.first += 1;
        }
    }

    pub fn last(&self) -> Option<&TimedStep> {
        self.kept().last()
    }

    /// The step a press at `press` ms is credited to under `rule`; `in_progress` is a push
    /// under way (not yet committed), which comes after every step of the timeline.
    pub fn credited(
        &self,
        rule: CreditRule,
        press: u64,
        in_progress: Option<TimedStep>,
    ) -> Option<TimedStep> {
        let (lo, hi) = match rule {
            CreditRule::Immediate => (press, press),
            CreditRule::DelayWindow { min_ms, max_ms } => {
                (press.saturating_sub(max_ms), press.saturating_sub(min_ms))
            }
        };
        credited_in(self.kept(), in_progress, lo, hi)
    }
}

/// The step on screen for the largest part of `[lo, hi]` (ties: the later); for a window of no
/// length, or one no step overlaps, the step on screen at `hi`. `steps` in order of start, then
/// `in_progress` after them.
fn credited_in(
    steps: &[TimedStep],
    in_progress: Option<TimedStep>,
    lo: u64,
    hi: u64,
) -> Option<TimedStep> {
    // The step on screen at `hi`: the last to start by then.
    let at_hi = || {
        in_progress
            .filter(|s| s.start <= hi)
            .or_else(|| steps.iter().rev().find(|s| s.start <= hi).copied())
    };
    if lo == hi {
        return at_hi();
    }
    let mut best: Option<(u64, TimedStep)> = None;
    let mut consider = |s: TimedStep, until: u64| {
        let overlap = until.min(hi).saturating_sub(s.start.max(lo));
        if overlap > 0 && best.is_none_or(|(b, _)| overlap >= b) {
            best = Some((overlap, s));
        }
    };
    let after = in_progress.map_or(u64::MAX, |s| s.start);
    for (i, &s) in steps.iter().enumerate().take_while(|(_, s)| s.start <= hi) {
        consider(s, steps.get(i + 1).map_or(after, |n| n.start));
    }
    if let Some(s) = in_progress.filter(|s| s.start <= hi) {
        consider(s, u64::MAX);
    }
    best.map(|(_, s)| s).or_else(at_hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::{Action, Cell};

    fn step(index: u64, start: u64) -> TimedStep {
        TimedStep {
            target: StepRef {
                index,
                cell: Cell::new(0, 0),
                action: Action::Right,
            },
            episode: 0,
            step: index as u32,
            start,
        }
    }

    fn timeline(rule: CreditRule, starts: &[u64]) -> Timeline {
        let mut t = Timeline::new(rule);
        for (i, &s) in starts.iter().enumerate() {
            t.push(step(i as u64, s));
        }
        t
    }

    #[test]
    fn rounded_ms_is_rounding_half_away_from_zero_everywhere() {
        let edges = [
            0.0,
            -0.0,
            0.5,
            0.49999999999999994,
            1.5,
            2.5,
            -0.5,
            -0.7,
            -3.5,
            1e-300,
            4_503_599_627_370_495.5,
            4_503_599_627_370_496.0,
            9_007_199_254_740_993.0,
            9.3e18,
            1.9e19,
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        // And a spread of magnitudes and fractions, as step times and delays have.
        let spread = (0..20_000u32).map(|i| {
            let i = f64::from(i);
            (i * 0.37).exp2().min(1e20) * (1.0 + (i * 0.618).fract())
        });
        let halves = (0..2_000u32).map(|i| f64::from(i) + 0.5);
        for x in edges.into_iter().chain(spread).chain(halves) {
            assert_eq!(rounded_ms(x), x.round() as u64, "{x:e}");
        }
    }

    const WINDOW: CreditRule = CreditRule::DelayWindow {
        min_ms: 200,
        max_ms: 1000,
    };

    #[test]
    fn a_late_press_lands_on_the_push_it_judged_under_a_window_and_on_the_next_immediately() {
        // Step 0's push runs 0–1000 ms, step 1's from 1000 ms; the press comes 400 ms after
        // step 0's push ended, while step 1's is under way.
        let t = timeline(WINDOW, &[0]);
        let pushing = Some(step(1, 1000));
        assert_eq!(t.credited(WINDOW, 1400, pushing).unwrap().target.index, 0);
        assert_eq!(
            t.credited(CreditRule::Immediate, 1400, pushing)
                .unwrap()
                .target
                .index,
            1
        );
    }

    #[test]
    fn the_step_on_screen_longest_in_the_window_takes_the_label() {
        // Steps every 250 ms (4 steps/s): the window 1200–2000 before a press at 2200 covers
        // steps 4 (1000–1250: 50 ms), 5, 6, 7 (250 ms each): ties go to the latest, 7.
        let t = timeline(WINDOW, &[0, 250, 500, 750, 1000, 1250, 1500, 1750, 2000]);
        assert_eq!(t.credited(WINDOW, 2200, None).unwrap().target.index, 7);
        // A narrower window inside one step.
        let narrow = CreditRule::DelayWindow {
            min_ms: 960,
            max_ms: 1000,
        };
        assert_eq!(t.credited(narrow, 2200, None).unwrap().target.index, 4);
    }

    #[test]
    fn no_step_before_the_window_means_nothing_to_label() {
        let t = timeline(WINDOW, &[500]);
        assert_eq!(t.credited(WINDOW, 600, None), None, "window ends at 400 ms");
        assert_eq!(t.credited(WINDOW, 700, None).unwrap().target.index, 0);
        assert_eq!(Timeline::new(WINDOW).credited(WINDOW, 5000, None), None);
    }

    #[test]
    fn immediate_is_the_step_on_screen_at_the_press() {
        // Kept as a window would keep them, to ask about earlier presses.
        let t = timeline(WINDOW, &[0, 0, 100, 300]);
        let at = |p| {
            t.credited(CreditRule::Immediate, p, None)
                .map(|s| s.target.index)
        };
        assert_eq!(at(0), Some(1), "two steps at once: the later is on screen");
        assert_eq!(at(150), Some(2));
        assert_eq!(at(300), Some(3));
        assert_eq!(at(99_999), Some(3));
    }

    #[test]
    fn old_steps_leave_the_timeline_only_beyond_the_horizon() {
        let t = timeline(WINDOW, &[0, 500, 1000, 1500, 2500]);
        // Presses come at 2500 ms or later, so no window starts before 1500 ms: step 2 left
        // the screen then, and only steps 3 and 4 may still be credited.
        assert_eq!(t.kept()[0].target.index, 3);
        let t = timeline(CreditRule::Immediate, &[0, 500, 1000]);
        assert_eq!(t.kept().len(), 1);
    }

    #[test]
    fn a_long_timeline_credits_as_a_scan_of_every_step_would() {
        // Hundreds of pushes drop steps a batch at a time; every press, with and without a
        // push under way, must still land where a plain scan of all steps puts it.
        let scan = |starts: &[u64], lo: u64, hi: u64| {
            let mut best: Option<(u64, usize)> = None;
            let mut at_hi = None;
            for (i, &s) in starts.iter().enumerate().filter(|&(_, &s)| s <= hi) {
                at_hi = Some(i);
                let until = starts.get(i + 1).copied().unwrap_or(u64::MAX);
                let overlap = until.min(hi).saturating_sub(s.max(lo));
                if overlap > 0 && best.is_none_or(|(b, _)| overlap >= b) {
                    best = Some((overlap, i));
                }
            }
            best.map(|(_, i)| i).or(at_hi)
        };
        // Uneven steps of 90 to 700 ms, two of them at the same moment.
        let mut starts = vec![0u64];
        for k in 1..300u64 {
            let gap = if k == 150 { 0 } else { 90 + (k * 337) % 611 };
            starts.push(starts[k as usize - 1] + gap);
        }
        for rule in [WINDOW, CreditRule::Immediate] {
            let mut t = Timeline::new(rule);
            for (k, &start) in starts.iter().enumerate() {
                t.push(step(k as u64, start));
                let next = starts.get(k + 1).copied();
                let pushing = next.map(|s| step(k as u64 + 1, s));
                for press in [start, start + 150, start + 1_100] {
                    let (lo, hi) = match rule {
                        CreditRule::Immediate => (press, press),
                        CreditRule::DelayWindow { min_ms, max_ms } => {
                            (press.saturating_sub(max_ms), press.saturating_sub(min_ms))
                        }
                    };
                    let upto = if pushing.is_some() { k + 2 } else { k + 1 };
                    let expected = scan(&starts[..upto], lo, hi).map(|i| i as u64);
                    let got = t.credited(rule, press, pushing).map(|s| s.target.index);
                    assert_eq!(got, expected, "{rule}: step {k}, press {press}");
                }
            }
            assert!(t.steps.len() <= t.kept().len() + DROPPED_BATCH, "{rule}");
            if rule == CreditRule::Immediate {
                assert_eq!(t.steps.len(), 1, "immediate credit holds one step");
            }
        }
    }

    #[test]
    fn rules_parse_and_print_and_bad_ones_are_refused() {
        for text in ["immediate", "delay-window:200-1000", "delay-window:0-0"] {
            assert_eq!(text.parse::<CreditRule>().unwrap().to_string(), text);
        }
        for bad in [
            "later",
            "delay-window",
            "delay-window:1000-200",
            "delay-window:a-b",
            "delay-window:0-60001",
            "immediate:1",
        ] {
            assert!(bad.parse::<CreditRule>().is_err(), "{bad}");
        }
        let toml: CreditRule =
            toml::from_str("kind = \"delay-window\"\nmin-ms = 200\nmax-ms = 1000").unwrap();
        assert_eq!(toml, WINDOW);
    }
}
