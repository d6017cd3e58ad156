//! The settings of a run: the fixed RK4 step (the sampling step of the record for every
//! integrator), the duration, the divergence bound, the stability pre-check, what each
//! sample records, and the integrator with its tolerances.

use super::{Integrator, SimulationError, Tolerances};
use model_spec::Experiment;

/// Default bound on every `|Q_i|` and `|Q̇_i|` (rad, rad/s, modal units) beyond which a run
/// is declared divergent. Physical motions of the arm stay many orders of magnitude below it;
/// a numerically unstable RK4 run passes it within a few dozen steps of leaving the
/// stability region.
pub const DEFAULT_DIVERGENCE_BOUND: f64 = 1e6;

/// Largest number of samples (steps + 1) a run may store: about 1.4 GB for `DOF = 6`.
/// Guards against an absurd step/duration pair exhausting memory.
pub const MAX_SAMPLES: usize = 10_000_000;

/// Relative slack when checking that the duration is a whole number of steps, so that
/// decimal inputs like 5 s / 1 ms (not exact in binary) are accepted.
const WHOLE_STEPS_TOLERANCE: f64 = 1e-9;

/// Integration settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimulationOptions {
    /// Fixed RK4 step `h`, s (> 0).
    pub step: f64,
    /// Length of the run, s (> 0, a whole number of steps within 1e-9 relative).
    pub duration: f64,
    /// Bound on every `|Q_i|`, `|Q̇_i|` (rad, rad/s, modal units) beyond which the run stops
    /// as divergent; default [`DEFAULT_DIVERGENCE_BOUND`].
    pub divergence_bound: f64,
    /// Refuse a step outside RK4's stability region for the linearisation at `Q = 0`
    /// (see [`max_stable_step`]); default `true`. Only RK4 runs are checked: the adaptive
    /// integrators keep their steps stable by their error control.
    pub check_stability: bool,
    /// What a run records at each sample; default [`Outputs::Full`].
    pub outputs: Outputs,
    /// The time integrator; default [`Integrator::Rk4`] at `step`. The adaptive ones choose
    /// their own steps and give the samples `k · step` by dense output.
    pub integrator: Integrator,
    /// The adaptive integrators' local error bounds; default [`Tolerances::DEFAULT`].
    pub tolerances: Tolerances,
}

/// What a run records at each sample `t_k`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Outputs {
    /// The state, the held torque, the end-point accelerations and the energy.
    #[default]
    Full,
    /// The state and the held torque only: [`Trajectory::tip_acceleration`] and
    /// [`Trajectory::energy`] stay empty, and the run skips their evaluation (a sixth of a
    /// 2-mode run's instructions, `benches/README.md`).
    State,
}

impl SimulationOptions {
    /// Options with the given step and duration (s) and the default bound and check.
    pub fn new(step: f64, duration: f64) -> SimulationOptions {
        SimulationOptions {
            step,
            duration,
            divergence_bound: DEFAULT_DIVERGENCE_BOUND,
            check_stability: true,
            outputs: Outputs::Full,
            integrator: Integrator::Rk4,
            tolerances: Tolerances::DEFAULT,
        }
    }

    /// These options with the integrator `integrator` at the tolerances `tolerances`.
    pub fn with_integrator(
        self,
        integrator: Integrator,
        tolerances: Tolerances,
    ) -> SimulationOptions {
        SimulationOptions {
            integrator,
            tolerances,
            ..self
        }
    }

    /// These options with the per-sample outputs `outputs`.
    pub fn with_outputs(self, outputs: Outputs) -> SimulationOptions {
        SimulationOptions { outputs, ..self }
    }

    /// The options of an experiment's runs: its step, duration, integrator and tolerances
    /// (each tolerance the experiment leaves out is [`Tolerances::DEFAULT`]'s).
    pub fn of_experiment(experiment: &Experiment) -> SimulationOptions {
        SimulationOptions::new(experiment.step, experiment.duration).with_integrator(
            experiment.integrator,
            Tolerances {
                rtol: experiment.rtol.unwrap_or(Tolerances::DEFAULT.rtol),
                atol: experiment.atol.unwrap_or(Tolerances::DEFAULT.atol),
            },
        )
    }

    /// The paper's run: `h = 1 ms` for 5 s.
    pub fn paper() -> SimulationOptions {
        SimulationOptions::new(1e-3, 5.0)
    }

    /// Number of steps `duration / step`, after validating both.
    pub fn step_count(&self) -> Result<usize, SimulationError> {
        for (field, value) in [("step", self.step), ("duration", self.duration)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(SimulationError::InvalidOption {
                    field,
                    value,
                    reason: "must be a positive finite number of seconds",
                });
            }
        }
        if self.divergence_bound.is_nan() || self.divergence_bound <= 0.0 {
            return Err(SimulationError::InvalidOption {
                field: "divergence_bound",
                value: self.divergence_bound,
                reason: "must be positive",
            });
        }
        self.tolerances.validate()?;
        let ratio = self.duration / self.step;
        let steps = ratio.round();
        if (ratio - steps).abs() > WHOLE_STEPS_TOLERANCE * ratio.max(1.0) || steps < 1.0 {
            return Err(SimulationError::DurationNotWholeSteps {
                duration: self.duration,
                step: self.step,
            });
        }
        if steps >= MAX_SAMPLES as f64 {
            return Err(SimulationError::TooManySteps {
                steps,
                limit: MAX_SAMPLES - 1,
            });
        }
        Ok(steps as usize)
    }
}

impl Default for SimulationOptions {
    /// [`SimulationOptions::paper`].
    fn default() -> Self {
        SimulationOptions::paper()
    }
}
