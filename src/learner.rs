//! The learner: tabular Q, the feedback memory, and how one action is chosen — Boltzmann (or
//! the published code's ε-mix), policy shaping, the AMPS restriction, and the Best Action /
//! Similarity boost — with every intermediate kept so the operator can see the decision.

use crate::feedback::FeedbackMemory;
use crate::policy::{Probs, Weights, boltzmann, max_over, reweight, uniform};
use crate::profile::{
    BestActionRule, BoostApply, Exploration, Profile, QTarget, Selection, SimilarityRule,
    Unexplored,
};
use crate::rng::RunStreams;
use crate::task::{Action, ActionSet, Cell, Grid};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// The algorithms that can be run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Algorithm {
    /// Q-learning alone: no teacher.
    QLearning,
    /// Q-learning with policy shaping: labels, no attention logic.
    PolicyShaping,
    /// Attention-modified policy shaping.
    Amps,
    /// AMPS + the action with the most positive feedback overall, in unexplored cells.
    BestAction,
    /// AMPS + the action with the most positive feedback in similar cells.
    Similarity,
}

impl Algorithm {
    pub const ALL: [Algorithm; 5] = [
        Algorithm::QLearning,
        Algorithm::PolicyShaping,
        Algorithm::Amps,
        Algorithm::BestAction,
        Algorithm::Similarity,
    ];

    pub const fn as_str(self) -> &'static str {
        match self {
            Algorithm::QLearning => "q-learning",
            Algorithm::PolicyShaping => "policy-shaping",
            Algorithm::Amps => "amps",
            Algorithm::BestAction => "best-action",
            Algorithm::Similarity => "similarity",
        }
    }

    /// The paper's name for display.
    pub const fn title(self) -> &'static str {
        match self {
            Algorithm::QLearning => "Q-learning",
            Algorithm::PolicyShaping => "Policy shaping",
            Algorithm::Amps => "AMPS",
            Algorithm::BestAction => "Best Action",
            Algorithm::Similarity => "Similarity",
        }
    }

    /// Whether the teacher's attention changes how actions are chosen.
    pub const fn uses_attention(self) -> bool {
        matches!(
            self,
            Algorithm::Amps | Algorithm::BestAction | Algorithm::Similarity
        )
    }

    pub const fn uses_labels(self) -> bool {
        !matches!(self, Algorithm::QLearning)
    }
}

impl fmt::Display for Algorithm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for Algorithm {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL.into_iter().find(|a| a.as_str() == s).ok_or_else(|| {
            format!("unknown algorithm '{s}' (expected one of: q-learning, policy-shaping, amps, best-action, similarity)")
        })
    }
}

/// Which branch of the published code's ε-mix was taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ExploreBranch {
    Uniform,
    Softmax,
}

/// The AMPS rule considered for this step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Rule {
    /// No attention logic (baselines).
    #[default]
    Plain,
    /// Attending, coin says explore: avoid what the teacher has already seen here.
    Explore,
    /// Attending, coin says exploit: keep to what the teacher called good here.
    Exploit,
    /// Not attending: keep to what the teacher called good here.
    GoodOnly,
}

/// Which extension boosted an action.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BoostSource {
    BestAction,
    Similarity,
}

/// A Best Action / Similarity boost and why it was given.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Boost {
    pub source: BoostSource,
    pub action: Action,
    pub factor: f64,
    /// The +1 labels behind the choice (`paper`), or the δ of the pair the scan found.
    pub support: i64,
    /// The cell the `seed-code` scan stopped at.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub from_cell: Option<Cell>,
    /// False when the restriction had masked the boosted action, so the boost changed nothing.
    pub effective: bool,
}

/// Everything that went into one choice of action.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Decision {
    /// 0-based episode.
    pub episode: u32,
    /// 0-based step within the episode.
    pub step: u32,
    pub cell: Cell,
    pub attending: bool,
    pub available: ActionSet,
    pub tau: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub explore: Option<ExploreBranch>,
    /// The base distribution: Boltzmann (or the ε-mix).
    #[serde(with = "as_probs")]
    pub pr_q: Weights,
    /// The policy-shaping factor, when it is applied.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pr_c: Option<Probs>,
    /// `Pr_q · Pr_c` (equal to `pr_q` when shaping is off).
    #[serde(with = "as_probs")]
    pub shaped: Weights,
    pub rule: Rule,
    /// Actions the AMPS restriction removed.
    pub masked: ActionSet,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub boost: Option<Boost>,
    /// The distribution the action came from (argmax profiles: the largest entry).
    #[serde(with = "as_probs")]
    pub final_probs: Weights,
    pub chosen: Action,
}

/// Distributions are recorded as probabilities; read back, they are already normalised.
mod as_probs {
    use crate::policy::{Probs, Weights};
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(w: &Weights, s: S) -> Result<S::Ok, S::Error> {
        w.probs().serialize(s)
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Weights, D::Error> {
        Probs::deserialize(d).map(Weights::normalised)
    }
}

/// Q values and feedback of one run, and the choice rule.
#[derive(Debug, Clone)]
pub struct Learner {
    grid: Grid,
    profile: Profile,
    algorithm: Algorithm,
    /// Q per cell (row-major), one entry per action.
    q: Vec<Probs>,
    /// The available actions per cell, looked up rather than recomputed on the hot path.
    available: Vec<ActionSet>,
    memory: FeedbackMemory,
    /// `ln(boost)`, for the log-space fallback of a boosted step.
    log_boost: f64,
}

impl Learner {
    pub fn new(grid: Grid, profile: Profile, algorithm: Algorithm) -> Self {
        let scans = profile.best_action == BestActionRule::FirstPositiveCell
            || profile.similarity == SimilarityRule::SeedCodeWalls;
        let memory = FeedbackMemory::new(
            grid,
            profile.c,
            profile.features,
            profile.similarity,
            profile.radius,
            scans,
        );
        Learner {
            grid,
            algorithm,
            q: vec![[0.0; 4]; grid.cells()],
            available: (0..grid.cells())
                .map(|i| grid.available(grid.cell(i)))
                .collect(),
            memory,
            log_boost: libm::log(profile.boost),
            profile,
        }
    }

    pub fn grid(&self) -> Grid {
        self.grid
    }
    pub fn profile(&self) -> &Profile {
        &self.profile
    }
    pub fn algorithm(&self) -> Algorithm {
        self.algorithm
    }
    pub fn memory(&self) -> &FeedbackMemory {
        &self.memory
    }
    pub fn memory_mut(&mut self) -> &mut FeedbackMemory {
        &mut self.memory
    }

    /// The four Q values of a cell (0 for unavailable actions, which are never updated).
    pub fn q_row(&self, cell: Cell) -> Probs {
        self.q[self.grid.index(cell)]
    }

    /// The available action with the largest Q (lowest index on ties), for overlays.
    pub fn greedy(&self, cell: Cell) -> Option<Action> {
        let q = self.q_row(cell);
        self.grid
            .available(cell)
            .iter()
            .fold(None, |best: Option<Action>, a| match best {
                Some(b) if q[b.index()] >= q[a.index()] => Some(b),
                _ => Some(a),
            })
    }

    /// Choose an action in `cell`.
    pub fn decide(
        &self,
        episode: u32,
        step: u32,
        cell: Cell,
        attending: bool,
        tau: f64,
        rng: &mut RunStreams,
    ) -> Decision {
        let mut d = Decision::default();
        self.decide_into(&mut d, episode, step, cell, attending, tau, rng);
        d
    }

    /// [`Learner::decide`] writing into `out` (the step loop's own slot: nothing is copied).
    #[allow(clippy::too_many_arguments)]
    pub fn decide_into(
        &self,
        out: &mut Decision,
        episode: u32,
        step: u32,
        cell: Cell,
        attending: bool,
        tau: f64,
        rng: &mut RunStreams,
    ) {
        let p = &self.profile;
        let ci = self.grid.index(cell);
        let available = self.available[ci];
        let q = &self.q[ci];

        let (pr_q, explore) = match p.exploration {
            Exploration::Boltzmann => (boltzmann(q, tau, available), None),
            Exploration::EpsilonSoftmax { epsilon } => {
                if rng.explore.uniform() < epsilon {
                    (uniform(available), Some(ExploreBranch::Uniform))
                } else {
                    (boltzmann(q, tau, available), Some(ExploreBranch::Softmax))
                }
            }
        };

        let feedback = self.memory.cell(cell);
        let seen = feedback.seen.intersect(available);
        let shaping = p.shaping && self.algorithm.uses_labels();
        // With no labels in the cell every Pr_c is ½ and shaping changes nothing.
        let shaped = if shaping && !seen.is_empty() {
            reweight(&pr_q, &feedback.pr_c, &feedback.log_pr_c, available)
        } else {
            pr_q
        };

        let good = feedback.good;
        let (rule, allowed) = if !self.algorithm.uses_attention() {
            (Rule::Plain, available)
        } else if attending {
            if rng.coin.coin() {
                (
                    Rule::Exploit,
                    if good.is_empty() { available } else { good },
                )
            } else {
                let restricts = !seen.is_empty() && !seen.is_superset(available);
                (
                    Rule::Explore,
                    if restricts {
                        available.minus(seen)
                    } else {
                        available
                    },
                )
            }
        } else {
            (
                Rule::GoodOnly,
                if good.is_empty() { available } else { good },
            )
        };

        let boost = if attending {
            None
        } else {
            self.boost_target(cell, available, seen, good)
        };
        let revive = p.boost_apply == BoostApply::ReviveFromUnmasked;
        let mut support = allowed;
        let mut weights = [1.0; 4];
        let mut log_weights = [0.0; 4];
        let boost = boost.map(|mut b| {
            if revive {
                support = support.with(b.action);
            }
            b.effective = support.contains(b.action);
            weights[b.action.index()] = b.factor;
            log_weights[b.action.index()] = self.log_boost;
            b
        });
        let final_probs = if support == available && boost.is_none() {
            shaped
        } else {
            reweight(&shaped, &weights, &log_weights, support)
        };

        // From the weights themselves: no normalisation on the step's critical path.
        let chosen = match p.selection {
            Selection::Sample => sample(
                &final_probs.w,
                support,
                rng.policy.uniform() * final_probs.total,
            ),
            Selection::Argmax => argmax_random_ties(&final_probs.w, support, &mut rng.policy),
        };

        out.episode = episode;
        out.step = step;
        out.cell = cell;
        out.attending = attending;
        out.available = available;
        out.tau = tau;
        out.explore = explore;
        out.pr_q = pr_q;
        out.pr_c = shaping.then_some(feedback.pr_c);
        out.shaped = shaped;
        out.rule = rule;
        out.masked = available.minus(allowed);
        out.boost = boost;
        out.final_probs = final_probs;
        out.chosen = chosen;
    }

    fn boost_target(
        &self,
        cell: Cell,
        available: ActionSet,
        seen: ActionSet,
        good: ActionSet,
    ) -> Option<Boost> {
        let p = &self.profile;
        let unexplored = match p.unexplored {
            Unexplored::NoPositiveFeedback => good.is_empty(),
            Unexplored::NoFeedback => seen.is_empty(),
            Unexplored::Always => true,
        };
        if !unexplored {
            return None;
        }
        let m = &self.memory;
        let (source, evidence) = match self.algorithm {
            Algorithm::BestAction => (
                BoostSource::BestAction,
                match p.best_action {
                    BestActionRule::MostPositive => m.most_positive_overall(available),
                    BestActionRule::FirstPositiveCell => m.first_positive_cell(available),
                },
            ),
            Algorithm::Similarity => (
                BoostSource::Similarity,
                match p.similarity {
                    SimilarityRule::Hamming => m.most_positive_among_similar(cell, available),
                    SimilarityRule::SeedCodeWalls => m.first_positive_similar_cell(cell, available),
                },
            ),
            _ => return None,
        };
        evidence.map(|e| Boost {
            source,
            action: e.action,
            factor: p.boost,
            support: e.support,
            from_cell: e.from_cell,
            effective: true,
        })
    }

    /// The Q-learning update after taking `action` in `cell` and landing in `next` with
    /// `reward`. Returns `(Q before, Q after)`.
    pub fn update(&mut self, cell: Cell, action: Action, next: Cell, reward: f64) -> (f64, f64) {
        let target = if next == self.grid.goal() {
            reward
        } else {
            let ni = self.grid.index(next);
            let best = max_over(&self.q[ni], self.available[ni]);
            // The published code maximises over all four entries: the unavailable ones are 0.
            let best = match self.profile.q_target {
                QTarget::AllEntries if self.available[ni] != ActionSet::ALL => best.max(0.0),
                _ => best,
            };
            reward + self.profile.gamma * best
        };
        let entry = &mut self.q[self.grid.index(cell)][action.index()];
        let before = *entry;
        let after = before + self.profile.alpha * (target - before);
        *entry = after;
        (before, after)
    }
}

/// Inverse-CDF sampling in index order: the first action whose cumulative weight exceeds
/// `threshold` (a uniform draw scaled to the weights' total). The weights are 0 outside
/// `support`.
///
/// Branch-free: the index is the number of cumulative sums at or below the threshold, so
/// the step does not stall on a mispredicted branch per action.
#[inline]
fn sample(w: &Probs, support: ActionSet, threshold: f64) -> Action {
    let c0 = w[0];
    let c1 = c0 + w[1];
    let c2 = c1 + w[2];
    let i =
        usize::from(threshold >= c0) + usize::from(threshold >= c1) + usize::from(threshold >= c2);
    if w[i] > 0.0 {
        return Action::from_index(i);
    }
    // Rounding left the total a hair under the threshold: the last action with mass takes
    // the rest.
    (0..4)
        .rev()
        .find(|&k| w[k] > 0.0)
        .map(Action::from_index)
        .or_else(|| support.iter().next())
        .expect("the support is never empty")
}

/// The largest entry over `support`; exact ties broken uniformly with the policy stream.
fn argmax_random_ties(p: &Probs, support: ActionSet, rng: &mut crate::rng::StreamRng) -> Action {
    let max = support
        .iter()
        .map(|a| p[a.index()])
        .fold(f64::NEG_INFINITY, f64::max);
    let ties = ActionSet(
        support
            .iter()
            .filter(|a| p[a.index()] == max)
            .fold(0, |m, a| m | 1 << a.index()),
    );
    match ties.len() {
        0 => support.iter().next().expect("the support is never empty"),
        1 => ties.iter().next().expect("one tie"),
        k => ties
            .iter()
            .nth(rng.below(k) as usize)
            .expect("index below the tie count"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::feedback::LabelValue;

    fn learner(profile: Profile, algorithm: Algorithm) -> Learner {
        Learner::new(Grid::new(7).unwrap(), profile, algorithm)
    }

    #[test]
    fn the_q_update_follows_the_formula() {
        let mut l = learner(Profile::paper(), Algorithm::Amps);
        let (b, a) = l.update(Cell::new(0, 0), Action::Right, Cell::new(0, 1), -1.0);
        assert_eq!((b, a), (0.0, -0.1));
        // Entering the goal does not bootstrap.
        let (_, a) = l.update(Cell::new(6, 5), Action::Right, Cell::new(6, 6), 10.0);
        assert!((a - 1.0).abs() < 1e-12);
        // `paper` maximises over available next actions only: at (0,1) all are 0 except none
        // updated, so max = 0; make them negative and compare with seed-code's zeros.
        let mut p = learner(Profile::paper(), Algorithm::Amps);
        let mut s = learner(Profile::seed_code(), Algorithm::Amps);
        for l in [&mut p, &mut s] {
            for a in [Action::Down, Action::Right] {
                l.update(Cell::new(0, 0), a, Cell::new(1, 1), -1.0);
            }
        }
        // Next cell (0,0) has Q(down) = Q(right) = −0.19 and no Up/Left.
        let (_, qp) = p.update(Cell::new(1, 0), Action::Up, Cell::new(0, 0), -1.0);
        let (_, qs) = s.update(Cell::new(1, 0), Action::Up, Cell::new(0, 0), -1.0);
        assert!(
            qp < qs,
            "paper bootstraps from −0.19, seed-code from 0: {qp} vs {qs}"
        );
        assert!((qs - -0.1).abs() < 1e-12);
    }

    #[test]
    fn exploiting_keeps_to_good_actions_and_exploring_avoids_seen_ones() {
        let mut l = learner(Profile::paper(), Algorithm::Amps);
        let s = Cell::new(3, 3);
        l.memory_mut().record(s, Action::Down, LabelValue::Good);
        l.memory_mut().record(s, Action::Up, LabelValue::Bad);
        let mut rng = RunStreams::new(9, 0);
        let (mut explore, mut exploit) = (0, 0);
        for _ in 0..200 {
            let d = l.decide(0, 0, s, true, 0.5, &mut rng);
            match d.rule {
                Rule::Exploit => {
                    exploit += 1;
                    assert_eq!(d.chosen, Action::Down);
                    assert_eq!(
                        d.masked,
                        ActionSet::ALL.minus(ActionSet::EMPTY.with(Action::Down))
                    );
                }
                Rule::Explore => {
                    explore += 1;
                    assert!(matches!(d.chosen, Action::Left | Action::Right), "{d:?}");
                }
                r => panic!("unexpected rule {r:?}"),
            }
            assert!((d.final_probs.probs().iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
        assert!(
            explore > 60 && exploit > 60,
            "a fair coin: {explore}/{exploit}"
        );
        // Unattended: only good actions.
        let d = l.decide(0, 0, s, false, 0.5, &mut rng);
        assert_eq!((d.rule, d.chosen), (Rule::GoodOnly, Action::Down));
    }

    #[test]
    fn best_action_boosts_by_half_in_unexplored_cells_only() {
        let mut l = learner(Profile::paper(), Algorithm::BestAction);
        l.memory_mut()
            .record(Cell::new(1, 1), Action::Right, LabelValue::Good);
        let mut rng = RunStreams::new(1, 0);
        let d = l.decide(0, 0, Cell::new(4, 4), false, 0.5, &mut rng);
        let b = d.boost.unwrap();
        assert_eq!(
            (b.source, b.action, b.support),
            (BoostSource::BestAction, Action::Right, 1)
        );
        // Q all zero: uniform 1/4, Right scaled by 1.5 → 1.5/4.5.
        assert!((d.final_probs.probs()[Action::Right.index()] - 1.5 / 4.5).abs() < 1e-12);
        assert!((d.final_probs.probs()[Action::Up.index()] - 1.0 / 4.5).abs() < 1e-12);
        // Attending: no boost. An explored cell (has A_good): no boost.
        assert!(
            l.decide(0, 0, Cell::new(4, 4), true, 0.5, &mut rng)
                .boost
                .is_none()
        );
        assert!(
            l.decide(0, 0, Cell::new(1, 1), false, 0.5, &mut rng)
                .boost
                .is_none()
        );
        // AMPS never boosts.
        let mut a = learner(Profile::paper(), Algorithm::Amps);
        a.memory_mut()
            .record(Cell::new(1, 1), Action::Right, LabelValue::Good);
        assert!(
            a.decide(0, 0, Cell::new(4, 4), false, 0.5, &mut rng)
                .boost
                .is_none()
        );
    }

    #[test]
    fn seed_code_boost_can_revive_a_masked_action() {
        let mut l = learner(Profile::seed_code(), Algorithm::BestAction);
        let s = Cell::new(3, 3);
        // (0,1) Down has δ > 0 and comes first row-major; s has only Left good.
        l.memory_mut()
            .record(Cell::new(0, 1), Action::Down, LabelValue::Good);
        l.memory_mut().record(s, Action::Left, LabelValue::Good);
        let mut rng = RunStreams::new(2, 0);
        let d = l.decide(0, 0, s, false, 0.5, &mut rng);
        let b = d.boost.unwrap();
        assert_eq!(
            (b.action, b.from_cell, b.effective),
            (Action::Down, Some(Cell::new(0, 1)), true)
        );
        assert_eq!(d.rule, Rule::GoodOnly);
        // Down (1.5 × its unmasked value) beats Left (1 ×) whichever ε branch was taken.
        assert_eq!(d.chosen, Action::Down);
        // The `paper` reading would leave Down masked.
        let mut p = learner(
            Profile {
                unexplored: Unexplored::Always,
                ..Profile::paper()
            },
            Algorithm::BestAction,
        );
        p.memory_mut()
            .record(Cell::new(0, 1), Action::Down, LabelValue::Good);
        p.memory_mut().record(s, Action::Left, LabelValue::Good);
        let d = p.decide(0, 0, s, false, 0.5, &mut rng);
        assert!(!d.boost.unwrap().effective);
        assert_eq!(d.chosen, Action::Left);
    }

    #[test]
    fn a_scanning_rule_keeps_its_scan_sets_whatever_the_profile_is_called() {
        // The `paper` profile with only the Best Action rule switched to the published scan.
        let profile = Profile {
            best_action: BestActionRule::FirstPositiveCell,
            ..Profile::paper()
        };
        let mut l = learner(profile, Algorithm::BestAction);
        l.memory_mut()
            .record(Cell::new(2, 2), Action::Down, LabelValue::Good);
        let mut rng = RunStreams::new(4, 0);
        let b = l
            .decide(0, 0, Cell::new(4, 4), false, 0.5, &mut rng)
            .boost
            .expect("the scan finds the labelled cell");
        assert_eq!(
            (b.action, b.from_cell),
            (Action::Down, Some(Cell::new(2, 2)))
        );
    }

    #[test]
    fn argmax_breaks_exact_ties_uniformly() {
        let mut rng = crate::rng::StreamRng::new(5, 0, crate::rng::Stream::Policy);
        let p = [0.25; 4];
        let mut counts = [0; 4];
        for _ in 0..4000 {
            counts[argmax_random_ties(&p, ActionSet::ALL, &mut rng).index()] += 1;
        }
        assert!(
            counts.iter().all(|&c| (850..1150).contains(&c)),
            "{counts:?}"
        );
        assert_eq!(
            argmax_random_ties(&[0.1, 0.6, 0.3, 0.0], ActionSet::ALL, &mut rng),
            Action::Down
        );
    }

    #[test]
    fn algorithms_parse_and_name_the_choices() {
        assert_eq!(
            "best-action".parse::<Algorithm>().unwrap(),
            Algorithm::BestAction
        );
        let e = "bogus".parse::<Algorithm>().unwrap_err();
        assert!(e.contains("bogus") && e.contains("similarity"));
    }
}
