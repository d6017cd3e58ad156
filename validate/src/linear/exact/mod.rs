//! Exact natural frequencies of the continuous arm, linearised about rest: the second,
//! independent route to the frequencies that the assumed-modes model approximates. No mode
//! shape, no modal constant and no Ritz basis enters: each link is a continuous
//! Euler–Bernoulli beam whose exact frequency-domain (dynamic) stiffness is closed-form in
//! `β`, the beams are assembled with the junction conditions, and the Wittrick–Williams count
//! brackets every root so that none is skipped.
//!
//! # The linearised arm (MODEL.md's kinematics at rest, `θ1` arbitrary, `θ2` fixed, `q = 0`)
//! Write `w1(x) = x θ1 + v1(x)` for link 1's absolute transverse displacement and
//! `w2(x) = c w1(l1) + x ψ + v2(x)` for link 2's, with `ψ = θ1 + v1'(l1) + θ2 = w1'(l1) + θ2`
//! the angle of link 2's base (the frame after `E1 A(θ2)`), `c = cos θ2`, `s = sin θ2`.
//! Link 1's tip moves by `w1(l1)` along link 1's normal; of that, `c w1(l1)` is transverse to
//! link 2 and `s w1(l1)` lies along link 2's axis, and since the links are inextensible link 2
//! and the payload translate rigidly by `s w1(l1)` along that axis. Linearised about rest the
//! kinetic and strain energies are exactly the quadratic part of MODEL.md's `T` and `U`:
//!
//! `2T = J_h1 ẇ1'(0)² + ∫ρ1 ẇ1² + [M_h2 + (m2 + M_p) s²] ẇ1(l1)² + J_h2 ψ̇²
//!       + ∫ρ2 ẇ2² + M_p ẇ2(l2)² + J_p ẇ2'(l2)²`,  `2U = ∫EI1 (w1'')² + ∫EI2 (w2'')²`
//!
//! (`ψ̇ = ω2` is hub 2's rate, which turns with link 2's base; `ẇ2'(l2) = ω3` the payload's).
//! Its stationary harmonic motions `w e^{iωt}` are, with `β_i⁴ = ρ_i ω² / EI_i`:
//! - in each link, `EI_i w_i'''' = ρ_i ω² w_i`;
//! - at the hub, `w1(0) = 0` and either `w1'(0)` free with the moment balance
//!   `EI1 w1''(0) = −ω² J_h1 w1'(0)` (**hubs free**: no torque) or `w1'(0) = 0`
//!   (**hubs clamped**: `θ1` held);
//! - at joint 2, `w2(0) = c w1(l1)` and either `w2'(0)` independent, with no moment passing
//!   the joint: `EI1 w1''(l1) = 0` and `EI2 w2''(0) = −ω² J_h2 w2'(0)` (hubs free), or
//!   `w2'(0) = w1'(l1)` (hubs clamped: `θ2` held, slope continuity) with the moment balance
//!   `EI1 w1''(l1) − EI2 w2''(0) = ω² J_h2 w1'(l1)`; and the shear balance
//!   `EI1 w1'''(l1) − c EI2 w2'''(0) = −ω² [M_h2 + (m2 + M_p) s²] w1(l1)`;
//! - at the payload, `EI2 w2''(l2) = ω² J_p w2'(l2)` and `EI2 w2'''(l2) = −ω² M_p w2(l2)`.
//!
//! A chain of `n` links (1 to 4) is the same link by link: link `i+1`'s base moves with link
//! `i`'s tip, whose displacement in link `i`'s frame is `(a_i, w_i(l_i))` with `a_i` link
//! `i`'s axial displacement (`a_1 = 0`; `a_i+1 = c a_i + s w_i(l_i)`,
//! `w_i+1(0) = −s a_i + c w_i(l_i)` with `c, s` of `θ_i+1`); link `i`, the motor at its tip
//! (mass `M_h,i+1`) or the payload translate along its axis by `a_i`; hub `i+1` (`J_h,i+1`)
//! turns with link `i+1`'s base; each joint is free of moment (hubs free) or carries the
//! slope across (hubs clamped). For two links this is the list above, term by term, so the
//! two-link results are the same to the bit (`validate/tests/exact_chains.rs`).
//!
//! Undamped. In the hubs-free case every joint angle moves rigidly at `ω = 0` (one rigid mode
//! per joint, two for the two-link arm); only the flexible frequencies are reported.
//!
//! # Method
//! 1. **Member dynamic stiffness.** For a uniform beam the exact relation between the end
//!    displacements `[w(0), l w'(0), w(l), l w'(l)]` and the end forces at frequency `ω` is
//!    (in units `EI/l³`, `σ = βl`, `Δ = 1 − cos σ cosh σ`)
//!
//!    `K(σ) = 1/Δ · [[σ³g, σ²p, −σ³S₊, σ²C₋], [σ²p, σf, −σ²C₋, σS₋],
//!                   [−σ³S₊, −σ²C₋, σ³g, −σ²p], [σ²C₋, σS₋, −σ²p, σf]]`
//!
//!    with `g = sin σ cosh σ + cos σ sinh σ`, `f = sin σ cosh σ − cos σ sinh σ`,
//!    `p = sin σ sinh σ`, `S₊ = sinh σ + sin σ`, `S₋ = sinh σ − sin σ`, `C₋ = cosh σ − cos σ`
//!    (its `σ → 0` limit is the static beam stiffness `[[12, 6, −12, 6], …]`). Every entry is
//!    a ratio of functions scaled by `e^{−σ}` and free of cancellation
//!    ([`ScaledBeamFunctions`]), so nothing overflows or cancels at any `σ`.
//! 2. **Assembly.** The global coordinates are the junction displacements and slopes, the
//!    member ends are linear in them (`T_m`, which carries `c` and the clamped-case slope
//!    continuity), and the rigid bodies add `−ω² m a aᵀ` for a body of inertia `m` moving
//!    with `a·u`: `D(ω) = Σ T_mᵀ K_m T_m − ω² Σ m a aᵀ`. `D` is the stationary value of
//!    `U − ω²T` over the beams' interiors, so its zero determinant gives the frequencies.
//! 3. **Counting (Wittrick & Williams 1971).** The number of natural frequencies below `ω` is
//!    `J(ω) = J₀(ω) + s{D(ω)}`: `J₀` is the members' clamped–clamped frequencies below `ω`
//!    (the poles of `D`), `s{D}` the number of negative eigenvalues of `D` (Sylvester's
//!    inertia, from faer's symmetric eigenvalues after a diagonal congruence that keeps rows
//!    of very different size comparable). Bisection on `J` isolates every root, however
//!    close.
//! 4. **Refinement.** Near a member's clamped–clamped frequency `D` has entries of order
//!    `1/Δ` that swamp its small eigenvalue, and higher roots of a beam lie exponentially
//!    close to such poles; so each isolated root is refined on the sign of a second,
//!    pole-free form of the same equations: the determinant of the boundary-value problem in
//!    the members' solution coefficients (split exponentials `cos σξ, sin σξ, e^{−σξ},
//!    e^{−σ(1−ξ)}` for `σ ≥ 1`, Krylov–Duncan functions below), bisected to adjacent doubles.
//!    The two forms are tied together exactly (`f̂ = K(σ) ·` end coordinates for every
//!    solution, a unit test), and the refinement fails loudly if the determinant does not
//!    change sign where the count steps.

use model_spec::{LinkSpec, Spec, SpecError};
use serde::Serialize;

use super::modal::HubCondition;

mod member;
mod structure;

pub use member::{member_boundary_matrices, member_dynamic_stiffness};
pub use structure::{BeamStructure, Member, RigidBody};

/// The largest number of frequencies one call may ask for (a guard against a runaway
/// search, far above what any report uses).
pub const MAX_FREQUENCY_COUNT: usize = 200;

/// Number of frequencies `flexarm exact` reports by default.
pub const DEFAULT_FREQUENCY_COUNT: usize = 6;

/// Why the exact frequencies could not be computed.
#[derive(Debug, thiserror::Error)]
pub enum ExactError {
    /// The spec breaks a rule (the message names the field).
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// A structure parameter is out of range.
    #[error("{field}: {rule}, got {value}")]
    Invalid {
        /// What is wrong (`theta2`, `count`, `member[1].rho`, …).
        field: String,
        /// The rule it breaks.
        rule: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The joint angles are not one per joint after the first.
    #[error(
        "joint_angles: {found} given for {links} link{}; expected {} (θ2 to θ{links})",
        if *.links == 1 { "" } else { "s" },
        .links - 1
    )]
    JointAngleCount {
        /// The number of angles given.
        found: usize,
        /// The spec's number of links.
        links: usize,
    },
    /// The eigenvalue count of the dynamic stiffness could not be formed.
    #[error("eigenvalues of the dynamic stiffness at ω = {omega} rad/s did not converge")]
    Eigen {
        /// The frequency, rad/s.
        omega: f64,
    },
    /// The root search did not find the requested frequencies (not expected for valid
    /// inputs; reported instead of a panic).
    #[error("exact frequency search: {detail}")]
    RootSearch {
        /// What went wrong.
        detail: String,
    },
}

fn invalid(field: impl Into<String>, rule: &'static str, value: f64) -> ExactError {
    ExactError::Invalid {
        field: field.into(),
        rule,
        value,
    }
}

/// The parameters of the continuous arm (everything of a spec that the exact solution
/// uses: no modes per link, no tip-load preset, no damping) at one configuration of its
/// joints.
#[derive(Clone, Debug, PartialEq)]
pub struct ContinuousArm {
    /// The links, base to tip (1 to [`MAX_LINKS`](model_spec::MAX_LINKS)).
    pub links: Vec<LinkSpec>,
    /// `J_h1, …, J_hn`, one per link, kg m².
    pub hub_inertia: Vec<f64>,
    /// `M_h2, …, M_hn`, the motors at joints 2 to n, kg.
    pub motor_mass: Vec<f64>,
    /// `M_p`, kg.
    pub payload_mass: f64,
    /// `J_p`, kg m².
    pub payload_inertia: f64,
    /// The fixed joint angles `θ2, …, θn`, rad (none for one link).
    pub joint_angles: Vec<f64>,
}

impl ContinuousArm {
    /// The arm of `spec` with joint 2 at `theta2` and every later joint straight (a one-link
    /// arm has no joint 2: `theta2` must be 0).
    ///
    /// # Errors
    /// As [`ContinuousArm::at_joint_angles`]; [`ExactError::Invalid`] naming `theta2` if it
    /// is not finite, or not 0 for one link.
    pub fn new(spec: &Spec, theta2: f64) -> Result<ContinuousArm, ExactError> {
        spec.validate()?;
        if !theta2.is_finite() {
            return Err(invalid("theta2", "must be a finite angle in rad", theta2));
        }
        let joints = spec.links.len() - 1;
        if joints == 0 && theta2 != 0.0 {
            return Err(invalid(
                "theta2",
                "a one-link arm has no joint 2; must be 0",
                theta2,
            ));
        }
        let mut angles = vec![0.0; joints];
        if let Some(first) = angles.first_mut() {
            *first = theta2;
        }
        ContinuousArm::at_joint_angles(spec, &angles)
    }

    /// The arm of `spec` at joint angles `[θ2, …, θn]` (one per link but the first).
    ///
    /// # Errors
    /// [`ExactError::Spec`] if the spec breaks a rule, [`ExactError::Invalid`] naming
    /// `joint_angles` if there is not one angle per joint after the first, or
    /// `joint_angles[k]` (θ_{k+1}) if it is not finite.
    pub fn at_joint_angles(spec: &Spec, joint_angles: &[f64]) -> Result<ContinuousArm, ExactError> {
        spec.validate()?;
        let joints = spec.links.len() - 1;
        if joint_angles.len() != joints {
            return Err(ExactError::JointAngleCount {
                found: joint_angles.len(),
                links: spec.links.len(),
            });
        }
        for (index, &angle) in joint_angles.iter().enumerate() {
            if !angle.is_finite() {
                return Err(invalid(
                    format!("joint_angles[{}] (theta{})", index + 1, index + 2),
                    "must be a finite angle in rad",
                    angle,
                ));
            }
        }
        Ok(ContinuousArm {
            links: spec.links.clone(),
            hub_inertia: spec.hub.inertia.clone(),
            motor_mass: spec.hub.motor_mass.clone(),
            payload_mass: spec.payload.mass,
            payload_inertia: spec.payload.inertia,
            joint_angles: joint_angles.to_vec(),
        })
    }

    /// The arm as a [`BeamStructure`] for one hub condition (module doc, step 2).
    ///
    /// Coordinates, hubs free: for each link `i` in turn its base slope `w_i'(0)`, tip
    /// deflection `w_i(l_i)` and tip slope `w_i'(l_i)` (for two links
    /// `u = [w1'(0), w1(l1), w1'(l1), w2'(0), w2(l2), w2'(l2)]`); hubs clamped: each link's
    /// tip deflection and tip slope, with `w1'(0) = 0` and `w_i+1'(0) = w_i'(l_i)`.
    ///
    /// Link `i + 1`'s base moves with link `i`'s tip: with `a_i` the axial displacement of
    /// link `i` (every point of an inextensible link moves along its axis alike; `a_1 = 0`)
    /// and `(c, s)` the cosine and sine of `θ_i+1`, `a_i+1 = c a_i + s w_i(l_i)` and
    /// `w_i+1(0) = −s a_i + c w_i(l_i)`. Link `i`, the motor at its tip (or the payload)
    /// translate along its axis by `a_i`.
    ///
    /// # Errors
    /// [`ExactError::Invalid`] naming a parameter that is not finite or out of range, or
    /// lists whose lengths do not fit the links.
    pub fn structure(&self, hubs: HubCondition) -> Result<BeamStructure, ExactError> {
        let n = self.links.len();
        if n == 0 {
            return Err(invalid("links", "must be at least one link", 0.0));
        }
        let lists = [
            ("hub_inertia", self.hub_inertia.len(), n),
            ("motor_mass", self.motor_mass.len(), n - 1),
            ("joint_angles", self.joint_angles.len(), n - 1),
        ];
        for (field, found, expected) in lists {
            if found != expected {
                return Err(invalid(
                    format!("{field} ({expected} expected for {n} links)"),
                    "must have one entry per joint it describes",
                    found as f64,
                ));
            }
        }
        // Where each link's end quantities sit in u (None: held at zero).
        struct LinkCoordinates {
            base_slope: Option<usize>,
            tip_deflection: usize,
            tip_slope: usize,
        }
        let (size, layout): (usize, Vec<LinkCoordinates>) = match hubs {
            HubCondition::Free => (
                3 * n,
                (0..n)
                    .map(|i| LinkCoordinates {
                        base_slope: Some(3 * i),
                        tip_deflection: 3 * i + 1,
                        tip_slope: 3 * i + 2,
                    })
                    .collect(),
            ),
            // θ1 held: w1'(0) = 0; θ_i+1 held: w_i+1'(0) = w_i'(l_i).
            HubCondition::Clamped => (
                2 * n,
                (0..n)
                    .map(|i| LinkCoordinates {
                        base_slope: i.checked_sub(1).map(|previous| 2 * previous + 1),
                        tip_deflection: 2 * i,
                        tip_slope: 2 * i + 1,
                    })
                    .collect(),
            ),
        };
        let unit = |index: Option<usize>, factor: f64| -> Vec<f64> {
            let mut row = vec![0.0; size];
            if let Some(i) = index {
                row[i] = factor;
            }
            row
        };
        // Each link's axial displacement a_i and base deflection w_i(0) as rows over u.
        let mut axial = vec![unit(None, 1.0)];
        let mut base_deflection = vec![unit(None, 1.0)];
        for (i, &angle) in self.joint_angles.iter().enumerate() {
            let (sin, cos) = angle.sin_cos();
            let tip = unit(Some(layout[i].tip_deflection), 1.0);
            let a = &axial[i];
            let next_axial = (0..size).map(|k| cos * a[k] + sin * tip[k]).collect();
            let next_base = (0..size).map(|k| -sin * a[k] + cos * tip[k]).collect();
            axial.push(next_axial);
            base_deflection.push(next_base);
        }
        let members = self
            .links
            .iter()
            .zip(&layout)
            .zip(&base_deflection)
            .map(|((&link, coordinates), base)| Member {
                link,
                ends: [
                    base.clone(),
                    unit(coordinates.base_slope, 1.0),
                    unit(Some(coordinates.tip_deflection), 1.0),
                    unit(Some(coordinates.tip_slope), 1.0),
                ],
            })
            .collect();
        let mut bodies = Vec::with_capacity(3 * n);
        for joint in 0..n - 1 {
            let next = joint + 1;
            // The motor at link `joint`'s tip translates with that tip.
            bodies.push(RigidBody {
                inertia: self.motor_mass[joint],
                motion: unit(Some(layout[joint].tip_deflection), 1.0),
            });
            // The next link and what sits at its tip (the next motor or the payload)
            // translate along its axis.
            let at_its_tip = match self.motor_mass.get(next) {
                Some(&motor) => motor,
                None => self.payload_mass,
            };
            bodies.push(RigidBody {
                inertia: self.links[next].rho * self.links[next].length + at_its_tip,
                motion: axial[next].clone(),
            });
            // The hub at the next link's base turns with that base.
            bodies.push(RigidBody {
                inertia: self.hub_inertia[next],
                motion: unit(layout[next].base_slope, 1.0),
            });
        }
        let last = &layout[n - 1];
        bodies.push(RigidBody {
            inertia: self.payload_mass,
            motion: unit(Some(last.tip_deflection), 1.0),
        });
        // The payload turns with the last link's tip.
        bodies.push(RigidBody {
            inertia: self.payload_inertia,
            motion: unit(Some(last.tip_slope), 1.0),
        });
        if layout[0].base_slope.is_some() {
            bodies.push(RigidBody {
                inertia: self.hub_inertia[0],
                motion: unit(layout[0].base_slope, 1.0),
            });
        }
        BeamStructure::new(size, members, bodies)
    }

    /// The `count` lowest flexible natural frequencies, Hz, ascending, for one hub condition.
    ///
    /// # Errors
    /// As [`ContinuousArm::structure`] and [`BeamStructure::natural_frequencies`].
    pub fn frequencies_hz(&self, hubs: HubCondition, count: usize) -> Result<Vec<f64>, ExactError> {
        Ok(self
            .structure(hubs)?
            .natural_frequencies(count)?
            .into_iter()
            .map(|omega| omega / std::f64::consts::TAU)
            .collect())
    }
}

/// The exact flexible frequencies of one configuration, both hub conditions (the JSON of
/// `flexarm exact`). It serialises as `{"theta2", "payload_kg", "hubs_free_hz",
/// "hubs_clamped_hz"}` for two links and with `"joint_angles": [θ2, …, θn]` in place of
/// `"theta2"` for any other number (an empty list for one link).
#[derive(Clone, Debug, PartialEq)]
pub struct ExactFrequencies {
    /// Joint angles `θ2, …, θn`, rad (none for one link).
    pub joint_angles: Vec<f64>,
    /// Payload mass `M_p`, kg.
    pub payload_kg: f64,
    /// Hubs free, flexible modes only (the rigid zeros, one per joint, dropped), Hz,
    /// ascending.
    pub hubs_free_hz: Vec<f64>,
    /// Hubs clamped, Hz, ascending.
    pub hubs_clamped_hz: Vec<f64>,
}

impl ExactFrequencies {
    /// Joint angle `θ2`, rad; `None` for one link.
    pub fn theta2(&self) -> Option<f64> {
        self.joint_angles.first().copied()
    }
}

impl Serialize for ExactFrequencies {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut map = serializer.serialize_struct("ExactFrequencies", 4)?;
        match self.joint_angles.as_slice() {
            [theta2] => map.serialize_field("theta2", theta2)?,
            angles => map.serialize_field("joint_angles", angles)?,
        }
        map.serialize_field("payload_kg", &self.payload_kg)?;
        map.serialize_field("hubs_free_hz", &self.hubs_free_hz)?;
        map.serialize_field("hubs_clamped_hz", &self.hubs_clamped_hz)?;
        map.end()
    }
}

/// The `count` lowest exact natural frequencies of `spec`'s arm at rest with joint 2 at
/// `theta2` and every later joint straight, hubs free and hubs clamped (a one-link arm has no
/// joint 2: `theta2` must be 0).
///
/// # Errors
/// [`ExactError`] for an invalid spec, angle or count, or a failed search.
pub fn exact_frequencies(
    spec: &Spec,
    theta2: f64,
    count: usize,
) -> Result<ExactFrequencies, ExactError> {
    frequencies_of(ContinuousArm::new(spec, theta2)?, count)
}

/// The `count` lowest exact natural frequencies of `spec`'s arm at rest at joint angles
/// `[θ2, …, θn]`, hubs free and hubs clamped.
///
/// # Errors
/// [`ExactError`] for an invalid spec, angles or count, or a failed search.
pub fn exact_frequencies_at(
    spec: &Spec,
    joint_angles: &[f64],
    count: usize,
) -> Result<ExactFrequencies, ExactError> {
    frequencies_of(ContinuousArm::at_joint_angles(spec, joint_angles)?, count)
}

fn frequencies_of(arm: ContinuousArm, count: usize) -> Result<ExactFrequencies, ExactError> {
    Ok(ExactFrequencies {
        hubs_free_hz: arm.frequencies_hz(HubCondition::Free, count)?,
        hubs_clamped_hz: arm.frequencies_hz(HubCondition::Clamped, count)?,
        payload_kg: arm.payload_mass,
        joint_angles: arm.joint_angles,
    })
}

#[cfg(test)]
mod tests {
    use super::member::*;
    use super::structure::*;
    use faer::Mat;

    /// `[w, w', w'', w''']` of `w = a cos βx + b sin βx + c cosh βx + d sinh βx`.
    fn beam_solution(coefficients: [f64; 4], beta: f64, x: f64) -> [f64; 4] {
        let [a, b, c, d] = coefficients;
        let (sin, cos) = (beta * x).sin_cos();
        let (sinh, cosh) = ((beta * x).sinh(), (beta * x).cosh());
        let trig = [a * cos + b * sin, -a * sin + b * cos];
        let hyp = [c * cosh + d * sinh, c * sinh + d * cosh];
        [
            trig[0] + hyp[0],
            beta * (trig[1] + hyp[1]),
            beta * beta * (-trig[0] + hyp[0]),
            beta.powi(3) * (-trig[1] + hyp[1]),
        ]
    }

    /// Solves the 4 × 4 system `A c = r` (faer's LU with partial pivoting).
    fn solve4(a: [[f64; 4]; 4], r: [f64; 4]) -> [f64; 4] {
        use faer::prelude::Solve;
        let lu = Mat::from_fn(4, 4, |i, j| a[i][j]).partial_piv_lu();
        let x = lu.solve(Mat::from_fn(4, 1, |i, _| r[i]));
        std::array::from_fn(|i| x[(i, 0)])
    }

    #[test]
    fn member_stiffness_is_the_energy_of_the_exact_beam_solution() {
        // For the exact harmonic solution w with end values u = [w(0), l w'(0), w(l), l w'(l)],
        // ∫EI w''² − ω² ∫ρ w² = uᵀ K u (units EI/l³ with EI = ρ = l = 1, so β = σ), by an
        // independent route: the solution from its four coefficients and a quadrature of the
        // energy. σ below and above the series switch and past two poles.
        let rule = model_spec::GaussLegendre::new(12, 16);
        for sigma in [0.3, 0.99, 1.7, 4.0, 8.3, 12.5] {
            let (k, _) = member_dynamic_stiffness(sigma);
            let matrix = {
                let at0 = |j: usize| beam_solution(unit4(j), sigma, 0.0);
                let at1 = |j: usize| beam_solution(unit4(j), sigma, 1.0);
                // Row i: the end coordinate i of each unit coefficient vector (column j).
                let column: [[f64; 4]; 4] = std::array::from_fn(|j| {
                    let (start, end) = (at0(j), at1(j));
                    [start[0], start[1], end[0], end[1]]
                });
                std::array::from_fn(|i| std::array::from_fn(|j| column[j][i]))
            };
            for u in [
                [1.0, 0.0, 0.0, 0.0],
                [0.0, 1.0, 0.0, 0.0],
                [0.3, -0.7, 1.1, 0.4],
                [-0.2, 0.5, 0.9, -1.3],
            ] {
                let coefficients = solve4(matrix, u);
                let energy = rule.integrate(0.0, 1.0, |x| {
                    let w = beam_solution(coefficients, sigma, x);
                    w[2] * w[2] - sigma.powi(4) * w[0] * w[0]
                });
                let quadratic: f64 = (0..4)
                    .flat_map(|i| (0..4).map(move |j| (i, j)))
                    .map(|(i, j)| u[i] * k[i][j] * u[j])
                    .sum();
                let size = k.iter().flatten().fold(0.0_f64, |a, b| a.max(b.abs()));
                assert!(
                    (energy - quadratic).abs() <= 1e-9 * size,
                    "σ = {sigma}, u = {u:?}: energy {energy}, uᵀKu {quadratic}"
                );
            }
        }
    }

    fn unit4(j: usize) -> [f64; 4] {
        let mut e = [0.0; 4];
        e[j] = 1.0;
        e
    }

    #[test]
    fn boundary_matrices_and_dynamic_stiffness_are_the_same_member() {
        // For every solution, end forces = K(σ) · end coordinates: F = K E, in both bases
        // (each also on the other side of the switch, where it is still usable).
        for (sigma, basis) in [
            (0.02, SolutionBasis::KrylovDuncan),
            (0.7, SolutionBasis::KrylovDuncan),
            (1.3, SolutionBasis::KrylovDuncan),
            (0.8, SolutionBasis::SplitExponential),
            (2.2, SolutionBasis::SplitExponential),
            (9.6, SolutionBasis::SplitExponential),
            (16.5, SolutionBasis::SplitExponential),
        ] {
            let (k, _) = member_dynamic_stiffness(sigma);
            let (coordinates, forces) = member_boundary_matrices_in(sigma, basis);
            for a in 0..4 {
                for c in 0..4 {
                    let product: f64 = (0..4).map(|b| k[a][b] * coordinates[b][c]).sum();
                    // The product's own round-off is of order ε |K| |E|.
                    let size: f64 = (0..4).map(|b| (k[a][b] * coordinates[b][c]).abs()).sum();
                    assert!(
                        (product - forces[a][c]).abs() <= 1e-12 * size.max(1.0),
                        "σ = {sigma}, {basis:?}: (K E)[{a}][{c}] = {product}, F = {}",
                        forces[a][c]
                    );
                }
            }
        }
    }

    #[test]
    fn member_stiffness_tends_to_the_static_beam_stiffness_minus_the_consistent_mass() {
        // K(σ) = K_static − σ⁴ M_consistent + O(σ⁸), M_consistent = [[156, 22, 54, −13], …]/420.
        let consistent = [
            [156.0, 22.0, 54.0, -13.0],
            [22.0, 4.0, 13.0, -3.0],
            [54.0, 13.0, 156.0, -22.0],
            [-13.0, -3.0, -22.0, 4.0],
        ];
        let sigma: f64 = 0.05;
        let (k, j0) = member_dynamic_stiffness(sigma);
        assert_eq!(j0, 0);
        for i in 0..4 {
            for j in 0..4 {
                let expected =
                    STATIC_MEMBER_STIFFNESS[i][j] - sigma.powi(4) * consistent[i][j] / 420.0;
                assert!(
                    (k[i][j] - expected).abs() < 1e-11,
                    "K[{i}][{j}] = {}, expected {expected}",
                    k[i][j]
                );
            }
        }
    }
}
