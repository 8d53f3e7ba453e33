//! Statistics for comparing the teaching methods: one-way ANOVA, Welch's ANOVA, Levene's test
//! (median-centred), Tukey HSD and Games–Howell, with the studentized range distribution they
//! need (algorithms.md §9).
//!
//! [`analyze`] is the one entry point: groups in, every test out, in the groups' order.

mod cli;
mod columns;
mod oneway;
mod quadrature;
mod range;
mod render;

pub use cli::{StatsArgs, run};
pub use columns::{ColumnsError, read_groups, read_groups_from};
pub use oneway::analyze;
pub use range::{StudentizedRange, q_crit};

use serde::Serialize;

/// Family-wise confidence level of the Tukey and Games–Howell intervals.
pub const CONFIDENCE: f64 = 0.95;

/// One group of observations, e.g. the scores of one teaching method.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    pub name: String,
    pub values: Vec<f64>,
}

impl Group {
    pub fn new(name: impl Into<String>, values: Vec<f64>) -> Self {
        Self {
            name: name.into(),
            values,
        }
    }
}

/// Every test on a set of groups. Serializes to the `stats --json` object.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Analysis {
    pub groups: Vec<GroupSummary>,
    pub anova: Anova,
    pub welch: Welch,
    /// `None` when the test is undefined: every group's deviations from its median are equal
    /// (always so with two values per group). The other tests do not depend on it.
    pub levene: Option<Levene>,
    /// Tukey–Kramer comparisons, pairs `(a, b)` with `a` before `b` in the input.
    pub tukey: Vec<Comparison>,
    /// Games–Howell comparisons, same pairs as `tukey`.
    pub games_howell: Vec<Comparison>,
}

/// Size, mean and standard deviation (n − 1) of one group.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroupSummary {
    pub name: String,
    pub n: usize,
    pub mean: f64,
    pub sd: f64,
}

/// Classical one-way ANOVA (equal variances assumed).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Anova {
    pub f: f64,
    pub df_between: usize,
    pub df_within: usize,
    /// Upper tail of F(df_between, df_within).
    pub p: f64,
}

/// Welch's heteroscedastic one-way ANOVA.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Welch {
    pub f: f64,
    pub df1: f64,
    pub df2: f64,
    pub p: f64,
}

/// Levene's test of equal variances, centred on group medians (Brown–Forsythe).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Levene {
    pub w: f64,
    pub df1: usize,
    pub df2: usize,
    pub p: f64,
}

/// One pairwise comparison: `diff = mean(b) − mean(a)` with its family-wise interval.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    pub a: String,
    pub b: String,
    pub diff: f64,
    pub lower: f64,
    pub upper: f64,
    pub p: f64,
}

/// Why an analysis could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StatsError {
    #[error("need at least two groups to compare, got {found}")]
    TooFewGroups { found: usize },
    #[error("group \"{group}\" has {n} value(s); every group needs at least two")]
    TooFewValues { group: String, n: usize },
    #[error("group \"{group}\" value #{index} is {value}, not a finite number")]
    NonFiniteValue {
        group: String,
        index: usize,
        value: f64,
    },
    /// Welch's ANOVA and Games–Howell weight each group by 1/s², so a group whose values are
    /// all equal leaves them undefined; Levene's test needs some spread in the deviations.
    #[error("{test} is undefined: no variation within {}", quoted(groups))]
    ZeroVariance {
        test: &'static str,
        groups: Vec<String>,
    },
    #[error("{quantity} is too large to represent (the values span too wide a range)")]
    NotRepresentable { quantity: String },
    #[error("invalid {name}: {value}")]
    InvalidParameter { name: &'static str, value: f64 },
    #[error("the {what} search did not converge for {value}")]
    NoConvergence { what: &'static str, value: f64 },
}

fn quoted(names: &[String]) -> String {
    let list: Vec<String> = names.iter().map(|n| format!("\"{n}\"")).collect();
    match list.len() {
        1 => format!("group {}", list[0]),
        _ => format!("groups {}", list.join(", ")),
    }
}
