//! One step of classical fourth-order Runge–Kutta on the state `x = (Q, Q̇)`,
//! `x' = (Q̇, Q̈(Q, Q̇, B τ))`, with the generalised force `B τ` held over the step (the
//! paper's zero-order hold of the torque: all four stages use `τ(t_k)`).
//!
//! The step is written once, over any number type `S` with IEEE `+` and `× f64`
//! ([`rk4_step_with`]): [`rk4_step`] is it at `S = f64` with [`forward_dynamics`] as the
//! stage function; SIMD lanes that carry several runs at once call it with the same
//! operations in the same order, so each lane reproduces the bits of its `f64` run.

use std::ops::{Add, Mul};

use crate::dynamics::{forward_dynamics, DynamicsError};
use crate::model::{Arm, Dynamics};

/// The state `(Q, Q̇)` at `t + h` from `(q, qd)` at `t`, given the first stage
/// `qdd = Q̈(q, qd)` (which the caller has already evaluated for its output) and the held
/// generalised force `force`. Stage times only label errors.
#[inline]
pub fn rk4_step<const DOF: usize, const LINKS: usize, B: Dynamics<DOF, LINKS>>(
    arm: &Arm<B, DOF, LINKS>,
    state: (&[f64; DOF], &[f64; DOF]),
    qdd: &[f64; DOF],
    force: &[f64; DOF],
    t: f64,
    h: f64,
) -> Result<([f64; DOF], [f64; DOF]), DynamicsError> {
    rk4_step_with(state, qdd, h, |q, qd, offset| {
        forward_dynamics(arm, (q, qd), force, t + offset).map(|solved| solved.qdd)
    })
}

/// [`rk4_step`] for any stage function: `acceleration(Q, Q̇, offset)` is `Q̈` at the stage
/// state, `offset` (s) the stage time after the step start (`h/2`, `h/2`, `h`).
#[inline]
pub fn rk4_step_with<S, E, const DOF: usize>(
    (q, qd): (&[S; DOF], &[S; DOF]),
    qdd: &[S; DOF],
    h: f64,
    mut acceleration: impl FnMut(&[S; DOF], &[S; DOF], f64) -> Result<[S; DOF], E>,
) -> Result<([S; DOF], [S; DOF]), E>
where
    S: Copy + Add<Output = S> + Mul<f64, Output = S>,
{
    let half = 0.5 * h;
    let (q2, qd2) = (axpy(q, half, qd), axpy(qd, half, qdd));
    let qdd2 = acceleration(&q2, &qd2, half)?;
    let (q3, qd3) = (axpy(q, half, &qd2), axpy(qd, half, &qdd2));
    let qdd3 = acceleration(&q3, &qd3, half)?;
    let (q4, qd4) = (axpy(q, h, &qd3), axpy(qd, h, &qdd3));
    let qdd4 = acceleration(&q4, &qd4, h)?;
    let sixth = h / 6.0;
    let mut next_q = *q;
    let mut next_qd = *qd;
    for i in 0..DOF {
        next_q[i] = next_q[i] + (qd[i] + qd2[i] * 2.0 + qd3[i] * 2.0 + qd4[i]) * sixth;
        next_qd[i] = next_qd[i] + (qdd[i] + qdd2[i] * 2.0 + qdd3[i] * 2.0 + qdd4[i]) * sixth;
    }
    Ok((next_q, next_qd))
}

/// `x + a y`.
#[inline]
fn axpy<S, const DOF: usize>(x: &[S; DOF], a: f64, y: &[S; DOF]) -> [S; DOF]
where
    S: Copy + Add<Output = S> + Mul<f64, Output = S>,
{
    let mut out = *x;
    for i in 0..DOF {
        out[i] = out[i] + y[i] * a;
    }
    out
}
