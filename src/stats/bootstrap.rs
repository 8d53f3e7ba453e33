//! Bootstrap confidence intervals for the mean of paired differences: bias-corrected and
//! accelerated (BCa; Efron & Tibshirani 1993, §14.3, eq. 14.15), computed as SciPy's
//! `bootstrap(method="BCa")` does, so the two agree on the same resamples.
//!
//! Resamples are drawn from the named [`Stream::Bootstrap`] generator, so an interval depends
//! only on the data, the number of resamples and the seed.

use crate::rng::{Stream, StreamRng};
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, Normal};

/// How many resamples, from which seed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Bootstrap {
    pub resamples: usize,
    pub seed: u64,
}

impl Default for Bootstrap {
    /// SciPy's default number of resamples, seed 0.
    fn default() -> Self {
        Self {
            resamples: 9_999,
            seed: 0,
        }
    }
}

/// The means of `spec.resamples` resamples (with replacement, the size of `values`).
pub(super) fn resample_means(values: &[f64], spec: &Bootstrap) -> Vec<f64> {
    let mut rng = StreamRng::new(spec.seed, 0, Stream::Bootstrap);
    let n = u32::try_from(values.len()).unwrap_or(u32::MAX);
    (0..spec.resamples)
        .map(|_| {
            let sum: f64 = (0..n).map(|_| values[rng.below(n) as usize]).sum();
            sum / f64::from(n)
        })
        .collect()
}

/// The BCa interval at `confidence` for the mean of `values`, from the resampled means
/// `resampled`. `None` when it is undefined (the resampled means all on one side of the
/// estimate, or no spread in the jackknife).
pub(super) fn bca_interval(
    values: &[f64],
    resampled: &[f64],
    confidence: f64,
) -> Option<(f64, f64)> {
    let n = values.len() as f64;
    let b = resampled.len() as f64;
    let estimate = values.iter().sum::<f64>() / n;
    // Bias: the share of resampled means below the estimate, ties counted half.
    let below = resampled.iter().filter(|&&t| t < estimate).count();
    let at_most = resampled.iter().filter(|&&t| t <= estimate).count();
    let share = (below + at_most) as f64 / (2.0 * b);
    let normal = Normal::standard();
    let z0 = normal.inverse_cdf(share);
    // Acceleration from the jackknife means.
    let sum: f64 = values.iter().sum();
    let jackknife: Vec<f64> = values.iter().map(|v| (sum - v) / (n - 1.0)).collect();
    let jack_mean = jackknife.iter().sum::<f64>() / n;
    let u: Vec<f64> = jackknife
        .iter()
        .map(|t| (n - 1.0) * (jack_mean - t))
        .collect();
    let num = u.iter().map(|x| x.powi(3)).sum::<f64>() / n.powi(3);
    let den = u.iter().map(|x| x * x).sum::<f64>() / n.powi(2);
    let a = num / den.powf(1.5) / 6.0;
    let z_alpha = normal.inverse_cdf(0.5 * (1.0 - confidence));
    let level = |z: f64| normal.cdf(z0 + (z0 + z) / (1.0 - a * (z0 + z)));
    let (low, high) = (level(z_alpha), level(-z_alpha));
    if !(low.is_finite() && high.is_finite()) {
        return None;
    }
    let mut sorted = resampled.to_vec();
    sorted.sort_by(f64::total_cmp);
    Some((quantile(&sorted, low), quantile(&sorted, high)))
}

/// The `p` quantile of sorted values by linear interpolation between order statistics at
/// position `p·(B − 1)` (NumPy's and SciPy's default).
fn quantile(sorted: &[f64], p: f64) -> f64 {
    let position = p * (sorted.len() - 1) as f64;
    let i = (position.floor() as usize).min(sorted.len() - 1);
    let j = (i + 1).min(sorted.len() - 1);
    let fraction = position - i as f64;
    sorted[i] + fraction * (sorted[j] - sorted[i])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantile_interpolates_between_order_statistics() {
        let sorted = [1.0, 2.0, 4.0, 8.0];
        assert_eq!(quantile(&sorted, 0.0), 1.0);
        assert_eq!(quantile(&sorted, 1.0), 8.0);
        assert!((quantile(&sorted, 0.5) - 3.0).abs() < 1e-15);
    }
}
