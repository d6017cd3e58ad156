//! The linearised model about rest (`Q = 0`, `Q̇ = 0`): the LTI system
//! `M(0) Q̈ + D Q̇ + K Q = B τ` (eq. 27 without the bias `h`, which is quadratic in the rates,
//! and with the mass matrix frozen at rest), behind the same [`Dynamics`] interface so that
//! the same RK4 and the same outputs run it (`flexarm simulate --model linearised`).
//!
//! With gravity, rest is not an equilibrium (unless `g⃗ = 0`), and gravity is linearised too:
//! `G(Q) ≈ G(0) + K_g Q` with the gravity stiffness `K_g = ∂G/∂Q` at rest, which is symmetric
//! (the Hessian of `U_g`). The model is then affine, `M(0) Q̈ + D Q̇ + (K + K_g) Q = B τ − G(0)`,
//! the first-order model about the configuration `Q = 0` that the arm is released from. For
//! `g⃗ = 0` both terms vanish and it is the LTI model above.
//!
//! Its outputs are the linearised ones: tip positions `p_i(0) + J_i(0) Q`, tip accelerations
//! `J_i(0) Q̈` (the velocity product `J̇ Q̇` is quadratic in the rates), link normals `n_i(0)`,
//! so the transverse end-point accelerations are `n_i(0)ᵀ J_i(0) Q̈`: the rows `a1`, `a2` of
//! `C`, `D` of `crate::linear::state_space` at rest. Energies are the quadratic forms
//! `½ Q̇ᵀ M(0) Q̇` and `½ Qᵀ K Q + U_g(0) + G(0)ᵀ Q + ½ Qᵀ K_g Q`, which the affine model
//! conserves without damping and torque.

use serde::Serialize;

use super::{half_quadratic_form, Arm, Dynamics, Linearisable};

/// Which equations of motion a run integrates (`--model` of `flexarm simulate` and
/// `flexarm reproduce`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum ModelKind {
    /// The full nonlinear equations of motion, eq. 27.
    #[default]
    Full,
    /// The LTI model about rest: `M(0)`, no bias, the same `K`, `D` and `B`, with the
    /// linearised outputs (built from the generated closed form).
    Linearised,
}

impl ModelKind {
    /// Both, the full model first.
    pub const ALL: [ModelKind; 2] = [ModelKind::Full, ModelKind::Linearised];

    /// The name on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Full => "full",
            ModelKind::Linearised => "linearised",
        }
    }
}

impl std::fmt::Display for ModelKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The LTI model about rest of a backend (see the module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct LtiAtRest<const DOF: usize> {
    /// `M(0)`.
    mass: [[f64; DOF]; DOF],
    /// `K`.
    stiffness: [[f64; DOF]; DOF],
    /// `U_g(0)`, J.
    gravity_potential: f64,
    /// `G(0)`.
    gravity: [f64; DOF],
    /// The gravity stiffness `K_g = ∂G/∂Q` at rest.
    gravity_stiffness: [[f64; DOF]; DOF],
    /// `p_2(0)`, `p_3(0)`, m.
    tips: [[f64; 2]; 2],
    /// `J_i(0) = ∂p_i/∂Q` at rest, `[point][axis][k]`.
    tip_jacobians: [[[f64; DOF]; 2]; 2],
    /// `n_1(0)`, `n_2(0)`.
    normals: [[f64; 2]; 2],
}

impl<const DOF: usize> LtiAtRest<DOF> {
    /// The model of `arm` (its backend and constant matrices) linearised at `Q = 0`.
    /// `K_g` is `∂(h + G)/∂Q` at rest (`acceleration_jacobian_terms` with `Q̇ = 0`, `w = 0`,
    /// where `∂h/∂Q` vanishes because `h` is quadratic in the rates).
    pub fn of_arm<B: Linearisable<DOF>>(arm: &Arm<B, DOF>) -> Self {
        let rest = [0.0; DOF];
        let (gravity_stiffness, _) = arm
            .dynamics
            .acceleration_jacobian_terms(&rest, &rest, &rest);
        Self {
            mass: arm.dynamics.mass_matrix(&rest),
            stiffness: *arm.matrices.stiffness(),
            // At rest the strain energy is zero, so U(0) is the gravity potential alone.
            gravity_potential: arm.dynamics.potential_energy(&rest),
            gravity: arm.dynamics.gravity_terms(&rest),
            gravity_stiffness,
            tips: arm.dynamics.tip_positions(&rest),
            tip_jacobians: arm.dynamics.tip_jacobians(&rest),
            normals: arm.dynamics.link_normals(&rest),
        }
    }
}

/// `J x` for both points.
fn times_jacobians<const DOF: usize>(
    jacobians: &[[[f64; DOF]; 2]; 2],
    x: &[f64; DOF],
) -> [[f64; 2]; 2] {
    jacobians.map(|point| point.map(|row| row.iter().zip(x).map(|(a, b)| a * b).sum()))
}

impl<const DOF: usize> Dynamics<DOF> for LtiAtRest<DOF> {
    fn mass_matrix(&self, _q: &[f64; DOF]) -> [[f64; DOF]; DOF] {
        self.mass
    }

    /// No bias: `h` is quadratic in the rates, so its linearisation at rest vanishes.
    fn rigid_and_coupling_terms(
        &self,
        _q: &[f64; DOF],
        _qd: &[f64; DOF],
    ) -> ([f64; DOF], [f64; DOF]) {
        ([0.0; DOF], [0.0; DOF])
    }

    fn kinetic_energy(&self, _q: &[f64; DOF], qd: &[f64; DOF]) -> f64 {
        half_quadratic_form(&self.mass, qd)
    }

    /// `G(0) + K_g Q`.
    fn gravity_terms(&self, q: &[f64; DOF]) -> [f64; DOF] {
        std::array::from_fn(|i| {
            self.gravity[i]
                + self.gravity_stiffness[i]
                    .iter()
                    .zip(q)
                    .map(|(k, q)| k * q)
                    .sum::<f64>()
        })
    }

    fn potential_energy(&self, q: &[f64; DOF]) -> f64 {
        let linear: f64 = self.gravity.iter().zip(q).map(|(g, q)| g * q).sum();
        half_quadratic_form(&self.stiffness, q)
            + self.gravity_potential
            + linear
            + half_quadratic_form(&self.gravity_stiffness, q)
    }

    fn tip_positions(&self, q: &[f64; DOF]) -> [[f64; 2]; 2] {
        let moved = times_jacobians(&self.tip_jacobians, q);
        [0, 1].map(|point| [0, 1].map(|axis| self.tips[point][axis] + moved[point][axis]))
    }

    fn tip_accelerations(
        &self,
        _q: &[f64; DOF],
        _qd: &[f64; DOF],
        qdd: &[f64; DOF],
    ) -> [[f64; 2]; 2] {
        times_jacobians(&self.tip_jacobians, qdd)
    }

    fn link_normals(&self, _q: &[f64; DOF]) -> [[f64; 2]; 2] {
        self.normals
    }
}
