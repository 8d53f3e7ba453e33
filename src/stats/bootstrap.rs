//! Bootstrap confidence intervals for the mean of paired differences: bias-corrected and
//! accelerated (BCa; Efron & Tibshirani 1993, §14.3, eq. 14.15), computed as SciPy's
//! `bootstrap(method="BCa")` does, so the two agree on the same resamples.
//!
//! Resamples are drawn from the named [`Stream::Bootstrap`] generator, so an interval depends
//! only on the data, the number of resamples and the seed.

use super::moments::unit_scaled;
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

/// The indices drawn for every resample of a sample of one size, from [`Stream::Bootstrap`] at
/// one seed. Every comparison of samples that size draws the same indices, so a family of
/// pairs (`stats --paired-by`) draws them once: a table when it is small enough, else anew for
/// each sample, the same draws either way.
#[derive(Debug)]
pub(super) struct Resamples {
    spec: Bootstrap,
    size: u32,
    /// `spec.resamples` rows of `size` indices, or `None` above [`MAX_TABLE_DRAWS`].
    table: Option<Vec<u32>>,
}

/// The most indices [`Resamples`] keeps as a table (4 bytes each: 32 MiB).
const MAX_TABLE_DRAWS: usize = 1 << 23;

/// Samples whose resample means are summed side by side from the table: sixteen sums are
/// eight SSE2 registers, enough independent additions to keep the adder busy.
const LANES: usize = 16;

impl Resamples {
    pub fn new(size: usize, spec: &Bootstrap) -> Self {
        let size = u32::try_from(size).unwrap_or(u32::MAX);
        let draws = spec.resamples.saturating_mul(size as usize);
        let table = (size > 0 && draws <= MAX_TABLE_DRAWS).then(|| {
            let mut rng = StreamRng::new(spec.seed, 0, Stream::Bootstrap);
            (0..draws).map(|_| rng.below(size)).collect()
        });
        Self {
            spec: *spec,
            size,
            table,
        }
    }

    pub fn spec(&self) -> Bootstrap {
        self.spec
    }

    /// The sum of each resample of `values` (of the size these were drawn for) in the scale of
    /// [`unit_scaled`]`(values)`: summed on values scaled by a power of two so that no sum
    /// overflows, and left in that scale, which [`bca_interval_scaled`] reads. Divided by the
    /// size they are the resample means; [`bca_interval_scaled`] divides only the few it needs.
    pub fn scaled_sums(&self, values: &[f64]) -> Vec<f64> {
        self.scaled_sums_of_each(std::slice::from_ref(&values))
            .pop()
            .expect("one sample")
    }

    /// [`Resamples::scaled_sums`] of each of `samples`, reading the table once for all of
    /// them (it is larger than a cache: a family of pairs reads it once per block of pairs, not
    /// per pair). Each sum is taken in the same order as alone, so it is the same number.
    pub fn scaled_sums_of_each(&self, samples: &[&[f64]]) -> Vec<Vec<f64>> {
        let scaled: Vec<Vec<f64>> = samples
            .iter()
            .map(|values| {
                debug_assert_eq!(values.len(), self.size as usize);
                unit_scaled(values).0
            })
            .collect();
        let resamples = self.spec.resamples;
        match &self.table {
            Some(table) => {
                let mut out: Vec<Vec<f64>> = samples.iter().map(|_| vec![0.0; resamples]).collect();
                // [`LANES`] samples at a time, unit by unit their values side by side (unused
                // lanes zero): a draw adds one row to every sample's sum, each sum still taken
                // in draw order from −0.0 as `Iterator::sum` takes it. A row of fixed width
                // is added in vector registers, every lane's chain independent.
                for (group, outs) in scaled.chunks(LANES).zip(out.chunks_mut(LANES)) {
                    let mut rows = vec![[0.0; LANES]; self.size as usize];
                    for (lane, values) in group.iter().enumerate() {
                        for (row, &v) in rows.iter_mut().zip(values) {
                            row[lane] = v;
                        }
                    }
                    for (r, draws) in table.chunks_exact(self.size as usize).enumerate() {
                        let mut sums = [-0.0; LANES];
                        for &i in draws {
                            let row = &rows[i as usize];
                            for (sum, v) in sums.iter_mut().zip(row) {
                                *sum += v;
                            }
                        }
                        for (out, sum) in outs.iter_mut().zip(sums) {
                            out[r] = sum;
                        }
                    }
                }
                out
            }
            None => scaled
                .iter()
                .map(|values| {
                    let mut rng = StreamRng::new(self.spec.seed, 0, Stream::Bootstrap);
                    (0..resamples)
                        .map(|_| {
                            let sum = (0..self.size).map(|_| values[rng.below(self.size) as usize]);
                            sum.sum::<f64>()
                        })
                        .collect()
                })
                .collect(),
        }
    }
}

/// The BCa interval at `confidence` for the mean of `values`, from the sums `resampled` of
/// its resamples in the scale of [`unit_scaled`]`(values)` ([`Resamples::scaled_sums`]), each
/// resample's mean being its sum divided by `divisor`. `None` when it is undefined (the
/// resampled means all on one side of the estimate, or no spread in the jackknife).
///
/// Dividing by `divisor > 0` keeps the order of the sums (it is correctly rounded, so
/// monotone), so the means' order statistics are the sums' divided, and the means below the
/// estimate are the sums below a threshold: only the two order statistics each quantile needs
/// and a few dozen thresholds' trials are divided, not every resample.
pub(super) fn bca_interval_scaled(
    values: &[f64],
    mut resampled: Vec<f64>,
    divisor: f64,
    confidence: f64,
) -> Option<(f64, f64)> {
    // On values scaled by a power of two: the same comparisons and quantiles, and no sum
    // or cube of a jackknife deviation that overflows.
    let (values, exponent) = unit_scaled(values);
    let n = values.len() as f64;
    let b = resampled.len() as f64;
    let estimate = values.iter().sum::<f64>() / n;
    // Bias: the share of resampled means below the estimate, ties counted half.
    let below_at = largest_where(|s| s / divisor < estimate);
    let at_most_at = largest_where(|s| s / divisor <= estimate);
    let (mut below, mut at_most) = (0usize, 0usize);
    for &t in &resampled {
        below += usize::from(t <= below_at);
        at_most += usize::from(t <= at_most_at);
    }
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
    let (lower, upper) = two_quantiles(&mut resampled, low, high, divisor);
    let (lower, upper) = (libm::ldexp(lower, exponent), libm::ldexp(upper, exponent));
    Some((lower, upper))
}

/// The largest finite `x` where `holds(x)`, for a `holds` that is true up to some point in
/// `f64::total_cmp`'s order and false after it (−∞ if it holds nowhere, ∞ if everywhere):
/// bisected over the order's bit patterns, at most 64 trials. Signed zeros must agree.
fn largest_where(holds: impl Fn(f64) -> bool) -> f64 {
    const SIGN: u64 = 1 << 63;
    let key = |x: f64| {
        let bits = x.to_bits();
        if bits & SIGN != 0 { !bits } else { bits | SIGN }
    };
    let value = |k: u64| f64::from_bits(if k & SIGN != 0 { k & !SIGN } else { !k });
    if !holds(f64::MIN) {
        return f64::NEG_INFINITY;
    }
    if holds(f64::MAX) {
        return f64::INFINITY;
    }
    let (mut lo, mut hi) = (key(f64::MIN), key(f64::MAX));
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if holds(value(mid)) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    value(lo)
}

/// The `low` and `high` quantiles ([`interpolated`]'s, `low ≤ high`) of `values` divided by
/// `divisor`, the two order statistics each needs found in one pass (Floyd & Rivest's idea,
/// 1975): a sample of every [`SAMPLE_STRIDE`]-th value brackets each pair's ranks with a
/// margin of four standard deviations, one pass counts the values below each bracket and keeps
/// those inside it, and the ranks are selected among the few kept. Where a bracket misses
/// (rarely), a bound is a zero, or for few values, both are selected in full. Exactly the
/// numbers of a sort either way.
fn two_quantiles(values: &mut [f64], low: f64, high: f64, divisor: f64) -> (f64, f64) {
    let [lo, hi] = bracketed(values, low, high).unwrap_or_else(|| selected(values, low, high));
    let n = values.len();
    (
        interpolated(n, low, lo, divisor),
        interpolated(n, high, hi, divisor),
    )
}

/// The two order statistics of each quantile by selections over all of `values`.
fn selected(values: &mut [f64], low: f64, high: f64) -> [(f64, f64); 2] {
    [order_pair(values, low), order_pair(values, high)]
}

/// Where the `p` quantile of `n` values falls: the rank of the order statistic below it.
fn rank_below(n: usize, p: f64) -> usize {
    ((p * (n - 1) as f64).floor() as usize).min(n - 1)
}

/// The `p` quantile of `n` values whose order statistics around it are `(at_i, at_j)`, the
/// values divided by `divisor`: linear interpolation at position `p·(n − 1)` (NumPy's and
/// SciPy's default).
fn interpolated(n: usize, p: f64, (at_i, at_j): (f64, f64), divisor: f64) -> f64 {
    let position = p * (n - 1) as f64;
    let (at_i, at_j) = (at_i / divisor, at_j / divisor);
    at_i + (position - rank_below(n, p) as f64) * (at_j - at_i)
}

/// [`two_quantiles`]'s order statistics by brackets, `None` where they do not serve.
fn bracketed(values: &mut [f64], low: f64, high: f64) -> Option<[(f64, f64); 2]> {
    let n = values.len();
    // Positions of the order statistics each quantile interpolates between.
    let ranks = |p: f64| {
        let i = rank_below(n, p);
        (i, (i + 1).min(n - 1))
    };
    if n < 32 * SAMPLE_STRIDE || !(0.0..=1.0).contains(&low) || !(low..=1.0).contains(&high) {
        return None;
    }
    let mut sample: Vec<f64> = values.iter().step_by(SAMPLE_STRIDE).copied().collect();
    let m = sample.len();
    // The sample's ranks around a rank, a margin of 4 standard deviations of where it falls
    // (a miss costs only time; `None` past the ends), and how many values the bracket should
    // hold.
    let bracket = |(i, j): (usize, usize)| {
        let q = i as f64 / n as f64;
        let margin = 4.0 * (m as f64 * q * (1.0 - q)).sqrt() + 2.0;
        let from = (i as f64 / SAMPLE_STRIDE as f64 - margin).floor();
        let to = (j as f64 / SAMPLE_STRIDE as f64 + margin).ceil();
        let expected = ((to - from + 1.0) * SAMPLE_STRIDE as f64) as usize;
        let from = (from >= 0.0).then_some(from as usize);
        let to = (to < m as f64).then_some(to as usize);
        (from, to, expected)
    };
    let (lo_ranks, hi_ranks) = (ranks(low), ranks(high));
    let ((lo_from, Some(lo_to), lo_expected), (Some(hi_from), hi_to, hi_expected)) =
        (bracket(lo_ranks), bracket(hi_ranks))
    else {
        // An inner bound past the sample's ends: the brackets meet.
        return None;
    };
    if hi_from <= lo_to {
        return None;
    }
    // The sample's order statistics at those ranks, in rising order, each selected among the
    // values above the one before (not a sort: four selections).
    let mut start = 0;
    let mut at = |rank: usize| {
        let (_, &mut x, _) = sample[start..].select_nth_unstable_by(rank - start, f64::total_cmp);
        start = rank + 1;
        x
    };
    let lo_from = lo_from.map_or(f64::NEG_INFINITY, &mut at);
    let lo_to = at(lo_to);
    let hi_from = at(hi_from);
    let hi_to = hi_to.map_or(f64::INFINITY, &mut at);
    let (lo, hi) = ((lo_from, lo_to, lo_expected), (hi_from, hi_to, hi_expected));
    // Compared as `f64`s, which order finite values as `total_cmp` does but for the two zeros:
    // the same counts where no bound is a zero.
    if hi.0 <= lo.1 || [lo.0, lo.1, hi.0, hi.1].contains(&0.0) {
        // The brackets meet (the two quantiles are close), or a bound is a zero.
        return None;
    }
    // One pass without branches: every value is written at the end of each bracket's list,
    // which grows only when the value is inside (past the room made for it, the bracket
    // holds more than it should, and is given up).
    let (mut below_lo, mut below_hi, mut unordered) = (0usize, 0usize, 0usize);
    let (mut in_lo, mut in_hi) = (vec![0.0; 2 * lo.2 + 64], vec![0.0; 2 * hi.2 + 64]);
    let (mut lo_len, mut hi_len) = (0usize, 0usize);
    let (lo_last, hi_last) = (in_lo.len() - 1, in_hi.len() - 1);
    for &x in values.iter() {
        below_lo += usize::from(x < lo.0);
        below_hi += usize::from(x < hi.0);
        unordered += usize::from(x.is_nan());
        in_lo[lo_len.min(lo_last)] = x;
        lo_len += usize::from((lo.0 <= x) & (x <= lo.1));
        in_hi[hi_len.min(hi_last)] = x;
        hi_len += usize::from((hi.0 <= x) & (x <= hi.1));
    }
    if unordered > 0 || lo_len >= lo_last || hi_len >= hi_last {
        return None;
    }
    in_lo.truncate(lo_len);
    in_hi.truncate(hi_len);
    let pick = |kept: &mut [f64], below: usize, (i, j): (usize, usize)| {
        // Both order statistics inside the bracket, else not found here.
        if i < below || j >= below + kept.len() {
            return None;
        }
        let (_, &mut at_i, above) = kept.select_nth_unstable_by(i - below, f64::total_cmp);
        let at_j = if j > i {
            above.iter().copied().min_by(f64::total_cmp).unwrap_or(at_i)
        } else {
            at_i
        };
        Some((at_i, at_j))
    };
    Some([
        pick(&mut in_lo, below_lo, lo_ranks)?,
        pick(&mut in_hi, below_hi, hi_ranks)?,
    ])
}

/// Every how many resampled means [`two_quantiles`] samples.
const SAMPLE_STRIDE: usize = 32;

/// The two order statistics the `p` quantile of `values` interpolates between ([`interpolated`]),
/// selected, not sorted for (linear time: a family of pairs takes two quantiles of each
/// pair's resamples).
fn order_pair(values: &mut [f64], p: f64) -> (f64, f64) {
    let i = rank_below(values.len(), p);
    let (_, &mut at_i, above) = values.select_nth_unstable_by(i, f64::total_cmp);
    let at_j = above.iter().copied().min_by(f64::total_cmp).unwrap_or(at_i);
    (at_i, at_j)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`bca_interval_scaled`] from resampled means in the scale of `values` themselves (as
    /// sums of one).
    fn bca_interval(values: &[f64], resampled: Vec<f64>, confidence: f64) -> Option<(f64, f64)> {
        let exponent = unit_scaled(values).1;
        let scaled = resampled
            .iter()
            .map(|&t| libm::ldexp(t, -exponent))
            .collect();
        bca_interval_scaled(values, scaled, 1.0, confidence)
    }

    /// The `p` quantile of `values`, by selections.
    fn quantile(values: &mut [f64], p: f64) -> f64 {
        let pair = order_pair(values, p);
        interpolated(values.len(), p, pair, 1.0)
    }

    const DIFFERENCES: [f64; 10] = [0.8, 0.3, 1.2, -0.2, 1.3, 0.8, 1.2, 0.3, 1.3, 1.1];

    /// `numpy.random.default_rng(11).integers(0, 10, size=(25, 10))`.
    const RESAMPLES: [[usize; 10]; 25] = [
        [1, 1, 7, 4, 5, 6, 7, 0, 4, 1],
        [4, 9, 5, 0, 5, 1, 7, 9, 9, 6],
        [8, 3, 1, 5, 4, 6, 9, 2, 8, 1],
        [3, 7, 2, 6, 4, 5, 9, 8, 8, 5],
        [9, 9, 1, 2, 3, 5, 8, 4, 9, 3],
        [9, 5, 7, 2, 5, 8, 8, 8, 9, 1],
        [7, 4, 6, 2, 0, 0, 9, 8, 3, 4],
        [2, 1, 8, 6, 0, 2, 5, 9, 9, 2],
        [6, 0, 1, 2, 4, 3, 7, 4, 3, 9],
        [6, 6, 7, 3, 8, 0, 3, 1, 0, 9],
        [0, 4, 8, 6, 8, 0, 4, 0, 1, 8],
        [0, 5, 0, 3, 9, 3, 3, 0, 7, 1],
        [4, 0, 0, 8, 0, 4, 4, 1, 6, 7],
        [9, 1, 9, 0, 1, 5, 8, 8, 7, 0],
        [4, 8, 5, 1, 6, 0, 6, 0, 3, 2],
        [9, 7, 6, 4, 2, 8, 9, 2, 2, 3],
        [4, 2, 4, 9, 3, 9, 5, 3, 9, 4],
        [7, 3, 9, 7, 8, 0, 1, 0, 5, 4],
        [9, 2, 1, 8, 3, 7, 2, 5, 0, 6],
        [9, 6, 8, 7, 5, 9, 4, 1, 5, 6],
        [1, 1, 6, 4, 4, 7, 6, 8, 1, 7],
        [5, 0, 0, 3, 6, 1, 5, 9, 1, 1],
        [9, 2, 8, 3, 7, 0, 6, 8, 3, 6],
        [2, 1, 0, 4, 5, 0, 2, 6, 3, 2],
        [0, 0, 6, 1, 8, 5, 2, 6, 1, 3],
    ];

    /// SciPy 1.17.1: `bootstrap((d,), np.mean, method="BCa", n_resamples=0,
    /// bootstrap_result=…)` given the means of these resamples.
    #[test]
    fn bca_matches_scipy_on_fixed_resamples() {
        let means: Vec<f64> = RESAMPLES
            .iter()
            .map(|r| r.iter().map(|&i| DIFFERENCES[i]).sum::<f64>() / 10.0)
            .collect();
        let (lower, upper) = bca_interval(&DIFFERENCES, means, 0.95).unwrap();
        assert!(
            (lower / 0.472_759_799_485_179_2 - 1.0).abs() < 1e-10,
            "{lower}"
        );
        assert!(
            (upper / 1.007_847_173_841_647_7 - 1.0).abs() < 1e-10,
            "{upper}"
        );
    }

    #[test]
    fn resamples_draw_every_value_evenly() {
        let values: Vec<f64> = (0..5).map(f64::from).collect();
        let spec = Bootstrap {
            resamples: 4_000,
            seed: 9,
        };
        let sums = Resamples::new(5, &spec).scaled_sums(&values);
        assert_eq!(sums, Resamples::new(5, &spec).scaled_sums(&values));
        // In the values' unit scale: divided by 8, the power of two above the largest, 4.
        assert_eq!(unit_scaled(&values).1, 3);
        let grand = sums.iter().sum::<f64>() / 5.0 / sums.len() as f64 * 8.0;
        // Mean of the resample means: 2, with SE √2/√5/√4000 ≈ 0.01.
        assert!((grand - 2.0).abs() < 0.05, "{grand}");
    }

    /// A table of draws and draws made anew give the same resamples.
    #[test]
    fn the_table_and_fresh_draws_agree() {
        let values: Vec<f64> = (0..7).map(|i| f64::from(i) * 1.5 - 2.0).collect();
        let spec = Bootstrap {
            resamples: 300,
            seed: 4,
        };
        let tabled = Resamples::new(7, &spec);
        assert!(tabled.table.is_some());
        let fresh = Resamples {
            table: None,
            ..Resamples::new(7, &spec)
        };
        assert_eq!(tabled.scaled_sums(&values), fresh.scaled_sums(&values));
    }

    /// Reading the table once for several samples gives each the sums it gets alone.
    #[test]
    fn sums_of_several_samples_are_each_samples_own() {
        let spec = Bootstrap {
            resamples: 500,
            seed: 2,
        };
        let samples: Vec<Vec<f64>> = (0..5)
            .map(|k| {
                (0..9)
                    .map(|i| f64::from(i * k) * 0.7 - 3e5 * f64::from(k))
                    .collect()
            })
            .collect();
        let refs: Vec<&[f64]> = samples.iter().map(Vec::as_slice).collect();
        for resamples in [
            Resamples::new(9, &spec),
            Resamples {
                table: None,
                ..Resamples::new(9, &spec)
            },
        ] {
            let each = resamples.scaled_sums_of_each(&refs);
            for (sample, sums) in samples.iter().zip(&each) {
                // Resample by resample from the bootstrap stream, as one sample alone.
                let (values, _) = unit_scaled(sample);
                let mut rng = StreamRng::new(2, 0, Stream::Bootstrap);
                let alone: Vec<f64> = (0..500)
                    .map(|_| (0..9).map(|_| values[rng.below(9) as usize]).sum())
                    .collect();
                assert_eq!(sums, &alone);
            }
        }
    }

    fn sorted_copy(values: &[f64]) -> Vec<f64> {
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        sorted
    }

    /// The `p` quantile of `sorted` by interpolation at `p·(n − 1)`, NumPy's definition.
    fn sorted_quantile(sorted: &[f64], p: f64) -> f64 {
        let n = sorted.len();
        let position = p * (n - 1) as f64;
        let i = (position.floor() as usize).min(n - 1);
        let j = (i + 1).min(n - 1);
        sorted[i] + (position - i as f64) * (sorted[j] - sorted[i])
    }

    /// `got` is the `low` and `high` quantiles of `sorted`, bit for bit.
    fn assert_sorted_quantiles(got: (f64, f64), sorted: &[f64], (low, high): (f64, f64), at: &str) {
        let want = (sorted_quantile(sorted, low), sorted_quantile(sorted, high));
        assert_eq!(
            (got.0.to_bits(), got.1.to_bits()),
            (want.0.to_bits(), want.1.to_bits()),
            "{at}, {low}–{high}"
        );
    }

    /// Quickselect gives the order statistics a sort gives, ties and signed zeros included.
    #[test]
    fn quantile_is_the_sorted_interpolation_everywhere() {
        let mut rng = StreamRng::new(5, 0, Stream::Bootstrap);
        for n in [1usize, 2, 3, 9, 17, 100, 1001] {
            // Few distinct values, so that ties are common.
            let values: Vec<f64> = (0..n)
                .map(|_| match rng.below(5) {
                    0 => -0.0,
                    1 => 0.0,
                    k => f64::from(k) * rng.uniform(),
                })
                .collect();
            let sorted = sorted_copy(&values);
            for step in 0..=200 {
                let p = f64::from(step) / 200.0;
                let expected = sorted_quantile(&sorted, p);
                let got = quantile(&mut values.clone(), p);
                assert_eq!(got.to_bits(), expected.to_bits(), "n {n}, p {p}");
            }
        }
    }

    /// The bracketed pair of quantiles is the pair a sort gives, bit for bit, on sizes
    /// above and below where bracketing starts, with ties, signed zeros and far tails.
    #[test]
    fn two_quantiles_are_the_full_selections() {
        let mut rng = StreamRng::new(8, 0, Stream::Bootstrap);
        for n in [10usize, 511, 1023, 1024, 1100, 9_999, 20_000] {
            let values: Vec<f64> = (0..n)
                .map(|_| match rng.below(7) {
                    0 => -0.0,
                    1 => 0.0,
                    2 => 1e300 * rng.uniform(),
                    k => f64::from(k) * rng.uniform() - 3.0,
                })
                .collect();
            let sorted = sorted_copy(&values);
            for (low, high) in [
                (0.025, 0.975),
                (0.0, 1.0),
                (0.001, 0.999),
                (0.3, 0.31),
                (0.5, 0.5),
                (0.0001, 0.9),
                (0.9, 0.2),
            ] {
                let got = two_quantiles(&mut values.clone(), low, high, 1.0);
                assert_sorted_quantiles(got, &sorted, (low, high), &format!("n {n}"));
            }
        }
    }

    /// Where a BCa interval's levels are, on resampled means of continuous values, the
    /// brackets serve (the full selections are only the fallback).
    #[test]
    fn brackets_find_the_outer_quantiles() {
        let mut rng = StreamRng::new(9, 0, Stream::Bootstrap);
        let values: Vec<f64> = (0..9_999).map(|_| rng.uniform() - 0.3).collect();
        for (low, high) in [(0.025, 0.975), (0.001, 0.999), (0.0, 1.0), (0.2, 0.6)] {
            let got = bracketed(&mut values.clone(), low, high).expect("bracketed");
            assert_eq!(
                got,
                selected(&mut values.clone(), low, high),
                "{low}–{high}"
            );
        }
    }

    /// Sums a few ulps apart, which division by the resample size often rounds to one mean:
    /// ties among the means that are not ties among the sums, and signed zeros.
    fn crowded_sums(rng: &mut StreamRng, n: usize) -> Vec<f64> {
        (0..n)
            .map(|_| match rng.below(6) {
                0 => -0.0,
                1 => 0.0,
                2 => -1e-310,
                k => {
                    let base = f64::from(k) * 0.37 - 1.2;
                    f64::from_bits(base.to_bits() + u64::from(rng.below(8)))
                }
            })
            .collect()
    }

    /// The quantiles of the sums' order statistics divided are those of the means themselves
    /// (the sums divided one by one, then sorted), bit for bit.
    #[test]
    fn quantiles_of_sums_are_the_quantiles_of_their_means() {
        let mut rng = StreamRng::new(12, 0, Stream::Bootstrap);
        for n in [3usize, 1023, 9_999] {
            let sums = crowded_sums(&mut rng, n);
            for divisor in [1.0, 3.0, 7.0, 20.0, 9_999.0] {
                let means: Vec<f64> = sums.iter().map(|s| s / divisor).collect();
                let sorted = sorted_copy(&means);
                for (low, high) in [(0.025, 0.975), (0.0, 1.0), (0.4, 0.45), (0.31, 0.3)] {
                    let got = two_quantiles(&mut sums.clone(), low, high, divisor);
                    let context = format!("n {n}, divisor {divisor}");
                    assert_sorted_quantiles(got, &sorted, (low, high), &context);
                }
            }
        }
    }

    /// The sums at or below the thresholds are the resamples whose means are below (at most)
    /// the estimate, for estimates at, between and around the means, zeros among them.
    #[test]
    fn thresholds_on_sums_count_the_means_below_the_estimate() {
        let mut rng = StreamRng::new(13, 0, Stream::Bootstrap);
        let sums = crowded_sums(&mut rng, 2_000);
        for divisor in [1.0, 7.0, 20.0, 9_999.0] {
            let means: Vec<f64> = sums.iter().map(|s| s / divisor).collect();
            let mut estimates: Vec<f64> = means.iter().step_by(97).copied().collect();
            estimates.extend(
                estimates
                    .clone()
                    .iter()
                    .flat_map(|&e| [e.next_up(), e.next_down()]),
            );
            estimates.extend([0.0, -0.0, f64::MAX, f64::MIN, f64::INFINITY, -1e300]);
            for e in estimates {
                let below = largest_where(|s| s / divisor < e);
                let at_most = largest_where(|s| s / divisor <= e);
                let count = |t: f64| sums.iter().filter(|&&s| s <= t).count();
                assert_eq!(
                    count(below),
                    means.iter().filter(|&&m| m < e).count(),
                    "{e} / {divisor}"
                );
                assert_eq!(
                    count(at_most),
                    means.iter().filter(|&&m| m <= e).count(),
                    "{e} / {divisor}"
                );
            }
        }
    }

    #[test]
    fn quantile_interpolates_between_order_statistics() {
        let values = [8.0, 2.0, 1.0, 4.0];
        assert_eq!(quantile(&mut values.clone(), 0.0), 1.0);
        assert_eq!(quantile(&mut values.clone(), 1.0), 8.0);
        assert!((quantile(&mut values.clone(), 0.5) - 3.0).abs() < 1e-15);
        assert!((quantile(&mut values.clone(), 0.9) - (4.0 + 0.7 * 4.0)).abs() < 1e-15);
    }
}
