//! Gauss–Legendre quadrature on panels, the building block of the studentized range integrals.

use std::sync::OnceLock;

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

    /// The 16-point rule, built once.
    pub(super) fn sixteen() -> &'static Self {
        static RULE: OnceLock<GaussLegendre> = OnceLock::new();
        RULE.get_or_init(|| GaussLegendre::new(16))
    }

    /// ∫ f over [a, b] with this rule on a single panel.
    pub(super) fn panel(&self, a: f64, b: f64, mut f: impl FnMut(f64) -> f64) -> f64 {
        let centre = 0.5 * (a + b);
        let half = 0.5 * (b - a);
        let sum: f64 = self
            .nodes
            .iter()
            .zip(&self.weights)
            .map(|(x, w)| w * f(centre + half * x))
            .sum();
        half * sum
    }

    /// ∫ f over [a, b] split into `panels` equal panels.
    pub(super) fn composite(
        &self,
        a: f64,
        b: f64,
        panels: usize,
        mut f: impl FnMut(f64) -> f64,
    ) -> f64 {
        let width = (b - a) / panels as f64;
        (0..panels)
            .map(|j| {
                let lo = a + width * j as f64;
                self.panel(lo, lo + width, &mut f)
            })
            .sum()
    }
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

    #[test]
    fn integrates_polynomials_of_degree_31_exactly() {
        let rule = GaussLegendre::sixteen();
        let got = rule.panel(0.0, 2.0, |x| x.powi(31));
        let want = 2f64.powi(32) / 32.0;
        assert!((got / want - 1.0).abs() < 1e-13, "{got} vs {want}");
        assert!((rule.panel(-1.0, 1.0, |_| 1.0) - 2.0).abs() < 1e-14);
    }

    #[test]
    fn integrates_a_gaussian_on_panels() {
        let rule = GaussLegendre::sixteen();
        let got = rule.composite(-10.0, 10.0, 20, |x| (-0.5 * x * x).exp());
        let want = (2.0 * std::f64::consts::PI).sqrt();
        assert!((got / want - 1.0).abs() < 1e-14, "{got} vs {want}");
    }
}
