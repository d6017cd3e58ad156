//! Clamped–mass mode shapes of one link (paper eqs. 15–23 as corrected by MODEL.md):
//! `φ(x) = A [cos βx − cosh βx + γ (sin βx − sinh βx)]`, `β⁴ = ρ ω² / EI`, with `βl` a root of
//! the frequency equation ([`crate::frequency`]), `γ` from one tip condition (the other holds
//! at the root), and `A` normalising
//! `∫ρφ_jφ_k + M_E φ_j(l)φ_k(l) + I_E φ_j'(l)φ_k'(l) = m δ_jk` with `φ''(0) > 0`.
//!
//! Accuracy for the higher modes: `cosh βx + γ sinh βx` is huge near the tip while `1 + γ` is
//! of order `e^{−βl}`, so the textbook form cancels catastrophically. Here
//! `cosh y + γ sinh y = ½[(1+γ) e^{y} + (1−γ) e^{−y}]`, and `(1 + γ) e^{βl}` is computed
//! directly from its own cancellation-free formula, so each term stays of order one.

use crate::frequency::{beam_functions_series, frequency_roots};
use crate::quadrature::GaussLegendre;
use crate::spec::{LinkSpec, TipLoad, MAX_MODES_PER_LINK};

/// Why the modes of a link could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModeError {
    /// A link parameter is not a finite positive number.
    #[error("link {field}: must be a finite number > 0, got {value}")]
    InvalidLink {
        /// `rho`, `ei` or `length`.
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A tip load is not a finite non-negative number.
    #[error("tip {field}: must be a finite number >= 0, got {value}")]
    InvalidTipLoad {
        /// `mass` or `inertia`.
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The number of modes is outside `1..=6`.
    #[error("modes per link: must be in 1..={MAX_MODES_PER_LINK}, got {0}")]
    ModeCount(usize),
    /// The root search failed (not expected for valid inputs; reported instead of a panic).
    #[error("frequency equation: {detail}")]
    RootSearch {
        /// What went wrong.
        detail: String,
    },
}

/// One normalised clamped–mass mode of a link.
#[derive(Clone, Debug, PartialEq)]
pub struct ModeShape {
    /// Wavenumber `β`, 1/m.
    pub beta: f64,
    /// Dimensionless root `βl` of the frequency equation.
    pub beta_l: f64,
    /// Natural frequency `ω = β² √(EI/ρ)` of the clamped–mass link, rad/s.
    pub omega: f64,
    /// `γ` of the shape (eq. 22 with `β` read as `βl`).
    gamma: f64,
    /// `(1 + γ) e^{βl}`, computed without cancellation.
    growth: f64,
    /// Normalisation and sign `A` (negative: the bracket's `φ''(0) = −2β²`).
    amplitude: f64,
    /// Link length `l`, m: where [`ModeShape::derivatives`] returns `tip`.
    length: f64,
    /// The bracket's `[φ, φ'/β, φ''/β², φ'''/β³]` at `x = l` (see [`shape_coefficients`]).
    tip: [f64; 4],
}

impl ModeShape {
    /// `γ` of `cos βx − cosh βx + γ (sin βx − sinh βx)`.
    pub fn gamma(&self) -> f64 {
        self.gamma
    }

    /// The normalisation factor `A` (`φ` is dimensionless), including the sign that makes
    /// `φ''(0) > 0`.
    pub fn amplitude(&self) -> f64 {
        self.amplitude
    }

    /// Frequency `ω / 2π`, Hz.
    pub fn frequency_hz(&self) -> f64 {
        self.omega / (2.0 * std::f64::consts::PI)
    }

    /// `[φ(x), φ'(x), φ''(x), φ'''(x)]` at `0 ≤ x ≤ l` (m; units 1, 1/m, 1/m², 1/m³).
    ///
    /// At `x = l` exactly, the tip value that a heavy tip load makes small (the slope under a
    /// large `I_E`, the deflection under a large `M_E`) comes from its cancellation-free closed
    /// form, so it keeps its relative precision.
    pub fn derivatives(&self, x: f64) -> [f64; 4] {
        let raw = if x == self.length {
            self.tip
        } else {
            unnormalised_derivatives(self.beta * x, self.beta_l, self.gamma, self.growth)
        };
        let b = self.beta;
        let a = self.amplitude;
        [
            a * raw[0],
            a * b * raw[1],
            a * b * b * raw[2],
            a * b * b * b * raw[3],
        ]
    }

    /// `φ(x)`, dimensionless.
    pub fn phi(&self, x: f64) -> f64 {
        self.derivatives(x)[0]
    }

    /// `φ'(x)`, 1/m.
    pub fn dphi(&self, x: f64) -> f64 {
        self.derivatives(x)[1]
    }

    /// `φ''(x)`, 1/m².
    pub fn ddphi(&self, x: f64) -> f64 {
        self.derivatives(x)[2]
    }
}

/// `[φ, φ'/β, φ''/β², φ'''/β³]` of the bracket `cos y − cosh y + γ (sin y − sinh y)` at
/// `y = βx`, for a mode with root `s = βl`, `γ` and `growth = (1 + γ) e^{s}`.
fn unnormalised_derivatives(y: f64, s: f64, gamma: f64, growth: f64) -> [f64; 4] {
    if y.abs() < 1.0 {
        // Near the base every bracket is small (φ ~ y²); the series keep its relative precision.
        // With C± = cosh ± cos, S± = sinh ± sin: φ = −C− − γS−, φ'/β = −S+ − γC−,
        // φ''/β² = −C+ − γS+, φ'''/β³ = −S− − γC+.
        let [c_plus, s_plus, c_minus, s_minus] = beam_functions_series(y);
        [
            -c_minus - gamma * s_minus,
            -s_plus - gamma * c_minus,
            -c_plus - gamma * s_plus,
            -s_minus - gamma * c_plus,
        ]
    } else {
        // cosh y + γ sinh y = ½[(1+γ)e^{y} + (1−γ)e^{−y}], sinh y + γ cosh y likewise with −.
        let (sin, cos) = y.sin_cos();
        let grow = (y - s).exp() * growth;
        let decay = (-y).exp() * (1.0 - gamma);
        let hyperbolic_even = 0.5 * (grow + decay);
        let hyperbolic_odd = 0.5 * (grow - decay);
        let trig_even = cos + gamma * sin;
        let trig_odd = sin - gamma * cos;
        [
            trig_even - hyperbolic_even,
            -trig_odd - hyperbolic_odd,
            -trig_even - hyperbolic_even,
            trig_odd - hyperbolic_odd,
        ]
    }
}

/// What [`shape_coefficients`] gives for one root.
struct ShapeCoefficients {
    /// `γ`.
    gamma: f64,
    /// `(1 + γ) e^{βl}`.
    growth: f64,
    /// The bracket's `[φ, φ'/β, φ''/β², φ'''/β³]` at the tip.
    tip: [f64; 4],
}

/// `γ`, `(1 + γ) e^{s}` and the tip values of the mode with root `s = βl`, `b = μ s`,
/// `a = ι s³`, from one of the two tip conditions (with `C± = cosh s ± cos s`,
/// `S± = sinh s ± sin s`):
/// - shear, `EI φ'''(l) = −M_E ω² φ(l)`: `γ = −(S− + b C−) / (C+ + b S−)`, whose denominator is
///   a sum of positive terms, and `1 + γ = [(cos s + sin s + e^{−s}) + b (cos s − sin s −
///   e^{−s})] / (C+ + b S−)`;
/// - moment, `EI φ''(l) = I_E ω² φ'(l)`: `γ = (C+ − a S+) / (a C− − S+)` and `1 + γ =
///   [(cos s − sin s + e^{−s}) − a (cos s + sin s − e^{−s})] / (a C− − S+)`.
///
/// At the root both hold, but `s` is only known to an ulp, and the condition *not* imposed
/// absorbs that error amplified by its own load parameter (`a` for the moment: a heavy tip
/// inertia makes `φ'(l)` tiny and `I_E ω² φ'(l)` sensitive; `b` for the shear). So the
/// condition with the larger load parameter is imposed: the moment one when `a > b` and its
/// denominator is well away from zero (`a C− ≥ 2 S+`), else the shear one.
///
/// The tip value that the imposed condition makes small has a closed form free of
/// cancellation, used for `tip`: with the moment condition `φ'(l)/β = 2 sin s sinh s /
/// (a C− − S+)` (as `S+² − C+C− = 2 sin s sinh s`), with the shear condition
/// `φ(l) = −2 sin s sinh s / (C+ + b S−)` (as `S−² − C+C− = −2 sin s sinh s`).
fn shape_coefficients(s: f64, mass_ratio: f64, inertia_ratio: f64) -> ShapeCoefficients {
    let b = mass_ratio * s;
    let a = inertia_ratio * s * s * s;
    // C+, S+, C−, S− and 2 sin s sinh s, all times e^{−s} for s ≥ 1 (the factor cancels in
    // every ratio below), and the small combinations cos s ± sin s ± e^{−s} unscaled.
    let [c_plus, s_plus, c_minus, s_minus];
    let two_sin_sinh;
    // cos + sin + e^{−s}, cos − sin − e^{−s}, cos − sin + e^{−s}, cos + sin − e^{−s}.
    let [cos_sin_plus, cos_sin_minus, cos_minus_sin_plus, cos_plus_sin_minus];
    let scale_back;
    if s < 1.0 {
        [c_plus, s_plus, c_minus, s_minus] = beam_functions_series(s);
        two_sin_sinh = 2.0 * s.sin() * s.sinh();
        scale_back = s.exp();
        // From the series, cancellation-free for small s: cos + sin + e^{−s} = C+ − S−,
        // cos − sin − e^{−s} = S− − C−, cos − sin + e^{−s} = C+ − S+, cos + sin − e^{−s} = S+ − C−.
        cos_sin_plus = c_plus - s_minus;
        cos_sin_minus = s_minus - c_minus;
        cos_minus_sin_plus = c_plus - s_plus;
        cos_plus_sin_minus = s_plus - c_minus;
    } else {
        let decay = (-s).exp();
        let e2 = decay * decay;
        let cosh_scaled = 0.5 * (1.0 + e2);
        let sinh_scaled = 0.5 * (1.0 - e2);
        let (sin, cos) = s.sin_cos();
        c_plus = cosh_scaled + cos * decay;
        s_plus = sinh_scaled + sin * decay;
        c_minus = cosh_scaled - cos * decay;
        s_minus = sinh_scaled - sin * decay;
        two_sin_sinh = 2.0 * sin * sinh_scaled;
        scale_back = 1.0;
        cos_sin_plus = cos + sin + decay;
        cos_sin_minus = cos - sin - decay;
        cos_minus_sin_plus = cos - sin + decay;
        cos_plus_sin_minus = cos + sin - decay;
    }
    let moment_imposed = a > b && a * c_minus >= 2.0 * s_plus;
    let (gamma, growth) = if moment_imposed {
        let den = a * c_minus - s_plus;
        let gamma = (c_plus - a * s_plus) / den;
        (
            gamma,
            (cos_minus_sin_plus - a * cos_plus_sin_minus) / den * scale_back,
        )
    } else {
        let den = c_plus + b * s_minus;
        let gamma = -(s_minus + b * c_minus) / den;
        (gamma, (cos_sin_plus + b * cos_sin_minus) / den * scale_back)
    };
    let mut tip = unnormalised_derivatives(s, s, gamma, growth);
    if moment_imposed {
        tip[1] = two_sin_sinh / (a * c_minus - s_plus);
    } else {
        tip[0] = -two_sin_sinh / (c_plus + b * s_minus);
    }
    ShapeCoefficients { gamma, growth, tip }
}

/// The modes of one link with its tip load.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkModes {
    /// The link.
    pub link: LinkSpec,
    /// The constant tip load the shapes use.
    pub tip: TipLoad,
    /// The modes, lowest first.
    pub modes: Vec<ModeShape>,
}

impl LinkModes {
    /// The generalised mass of mode `j` against mode `k` including the tip load,
    /// `∫ρφ_jφ_k + M_E φ_j(l)φ_k(l) + I_E φ_j'(l)φ_k'(l)`, kg (equals `m δ_jk`).
    pub fn generalised_mass(&self, j: usize, k: usize, rule: &GaussLegendre) -> f64 {
        let l = self.link.length;
        let (mj, mk) = (&self.modes[j], &self.modes[k]);
        let link_part = rule.integrate(0.0, l, |x| self.link.rho * mj.phi(x) * mk.phi(x));
        let tip_j = mj.derivatives(l);
        let tip_k = mk.derivatives(l);
        link_part + self.tip.mass * tip_j[0] * tip_k[0] + self.tip.inertia * tip_j[1] * tip_k[1]
    }
}

/// The `n` lowest clamped–mass modes of `link` with tip load `tip`, normalised and signed as
/// MODEL.md fixes (`1 ≤ n ≤ 6`).
pub fn clamped_mass_modes(link: &LinkSpec, tip: TipLoad, n: usize) -> Result<LinkModes, ModeError> {
    for (field, value) in [("rho", link.rho), ("ei", link.ei), ("length", link.length)] {
        if !(value.is_finite() && value > 0.0) {
            return Err(ModeError::InvalidLink { field, value });
        }
    }
    for (field, value) in [("mass", tip.mass), ("inertia", tip.inertia)] {
        if !(value.is_finite() && value >= 0.0) {
            return Err(ModeError::InvalidTipLoad { field, value });
        }
    }
    if !(1..=MAX_MODES_PER_LINK).contains(&n) {
        return Err(ModeError::ModeCount(n));
    }
    let l = link.length;
    let link_mass = link.mass();
    let mass_ratio = tip.mass / link_mass;
    let inertia_ratio = tip.inertia / (link_mass * l * l);
    let roots = frequency_roots(mass_ratio, inertia_ratio, n)?;
    let rule = GaussLegendre::modal();
    let modes = roots
        .into_iter()
        .map(|beta_l| {
            let beta = beta_l / l;
            let coefficients = shape_coefficients(beta_l, mass_ratio, inertia_ratio);
            let mut mode = ModeShape {
                beta,
                beta_l,
                omega: beta * beta * (link.ei / link.rho).sqrt(),
                gamma: coefficients.gamma,
                growth: coefficients.growth,
                amplitude: 1.0,
                length: l,
                tip: coefficients.tip,
            };
            let norm_squared = rule.integrate(0.0, l, |x| link.rho * mode.phi(x).powi(2)) + {
                let [phi, dphi, _, _] = mode.derivatives(l);
                tip.mass * phi * phi + tip.inertia * dphi * dphi
            };
            // The bracket has φ''(0)/β² = −2: a negative amplitude makes φ''(0) > 0.
            mode.amplitude = -(link_mass / norm_squared).sqrt();
            mode
        })
        .collect();
    Ok(LinkModes {
        link: *link,
        tip,
        modes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_form_matches_the_textbook_form_where_that_is_well_conditioned() {
        let link = LinkSpec {
            rho: 0.2,
            ei: 1.0,
            length: 0.5,
        };
        let modes = clamped_mass_modes(
            &link,
            TipLoad {
                mass: 0.3,
                inertia: 0.01,
            },
            2,
        )
        .unwrap();
        for mode in &modes.modes {
            for i in 0..=20 {
                let x = 0.5 * i as f64 / 20.0;
                let y = mode.beta * x;
                let g = mode.gamma();
                let textbook = mode.amplitude() * (y.cos() - y.cosh() + g * (y.sin() - y.sinh()));
                assert!((mode.phi(x) - textbook).abs() < 1e-13, "x = {x}");
            }
        }
    }

    #[test]
    fn growth_and_tip_closed_forms_agree_with_the_general_forms() {
        // Cases on both sides of s = 1 and with either condition imposed.
        for (s, mu, iota) in [
            (0.5, 3.0, 0.0),
            (1.5, 0.0, 0.0),
            (4.0, 2.0, 0.0),
            (0.5, 0.0, 100.0),
            (4.0, 0.0, 5.0),
        ] {
            let c = shape_coefficients(s, mu, iota);
            let expected = (1.0 + c.gamma) * s.exp();
            assert!((c.growth - expected).abs() < 1e-12 * c.growth.abs().max(1.0));
            let general = unnormalised_derivatives(s, s, c.gamma, c.growth);
            for (closed, direct) in c.tip.iter().zip(general) {
                assert!((closed - direct).abs() < 1e-12 * direct.abs().max(1.0));
            }
        }
    }
}
