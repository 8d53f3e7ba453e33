//! Paired comparisons: two conditions measured on the same units (runs sharing their random
//! streams, say), compared through the differences `b − a` unit by unit. Pairing removes the
//! variation the units share, which an unpaired test leaves in its error term.

use super::bootstrap::{Bootstrap, Resamples, bca_interval_scaled};
use super::moments::{Moments, moments};
use super::wilcoxon::{ExactNull, WilcoxonMethod, signed_rank};
use super::{CONFIDENCE, StatsError};
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};
use statrs::function::beta::beta_reg;

/// The paired comparison of `b` with `a` on the same units: every statistic is about the
/// differences `b − a`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PairedComparison {
    pub n: usize,
    pub mean_diff: f64,
    /// Standard deviation (n − 1) of the differences.
    pub sd_diff: f64,
    /// Paired t test: `t` on `n − 1` degrees of freedom, the [`CONFIDENCE`] interval of the
    /// mean difference and the two-sided p-value.
    pub t: f64,
    pub t_lower: f64,
    pub t_upper: f64,
    pub t_p: f64,
    /// Wilcoxon signed-rank test: the smaller rank sum, the two-sided p-value and how it was
    /// found; `None` when every difference is zero.
    pub wilcoxon_w: Option<f64>,
    pub wilcoxon_p: Option<f64>,
    pub wilcoxon_method: Option<WilcoxonMethod>,
    /// Effect size `d_z = mean_diff / sd_diff`.
    pub d_z: f64,
    /// BCa bootstrap [`CONFIDENCE`] interval of the mean difference; `None` when undefined
    /// (every resample on one side of the estimate).
    pub boot_lower: Option<f64>,
    pub boot_upper: Option<f64>,
    pub bootstrap: Bootstrap,
}

/// [`paired_with`] the default bootstrap (9,999 resamples, seed 0).
pub fn paired(a: &[f64], b: &[f64]) -> Result<PairedComparison, StatsError> {
    paired_with(a, b, &Bootstrap::default())
}

/// The paired comparison of `b` with `a`, `a[i]` and `b[i]` measured on the same unit.
///
/// Needs at least two pairs of finite values whose differences are not all equal (then the
/// t statistic and `d_z` are undefined).
pub fn paired_with(
    a: &[f64],
    b: &[f64],
    bootstrap: &Bootstrap,
) -> Result<PairedComparison, StatsError> {
    paired_drawn(a, b, &SizeShared::new(a.len(), bootstrap), None)
}

/// What every paired comparison on `n` units has in common, worked out once for a family of
/// them (`stats --paired-by`): the bootstrap's resamples, the critical t on `n − 1` degrees of
/// freedom and Wilcoxon's exact null distribution. Each is what a lone comparison computes.
#[derive(Debug)]
pub(super) struct SizeShared {
    resamples: Resamples,
    /// `None` below two units, where no comparison is made.
    critical: Option<f64>,
    null: Option<ExactNull>,
}

impl SizeShared {
    pub fn new(n: usize, bootstrap: &Bootstrap) -> SizeShared {
        let df = n as f64 - 1.0;
        SizeShared {
            resamples: Resamples::new(n, bootstrap),
            critical: StudentsT::new(0.0, 1.0, df)
                .ok()
                .map(|t| t.inverse_cdf(0.5 + 0.5 * CONFIDENCE)),
            null: ExactNull::for_size(n),
        }
    }

    /// The sums of the resamples of each pair's differences `b − a` (in their unit scale,
    /// [`Resamples::scaled_sums`]), the resample table read once for all the pairs.
    pub fn resampled_sums(&self, pairs: &[(&[f64], &[f64])]) -> Vec<Vec<f64>> {
        let differences: Vec<Vec<f64>> = pairs
            .iter()
            .map(|(a, b)| a.iter().zip(*b).map(|(x, y)| y - x).collect())
            .collect();
        let samples: Vec<&[f64]> = differences.iter().map(Vec::as_slice).collect();
        self.resamples.scaled_sums_of_each(&samples)
    }
}

/// [`paired_with`] on what comparisons of samples of `a`'s size share, which a family of them
/// computes once; `resampled` the sums of the differences' resamples when already taken
/// ([`SizeShared::resampled_sums`]).
pub(super) fn paired_drawn(
    a: &[f64],
    b: &[f64],
    shared: &SizeShared,
    resampled: Option<Vec<f64>>,
) -> Result<PairedComparison, StatsError> {
    let resamples = &shared.resamples;
    let bootstrap = &resamples.spec();
    if a.len() != b.len() {
        return Err(StatsError::UnequalPairs {
            a: a.len(),
            b: b.len(),
        });
    }
    let differences: Vec<f64> = a.iter().zip(b).map(|(x, y)| y - x).collect();
    let n = differences.len();
    if n < 2 {
        return Err(StatsError::TooFewPairs { n });
    }
    if let Some((index, &value)) = differences.iter().enumerate().find(|(_, d)| !d.is_finite()) {
        return Err(StatsError::NonFiniteDifference {
            index: index + 1,
            value,
        });
    }
    let nf = n as f64;
    let Moments {
        mean: mean_diff,
        sd: sd_diff,
        ..
    } = moments(&differences);
    if sd_diff == 0.0 {
        return Err(StatsError::ConstantDifferences {
            value: differences[0],
        });
    }
    let df = nf - 1.0;
    let se = sd_diff / nf.sqrt();
    let t = mean_diff / se;
    // Two-sided p = I_{ν/(ν + t²)}(ν/2, 1/2): no cancellation for large |t|.
    let t_p = beta_reg(0.5 * df, 0.5, df / (df + t * t));
    let critical = shared.critical.ok_or(StatsError::InvalidParameter {
        name: "degrees of freedom",
        value: df,
    })?;
    let wilcoxon = signed_rank(&differences, shared.null.as_ref());
    let boot = if bootstrap.resamples >= 2 {
        let sums = resampled.unwrap_or_else(|| resamples.scaled_sums(&differences));
        bca_interval_scaled(&differences, sums, nf, CONFIDENCE)
    } else {
        None
    };
    let comparison = PairedComparison {
        n,
        mean_diff,
        sd_diff,
        t,
        t_lower: mean_diff - critical * se,
        t_upper: mean_diff + critical * se,
        t_p,
        wilcoxon_w: wilcoxon.map(|w| w.w),
        wilcoxon_p: wilcoxon.map(|w| w.p),
        wilcoxon_method: wilcoxon.map(|w| w.method),
        d_z: mean_diff / sd_diff,
        boot_lower: boot.map(|b| b.0),
        boot_upper: boot.map(|b| b.1),
        bootstrap: *bootstrap,
    };
    let values = [
        comparison.mean_diff,
        comparison.sd_diff,
        comparison.t,
        comparison.t_lower,
        comparison.t_upper,
        comparison.t_p,
    ];
    if values.iter().all(|v| v.is_finite()) {
        Ok(comparison)
    } else {
        Err(StatsError::NotRepresentable {
            quantity: "the paired differences".to_owned(),
        })
    }
}

/// Holm's step-down adjustment of a family of p-values, in the input's order: the `i`-th
/// smallest (from 0) is multiplied by `m − i`, capped at 1 and never below the adjusted value
/// before it. Controls the family-wise error rate under any dependence (Holm 1979).
pub fn holm(p_values: &[f64]) -> Vec<f64> {
    let m = p_values.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&i, &j| p_values[i].total_cmp(&p_values[j]));
    let mut adjusted = vec![0.0; m];
    let mut running = 0.0_f64;
    for (rank, &i) in order.iter().enumerate() {
        running = running.max(((m - rank) as f64 * p_values[i]).min(1.0));
        adjusted[i] = running;
    }
    adjusted
}
