//! The probability arithmetic: Boltzmann exploration, the policy-shaping factor and their
//! combination, all numerically stable (no NaN, no 0/0) for any finite Q, any δ and τ > 0.
//!
//! `libm` and this module's own `exp_fast_lanes` are used rather than the platform's
//! `exp`/`ln`, so results are bit-identical on every machine.

use crate::task::ActionSet;

/// Four entries, one per action in index order; unavailable actions hold 0.
pub type Probs = [f64; 4];

/// The four lanes `[f(0), f(1), f(2), f(3)]`, always inlined: `array::map` and
/// `array::from_fn` are calls of their own once the step they sit in grows large, and the
/// step is where these lanes are formed.
#[inline(always)]
pub fn lanes(f: impl Fn(usize) -> f64) -> Probs {
    [f(0), f(1), f(2), f(3)]
}

/// Largest magnitude a logit may take: keeps `x − max` finite when Q/τ overflows.
const LOGIT_LIMIT: f64 = 1e300;
/// Below this a sum of weights is recomputed in log space.
const UNDERFLOW_GUARD: f64 = 1e-290;

/// `Pr_c(a) = C^δ / (C^δ + (1−C)^δ)` as the logistic `σ(δ · ln(C/(1−C)))`, with its log.
/// δ = 0 gives exactly 0.5 for every C, including C = 1 and C = 0.5.
pub fn pr_c(delta: i64, c: f64) -> (f64, f64) {
    if delta == 0 || c == 0.5 {
        return (0.5, -core::f64::consts::LN_2);
    }
    let l = if c >= 1.0 {
        f64::INFINITY
    } else {
        libm::log(c / (1.0 - c))
    };
    let z = delta as f64 * l;
    if z.is_infinite() {
        return if z > 0.0 {
            (1.0, 0.0)
        } else {
            (0.0, f64::NEG_INFINITY)
        };
    }
    (sigmoid(z), log_sigmoid(z))
}

fn sigmoid(z: f64) -> f64 {
    if z >= 0.0 {
        1.0 / (1.0 + libm::exp(-z))
    } else {
        let e = libm::exp(z);
        e / (1.0 + e)
    }
}

/// `ln σ(z) = −softplus(−z)`, accurate at both ends.
fn log_sigmoid(z: f64) -> f64 {
    if z >= 0.0 {
        -libm::log1p(libm::exp(-z))
    } else {
        z - libm::log1p(libm::exp(z))
    }
}

fn clamp_logit(x: f64) -> f64 {
    x.clamp(-LOGIT_LIMIT, LOGIT_LIMIT)
}

#[inline]
fn has(mask: ActionSet, i: usize) -> bool {
    mask.0 >> i & 1 == 1
}

/// For every 4-bit mask, `inside` on its actions and `outside` elsewhere: applying a mask by
/// arithmetic with a row instead of a branch per action.
const fn mask_table<T: Copy>(inside: T, outside: T) -> [[T; 4]; 16] {
    let mut t = [[outside; 4]; 16];
    let mut m = 0;
    while m < 16 {
        let mut i = 0;
        while i < 4 {
            if m >> i & 1 == 1 {
                t[m][i] = inside;
            }
            i += 1;
        }
        m += 1;
    }
    t
}

/// Multiplied by a row, it zeroes the actions outside the mask.
const MASK_ONES: [[f64; 4]; 16] = mask_table(1.0, 0.0);

/// `1.0`/`0.0` per action of `mask`.
#[inline]
fn mask_ones(mask: ActionSet) -> &'static Probs {
    &MASK_ONES[usize::from(mask.0 & 15)]
}

/// `max` for values known not to be NaN: one instruction, where `f64::max` spends several
/// on NaN handling.
#[inline]
fn max_of(a: f64, b: f64) -> f64 {
    if a > b { a } else { b }
}

/// `exp(x_a − max)` over `mask`, 0 elsewhere, and their sum. `mask` must not be empty and
/// the logits must not be NaN.
#[inline(always)]
fn shifted_exp(logits: &Probs, mask: ActionSet) -> (Probs, f64) {
    let masked = masked_values(logits, mask);
    let m = max_of(max_of(masked[0], masked[1]), max_of(masked[2], masked[3]));
    if m == f64::NEG_INFINITY {
        // Every logit is −∞: no information, so uniform over the mask.
        return (*mask_ones(mask), f64::from(mask.len()));
    }
    let d = lanes(|i| masked[i] - m);
    // τ at its floor puts every gap but the maximum's past the underflow: all the weight is
    // on the maximum, with no exponential to wait for. Runs settle there and stay, so the
    // branch predicts well.
    let one_hot = d
        .iter()
        .fold(true, |all, &x| all & ((x == 0.0) | (x < EXP_UNDERFLOW)));
    let out = if one_hot {
        lanes(|i| if d[i] == 0.0 { 1.0 } else { 0.0 })
    } else {
        exp_of_gaps(&d, mask)
    };
    (out, (out[0] + out[1]) + (out[2] + out[3]))
}

/// `e^d` over `mask`, 0 elsewhere, for gaps `d ≤ 0` that are −∞ outside the mask.
///
/// All four lanes, the lanes outside the mask (−∞ there, so NaN) then cleared by their bits.
/// Which action holds the maximum is random, so a branch per action (skip the maximum's
/// `exp(0)`, skip the masked ones) mispredicts: it cost a sixth of the step.
#[inline(always)]
fn exp_of_gaps(d: &Probs, mask: ActionSet) -> Probs {
    let e = exp_fast_lanes(*d);
    let keep = &MASK_BITS[usize::from(mask.0 & 15)];
    let mut out = lanes(|i| f64::from_bits(e[i].to_bits() & keep[i]));
    // Cleared the same way, the lanes outside the mask read +0 and pass.
    let in_range = (0..4).fold(true, |all, i| {
        all & (f64::from_bits(d[i].to_bits() & keep[i]) >= EXP_FAST_MIN)
    });
    if !in_range {
        weights_past_exp_fast(&mut out, d, mask);
    }
    out
}

/// The weights [`exp_fast_lanes`] cannot give: below [`EXP_FAST_MIN`] (τ tiny), and −∞ (a
/// weight of 0 in log space). `libm` gives the subnormal ones; past [`EXP_UNDERFLOW`] its
/// answer is 0, written here without the call.
#[cold]
fn weights_past_exp_fast(out: &mut Probs, d: &Probs, mask: ActionSet) {
    for (i, (o, &x)) in out.iter_mut().zip(d).enumerate() {
        if has(mask, i) && x < EXP_FAST_MIN {
            *o = exp_past_fast(x);
        }
    }
}

/// `e^x` for `x` below [`EXP_FAST_MIN`] (−∞ included): `libm`'s, or 0 past [`EXP_UNDERFLOW`],
/// where that is `libm`'s answer.
#[cold]
fn exp_past_fast(x: f64) -> f64 {
    if x < EXP_UNDERFLOW { 0.0 } else { libm::exp(x) }
}

/// `e^x` lane by lane for any `x ≤ 0`, −∞ included: [`exp_fast_lanes`] where it holds,
/// [`exp_past_fast`] below. For softmaxes outside the learner (`teacher-fit`'s shares).
#[inline(always)]
pub(crate) fn exp_of_nonpositive(x: Probs) -> Probs {
    let mut e = exp_fast_lanes(x);
    if x.iter().any(|&v| v < EXP_FAST_MIN) {
        for (e, &x) in e.iter_mut().zip(&x) {
            if x < EXP_FAST_MIN {
                *e = exp_past_fast(x);
            }
        }
    }
    e
}

/// All-ones bits on the mask's actions, zero elsewhere: `and`-ed with a weight's bits it
/// clears the weight whatever it held (NaN included).
const MASK_BITS: [[u64; 4]; 16] = mask_table(u64::MAX, 0);

/// The largest of `values` over `mask` (`−∞` for an empty mask); the values must not be NaN.
#[inline]
pub fn max_over(values: &Probs, mask: ActionSet) -> f64 {
    let v = masked_values(values, mask);
    // A balanced tree: two levels of dependent `max` instead of three.
    max_of(max_of(v[0], v[1]), max_of(v[2], v[3]))
}

/// `values` with the actions outside `mask` set to `−∞` (the values must be finite or −∞).
#[inline(always)]
fn masked_values(values: &Probs, mask: ActionSet) -> Probs {
    let excluded = &MASK_EXCLUDED[usize::from(mask.0 & 15)];
    lanes(|i| values[i] + excluded[i])
}

/// Added to a row, it removes the actions outside the mask from a maximum.
const MASK_EXCLUDED: [[f64; 4]; 16] = mask_table(0.0, f64::NEG_INFINITY);

/// `2^(j/64)` for `j` in `0..64`, correctly rounded (checked against `libm::exp2` in the tests).
const EXP2_SIXTY_FOURTHS: [u64; 64] = [
    0x3ff0000000000000,
    0x3ff02c9a3e778061,
    0x3ff059b0d3158574,
    0x3ff0874518759bc8,
    0x3ff0b5586cf9890f,
    0x3ff0e3ec32d3d1a2,
    0x3ff11301d0125b51,
    0x3ff1429aaea92de0,
    0x3ff172b83c7d517b,
    0x3ff1a35beb6fcb75,
    0x3ff1d4873168b9aa,
    0x3ff2063b88628cd6,
    0x3ff2387a6e756238,
    0x3ff26b4565e27cdd,
    0x3ff29e9df51fdee1,
    0x3ff2d285a6e4030b,
    0x3ff306fe0a31b715,
    0x3ff33c08b26416ff,
    0x3ff371a7373aa9cb,
    0x3ff3a7db34e59ff7,
    0x3ff3dea64c123422,
    0x3ff4160a21f72e2a,
    0x3ff44e086061892d,
    0x3ff486a2b5c13cd0,
    0x3ff4bfdad5362a27,
    0x3ff4f9b2769d2ca7,
    0x3ff5342b569d4f82,
    0x3ff56f4736b527da,
    0x3ff5ab07dd485429,
    0x3ff5e76f15ad2148,
    0x3ff6247eb03a5585,
    0x3ff6623882552225,
    0x3ff6a09e667f3bcd,
    0x3ff6dfb23c651a2f,
    0x3ff71f75e8ec5f74,
    0x3ff75feb564267c9,
    0x3ff7a11473eb0187,
    0x3ff7e2f336cf4e62,
    0x3ff82589994cce13,
    0x3ff868d99b4492ed,
    0x3ff8ace5422aa0db,
    0x3ff8f1ae99157736,
    0x3ff93737b0cdc5e5,
    0x3ff97d829fde4e50,
    0x3ff9c49182a3f090,
    0x3ffa0c667b5de565,
    0x3ffa5503b23e255d,
    0x3ffa9e6b5579fdbf,
    0x3ffae89f995ad3ad,
    0x3ffb33a2b84f15fb,
    0x3ffb7f76f2fb5e47,
    0x3ffbcc1e904bc1d2,
    0x3ffc199bdd85529c,
    0x3ffc67f12e57d14b,
    0x3ffcb720dcef9069,
    0x3ffd072d4a07897c,
    0x3ffd5818dcfba487,
    0x3ffda9e603db3285,
    0x3ffdfc97337b9b5f,
    0x3ffe502ee78b3ff6,
    0x3ffea4afa2a490da,
    0x3ffefa1bee615a27,
    0x3fff50765b6e4540,
    0x3fffa7c1819e90d8,
];

/// Below this `e^x` nears the subnormal range, where the scaling in [`exp_fast_lanes`] does
/// not hold.
const EXP_FAST_MIN: f64 = -708.0;
/// Below this `libm::exp` is exactly 0 (its threshold is −745.13…), so the softmax clears
/// these weights itself: with τ at its floor most gaps are far past it.
const EXP_UNDERFLOW: f64 = -746.0;

/// `e^x` lane by lane for `x` in `[−708, 0]` (the shifted logits of a softmax), within 1 ulp
/// of `libm::exp`; other lanes hold garbage (NaN for −∞) for the caller to replace.
///
/// The Boltzmann step is the learner's critical path, and `libm::exp` spends a division and a
/// five-deep polynomial on it. This is a reduction by `ln 2 / 64`, a table of `2^(j/64)` and a
/// degree-5 polynomial in Estrin form: half the latency, no division, no branch. Like `libm`
/// it is plain IEEE arithmetic, so it gives the same bits on every machine. Below −708 the
/// result nears the subnormal range, where its scaling does not hold: callers use `libm`.
/// `exp(0)` is exactly 1, so the softmax's maximum needs no special case.
#[inline(always)]
fn exp_fast_lanes(x: Probs) -> Probs {
    // Adding 1.5 · 2⁵² rounds to the nearest integer and leaves it in the low mantissa bits.
    const ROUND: f64 = 6_755_399_441_055_744.0;
    const SIXTY_FOUR_OVER_LN2: f64 = 92.332_482_616_893_66;
    // ln 2 / 64 split so that `k · HI` is exact for every |k| < 2¹⁷.
    const LN2_OVER_64_HI: f64 = f64::from_bits(0x3f86_2e42_fe00_0000);
    const LN2_OVER_64_LO: f64 = f64::from_bits(0x3dbf_473d_e6af_278f);
    let shifted = lanes(|i| x[i] * SIXTY_FOUR_OVER_LN2 + ROUND);
    let k_float = lanes(|i| shifted[i] - ROUND);
    let k_bits = [
        shifted[0].to_bits(),
        shifted[1].to_bits(),
        shifted[2].to_bits(),
        shifted[3].to_bits(),
    ];
    // |r| ≤ ln 2 / 128, where the degree-5 Taylor polynomial is exact to 4e-17.
    let r = lanes(|i| (x[i] - k_float[i] * LN2_OVER_64_HI) - k_float[i] * LN2_OVER_64_LO);
    // e^r − 1: kept apart from the 1 so its rounding errors stay relative to a small number.
    let expm1 = lanes(|i| {
        let r = r[i];
        let r2 = r * r;
        r + r2 * ((0.5 + r * (1.0 / 6.0)) + r2 * (1.0 / 24.0 + r * (1.0 / 120.0)))
    });
    lanes(|i| {
        let t = f64::from_bits(EXP2_SIXTY_FOURTHS[(k_bits[i] & 63) as usize]);
        let mantissa = t + t * expm1[i];
        // Multiply by 2^(k div 64) by adding to the exponent field (the result stays normal):
        // bits 6.. of k are bits 6.. of the shifted value, so a 64-bit shift pair extracts them.
        f64::from_bits(mantissa.to_bits().wrapping_add((k_bits[i] >> 6) << 52))
    })
}

/// Above this `e^x` nears `f64::MAX` (its logarithm is 709.78…), past [`exp_fast_lanes`]'s
/// exponent arithmetic.
const EXP_FAST_MAX: f64 = 709.0;

/// `e^x` for one `x` outside the learner (the simulated human's delays): [`exp_fast_lanes`]
/// where it holds, so the same bits on every machine; `libm`'s beyond, NaN and ±∞ included.
#[inline]
pub(crate) fn exp(x: f64) -> f64 {
    if (EXP_FAST_MIN..=EXP_FAST_MAX).contains(&x) {
        exp_fast_lanes([x; 4])[0]
    } else {
        libm::exp(x)
    }
}

/// A distribution before normalisation: non-negative weights (0 outside the actions it is
/// over) and their total. The step samples from the weights directly, so the divisions that
/// turn them into probabilities happen only when someone looks.
#[derive(Debug, Clone, Copy, Default)]
pub struct Weights {
    pub w: Probs,
    pub total: f64,
}

/// Two distributions are equal when their probabilities are: a recorded one (normalised)
/// equals the weights it was computed from.
impl PartialEq for Weights {
    fn eq(&self, other: &Self) -> bool {
        self.probs() == other.probs()
    }
}

impl Weights {
    /// Already normalised probabilities.
    pub fn normalised(probs: Probs) -> Self {
        Weights {
            w: probs,
            total: 1.0,
        }
    }

    /// The probabilities: one division and four products (a division per entry would make
    /// the divider a bottleneck). All 0 for an empty distribution.
    pub fn probs(&self) -> Probs {
        if self.total > 0.0 {
            let inverse = 1.0 / self.total;
            lanes(|i| self.w[i] * inverse)
        } else {
            [0.0; 4]
        }
    }

    /// Whether the total is large enough to divide by safely (and finite).
    fn well_scaled(&self) -> bool {
        self.total >= UNDERFLOW_GUARD && self.total <= f64::MAX
    }
}

/// `softmax(logits)` over `mask`.
fn softmax(logits: &Probs, mask: ActionSet) -> Probs {
    let (w, total) = shifted_exp(logits, mask);
    Weights { w, total }.probs()
}

/// Boltzmann logits `Q/τ`, clamped so they stay finite. Computed as `Q · (1/τ)`: one
/// division instead of four on the learner's critical path. Clamping is a no-op for any
/// logit in range, so it is done only when one is not: a test instead of two operations on
/// the path.
#[inline]
fn boltzmann_logits(q: &Probs, tau: f64) -> Probs {
    let inverse = 1.0 / tau;
    let logits = lanes(|i| q[i] * inverse);
    let in_range = logits
        .iter()
        .fold(true, |all, v| all & (v.abs() <= LOGIT_LIMIT));
    if in_range {
        logits
    } else {
        lanes(|i| clamp_logit(logits[i]))
    }
}

/// The Boltzmann distribution `softmax(Q/τ)` over `mask`: the weights `exp((Q_a − max Q)/τ)`
/// (the largest is exactly 1, so the total is at least 1).
#[inline(always)]
pub fn boltzmann(q: &Probs, tau: f64, mask: ActionSet) -> Weights {
    let (w, total) = shifted_exp(&boltzmann_logits(q, tau), mask);
    Weights { w, total }
}

/// Uniform over `mask`.
pub fn uniform(mask: ActionSet) -> Weights {
    Weights {
        w: *mask_ones(mask),
        total: f64::from(mask.len()),
    }
}

/// `base_a · w_a` over `mask`, where `w` are non-negative weights given with their logs.
/// Direct products when they are well scaled; otherwise the distribution is recomputed in log
/// space, and if every product is 0 it is `base` renormalised over `mask` (design: "if every
/// term is 0, fall back to Pr_q"), or uniform over `mask` if `base` has no mass there either.
#[inline]
pub fn reweight(base: &Weights, w: &Probs, log_w: &Probs, mask: ActionSet) -> Weights {
    let ones = mask_ones(mask);
    // `w` is masked before it meets `base`: the same products (the mask is 0 or 1 and every
    // factor is finite and non-negative), with one multiplication on the step's path, not two.
    let prod = lanes(|i| base.w[i] * (w[i] * ones[i]));
    let out = Weights {
        w: prod,
        total: (prod[0] + prod[1]) + (prod[2] + prod[3]),
    };
    if out.well_scaled() {
        out
    } else {
        Weights::normalised(reweight_in_log_space(&base.w, log_w, mask))
    }
}

/// The log-space form of [`reweight`]; `base` need not be normalised.
#[cold]
fn reweight_in_log_space(base: &Probs, log_w: &Probs, mask: ActionSet) -> Probs {
    let mut logits = [f64::NEG_INFINITY; 4];
    for (i, l) in logits.iter_mut().enumerate() {
        if has(mask, i) {
            *l = libm::log(base[i]) + log_w[i];
        }
    }
    if (0..4).all(|i| !has(mask, i) || logits[i] == f64::NEG_INFINITY) {
        let ones = mask_ones(mask);
        let b: Probs = std::array::from_fn(|i| base[i] * ones[i]);
        let restricted = Weights {
            w: b,
            total: (b[0] + b[1]) + (b[2] + b[3]),
        };
        return if restricted.well_scaled() {
            restricted.probs()
        } else {
            uniform(mask).probs()
        };
    }
    softmax(&logits, mask)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn pr_c_matches_the_reference_values() {
        assert_eq!(pr_c(0, 0.9).0, 0.5);
        assert!(close(pr_c(1, 0.9).0, 0.9, 1e-15));
        assert!(close(pr_c(-1, 0.9).0, 0.1, 1e-15));
        assert!(close(pr_c(2, 0.9).0, 0.987805, 1e-6));
        assert!(close(pr_c(-2, 0.9).0, 0.012195, 1e-6));
        assert!(close(pr_c(10, 0.9).0, 0.99999999971, 1e-11));
    }

    #[test]
    fn pr_c_survives_the_extreme_teachers() {
        for delta in [-1_000_000, -3, -1, 0, 1, 3, 1_000_000] {
            for c in [0.5, 0.9, 1.0] {
                let (p, lp) = pr_c(delta, c);
                assert!(
                    p.is_finite() && (0.0..=1.0).contains(&p),
                    "δ={delta} C={c}: {p}"
                );
                assert!(!lp.is_nan(), "δ={delta} C={c}: log {lp}");
            }
        }
        assert_eq!(pr_c(5, 1.0).0, 1.0);
        assert_eq!(pr_c(-5, 1.0).0, 0.0);
        assert_eq!(pr_c(7, 0.5).0, 0.5);
    }

    #[test]
    fn every_zero_product_falls_back_to_the_base() {
        let base = [0.25, 0.25, 0.5, 0.0];
        let w = [0.0; 4];
        let lw = [f64::NEG_INFINITY; 4];
        let p = reweight(&Weights::normalised(base), &w, &lw, ActionSet(0b0111)).probs();
        assert_eq!(p, base);
    }

    #[test]
    fn tiny_products_are_recomputed_in_log_space() {
        // Pr_c underflows to 0 for δ = −10⁶ but its log keeps the ranking.
        let (w0, l0) = pr_c(-1_000_000, 0.9);
        let (w1, l1) = pr_c(-999_999, 0.9);
        let p = reweight(
            &Weights::normalised([0.5, 0.5, 0.0, 0.0]),
            &[w0, w1, 0.0, 0.0],
            &[l0, l1, 0.0, 0.0],
            ActionSet(0b0011),
        )
        .probs();
        // One label apart, the ratio is C/(1−C) = 9 however deep in the tail.
        assert!(close(p[1], 0.9, 1e-9) && close(p[0], 0.1, 1e-9), "{p:?}");
    }

    /// Distance in units in the last place between two non-negative doubles.
    fn ulps_apart(a: f64, b: f64) -> u64 {
        a.to_bits().abs_diff(b.to_bits())
    }

    #[test]
    fn the_exp_table_holds_powers_of_two() {
        for (j, &bits) in EXP2_SIXTY_FOURTHS.iter().enumerate() {
            let t = f64::from_bits(bits);
            let reference = libm::exp2(j as f64 / 64.0);
            assert!(
                (t - reference).abs() <= f64::EPSILON * reference,
                "2^({j}/64): table {t}, libm {reference}"
            );
        }
    }

    #[test]
    fn exp_fast_agrees_with_libm() {
        assert_eq!(exp(0.0), 1.0);
        let mut worst = 0;
        let mut x = EXP_FAST_MIN;
        while x <= EXP_FAST_MAX + 1.0 {
            worst = worst.max(ulps_apart(exp(x), libm::exp(x)));
            x += 0.000_731;
        }
        assert!(worst <= 1, "{worst} ulp from libm");
        for x in [f64::NEG_INFINITY, -800.0, 709.9, 710.0, f64::INFINITY] {
            assert_eq!(exp(x), libm::exp(x), "{x}");
        }
        assert!(exp(f64::NAN).is_nan());
    }

    #[test]
    fn a_minus_infinite_logit_inside_the_mask_has_no_weight() {
        // The log-space path meets these: a base weight of 0 has log −∞.
        let p = softmax(
            &[f64::NEG_INFINITY, 0.0, f64::NEG_INFINITY, 0.0],
            ActionSet(0b0111),
        );
        assert_eq!(p, [0.0, 1.0, 0.0, 0.0]);
        let p = softmax(&[1.0, f64::NEG_INFINITY, 1.0, 5.0], ActionSet(0b0111));
        assert_eq!(p, [0.5, 0.0, 0.5, 0.0]);
        // Not one-hot: the −∞ meets the exponential, whose NaN must not leak.
        let p = softmax(&[0.0, f64::NEG_INFINITY, -1.0, 5.0], ActionSet(0b0111));
        let e = libm::exp(-1.0);
        assert!(close(p[0], 1.0 / (1.0 + e), 1e-15) && close(p[2], e / (1.0 + e), 1e-15));
        assert_eq!((p[1], p[3]), (0.0, 0.0));
    }

    #[test]
    fn libm_underflows_to_zero_where_the_softmax_stops_asking() {
        // The softmax writes 0 below EXP_UNDERFLOW instead of calling libm: the same bits.
        assert!(libm::exp(-745.0) > 0.0);
        let mut x = EXP_UNDERFLOW;
        while x > -1e7 {
            assert_eq!(libm::exp(x).to_bits(), 0, "e^{x}");
            x = x * 1.01 - 0.013;
        }
        assert_eq!(libm::exp(f64::MIN).to_bits(), 0);
    }

    #[test]
    fn gaps_past_the_underflow_leave_all_the_weight_on_the_maximum() {
        let p = softmax(&[0.0, -800.0, -1e9, 0.0], ActionSet(0b1111));
        assert_eq!(p, [0.5, 0.0, 0.0, 0.5]);
        // One gap in the subnormal band: not one-hot any more, and libm gives that weight.
        let (w, _) = shifted_exp(&[0.0, -740.0, -1e9, 0.0], ActionSet(0b1111));
        assert_eq!(w, [1.0, libm::exp(-740.0), 0.0, 1.0]);
    }

    #[test]
    fn softmax_hands_tiny_weights_to_libm() {
        // Gaps past −708 (τ tiny): the small weights come from `libm`, down to subnormals and 0.
        for gap in [707.9, 708.5, 740.0, 746.0, 1e6] {
            let p = softmax(&[0.0, -gap, f64::NEG_INFINITY, 5.0], ActionSet(0b1011));
            assert_eq!(p[2], 0.0);
            let expected = libm::exp(-gap - 5.0) / (1.0 + libm::exp(-5.0) + libm::exp(-gap - 5.0));
            assert!(
                ulps_apart(p[1], expected) <= 2,
                "gap {gap}: {} vs {expected}",
                p[1]
            );
            assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        }
    }

    proptest! {
        #[test]
        fn exp_fast_is_within_one_ulp_of_libm(x in -708.0f64..=709.0) {
            prop_assert!(ulps_apart(exp(x), libm::exp(x)) <= 1);
        }


        #[test]
        fn probabilities_are_finite_and_sum_to_one(
            q in prop::array::uniform4(-1e6f64..1e6),
            delta in prop::array::uniform4(-1_000_000i64..=1_000_000),
            tau in 1e-3f64..10.0,
            c in 0.5f64..=1.0,
            mask in 1u8..16,
        ) {
            let mask = ActionSet(mask);
            let boltzmann = boltzmann(&q, tau, mask);
            let pq = boltzmann.probs();
            let mut w = [0.0; 4];
            let mut lw = [0.0; 4];
            for i in 0..4 {
                (w[i], lw[i]) = pr_c(delta[i], c);
            }
            let p = reweight(&boltzmann, &w, &lw, mask).probs();
            for probs in [pq, p] {
                prop_assert!(probs.iter().all(|v| v.is_finite() && *v >= 0.0));
                prop_assert!((probs.iter().sum::<f64>() - 1.0).abs() < 1e-9);
                for a in crate::task::Action::ALL {
                    if !mask.contains(a) { prop_assert_eq!(probs[a.index()], 0.0); }
                }
            }
        }
    }
}
