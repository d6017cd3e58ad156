//! Residuals shared by the mode-shape tests: boundary conditions, orthonormality with the tip
//! loads, and the stiffness identity `∫EI φ_j'' φ_k'' = ω_j² m δ_jk`.
#![allow(dead_code)]

use model_spec::{DampingSpec, GaussLegendre, LinkConstants, LinkModes};

/// The largest residuals of one link's modes, each relative as documented on the field.
#[derive(Clone, Copy, Debug, Default)]
pub struct Residuals {
    /// `|φ(0)|`, `|l φ'(0)|` over the largest `|φ|` of the mode.
    pub base: f64,
    /// `|EI φ''(l) − I_E ω² φ'(l)|` over `EI max|φ''|` of the mode (its largest bending moment).
    pub moment: f64,
    /// `|EI φ'''(l) + M_E ω² φ(l)|` over `EI max|φ'''|` of the mode (its largest shear force).
    pub shear: f64,
    /// `|∫ρφ_jφ_k + M_E φ_j(l)φ_k(l) + I_E φ_j'(l)φ_k'(l) − m δ_jk| / m`.
    pub orthonormality: f64,
    /// `|K_jk − ω_j² m δ_jk| / (ω_j ω_k m)`.
    pub stiffness: f64,
}

impl Residuals {
    pub fn max(self, other: Residuals) -> Residuals {
        Residuals {
            base: self.base.max(other.base),
            moment: self.moment.max(other.moment),
            shear: self.shear.max(other.shear),
            orthonormality: self.orthonormality.max(other.orthonormality),
            stiffness: self.stiffness.max(other.stiffness),
        }
    }

    /// The tolerances of the issue: boundary conditions 1e-9, orthonormality 1e-10,
    /// stiffness 1e-9.
    pub fn assert_within_tolerances(&self, context: &str) {
        assert!(self.base < 1e-12, "{context}: base conditions {self:?}");
        assert!(self.moment < 1e-9, "{context}: moment condition {self:?}");
        assert!(self.shear < 1e-9, "{context}: shear condition {self:?}");
        assert!(
            self.orthonormality < 1e-10,
            "{context}: orthonormality {self:?}"
        );
        assert!(
            self.stiffness < 1e-9,
            "{context}: stiffness identity {self:?}"
        );
    }
}

/// All residuals of `modes`; the integrals use `rule`, and the extrema of the derivatives are
/// taken over a grid of 2001 points.
pub fn residuals(modes: &LinkModes, rule: &GaussLegendre) -> Residuals {
    let link = modes.link;
    let l = link.length;
    let m = link.mass();
    let mut out = Residuals::default();
    for mode in &modes.modes {
        let mut largest = [0.0f64; 4];
        for i in 0..=2000 {
            let d = mode.derivatives(l * i as f64 / 2000.0);
            for (big, value) in largest.iter_mut().zip(d) {
                *big = big.max(value.abs());
            }
        }
        let base = mode.derivatives(0.0);
        let tip = mode.derivatives(l);
        let omega2 = mode.omega * mode.omega;
        let residual = Residuals {
            base: base[0].abs().max(l * base[1].abs()) / largest[0],
            moment: (link.ei * tip[2] - modes.tip.inertia * omega2 * tip[1]).abs()
                / (link.ei * largest[2]),
            shear: (link.ei * tip[3] + modes.tip.mass * omega2 * tip[0]).abs()
                / (link.ei * largest[3]),
            ..Residuals::default()
        };
        out = out.max(residual);
    }
    let constants = LinkConstants::from_modes(modes, DampingSpec::SqrtStiffnessFactor(0.1), rule);
    let n = modes.modes.len();
    for j in 0..n {
        for k in 0..n {
            let delta = if j == k { 1.0 } else { 0.0 };
            let generalised = modes.generalised_mass(j, k, rule);
            let (wj, wk) = (modes.modes[j].omega, modes.modes[k].omega);
            let residual = Residuals {
                orthonormality: (generalised - m * delta).abs() / m,
                stiffness: (constants.stiffness[j][k] - wj * wj * m * delta).abs() / (wj * wk * m),
                ..Residuals::default()
            };
            out = out.max(residual);
        }
    }
    out
}
