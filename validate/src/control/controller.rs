//! Joint-space feedback run inside the simulation at a control period `T_c` (a whole number
//! `n` of the run's steps) with a zero-order hold: at `t = k n h` the law reads the sampled
//! state and its torque is held until the next control instant.
//!
//! - PD: `τ_i = kp_i (θ_ref,i − θ_i) + kd_i (θ̇_ref,i − θ̇_i)`.
//! - LQR: `τ = −K (x − x_ref)`, `x = [Q; Q̇]`, `x_ref = [θ_ref, 0; θ̇_ref, 0]`, where `K` is
//!   the gain of the discrete LQR of the arm linearised at rest at the reference's end `θ*`
//!   ([`crate::linear::state_space::linearise`]), discretised by zero-order hold at `T_c`
//!   ([`crate::linear::state_space::StateSpace::discretise`]), with diagonal weights `W` on
//!   `x` and `R` on `τ` ([`super::riccati`]). Without gravity every set-point with `q = 0` is
//!   an equilibrium at `τ = 0`; with gravity it is not, and the design says so.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use model_spec::{ControlLaw, LqrWeights, ModalModel, Reference};

use super::riccati::{solve_discrete_riccati, RiccatiError};
use super::ControlError;
use crate::linear::modal::ComplexEigenvalue;
use crate::linear::state_space::{acceleration_jacobians, linearise, OperatingPoint};
use crate::model::{Arm, Linearisable};

/// The discrete LQR design at a set-point.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LqrDesign {
    /// The control period `T_c`, s.
    pub period_s: f64,
    /// The gain `K`, 2 rows (torques) of `2 DOF` entries (`[Q; Q̇]`).
    pub gain: Vec<Vec<f64>>,
    /// The eigenvalues `z` of `A_d − B_d K`, ascending in `|z|` (all inside the unit
    /// circle).
    #[serde(skip)]
    pub closed_loop: Vec<ComplexEigenvalue>,
    /// The largest `|z|` of the closed loop.
    pub spectral_radius: f64,
}

/// The diagonal of `W` for `DOF` coordinates from the weights.
fn state_weights(weights: &LqrWeights, dof: usize) -> DVector<f64> {
    let mut diagonal = DVector::zeros(2 * dof);
    for j in 0..2 {
        diagonal[j] = weights.theta[j];
        diagonal[dof + j] = weights.theta_rate[j];
    }
    for i in 2..dof {
        diagonal[i] = weights.modal;
        diagonal[dof + i] = weights.modal_rate;
    }
    diagonal
}

/// The LQR gain of `arm` (its model `model`) at rest at the hub angles `setpoint`, held over
/// `period` (see the module doc).
///
/// # Errors
/// [`ControlError`] if the set-point is not an equilibrium at zero torque, the linearisation
/// fails, or the Riccati equation has no stabilising solution.
pub fn design_lqr<const DOF: usize, B: Linearisable<DOF>>(
    arm: &Arm<B, DOF>,
    model: &ModalModel,
    setpoint: [f64; 2],
    weights: &LqrWeights,
    period: f64,
) -> Result<LqrDesign, ControlError> {
    let mut q = [0.0; DOF];
    q[..2].copy_from_slice(&setpoint);
    let point = OperatingPoint {
        q,
        qd: [0.0; DOF],
        tau: [0.0; 2],
    };
    // 1. The set-point must be an equilibrium at zero torque (no gravity load).
    let at_rest = acceleration_jacobians(arm, &point)?;
    if let Some(value) = at_rest.qdd.iter().copied().find(|v| v.abs() > 1e-9) {
        return Err(ControlError::NotAnEquilibrium {
            acceleration: value,
        });
    }
    // 2. A, B at the set-point, held over the period.
    let discrete = linearise(arm, model, &point, &[])?.discretise(period)?;
    // 3. The Riccati equation and the gain.
    let w = DMatrix::from_diagonal(&state_weights(weights, DOF));
    let r = DMatrix::from_diagonal(&DVector::from_row_slice(&weights.torque));
    let (_, gain) = solve_discrete_riccati(&discrete.a, &discrete.b, &w, &r)?;
    // 4. The closed loop it makes.
    let closed_loop = eigenvalues(&(&discrete.a - &discrete.b * &gain))?;
    let spectral_radius = closed_loop.iter().map(|z| z.modulus()).fold(0.0, f64::max);
    if spectral_radius >= 1.0 {
        return Err(ControlError::Riccati(RiccatiError::NoConvergence));
    }
    Ok(LqrDesign {
        period_s: period,
        gain: (0..2)
            .map(|row| (0..2 * DOF).map(|col| gain[(row, col)]).collect())
            .collect(),
        closed_loop,
        spectral_radius,
    })
}

/// The eigenvalues of a square matrix (faer's real non-symmetric solver), ascending in
/// modulus, ties by imaginary part.
pub fn eigenvalues(matrix: &DMatrix<f64>) -> Result<Vec<ComplexEigenvalue>, ControlError> {
    let n = matrix.nrows();
    let values = faer::Mat::from_fn(n, n, |i, j| matrix[(i, j)])
        .eigenvalues()
        .map_err(|_| ControlError::EigenNoConvergence)?;
    let mut values: Vec<ComplexEigenvalue> = values
        .into_iter()
        .map(|z| ComplexEigenvalue { re: z.re, im: z.im })
        .collect();
    values.sort_by(|x, y| {
        x.modulus()
            .total_cmp(&y.modulus())
            .then(x.im.total_cmp(&y.im))
    });
    Ok(values)
}

/// The law a controller runs, with its numbers ready for the loop.
#[derive(Clone, Debug, PartialEq)]
pub enum Law {
    /// PD gains per joint.
    Pd {
        /// N m/rad.
        kp: [f64; 2],
        /// N m s/rad.
        kd: [f64; 2],
    },
    /// `τ = −K (x − x_ref)`, `K` row-major, 2 × `2 DOF`.
    Lqr {
        /// The gain, row-major.
        gain: Vec<f64>,
    },
}

/// A joint controller ready to run: its law, its reference and its period in steps.
#[derive(Clone, Debug, PartialEq)]
pub struct JointController {
    /// The law.
    pub law: Law,
    /// What it tracks.
    pub reference: Reference,
    /// The control period in steps of the run (≥ 1).
    pub steps_per_period: usize,
    /// The LQR design, if the law is an LQR.
    pub lqr: Option<LqrDesign>,
}

impl JointController {
    /// The control period `period` (s, `None`: every step) as a whole number of steps `step`.
    ///
    /// # Errors
    /// [`ControlError::Period`] unless it is a whole number (to 1e-9) of at least one step.
    pub fn steps_per_period(period: Option<f64>, step: f64) -> Result<usize, ControlError> {
        let Some(period) = period else {
            return Ok(1);
        };
        let ratio = period / step;
        let whole = ratio.round();
        if whole >= 1.0 && (ratio - whole).abs() <= 1e-9 * whole {
            Ok(whole as usize)
        } else {
            Err(ControlError::Period { period, step })
        }
    }

    /// A PD controller (no design needed).
    pub fn pd(law: &ControlLaw, reference: &Reference, steps_per_period: usize) -> Self {
        let (kp, kd) = match law {
            ControlLaw::Pd { kp, kd } => (*kp, *kd),
            ControlLaw::Lqr { .. } => unreachable!("pd() is called for a PD law"),
        };
        JointController {
            law: Law::Pd { kp, kd },
            reference: reference.clone(),
            steps_per_period,
            lqr: None,
        }
    }

    /// An LQR controller from its design, tracking `reference`.
    pub fn lqr(design: LqrDesign, reference: &Reference, steps_per_period: usize) -> Self {
        JointController {
            law: Law::Lqr {
                gain: design.gain.iter().flatten().copied().collect(),
            },
            reference: reference.clone(),
            steps_per_period,
            lqr: Some(design),
        }
    }

    /// The torques of the law at `t` for the sampled state `(q, qd)`; allocates nothing.
    pub fn torque(&self, t: f64, q: &[f64], qd: &[f64]) -> [f64; 2] {
        let (theta_ref, rate_ref) = self.reference.at(t);
        match &self.law {
            Law::Pd { kp, kd } => {
                [0, 1].map(|j| kp[j] * (theta_ref[j] - q[j]) + kd[j] * (rate_ref[j] - qd[j]))
            }
            Law::Lqr { gain } => {
                let dof = q.len();
                let state = |i: usize| -> f64 {
                    if i < 2 {
                        q[i] - theta_ref[i]
                    } else if i < dof {
                        q[i]
                    } else if i < dof + 2 {
                        qd[i - dof] - rate_ref[i - dof]
                    } else {
                        qd[i - dof]
                    }
                };
                [0, 1].map(|row| {
                    -(0..2 * dof)
                        .map(|i| gain[row * 2 * dof + i] * state(i))
                        .sum::<f64>()
                })
            }
        }
    }
}
