//! Runs integrated to a tolerance: the adaptive methods of [`Integrator`] on the state
//! `x = (Q, Q̇)`, `x' = (Q̇, Q̈(Q, Q̇, B τ))`.
//!
//! The torque is the record's: sampled at `t_k = k h` and held over `[t_k, t_{k+1})`, as RK4
//! holds it, so the input is the same whichever method integrates it. The held torque is
//! piecewise constant, and each of its switches is a step boundary, never integrated across:
//! a run is a list of **segments** `[t_a, t_b]` of constant torque, `t_b` the next sample at
//! which the held torque changes (an open-loop torque is looked ahead: a bang-bang edge, a
//! sample of a record that differs from the one before), or the next sample for a state
//! feedback (a controller's sample times). In a segment the right-hand side is smooth and the
//! method steps freely; its last step is cut to end at `t_b`. The record's samples inside a
//! step come from the method's dense output, not from shortened steps.
//!
//! Step control is the standard one (Hairer, Nørsett & Wanner, Solving ODEs I, II.4): the
//! error `err = ‖e / (atol + rtol · max(|x|, |x_new|))‖_RMS` of the embedded estimate `e`,
//! a step kept when `err ≤ 1`, the next step `h · min(10, max(0.2, 0.9 err^(−1/(p̂+1))))`
//! (`p̂` the order of the estimate), not grown after a rejection. The first step is Hairer's
//! estimate from `f(x₀)` and one Euler step; later segments continue with the step proposed
//! at the end of the one before.
//!
//! Nothing here allocates: stages, the Jacobian and its LU factor are fixed-size arrays.

use super::integrator::{Integrator, IntegratorStats, Tolerances};
use super::tableaux::{
    RosenbrockTableau, DOP853_A, DOP853_BHH, DOP853_D, DOP853_E5, DOPRI5_A, DOPRI5_E, DOPRI5_P,
    RODAS4, RODAS5P, SDIRK4_A, SDIRK4_E, SDIRK4_GAMMA,
};
use super::{
    check_state, dynamics_failure, transverse_components, Outputs, SimulationError,
    SimulationOptions, Trajectory,
};
use crate::dynamics::{forward_dynamics_into, DynamicsError, LdlFactor};
use crate::model::{Arm, Dynamics};

/// `(Q, Q̇)`, or its rate `(Q̇, Q̈)`.
pub(crate) type Phase<const DOF: usize> = [[f64; DOF]; 2];

/// Safety factor of the step proposal.
const SAFETY: f64 = 0.9;
/// Smallest and largest ratio of one step to the one before.
const MIN_FACTOR: f64 = 0.2;
const MAX_FACTOR: f64 = 10.0;
/// Ratio applied when a stage cannot be evaluated (the trial state left the model's range).
const FAILED_STAGE_FACTOR: f64 = 0.25;
/// Most steps (accepted and rejected) a run may take.
const MAX_STEPS: usize = 100_000_000;
/// A last step of a segment up to this fraction longer than the proposed step is taken in
/// one, rather than leaving a sliver of a step.
const STRETCH: f64 = 0.01;

/// `Q̈` with the segment's generalised force held, counting its evaluations.
struct Rhs<'a, const DOF: usize, const LINKS: usize, B: Dynamics<DOF, LINKS>> {
    arm: &'a Arm<B, DOF, LINKS>,
    force: [f64; DOF],
    evaluations: u64,
    mass: [[f64; DOF]; DOF],
}

impl<const DOF: usize, const LINKS: usize, B: Dynamics<DOF, LINKS>> Rhs<'_, DOF, LINKS, B> {
    /// `x' = (Q̇, Q̈)` at `x`; `t` only labels an error. Leaves `M(Q)` in `self.mass`.
    fn rate(&mut self, x: &Phase<DOF>, t: f64) -> Result<Phase<DOF>, DynamicsError> {
        self.evaluations += 1;
        let qdd = forward_dynamics_into(self.arm, (&x[0], &x[1]), &self.force, t, &mut self.mass)?;
        Ok([x[1], qdd])
    }
}

/// `x + h Σ_j w_j k_j` over the stages with a nonzero weight.
#[inline]
fn combine<const DOF: usize>(
    x: &Phase<DOF>,
    h: f64,
    stages: &[Phase<DOF>],
    weights: &[f64],
) -> Phase<DOF> {
    let mut out = *x;
    for (stage, &weight) in stages.iter().zip(weights) {
        if weight != 0.0 {
            let hw = h * weight;
            for (part, rate) in out.iter_mut().zip(stage) {
                for (value, r) in part.iter_mut().zip(rate) {
                    *value += hw * r;
                }
            }
        }
    }
    out
}

/// `h Σ_j w_j k_j`.
#[inline]
fn weighted_sum<const DOF: usize>(h: f64, stages: &[Phase<DOF>], weights: &[f64]) -> Phase<DOF> {
    combine(&[[0.0; DOF]; 2], h, stages, weights)
}

/// The error tolerance of each component, `atol + rtol · max(|x|, |x_new|)`.
#[inline]
fn scale<const DOF: usize>(x: &Phase<DOF>, x_new: &Phase<DOF>, tol: &Tolerances) -> Phase<DOF> {
    std::array::from_fn(|p| {
        std::array::from_fn(|i| tol.atol + tol.rtol * x[p][i].abs().max(x_new[p][i].abs()))
    })
}

/// `Σ (e_i / s_i)²` over the `2 DOF` components.
#[inline]
fn scaled_square_sum<const DOF: usize>(e: &Phase<DOF>, s: &Phase<DOF>) -> f64 {
    let mut sum = 0.0;
    for p in 0..2 {
        for i in 0..DOF {
            let r = e[p][i] / s[p][i];
            sum += r * r;
        }
    }
    sum
}

/// `‖e / s‖_RMS`.
#[inline]
fn rms<const DOF: usize>(e: &Phase<DOF>, s: &Phase<DOF>) -> f64 {
    (scaled_square_sum(e, s) / (2 * DOF) as f64).sqrt()
}

/// What one attempted step found.
enum Attempt {
    /// The step was computed; its error norm (`≤ 1`: keep it).
    Error(f64),
    /// A stage could not be evaluated or the Newton iteration did not converge: shrink by
    /// the factor and retry.
    Failed(f64, Option<DynamicsError>),
}

/// One adaptive method: a step from `(x, f(x))`, then, if kept, the rate at the new state and
/// the dense output over the step.
trait Stepper<const DOF: usize> {
    /// The order `p̂` of the error estimate (the initial step's too).
    fn estimate_order(&self) -> i32;
    /// The exponent of the step ratio `err^(−1/(p̂+1))`.
    fn exponent(&self) -> f64 {
        1.0 / f64::from(self.estimate_order() + 1)
    }
    /// Try a step of `h` from `x` at `t` with `f0 = f(x)`.
    fn attempt<const LINKS: usize, B: Dynamics<DOF, LINKS>>(
        &mut self,
        rhs: &mut Rhs<'_, DOF, LINKS, B>,
        t: f64,
        x: &Phase<DOF>,
        f0: &Phase<DOF>,
        h: f64,
        tol: &Tolerances,
    ) -> Attempt;
    /// The new state of the last attempt.
    fn new_state(&self) -> &Phase<DOF>;
    /// Keep the last attempt: returns `f(x_new)`.
    fn accept<const LINKS: usize, B: Dynamics<DOF, LINKS>>(
        &mut self,
        rhs: &mut Rhs<'_, DOF, LINKS, B>,
        t_new: f64,
    ) -> Result<Phase<DOF>, DynamicsError>;
    /// The state at `t + θ h` within the kept step, `0 ≤ θ ≤ 1`.
    fn interpolate<const LINKS: usize, B: Dynamics<DOF, LINKS>>(
        &mut self,
        rhs: &mut Rhs<'_, DOF, LINKS, B>,
        theta: f64,
    ) -> Result<Phase<DOF>, DynamicsError>;
    /// The segment's force changed: forget what depended on it.
    fn new_segment(&mut self) {}
    /// Jacobians evaluated so far.
    fn jacobian_evaluations(&self) -> u64 {
        0
    }
}

/// Dormand–Prince 5(4).
struct Dopri5<const DOF: usize> {
    stages: [Phase<DOF>; 7],
    x: Phase<DOF>,
    x_new: Phase<DOF>,
    h: f64,
}

impl<const DOF: usize> Stepper<DOF> for Dopri5<DOF> {
    fn estimate_order(&self) -> i32 {
        4
    }

    fn attempt<const LINKS: usize, B: Dynamics<DOF, LINKS>>(
        &mut self,
        rhs: &mut Rhs<'_, DOF, LINKS, B>,
        t: f64,
        x: &Phase<DOF>,
        f0: &Phase<DOF>,
        h: f64,
        tol: &Tolerances,
    ) -> Attempt {
        self.stages[0] = *f0;
        for i in 1..7 {
            let stage = combine(x, h, &self.stages[..i], &DOPRI5_A[i][..i]);
            match rhs.rate(&stage, t + h) {
                Ok(rate) => self.stages[i] = rate,
                Err(error) => return Attempt::Failed(FAILED_STAGE_FACTOR, Some(error)),
            }
        }
        // Stage 7 is the rate at the new state (FSAL), part of the error estimate.
        self.x_new = combine(x, h, &self.stages[..6], &DOPRI5_A[6][..6]);
        (self.x, self.h) = (*x, h);
        let error = weighted_sum(h, &self.stages, &DOPRI5_E);
        Attempt::Error(rms(&error, &scale(x, &self.x_new, tol)))
    }

    fn new_state(&self) -> &Phase<DOF> {
        &self.x_new
    }

    fn accept<const LINKS: usize, B: Dynamics<DOF, LINKS>>(
        &mut self,
        _: &mut Rhs<'_, DOF, LINKS, B>,
        _: f64,
    ) -> Result<Phase<DOF>, DynamicsError> {
        Ok(self.stages[6])
    }

    fn interpolate<const LINKS: usize, B: Dynamics<DOF, LINKS>>(
        &mut self,
        _: &mut Rhs<'_, DOF, LINKS, B>,
        theta: f64,
    ) -> Result<Phase<DOF>, DynamicsError> {
        let powers = [theta, theta * theta, theta.powi(3), theta.powi(4)];
        let weights: [f64; 7] =
            std::array::from_fn(|i| (0..4).map(|m| DOPRI5_P[i][m] * powers[m]).sum());
        Ok(combine(&self.x, self.h, &self.stages, &weights))
    }
}

impl<const DOF: usize> Dopri5<DOF> {
    fn new() -> Self {
        Dopri5 {
            stages: [[[0.0; DOF]; 2]; 7],
            x: [[0.0; DOF]; 2],
            x_new: [[0.0; DOF]; 2],
            h: 0.0,
        }
    }
}

/// DOP853: 12 stages, FSAL stage 13, dense-output stages 14 to 16 evaluated only for a step
/// that holds a sample.
struct Dop853<const DOF: usize> {
    stages: [Phase<DOF>; 16],
    x: Phase<DOF>,
    x_new: Phase<DOF>,
    h: f64,
    t: f64,
    /// The dense output's coefficients `F_0 … F_6` of the kept step, once evaluated.
    dense: Option<[Phase<DOF>; 7]>,
}

impl<const DOF: usize> Dop853<DOF> {
    fn new() -> Self {
        Dop853 {
            stages: [[[0.0; DOF]; 2]; 16],
            x: [[0.0; DOF]; 2],
            x_new: [[0.0; DOF]; 2],
            h: 0.0,
            t: 0.0,
            dense: None,
        }
    }

    /// The dense output's `F_0 … F_6` (Hairer's `dop853.f`, `CONT`): three more stages.
    fn dense_coefficients<const LINKS: usize, B: Dynamics<DOF, LINKS>>(
        &mut self,
        rhs: &mut Rhs<'_, DOF, LINKS, B>,
    ) -> Result<[Phase<DOF>; 7], DynamicsError> {
        for s in 13..16 {
            let stage = combine(&self.x, self.h, &self.stages[..s], &DOP853_A[s][..s]);
            self.stages[s] = rhs.rate(&stage, self.t + self.h)?;
        }
        let (x, x_new, h) = (&self.x, &self.x_new, self.h);
        let (f_old, f_new) = (&self.stages[0], &self.stages[12]);
        let mut dense = [[[0.0; DOF]; 2]; 7];
        for p in 0..2 {
            for i in 0..DOF {
                let delta = x_new[p][i] - x[p][i];
                dense[0][p][i] = delta;
                dense[1][p][i] = h * f_old[p][i] - delta;
                dense[2][p][i] = 2.0 * delta - h * (f_new[p][i] + f_old[p][i]);
            }
        }
        for (m, row) in DOP853_D.iter().enumerate() {
            dense[3 + m] = weighted_sum(h, &self.stages, row);
        }
        Ok(dense)
    }
}

impl<const DOF: usize> Stepper<DOF> for Dop853<DOF> {
    fn estimate_order(&self) -> i32 {
        7
    }

    fn attempt<const LINKS: usize, B: Dynamics<DOF, LINKS>>(
        &mut self,
        rhs: &mut Rhs<'_, DOF, LINKS, B>,
        t: f64,
        x: &Phase<DOF>,
        f0: &Phase<DOF>,
        h: f64,
        tol: &Tolerances,
    ) -> Attempt {
        self.stages[0] = *f0;
        for i in 1..12 {
            let stage = combine(x, h, &self.stages[..i], &DOP853_A[i][..i]);
            match rhs.rate(&stage, t + h) {
                Ok(rate) => self.stages[i] = rate,
                Err(error) => return Attempt::Failed(FAILED_STAGE_FACTOR, Some(error)),
            }
        }
        let b = &DOP853_A[12][..12];
        self.x_new = combine(x, h, &self.stages[..12], b);
        (self.x, self.h, self.t, self.dense) = (*x, h, t, None);
        // Hairer's combined estimate: the fifth-order error, damped where the third-order
        // one is larger (`dop853.f`, ERR and ERR2).
        let e5 = weighted_sum(h, &self.stages[..12], &DOP853_E5);
        let e3_weights: [f64; 12] = std::array::from_fn(|i| b[i] - DOP853_BHH[i]);
        let e3 = weighted_sum(h, &self.stages[..12], &e3_weights);
        let s = scale(x, &self.x_new, tol);
        let (n5, n3) = (scaled_square_sum(&e5, &s), scaled_square_sum(&e3, &s));
        let error = if n5 == 0.0 && n3 == 0.0 {
            0.0
        } else {
            n5 / ((n5 + 0.01 * n3) * (2 * DOF) as f64).sqrt()
        };
        Attempt::Error(error)
    }

    fn new_state(&self) -> &Phase<DOF> {
        &self.x_new
    }

    fn accept<const LINKS: usize, B: Dynamics<DOF, LINKS>>(
        &mut self,
        rhs: &mut Rhs<'_, DOF, LINKS, B>,
        t_new: f64,
    ) -> Result<Phase<DOF>, DynamicsError> {
        self.stages[12] = rhs.rate(&self.x_new, t_new)?;
        Ok(self.stages[12])
    }

    fn interpolate<const LINKS: usize, B: Dynamics<DOF, LINKS>>(
        &mut self,
        rhs: &mut Rhs<'_, DOF, LINKS, B>,
        theta: f64,
    ) -> Result<Phase<DOF>, DynamicsError> {
        let dense = match self.dense {
            Some(dense) => dense,
            None => {
                let dense = self.dense_coefficients(rhs)?;
                self.dense = Some(dense);
                dense
            }
        };
        // x + θ(F0 + (1−θ)(F1 + θ(F2 + (1−θ)(F3 + θ(F4 + (1−θ)(F5 + θ F6)))))).
        let mut out = [[0.0; DOF]; 2];
        for (m, coefficient) in dense.iter().enumerate().rev() {
            let factor = if m % 2 == 0 { theta } else { 1.0 - theta };
            for p in 0..2 {
                for i in 0..DOF {
                    out[p][i] = (out[p][i] + coefficient[p][i]) * factor;
                }
            }
        }
        for (out_half, x_half) in out.iter_mut().zip(&self.x) {
            for (value, x) in out_half.iter_mut().zip(x_half) {
                *value += x;
            }
        }
        Ok(out)
    }
}

/// Newton's iteration stops when the estimated distance to the solution, in units of the
/// tolerance, is below `κ = max(10 ε / rtol, min(0.03, √rtol))` (Hairer & Wanner II, IV.8,
/// their codes' `FNEWT`): a fixed `κ` leaves an iteration error that does not shrink with
/// the tolerance and, summed over the steps, dominates the global error (with `κ = 0.05`,
/// θ(5 s) erred by 40× `rtol = 1e-6`, `physical`, 3 modes; with this `κ`, by 0.8×).
fn newton_kappa(tol: &Tolerances) -> f64 {
    (10.0 * f64::EPSILON / tol.rtol).max(0.03f64.min(tol.rtol.sqrt()))
}
/// Most Newton iterations for one stage.
const NEWTON_MAX_ITERATIONS: usize = 7;

/// `W = I − hγ J` of the implicit methods, `J = [[0, I], [∂Q̈/∂Q, ∂Q̈/∂Q̇]]` at a step's
/// start, solved by its Schur complement `I − hγ ∂Q̈/∂Q̇ − (hγ)² ∂Q̈/∂Q` (size `DOF`).
struct StepMatrix<const DOF: usize> {
    /// `(∂Q̈/∂Q, ∂Q̈/∂Q̇)` at the step start, while valid.
    jacobian: Option<Jacobian<DOF>>,
    jacobian_evaluations: u64,
    /// The LU factor of the Schur complement, and the `hγ` it was formed with.
    factor: Option<(f64, Lu<DOF>)>,
}

impl<const DOF: usize> StepMatrix<DOF> {
    fn new() -> Self {
        StepMatrix {
            jacobian: None,
            jacobian_evaluations: 0,
            factor: None,
        }
    }

    /// The Jacobian at `x` if there is none, and the factor for `hγ` if it was formed for
    /// another; `Err` with the retry of the step when either cannot be formed.
    fn prepare<const LINKS: usize, B: Dynamics<DOF, LINKS>>(
        &mut self,
        rhs: &mut Rhs<'_, DOF, LINKS, B>,
        (x, f0): (&Phase<DOF>, &Phase<DOF>),
        t: f64,
        hg: f64,
    ) -> Result<(), Attempt> {
        if self.jacobian.is_none() {
            if let Err(error) = self.evaluate_jacobian(rhs, (x, &f0[1]), t) {
                return Err(Attempt::Failed(FAILED_STAGE_FACTOR, Some(error)));
            }
        }
        if self.factor.as_ref().map(|(factor_hg, _)| *factor_hg) != Some(hg) {
            let (by_q, by_qd) = self.jacobian.as_ref().expect("evaluated above");
            let schur: [[f64; DOF]; DOF] = std::array::from_fn(|i| {
                std::array::from_fn(|j| {
                    f64::from(u8::from(i == j)) - hg * by_qd[i][j] - hg * hg * by_q[i][j]
                })
            });
            match Lu::new(schur) {
                Some(lu) => self.factor = Some((hg, lu)),
                None => return Err(Attempt::Failed(0.5, None)),
            }
        }
        Ok(())
    }

    /// `(∂Q̈/∂Q, ∂Q̈/∂Q̇)` at `x`, where `Q̈(x) = qdd` is the step's first rate: the
    /// backend's closed form (`−M⁻¹(∂(M w + h + G)/∂Q + K)`, `−M⁻¹(∂h/∂Q̇ + D)` at `w = Q̈`, as
    /// `linear::state_space` forms them, with `M(Q)` factored again but no new `Q̈`), or
    /// forward differences of `Q̈` for a backend without one.
    fn evaluate_jacobian<const LINKS: usize, B: Dynamics<DOF, LINKS>>(
        &mut self,
        rhs: &mut Rhs<'_, DOF, LINKS, B>,
        (x, qdd): (&Phase<DOF>, &[f64; DOF]),
        t: f64,
    ) -> Result<(), DynamicsError> {
        self.jacobian_evaluations += 1;
        let matrices = &rhs.arm.matrices;
        let (by_q, by_qd) = match rhs
            .arm
            .dynamics
            .closed_form_jacobian_terms(&x[0], &x[1], qdd)
        {
            Some((mut by_q, mut by_qd)) => {
                let mass_factor = LdlFactor::new(&rhs.arm.dynamics.mass_matrix(&x[0]))
                    .map_err(|_| DynamicsError::MassNotPositiveDefinite { time: t })?;
                for i in 0..DOF {
                    for j in 0..DOF {
                        by_q[i][j] = -(by_q[i][j] + matrices.stiffness()[i][j]);
                        by_qd[i][j] = -(by_qd[i][j] + matrices.damping()[i][j]);
                    }
                }
                mass_factor.solve_columns_in_place(&mut by_q);
                mass_factor.solve_columns_in_place(&mut by_qd);
                (by_q, by_qd)
            }
            None => {
                // Differences need `Q̈(x)` to round-off: SDIRK4's first rate is its last
                // stage's, exact only to the Newton tolerance.
                let qdd = rhs.rate(x, t)?[1];
                let mut by_q = [[0.0; DOF]; DOF];
                let mut by_qd = [[0.0; DOF]; DOF];
                for part in 0..2 {
                    for j in 0..DOF {
                        let mut shifted = *x;
                        let delta = f64::EPSILON.sqrt() * x[part][j].abs().max(1.0);
                        shifted[part][j] += delta;
                        let rate = rhs.rate(&shifted, t)?;
                        let target = if part == 0 { &mut by_q } else { &mut by_qd };
                        for i in 0..DOF {
                            target[i][j] = (rate[1][i] - qdd[i]) / delta;
                        }
                    }
                }
                (by_q, by_qd)
            }
        };
        self.jacobian = Some((by_q, by_qd));
        self.factor = None;
        Ok(())
    }

    /// `Δ = −W⁻¹ r` by the Schur complement: `Δv = S⁻¹(−r_v − hγ J_q r_q)`, `Δq = −r_q + hγ Δv`.
    fn solve(&self, residual: &Phase<DOF>, hg: f64) -> Phase<DOF> {
        let (by_q, _) = self.jacobian.as_ref().expect("the Jacobian of the step");
        let (_, lu) = self.factor.as_ref().expect("the factor of the step");
        let mut dv: [f64; DOF] = std::array::from_fn(|i| {
            let coupling: f64 = (0..DOF).map(|j| by_q[i][j] * residual[0][j]).sum();
            -residual[1][i] - hg * coupling
        });
        lu.solve(&mut dv);
        let mut out = [[0.0; DOF]; 2];
        for i in 0..DOF {
            out[1][i] = dv[i];
            out[0][i] = -residual[0][i] + hg * dv[i];
        }
        out
    }
}

/// SDIRK4 with simplified Newton on [`StepMatrix`]; the estimate is filtered by `W⁻¹`
/// (Hairer & Wanner II, IV.8), so that stiff components do not inflate it.
struct Sdirk4<const DOF: usize> {
    matrix: StepMatrix<DOF>,
    rates: [Phase<DOF>; 5],
    x: Phase<DOF>,
    /// `Q̈` at the step start.
    qdd: [f64; DOF],
    x_new: Phase<DOF>,
    h: f64,
    /// The Newton contraction estimate `θ / (1 − θ)` carried between stages.
    eta: f64,
}

impl<const DOF: usize> Sdirk4<DOF> {
    fn new() -> Self {
        Sdirk4 {
            matrix: StepMatrix::new(),
            rates: [[[0.0; DOF]; 2]; 5],
            x: [[0.0; DOF]; 2],
            qdd: [0.0; DOF],
            x_new: [[0.0; DOF]; 2],
            h: 0.0,
            eta: 1.0,
        }
    }
}

impl<const DOF: usize> Stepper<DOF> for Sdirk4<DOF> {
    fn estimate_order(&self) -> i32 {
        3
    }

    fn attempt<const LINKS: usize, B: Dynamics<DOF, LINKS>>(
        &mut self,
        rhs: &mut Rhs<'_, DOF, LINKS, B>,
        t: f64,
        x: &Phase<DOF>,
        f0: &Phase<DOF>,
        h: f64,
        tol: &Tolerances,
    ) -> Attempt {
        let hg = h * SDIRK4_GAMMA;
        if let Err(retry) = self.matrix.prepare(rhs, (x, f0), t, hg) {
            return retry;
        }
        let newton_scale = scale(x, x, tol);
        let kappa = newton_kappa(tol);
        for i in 0..5 {
            // Y_i = r_i + hγ f(Y_i), r_i = x + h Σ_{j<i} a_ij f(Y_j).
            let known = combine(x, h, &self.rates[..i], &SDIRK4_A[i][..i]);
            let previous = if i == 0 { f0 } else { &self.rates[i - 1] };
            let mut stage = combine(&known, hg, std::slice::from_ref(previous), &[1.0]);
            let mut last_norm = f64::INFINITY;
            let mut converged = false;
            for iteration in 0..NEWTON_MAX_ITERATIONS {
                let rate = match rhs.rate(&stage, t + h) {
                    Ok(rate) => rate,
                    Err(error) => return Attempt::Failed(FAILED_STAGE_FACTOR, Some(error)),
                };
                let residual: Phase<DOF> = std::array::from_fn(|p| {
                    std::array::from_fn(|k| stage[p][k] - known[p][k] - hg * rate[p][k])
                });
                let delta = self.matrix.solve(&residual, hg);
                for p in 0..2 {
                    for k in 0..DOF {
                        stage[p][k] += delta[p][k];
                    }
                }
                let norm = rms(&delta, &newton_scale);
                if iteration > 0 {
                    let rate_of_contraction = norm / last_norm;
                    if rate_of_contraction >= 1.0 {
                        return Attempt::Failed(0.5, None);
                    }
                    self.eta = rate_of_contraction / (1.0 - rate_of_contraction);
                } else {
                    self.eta = self.eta.max(f64::EPSILON).powf(0.8);
                }
                if self.eta * norm <= kappa || norm == 0.0 {
                    converged = true;
                    break;
                }
                last_norm = norm;
            }
            if !converged {
                return Attempt::Failed(0.5, None);
            }
            // The stage's rate from its equation, exact for the converged stage.
            self.rates[i] =
                std::array::from_fn(|p| std::array::from_fn(|k| (stage[p][k] - known[p][k]) / hg));
            if i == 4 {
                self.x_new = stage;
            }
        }
        (self.x, self.h, self.qdd) = (*x, h, f0[1]);
        let error = weighted_sum(h, &self.rates, &SDIRK4_E);
        let filtered = self.matrix.solve(&error.map(|part| part.map(|e| -e)), hg);
        Attempt::Error(rms(&filtered, &scale(x, &self.x_new, tol)))
    }

    fn new_state(&self) -> &Phase<DOF> {
        &self.x_new
    }

    fn accept<const LINKS: usize, B: Dynamics<DOF, LINKS>>(
        &mut self,
        _: &mut Rhs<'_, DOF, LINKS, B>,
        _: f64,
    ) -> Result<Phase<DOF>, DynamicsError> {
        self.matrix.jacobian = None;
        Ok(self.rates[4])
    }

    fn interpolate<const LINKS: usize, B: Dynamics<DOF, LINKS>>(
        &mut self,
        _: &mut Rhs<'_, DOF, LINKS, B>,
        theta: f64,
    ) -> Result<Phase<DOF>, DynamicsError> {
        Ok(quintic_hermite(
            (&self.x, &self.qdd),
            (&self.x_new, &self.rates[4][1]),
            self.h,
            theta,
        ))
    }

    fn new_segment(&mut self) {
        self.matrix.jacobian = None;
    }

    fn jacobian_evaluations(&self) -> u64 {
        self.matrix.jacobian_evaluations
    }
}

/// A Rosenbrock method in Hairer's transformed form on [`StepMatrix`]: each stage one solve
/// with `W`, no iteration. The tableaux ([`RODAS4`], [`RODAS5P`]) are stiffly accurate in the
/// same way: the last two stage arguments are the embedded solution and the one before it,
/// the solution is the last argument plus the last stage, so the error estimate, the last
/// stage `k_s`, is already filtered by `W⁻¹`. The Jacobian must be the exact one for the
/// order (a Rosenbrock method, not a W-method): the closed form, or differences for a backend
/// without one. Dense output: the quintic Hermite interpolant, as SDIRK4's.
struct Rosenbrock<const DOF: usize, const S: usize> {
    tableau: &'static RosenbrockTableau<S>,
    matrix: StepMatrix<DOF>,
    /// The stages `k_i`, each the solution of `(I/(hγ) − J) k_i = f(…) + Σ (c_ij/h) k_j`.
    stages: [Phase<DOF>; S],
    x: Phase<DOF>,
    /// `Q̈` at the step start.
    qdd: [f64; DOF],
    x_new: Phase<DOF>,
    /// `f(x_new)`, once the step is kept.
    rate_new: Phase<DOF>,
    h: f64,
}

impl<const DOF: usize, const S: usize> Rosenbrock<DOF, S> {
    fn new(tableau: &'static RosenbrockTableau<S>) -> Self {
        Rosenbrock {
            tableau,
            matrix: StepMatrix::new(),
            stages: [[[0.0; DOF]; 2]; S],
            x: [[0.0; DOF]; 2],
            qdd: [0.0; DOF],
            x_new: [[0.0; DOF]; 2],
            rate_new: [[0.0; DOF]; 2],
            h: 0.0,
        }
    }
}

/// RODAS4, Hairer's Rosenbrock method of order 4(3).
fn rodas4<const DOF: usize>() -> Rosenbrock<DOF, 6> {
    Rosenbrock::new(&RODAS4)
}

/// Rodas5P, Steinebach's Rosenbrock method of order 5(4).
fn rodas5p<const DOF: usize>() -> Rosenbrock<DOF, 8> {
    Rosenbrock::new(&RODAS5P)
}

impl<const DOF: usize, const S: usize> Stepper<DOF> for Rosenbrock<DOF, S> {
    fn estimate_order(&self) -> i32 {
        self.tableau.estimate_order
    }

    fn attempt<const LINKS: usize, B: Dynamics<DOF, LINKS>>(
        &mut self,
        rhs: &mut Rhs<'_, DOF, LINKS, B>,
        t: f64,
        x: &Phase<DOF>,
        f0: &Phase<DOF>,
        h: f64,
        tol: &Tolerances,
    ) -> Attempt {
        let tableau = self.tableau;
        let hg = h * tableau.gamma;
        if let Err(retry) = self.matrix.prepare(rhs, (x, f0), t, hg) {
            return retry;
        }
        for i in 0..S {
            // W k_i = hγ (f(x + Σ_{j<i} a_ij k_j) + Σ_{j<i} (c_ij/h) k_j), W = I − hγ J.
            let rate = if i == 0 {
                *f0
            } else {
                let stage = combine(x, 1.0, &self.stages[..i], &tableau.a[i][..i]);
                match rhs.rate(&stage, t + h) {
                    Ok(rate) => rate,
                    Err(error) => return Attempt::Failed(FAILED_STAGE_FACTOR, Some(error)),
                }
            };
            let right = combine(&rate, 1.0 / h, &self.stages[..i], &tableau.c[i][..i]);
            // `solve` gives `−W⁻¹ r`: with `r = −hγ · right`, `W⁻¹ (hγ · right)`.
            self.stages[i] = self
                .matrix
                .solve(&right.map(|part| part.map(|v| -hg * v)), hg);
        }
        // Stiffly accurate: `x_new = x + Σ_{j<s} a_sj k_j + k_s`, the embedded one without `k_s`.
        let mut weights = tableau.a[S - 1];
        weights[S - 1] = 1.0;
        self.x_new = combine(x, 1.0, &self.stages, &weights);
        (self.x, self.h, self.qdd) = (*x, h, f0[1]);
        Attempt::Error(rms(&self.stages[S - 1], &scale(x, &self.x_new, tol)))
    }

    fn new_state(&self) -> &Phase<DOF> {
        &self.x_new
    }

    fn accept<const LINKS: usize, B: Dynamics<DOF, LINKS>>(
        &mut self,
        rhs: &mut Rhs<'_, DOF, LINKS, B>,
        t_new: f64,
    ) -> Result<Phase<DOF>, DynamicsError> {
        self.matrix.jacobian = None;
        self.rate_new = rhs.rate(&self.x_new, t_new)?;
        Ok(self.rate_new)
    }

    fn interpolate<const LINKS: usize, B: Dynamics<DOF, LINKS>>(
        &mut self,
        _: &mut Rhs<'_, DOF, LINKS, B>,
        theta: f64,
    ) -> Result<Phase<DOF>, DynamicsError> {
        Ok(quintic_hermite(
            (&self.x, &self.qdd),
            (&self.x_new, &self.rate_new[1]),
            self.h,
            theta,
        ))
    }

    fn new_segment(&mut self) {
        self.matrix.jacobian = None;
    }

    fn jacobian_evaluations(&self) -> u64 {
        self.matrix.jacobian_evaluations
    }
}

/// `(∂Q̈/∂Q, ∂Q̈/∂Q̇)`, rows first.
type Jacobian<const DOF: usize> = ([[f64; DOF]; DOF], [[f64; DOF]; DOF]);

/// The LU factor of a `DOF × DOF` matrix with partial pivoting (`P A = L U`, `L` unit lower
/// triangular, stored with `U` in one array).
#[derive(Clone, Copy, Debug)]
struct Lu<const DOF: usize> {
    factors: [[f64; DOF]; DOF],
    pivots: [usize; DOF],
}

impl<const DOF: usize> Lu<DOF> {
    /// The factor of `a`; `None` if a pivot is zero or not finite.
    fn new(mut a: [[f64; DOF]; DOF]) -> Option<Self> {
        let mut pivots = [0; DOF];
        for k in 0..DOF {
            let pivot = (k..DOF)
                .max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs()))
                .unwrap_or(k);
            if !(a[pivot][k].is_finite() && a[pivot][k] != 0.0) {
                return None;
            }
            a.swap(k, pivot);
            pivots[k] = pivot;
            for i in k + 1..DOF {
                let (upper, lower) = a.split_at_mut(i);
                let (pivot_row, row) = (&upper[k], &mut lower[0]);
                let factor = row[k] / pivot_row[k];
                row[k] = factor;
                for (entry, &above) in row[k + 1..].iter_mut().zip(&pivot_row[k + 1..]) {
                    *entry -= factor * above;
                }
            }
        }
        Some(Lu { factors: a, pivots })
    }

    /// `b ← A⁻¹ b`.
    fn solve(&self, b: &mut [f64; DOF]) {
        for k in 0..DOF {
            b.swap(k, self.pivots[k]);
        }
        for i in 0..DOF {
            for j in 0..i {
                b[i] -= self.factors[i][j] * b[j];
            }
        }
        for i in (0..DOF).rev() {
            for j in i + 1..DOF {
                b[i] -= self.factors[i][j] * b[j];
            }
            b[i] /= self.factors[i][i];
        }
    }
}

/// `(Q, Q̇)` at `t + θh` from the quintic Hermite interpolant of `Q, Q̇, Q̈` at both ends of a
/// step (exact for quintics; `Q̇` is its derivative).
pub(crate) fn quintic_hermite<const DOF: usize>(
    (start, start_qdd): (&Phase<DOF>, &[f64; DOF]),
    (end, end_qdd): (&Phase<DOF>, &[f64; DOF]),
    h: f64,
    theta: f64,
) -> Phase<DOF> {
    let s = theta;
    let (s2, s3, s4, s5) = (s * s, s.powi(3), s.powi(4), s.powi(5));
    let value = [
        1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5,
        s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5,
        0.5 * (s2 - 3.0 * s3 + 3.0 * s4 - s5),
        10.0 * s3 - 15.0 * s4 + 6.0 * s5,
        -4.0 * s3 + 7.0 * s4 - 3.0 * s5,
        0.5 * (s3 - 2.0 * s4 + s5),
    ];
    let slope = [
        -30.0 * s2 + 60.0 * s3 - 30.0 * s4,
        1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4,
        0.5 * (2.0 * s - 9.0 * s2 + 12.0 * s3 - 5.0 * s4),
        30.0 * s2 - 60.0 * s3 + 30.0 * s4,
        -12.0 * s2 + 28.0 * s3 - 15.0 * s4,
        0.5 * (3.0 * s2 - 8.0 * s3 + 5.0 * s4),
    ];
    let mut out = [[0.0; DOF]; 2];
    for i in 0..DOF {
        let data = [
            start[0][i],
            h * start[1][i],
            h * h * start_qdd[i],
            end[0][i],
            h * end[1][i],
            h * h * end_qdd[i],
        ];
        out[0][i] = (0..6).map(|m| value[m] * data[m]).sum();
        out[1][i] = (0..6).map(|m| slope[m] * data[m]).sum::<f64>() / h;
    }
    out
}

/// Hairer's initial step (Solving ODEs I, II.4): from `‖x₀‖`, `‖f(x₀)‖` and the change of
/// `f` over one small Euler step, the step whose leading error term is about `0.01`.
fn initial_step<const DOF: usize, const LINKS: usize, B: Dynamics<DOF, LINKS>>(
    rhs: &mut Rhs<'_, DOF, LINKS, B>,
    (x, f0): (&Phase<DOF>, &Phase<DOF>),
    t: f64,
    order: i32,
    tol: &Tolerances,
) -> f64 {
    let s = scale(x, x, tol);
    let (d0, d1) = (rms(x, &s), rms(f0, &s));
    let h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    let euler = combine(x, h0, std::slice::from_ref(f0), &[1.0]);
    let d2 = match rhs.rate(&euler, t + h0) {
        Ok(f1) => {
            let change: Phase<DOF> =
                std::array::from_fn(|p| std::array::from_fn(|i| f1[p][i] - f0[p][i]));
            rms(&change, &s) / h0
        }
        Err(_) => return h0,
    };
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(1.0 / f64::from(order + 1))
    };
    (100.0 * h0).min(h1)
}

/// An adaptive run (see the module doc): `feedback` gives the held torque at each sample;
/// `open_loop` says that it ignores the state, so that the segments can be looked ahead.
pub(super) fn simulate_adaptive<const DOF: usize, const LINKS: usize, B, F>(
    arm: &Arm<B, DOF, LINKS>,
    feedback: F,
    open_loop: bool,
    (q0, qd0): ([f64; DOF], [f64; DOF]),
    options: &SimulationOptions,
    steps: usize,
) -> Result<Trajectory<DOF, LINKS>, SimulationError>
where
    B: Dynamics<DOF, LINKS>,
    F: FnMut(f64, &[f64; DOF], &[f64; DOF]) -> Result<[f64; LINKS], String>,
{
    let run = Run {
        arm,
        options,
        steps,
        open_loop,
    };
    match options.integrator {
        Integrator::Dopri5 => run.integrate(Dopri5::new(), feedback, [q0, qd0]),
        Integrator::Dop853 => run.integrate(Dop853::new(), feedback, [q0, qd0]),
        Integrator::Sdirk4 => run.integrate(Sdirk4::new(), feedback, [q0, qd0]),
        Integrator::Rodas4 => run.integrate(rodas4(), feedback, [q0, qd0]),
        Integrator::Rodas5p => run.integrate(rodas5p(), feedback, [q0, qd0]),
        Integrator::Rk4 => unreachable!("RK4 runs in `simulate_with_feedback`"),
    }
}

/// What a run needs beside its method and its input.
struct Run<'a, const DOF: usize, const LINKS: usize, B: Dynamics<DOF, LINKS>> {
    arm: &'a Arm<B, DOF, LINKS>,
    options: &'a SimulationOptions,
    steps: usize,
    open_loop: bool,
}

impl<const DOF: usize, const LINKS: usize, B: Dynamics<DOF, LINKS>> Run<'_, DOF, LINKS, B> {
    /// The run, segment by segment:
    /// 1. the held torque at the segment's first sample `k_a`, and its end `k_b`;
    /// 2. the sample `k_a` from the state there (the first stage's `Q̈` for its outputs);
    /// 3. steps to `t_b`, each kept step giving the samples inside it by dense output;
    /// 4. the last sample from the final state.
    fn integrate<S: Stepper<DOF>, F>(
        &self,
        mut stepper: S,
        mut feedback: F,
        mut x: Phase<DOF>,
    ) -> Result<Trajectory<DOF, LINKS>, SimulationError>
    where
        F: FnMut(f64, &[f64; DOF], &[f64; DOF]) -> Result<[f64; LINKS], String>,
    {
        let (options, steps) = (self.options, self.steps);
        let hs = options.step;
        let sample_time = |k: usize| k as f64 * hs;
        let full = options.outputs == Outputs::Full;
        let samples = steps + 1;
        let output_samples = if full { samples } else { 0 };
        let mut trajectory = Trajectory {
            step: hs,
            time: Vec::with_capacity(samples),
            q: Vec::with_capacity(samples),
            qd: Vec::with_capacity(samples),
            torque: Vec::with_capacity(samples),
            tip_acceleration: Vec::with_capacity(output_samples),
            energy: Vec::with_capacity(output_samples),
            stats: IntegratorStats::default(),
        };
        let mut torque_at = |t: f64, x: &Phase<DOF>| -> Result<[f64; LINKS], SimulationError> {
            let torque = feedback(t, &x[0], &x[1])
                .map_err(|message| SimulationError::TorqueInput { time: t, message })?;
            if let Some(motor) = torque.iter().position(|v| !v.is_finite()) {
                return Err(SimulationError::TorqueNotFinite {
                    time: t,
                    motor: motor + 1,
                    value: torque[motor],
                });
            }
            Ok(torque)
        };
        let mut rhs = Rhs {
            arm: self.arm,
            force: [0.0; DOF],
            evaluations: 0,
            mass: [[0.0; DOF]; DOF],
        };
        let tol = &options.tolerances;
        let mut stats = IntegratorStats::default();
        let mut h = 0.0;
        let mut pending: Option<[f64; LINKS]> = None;
        let mut ka = 0;
        loop {
            // 1. The held torque and the segment's end.
            let t_a = sample_time(ka);
            let torque = match pending.take() {
                Some(torque) => torque,
                None => torque_at(t_a, &x)?,
            };
            let mut kb = (ka + 1).min(steps);
            if self.open_loop {
                while kb <= steps {
                    let next = torque_at(sample_time(kb), &x)?;
                    if next != torque || kb == steps {
                        pending = Some(next);
                        break;
                    }
                    kb += 1;
                }
            }
            rhs.force = self.arm.matrices.generalised_force(torque);
            stepper.new_segment();

            // 2. The sample at the segment's start.
            let mut f0 = rhs
                .rate(&x, t_a)
                .map_err(|source| dynamics_failure(source, &x[0], ka))?;
            self.record(&mut trajectory, t_a, &x, torque, &f0[1], &rhs.mass);
            if ka == steps {
                break;
            }

            // 3. Steps to the segment's end.
            let t_b = sample_time(kb);
            if h == 0.0 {
                h = initial_step(&mut rhs, (&x, &f0), t_a, stepper.estimate_order(), tol)
                    .min(options.duration);
            }
            let mut t = t_a;
            let mut k = ka + 1;
            let mut rejected_last = false;
            let mut last_failure = None;
            while t < t_b {
                let (step, last) = if t + (1.0 + STRETCH) * h >= t_b {
                    (t_b - t, true)
                } else {
                    (h, false)
                };
                if stats.accepted_steps + stats.rejected_steps >= MAX_STEPS as u64 {
                    return Err(SimulationError::TooManySteps {
                        steps: MAX_STEPS as f64,
                        limit: MAX_STEPS,
                    });
                }
                let error = match stepper.attempt(&mut rhs, t, &x, &f0, step, tol) {
                    Attempt::Error(error) => Ok(error),
                    Attempt::Failed(factor, failure) => {
                        last_failure = failure.or(last_failure);
                        Err(factor)
                    }
                };
                let error = match error {
                    Ok(error) if error <= 1.0 => error,
                    refused => {
                        let factor = match refused {
                            Ok(error) => {
                                (SAFETY * error.powf(-stepper.exponent())).clamp(MIN_FACTOR, 1.0)
                            }
                            Err(factor) => factor,
                        };
                        stats.rejected_steps += 1;
                        rejected_last = true;
                        h = step * factor;
                        if h <= 4.0 * f64::EPSILON * t.abs().max(hs) {
                            return Err(match last_failure {
                                Some(source) => dynamics_failure(source, &x[0], k),
                                None => SimulationError::StepSizeTooSmall { time: t, step: h },
                            });
                        }
                        continue;
                    }
                };
                // The step is kept: the samples inside it, then the new state.
                stats.accepted_steps += 1;
                let t_new = if last { t_b } else { t + step };
                let f_new = stepper
                    .accept(&mut rhs, t_new)
                    .map_err(|source| dynamics_failure(source, &x[0], k))?;
                while k < kb && (last || sample_time(k) < t_new) {
                    let t_k = sample_time(k);
                    let theta = ((t_k - t) / step).clamp(0.0, 1.0);
                    let sample = stepper
                        .interpolate(&mut rhs, theta)
                        .map_err(|source| dynamics_failure(source, &x[0], k))?;
                    if full {
                        let rate = rhs
                            .rate(&sample, t_k)
                            .map_err(|source| dynamics_failure(source, &x[0], k))?;
                        self.record(&mut trajectory, t_k, &sample, torque, &rate[1], &rhs.mass);
                    } else {
                        self.record(
                            &mut trajectory,
                            t_k,
                            &sample,
                            torque,
                            &[0.0; DOF],
                            &rhs.mass,
                        );
                    }
                    k += 1;
                }
                x = *stepper.new_state();
                f0 = f_new;
                check_state(&x[0], &x[1], t_new, options.divergence_bound)?;
                let grow = if error == 0.0 {
                    MAX_FACTOR
                } else {
                    (SAFETY * error.powf(-stepper.exponent())).clamp(MIN_FACTOR, MAX_FACTOR)
                };
                let proposed = step * if rejected_last { grow.min(1.0) } else { grow };
                // A step cut to end at the segment leaves the proposal of the full step.
                h = if last { proposed.max(h) } else { proposed };
                rejected_last = false;
                last_failure = None;
                t = t_new;
            }
            ka = kb;
        }
        stats.acceleration_evaluations = rhs.evaluations;
        stats.jacobian_evaluations = stepper.jacobian_evaluations();
        trajectory.stats = stats;
        Ok(trajectory)
    }

    /// Appends the sample at `t` with the state `x`, the held torque, and its `Q̈`, `M`.
    fn record(
        &self,
        trajectory: &mut Trajectory<DOF, LINKS>,
        t: f64,
        x: &Phase<DOF>,
        torque: [f64; LINKS],
        qdd: &[f64; DOF],
        mass: &[[f64; DOF]; DOF],
    ) {
        trajectory.time.push(t);
        trajectory.q.push(x[0]);
        trajectory.qd.push(x[1]);
        trajectory.torque.push(torque);
        if self.options.outputs == Outputs::Full {
            let outputs = self.arm.dynamics.sample_outputs(&x[0], &x[1], qdd, mass);
            trajectory
                .tip_acceleration
                .push(transverse_components(&outputs));
            trajectory.energy.push(outputs.energy);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::linear_system::LinearSystem;
    use crate::model::ModelMatrices;

    /// A free hub and a damped spring-mass mode, `θ̈ = 0`, `m q̈ + c q̇ + k q = 0`, whose
    /// exact motion from `q = 1` at rest is known.
    fn oscillator() -> (Arm<LinearSystem<2>, 2>, impl Fn(f64) -> Phase<2>) {
        let (m, k, c) = (1.0, 100.0, 2.0);
        let system = LinearSystem::new([[1.0, 0.0], [0.0, m]], [[0.0, 0.0], [0.0, k]]);
        let matrices = ModelMatrices::new(system.stiffness, [[0.0, 0.0], [0.0, c]], [1.0, 1.0]);
        let (omega, zeta) = ((k / m).sqrt(), c / (2.0 * (k * m).sqrt()));
        let omega_d = omega * (1.0 - zeta * zeta).sqrt();
        let exact = move |t: f64| {
            let decay = (-zeta * omega * t).exp();
            let (s, co) = (omega_d * t).sin_cos();
            let q = decay * (co + zeta * omega / omega_d * s);
            let qd = -decay * omega * omega / omega_d * s;
            [[0.1 * t, q], [0.1, qd]]
        };
        (Arm::new(system, matrices), exact)
    }

    /// The error at `t = 1` after `n` fixed steps of `stepper`, with every step kept.
    fn fixed_step_error<S: Stepper<2>>(mut stepper: S, n: usize) -> f64 {
        let (arm, exact) = oscillator();
        let mut rhs = Rhs {
            arm: &arm,
            force: [0.0; 2],
            evaluations: 0,
            mass: [[0.0; 2]; 2],
        };
        let h = 1.0 / n as f64;
        let loose = Tolerances {
            rtol: 0.5,
            atol: 1.0,
        };
        let mut x = exact(0.0);
        let mut f0 = rhs.rate(&x, 0.0).expect("rate");
        for k in 0..n {
            let t = k as f64 * h;
            assert!(matches!(
                stepper.attempt(&mut rhs, t, &x, &f0, h, &loose),
                Attempt::Error(_)
            ));
            f0 = stepper.accept(&mut rhs, t + h).expect("rate");
            x = *stepper.new_state();
        }
        let reference = exact(1.0);
        (0..2)
            .flat_map(|p| (0..2).map(move |i| (p, i)))
            .map(|(p, i)| (x[p][i] - reference[p][i]).abs())
            .fold(0.0, f64::max)
    }

    /// `log2` of the error ratio when the step halves, at `n` and `2 n` steps.
    fn observed_order<S: Stepper<2>>(make: impl Fn() -> S, n: usize) -> f64 {
        (fixed_step_error(make(), n) / fixed_step_error(make(), 2 * n)).log2()
    }

    #[test]
    fn each_method_converges_at_its_order_on_the_damped_oscillator() {
        // ω = 10 rad/s over 1 s; steps from ωh = 0.5 down, before round-off.
        let dopri5 = observed_order(Dopri5::new, 40);
        let dop853 = observed_order(Dop853::new, 20);
        let sdirk4 = observed_order(Sdirk4::new, 40);
        let rodas4 = observed_order(rodas4, 40);
        // Rodas5P's fifth-order term is small: below 40 steps the higher ones dominate.
        let rodas5p = observed_order(rodas5p, 40);
        assert!((dopri5 - 5.0).abs() < 0.3, "Dormand–Prince 5(4): {dopri5}");
        assert!((dop853 - 8.0).abs() < 0.5, "DOP853: {dop853}");
        assert!((sdirk4 - 4.0).abs() < 0.3, "SDIRK4: {sdirk4}");
        assert!((rodas4 - 4.0).abs() < 0.3, "RODAS4: {rodas4}");
        assert!((rodas5p - 5.0).abs() < 0.3, "Rodas5P: {rodas5p}");
    }

    /// The dense output over one step against the exact motion: its error falls with the
    /// step at the interpolant's order plus one (local error).
    #[test]
    fn dense_output_is_accurate_to_its_order_inside_a_step() {
        fn midpoint_error<S: Stepper<2>>(mut stepper: S, h: f64) -> f64 {
            let (arm, exact) = oscillator();
            let mut rhs = Rhs {
                arm: &arm,
                force: [0.0; 2],
                evaluations: 0,
                mass: [[0.0; 2]; 2],
            };
            let tol = Tolerances {
                rtol: 0.5,
                atol: 1.0,
            };
            let x = exact(0.0);
            let f0 = rhs.rate(&x, 0.0).expect("rate");
            let _ = stepper.attempt(&mut rhs, 0.0, &x, &f0, h, &tol);
            stepper.accept(&mut rhs, h).expect("rate");
            let middle = stepper.interpolate(&mut rhs, 0.3).expect("dense output");
            (middle[0][1] - exact(0.3 * h)[0][1]).abs()
        }
        let order =
            |make: &dyn Fn() -> f64, make_half: &dyn Fn() -> f64| (make() / make_half()).log2();
        let dopri5 = order(&|| midpoint_error(Dopri5::new(), 0.1), &|| {
            midpoint_error(Dopri5::new(), 0.05)
        });
        let dop853 = order(&|| midpoint_error(Dop853::new(), 0.2), &|| {
            midpoint_error(Dop853::new(), 0.1)
        });
        let sdirk4 = order(&|| midpoint_error(Sdirk4::new(), 0.1), &|| {
            midpoint_error(Sdirk4::new(), 0.05)
        });
        let rodas4 = order(&|| midpoint_error(rodas4(), 0.1), &|| {
            midpoint_error(rodas4(), 0.05)
        });
        assert!(
            dopri5 > 4.5,
            "Dormand–Prince dense output: local order {dopri5}"
        );
        assert!(dop853 > 7.5, "DOP853 dense output: local order {dop853}");
        assert!(sdirk4 > 4.5, "SDIRK4 dense output: local order {sdirk4}");
        let rodas5p = order(&|| midpoint_error(rodas5p(), 0.1), &|| {
            midpoint_error(rodas5p(), 0.05)
        });
        assert!(rodas4 > 4.5, "RODAS4 dense output: local order {rodas4}");
        assert!(rodas5p > 5.5, "Rodas5P dense output: local order {rodas5p}");
    }

    #[test]
    fn quintic_hermite_reproduces_a_quintic_and_its_derivative() {
        let p = |t: f64| 1.0 - 2.0 * t + 0.5 * t.powi(3) + 3.0 * t.powi(5);
        let dp = |t: f64| -2.0 + 1.5 * t * t + 15.0 * t.powi(4);
        let ddp = |t: f64| 3.0 * t + 60.0 * t.powi(3);
        let (t0, h) = (0.4, 0.7);
        let start = [[p(t0)], [dp(t0)]];
        let end = [[p(t0 + h)], [dp(t0 + h)]];
        for theta in [0.0, 0.25, 0.6, 1.0] {
            let x = quintic_hermite((&start, &[ddp(t0)]), (&end, &[ddp(t0 + h)]), h, theta);
            let t = t0 + theta * h;
            assert!((x[0][0] - p(t)).abs() < 1e-13, "θ = {theta}");
            assert!((x[1][0] - dp(t)).abs() < 1e-12, "θ = {theta}");
        }
    }
}
