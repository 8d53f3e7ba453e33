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
//!   Fitted from the rule's reading (the credited step), or for many presses from the fit to
//!   some of them, by EM's steps far from the maximum and Newton's near it;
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
//! watched steps and labels by episode; presses, each weighted by a Poisson(1) count, each
//! resample one Newton step from the fit (the linear bootstrap: holding each press's shares of
//! its candidates at the fit and solving the M-step gave intervals a quarter as wide as the
//! estimates' spread); the attention changes of each state and time between onsets
//! (binomially, as drawing them one by one would), each resample refitted. Where every
//! resample lands on the estimate there is no bootstrap to speak of: a correctness fitted to
//! 0 or 1, or a label rate of 1 in every episode, gets the interval of a likelihood-ratio
//! test ([`correctness_at_bound`], [`label_rate_at_bound`]), and a spell of attention never
//! seen to end (no look away, or no look back) is said to be so, with a bound on its mean.

use crate::feedback::LabelValue;
use crate::human::{DelayModel, HumanModel, Lapses};
use crate::policy::{exp_of_nonpositive, lanes};
use crate::record::reader::{ReadError, SessionReader};
use crate::record::{Event, shown};
use crate::rng::{Stream, StreamRng};
use crate::session::{Applied, Input, StepOutcome};
use crate::task::Grid;
use crate::teacher::{LabelSource, oracle_verdict};
use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// How far back from a press a step can be the one it judged: far beyond any reaction.
pub const HORIZON_MS: u64 = 10_000;
/// The most recent watched steps a press can be for.
pub const MAX_CANDIDATES: usize = 16;
/// Bootstrap resamples for every interval.
pub const RESAMPLES: usize = 400;
/// The fit stops when no parameter moves more than this, or after [`MAX_PASSES`].
const TOLERANCE: f64 = 1e-9;
const MAX_PASSES: usize = 1000;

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
    /// Passes over the presses the maximum-likelihood fit took.
    pub iterations: usize,
    pub label_rate: Estimate,
    /// Every watched step was labelled once, in every episode, as in every resample: the label
    /// rate's interval is then by the likelihood ratio ([`label_rate_at_bound`]).
    pub label_rate_at_bound: bool,
    pub correctness: Estimate,
    /// The correctness sits at a bound (0 or 1), where every resample does too: its interval
    /// is then by the likelihood ratio ([`correctness_at_bound`]), not the bootstrap.
    pub correctness_at_bound: bool,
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
    /// Seconds watched, from each onset the person watched to the next onset.
    pub watched_s: f64,
    /// Seconds looked away, likewise.
    pub away_seen_s: f64,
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
                            log_delay: libm::log((pressed - w.start) as f64),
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
        let rate_at_bound = label_rate_at_bound(label_rate, watched);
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
        let maximum = fit_delay_and_correctness(&self.candidates, &placed);
        let (params, iterations) = (maximum.params, maximum.passes);
        let shares = shares(&self.candidates, &placed, params);
        let total = shares.iter().fold([0.0; 3], |mut s, x| {
            (0..3).for_each(|i| s[i] += x[i]);
            s
        });
        let values = delay_and_correctness(shares.len() as f64, total);
        let replicates = delay_and_correctness_resampled(&shares, &maximum);
        let with_interval = |i: usize| interval(values[i], replicates.iter().map(|r| r[i]));
        let at_bound = correctness_at_bound(&self.candidates, &placed, params);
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
        let time_in = |state: usize| {
            let at_onsets = |c: &Counts| (c[state][0] + c[state][1]) as f64;
            changes.iter().map(|(dt, c)| dt * at_onsets(c)).sum()
        };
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
            label_rate: rate_at_bound.unwrap_or(label_rate),
            label_rate_at_bound: rate_at_bound.is_some(),
            correctness: at_bound.unwrap_or_else(|| with_interval(2)),
            correctness_at_bound: at_bound.is_some(),
            agreement_credited,
            delay_mean: with_interval(0),
            delay_sd: with_interval(1),
            attending_s,
            away_s,
            changes: [seen(0, 1), seen(1, 0)],
            watched_s: time_in(0),
            away_seen_s: time_in(1),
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

impl Params {
    fn vector(self) -> Vector3<f64> {
        Vector3::new(self.mu, self.var, self.correctness)
    }

    /// A point the likelihood is defined at.
    fn valid(self) -> bool {
        self.mu.is_finite() && self.var > 0.0 && 0.0 < self.correctness && self.correctness < 1.0
    }
}

/// Maximum likelihood for the mixture over candidates. Each pass over the presses gives the
/// log-likelihood, its gradient and Hessian (the observed information, by Louis's identity
/// from the candidates' shares) and EM's update. Newton's step ([`newton_step`]) is taken
/// where the Hessian is negative definite and the step leads somewhere no less likely; else
/// EM's step, which never lowers the likelihood. Far from the maximum that is EM; near it
/// Newton converges quadratically, where EM crawled linearly (hundreds of passes on a million
/// recorded steps, as the candidates overlap).
///
/// Where it starts: above [`PREFIT_MIN`] presses, at the maximum for every
/// [`PREFIT_STRIDE`]-th press (found the same way), which lies within a few of its standard
/// errors of the full maximum, where Newton's first step already serves; else at the credited
/// steps' delays and agreement (the rule's reading; the latest candidate where the rule
/// credited none), which can be far off, so EM's step comes first. From the rule's reading a
/// million recorded steps took 21 passes, a dozen of them EM's crawl. The count returned is of
/// passes over all the presses.
fn fit_delay_and_correctness(candidates: &[Candidate], presses: &[Press]) -> Maximum {
    if presses.len() >= PREFIT_MIN {
        let every: Vec<Press> = presses.iter().step_by(PREFIT_STRIDE).copied().collect();
        let near = fit_delay_and_correctness(candidates, &every).params;
        return climb(candidates, presses, near, true);
    }
    let n = presses.len() as f64;
    let (mut s1, mut s2, mut agree) = (0.0, 0.0, 0.0);
    for p in presses {
        let c = candidates[p.credited.unwrap_or(p.to - 1) as usize];
        s1 += c.log_delay;
        s2 += c.log_delay * c.log_delay;
        agree += f64::from(u8::from(c.agrees));
    }
    let mu = s1 / n;
    let reading = Params {
        mu,
        var: (s2 / n - mu * mu).max(1e-6),
        correctness: (agree / n).clamp(0.01, 0.99),
    };
    climb(candidates, presses, reading, false)
}

/// Every how many presses the fit that gives a large fit its start takes.
const PREFIT_STRIDE: usize = 64;
/// The fewest presses whose fit starts from a fit to some of them: that one has at least 256.
const PREFIT_MIN: usize = 256 * PREFIT_STRIDE;

/// Where the likelihood's climb ended: the point, the passes over the presses it took, and the
/// likelihood's Hessian there (the observed information, which the intervals need).
struct Maximum {
    params: Params,
    passes: usize,
    hessian: Matrix3<f64>,
}

/// [`fit_delay_and_correctness`]'s climb from `params`, Newton's step tried at once where
/// `near`, else after one EM step.
fn climb(candidates: &[Candidate], presses: &[Press], mut params: Params, near: bool) -> Maximum {
    let mut at = pass(candidates, presses, params);
    let mut passes = 1;
    while passes < MAX_PASSES {
        let newton = (near || passes > 1)
            .then(|| newton_step(params, &at.gradient, &at.hessian))
            .flatten();
        if let Some((moved, next)) = newton {
            if moved < TOLERANCE {
                params = next;
                break;
            }
            let there = pass(candidates, presses, next);
            passes += 1;
            if there.likelihood >= at.likelihood {
                (params, at) = (next, there);
                continue;
            }
        }
        let next = at.em;
        let moved = (next.vector() - params.vector()).amax();
        at = pass(candidates, presses, next);
        passes += 1;
        params = next;
        if moved < TOLERANCE || !moved.is_finite() {
            break;
        }
    }
    // Where Newton's last step moved less than the tolerance, the Hessian is from just
    // before it: the same to that tolerance.
    Maximum {
        params,
        passes,
        hessian: at.hessian,
    }
}

/// Newton's step from `p` and how far it moves a parameter, where the Hessian there is
/// negative definite. Taken in `μ`, `ln σ²` and `logit(correctness)`, where the likelihood is
/// nearer a quadratic than in `σ²` and `correctness` and every step lands on a valid point:
/// the derivatives by the chain rule (`∂/∂ln σ² = σ²·∂/∂σ²`, `∂/∂logit c = c(1−c)·∂/∂c`, the
/// second derivatives with their first-derivative terms).
fn newton_step(
    p: Params,
    gradient: &Vector3<f64>,
    hessian: &Matrix3<f64>,
) -> Option<(f64, Params)> {
    let (v, c) = (p.var, p.correctness);
    let (dv, dc) = (v, c * (1.0 - c));
    let scale = Vector3::new(1.0, dv, dc);
    let mut hessian = hessian.component_mul(&(scale * scale.transpose()));
    hessian[(1, 1)] += v * gradient[1];
    hessian[(2, 2)] += dc * (1.0 - 2.0 * c) * gradient[2];
    let gradient = gradient.component_mul(&scale);
    let step = (-hessian).cholesky()?.solve(&gradient);
    let logit = libm::log(c / (1.0 - c)) + step[2];
    let next = Params {
        mu: p.mu + step[0],
        var: v * libm::exp(step[1]),
        correctness: 1.0 / (1.0 + libm::exp(-logit)),
    };
    let moved = (next.vector() - p.vector()).amax();
    (next.valid() && moved.is_finite()).then_some((moved, next))
}

/// Presses per piece of a pass's work: fixed, so that the sums (added piece by piece in
/// order) are the same on any number of threads.
const PRESSES_PER_PIECE: usize = 4096;

/// One pass over the presses at a point.
struct Pass {
    /// The log-likelihood (up to a constant).
    likelihood: f64,
    /// EM's update: the point maximising the expected log-likelihood under the shares here.
    em: Params,
    gradient: Vector3<f64>,
    hessian: Matrix3<f64>,
}

/// The presses' log-likelihood at `p` with its derivatives and EM's update, the presses in
/// pieces, in parallel. With `w` the candidates' shares of a press and `s`, `H` the score
/// and Hessian of a candidate's own log-likelihood, the press adds `Σ w·s` to the gradient
/// and `Σ w·(H + s·sᵀ) − (Σ w·s)(Σ w·s)ᵀ` to the Hessian (Louis 1982). Both are sums of the
/// press's shared moments of `d = log delay − μ` and of agreement, which is all a candidate
/// adds to; the press's terms follow from them.
fn pass(candidates: &[Candidate], presses: &[Press], p: Params) -> Pass {
    let n = presses.len() as f64;
    let (mu, v, c) = (p.mu, p.var, p.correctness);
    let (v2, v3) = (v * v, v * v * v);
    // A candidate's score in the correctness is `a·(1/c + 1/(1−c)) − 1/(1−c)`, `a` its agreement.
    let (right, wrong) = (1.0 / c, 1.0 / (1.0 - c));
    let both = right + wrong;
    let pieces: Vec<[f64; 13]> = presses
        .par_chunks(PRESSES_PER_PIECE)
        .map(|piece| {
            // EM's sums of d, d² and agreement, the likelihood, the gradient (3), the
            // Hessian's upper triangle (6).
            let mut sums = [0.0; 13];
            sums[3] = for_each_press(candidates, piece, p, |cs, shares| {
                // Σw·d, Σw·d², Σw·d³, Σw·d⁴; Σw·a, Σw·a·d, Σw·a·d².
                let mut m = [0.0; 7];
                for (cand, &w) in cs.iter().zip(shares) {
                    let d = cand.log_delay - mu;
                    let (wd, d2) = (w * d, d * d);
                    m[0] += wd;
                    m[1] += wd * d;
                    m[2] += wd * d2;
                    m[3] += w * d2 * d2;
                    if cand.agrees {
                        m[4] += w;
                        m[5] += wd;
                        m[6] += wd * d;
                    }
                }
                let [d1, d2, d3, d4, a0, a1, a2] = m;
                let g = [d1 / v, (d2 / v - 1.0) / (2.0 * v), a0 * both - wrong];
                // Σw·(H + s·sᵀ): the correctness's own term cancels; it has no cross term
                // in H with μ or σ².
                let mm = [
                    d2 / v2 - 1.0 / v,
                    d3 / (2.0 * v3) - 1.5 * d1 / v2,
                    (both * a1 - wrong * d1) / v,
                    0.75 / v2 - 1.5 * d2 / v3 + d4 / (4.0 * v2 * v2),
                    both * (a2 / v - a0) / (2.0 * v) - wrong * (d2 / v - 1.0) / (2.0 * v),
                    0.0,
                ];
                sums[0] += d1;
                sums[1] += d2;
                sums[2] += a0;
                for i in 0..3 {
                    sums[4 + i] += g[i];
                }
                for (k, (i, j)) in UPPER.into_iter().enumerate() {
                    sums[7 + k] += mm[k] - g[i] * g[j];
                }
            });
            sums
        })
        .collect();
    let t = pieces.iter().fold([0.0; 13], |mut total, piece| {
        (0..13).for_each(|i| total[i] += piece[i]);
        total
    });
    // EM's update: the shares' mean and variance of the log delay, and agreement.
    let (shift, spread) = (t[0] / n, t[1] / n);
    Pass {
        likelihood: t[3] - n / 2.0 * libm::log(v),
        em: Params {
            mu: mu + shift,
            var: (spread - shift * shift).max(1e-12),
            correctness: t[2] / n,
        },
        gradient: Vector3::new(t[4], t[5], t[6]),
        hessian: Matrix3::new(t[7], t[8], t[9], t[8], t[10], t[11], t[9], t[11], t[12]),
    }
}

/// The upper triangle of a symmetric 3 × 3 matrix, in the order [`pass`] sums it.
const UPPER: [(usize, usize); 6] = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];

/// Each press's candidates with their shares (their posterior probabilities of being the step
/// judged); returns the log-likelihood of the presses at `p` without the density's `−½·ln var`
/// per press.
fn for_each_press(
    candidates: &[Candidate],
    presses: &[Press],
    p: Params,
    mut f: impl FnMut(&[Candidate], &[f64]),
) -> f64 {
    let mut weights = [0.0; MAX_CANDIDATES];
    let (right, wrong) = (libm::log(p.correctness), libm::log(1.0 - p.correctness));
    let half_precision = 0.5 / p.var;
    let mut likelihood = 0.0;
    for press in presses {
        let cs = &candidates[press.from as usize..press.to as usize];
        let weights = &mut weights[..cs.len()];
        // Log-densities: the log-normal's (its 1/d included) and the agreement's.
        let mut top = f64::NEG_INFINITY;
        for (w, c) in weights.iter_mut().zip(cs) {
            let z = c.log_delay - p.mu;
            *w = -z * z * half_precision - c.log_delay + if c.agrees { right } else { wrong };
            top = top.max(*w);
        }
        // The learner's four-lane exponential and `libm`'s logarithm: the same on every
        // machine (the system library picks its code by the processor), and the exponentials
        // four at a time (they were a third of the fit). Lanes past the candidates are 0.
        for four in weights.chunks_mut(4) {
            let x = lanes(|i| four.get(i).map_or(0.0, |w| w - top));
            let e = exp_of_nonpositive(x);
            four.iter_mut().zip(e).for_each(|(w, e)| *w = e);
        }
        let total: f64 = weights.iter().sum();
        likelihood += top + libm::log(total);
        weights.iter_mut().for_each(|w| *w /= total);
        f(cs, weights);
    }
    likelihood
}

/// Each press's expected log delay, squared log delay and agreement at the fitted values.
fn shares(candidates: &[Candidate], presses: &[Press], params: Params) -> Vec<[f64; 3]> {
    let mut out = Vec::with_capacity(presses.len());
    for_each_press(candidates, presses, params, |cs, shares| {
        let mut s = [0.0; 3];
        for (c, &w) in cs.iter().zip(shares) {
            s[0] += w * c.log_delay;
            s[1] += w * c.log_delay * c.log_delay;
            s[2] += w * f64::from(u8::from(c.agrees));
        }
        out.push(s);
    });
    out
}

/// One bootstrap resample of `items` (with replacement, the same size).
fn resample<'a, T>(items: &'a [T], rng: &'a mut StreamRng) -> impl Iterator<Item = &'a T> + 'a {
    let n = u32::try_from(items.len()).unwrap_or(u32::MAX);
    (0..n).map(move |_| &items[rng.below(n) as usize])
}

/// The correctness's interval where the fit puts it at a bound: a teacher whose every press
/// agrees with the oracle on one of its candidates fits to 1 (and one that never does to 0),
/// and so does every resample, so the bootstrap's interval has no width and claims certainty
/// that 50 presses cannot give. Instead: the correctnesses whose likelihood, the delay held at
/// its fit, is within the likelihood ratio's 95% point of the bound's. From a bound that ratio
/// is half the time 0 and half χ²₁ (Self & Liang 1987), so the point is χ²₁'s 90%, 2.7055.
/// With the delay held a press's likelihood is linear in the correctness, `c·a + (1 − c)(1 − a)`
/// with `a` its agreeing candidates' share of the delay's density, so a pass gives every `a`
/// and the bound is found by bisection over them.
fn correctness_at_bound(
    candidates: &[Candidate],
    presses: &[Press],
    p: Params,
) -> Option<Estimate> {
    const NEAR: f64 = 1e-6;
    let top = p.correctness > 1.0 - NEAR;
    if !top && p.correctness >= NEAR {
        return None;
    }
    let mut agreeing = Vec::with_capacity(presses.len());
    let even = Params {
        correctness: 0.5,
        ..p
    };
    for_each_press(candidates, presses, even, |cs, shares| {
        let a = cs.iter().zip(shares).filter(|(c, _)| c.agrees);
        agreeing.push(a.map(|(_, w)| w).sum::<f64>());
    });
    let likelihood = |c: f64| -> f64 {
        agreeing
            .iter()
            .map(|a| libm::log(c * a + (1.0 - c) * (1.0 - a)))
            .sum()
    };
    let bound = if top { 1.0 } else { 0.0 };
    let at_bound = likelihood(bound);
    let (mut inside, mut outside) = (bound, 1.0 - bound);
    for _ in 0..50 {
        let mid = 0.5 * (inside + outside);
        if at_bound - likelihood(mid) <= HALF_CRITICAL {
            inside = mid;
        } else {
            outside = mid;
        }
    }
    let (low, high) = if top { (inside, 1.0) } else { (0.0, inside) };
    Some(Estimate {
        value: p.correctness,
        low,
        high,
    })
}

/// The label rate's interval where every watched step of every episode got one label: every
/// resample's rate is then 1 too, and the bootstrap's interval has no width. Instead, the
/// watched steps taken as that many chances to label, each taken: the rates a likelihood-ratio
/// test does not reject from the bound, `n·ln p ≥ −2.7055/2`, as for the correctness.
fn label_rate_at_bound(bootstrap: Estimate, watched: u64) -> Option<Estimate> {
    (bootstrap.value == 1.0 && bootstrap.low == 1.0 && bootstrap.high == 1.0 && watched > 0).then(
        || Estimate {
            value: 1.0,
            low: libm::exp(-HALF_CRITICAL / watched as f64),
            high: 1.0,
        },
    )
}

/// Half of χ²₁'s 90% point: the likelihood ratio's cut for a 95% interval from a bound
/// (Self & Liang 1987).
const HALF_CRITICAL: f64 = 2.705_543_454_095_404 / 2.0;

/// The delay's mean and standard deviation and the correctness in [`RESAMPLES`] Poisson
/// bootstrap resamples (Hanley & MacGibbon 2006; Chamandy et al. 2012) of the presses, from
/// each press's expected log delay, squared log delay and agreement at the maximum
/// ([`shares`]): every press weighted by its own Poisson(1) count, as drawing the presses with
/// replacement weights them by a multinomial count that tends to it, and the resample's
/// estimates one Newton step from the maximum ([`resampled`]). Each resample has its own run
/// of the bootstrap stream, so they are the same on any number of threads; a group of them
/// reads the presses a piece at a time, so a million presses come from memory once per group,
/// not once per resample.
fn delay_and_correctness_resampled(presses: &[[f64; 3]], maximum: &Maximum) -> Vec<[f64; 3]> {
    const PER_GROUP: usize = 25;
    const PIECE: usize = 2048;
    let poisson = PoissonOne::new();
    let runs: Vec<u64> = (1..=RESAMPLES as u64).collect();
    runs.par_chunks(PER_GROUP)
        .flat_map_iter(|group| {
            let mut draws: Vec<PoissonDraws> = group
                .iter()
                .map(|&run| PoissonDraws::new(StreamRng::new(0, run, Stream::Bootstrap)))
                .collect();
            let mut sums = vec![[0.0; 4]; group.len()];
            for piece in presses.chunks(PIECE) {
                for (d, s) in draws.iter_mut().zip(&mut sums) {
                    for x in piece {
                        let k = poisson.draw(d.next());
                        s[0] += k;
                        s[1] += k * x[0];
                        s[2] += k * x[1];
                        s[3] += k * x[2];
                    }
                }
            }
            sums.into_iter().map(|s| resampled(maximum, s))
        })
        .collect()
}

/// A resample's estimates from its presses' weighted count and sums `[n, Σ E log delay,
/// Σ E log delay², Σ E agreement]`: one Newton step from the maximum for the resample's score
/// there, with the full data's observed information, so a resample moves the fit as much as
/// its presses would (to first order; the linear bootstrap, whose spread is the sandwich
/// variance). Solving the M-step with each press's shares of its candidates held at the fit,
/// as this did before, moves a resample by the complete-data information instead, which
/// exceeds the observed by what is unknown of which step a press judged: on 20 sessions at
/// 1 step/s the delay's intervals came out about a quarter as wide as the estimate's spread
/// from one set of sessions to the next asks for (docs/credit.md). Where the maximum's Hessian
/// is not negative definite (a flat likelihood), the M-step still serves.
fn resampled(maximum: &Maximum, s: [f64; 4]) -> [f64; 3] {
    let [n, log_delay, log_delay2, agree] = s;
    let Params {
        mu,
        var,
        correctness: c,
    } = maximum.params;
    // The presses' summed scores (as [`pass`] adds them), from their shares' moments.
    let score = Vector3::new(
        (log_delay - n * mu) / var,
        ((log_delay2 - 2.0 * mu * log_delay + mu * mu * n) / var - n) / (2.0 * var),
        agree * (1.0 / c + 1.0 / (1.0 - c)) - n / (1.0 - c),
    );
    match newton_step(maximum.params, &score, &maximum.hessian) {
        Some((_, p)) => estimates_at(p),
        None => delay_and_correctness(n.max(1.0), [log_delay, log_delay2, agree]),
    }
}

/// 32-bit uniform draws from a stream: each 64-bit draw's high half, then its low half.
struct PoissonDraws {
    rng: StreamRng,
    low: Option<u32>,
}

impl PoissonDraws {
    fn new(rng: StreamRng) -> PoissonDraws {
        PoissonDraws { rng, low: None }
    }

    fn next(&mut self) -> u32 {
        match self.low.take() {
            Some(low) => low,
            None => {
                let u = self.rng.next_u64();
                self.low = Some(u as u32);
                (u >> 32) as u32
            }
        }
    }
}

/// Poisson(1) by inversion of a 32-bit draw `u`: the count of the steps of its distribution
/// function (scaled to 2³²) at or below `u`, to where the tail is below 2⁻³². A guide table
/// (Chen & Asau 1974) by `u`'s top [`GUIDE_BITS`] bits gives the count at once, except in the
/// few slices a step falls within, where the steps are counted.
struct PoissonOne {
    steps: Vec<u32>,
    /// The count at each slice's start, with [`STEP_INSIDE`] where a step falls inside it.
    guide: Vec<u8>,
}

const GUIDE_BITS: u32 = 12;
const STEP_INSIDE: u8 = 0x80;

impl PoissonOne {
    fn new() -> PoissonOne {
        let (mut p, mut total, mut steps) = (libm::exp(-1.0), 0.0, Vec::new());
        for k in 1..=16 {
            total += p;
            // Saturating at 2³² − 1 where the distribution function rounds to 1.
            steps.push((total * 2f64.powi(32)) as u32);
            p /= f64::from(k);
        }
        let width = 1u64 << (32 - GUIDE_BITS);
        let guide = (0..1u64 << GUIDE_BITS)
            .map(|slice| {
                let (start, end) = (slice * width, (slice + 1) * width);
                let below = steps.iter().filter(|&&s| u64::from(s) <= start).count() as u8;
                let inside = steps
                    .iter()
                    .any(|&s| start < u64::from(s) && u64::from(s) < end);
                below | if inside { STEP_INSIDE } else { 0 }
            })
            .collect();
        PoissonOne { steps, guide }
    }

    fn draw(&self, u: u32) -> f64 {
        let entry = self.guide[(u >> (32 - GUIDE_BITS)) as usize];
        let mut k = entry & !STEP_INSIDE;
        if entry & STEP_INSIDE != 0 {
            while self.steps.get(usize::from(k)).is_some_and(|&s| u >= s) {
                k += 1;
            }
        }
        f64::from(k)
    }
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

/// The delay's mean and standard deviation and the correctness from the (weighted) number of
/// presses and the sums of their expected log delay, squared log delay and agreement
/// ([`shares`]).
fn delay_and_correctness(n: f64, s: [f64; 3]) -> [f64; 3] {
    let mu = s[0] / n;
    estimates_at(Params {
        mu,
        var: (s[1] / n - mu * mu).max(0.0),
        correctness: s[2] / n,
    })
}

/// The delay's mean and standard deviation and the correctness at `p`.
fn estimates_at(p: Params) -> [f64; 3] {
    let mean = libm::exp(p.mu + p.var / 2.0);
    [mean, mean * p.var.exp_m1().sqrt(), p.correctness]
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
                // Never seen looking away: it does not. Never seen looking back: the longest
                // spell the fit allows (e¹² s), so it does not come back either.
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
            "fitted {} ({} steps, {} watched, {} key labels{}; maximum likelihood in {} passes)\n\
             label rate     {}  labels per watched step\n\
             correctness    {}  agreeing with the oracle on the step judged \
             (on the step credited: {:.3})\n\
             delay mean     {} ms  log-normal, from the step's onset\n\
             delay sd       {} ms\n\
             {}\n\
             95% bootstrap intervals, {} resamples{}",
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
            self.lapses_report(),
            RESAMPLES,
            self.at_bounds_note(),
        )
    }

    /// The report's last words where an estimate sits at a bound, its interval not the
    /// bootstrap's.
    fn at_bounds_note(&self) -> String {
        let names: Vec<&str> = [
            (self.label_rate_at_bound, "label rate"),
            (self.correctness_at_bound, "correctness"),
        ]
        .into_iter()
        .filter_map(|(at, name)| at.then_some(name))
        .collect();
        match names.len() {
            0 => String::new(),
            n => format!(
                "; {} at {}: the values a likelihood-ratio test does not reject",
                names.join(" and "),
                if n == 1 { "its bound" } else { "their bounds" }
            ),
        }
    }

    /// The two lines on attention. A spell never seen to end has no length to estimate (its
    /// maximum is unbounded, or with no look away at all both read 0): said so, with the
    /// shortest mean spell that seeing no end in that long allows (no event in `T` s bounds a
    /// Poisson rate by `−ln 0.05 / T`, one-sided at 95%).
    fn lapses_report(&self) -> String {
        let e = |x: Estimate| format!("{:.1}  [{:.1}, {:.1}]", x.value, x.low, x.high);
        let never_ended = |what: &str, seconds: f64, state: &str| {
            format!(
                "never seen to {what} in {seconds:.0} s {state}: a mean spell of {:.1} s or more \
                 (95%)",
                seconds / -libm::log(0.05)
            )
        };
        if self.changes[0] == 0 {
            return format!(
                "watching       {}\n\
                 looking away   none seen",
                never_ended("look away", self.watched_s, "watched"),
            );
        }
        let away = if self.changes[1] == 0 {
            never_ended("look back", self.away_seen_s, "away")
        } else {
            format!(
                "{} s  mean spell ({} looks back seen)",
                e(self.away_s),
                self.changes[1]
            )
        };
        format!(
            "watching       {} s  mean spell ({} looks away seen)\n\
             looking away   {away}",
            e(self.attending_s),
            self.changes[0],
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
        let (a, b) = (libm::exp(x), libm::exp(y));
        let l = a + b;
        changes
            .iter()
            .map(|&(dt, c)| {
                let e = libm::exp(-l * dt);
                let term = |n: u64, p: f64| {
                    if n == 0 {
                        0.0
                    } else {
                        n as f64 * libm::log(p.max(1e-300))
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
        Some((a, b)) if a > 0.0 && b > 0.0 && changes.len() > 1 => (libm::log(a), libm::log(b)),
        _ => {
            let n = ww + wa + aa + aw;
            let dt = changes
                .iter()
                .map(|(dt, c)| dt * c.iter().flatten().sum::<u64>() as f64)
                .sum::<f64>()
                / n;
            let (stay_w, stay_a) = (ww / (ww + wa), aa / (aa + aw).max(1.0));
            let e = (stay_w + stay_a - 1.0).clamp(1e-6, 1.0 - 1e-6);
            let l = -libm::log(e) / dt;
            let away_share = ((1.0 - stay_w) / (1.0 - e)).clamp(1e-6, 1.0 - 1e-6);
            (libm::log(away_share * l), libm::log((1.0 - away_share) * l))
        }
    };
    // One time between onsets (a constant speed): the closed form is the maximum.
    if changes.len() == 1 {
        return (libm::exp(x), libm::exp(y));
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
    (libm::exp(x), libm::exp(y))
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Presses of a person reacting 700 ± 300 ms to steps a second apart, right 9 times in 10:
    /// the step judged came on screen at 0, the others every second before and after it, and
    /// a press's candidates are those on screen before it, at most 4 s back (the model).
    fn presses(n: usize) -> (Vec<Candidate>, Vec<Press>) {
        presses_right(n, 0.9)
    }

    /// [`presses`] by a person right with probability `correctness`.
    fn presses_right(n: usize, correctness: f64) -> (Vec<Candidate>, Vec<Press>) {
        let mut rng = StreamRng::new(7, 0, Stream::Human);
        let (mut candidates, mut presses) = (Vec::new(), Vec::new());
        for _ in 0..n {
            let press = (6.45 + 0.41 * crate::human::standard_normal(&mut rng)).exp();
            let right = rng.uniform() < correctness;
            let from = candidates.len() as u32;
            for onset in (-4..=60).map(|k| f64::from(k) * 1000.0) {
                if onset < press && press - onset <= 4000.0 {
                    candidates.push(Candidate {
                        log_delay: (press - onset).ln(),
                        agrees: if onset == 0.0 {
                            right
                        } else {
                            rng.uniform() < 0.5
                        },
                    });
                }
            }
            presses.push(Press {
                from,
                to: candidates.len() as u32,
                credited: None,
            });
        }
        (candidates, presses)
    }

    #[test]
    fn the_gradient_and_hessian_are_the_likelihoods_derivatives() {
        let (candidates, presses) = presses(500);
        let at = Params {
            mu: 6.3,
            var: 0.25,
            correctness: 0.8,
        };
        let here = pass(&candidates, &presses, at);
        let step = [1e-5, 1e-6, 1e-6];
        for i in 0..3 {
            let moved = |h: f64| {
                let mut v = at.vector();
                v[i] += h;
                let moved = Params {
                    mu: v[0],
                    var: v[1],
                    correctness: v[2],
                };
                pass(&candidates, &presses, moved)
            };
            let (up, down) = (moved(step[i]), moved(-step[i]));
            let slope = (up.likelihood - down.likelihood) / (2.0 * step[i]);
            assert!(
                (slope - here.gradient[i]).abs() < 1e-4 * here.gradient[i].abs().max(1.0),
                "∂{i}: {slope} by differences, {} computed",
                here.gradient[i]
            );
            for j in 0..3 {
                let curve = (up.gradient[j] - down.gradient[j]) / (2.0 * step[i]);
                let h = here.hessian[(i, j)];
                assert!(
                    (curve - h).abs() < 1e-4 * h.abs().max(1.0),
                    "∂{i}∂{j}: {curve} by differences, {h} computed"
                );
            }
        }
    }

    #[test]
    fn the_fit_is_the_maximum_plain_em_climbs_to() {
        let (candidates, presses) = presses(2000);
        let Maximum {
            params: fitted,
            passes,
            ..
        } = fit_delay_and_correctness(&candidates, &presses);
        assert!(passes < 30, "{passes} passes");
        // EM's fixed point: its step from the fit goes nowhere, and the slope there is flat.
        let at = pass(&candidates, &presses, fitted);
        let gap = (at.em.vector() - fitted.vector()).amax();
        assert!(gap < 1e-9, "EM moves {gap} from {fitted:?}");
        assert!(at.gradient.amax() < 1e-5, "{}", at.gradient);
        // Plain EM from far away climbs towards it and never above it.
        let mut em = Params {
            mu: 6.0,
            var: 1.0,
            correctness: 0.5,
        };
        for _ in 0..200 {
            em = pass(&candidates, &presses, em).em;
        }
        let there = pass(&candidates, &presses, em);
        let rounding = 1e-12 * at.likelihood.abs();
        assert!(
            there.likelihood <= at.likelihood + rounding,
            "{em:?} above {fitted:?}"
        );
        assert!(
            (em.vector() - fitted.vector()).amax() < 1e-3,
            "{em:?} {fitted:?}"
        );
        // The person's own parameters, within what 2,000 presses can tell.
        assert!((fitted.correctness - 0.9).abs() < 0.03, "{fitted:?}");
        assert!((fitted.mu - 6.45).abs() < 0.05, "{fitted:?}");
    }

    /// Many presses start from the fit to some of them: the same maximum as the climb from
    /// far away, in a few passes.
    #[test]
    fn a_large_fit_starts_near_its_maximum() {
        let (candidates, presses) = presses(PREFIT_MIN + 1000);
        let Maximum {
            params: fitted,
            passes,
            ..
        } = fit_delay_and_correctness(&candidates, &presses);
        let far = Params {
            mu: 6.0,
            var: 1.0,
            correctness: 0.5,
        };
        let Maximum {
            params: climbed,
            passes: climb_passes,
            ..
        } = climb(&candidates, &presses, far, false);
        assert!(
            passes <= 5 && passes < climb_passes,
            "{passes} against {climb_passes}"
        );
        let gap = (fitted.vector() - climbed.vector()).amax();
        assert!(gap < 1e-8, "{fitted:?} against {climbed:?}");
        let at = pass(&candidates, &presses, fitted);
        assert!((at.em.vector() - fitted.vector()).amax() < 1e-9);
    }

    /// A resample that weighs every press once is the data: its score at the maximum is
    /// flat, so its Newton step gives the fit back; weighing half the presses twice moves it.
    #[test]
    fn a_resample_of_the_data_itself_gives_back_the_fit() {
        let (candidates, presses) = presses(2000);
        let maximum = fit_delay_and_correctness(&candidates, &presses);
        let shares = shares(&candidates, &presses, maximum.params);
        let sums = |weight: &dyn Fn(usize) -> f64| {
            shares.iter().enumerate().fold([0.0; 4], |s, (i, x)| {
                let k = weight(i);
                [s[0] + k, s[1] + k * x[0], s[2] + k * x[1], s[3] + k * x[2]]
            })
        };
        let fit = estimates_at(maximum.params);
        let itself = resampled(&maximum, sums(&|_| 1.0));
        for (a, b) in itself.iter().zip(fit) {
            assert!((a - b).abs() < 1e-6 * b, "{itself:?} against {fit:?}");
        }
        let moved = resampled(&maximum, sums(&|i| if i < 1000 { 2.0 } else { 0.0 }));
        assert!(
            (moved[0] - fit[0]).abs() > 1e-3,
            "{moved:?} against {fit:?}"
        );
    }

    /// A person never wrong fits to a correctness of 1, as does every resample; the interval
    /// says how much less than 1 the presses allow instead, fewer presses allowing more.
    #[test]
    fn a_correctness_at_its_bound_has_an_interval_that_can_reach_below_it() {
        let mut lows = Vec::new();
        for n in [100, 2000] {
            let (candidates, presses) = presses_right(n, 1.0);
            let fitted = fit_delay_and_correctness(&candidates, &presses).params;
            assert!(fitted.correctness > 1.0 - 1e-6, "{fitted:?}");
            let e = correctness_at_bound(&candidates, &presses, fitted).expect("at its bound");
            assert_eq!(e.high, 1.0);
            // A binomial's one-sided bound with no failures in n is about 1 − 1.35/n by the
            // likelihood ratio; not knowing which candidate each press judged widens it.
            assert!(
                e.low < 1.0 - 1.35 / n as f64 && e.low > 1.0 - 20.0 / n as f64,
                "{n}: {e:?}"
            );
            lows.push(e.low);
        }
        assert!(lows[0] < lows[1], "{lows:?}");
        // Inside its bounds the bootstrap serves.
        let (candidates, presses) = presses(500);
        let fitted = fit_delay_and_correctness(&candidates, &presses).params;
        assert!(correctness_at_bound(&candidates, &presses, fitted).is_none());
    }

    /// A label rate whose every resample is 1 gets the likelihood ratio's interval; one
    /// whose resamples differ keeps the bootstrap's.
    #[test]
    fn a_label_rate_at_its_bound_has_an_interval_that_reaches_below_it() {
        let all = Estimate {
            value: 1.0,
            low: 1.0,
            high: 1.0,
        };
        for n in [20, 1000] {
            let e = label_rate_at_bound(all, n).expect("at its bound");
            // No step of n unlabelled: n·ln p ≥ −1.3528, so p ≥ 1 − 1.35/n or so.
            let least = 1.0 - 1.352_771_727 / n as f64;
            assert!((e.low - least).abs() < 2.0 / (n * n) as f64, "{n}: {e:?}");
            assert_eq!((e.value, e.high), (1.0, 1.0));
        }
        let spread = Estimate { low: 0.98, ..all };
        assert_eq!(label_rate_at_bound(spread, 1000), None);
        let below = Estimate {
            value: 0.5,
            low: 0.5,
            high: 0.5,
        };
        assert_eq!(label_rate_at_bound(below, 1000), None);
        assert_eq!(label_rate_at_bound(all, 0), None);
        let fit = |rate, correctness| TeacherFit {
            label_rate_at_bound: rate,
            correctness_at_bound: correctness,
            ..example_fit()
        };
        let note = |f: TeacherFit| f.at_bounds_note();
        assert_eq!(note(fit(false, false)), "");
        assert!(note(fit(true, false)).starts_with("; label rate at its bound"));
        assert!(note(fit(true, true)).starts_with("; label rate and correctness at their bounds"));
    }

    fn example_fit() -> TeacherFit {
        let e = Estimate {
            value: 1.0,
            low: 1.0,
            high: 1.0,
        };
        TeacherFit {
            sessions: 1,
            steps: 10,
            watched: 10,
            labels: 10,
            unplaced: 0,
            iterations: 1,
            label_rate: e,
            label_rate_at_bound: false,
            correctness: e,
            correctness_at_bound: false,
            agreement_credited: 1.0,
            delay_mean: e,
            delay_sd: e,
            attending_s: e,
            away_s: e,
            changes: [0, 0],
            watched_s: 10.0,
            away_seen_s: 0.0,
        }
    }

    /// Poisson(1): P(0) = P(1) = e⁻¹, P(2) = e⁻¹/2, mean and variance 1.
    #[test]
    fn poisson_weights_have_the_distribution_of_a_poisson_one() {
        let poisson = PoissonOne::new();
        let n = 400_000;
        let mut uniform = PoissonDraws::new(StreamRng::new(3, 0, Stream::Bootstrap));
        let draws: Vec<f64> = (0..n).map(|_| poisson.draw(uniform.next())).collect();
        let share = |k: f64| draws.iter().filter(|&&d| d == k).count() as f64 / n as f64;
        let e = (-1.0f64).exp();
        for (k, p) in [(0.0, e), (1.0, e), (2.0, e / 2.0), (3.0, e / 6.0)] {
            assert!(
                (share(k) - p).abs() < 0.003,
                "P({k}) {} against {p}",
                share(k)
            );
        }
        let mean = draws.iter().sum::<f64>() / n as f64;
        let var = draws.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(
            (mean - 1.0).abs() < 0.005 && (var - 1.0).abs() < 0.01,
            "{mean} {var}"
        );
        assert!(draws.iter().any(|&d| d >= 7.0), "the tail is drawn");
        // The guide table counts the steps at or below every draw, at each step and beside it.
        let counted = |u: u32| poisson.steps.iter().filter(|&&s| s <= u).count() as f64;
        for &s in &poisson.steps {
            for u in [s.saturating_sub(1), s, s.saturating_add(1)] {
                assert_eq!(poisson.draw(u), counted(u), "at {u}");
            }
        }
        for u in (0..=u32::MAX).step_by(65_537) {
            assert_eq!(poisson.draw(u), counted(u), "at {u}");
        }
    }
}
