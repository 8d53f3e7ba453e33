//! Power and sample size of the two-sided paired t test, from the noncentral t distribution.
//!
//! With `n` pairs whose differences have standard deviation `σ`, the t statistic of a true mean
//! difference `Δ` follows a noncentral t with `n − 1` degrees of freedom and noncentrality
//! `δ = √n·Δ/σ`; the power at level `α` is `P(T > c) + P(T < −c)` with `c` the `1 − α/2` quantile
//! of the central t (as statsmodels' `TTestPower` computes it). The sample size is the smallest
//! `n` whose power reaches the target.

use super::StatsError;
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, Normal, StudentsT};
use statrs::function::beta::beta_reg;
use statrs::function::gamma::ln_gamma;

/// The series of the noncentral t stops once its error bound is below this.
const SERIES_TOLERANCE: f64 = 1e-14;
const MAX_SERIES_TERMS: usize = 10_000;
/// The largest sample size searched for.
const MAX_PAIRS: u64 = 1 << 40;

/// A sample-size question and its answer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SampleSize {
    /// Pairs needed.
    pub n: u64,
    /// Power with `n` pairs (at least `target_power`).
    pub power: f64,
    pub target_power: f64,
    pub alpha: f64,
    pub sd_diff: f64,
    pub diff: f64,
    /// `diff / sd_diff`.
    pub d_z: f64,
}

/// `P(T ≤ t)` for the noncentral t with `df` degrees of freedom and noncentrality `delta`, by
/// Lenth's algorithm (AS 243, Appl. Statist. 38:185–189, 1989): a Poisson-weighted series of
/// incomplete beta functions, summed until its bound on the remainder is negligible. Its
/// weights start at `exp(−δ²/2)`, so it is meant for `|δ|` below about 37 (a sample-size search
/// stays below 10).
pub fn noncentral_t_cdf(t: f64, df: f64, delta: f64) -> f64 {
    let normal = Normal::standard();
    let (t, delta, negated) = if t < 0.0 {
        (-t, -delta, true)
    } else {
        (t, delta, false)
    };
    let x = t * t / (t * t + df);
    let mut total = 0.0;
    if x > 0.0 {
        let lambda = delta * delta;
        let mut p = 0.5 * (-0.5 * lambda).exp();
        let mut q = (2.0 / std::f64::consts::PI).sqrt() * p * delta;
        let mut s = 0.5 - p;
        let mut a = 0.5;
        let b = 0.5 * df;
        let rxb = (1.0 - x).powf(b);
        let log_beta = 0.5 * std::f64::consts::PI.ln() + ln_gamma(b) - ln_gamma(a + b);
        let mut x_odd = beta_reg(a, b, x);
        let mut g_odd = 2.0 * rxb * (a * x.ln() - log_beta).exp();
        let mut x_even = 1.0 - rxb;
        let mut g_even = b * x * rxb;
        total = p * x_odd + q * x_even;
        for term in 1..=MAX_SERIES_TERMS {
            let en = term as f64;
            a += 1.0;
            x_odd -= g_odd;
            x_even -= g_even;
            g_odd *= x * (a + b - 1.0) / a;
            g_even *= x * (a + b - 0.5) / (a + 0.5);
            p *= lambda / (2.0 * en);
            q *= lambda / (2.0 * en + 1.0);
            s -= p;
            total += p * x_odd + q * x_even;
            if 2.0 * s * (x_odd - g_odd) <= SERIES_TOLERANCE {
                break;
            }
        }
    }
    total += normal.cdf(-delta);
    let total = total.clamp(0.0, 1.0);
    if negated { 1.0 - total } else { total }
}

/// Power of the two-sided paired t test with `n ≥ 2` pairs at standardised difference `d_z`.
pub fn paired_t_power(n: u64, d_z: f64, alpha: f64) -> Result<f64, StatsError> {
    let df = (n - 1) as f64;
    let critical = StudentsT::new(0.0, 1.0, df)
        .map_err(|_| StatsError::InvalidParameter {
            name: "degrees of freedom",
            value: df,
        })?
        .inverse_cdf(1.0 - 0.5 * alpha);
    let delta = (n as f64).sqrt() * d_z;
    let upper = 1.0 - noncentral_t_cdf(critical, df, delta);
    let lower = noncentral_t_cdf(-critical, df, delta);
    Ok((upper + lower).min(1.0))
}

/// The smallest number of pairs (at least 2) for which the two-sided paired t test at level
/// `alpha` detects a mean difference `diff` with probability `power`, when the differences have
/// standard deviation `sd_diff`.
pub fn paired_sample_size(
    diff: f64,
    sd_diff: f64,
    alpha: f64,
    power: f64,
) -> Result<SampleSize, StatsError> {
    let check = |name: &'static str, value: f64, ok: bool| {
        if ok {
            Ok(())
        } else {
            Err(StatsError::InvalidParameter { name, value })
        }
    };
    check(
        "difference (must be non-zero)",
        diff,
        diff.is_finite() && diff != 0.0,
    )?;
    check(
        "SD of the differences (must be positive)",
        sd_diff,
        sd_diff.is_finite() && sd_diff > 0.0,
    )?;
    check(
        "alpha (must be in (0, 1))",
        alpha,
        alpha > 0.0 && alpha < 1.0,
    )?;
    check(
        "power (must be in (alpha, 1))",
        power,
        power > alpha && power < 1.0,
    )?;
    let d_z = diff.abs() / sd_diff;
    let reaches = |n: u64| paired_t_power(n, d_z, alpha).map(|p| p >= power);
    // Double until the power is reached, then bisect: power grows with n.
    let (mut low, mut high) = (1_u64, 2_u64);
    while !reaches(high)? {
        low = high;
        high *= 2;
        if high > MAX_PAIRS {
            return Err(StatsError::NoConvergence {
                what: "sample size",
                value: d_z,
            });
        }
    }
    while high - low > 1 {
        let mid = low + (high - low) / 2;
        if reaches(mid)? {
            high = mid;
        } else {
            low = mid;
        }
    }
    Ok(SampleSize {
        n: high,
        power: paired_t_power(high, d_z, alpha)?,
        target_power: power,
        alpha,
        sd_diff,
        diff,
        d_z: diff / sd_diff,
    })
}
