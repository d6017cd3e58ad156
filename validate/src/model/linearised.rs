//! The linearised model about rest (`Q = 0`, `Q̇ = 0`): the LTI system
//! `M(0) Q̈ + D Q̇ + K Q = B τ` (eq. 27 without the bias `h`, which is quadratic in the rates,
//! and with the mass matrix frozen at rest), behind the same [`Dynamics`] interface so that
//! the same RK4 and the same outputs run it (`flexarm simulate --model linearised`).
//!
//! Its outputs are the linearised ones: tip positions `p_i(0) + J_i(0) Q`, tip accelerations
//! `J_i(0) Q̈` (the velocity product `J̇ Q̇` is quadratic in the rates), link normals `n_i(0)`,
//! so the transverse end-point accelerations are `n_i(0)ᵀ J_i(0) Q̈`: the rows `a1`, `a2` of
//! `C`, `D` of `crate::linear::state_space` at rest. Energies are the quadratic forms
//! `½ Q̇ᵀ M(0) Q̇` and `½ Qᵀ K Q`.

use serde::Serialize;

use super::{Dynamics, Linearisable, ModelMatrices};

/// Which equations of motion a run integrates (`--model` of `flexarm simulate` and
/// `flexarm reproduce`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum ModelKind {
    /// The full nonlinear equations of motion, eq. 27.
    #[default]
    Full,
    /// The LTI model about rest, [`LinearisedAtRest`]: `M(0)`, no bias, the same `K`, `D`
    /// and `B`, with the linearised outputs (built from the generated closed form).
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
pub struct LinearisedAtRest<const DOF: usize> {
    /// `M(0)`.
    mass: [[f64; DOF]; DOF],
    /// `K`.
    stiffness: [[f64; DOF]; DOF],
    /// `p_2(0)`, `p_3(0)`, m.
    tips: [[f64; 2]; 2],
    /// `J_i(0) = ∂p_i/∂Q` at rest, `[point][axis][k]`.
    tip_jacobians: [[[f64; DOF]; 2]; 2],
    /// `n_1(0)`, `n_2(0)`.
    normals: [[f64; 2]; 2],
}

impl<const DOF: usize> LinearisedAtRest<DOF> {
    /// The model of `backend` with the constant matrices `matrices`, linearised at `Q = 0`.
    pub fn of_backend<B: Linearisable<DOF>>(backend: &B, matrices: &ModelMatrices<DOF>) -> Self {
        let rest = [0.0; DOF];
        Self {
            mass: backend.mass_matrix(&rest),
            stiffness: matrices.stiffness,
            tips: backend.tip_positions(&rest),
            tip_jacobians: backend.tip_jacobians(&rest),
            normals: backend.link_normals(&rest),
        }
    }
}

/// `xᵀ A x / 2` (the energies of a constant-matrix model).
pub(crate) fn half_quadratic_form<const DOF: usize>(
    matrix: &[[f64; DOF]; DOF],
    x: &[f64; DOF],
) -> f64 {
    let mut sum = 0.0;
    for i in 0..DOF {
        for j in 0..DOF {
            sum += x[i] * matrix[i][j] * x[j];
        }
    }
    0.5 * sum
}

/// `J x` for both points.
fn times_jacobians<const DOF: usize>(
    jacobians: &[[[f64; DOF]; 2]; 2],
    x: &[f64; DOF],
) -> [[f64; 2]; 2] {
    jacobians.map(|point| point.map(|row| row.iter().zip(x).map(|(a, b)| a * b).sum()))
}

impl<const DOF: usize> Dynamics<DOF> for LinearisedAtRest<DOF> {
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

    fn potential_energy(&self, q: &[f64; DOF]) -> f64 {
        half_quadratic_form(&self.stiffness, q)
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
