//! Who gives the labels: the oracle, a noisy oracle, the `seed-code` automatic rule, or a
//! person at the keyboard (whose labels arrive as inputs, not from here).

use crate::feedback::{FeedbackMemory, LabelValue};
use crate::rng::StreamRng;
use crate::task::{Action, Cell, Grid};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// The teacher of a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Teacher {
    /// +1 when the move reduces the Manhattan distance to the goal, −1 otherwise; labels every
    /// attended step.
    Oracle,
    /// The oracle's label flipped with probability `1 − correctness`.
    NoisyOracle { correctness: f64 },
    /// The published code's automatic rule: labels every step, attended or not, from whether
    /// the Q update increased Q(s,a).
    SeedRule,
    /// A person; labels arrive as inputs.
    Human,
    /// Nobody (plain Q-learning).
    None,
}

/// Where a label came from, as recorded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LabelSource {
    Oracle,
    NoisyOracle,
    SeedRule,
    /// A key press.
    Key,
}

/// What a teacher sees of a step it may label.
#[derive(Debug, Clone, Copy)]
pub struct StepView {
    pub cell: Cell,
    pub action: Action,
    pub next: Cell,
    pub q_before: f64,
    pub q_after: f64,
}

/// Up to two labels for one step (the seed rule can give two).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Labels {
    items: [Option<LabelValue>; 2],
}

impl Labels {
    pub fn one(v: LabelValue) -> Self {
        Labels {
            items: [Some(v), None],
        }
    }
    pub fn iter(&self) -> impl Iterator<Item = LabelValue> + '_ {
        self.items.iter().flatten().copied()
    }
    pub fn is_empty(&self) -> bool {
        self.items[0].is_none()
    }
    /// From at most two values; `None` for more.
    pub fn from_slice(v: &[LabelValue]) -> Option<Self> {
        match v {
            [] => Some(Labels::default()),
            [a] => Some(Labels::one(*a)),
            [a, b] => Some(Labels {
                items: [Some(*a), Some(*b)],
            }),
            _ => None,
        }
    }
}

impl Teacher {
    /// The label source this teacher's labels are recorded with (`None` for people and nobody).
    pub fn source(self) -> Option<LabelSource> {
        match self {
            Teacher::Oracle => Some(LabelSource::Oracle),
            Teacher::NoisyOracle { .. } => Some(LabelSource::NoisyOracle),
            Teacher::SeedRule => Some(LabelSource::SeedRule),
            Teacher::Human | Teacher::None => None,
        }
    }

    /// Whether this teacher labels steps taken while it is not attending.
    pub fn labels_unattended(self) -> bool {
        matches!(self, Teacher::SeedRule)
    }

    /// The labels this teacher gives a step it sees.
    pub fn judge(
        self,
        grid: Grid,
        view: &StepView,
        memory: &FeedbackMemory,
        rng: &mut StreamRng,
    ) -> Labels {
        match self {
            Teacher::Oracle => Labels::one(oracle(grid, view)),
            Teacher::NoisyOracle { correctness } => {
                let truth = oracle(grid, view);
                if rng.uniform() < correctness {
                    Labels::one(truth)
                } else {
                    Labels::one(flip(truth))
                }
            }
            Teacher::SeedRule => seed_rule(view, memory),
            Teacher::Human | Teacher::None => Labels::default(),
        }
    }

    pub fn validate(self) -> Result<(), String> {
        if let Teacher::NoisyOracle { correctness } = self
            && !(0.0..=1.0).contains(&correctness)
        {
            return Err(format!(
                "noisy-oracle correctness {correctness} must be in [0, 1]"
            ));
        }
        Ok(())
    }
}

fn oracle(grid: Grid, v: &StepView) -> LabelValue {
    let goal = grid.goal();
    if v.next.manhattan(goal) < v.cell.manhattan(goal) {
        LabelValue::Good
    } else {
        LabelValue::Bad
    }
}

fn flip(v: LabelValue) -> LabelValue {
    match v {
        LabelValue::Good => LabelValue::Bad,
        LabelValue::Bad => LabelValue::Good,
        LabelValue::Seen => LabelValue::Seen,
    }
}

/// design/algorithms.md §7: a +1 if the pair is already good; then a first visit only marks
/// it seen; otherwise +1 if the update raised Q(s,a), else −1.
fn seed_rule(v: &StepView, memory: &FeedbackMemory) -> Labels {
    let first = memory
        .good(v.cell)
        .contains(v.action)
        .then_some(LabelValue::Good);
    let second = if !memory.seen(v.cell).contains(v.action) {
        LabelValue::Seen
    } else if v.q_after > v.q_before {
        LabelValue::Good
    } else {
        LabelValue::Bad
    };
    match first {
        Some(f) => Labels {
            items: [Some(f), Some(second)],
        },
        None => Labels::one(second),
    }
}

impl fmt::Display for Teacher {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Teacher::Oracle => f.write_str("oracle"),
            Teacher::NoisyOracle { correctness } => write!(f, "noisy-oracle:{correctness}"),
            Teacher::SeedRule => f.write_str("seed-rule"),
            Teacher::Human => f.write_str("human"),
            Teacher::None => f.write_str("none"),
        }
    }
}

impl FromStr for Teacher {
    type Err = String;
    /// `oracle`, `noisy-oracle` (correctness 0.9), `noisy-oracle:0.8`, `seed-rule`, `human`,
    /// `none`.
    fn from_str(s: &str) -> Result<Self, String> {
        let t = match s {
            "oracle" => Teacher::Oracle,
            "noisy-oracle" => Teacher::NoisyOracle { correctness: 0.9 },
            "seed-rule" => Teacher::SeedRule,
            "human" => Teacher::Human,
            "none" => Teacher::None,
            _ => match s.strip_prefix("noisy-oracle:") {
                Some(c) => Teacher::NoisyOracle {
                    correctness: c.parse().map_err(|_| {
                        format!("teacher '{s}': '{c}' is not a correctness in [0, 1]")
                    })?,
                },
                None => {
                    return Err(format!(
                        "unknown teacher '{s}' (expected one of: oracle, noisy-oracle[:C], seed-rule, human, none)"
                    ));
                }
            },
        };
        t.validate()?;
        Ok(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::{Features, SimilarityRule};
    use crate::rng::Stream;

    /// An empty feedback memory for the paper's C = 0.9.
    fn memory(grid: Grid) -> FeedbackMemory {
        FeedbackMemory::new(
            grid,
            0.9,
            Features::Walls,
            SimilarityRule::Hamming,
            1,
            false,
        )
    }

    fn view(cell: Cell, action: Action, q_before: f64, q_after: f64) -> StepView {
        let grid = Grid::new(7).unwrap();
        StepView {
            cell,
            action,
            next: grid.next(cell, action).unwrap(),
            q_before,
            q_after,
        }
    }

    #[test]
    fn the_oracle_rewards_moves_towards_the_goal() {
        let grid = Grid::new(7).unwrap();
        let m = memory(grid);
        let rng = StreamRng::new(0, 0, Stream::Teacher);
        let judge = |a| {
            Teacher::Oracle.judge(
                grid,
                &view(Cell::new(3, 3), a, 0.0, 0.0),
                &m,
                &mut rng.clone(),
            )
        };
        assert_eq!(
            judge(Action::Down).iter().collect::<Vec<_>>(),
            vec![LabelValue::Good]
        );
        assert_eq!(
            judge(Action::Right).iter().collect::<Vec<_>>(),
            vec![LabelValue::Good]
        );
        assert_eq!(
            judge(Action::Up).iter().collect::<Vec<_>>(),
            vec![LabelValue::Bad]
        );
        assert_eq!(
            judge(Action::Left).iter().collect::<Vec<_>>(),
            vec![LabelValue::Bad]
        );
    }

    #[test]
    fn the_noisy_oracle_is_wrong_about_as_often_as_it_should_be() {
        let grid = Grid::new(7).unwrap();
        let m = memory(grid);
        let mut rng = StreamRng::new(1, 0, Stream::Teacher);
        let t = Teacher::NoisyOracle { correctness: 0.8 };
        let v = view(Cell::new(3, 3), Action::Down, 0.0, 0.0);
        let wrong = (0..10_000)
            .filter(|_| t.judge(grid, &v, &m, &mut rng).iter().next() == Some(LabelValue::Bad))
            .count();
        assert!((1_800..2_200).contains(&wrong), "{wrong}");
    }

    #[test]
    fn the_seed_rule_follows_the_published_code() {
        let grid = Grid::new(7).unwrap();
        let mut m = memory(grid);
        let mut rng = StreamRng::new(0, 0, Stream::Teacher);
        let s = Cell::new(1, 1);
        let labels = |m: &FeedbackMemory, qb, qa, rng: &mut StreamRng| {
            Teacher::SeedRule
                .judge(grid, &view(s, Action::Down, qb, qa), m, rng)
                .iter()
                .collect::<Vec<_>>()
        };
        // First visit: seen only.
        assert_eq!(labels(&m, 0.0, -0.1, &mut rng), vec![LabelValue::Seen]);
        m.record(s, Action::Down, LabelValue::Seen);
        // Seen, Q went down: −1.
        assert_eq!(labels(&m, 0.0, -0.1, &mut rng), vec![LabelValue::Bad]);
        // Seen, Q went up: +1 (and it becomes good).
        assert_eq!(labels(&m, -0.1, 0.2, &mut rng), vec![LabelValue::Good]);
        m.record(s, Action::Down, LabelValue::Good);
        // Good already: +1 first, then the verdict.
        assert_eq!(
            labels(&m, 0.2, 0.1, &mut rng),
            vec![LabelValue::Good, LabelValue::Bad]
        );
    }

    #[test]
    fn teachers_parse_with_clear_errors() {
        assert_eq!(
            "noisy-oracle:0.7".parse::<Teacher>().unwrap(),
            Teacher::NoisyOracle { correctness: 0.7 }
        );
        assert!("noisy-oracle:1.5".parse::<Teacher>().is_err());
        assert!("robot".parse::<Teacher>().unwrap_err().contains("robot"));
    }
}
