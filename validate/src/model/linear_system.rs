//! A linear second-order system `M Q̈ + D Q̇ + K Q = B τ` behind [`Dynamics`]: constant `M`,
//! no bias, `T = ½ Q̇ᵀ M Q̇`, `U = ½ Qᵀ K Q`. Its motion is known in closed form, which makes
//! it the reference problem for the integrator, the stability check and the analyses, and two
//! optional hooks turn it into a system with a position-dependent mass matrix or a bias (a
//! velocity term, or a fault such as a NaN beyond some state) without another type.
//!
//! Outputs: `p_2 = [0, Q_0]`, `p_3 = [0, Q_{DOF−1}]` with normals `e_y`, so that the end-point
//! accelerations are `a_1 = Q̈_0`, `a_2 = Q̈_{DOF−1}`.

use super::{half_quadratic_form, Dynamics};

/// A mass matrix as a function of `Q`.
pub type MassFunction<const DOF: usize> = fn(&[f64; DOF]) -> [[f64; DOF]; DOF];
/// A bias `h(Q, Q̇)`.
pub type BiasFunction<const DOF: usize> = fn(&[f64; DOF], &[f64; DOF]) -> [f64; DOF];

/// See the module doc.
#[derive(Clone, Copy, Debug)]
pub struct LinearSystem<const DOF: usize> {
    /// `M`, used unless [`LinearSystem::with_mass`] replaced it.
    pub mass: [[f64; DOF]; DOF],
    /// The `K` of the potential energy (the equations of motion take theirs from the arm's
    /// `ModelMatrices`).
    pub stiffness: [[f64; DOF]; DOF],
    mass_at: Option<MassFunction<DOF>>,
    bias: Option<BiasFunction<DOF>>,
}

impl<const DOF: usize> LinearSystem<DOF> {
    /// The system with constant mass matrix `mass` and potential `½ Qᵀ stiffness Q`.
    pub fn new(mass: [[f64; DOF]; DOF], stiffness: [[f64; DOF]; DOF]) -> Self {
        LinearSystem {
            mass,
            stiffness,
            mass_at: None,
            bias: None,
        }
    }

    /// This system with the mass matrix `mass_at(Q)` (the kinetic energy follows it).
    pub fn with_mass(self, mass_at: MassFunction<DOF>) -> Self {
        LinearSystem {
            mass_at: Some(mass_at),
            ..self
        }
    }

    /// This system with the bias `bias(Q, Q̇)`, reported as the rigid terms `f`.
    pub fn with_bias(self, bias: BiasFunction<DOF>) -> Self {
        LinearSystem {
            bias: Some(bias),
            ..self
        }
    }
}

impl<const DOF: usize> Dynamics<DOF> for LinearSystem<DOF> {
    fn mass_matrix(&self, q: &[f64; DOF]) -> [[f64; DOF]; DOF] {
        match self.mass_at {
            Some(mass_at) => mass_at(q),
            None => self.mass,
        }
    }
    fn rigid_and_coupling_terms(
        &self,
        q: &[f64; DOF],
        qd: &[f64; DOF],
    ) -> ([f64; DOF], [f64; DOF]) {
        let rigid = match self.bias {
            Some(bias) => bias(q, qd),
            None => [0.0; DOF],
        };
        (rigid, [0.0; DOF])
    }
    fn kinetic_energy(&self, q: &[f64; DOF], qd: &[f64; DOF]) -> f64 {
        half_quadratic_form(&self.mass_matrix(q), qd)
    }
    fn potential_energy(&self, q: &[f64; DOF]) -> f64 {
        half_quadratic_form(&self.stiffness, q)
    }
    fn tip_positions(&self, q: &[f64; DOF]) -> [[f64; 2]; 2] {
        [[0.0, q[0]], [0.0, q[DOF - 1]]]
    }
    fn tip_accelerations(
        &self,
        _q: &[f64; DOF],
        _qd: &[f64; DOF],
        qdd: &[f64; DOF],
    ) -> [[f64; 2]; 2] {
        [[0.0, qdd[0]], [0.0, qdd[DOF - 1]]]
    }
    fn link_normals(&self, _q: &[f64; DOF]) -> [[f64; 2]; 2] {
        [[0.0, 1.0], [0.0, 1.0]]
    }
}
