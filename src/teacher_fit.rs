//! `teacher-fit`: the simulated human's model ([`HumanModel`]) estimated from recorded
//! sessions, so that a person's habits can be replayed by experiment.
//!
//! The model is the one the simulated human and the credit rule share (docs/credit.md): a
//! person judges a step it watched when the step came on screen (its move's start, its
//! *onset*), agrees with the oracle with probability `correctness`, labels a share
//! `label-rate` of the steps it watched, presses a log-normal delay after the onset, and
//! watches and looks away in exponentially long spells. The estimates:
//!
//! - **label rate**: verdict labels per watched step (a step whose decision was made while
//!   attending), net of undos;
//! - **delay and correctness**, jointly by maximum likelihood over the candidate steps of each
//!   press (the watched steps that came on screen before it, at most [`HORIZON_MS`] and
//!   [`MAX_CANDIDATES`] back): a press is a mixture over which candidate it judged, each
//!   weighted by the log-normal density of its delay from that step's onset and by whether the
//!   press agrees with the oracle's verdict on that step (`correctness`, or `1 − correctness`).
//!   Fitted by EM (accelerated by SQUAREM) from the rule's reading (the credited step) as the
//!   start;
//! - **lapses**: the mean spells of watching and of looking away, from the attention of each
//!   step (whether its decision was made while watching) at its onset. Attention is seen only
//!   at onsets, so a glance away between two onsets leaves no trace and spells read off the
//!   steps come out too long; instead the two-state process (exponential spells, rates
//!   `1/watching` and `1/away`) is fitted by maximum likelihood to the changes between
//!   consecutive onsets, each with the chance the process gives it over the time between them
//!   (`P(watching → watching over Δ) = (b + a·e^{−(a+b)Δ})/(a+b)`, and so on).
//!
//! Each estimate has a 95% percentile bootstrap interval from [`RESAMPLES`] resamples drawn
//! from the named bootstrap stream (seed 0), so the output is byte-identical on every run:
//! watched steps and labels by episode; presses with their share of each candidate held at the
//! fitted values (one M-step per resample); the attention changes of each state and time
//! between onsets (binomially, as drawing them one by one would), each resample refitted.

use crate::feedback::LabelValue;
use crate::human::{DelayModel, HumanModel, Lapses};
use crate::record::reader::{ReadError, SessionReader};
use crate::record::{Event, shown};
use crate::rng::{Stream, StreamRng};
use crate::session::{Applied, Input, StepOutcome};
use crate::task::Grid;
use crate::teacher::{LabelSource, oracle_verdict};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// How far back from a press a step can be the one it judged: far beyond any reaction.
pub const HORIZON_MS: u64 = 10_000;
/// The most recent watched steps a press can be for.
pub const MAX_CANDIDATES: usize = 16;
/// Bootstrap resamples for every interval.
pub const RESAMPLES: usize = 400;
/// EM stops when no parameter moves more than this, or after [`MAX_ITERATIONS`].
const TOLERANCE: f64 = 1e-9;
const MAX_ITERATIONS: usize = 1000;

/// An estimate with its 95% bootstrap interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    pub value: f64,
    pub low: f64,
    pub high: f64,
}

/// The fitted model and what it was fitted from.
#[derive(Debug, Clone, PartialEq)]
pub struct TeacherFit {
    pub sessions: u32,
    pub steps: u64,
    pub watched: u64,
    pub labels: u64,
    /// Labels with no watched step within reach: left out of the delay and correctness fit.
    pub unplaced: u64,
    pub iterations: usize,
    pub label_rate: Estimate,
    pub correctness: Estimate,
    /// The share of labels agreeing with the oracle on the step the recorded rule credited
    /// (not an estimate of the model: where the rule misplaces presses it is lower).
    pub agreement_credited: f64,
    /// The delay's mean and standard deviation, ms.
    pub delay_mean: Estimate,
    pub delay_sd: Estimate,
    /// Mean spell lengths, seconds, and how often attention was seen to change (off, on).
    pub attending_s: Estimate,
    pub away_s: Estimate,
    pub changes: [u64; 2],
}

/// Why sessions cannot be fitted.
#[derive(Debug, thiserror::Error)]
pub enum FitError {
    #[error(transparent)]
    Read(#[from] ReadError),
    #[error(
        "{} has no times (session format {version}): fitting a teacher needs a file recorded by amps-lab with format 1.2 or later",
        shown(.path)
    )]
    NoTimes { path: PathBuf, version: String },
    #[error("{} is damaged: its grid cannot be: {message}", shown(.path))]
    Config { path: PathBuf, message: String },
    #[error("no key labels to fit in these sessions (a person's or the simulated human's presses)")]
    NoLabels,
}

/// A candidate step of a press: the log of the delay from its onset, and whether the press
/// agrees with the oracle on it.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    log_delay: f64,
    agrees: bool,
}

/// A press: its candidates (a range of [`Observer::candidates`]) and the one the recorded rule
/// credited, if it is among them.
#[derive(Debug, Clone, Copy)]
struct Press {
    from: u32,
    to: u32,
    credited: Option<u32>,
}

/// A watched step as a later press can see it.
#[derive(Debug, Clone, Copy)]
struct Watched {
    index: u64,
    start: u64,
    verdict: LabelValue,
}

/// Sessions read event by event into what the fit needs.
#[derive(Debug, Clone, Default)]
pub struct Observer {
    sessions: u32,
    steps: u64,
    grid: Option<Grid>,
    /// The current session's watched steps, oldest first (only those within reach are kept).
    recent: std::collections::VecDeque<Watched>,
    candidates: Vec<Candidate>,
    presses: Vec<Press>,
    /// Watched steps and verdict labels of each episode.
    episodes: Vec<(u32, u32)>,
    /// Consecutive onsets by the time between them (ms): counts of `[from][to]`, 0 watching
    /// and 1 away.
    changes: std::collections::BTreeMap<u64, Counts>,
    /// The current session's latest onset and attention.
    onset: Option<(u64, bool)>,
}

/// Attention at consecutive onsets: `[from][to]`, 0 watching and 1 away.
type Counts = [[u64; 2]; 2];

impl Observer {
    pub fn new() -> Observer {
        Observer::default()
    }

    /// A session on `grid` begins.
    pub fn begin(&mut self, grid: Grid) {
        self.end();
        self.sessions += 1;
        self.grid = Some(grid);
        self.recent.clear();
        self.episodes.push((0, 0));
        self.onset = None;
    }

    /// A committed step, with its time.
    pub fn step(&mut self, out: &StepOutcome) {
        let (Some(grid), Some(time)) = (self.grid, out.time) else {
            return;
        };
        let d = &out.decision;
        self.steps += 1;
        if let Some((before, was)) = self.onset {
            let counts = self.changes.entry(time.start - before).or_default();
            counts[usize::from(!was)][usize::from(!d.situation.attending)] += 1;
        }
        self.onset = Some((time.start, d.situation.attending));
        if d.situation.attending {
            self.episodes.last_mut().expect("begun").0 += 1;
            self.recent.push_back(Watched {
                index: out.index,
                start: time.start,
                verdict: oracle_verdict(grid, d.situation.cell, out.next),
            });
            while self.recent.len() > MAX_CANDIDATES
                || self
                    .recent
                    .front()
                    .is_some_and(|w| w.start + HORIZON_MS < time.start)
            {
                self.recent.pop_front();
            }
        }
        if out.episode_end.is_some() {
            self.episodes.push((0, 0));
        }
    }

    /// An applied input: a key label (with its press time) or its undo; others are not read.
    pub fn input(&mut self, applied: &Applied) {
        match applied.input {
            Input::Label {
                value,
                source: LabelSource::Key,
            } if value.is_verdict() => {
                let Some(pressed) = applied.pressed else {
                    return;
                };
                self.episodes.last_mut().expect("begun").1 += 1;
                let from = self.candidates.len() as u32;
                let mut credited = None;
                for w in &self.recent {
                    if w.start < pressed && pressed - w.start <= HORIZON_MS {
                        if applied.target.is_some_and(|t| t.index == w.index) {
                            credited = Some(self.candidates.len() as u32);
                        }
                        self.candidates.push(Candidate {
                            log_delay: ((pressed - w.start) as f64).ln(),
                            agrees: w.verdict == value,
                        });
                    }
                }
                self.presses.push(Press {
                    from,
                    to: self.candidates.len() as u32,
                    credited,
                });
            }
            Input::LabelUndone => {
                if let Some(p) = self.presses.pop() {
                    self.candidates.truncate(p.from as usize);
                    let labels = &mut self.episodes.last_mut().expect("begun").1;
                    *labels = labels.saturating_sub(1);
                }
            }
            _ => {}
        }
    }

    /// The current session ends.
    pub fn end(&mut self) {
        self.onset = None;
    }

    /// Fit the model to everything observed.
    pub fn fit(mut self) -> Result<TeacherFit, FitError> {
        self.end();
        let placed: Vec<Press> = self
            .presses
            .iter()
            .copied()
            .filter(|p| p.to > p.from)
            .collect();
        if placed.is_empty() {
            return Err(FitError::NoLabels);
        }
        let mut rng = StreamRng::new(0, 0, Stream::Bootstrap);
        let (watched, labels) = self.episodes.iter().fold((0u64, 0u64), |(w, l), e| {
            (w + u64::from(e.0), l + u64::from(e.1))
        });
        let label_rate = interval(
            label_rate(self.episodes.iter()),
            (0..RESAMPLES).map(|_| label_rate(resample(&self.episodes, &mut rng))),
        );
        let credited: Vec<&Press> = self
            .presses
            .iter()
            .filter(|p| p.credited.is_some())
            .collect();
        let agreement_credited = credited
            .iter()
            .filter(|p| self.candidates[p.credited.expect("kept") as usize].agrees)
            .count() as f64
            / credited.len().max(1) as f64;
        let (params, iterations) = em(&self.candidates, &placed);
        let shares = shares(&self.candidates, &placed, params);
        let values = delay_and_correctness(shares.iter());
        let replicates: Vec<[f64; 3]> = (0..RESAMPLES)
            .map(|_| delay_and_correctness(resample(&shares, &mut rng)))
            .collect();
        let with_interval = |i: usize| interval(values[i], replicates.iter().map(|r| r[i]));
        let changes: Vec<(f64, Counts)> = self
            .changes
            .iter()
            .map(|(&dt, &c)| (dt as f64 / 1000.0, c))
            .collect();
        let rates = lapse_rates(&changes, None);
        let replicates: Vec<(f64, f64)> = (0..RESAMPLES)
            .map(|_| {
                let drawn: Vec<(f64, Counts)> = changes
                    .iter()
                    .map(|&(dt, c)| (dt, [redraw(c[0], &mut rng), redraw(c[1], &mut rng)]))
                    .collect();
                lapse_rates(&drawn, Some(rates))
            })
            .collect();
        let seen = |from: usize, to: usize| changes.iter().map(|(_, c)| c[from][to]).sum::<u64>();
        let spell = |rate: f64| if rate > 0.0 { 1.0 / rate } else { 0.0 };
        let attending_s = interval(spell(rates.0), replicates.iter().map(|r| spell(r.0)));
        let away_s = interval(spell(rates.1), replicates.iter().map(|r| spell(r.1)));
        Ok(TeacherFit {
            sessions: self.sessions,
            steps: self.steps,
            watched,
            labels,
            unplaced: (self.presses.len() - placed.len()) as u64,
            iterations,
            label_rate,
            correctness: with_interval(2),
            agreement_credited,
            delay_mean: with_interval(0),
            delay_sd: with_interval(1),
            attending_s,
            away_s,
            changes: [seen(0, 1), seen(1, 0)],
        })
    }
}

/// The log-normal's μ and σ² and the correctness.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Params {
    mu: f64,
    var: f64,
    correctness: f64,
}

/// EM for the mixture over candidates, from the credited steps' delays and agreement (the
/// rule's reading; the latest candidate where the rule credited none of them), accelerated by
/// squared extrapolation (SQUAREM, Varadhan & Roland 2008: two EM steps give a direction and a
/// step length, the extrapolated point is taken only where it is valid and no less likely than
/// the start, and one more EM step from it keeps the iteration stable). Plain EM needed hundreds
/// of steps on a million recorded steps; the fixed point is the same. The count returned is of
/// EM steps.
fn em(candidates: &[Candidate], presses: &[Press]) -> (Params, usize) {
    let n = presses.len() as f64;
    let (mut s1, mut s2, mut agree) = (0.0, 0.0, 0.0);
    for p in presses {
        let c = candidates[p.credited.unwrap_or(p.to - 1) as usize];
        s1 += c.log_delay;
        s2 += c.log_delay * c.log_delay;
        agree += f64::from(u8::from(c.agrees));
    }
    let mu = s1 / n;
    let mut params = Params {
        mu,
        var: (s2 / n - mu * mu).max(1e-6),
        correctness: (agree / n).clamp(0.01, 0.99),
    };
    let steps = std::cell::Cell::new(0);
    let step = |p: Params| {
        steps.set(steps.get() + 1);
        em_step(candidates, presses, p)
    };
    while steps.get() < MAX_ITERATIONS {
        let (first, likelihood) = step(params);
        let (second, _) = step(first);
        let r = first.minus(params);
        let v = second.minus(first).minus(r);
        let alpha = -(r.norm() / v.norm()).max(1.0);
        let jump = params
            .plus(r.scaled(-2.0 * alpha))
            .plus(v.scaled(alpha * alpha));
        let next = match jump.valid().then(|| step(jump)) {
            Some((next, at_jump)) if at_jump >= likelihood => next,
            // Not better than where it started: the two plain steps.
            _ => second,
        };
        let moved = next.minus(params).largest();
        params = next;
        if moved < TOLERANCE || !moved.is_finite() {
            break;
        }
    }
    (params, steps.get().min(MAX_ITERATIONS))
}

impl Params {
    fn minus(self, o: Params) -> Params {
        Params {
            mu: self.mu - o.mu,
            var: self.var - o.var,
            correctness: self.correctness - o.correctness,
        }
    }
    fn plus(self, o: Params) -> Params {
        Params {
            mu: self.mu + o.mu,
            var: self.var + o.var,
            correctness: self.correctness + o.correctness,
        }
    }
    fn scaled(self, k: f64) -> Params {
        Params {
            mu: self.mu * k,
            var: self.var * k,
            correctness: self.correctness * k,
        }
    }
    fn norm(self) -> f64 {
        (self.mu * self.mu + self.var * self.var + self.correctness * self.correctness).sqrt()
    }
    fn largest(self) -> f64 {
        self.mu
            .abs()
            .max(self.var.abs())
            .max(self.correctness.abs())
    }
    /// A point the likelihood is defined at.
    fn valid(self) -> bool {
        self.mu.is_finite() && self.var > 0.0 && 0.0 < self.correctness && self.correctness < 1.0
    }
}

/// Presses per piece of an E-step's work: fixed, so that the sums (added piece by piece in
/// order) are the same on any number of threads.
const PRESSES_PER_PIECE: usize = 4096;

/// One EM step from `p`: the parameters that maximise the expected log-likelihood under each
/// candidate's share at `p`, and the log-likelihood at `p` (up to a constant). The presses in
/// pieces, in parallel.
fn em_step(candidates: &[Candidate], presses: &[Press], p: Params) -> (Params, f64) {
    let n = presses.len() as f64;
    let pieces: Vec<[f64; 4]> = presses
        .par_chunks(PRESSES_PER_PIECE)
        .map(|piece| {
            let mut sums = [0.0; 4];
            sums[3] = for_each_share(candidates, piece, p, |c, share| {
                sums[0] += share * c.log_delay;
                sums[1] += share * c.log_delay * c.log_delay;
                if c.agrees {
                    sums[2] += share;
                }
            });
            sums
        })
        .collect();
    let [s1, s2, agree, likelihood] = pieces.iter().fold([0.0; 4], |mut total, piece| {
        (0..4).for_each(|i| total[i] += piece[i]);
        total
    });
    let mu = s1 / n;
    let next = Params {
        mu,
        var: (s2 / n - mu * mu).max(1e-12),
        correctness: agree / n,
    };
    (next, likelihood - n / 2.0 * p.var.ln())
}

/// Each candidate's share of its press (its posterior probability of being the step judged);
/// returns the log-likelihood of the presses at `p` without the density's `−½·ln var` per press.
fn for_each_share(
    candidates: &[Candidate],
    presses: &[Press],
    p: Params,
    mut f: impl FnMut(Candidate, f64),
) -> f64 {
    let mut weights = [0.0; MAX_CANDIDATES];
    let (right, wrong) = (p.correctness.ln(), (1.0 - p.correctness).ln());
    let mut likelihood = 0.0;
    for press in presses {
        let cs = &candidates[press.from as usize..press.to as usize];
        // Log-densities: the log-normal's (its 1/d included) and the agreement's.
        let mut top = f64::NEG_INFINITY;
        for (w, c) in weights.iter_mut().zip(cs) {
            let z = c.log_delay - p.mu;
            *w = -z * z / (2.0 * p.var) - c.log_delay + if c.agrees { right } else { wrong };
            top = top.max(*w);
        }
        let mut total = 0.0;
        for w in weights.iter_mut().take(cs.len()) {
            *w = (*w - top).exp();
            total += *w;
        }
        likelihood += top + total.ln();
        for (w, c) in weights.iter().zip(cs) {
            f(*c, w / total);
        }
    }
    likelihood
}

/// Each press's expected log delay, squared log delay and agreement at the fitted values.
fn shares(candidates: &[Candidate], presses: &[Press], params: Params) -> Vec<[f64; 3]> {
    let mut out = vec![[0.0; 3]; presses.len()];
    let mut at = 0;
    let mut left = presses.first().map_or(0, |p| p.to - p.from);
    for_each_share(candidates, presses, params, |c, share| {
        while left == 0 {
            at += 1;
            left = presses[at].to - presses[at].from;
        }
        let s = &mut out[at];
        s[0] += share * c.log_delay;
        s[1] += share * c.log_delay * c.log_delay;
        s[2] += share * f64::from(u8::from(c.agrees));
        left -= 1;
    });
    out
}

/// One bootstrap resample of `items` (with replacement, the same size).
fn resample<'a, T>(items: &'a [T], rng: &'a mut StreamRng) -> impl Iterator<Item = &'a T> + 'a {
    let n = u32::try_from(items.len()).unwrap_or(u32::MAX);
    (0..n).map(move |_| &items[rng.below(n) as usize])
}

/// `value` with the 2.5% and 97.5% percentiles of its replicates.
fn interval(value: f64, replicates: impl Iterator<Item = f64>) -> Estimate {
    let mut r: Vec<f64> = replicates.collect();
    r.sort_by(f64::total_cmp);
    let at = |q: f64| r[((q * (r.len() - 1) as f64).round() as usize).min(r.len() - 1)];
    Estimate {
        value,
        low: at(0.025),
        high: at(0.975),
    }
}

/// Verdict labels per watched step over `episodes` (watched steps, labels).
fn label_rate<'a>(episodes: impl Iterator<Item = &'a (u32, u32)>) -> f64 {
    let (w, l) = episodes.fold((0.0, 0.0), |(w, l), e| {
        (w + f64::from(e.0), l + f64::from(e.1))
    });
    l / w.max(1.0)
}

/// The delay's mean and standard deviation and the correctness from presses' expected log
/// delay, squared log delay and agreement ([`shares`]).
fn delay_and_correctness<'a>(presses: impl Iterator<Item = &'a [f64; 3]>) -> [f64; 3] {
    let (mut n, mut s) = (0.0, [0.0; 3]);
    for x in presses {
        n += 1.0;
        (0..3).for_each(|i| s[i] += x[i]);
    }
    let mu = s[0] / n;
    let var = (s[1] / n - mu * mu).max(0.0);
    let mean = (mu + var / 2.0).exp();
    [mean, mean * var.exp_m1().sqrt(), s[2] / n]
}

impl TeacherFit {
    /// The simulated human these estimates describe.
    pub fn model(&self) -> HumanModel {
        HumanModel {
            correctness: round(self.correctness.value, 1000.0),
            label_rate: round(self.label_rate.value.min(1.0), 1000.0),
            delay_ms: DelayModel {
                mean: round(self.delay_mean.value, 1.0),
                sd: round(self.delay_sd.value, 1.0),
            },
            lapses: Lapses {
                attending_s: round(self.attending_s.value.max(0.1), 10.0),
                // Never seen looking away: it does not.
                away_s: if self.changes[0] == 0 {
                    0.0
                } else {
                    round(self.away_s.value, 10.0)
                },
            },
        }
    }

    /// The estimates as people read them, one line each.
    pub fn report(&self) -> String {
        let e = |x: Estimate, digits: usize| {
            format!(
                "{:.digits$}  [{:.digits$}, {:.digits$}]",
                x.value, x.low, x.high
            )
        };
        format!(
            "fitted {} ({} steps, {} watched, {} key labels{}; EM in {} iterations)\n\
             label rate     {}  labels per watched step\n\
             correctness    {}  agreeing with the oracle on the step judged \
             (on the step credited: {:.3})\n\
             delay mean     {} ms  log-normal, from the step's onset\n\
             delay sd       {} ms\n\
             watching       {} s  mean spell ({} looks away seen)\n\
             looking away   {} s  mean spell ({} looks back seen)\n\
             95% bootstrap intervals, {} resamples",
            crate::plural::count(self.sessions, "session"),
            self.steps,
            self.watched,
            self.labels,
            if self.unplaced > 0 {
                format!(", {} with no watched step in reach", self.unplaced)
            } else {
                String::new()
            },
            self.iterations,
            e(self.label_rate, 3),
            e(self.correctness, 3),
            self.agreement_credited,
            e(self.delay_mean, 0),
            e(self.delay_sd, 0),
            e(self.attending_s, 1),
            self.changes[0],
            e(self.away_s, 1),
            self.changes[1],
            RESAMPLES,
        )
    }

    /// The teacher file: the simulated human as `--teacher FILE` reads it, the intervals in
    /// comments, and the same teacher for `--set` on the first line.
    pub fn teacher_toml(&self) -> String {
        let teacher = crate::teacher::Teacher::SimulatedHuman(self.model());
        let table = toml::to_string(&teacher).expect("a teacher is a TOML table");
        let inline = toml::Value::try_from(teacher).expect("a teacher is a TOML value");
        let comments: String = self.report().lines().map(|l| format!("# {l}\n")).collect();
        format!(
            "# A simulated human fitted by amps-lab teacher-fit. Use it with --teacher FILE, or\n\
             # --set 'teacher={inline}'\n\
             {comments}{table}"
        )
    }
}

/// The rates (per second) of looking away and of looking back that make the attention seen at
/// consecutive onsets likeliest, `Δ` seconds apart: coordinate ascent on their logs from
/// `start`, or from the closed form for one `Δ` (the counts' mean; with one `Δ` in the data it
/// is the maximum). `(0, 0)` when attention never changed (it is never seen to look away: the rate of looking away is zero, and then
/// the watching spell's mean is undefined, reported as 0); a rate the data cannot bound stays
/// within e^±12 per second.
fn lapse_rates(changes: &[(f64, Counts)], start: Option<(f64, f64)>) -> (f64, f64) {
    let total = |f: &dyn Fn(&Counts) -> u64| changes.iter().map(|(_, c)| f(c)).sum::<u64>() as f64;
    let (ww, wa, aa, aw) = (
        total(&|c| c[0][0]),
        total(&|c| c[0][1]),
        total(&|c| c[1][1]),
        total(&|c| c[1][0]),
    );
    if wa == 0.0 {
        return (0.0, 0.0);
    }
    let log_likelihood = |x: f64, y: f64| {
        let (a, b) = (x.exp(), y.exp());
        let l = a + b;
        changes
            .iter()
            .map(|&(dt, c)| {
                let e = (-l * dt).exp();
                let term = |n: u64, p: f64| {
                    if n == 0 {
                        0.0
                    } else {
                        n as f64 * p.max(1e-300).ln()
                    }
                };
                term(c[0][0], (b + a * e) / l)
                    + term(c[0][1], a * (1.0 - e) / l)
                    + term(c[1][1], (a + b * e) / l)
                    + term(c[1][0], b * (1.0 - e) / l)
            })
            .sum::<f64>()
    };
    let (mut x, mut y) = match start {
        Some((a, b)) if a > 0.0 && b > 0.0 && changes.len() > 1 => (a.ln(), b.ln()),
        _ => {
            let n = ww + wa + aa + aw;
            let dt = changes
                .iter()
                .map(|(dt, c)| dt * c.iter().flatten().sum::<u64>() as f64)
                .sum::<f64>()
                / n;
            let (stay_w, stay_a) = (ww / (ww + wa), aa / (aa + aw).max(1.0));
            let e = (stay_w + stay_a - 1.0).clamp(1e-6, 1.0 - 1e-6);
            let l = -e.ln() / dt;
            let away_share = ((1.0 - stay_w) / (1.0 - e)).clamp(1e-6, 1.0 - 1e-6);
            ((away_share * l).ln(), ((1.0 - away_share) * l).ln())
        }
    };
    // One time between onsets (a constant speed): the closed form is the maximum.
    if changes.len() == 1 {
        return (x.exp(), y.exp());
    }
    const BOUND: f64 = 12.0;
    for _ in 0..200 {
        let before = (x, y);
        x = golden(|t| log_likelihood(t, y), x - 2.0, x + 2.0).clamp(-BOUND, BOUND);
        y = golden(|t| log_likelihood(x, t), y - 2.0, y + 2.0).clamp(-BOUND, BOUND);
        if (x - before.0).abs().max((y - before.1).abs()) < 1e-9 {
            break;
        }
    }
    (x.exp(), y.exp())
}

/// The maximum of a unimodal `f` on `[lo, hi]` (golden-section search).
fn golden(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    const R: f64 = 0.618_033_988_749_894_9;
    let (mut c, mut d) = (hi - R * (hi - lo), lo + R * (hi - lo));
    let (mut fc, mut fd) = (f(c), f(d));
    while hi - lo > 1e-10 {
        if fc > fd {
            hi = d;
            (d, fd) = (c, fc);
            c = hi - R * (hi - lo);
            fc = f(c);
        } else {
            lo = c;
            (c, fc) = (d, fd);
            d = lo + R * (hi - lo);
            fd = f(d);
        }
    }
    (lo + hi) / 2.0
}

/// A resample of the onsets that followed one state: as many, each going to either state with
/// the share seen (binomially; by the normal approximation where it is close).
fn redraw([first, second]: [u64; 2], rng: &mut StreamRng) -> [u64; 2] {
    let n = first + second;
    let p = second as f64 / n.max(1) as f64;
    let spread = n as f64 * p * (1.0 - p);
    let changed = if spread >= 50.0 {
        (n as f64 * p + spread.sqrt() * crate::human::standard_normal(rng))
            .round()
            .clamp(0.0, n as f64) as u64
    } else {
        (0..n).filter(|_| rng.uniform() < p).count() as u64
    };
    [n - changed, changed]
}

fn round(x: f64, per: f64) -> f64 {
    (x * per).round() / per
}

/// Read `paths` and fit the model to their key labels.
pub fn fit_files(paths: &[PathBuf]) -> Result<TeacherFit, FitError> {
    let mut observer = Observer::new();
    for path in paths {
        observe_file(&mut observer, path)?;
    }
    observer.fit()
}

fn observe_file(observer: &mut Observer, path: &Path) -> Result<(), FitError> {
    let mut reader = SessionReader::open(path)?;
    let header = reader.header();
    let no_times = FitError::NoTimes {
        path: path.into(),
        version: header.version.clone(),
    };
    let config = &header.config;
    let grid = Grid::new(config.grid)
        .map_err(|e| FitError::Config {
            path: path.into(),
            message: e.to_string(),
        })?
        .with_wall_bumps(config.profile.wall_bumps);
    observer.begin(grid);
    while let Some(event) = reader.next_event() {
        match event?.1 {
            Event::Step(out) if out.time.is_none() => return Err(no_times),
            Event::Step(out) => observer.step(&out),
            Event::Input(applied) => observer.input(&applied),
            _ => {}
        }
    }
    observer.end();
    Ok(())
}
