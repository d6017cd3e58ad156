//! Which method integrates a run, its tolerances, and what the run cost.
//!
//! [`Integrator::Rk4`] is classical RK4 at the record's fixed step (the default, the paper's
//! method). The others choose their own steps to keep the local error of every state
//! component `x_i` below `atol + rtol |x_i|` (the RMS norm over `(Q, Q̇)`, as MATLAB's
//! `ode45` and SciPy's `solve_ivp` define it), and give the record's samples by their dense
//! output: [`Integrator::Dopri5`] (Dormand–Prince 5(4)), [`Integrator::Dop853`] (Dormand–Prince
//! 8(5,3), Hairer's DOP853), [`Integrator::Sdirk4`] (the L-stable singly diagonally implicit
//! Runge–Kutta method of order 4 with an embedded order 3 of Hairer & Wanner, Solving ODEs II,
//! IV.6, eq. 6.16), whose Newton iteration uses the closed-form Jacobian of `Q̈`, and
//! [`Integrator::Rodas4`] (Hairer's L-stable Rosenbrock method of order 4, Solving ODEs II,
//! IV.7) and [`Integrator::Rodas5p`] (Steinebach's Rosenbrock method of order 5), linearly
//! implicit in the same Jacobian.

use super::SimulationError;

pub use model_spec::Integrator;

/// The local error bounds of an adaptive run: each component `x_i` of `(Q, Q̇)` is kept
/// within `atol + rtol · |x_i|` per step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance, `0 < rtol < 1`.
    pub rtol: f64,
    /// Absolute tolerance (rad, rad/s and modal units), `> 0`.
    pub atol: f64,
}

impl Tolerances {
    /// SciPy's and MATLAB's defaults: `rtol = 1e-3`, `atol = 1e-6`.
    pub const DEFAULT: Tolerances = Tolerances {
        rtol: 1e-3,
        atol: 1e-6,
    };

    /// `Ok` when `0 < rtol < 1` and `0 < atol < ∞`, else the error naming the option.
    pub fn validate(&self) -> Result<(), SimulationError> {
        if !(self.rtol > 0.0 && self.rtol < 1.0) {
            return Err(SimulationError::InvalidOption {
                field: "rtol",
                value: self.rtol,
                reason: "must be a number with 0 < rtol < 1",
            });
        }
        if !(self.atol > 0.0 && self.atol.is_finite()) {
            return Err(SimulationError::InvalidOption {
                field: "atol",
                value: self.atol,
                reason: "must be a positive finite number",
            });
        }
        Ok(())
    }
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances::DEFAULT
    }
}

/// What a run cost: its steps and its evaluations of eq. 27.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct IntegratorStats {
    /// Steps taken and kept (for RK4, `duration / step`).
    pub accepted_steps: u64,
    /// Steps tried and refused by the error test or a failed Newton iteration (RK4: 0).
    pub rejected_steps: u64,
    /// Evaluations of `Q̈` (forward dynamics), including those of the per-sample outputs.
    pub acceleration_evaluations: u64,
    /// Evaluations of the Jacobian of `Q̈` (implicit methods only).
    pub jacobian_evaluations: u64,
}

impl IntegratorStats {
    /// The cost of an RK4 run of `steps` steps: one `Q̈` at each of the `steps + 1` samples
    /// (the first stage of the step from it) and three more per step.
    pub fn rk4(steps: usize) -> IntegratorStats {
        let steps = steps as u64;
        IntegratorStats {
            accepted_steps: steps,
            rejected_steps: 0,
            acceleration_evaluations: steps + 1 + 3 * steps,
            jacobian_evaluations: 0,
        }
    }
}
