//! Forward dynamics: eq. 27 solved for the accelerations,
//! `Q̈ = M⁻¹ (B τ − f − g − D Q̇ − K Q)` (MODEL.md), with `M` factorised by Cholesky on the
//! stack (nalgebra `SMatrix`), so that an evaluation allocates nothing. Every RK4 stage of
//! [`crate::simulate::simulate`] is one call of [`joint_acceleration`].

use nalgebra::{SMatrix, SVector};

use super::SimulationError;
use crate::model::{Dynamics, ModelMatrices};

/// `B τ = [G_1 τ_1, G_2 τ_2, 0, …]`.
pub fn generalised_force<const D: usize>(torque: [f64; 2], gear_ratio: [f64; 2]) -> [f64; D] {
    let mut force = [0.0; D];
    for (joint, slot) in force.iter_mut().enumerate().take(2) {
        *slot = gear_ratio[joint] * torque[joint];
    }
    force
}

/// Forward dynamics, eq. 27 solved for the accelerations:
/// `Q̈ = M⁻¹ (B τ − h − D Q̇ − K Q)` with `h = f + g` and `M` factorised by a stack
/// Cholesky — one evaluation, exactly as every RK4 stage of [`crate::simulate::simulate`]
/// does it. `force` is the generalised force `B τ`; `time` (s) only labels the errors (a
/// non-finite value, a mass matrix that is not positive definite).
pub fn joint_acceleration<const D: usize, B: Dynamics<D>>(
    backend: &B,
    matrices: &ModelMatrices<D>,
    q: &[f64; D],
    qd: &[f64; D],
    force: &[f64; D],
    time: f64,
) -> Result<[f64; D], SimulationError> {
    let (mass, bias) = backend.mass_matrix_and_bias(q, qd);
    for (row, entries) in mass.iter().enumerate() {
        if let Some(col) = entries.iter().position(|v| !v.is_finite()) {
            return Err(SimulationError::NotFinite {
                time,
                quantity: "mass matrix",
                index: row * D + col,
            });
        }
    }
    if let Some(index) = bias.iter().position(|v| !v.is_finite()) {
        return Err(SimulationError::NotFinite {
            time,
            quantity: "velocity terms",
            index,
        });
    }
    let stiffness = &matrices.stiffness;
    let damping = &matrices.damping;
    let rhs = SVector::<f64, D>::from_fn(|i, _| {
        let mut value = force[i] - bias[i];
        for j in 0..D {
            value -= damping[i][j] * qd[j] + stiffness[i][j] * q[j];
        }
        value
    });
    let cholesky = SMatrix::<f64, D, D>::from_fn(|i, j| mass[i][j])
        .cholesky()
        .ok_or(SimulationError::MassNotPositiveDefinite { time })?;
    let solution = cholesky.solve(&rhs);
    let mut qdd = [0.0; D];
    for (i, slot) in qdd.iter_mut().enumerate() {
        *slot = solution[i];
        if !slot.is_finite() {
            return Err(SimulationError::NotFinite {
                time,
                quantity: "acceleration",
                index: i,
            });
        }
    }
    Ok(qdd)
}
