//! The modal constants of the foreshortened kinematics (MODEL.md "Foreshortening"): an
//! inextensible link shortens as it bends, the point at `x` moving along the link by
//! `u(x) = −½ Σ_jk q_j q_k Ψ_jk(x)` with `Ψ_jk(x) = ∫₀ˣ φ_j' φ_k' dξ`. The kinetic energy of
//! these kinematics needs, per link, `Ψ_jk(l)`, `∫ρ Ψ_jk`, `∫ρ x Ψ_jk`, `∫ρ φ_l Ψ_jk` and
//! `∫ρ Ψ_jk Ψ_lm`. Their strain energy, with the curvature of the deformed centre line to
//! fourth order (`κ² = v''² (1 + v'²)`), needs `∫ φ_j'' φ_k'' φ_l' φ_m' dx`.
//!
//! **How they are integrated.** `Ψ_jk` is needed at every node of the outer rule (the crate's
//! composite Gauss–Legendre rule, [`GaussLegendre::modal`]), and it is built there by the same
//! Gauss–Legendre rule on `[0, x]`, cut at the outer nodes: `Ψ(x_k) = Ψ(x_{k−1}) + ∫ over
//! [x_{k−1}, x_k]` with [`GAP_POINTS`] points on each gap. One inner pass over the link thus
//! gives `Ψ` at all outer nodes (and at `l`), and all five constants come from the same values.
//! Integration by parts would reduce the first three to single integrals
//! (`∫ρ Ψ = ρ ∫(l − ξ) φ_j' φ_k' dξ`, `∫ρ x Ψ = ρ ∫ ½(l² − ξ²) φ_j' φ_k' dξ`), but not
//! `∫ρ Ψ_jk Ψ_lm`, whose integrand is a product of two inner integrals; the rule on `[0, x]`
//! treats all of them alike, and the single-integral forms are the tests' independent check.
//! The integrands are entire functions (products of mode-shape derivatives), so both rules
//! resolve them to round-off: a gap is at most about a fortieth of the link, over which the
//! fastest integrand of six modes turns by well under a radian.

use crate::modes::LinkModes;
use crate::quadrature::GaussLegendre;
use serde::Serialize;

/// Points of the Gauss–Legendre rule on each gap between consecutive outer nodes.
pub const GAP_POINTS: usize = 12;

/// The foreshortening constants of one link, every index 0-based and every array full (the
/// symmetric entries are stored twice, so that any index order reads the same value).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ForeshorteningConstants {
    /// `Ψ_jk(l) = ∫₀^l φ_j' φ_k' dx`, `[j][k]`, 1/m.
    pub tip: Vec<Vec<f64>>,
    /// `∫ρ Ψ_jk dx`, `[j][k]`, kg/m.
    pub integral: Vec<Vec<f64>>,
    /// `∫ρ x Ψ_jk dx`, `[j][k]`, kg.
    pub first_moment: Vec<Vec<f64>>,
    /// `∫ρ φ_l Ψ_jk dx`, `[l][j][k]`, kg/m.
    pub modal_moment: Vec<Vec<Vec<f64>>>,
    /// `∫ρ Ψ_jk Ψ_lm dx`, `[j][k][l][m]`, kg/m².
    pub product: Vec<Vec<Vec<Vec<f64>>>>,
    /// `∫ φ_j'' φ_k'' φ_l' φ_m' dx`, `[j][k][l][m]` (curvatures first, slopes last), 1/m⁵:
    /// the quartic strain energy is `½ EI Σ q_j q_k q_l q_m` times this.
    pub curvature_slope: Vec<Vec<Vec<Vec<f64>>>>,
}

impl ForeshorteningConstants {
    /// The constants of the modes of one link, by the outer rule `rule` on `[0, l]`.
    pub fn from_modes(modes: &LinkModes, rule: &GaussLegendre) -> ForeshorteningConstants {
        ForeshorteningConstants::from_shapes(
            modes.link.rho,
            modes.link.length,
            modes.modes.len(),
            |j, x| {
                let d = modes.modes[j].derivatives(x);
                [d[0], d[1], d[2]]
            },
            rule,
        )
    }

    /// The constants of `n` shapes on a link of density `rho` and length `length`, given as
    /// `shape(j, x) = [φ_j(x), φ_j'(x), φ_j''(x)]`, by the outer rule `rule` on `[0, l]` and
    /// the rule on `[0, x]` described in the module documentation.
    pub fn from_shapes(
        rho: f64,
        length: f64,
        n: usize,
        shape: impl Fn(usize, f64) -> [f64; 3],
        rule: &GaussLegendre,
    ) -> ForeshorteningConstants {
        let mut outer = rule.points_on(0.0, length);
        outer.sort_by(|a, b| a.0.total_cmp(&b.0));
        let gap_rule = GaussLegendre::new(GAP_POINTS, 1);
        let square = |v: f64| vec![vec![v; n]; n];
        // `[j][k]` of `∫ φ_j' φ_k'` over `[a, b]`.
        let gram = |a: f64, b: f64| -> Vec<Vec<f64>> {
            let mut out = square(0.0);
            for (x, w) in gap_rule.points_on(a, b) {
                let slopes: Vec<f64> = (0..n).map(|j| shape(j, x)[1]).collect();
                for j in 0..n {
                    for k in j..n {
                        out[j][k] += w * slopes[j] * slopes[k];
                    }
                }
            }
            out
        };
        let mut psi = square(0.0);
        let mut previous = 0.0;
        let mut constants = ForeshorteningConstants {
            tip: square(0.0),
            integral: square(0.0),
            first_moment: square(0.0),
            modal_moment: vec![square(0.0); n],
            product: vec![vec![square(0.0); n]; n],
            curvature_slope: vec![vec![square(0.0); n]; n],
        };
        for &(x, w) in &outer {
            let step = gram(previous, x);
            previous = x;
            for j in 0..n {
                for k in j..n {
                    psi[j][k] += step[j][k];
                    psi[k][j] = psi[j][k];
                }
            }
            let at: Vec<[f64; 3]> = (0..n).map(|l| shape(l, x)).collect();
            let phi: Vec<f64> = at.iter().map(|d| d[0]).collect();
            let rho_w = rho * w;
            for (j, dj) in at.iter().enumerate() {
                for (k, dk) in at.iter().enumerate() {
                    let bending = w * dj[2] * dk[2];
                    for (l, dl) in at.iter().enumerate() {
                        for (m, dm) in at.iter().enumerate() {
                            constants.curvature_slope[j][k][l][m] += bending * dl[1] * dm[1];
                        }
                    }
                }
            }
            for j in 0..n {
                for k in 0..n {
                    let value = psi[j][k];
                    constants.integral[j][k] += rho_w * value;
                    constants.first_moment[j][k] += rho_w * x * value;
                    for (l, &phi_l) in phi.iter().enumerate() {
                        constants.modal_moment[l][j][k] += rho_w * phi_l * value;
                    }
                    for (row, psi_row) in constants.product[j][k].iter_mut().zip(&psi) {
                        for (entry, &other) in row.iter_mut().zip(psi_row) {
                            *entry += rho_w * value * other;
                        }
                    }
                }
            }
        }
        // The same value for every order of the indices, bit for bit: each entry is copied
        // from the one with `j ≤ k`, `l ≤ m` and `(j, k) ≤ (l, m)`.
        let sorted = |a: usize, b: usize| (a.min(b), a.max(b));
        for j in 0..n {
            for k in 0..n {
                for l in 0..n {
                    for m in 0..n {
                        let (first, second) = (sorted(j, k), sorted(l, m));
                        let ((a, b), (c, d)) = if first <= second {
                            (first, second)
                        } else {
                            (second, first)
                        };
                        constants.product[j][k][l][m] = constants.product[a][b][c][d];
                    }
                }
            }
        }
        let last = gram(previous, length);
        for j in 0..n {
            for k in 0..n {
                let (a, b) = (j.min(k), j.max(k));
                constants.tip[j][k] = psi[a][b] + last[a][b];
            }
        }
        constants
    }
}
