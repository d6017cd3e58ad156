//! Forward dynamics: eq. 27 solved for the accelerations,
//! `Q̈ = M⁻¹ (B τ − f − g − D Q̇ − K Q)` (MODEL.md), with `M` factorised by Cholesky on the
//! stack (nalgebra `SMatrix`), so that an evaluation allocates nothing. Every RK4 stage of
//! [`crate::simulate::simulate`] is one call of [`joint_acceleration`]; the linearisation
//! (`crate::linear::state_space`) calls [`solve_accelerations`] to reuse the factor of `M`.

use nalgebra::{Cholesky, Const, SMatrix, SVector};

use super::SimulationError;
use crate::model::{Dynamics, ModelMatrices};

/// `Q̈` at a state, with the Cholesky factor of the `M(Q)` it was solved with.
#[derive(Clone, Debug)]
pub struct Accelerations<const D: usize> {
    /// `Q̈`, rad/s² and modal units per s².
    pub qdd: [f64; D],
    /// `M(Q) = L Lᵀ`.
    pub mass_factor: Cholesky<f64, Const<D>>,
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
    solve_accelerations(backend, matrices, q, qd, force, time).map(|solved| solved.qdd)
}

/// [`joint_acceleration`], keeping the Cholesky factor of `M`: one evaluation of
/// `M` and `h` (`mass_matrix_and_bias`), checked, then one factorisation and solve.
///
/// # Errors
/// [`SimulationError::NotFinite`] for a non-finite `M`, `h` or `Q̈`,
/// [`SimulationError::MassNotPositiveDefinite`] if the factorisation fails.
pub fn solve_accelerations<const D: usize, B: Dynamics<D>>(
    backend: &B,
    matrices: &ModelMatrices<D>,
    q: &[f64; D],
    qd: &[f64; D],
    force: &[f64; D],
    time: f64,
) -> Result<Accelerations<D>, SimulationError> {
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
    let rhs = SVector::<f64, D>::from(matrices.net_force(q, qd, force, &bias));
    let mass_factor = SMatrix::<f64, D, D>::from_fn(|i, j| mass[i][j])
        .cholesky()
        .ok_or(SimulationError::MassNotPositiveDefinite { time })?;
    let solution = mass_factor.solve(&rhs);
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
    Ok(Accelerations { qdd, mass_factor })
}
