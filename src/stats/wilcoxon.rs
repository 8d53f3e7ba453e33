//! Wilcoxon's signed-rank test on paired differences, with the rules SciPy's `wilcoxon` follows
//! by default (`zero_method="wilcox"`, no continuity correction, `method="auto"`), so that the
//! two programs agree on the same data:
//!
//! - zero differences are dropped and the rest ranked by absolute value, ties sharing the mean
//!   of their ranks; `W` is the smaller of the positive and negative rank sums;
//! - with at most 50 differences, none zero and no ties: the exact null distribution of the
//!   positive rank sum (every subset of ranks `1..n` equally likely);
//! - with zeros or ties and at most 13 differences (zeros counted): every one of the `2^m`
//!   sign patterns of the `m` non-zero differences, enumerated (SciPy's permutation test, which
//!   is exact at that size);
//! - otherwise the normal approximation with the tie correction of the variance.

use serde::Serialize;
use std::f64::consts::SQRT_2;

/// The largest sample with the exact distribution, and the largest enumerated one with ties.
const EXACT_UP_TO: usize = 50;
const ENUMERATED_UP_TO: usize = 13;

/// How the p-value was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum WilcoxonMethod {
    Exact,
    Enumerated,
    Normal,
}

/// The signed-rank test's result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct SignedRank {
    pub w: f64,
    pub p: f64,
    pub method: WilcoxonMethod,
}

/// The two-sided signed-rank test on `differences`; `None` when every difference is zero. The
/// exact null distribution is read from `null` when it is the one of the sample's size (a
/// family of comparisons on the same units computes it once), else computed here.
pub(super) fn signed_rank(differences: &[f64], null: Option<&ExactNull>) -> Option<SignedRank> {
    let nonzero: Vec<f64> = differences.iter().copied().filter(|&d| d != 0.0).collect();
    let m = nonzero.len();
    if m == 0 {
        return None;
    }
    let (ranks, tie_sizes) = midranks(&nonzero);
    // 0.0 + …: an empty sum is −0.0.
    let r_plus: f64 = 0.0
        + nonzero
            .iter()
            .zip(&ranks)
            .filter(|(d, _)| **d > 0.0)
            .map(|(_, r)| r)
            .sum::<f64>();
    let total = (m * (m + 1)) as f64 / 2.0;
    let w = r_plus.min(total - r_plus);
    let has_ties = tie_sizes.iter().any(|&t| t > 1);
    let has_zeros = m < differences.len();
    let (p, method) = if !has_ties && !has_zeros && m <= EXACT_UP_TO {
        let p = match null {
            Some(null) if null.n == m => null.p(r_plus),
            _ => ExactNull::new(m).p(r_plus),
        };
        (p, WilcoxonMethod::Exact)
    } else if differences.len() <= ENUMERATED_UP_TO {
        (enumerated_p(r_plus, &ranks), WilcoxonMethod::Enumerated)
    } else {
        let mf = m as f64;
        let tie_term: f64 = tie_sizes.iter().map(|&t| (t * t * t - t) as f64).sum();
        let se = ((mf * (mf + 1.0) * (2.0 * mf + 1.0) - tie_term / 2.0) / 24.0).sqrt();
        let z = (r_plus - total / 2.0) / se;
        (
            libm::erfc(z.abs() / SQRT_2).min(1.0),
            WilcoxonMethod::Normal,
        )
    };
    Some(SignedRank { w, p, method })
}

/// Ranks of `|values|` (1-based, ties averaged) in input order, and the size of each tie group.
fn midranks(values: &[f64]) -> (Vec<f64>, Vec<usize>) {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&i, &j| values[i].abs().total_cmp(&values[j].abs()));
    let mut ranks = vec![0.0; values.len()];
    let mut sizes = Vec::new();
    let mut start = 0;
    while start < order.len() {
        let value = values[order[start]].abs();
        let end = start
            + order[start..]
                .iter()
                .take_while(|&&i| values[i].abs() == value)
                .count();
        let rank = (start + end + 1) as f64 / 2.0;
        for &i in &order[start..end] {
            ranks[i] = rank;
        }
        sizes.push(end - start);
        start = end;
    }
    (ranks, sizes)
}

/// The exact null distribution of the positive rank sum among `n` untied ranks: how many
/// subsets of `1..n` have each sum.
#[derive(Debug, Clone)]
pub(super) struct ExactNull {
    n: usize,
    /// `counts[s]`: the subsets with sum `s`, as f64 (2^50 is exact).
    counts: Vec<f64>,
}

impl ExactNull {
    /// The distribution for `n` ranks; `None` above the size the exact test is used for.
    pub fn for_size(n: usize) -> Option<ExactNull> {
        (n <= EXACT_UP_TO).then(|| ExactNull::new(n))
    }

    fn new(n: usize) -> ExactNull {
        let total = n * (n + 1) / 2;
        let mut counts = vec![0.0_f64; total + 1];
        counts[0] = 1.0;
        for rank in 1..=n {
            for s in (rank..=total).rev() {
                counts[s] += counts[s - rank];
            }
        }
        ExactNull { n, counts }
    }

    /// Two-sided exact p-value of the positive rank sum `r_plus`: `2·min(P(T ≥ r), P(T ≤ r))`.
    fn p(&self, r_plus: f64) -> f64 {
        let all = 2f64.powi(self.n as i32);
        let r = r_plus.round() as usize;
        let upper: f64 = self.counts[r..].iter().sum::<f64>() / all;
        let lower: f64 = self.counts[..=r].iter().sum::<f64>() / all;
        (2.0 * upper.min(lower)).min(1.0)
    }
}

/// Two-sided p-value over every sign pattern of the ranked differences: the share of patterns
/// whose positive rank sum is at least as extreme, on the side of the observed one.
fn enumerated_p(r_plus: f64, ranks: &[f64]) -> f64 {
    let m = ranks.len();
    let patterns = 1_usize << m;
    // Rank sums are multiples of 1/2: compare with a margin far below that.
    let margin = 1e-9 * (1.0 + r_plus);
    let (mut at_least, mut at_most) = (0_usize, 0_usize);
    for signs in 0..patterns {
        let sum: f64 = (0..m)
            .filter(|bit| signs >> bit & 1 == 1)
            .map(|bit| ranks[bit])
            .sum();
        at_least += usize::from(sum >= r_plus - margin);
        at_most += usize::from(sum <= r_plus + margin);
    }
    let share = at_least.min(at_most) as f64 / patterns as f64;
    (2.0 * share).min(1.0)
}
