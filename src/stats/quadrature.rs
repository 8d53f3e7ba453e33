//! Gauss–Legendre quadrature on panels, the building block of the studentized range integrals.

use std::sync::OnceLock;

/// The highest order of the prebuilt rules.
const MAX_ORDER: usize = 32;

/// An n-point Gauss–Legendre rule on [−1, 1].
#[derive(Debug)]
pub(super) struct GaussLegendre {
    nodes: Vec<f64>,
    weights: Vec<f64>,
}

impl GaussLegendre {
    /// Builds the rule by Newton's method on the Legendre recurrence; the roots of `P_n`
    /// start from the Tricomi approximation `cos(π(i + 3/4)/(n + 1/2))`.
    fn new(n: usize) -> Self {
        let mut nodes = vec![0.0; n];
        let mut weights = vec![0.0; n];
        let nf = n as f64;
        for i in 0..n.div_ceil(2) {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (nf + 0.5)).cos();
            let mut derivative = 1.0;
            for _ in 0..100 {
                let (p, p_prev) = legendre(n, x);
                derivative = nf * (x * p - p_prev) / (x * x - 1.0);
                let step = p / derivative;
                x -= step;
                if step.abs() < 1e-16 {
                    let (p, p_prev) = legendre(n, x);
                    derivative = nf * (x * p - p_prev) / (x * x - 1.0);
                    break;
                }
            }
            let w = 2.0 / ((1.0 - x * x) * derivative * derivative);
            nodes[i] = -x;
            nodes[n - 1 - i] = x;
            weights[i] = w;
            weights[n - 1 - i] = w;
        }
        Self { nodes, weights }
    }

    /// The `n`-point rule for `1 ≤ n ≤ MAX_ORDER`, built once per order.
    pub(super) fn of_order(n: usize) -> &'static Self {
        static RULES: [OnceLock<GaussLegendre>; MAX_ORDER + 1] =
            [const { OnceLock::new() }; MAX_ORDER + 1];
        RULES[n.clamp(1, MAX_ORDER)].get_or_init(|| GaussLegendre::new(n.clamp(1, MAX_ORDER)))
    }

    /// `(node, weight)` pairs on [−1, 1], in increasing order of the node.
    pub(super) fn points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.nodes.iter().copied().zip(self.weights.iter().copied())
    }
}

/// An n-point Gauss–Hermite rule for the weight `exp(−x²/2)` on the whole line: the right
/// rule for averaging a smooth function over a normal, with no window to choose.
#[derive(Debug)]
pub(super) struct GaussHermite {
    nodes: Vec<f64>,
    weights: Vec<f64>,
}

impl GaussHermite {
    /// Golub–Welsch: the nodes are the eigenvalues of the Jacobi matrix of the Hermite
    /// recurrence, then polished by Newton's method on `He_n`. The weights come from the
    /// Christoffel sum `1/Σ p_j(x)²` over the orthonormal polynomials, which keeps the tiny
    /// outer weights accurate in relative terms (the eigenvectors would not).
    fn new(n: usize) -> Self {
        let jacobi = nalgebra::DMatrix::from_fn(n, n, |i, j| {
            if i.abs_diff(j) == 1 {
                (i.max(j) as f64).sqrt()
            } else {
                0.0
            }
        });
        let mut nodes: Vec<f64> = nalgebra::SymmetricEigen::new(jacobi)
            .eigenvalues
            .iter()
            .copied()
            .collect();
        nodes.sort_by(f64::total_cmp);
        let mut weights = Vec::with_capacity(n);
        for x in &mut nodes {
            for _ in 0..3 {
                let (p, p_prev, _) = hermite(n, *x);
                // d/dx p_n = √n p_{n−1} for the orthonormal polynomials.
                let step = p / ((n as f64).sqrt() * p_prev);
                if step.is_finite() {
                    *x -= step;
                }
            }
            weights.push(1.0 / hermite(n, *x).2);
        }
        // Symmetrise: the rule is exactly even.
        for i in 0..n / 2 {
            let (x, w) = (
                0.5 * (nodes[n - 1 - i] - nodes[i]),
                0.5 * (weights[i] + weights[n - 1 - i]),
            );
            nodes[i] = -x;
            nodes[n - 1 - i] = x;
            weights[i] = w;
            weights[n - 1 - i] = w;
        }
        if n % 2 == 1 {
            nodes[n / 2] = 0.0;
        }
        Self { nodes, weights }
    }

    /// The `n`-point rule for `1 ≤ n ≤ MAX_ORDER`, built once per order.
    pub(super) fn of_order(n: usize) -> &'static Self {
        static RULES: [OnceLock<GaussHermite>; MAX_ORDER + 1] =
            [const { OnceLock::new() }; MAX_ORDER + 1];
        let n = n.clamp(1, MAX_ORDER);
        RULES[n].get_or_init(|| GaussHermite::new(n))
    }

    /// `(node, weight)` pairs, the weights summing to `√(2π)`.
    pub(super) fn points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.nodes.iter().copied().zip(self.weights.iter().copied())
    }
}

/// `(p_n(x), p_{n−1}(x), Σ_{j<n} p_j(x)²)` for the polynomials orthonormal under
/// `exp(−x²/2)`: `√(j+1) p_{j+1} = x p_j − √j p_{j−1}`, `p_0 = (2π)^{−1/4}`.
fn hermite(n: usize, x: f64) -> (f64, f64, f64) {
    let mut p = (2.0 * std::f64::consts::PI).powf(-0.25);
    let mut p_prev = 0.0;
    let mut sum = 0.0;
    for j in 0..n {
        sum += p * p;
        let jf = j as f64;
        let next = (x * p - jf.sqrt() * p_prev) / (jf + 1.0).sqrt();
        p_prev = p;
        p = next;
    }
    (p, p_prev, sum)
}

/// `(P_n(x), P_{n−1}(x))` by the three-term recurrence.
fn legendre(n: usize, x: f64) -> (f64, f64) {
    let (mut p, mut p_prev) = (1.0, 0.0);
    for j in 1..=n {
        let jf = j as f64;
        let next = ((2.0 * jf - 1.0) * x * p - (jf - 1.0) * p_prev) / jf;
        p_prev = p;
        p = next;
    }
    (p, p_prev)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ∫ f over [a, b] split into `panels` equal panels.
    fn composite(
        rule: &GaussLegendre,
        a: f64,
        b: f64,
        panels: usize,
        f: impl Fn(f64) -> f64,
    ) -> f64 {
        let width = (b - a) / panels as f64;
        (0..panels)
            .map(|j| {
                let centre = a + width * (j as f64 + 0.5);
                let sum: f64 = rule
                    .points()
                    .map(|(x, w)| w * f(centre + 0.5 * width * x))
                    .sum();
                0.5 * width * sum
            })
            .sum()
    }

    #[test]
    fn integrates_polynomials_of_degree_31_exactly() {
        let rule = GaussLegendre::of_order(16);
        let got = composite(rule, 0.0, 2.0, 1, |x| x.powi(31));
        let want = 2f64.powi(32) / 32.0;
        assert!((got / want - 1.0).abs() < 1e-13, "{got} vs {want}");
        assert!((composite(rule, -1.0, 1.0, 1, |_| 1.0) - 2.0).abs() < 1e-14);
    }

    #[test]
    fn hermite_rule_gives_the_normal_moments() {
        for n in [6, 20, 32] {
            let rule = GaussHermite::of_order(n);
            let root = (2.0 * std::f64::consts::PI).sqrt();
            let moment = |m: i32| rule.points().map(|(x, w)| w * x.powi(m)).sum::<f64>() / root;
            // E Z^{2j} = (2j − 1)!!, exact up to degree 2n − 1.
            let mut want = 1.0;
            for j in 0..n.min(12) as i32 {
                assert!(
                    (moment(2 * j) / want - 1.0).abs() < 1e-12,
                    "n={n} m={}",
                    2 * j
                );
                want *= f64::from(2 * j + 1);
            }
            // E cos Z = e^{−1/2}.
            let got = rule.points().map(|(x, w)| w * x.cos()).sum::<f64>() / root;
            let tolerance = if n < 10 { 1e-5 } else { 1e-13 };
            assert!(
                (got / (-0.5f64).exp() - 1.0).abs() < tolerance,
                "n={n} {got}"
            );
        }
    }

    #[test]
    fn integrates_a_gaussian_on_panels() {
        let rule = GaussLegendre::of_order(16);
        let got = composite(rule, -10.0, 10.0, 20, |x| (-0.5 * x * x).exp());
        let want = (2.0 * std::f64::consts::PI).sqrt();
        assert!((got / want - 1.0).abs() < 1e-14, "{got} vs {want}");
    }
}
