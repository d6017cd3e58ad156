//! One step of classical fourth-order Runge–Kutta on the state `x = (Q, Q̇)`,
//! `x' = (Q̇, Q̈(Q, Q̇, B τ))`, with the generalised force `B τ` held over the step (the
//! paper's zero-order hold of the torque: all four stages use `τ(t_k)`).

use super::forward::joint_acceleration;
use super::SimulationError;
use crate::model::{Dynamics, ModelMatrices};

/// The state `(Q, Q̇)` at `t + h` from `(q, qd)` at `t`, given the first stage
/// `qdd = Q̈(q, qd)` (which the caller has already evaluated for its output) and the held
/// generalised force `force`. Stage times only label errors.
pub fn rk4_step<const DOF: usize, B: Dynamics<DOF>>(
    backend: &B,
    matrices: &ModelMatrices<DOF>,
    (q, qd): (&[f64; DOF], &[f64; DOF]),
    qdd: &[f64; DOF],
    force: &[f64; DOF],
    t: f64,
    h: f64,
) -> Result<([f64; DOF], [f64; DOF]), SimulationError> {
    let acceleration = |q: &[f64; DOF], qd: &[f64; DOF], time: f64| {
        joint_acceleration(backend, matrices, q, qd, force, time)
    };
    let half = 0.5 * h;
    let (q2, qd2) = (axpy(q, half, qd), axpy(qd, half, qdd));
    let qdd2 = acceleration(&q2, &qd2, t + half)?;
    let (q3, qd3) = (axpy(q, half, &qd2), axpy(qd, half, &qdd2));
    let qdd3 = acceleration(&q3, &qd3, t + half)?;
    let (q4, qd4) = (axpy(q, h, &qd3), axpy(qd, h, &qdd3));
    let qdd4 = acceleration(&q4, &qd4, t + h)?;
    let sixth = h / 6.0;
    let mut next_q = *q;
    let mut next_qd = *qd;
    for i in 0..DOF {
        next_q[i] += sixth * (qd[i] + 2.0 * qd2[i] + 2.0 * qd3[i] + qd4[i]);
        next_qd[i] += sixth * (qdd[i] + 2.0 * qdd2[i] + 2.0 * qdd3[i] + qdd4[i]);
    }
    Ok((next_q, next_qd))
}

/// `x + a y`.
fn axpy<const DOF: usize>(x: &[f64; DOF], a: f64, y: &[f64; DOF]) -> [f64; DOF] {
    let mut out = *x;
    for i in 0..DOF {
        out[i] += a * y[i];
    }
    out
}
