//! The probability arithmetic: Boltzmann exploration, the policy-shaping factor and their
//! combination, all numerically stable (no NaN, no 0/0) for any finite Q, any δ and τ > 0.
//!
//! `libm` is used rather than the platform's `exp`/`ln` so results are bit-identical on every
//! machine.

use crate::task::ActionSet;

/// Four entries, one per action in index order; unavailable actions hold 0.
pub type Probs = [f64; 4];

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

/// `exp(x_a − max)` over `mask`, 0 elsewhere, and their sum. `mask` must not be empty.
#[inline]
fn shifted_exp(logits: &Probs, mask: ActionSet) -> (Probs, f64) {
    let mut m = f64::NEG_INFINITY;
    for (i, &x) in logits.iter().enumerate() {
        if has(mask, i) {
            m = m.max(x);
        }
    }
    let mut out = [0.0; 4];
    let mut sum = 0.0;
    if m == f64::NEG_INFINITY {
        // Every logit is −∞: no information, so uniform over the mask.
        for (i, o) in out.iter_mut().enumerate() {
            if has(mask, i) {
                *o = 1.0;
                sum += 1.0;
            }
        }
        return (out, sum);
    }
    for (i, o) in out.iter_mut().enumerate() {
        if has(mask, i) {
            let d = logits[i] - m;
            // exp(0) = 1 exactly: the largest entry needs no call.
            *o = if d == 0.0 { 1.0 } else { libm::exp(d) };
            sum += *o;
        }
    }
    (out, sum)
}

/// Divide by `sum` (the total over the mask; entries outside it are 0); `None` if the sum is
/// too small to trust.
#[inline]
fn normalised(mut w: Probs, sum: f64) -> Option<Probs> {
    if sum.is_nan() || sum < UNDERFLOW_GUARD || sum.is_infinite() {
        return None;
    }
    for v in &mut w {
        *v /= sum;
    }
    Some(w)
}

/// `softmax(logits)` over `mask`.
pub fn softmax(logits: &Probs, mask: ActionSet) -> Probs {
    let (e, sum) = shifted_exp(logits, mask);
    normalised(e, sum).expect("a shifted exponential has an entry equal to 1")
}

/// Boltzmann logits `Q/τ`, clamped so they stay finite.
pub fn boltzmann_logits(q: &Probs, tau: f64) -> Probs {
    q.map(|v| clamp_logit(v / tau))
}

/// Uniform over `mask`.
pub fn uniform(mask: ActionSet) -> Probs {
    let mut out = [0.0; 4];
    let p = 1.0 / f64::from(mask.len().max(1));
    for (i, o) in out.iter_mut().enumerate() {
        if has(mask, i) {
            *o = p;
        }
    }
    out
}

/// `base_a · w_a` renormalised over `mask`, where `w` are non-negative weights given with
/// their logs. Computed directly when the products are well scaled, in log space otherwise;
/// if every product is 0 the result is `base` renormalised over `mask` (design: "if every term
/// is 0, fall back to Pr_q"), or uniform over `mask` if `base` has no mass there either.
pub fn reweight(base: &Probs, w: &Probs, log_w: &Probs, mask: ActionSet) -> Probs {
    let mut prod = [0.0; 4];
    let mut sum = 0.0;
    for (i, p) in prod.iter_mut().enumerate() {
        if has(mask, i) {
            *p = base[i] * w[i];
            sum += *p;
        }
    }
    normalised(prod, sum).unwrap_or_else(|| reweight_in_log_space(base, log_w, mask))
}

#[cold]
fn reweight_in_log_space(base: &Probs, log_w: &Probs, mask: ActionSet) -> Probs {
    let mut logits = [f64::NEG_INFINITY; 4];
    for (i, l) in logits.iter_mut().enumerate() {
        if has(mask, i) {
            *l = libm::log(base[i]) + log_w[i];
        }
    }
    if (0..4).all(|i| !has(mask, i) || logits[i] == f64::NEG_INFINITY) {
        let mut b = [0.0; 4];
        let mut sum = 0.0;
        for (i, v) in b.iter_mut().enumerate() {
            if has(mask, i) {
                *v = base[i];
                sum += *v;
            }
        }
        return normalised(b, sum).unwrap_or_else(|| uniform(mask));
    }
    softmax(&logits, mask)
}

/// Restrict `p` to `mask` and renormalise (uniform over the mask if `p` has no mass there).
pub fn restrict(p: &Probs, mask: ActionSet) -> Probs {
    let ones = [1.0; 4];
    reweight(p, &ones, &[0.0; 4], mask)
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
        let p = reweight(&base, &w, &lw, ActionSet(0b0111));
        assert_eq!(p, base);
    }

    #[test]
    fn tiny_products_are_recomputed_in_log_space() {
        // Pr_c underflows to 0 for δ = −10⁶ but its log keeps the ranking.
        let (w0, l0) = pr_c(-1_000_000, 0.9);
        let (w1, l1) = pr_c(-999_999, 0.9);
        let p = reweight(
            &[0.5, 0.5, 0.0, 0.0],
            &[w0, w1, 0.0, 0.0],
            &[l0, l1, 0.0, 0.0],
            ActionSet(0b0011),
        );
        // One label apart, the ratio is C/(1−C) = 9 however deep in the tail.
        assert!(close(p[1], 0.9, 1e-9) && close(p[0], 0.1, 1e-9), "{p:?}");
    }

    proptest! {
        #[test]
        fn probabilities_are_finite_and_sum_to_one(
            q in prop::array::uniform4(-1e6f64..1e6),
            delta in prop::array::uniform4(-1_000_000i64..=1_000_000),
            tau in 1e-3f64..10.0,
            c in 0.5f64..=1.0,
            mask in 1u8..16,
        ) {
            let mask = ActionSet(mask);
            let pq = softmax(&boltzmann_logits(&q, tau), mask);
            let mut w = [0.0; 4];
            let mut lw = [0.0; 4];
            for i in 0..4 {
                (w[i], lw[i]) = pr_c(delta[i], c);
            }
            let p = reweight(&pq, &w, &lw, mask);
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
