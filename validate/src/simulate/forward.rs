//! Forward dynamics: eq. 27 solved for the accelerations,
//! `Q̈ = M⁻¹ (B τ − f − g − D Q̇ − K Q)` (MODEL.md), with `M` factorised by Cholesky on the
//! stack (nalgebra `SMatrix`), so that an evaluation allocates nothing. Every RK4 stage of
//! [`crate::simulate::simulate`] is one call of [`joint_acceleration`].

use nalgebra::{SMatrix, SVector};

use super::SimulationError;
use crate::model::{Dynamics, ModelMatrices};

/// Forward dynamics, eq. 27 solved for the accelerations:
/// `Q̈ = M⁻¹ (B τ − h − D Q̇ − K Q)` with `h = f + g` — one evaluation of
/// [`Dynamics::mass_matrix_and_bias`] and one [`acceleration_from_terms`], exactly as every
/// RK4 stage of [`crate::simulate::simulate`] does it. `force` is the generalised force `B τ`
/// ([`ModelMatrices::generalised_force`]); `time` (s) only labels the errors (a non-finite
/// value, a mass matrix that is not positive definite).
pub fn joint_acceleration<const DOF: usize, B: Dynamics<DOF>>(
    backend: &B,
    matrices: &ModelMatrices<DOF>,
    q: &[f64; DOF],
    qd: &[f64; DOF],
    force: &[f64; DOF],
    time: f64,
) -> Result<[f64; DOF], SimulationError> {
    let terms = backend.mass_matrix_and_bias(q, qd);
    acceleration_from_terms(matrices, (&terms.0, &terms.1), (q, qd), force, time)
}

/// The linear-algebra share of [`joint_acceleration`] for given `M` and `h`: the right-hand
/// side `B τ − h − D Q̇ − K Q` and its stack Cholesky solve, with every input and output
/// checked to be finite.
pub fn acceleration_from_terms<const DOF: usize>(
    matrices: &ModelMatrices<DOF>,
    (mass, bias): (&[[f64; DOF]; DOF], &[f64; DOF]),
    (q, qd): (&[f64; DOF], &[f64; DOF]),
    force: &[f64; DOF],
    time: f64,
) -> Result<[f64; DOF], SimulationError> {
    for (row, entries) in mass.iter().enumerate() {
        if let Some(col) = entries.iter().position(|v| !v.is_finite()) {
            return Err(SimulationError::NotFinite {
                time,
                quantity: "mass matrix",
                index: row * DOF + col,
            });
        }
    }
    if let Some(index) = bias.iter().position(|v| !v.is_finite()) {
        return Err(SimulationError::NotFinite {
            time,
            quantity: "bias",
            index,
        });
    }
    let stiffness = &matrices.stiffness;
    let damping = &matrices.damping;
    let rhs = SVector::<f64, DOF>::from_fn(|i, _| {
        let mut value = force[i] - bias[i];
        for j in 0..DOF {
            value -= damping[i][j] * qd[j] + stiffness[i][j] * q[j];
        }
        value
    });
    let cholesky = SMatrix::<f64, DOF, DOF>::from_fn(|i, j| mass[i][j])
        .cholesky()
        .ok_or(SimulationError::MassNotPositiveDefinite { time })?;
    let solution = cholesky.solve(&rhs);
    let mut qdd = [0.0; DOF];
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
