//! Forward dynamics: eq. 27 solved for the accelerations,
//! `Q̈ = M⁻¹ (B τ − h − G − D Q̇ − K Q)` (MODEL.md), with `M = L D Lᵀ` factorised on the stack
//! by the fixed-size [`LdlFactor`] (`super::solve`), so that an evaluation allocates nothing.
//! [`forward_dynamics`] returns `Q̈` with the factor of `M` (the linearisation reuses it for
//! the columns of `A` and `B`); [`forward_dynamics_into`] leaves `M` in the caller's array
//! (a run's sample reads it again for `T = ½ Q̇ᵀ M Q̇`). Every RK4 stage is one call of
//! [`forward_dynamics`].
//!
//! Finiteness is checked once, on `Q̈`: a NaN or infinity anywhere in the lower triangle of
//! `M` (all the factorisation reads) or in `h` reaches `Q̈` or a pivot. Only then, off the
//! hot path, are `M` and `h` searched for the first non-finite entry, so that the error
//! still names the quantity, its entry and the time.

use super::solve::LdlFactor;
use super::DynamicsError;
use crate::model::{Arm, Dynamics, ModelMatrices};

/// `Q̈` at a state, with the factor `M(Q) = L D Lᵀ` it was solved with.
#[derive(Clone, Debug)]
pub struct Accelerations<const DOF: usize> {
    /// `Q̈`, rad/s² and modal units per s².
    pub qdd: [f64; DOF],
    /// `M(Q) = L D Lᵀ`.
    pub mass_factor: LdlFactor<f64, DOF>,
}

/// Forward dynamics, eq. 27 solved for the accelerations:
/// `Q̈ = M⁻¹ (B τ − h − G − D Q̇ − K Q)` with the factor `M = L D Lᵀ` it was solved with: one
/// evaluation of [`Dynamics::mass_matrix_and_bias_into`] (into this function's own arrays),
/// then [`acceleration_from_terms`]. `force` is the generalised force `B τ`
/// ([`ModelMatrices::generalised_force`]); `time` (s) only labels the errors.
///
/// # Errors
/// [`DynamicsError::NotFinite`] for a non-finite `M`, bias or `Q̈`,
/// [`DynamicsError::MassNotPositiveDefinite`] if the factorisation fails.
#[inline]
pub fn forward_dynamics<const DOF: usize, const LINKS: usize, B: Dynamics<DOF, LINKS>>(
    arm: &Arm<B, DOF, LINKS>,
    (q, qd): (&[f64; DOF], &[f64; DOF]),
    force: &[f64; DOF],
    time: f64,
) -> Result<Accelerations<DOF>, DynamicsError> {
    let mut mass = [[0.0; DOF]; DOF];
    let mut bias = [0.0; DOF];
    arm.dynamics
        .mass_matrix_and_bias_into(q, qd, &mut mass, &mut bias);
    acceleration_from_terms(&arm.matrices, (&mass, &bias), (q, qd), force, time)
}

/// [`forward_dynamics`] with `M(Q)` written into the caller's `mass`, for a caller that
/// reads it again: a run's sample takes `T = ½ Q̇ᵀ M Q̇` from the `M` its accelerations were
/// solved with. Returns `Q̈`.
///
/// # Errors
/// As [`forward_dynamics`].
#[inline]
pub fn forward_dynamics_into<const DOF: usize, const LINKS: usize, B: Dynamics<DOF, LINKS>>(
    arm: &Arm<B, DOF, LINKS>,
    (q, qd): (&[f64; DOF], &[f64; DOF]),
    force: &[f64; DOF],
    time: f64,
    mass: &mut [[f64; DOF]; DOF],
) -> Result<[f64; DOF], DynamicsError> {
    let mut bias = [0.0; DOF];
    arm.dynamics
        .mass_matrix_and_bias_into(q, qd, mass, &mut bias);
    acceleration_from_terms(&arm.matrices, (mass, &bias), (q, qd), force, time)
        .map(|solved| solved.qdd)
}

/// The linear-algebra share of [`forward_dynamics`] for given `M` and `h`: the right-hand
/// side `B τ − h − D Q̇ − K Q` ([`ModelMatrices::net_force`]) and its [`LdlFactor`] solve,
/// with `Q̈` checked to be finite (see the module doc for how the error finds its cause).
/// Inlined into every caller, so that the factor, when the caller drops it, is never
/// stored.
#[inline(always)]
pub fn acceleration_from_terms<const DOF: usize, const LINKS: usize>(
    matrices: &ModelMatrices<DOF, LINKS>,
    (mass, bias): (&[[f64; DOF]; DOF], &[f64; DOF]),
    (q, qd): (&[f64; DOF], &[f64; DOF]),
    force: &[f64; DOF],
    time: f64,
) -> Result<Accelerations<DOF>, DynamicsError> {
    let rhs = matrices.net_force(q, qd, force, bias);
    let Ok(mass_factor) = LdlFactor::new(mass) else {
        return Err(first_non_finite_term(mass, bias, time)
            .unwrap_or(DynamicsError::MassNotPositiveDefinite { time }));
    };
    let qdd = mass_factor.solve(&rhs);
    if qdd.iter().all(|v| v.is_finite()) {
        return Ok(Accelerations { qdd, mass_factor });
    }
    Err(non_finite_acceleration(mass, bias, &qdd, time))
}

/// The error for a `Q̈` with a non-finite entry: the first non-finite entry of `M`, else of
/// `h`, else of `Q̈` itself (an overflow in the solve or a non-finite state).
#[cold]
#[inline(never)]
fn non_finite_acceleration<const DOF: usize>(
    mass: &[[f64; DOF]; DOF],
    bias: &[f64; DOF],
    qdd: &[f64; DOF],
    time: f64,
) -> DynamicsError {
    first_non_finite_term(mass, bias, time).unwrap_or_else(|| DynamicsError::NotFinite {
        time,
        quantity: "acceleration",
        index: qdd.iter().position(|v| !v.is_finite()).unwrap_or(0),
    })
}

/// [`DynamicsError::NotFinite`] for the first non-finite entry of `M` (row-major), else of
/// `h`; `None` if both are finite.
#[cold]
#[inline(never)]
fn first_non_finite_term<const DOF: usize>(
    mass: &[[f64; DOF]; DOF],
    bias: &[f64; DOF],
    time: f64,
) -> Option<DynamicsError> {
    let not_finite = |quantity, index| DynamicsError::NotFinite {
        time,
        quantity,
        index,
    };
    if let Some(index) = mass.iter().flatten().position(|v| !v.is_finite()) {
        return Some(not_finite("mass matrix", index));
    }
    bias.iter()
        .position(|v| !v.is_finite())
        .map(|index| not_finite("bias", index))
}

#[cfg(test)]
mod tests {
    use super::*;

    const MASS: [[f64; 3]; 3] = [[2.0, 0.5, 0.1], [0.5, 1.0, 0.2], [0.1, 0.2, 0.5]];

    fn matrices() -> ModelMatrices<3> {
        let mut stiffness = [[0.0; 3]; 3];
        stiffness[2][2] = 10.0;
        ModelMatrices::new(stiffness, [[0.0; 3]; 3], [1.0, 1.0])
    }

    fn error_for(mass: [[f64; 3]; 3], bias: [f64; 3]) -> String {
        let q = [0.0, 0.0, 0.01];
        acceleration_from_terms(
            &matrices(),
            (&mass, &bias),
            (&q, &[0.0; 3]),
            &[1.0; 3],
            0.25,
        )
        .expect_err("a non-finite or indefinite term")
        .to_string()
    }

    #[test]
    fn the_solve_satisfies_eq_27() {
        let (q, qd, force, bias) = ([0.0, 0.0, 0.01], [0.0; 3], [1.0, -0.5, 0.0], [0.1; 3]);
        let solved = acceleration_from_terms(&matrices(), (&MASS, &bias), (&q, &qd), &force, 0.0)
            .expect("positive definite");
        let rhs = matrices().net_force(&q, &qd, &force, &bias);
        for i in 0..3 {
            let product: f64 = (0..3).map(|j| MASS[i][j] * solved.qdd[j]).sum();
            assert!((product - rhs[i]).abs() < 1e-15, "row {i}");
        }
    }

    #[test]
    fn a_non_finite_term_is_named_with_its_entry_and_the_time() {
        let mut mass = MASS;
        mass[2][1] = f64::NAN;
        assert_eq!(
            error_for(mass, [0.0; 3]),
            "mass matrix is not finite at t = 0.25 s (entry 8)"
        );
        // On the diagonal a NaN fails the pivot check: still reported as not finite.
        let mut mass = MASS;
        mass[1][1] = f64::INFINITY;
        assert_eq!(
            error_for(mass, [0.0; 3]),
            "mass matrix is not finite at t = 0.25 s (entry 5)"
        );
        assert_eq!(
            error_for(MASS, [0.0, 0.0, f64::NEG_INFINITY]),
            "bias is not finite at t = 0.25 s (entry 3)"
        );
        let mut indefinite = MASS;
        indefinite[2][2] = -1.0;
        assert_eq!(
            error_for(indefinite, [0.0; 3]),
            "mass matrix not positive definite at t = 0.25 s"
        );
    }
}
