//! Gauss–Legendre quadrature: `∫_{-1}^{1} f ≈ Σ w_i f(x_i)`, exact for polynomials of degree
//! `2n − 1`, with nodes and weights computed here by Newton's method on the Legendre polynomial
//! `P_n` (three-term recurrence), and a composite rule over equal sub-intervals of `[a, b]`.

/// Nodes and weights of the `n`-point Gauss–Legendre rule on `[-1, 1]`, nodes ascending.
///
/// The nodes are the roots of `P_n`, found by Newton's method from the asymptotic guess
/// `cos(π (i − 1/4) / (n + 1/2))`; the weights are `2 / ((1 − x²) P_n'(x)²)`. Only the
/// non-negative half is computed and mirrored, so the rule is exactly symmetric. `n = 0`
/// gives empty vectors.
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut nodes = vec![0.0; n];
    let mut weights = vec![0.0; n];
    let nf = n as f64;
    for i in 0..n.div_ceil(2) {
        // Root i (counted from the largest) of P_n.
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (nf + 0.5)).cos();
        let mut derivative = 1.0;
        for _ in 0..100 {
            let (p, dp) = legendre_with_derivative(n, x);
            derivative = dp;
            let dx = p / dp;
            x -= dx;
            if dx.abs() <= 1e-16 * x.abs().max(1.0) {
                // One more evaluation so that `derivative` belongs to the final `x`.
                derivative = legendre_with_derivative(n, x).1;
                break;
            }
        }
        if n % 2 == 1 && i == n / 2 {
            // The middle node of an odd rule is exactly zero.
            x = 0.0;
            derivative = legendre_with_derivative(n, 0.0).1;
        }
        let weight = 2.0 / ((1.0 - x * x) * derivative * derivative);
        nodes[n - 1 - i] = x;
        nodes[i] = -x;
        weights[n - 1 - i] = weight;
        weights[i] = weight;
    }
    (nodes, weights)
}

/// `(P_n(x), P_n'(x))` by the recurrence `k P_k = (2k − 1) x P_{k−1} − (k − 1) P_{k−2}` and
/// `P_n' = n (x P_n − P_{n−1}) / (x² − 1)` (used only inside `(-1, 1)`).
fn legendre_with_derivative(n: usize, x: f64) -> (f64, f64) {
    let mut previous = 1.0; // P_0
    let mut current = x; // P_1
    if n == 0 {
        return (1.0, 0.0);
    }
    for k in 2..=n {
        let kf = k as f64;
        let next = ((2.0 * kf - 1.0) * x * current - (kf - 1.0) * previous) / kf;
        previous = current;
        current = next;
    }
    let derivative = n as f64 * (x * current - previous) / (x * x - 1.0);
    (current, derivative)
}

/// A composite Gauss–Legendre rule: `[a, b]` is cut into `panels` equal sub-intervals and the
/// `points`-point rule is applied on each. Exact for piecewise polynomials of degree
/// `2 points − 1` on the panels.
#[derive(Clone, Debug, PartialEq)]
pub struct GaussLegendre {
    /// Nodes on `[-1, 1]`, ascending.
    nodes: Vec<f64>,
    /// Weights on `[-1, 1]`, summing to 2.
    weights: Vec<f64>,
    /// Number of equal sub-intervals.
    panels: usize,
}

impl GaussLegendre {
    /// The `points`-point rule repeated over `panels` equal sub-intervals (both at least 1;
    /// zero is raised to 1).
    pub fn new(points: usize, panels: usize) -> GaussLegendre {
        let (nodes, weights) = gauss_legendre(points.max(1));
        GaussLegendre {
            nodes,
            weights,
            panels: panels.max(1),
        }
    }

    /// The rule used for every modal constant of this crate: 32 points on each of 4 panels
    /// (degree 63 per panel). Mode 6 of a free tip has `βl ≈ 17.3`, under three wavelengths
    /// along the link, so its products are resolved to round-off (checked by the tests against
    /// a rule with twice the panels).
    pub fn modal() -> GaussLegendre {
        GaussLegendre::new(32, 4)
    }

    /// Number of points per panel.
    pub fn points(&self) -> usize {
        self.nodes.len()
    }

    /// Number of panels.
    pub fn panels(&self) -> usize {
        self.panels
    }

    /// The abscissae and weights `(x_i, w_i)` of the composite rule on `[a, b]`, so that
    /// `∫_a^b f ≈ Σ w_i f(x_i)`.
    pub fn points_on(&self, a: f64, b: f64) -> Vec<(f64, f64)> {
        let width = (b - a) / self.panels as f64;
        let half = 0.5 * width;
        let mut out = Vec::with_capacity(self.panels * self.nodes.len());
        for panel in 0..self.panels {
            let centre = a + (panel as f64 + 0.5) * width;
            for (node, weight) in self.nodes.iter().zip(&self.weights) {
                out.push((centre + half * node, half * weight));
            }
        }
        out
    }

    /// `∫_a^b f(x) dx` by the composite rule.
    pub fn integrate<F: FnMut(f64) -> f64>(&self, a: f64, b: f64, mut f: F) -> f64 {
        self.points_on(a, b)
            .into_iter()
            .map(|(x, w)| w * f(x))
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn five_point_rule_matches_the_closed_form_nodes() {
        let (x, w) = gauss_legendre(5);
        let inner = (5.0 - 2.0 * (10.0f64 / 7.0).sqrt()).sqrt() / 3.0;
        let outer = (5.0 + 2.0 * (10.0f64 / 7.0).sqrt()).sqrt() / 3.0;
        let expected_x = [-outer, -inner, 0.0, inner, outer];
        let w_inner = (322.0 + 13.0 * 70.0f64.sqrt()) / 900.0;
        let w_outer = (322.0 - 13.0 * 70.0f64.sqrt()) / 900.0;
        let expected_w = [w_outer, w_inner, 128.0 / 225.0, w_inner, w_outer];
        for i in 0..5 {
            assert!((x[i] - expected_x[i]).abs() < 1e-15, "node {i}");
            assert!((w[i] - expected_w[i]).abs() < 1e-15, "weight {i}");
        }
    }

    #[test]
    fn rule_integrates_polynomials_of_degree_2n_minus_1_exactly() {
        for n in [1usize, 2, 7, 16, 32, 40, 64, 80] {
            let (x, w) = gauss_legendre(n);
            for degree in 0..2 * n {
                let quad: f64 = x
                    .iter()
                    .zip(&w)
                    .map(|(x, w)| w * x.powi(degree as i32))
                    .sum();
                let exact = if degree % 2 == 1 {
                    0.0
                } else {
                    2.0 / (degree as f64 + 1.0)
                };
                assert!(
                    (quad - exact).abs() < 1e-14,
                    "n = {n}, degree {degree}: {quad} vs {exact}"
                );
            }
        }
    }

    #[test]
    fn nodes_ascend_inside_the_interval_with_positive_weights_summing_to_two() {
        for n in [40, 41] {
            let (nodes, weights) = gauss_legendre(n);
            assert!(nodes.windows(2).all(|pair| pair[0] < pair[1]));
            assert!(nodes.iter().all(|x| x.abs() < 1.0));
            assert!(weights.iter().all(|&w| w > 0.0));
            assert!((weights.iter().sum::<f64>() - 2.0).abs() <= 1e-14);
        }
    }

    #[test]
    fn composite_rule_integrates_an_oscillating_exponential_to_round_off() {
        let rule = GaussLegendre::modal();
        // ∫_0^1 e^{17x} cos(17x) dx = Re[(e^{(17+17i)} − 1)/(17 + 17i)].
        let quad = rule.integrate(0.0, 1.0, |x| (17.0 * x).exp() * (17.0 * x).cos());
        let e = 17.0f64.exp();
        let (c, s) = (17.0f64.cos(), 17.0f64.sin());
        // (e c − 1 + i e s)(17 − 17i) / (2·17²)
        let exact = ((e * c - 1.0) * 17.0 + e * s * 17.0) / (2.0 * 289.0);
        assert!(
            (quad - exact).abs() < 1e-13 * exact.abs(),
            "{quad} vs {exact}"
        );
    }
}
