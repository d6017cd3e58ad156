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
pub struct Accelerations<const DOF: usize> {
    /// `Q̈`, rad/s² and modal units per s².
    pub qdd: [f64; DOF],
    /// `M(Q) = L Lᵀ`.
    pub mass_factor: Cholesky<f64, Const<DOF>>,
}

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
    solve_accelerations(backend, matrices, q, qd, force, time).map(|solved| solved.qdd)
}

/// [`joint_acceleration`], keeping the Cholesky factor of `M`: one evaluation of `M` and `h`
/// (`mass_matrix_and_bias`), then [`acceleration_from_terms`].
///
/// # Errors
/// [`SimulationError::NotFinite`] for a non-finite `M`, `h` or `Q̈`,
/// [`SimulationError::MassNotPositiveDefinite`] if the factorisation fails.
pub fn solve_accelerations<const DOF: usize, B: Dynamics<DOF>>(
    backend: &B,
    matrices: &ModelMatrices<DOF>,
    q: &[f64; DOF],
    qd: &[f64; DOF],
    force: &[f64; DOF],
    time: f64,
) -> Result<Accelerations<DOF>, SimulationError> {
    let (mass, bias) = backend.mass_matrix_and_bias(q, qd);
    acceleration_from_terms(matrices, (&mass, &bias), (q, qd), force, time)
}

/// The linear-algebra share of [`joint_acceleration`] for given `M` and `h`: the right-hand
/// side `B τ − h − D Q̇ − K Q` ([`ModelMatrices::net_force`]) and its stack Cholesky solve,
/// with every input and output checked to be finite.
pub fn acceleration_from_terms<const DOF: usize>(
    matrices: &ModelMatrices<DOF>,
    (mass, bias): (&[[f64; DOF]; DOF], &[f64; DOF]),
    (q, qd): (&[f64; DOF], &[f64; DOF]),
    force: &[f64; DOF],
    time: f64,
) -> Result<Accelerations<DOF>, SimulationError> {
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
    let rhs = SVector::<f64, DOF>::from(matrices.net_force(q, qd, force, bias));
    let mass_factor = SMatrix::<f64, DOF, DOF>::from_fn(|i, j| mass[i][j])
        .cholesky()
        .ok_or(SimulationError::MassNotPositiveDefinite { time })?;
    let solution = mass_factor.solve(&rhs);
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
    Ok(Accelerations { qdd, mass_factor })
}
