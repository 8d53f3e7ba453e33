//! The studentized range distribution: the law of `Q = R / S`, where `R` is the range of `k`
//! independent standard normals and `ν S²` is an independent χ² with `ν` degrees of freedom.
//!
//! Computed as in Copenhaver & Holland (1988, J. Statist. Comput. Simul. 30:1–15): an inner
//! Gauss–Legendre integral gives the distribution of the range `R` of normals, and an outer one
//! averages it over the distribution of `S`. For `ν = ∞` only the inner integral is needed.
//!
//! Both tails are integrated directly from non-negative integrands, so a tail of `1e−12` keeps
//! its relative precision instead of being the difference of two numbers near 1.

use super::StatsError;
use super::quadrature::GaussLegendre;
use statrs::distribution::{ContinuousCDF, Normal, StudentsT};
use std::f64::consts::{LN_2, PI, SQRT_2};

/// Above this many degrees of freedom `S` is treated as exactly 1: the difference from the
/// finite-`ν` distribution is of order `1/ν`, below what any caller could read from a p-value.
const LARGE_DF: f64 = 1e9;
/// The largest number of groups accepted (the inner integrand raises to the power `k − 1`).
const MAX_GROUPS: usize = 100_000;
/// Standard normal deviates beyond which a density factor is below ~1e−17 of its peak.
const NORMAL_REACH: f64 = 8.7;
/// Half-width of the window around the centre of the upper-tail inner integrand, whose
/// envelope is `exp(−u²)`; `exp(−6.5²) ≈ 5e−19`.
const TAIL_REACH: f64 = 6.5;
/// The outer integral stops a side once a panel adds less than this fraction of the total.
const OUTER_TOLERANCE: f64 = 1e-16;
/// Below this, `exp` underflows to zero.
const MIN_LOG: f64 = -746.0;
/// Safety bound on the panels of each side of the outer integral.
const MAX_OUTER_PANELS: usize = 2_000;

/// Which tail of a distribution function to compute.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Tail {
    /// `P(X ≤ x)`.
    Lower,
    /// `P(X > x)`.
    Upper,
}

/// The studentized range distribution for `k` groups and `df` degrees of freedom.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StudentizedRange {
    k: usize,
    df: f64,
}

impl StudentizedRange {
    /// `k ≥ 2` groups; `df > 0`, and `f64::INFINITY` for a known variance.
    pub fn new(k: usize, df: f64) -> Result<Self, StatsError> {
        if !(2..=MAX_GROUPS).contains(&k) {
            return Err(StatsError::InvalidParameter {
                name: "k (number of groups)",
                value: k as f64,
            });
        }
        if df.is_nan() || df <= 0.0 {
            return Err(StatsError::InvalidParameter {
                name: "degrees of freedom",
                value: df,
            });
        }
        Ok(Self { k, df })
    }

    pub fn k(&self) -> usize {
        self.k
    }

    pub fn df(&self) -> f64 {
        self.df
    }

    /// `P(Q ≤ q)`.
    pub fn cdf(&self, q: f64) -> f64 {
        if q.is_nan() {
            return f64::NAN;
        }
        if q <= 0.0 {
            return 0.0;
        }
        if q.is_infinite() {
            return 1.0;
        }
        self.integrate(q, Tail::Lower)
    }

    /// `P(Q > q)`, accurate in relative terms however small it is (until it underflows).
    pub fn sf(&self, q: f64) -> f64 {
        if q.is_nan() {
            return f64::NAN;
        }
        if q <= 0.0 {
            return 1.0;
        }
        if q.is_infinite() {
            return 0.0;
        }
        self.integrate(q, Tail::Upper)
    }

    /// The `q` with `P(Q ≤ q) = p`, for `0 < p < 1`.
    ///
    /// Brent's method on the logarithm of the smaller tail, so that `p` close to 1 is solved
    /// against `1 − p` given exactly, not against a CDF that has rounded to 1.
    pub fn quantile(&self, p: f64) -> Result<f64, StatsError> {
        if !(p > 0.0 && p < 1.0) {
            return Err(StatsError::InvalidParameter {
                name: "probability",
                value: p,
            });
        }
        // g is increasing in q in both cases.
        let g = |q: f64| -> f64 {
            let value = if p > 0.5 {
                (1.0 - p).ln() - self.sf(q).ln()
            } else {
                self.cdf(q).ln() - p.ln()
            };
            // ln 0 = −∞ where a tail underflows: keep the sign, drop the infinity.
            value.clamp(-1e4, 1e4)
        };
        let guess = self.bonferroni_guess(p);
        let (mut lo, mut hi) = (0.85 * guess, 1.01 * guess);
        let (mut g_lo, mut g_hi) = (g(lo), g(hi));
        let mut expansions = 0;
        while g_lo > 0.0 {
            hi = lo;
            g_hi = g_lo;
            lo *= 0.5;
            g_lo = g(lo);
            expansions += 1;
            if expansions > 200 {
                return Err(StatsError::NoConvergence {
                    what: "quantile",
                    value: p,
                });
            }
        }
        while g_hi < 0.0 {
            lo = hi;
            g_lo = g_hi;
            hi *= 2.0;
            g_hi = g(hi);
            expansions += 1;
            if expansions > 200 {
                return Err(StatsError::NoConvergence {
                    what: "quantile",
                    value: p,
                });
            }
        }
        Ok(brent(g, lo, hi, g_lo, g_hi))
    }

    /// A starting point for the quantile search: the Bonferroni bound `√2·t` with the
    /// two-sided level `(1 − p)` shared among the `k(k − 1)/2` pairs, a slight over-estimate.
    fn bonferroni_guess(&self, p: f64) -> f64 {
        let pairs = (self.k * (self.k - 1) / 2) as f64;
        let level = 1.0 - 0.5 * (1.0 - p) / pairs;
        let t = if self.df > LARGE_DF {
            Normal::standard().inverse_cdf(level)
        } else {
            StudentsT::new(0.0, 1.0, self.df).map_or(f64::NAN, |t| t.inverse_cdf(level))
        };
        let guess = SQRT_2 * t;
        if guess.is_finite() && guess > 0.0 {
            guess
        } else {
            3.0
        }
    }

    fn integrate(&self, q: f64, tail: Tail) -> f64 {
        let inner = |w: f64| match tail {
            Tail::Lower => range_cdf(w, self.k),
            Tail::Upper => range_sf(w, self.k),
        };
        if self.df.is_infinite() || self.df > LARGE_DF {
            return inner(q);
        }
        let nu = self.df;
        // Integrate over t = ln s, where s² ~ χ²_ν/ν; ln f(t) = const − ν((e^{2t} − 1)/2 − t).
        // The constant uses the Stirling remainder so that no large terms cancel for big ν.
        let a = 0.5 * nu;
        let log_norm = LN_2 + 0.5 * a.ln() - 0.5 * (2.0 * PI).ln() - stirling_remainder(a);
        let log_density = |t: f64| log_norm - nu * (0.5 * (2.0 * t).exp_m1() - t);
        let integrand = |t: f64| log_density(t).exp() * inner(q * t.exp());
        // Start where the integrand peaks, from the tail's behaviour in the two limits:
        // P(R > w) ~ exp(−w²/4) for large w, P(R ≤ w) ~ w^{k−1} for small w.
        let start = match tail {
            Tail::Upper => 0.5 * (2.0 * nu / (2.0 * nu + q * q)).ln(),
            Tail::Lower => 0.5 * ((self.k - 1) as f64 / nu).ln_1p(),
        };
        // At its peak the integrand has width ≈ 1/√(2ν) in t in both tails; for small ν the
        // χ density is skewed and needs narrower panels.
        let width = (if nu >= 10.0 { 3.5 } else { 2.0 }) / (2.0 * nu).sqrt();
        let rule = GaussLegendre::sixteen();
        let mut total = 0.0;
        // Direction in which the inner probability falls.
        let inner_falls = match tail {
            Tail::Upper => 1.0,
            Tail::Lower => -1.0,
        };
        for direction in [1.0, -1.0] {
            let mut previous = f64::INFINITY;
            for j in 0..MAX_OUTER_PANELS {
                let near = start + direction * width * j as f64;
                let far = near + direction * width;
                // Nothing found yet: stop once the rest of this side is certainly zero, because
                // the density (the integrand's bound) is past its mode at t = 0 and underflows,
                // or the inner probability has underflowed and only falls further.
                if total == 0.0
                    && ((direction * near >= 0.0 && log_density(near) < MIN_LOG)
                        || (direction == inner_falls && inner(q * near.exp()) == 0.0))
                {
                    break;
                }
                let piece = rule.panel(near.min(far), near.max(far), integrand);
                total += piece;
                if total > 0.0 && piece <= OUTER_TOLERANCE * total && piece <= previous {
                    break;
                }
                previous = piece;
            }
        }
        total.min(1.0)
    }
}

/// Critical value of the studentized range: the `q` with `P(Q ≤ q) = p` for `k` groups and
/// `df` degrees of freedom (Tukey's `q(p; k, df)`).
pub fn q_crit(p: f64, k: usize, df: f64) -> Result<f64, StatsError> {
    StudentizedRange::new(k, df)?.quantile(p)
}

/// `P(Z > x)` for a standard normal, without cancellation in the upper tail.
fn normal_sf(x: f64) -> f64 {
    0.5 * libm::erfc(x / SQRT_2)
}

fn normal_pdf(x: f64) -> f64 {
    (-0.5 * x * x).exp() / (2.0 * PI).sqrt()
}

/// Panels for the inner integrands: their narrowest feature is ≈ 1/√k wide.
fn inner_panels(length: f64, k: usize) -> usize {
    let width = (5.0 / (k as f64).sqrt()).min(3.0);
    ((length / width).ceil() as usize).max(1)
}

/// `P(R ≤ w)` for the range of `k` standard normals:
/// `k ∫ φ(z) (Φ(z + w) − Φ(z))^{k−1} dz`. With `z = u − w/2` the bracket is even in `u`,
/// so the integral folds onto `u ≥ 0`.
fn range_cdf(w: f64, k: usize) -> f64 {
    if w <= 0.0 {
        return 0.0;
    }
    let half = 0.5 * w;
    let power = (k - 1) as i32;
    let lo = (half - NORMAL_REACH).max(0.0);
    let hi = half + NORMAL_REACH;
    let integrand = |u: f64| {
        let inside = normal_sf(u - half) - normal_sf(u + half);
        (normal_pdf(u - half) + normal_pdf(u + half)) * inside.powi(power)
    };
    let value =
        k as f64 * GaussLegendre::sixteen().composite(lo, hi, inner_panels(hi - lo, k), integrand);
    value.min(1.0)
}

/// `P(R > w)` for the range of `k` standard normals, integrated directly:
/// `k ∫ φ(z) (A^{k−1} − B^{k−1}) dz` with `A = P(Z > z)` (the other `k − 1` all above `z`)
/// and `B = A − P(Z > z + w)` (all within `[z, z + w]`). The difference of powers is
/// `A^{k−1} (1 − (1 − C/A)^{k−1})` with `C = P(Z > z + w)`, evaluated with `ln_1p`/`exp_m1`.
fn range_sf(w: f64, k: usize) -> f64 {
    if w <= 0.0 {
        return 1.0;
    }
    let half = 0.5 * w;
    let m = (k - 1) as f64;
    let power = (k - 1) as i32;
    // In u = z + w/2 the integrand's envelope is φ(u − w/2)·P(Z > u + w/2) ≲ exp(−u² − w²/4):
    // centred on 0, except that for small w the left side runs out to z ≈ −8.7.
    let lo = (half - NORMAL_REACH).min(-TAIL_REACH);
    let hi = TAIL_REACH;
    let integrand = |u: f64| {
        let a = normal_sf(u - half);
        if a <= 0.0 {
            return 0.0;
        }
        let c = normal_sf(u + half);
        let ratio = (c / a).min(1.0);
        normal_pdf(u - half) * a.powi(power) * -(m * (-ratio).ln_1p()).exp_m1()
    };
    let value =
        k as f64 * GaussLegendre::sixteen().composite(lo, hi, inner_panels(hi - lo, k), integrand);
    value.min(1.0)
}

/// `ln Γ(a) − ((a − ½) ln a − a + ½ ln 2π)`, the remainder of Stirling's formula.
fn stirling_remainder(a: f64) -> f64 {
    if a >= 15.0 {
        let inv = 1.0 / a;
        let inv2 = inv * inv;
        inv * (1.0 / 12.0
            - inv2 * (1.0 / 360.0 - inv2 * (1.0 / 1260.0 - inv2 * (1.0 / 1680.0 - inv2 / 1188.0))))
    } else {
        statrs::function::gamma::ln_gamma(a) - ((a - 0.5) * a.ln() - a + 0.5 * (2.0 * PI).ln())
    }
}

/// Brent's root finder for an increasing `g` with `g(lo) ≤ 0 ≤ g(hi)`.
fn brent(g: impl Fn(f64) -> f64, lo: f64, hi: f64, g_lo: f64, g_hi: f64) -> f64 {
    let (mut a, mut b, mut fa, mut fb) = (lo, hi, g_lo, g_hi);
    if fa == 0.0 {
        return a;
    }
    if fb == 0.0 {
        return b;
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..200 {
        if (fb > 0.0) == (fc > 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = 1e-12 * b.abs() + 1e-300;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return b;
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            // Inverse quadratic interpolation, or the secant step when only two points differ.
            let s = fb / fa;
            let (mut p, mut q) = if a == c {
                (2.0 * m * s, 1.0 - s)
            } else {
                let qa = fa / fc;
                let r = fb / fc;
                (
                    s * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0)),
                    (qa - 1.0) * (r - 1.0) * (s - 1.0),
                )
            };
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = g(b);
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_rel(got: f64, want: f64, tol: f64) {
        let rel = (got / want - 1.0).abs();
        assert!(
            rel < tol,
            "got {got:e}, want {want:e}, relative error {rel:e}"
        );
    }

    fn dist(k: usize, df: f64) -> StudentizedRange {
        StudentizedRange::new(k, df).expect("valid parameters")
    }

    /// algorithms.md §9, from SciPy.
    #[test]
    fn cdf_matches_reference_table() {
        let table = [
            (3.0, 3, 10.0, 0.865_016_584_8),
            (3.0, 3, 30.0, 0.897_553_413_3),
            (4.5, 5, 15.0, 0.958_069_046_3),
            (2.0, 10, 5.0, 0.119_084_358_1),
            (3.5, 3, 12.0, 0.930_004_514_7),
            (5.0, 4, 20.0, 0.989_712_465_4),
        ];
        for (q, k, df, want) in table {
            assert_rel(dist(k, df).cdf(q), want, 1e-6);
            assert_rel(dist(k, df).sf(q), 1.0 - want, 1e-6);
        }
    }

    #[test]
    fn small_upper_tails_match_reference() {
        assert_rel(dist(3, 147.0).sf(9.376_691_627), 1.788_04e-9, 1e-4);
        assert_rel(dist(3, 147.0).sf(2.678_263_989), 0.144_066_1, 1e-4);
    }

    #[test]
    fn quantiles_match_reference() {
        assert_rel(q_crit(0.95, 3, 12.0).unwrap(), 3.772_929, 1e-6);
        assert_rel(q_crit(0.95, 3, 147.0).unwrap(), 3.348_424, 1e-6);
        assert_rel(q_crit(0.95, 3, 42.0).unwrap(), 3.435_823, 1e-6);
    }

    /// With two groups Q = √2·|T|, so Student's t checks every degree of freedom independently.
    #[test]
    fn two_groups_is_a_scaled_absolute_t() {
        for df in [1.0, 2.5, 7.0, 40.0, 1000.0, 1e6] {
            let t = StudentsT::new(0.0, 1.0, df).unwrap();
            for q in [0.1, 1.0, 3.0, 8.0, 20.0] {
                let x = q / SQRT_2;
                let want_sf = 2.0 * t.sf(x);
                assert_rel(dist(2, df).sf(q), want_sf, 1e-9);
                assert_rel(dist(2, df).cdf(q), 1.0 - want_sf, 1e-9);
            }
        }
    }

    #[test]
    fn infinite_df_is_the_range_of_normals() {
        let normal = Normal::standard();
        for q in [0.5, 2.0, 6.0, 12.0] {
            let want = 2.0 * normal.sf(q / SQRT_2);
            assert_rel(dist(2, f64::INFINITY).sf(q), want, 1e-10);
        }
        // A large finite df approaches the limit.
        let limit = dist(4, f64::INFINITY).cdf(3.0);
        assert_rel(dist(4, 1e7).cdf(3.0), limit, 1e-6);
    }

    #[test]
    fn tails_add_to_one_and_quantile_inverts() {
        for (k, df) in [(3, 5.0), (6, 20.0), (20, 60.0), (3, 1.0)] {
            let d = dist(k, df);
            for q in [0.5, 2.0, 4.0, 7.0] {
                assert!(
                    (d.cdf(q) + d.sf(q) - 1.0).abs() < 1e-12,
                    "k={k} df={df} q={q}"
                );
            }
            for p in [0.01, 0.5, 0.95, 0.999_999] {
                let q = d.quantile(p).unwrap();
                if p > 0.5 {
                    assert_rel(d.sf(q), 1.0 - p, 1e-8);
                } else {
                    assert_rel(d.cdf(q), p, 1e-8);
                }
            }
        }
    }

    /// A p-value below the smallest double is 0, found without exhausting the panel budget.
    #[test]
    fn underflowing_tails_are_zero() {
        for (q, df) in [(300.0, 30_000.0), (80.0, 1e6)] {
            assert_eq!(dist(3, df).sf(q), 0.0, "q={q} df={df}");
            assert!((dist(3, df).cdf(q) - 1.0).abs() < 1e-13, "q={q} df={df}");
        }
        assert_eq!(dist(3, 30_000.0).cdf(1e-200), 0.0);
    }

    #[test]
    fn tiny_tails_decrease_smoothly() {
        let d = dist(3, 30.0);
        let mut previous = 1.0;
        for q in [5.0, 10.0, 15.0, 20.0, 30.0] {
            let tail = d.sf(q);
            assert!(tail > 0.0 && tail < previous * 0.5, "q={q} tail={tail:e}");
            previous = tail;
        }
    }

    #[test]
    fn rejects_bad_parameters() {
        assert!(StudentizedRange::new(1, 10.0).is_err());
        assert!(StudentizedRange::new(3, 0.0).is_err());
        assert!(StudentizedRange::new(3, f64::NAN).is_err());
        assert!(q_crit(1.0, 3, 10.0).is_err());
        assert!(q_crit(f64::NAN, 3, 10.0).is_err());
    }
}
