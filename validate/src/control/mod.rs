//! Moving the arm without leaving it ringing: input shaping of an open-loop command and
//! joint feedback, designed from the model, and the residual vibration they leave.
//!
//! - [`shaper`]: ZV, ZVD and EI shapers and their multi-mode convolutions, and shaping a
//!   command at a run's step;
//! - [`riccati`]: the discrete algebraic Riccati equation of the LQR;
//! - [`controller`]: PD and LQR joint controllers at a control period with a zero-order hold;
//! - [`metrics`]: residual vibration over a window, move time, peak torque;
//! - [`robustness`]: each shaper and controller designed at one payload and run at others
//!   (the sensitivity curves), its table and figure.
//!
//! This module ties them to an experiment ([`ControlPlan`]): the shaper is designed from the
//! hubs-free modes of the arm linearised at rest ([`design_shaper`], at the design payload),
//! the experiment's torque is shaped at the run's step, the controller's law runs inside
//! [`crate::simulate::simulate_with_feedback`] with the (shaped) torque added as
//! feed-forward, and the run's metrics are measured over the experiment's `[residual]`
//! window (by default from the end of the move to the end of the run).

pub mod controller;
pub mod metrics;
pub mod riccati;
pub mod robustness;
pub mod shaper;

use model_spec::{
    ControlLaw, Experiment, ModalModel, ModelError, ResidualWindow, ShaperSpec, Spec, SpecError,
    Torque,
};
use serde::Serialize;

use crate::linear::modal::ModalError;
use crate::linear::modal_report::linear_summary;
use crate::linear::state_space::LinearisationError;
use crate::model::generated::BackendError;
use crate::model::{Arm, Dynamics};
use crate::simulate::torque::held_over_step;
use crate::simulate::{
    simulate, simulate_with_feedback, SimulationError, SimulationOptions, Trajectory,
};
use controller::JointController;
use metrics::{command_end, run_metrics, settling_time, MetricsError, RunMetrics};
use riccati::RiccatiError;
use shaper::{ShapedMode, Shaper, ShaperError};

/// Why a shaper or controller cannot be designed or run.
#[derive(Debug, thiserror::Error)]
pub enum ControlError {
    /// A spec or experiment value.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// The modal model of a design payload.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The generated closed form for the model.
    #[error(transparent)]
    Backend(#[from] BackendError),
    /// The modal analysis the shaper is designed from.
    #[error("modal analysis: {0}")]
    Modal(#[from] ModalError),
    /// The linearisation the LQR is designed from.
    #[error("linearisation: {0}")]
    Linearisation(#[from] LinearisationError),
    /// The shaper.
    #[error("shaper: {0}")]
    Shaper(#[from] ShaperError),
    /// The LQR's Riccati equation.
    #[error(transparent)]
    Riccati(#[from] RiccatiError),
    /// The run.
    #[error(transparent)]
    Simulation(#[from] SimulationError),
    /// The metrics.
    #[error(transparent)]
    Metrics(#[from] MetricsError),
    /// A mode chosen for the shaper does not oscillate.
    #[error("hubs-free mode {} is overdamped: no shaper cancels it", .mode + 1)]
    OverdampedMode {
        /// The mode, 0-based (numbered from 1 in the message).
        mode: usize,
    },
    /// The LQR set-point is not an equilibrium at zero torque.
    #[error(
        "the LQR set-point is not an equilibrium at zero torque (Q̈ has an entry {acceleration}; \
         gravity?): the LQR regulates about rest without a holding torque"
    )]
    NotAnEquilibrium {
        /// The largest offending entry of `Q̈`.
        acceleration: f64,
    },
    /// The control period is not a whole number of steps.
    #[error(
        "controller.period ({period} s) must be a whole number (at least 1) of the run's \
         step ({step} s)"
    )]
    Period {
        /// The period, s.
        period: f64,
        /// The step, s.
        step: f64,
    },
    /// faer's eigensolver did not converge.
    #[error("eigensolver did not converge")]
    EigenNoConvergence,
}

/// The hubs-free modes of `model`'s arm at rest at `θ1 = 0`, `θ2 = theta2`, `q = 0`, as
/// `(damped frequency, damping ratio)`, ascending in natural frequency; an overdamped mode
/// is `None`.
///
/// # Errors
/// [`ControlError`] from the backend or the modal analysis.
pub fn hubs_free_modes(
    model: &ModalModel,
    theta2: f64,
) -> Result<Vec<Option<ShapedMode>>, ControlError> {
    let modes = model.modes_per_link();
    let summary = crate::with_arm!(model, DOF, |arm| {
        let mut q = [0.0; DOF];
        q[1] = theta2;
        linear_summary(&arm, &q, modes)
    })??;
    Ok(summary
        .hubs_free
        .iter()
        .map(|mode| match (mode.damped_hz, mode.damping_ratio) {
            (Some(frequency_hz), Some(damping_ratio)) => Some(ShapedMode {
                frequency_hz,
                damping_ratio,
            }),
            _ => None,
        })
        .collect())
}

/// The shaper `spec` asks for, designed from the hubs-free modes of `model` at rest at
/// `θ2 = theta2` (the payload is `model`'s).
///
/// # Errors
/// [`ControlError`]: a mode number beyond the arm's modes (naming `field`), an overdamped
/// mode, or a failing modal analysis.
pub fn design_shaper(
    model: &ModalModel,
    theta2: f64,
    spec: &ShaperSpec,
    field: &str,
) -> Result<Shaper, ControlError> {
    let modes = hubs_free_modes(model, theta2)?;
    let chosen = spec.cancel.indices(field, modes.len())?;
    let cancelled = chosen
        .iter()
        .map(|&mode| modes[mode].ok_or(ControlError::OverdampedMode { mode }))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Shaper::for_modes(spec.kind, &cancelled, spec.tolerance)?)
}

/// `command` held over each of `samples` steps of length `step` and shaped, as a sampled
/// torque on the steps `k h` (which a run at step `h` holds exactly as written).
///
/// # Errors
/// [`ControlError::Shaper`] for a bad step.
pub fn shaped_torque(
    shaper: &Shaper,
    command: &Torque,
    step: f64,
    samples: usize,
) -> Result<Torque, ControlError> {
    let command = command.for_motors::<2>()?;
    let held: Vec<[f64; 2]> = (0..samples)
        .map(|k| held_over_step(&command, k as f64 * step, step))
        .collect();
    let values = shaper
        .shape_samples(&held, step)?
        .into_iter()
        .map(Vec::from)
        .collect();
    let times = (0..samples).map(|k| k as f64 * step).collect();
    Ok(Torque::from_samples(times, values)?)
}

/// An experiment's command, shaper, controller and window, designed and ready to run on the
/// arm at the run's payload.
#[derive(Clone, Debug, PartialEq)]
pub struct ControlPlan {
    /// The feed-forward command: the experiment's torque, shaped if it has a shaper.
    pub torque: Torque,
    /// The shaper, designed.
    pub shaper: Option<Shaper>,
    /// The controller, designed.
    pub controller: Option<JointController>,
    /// The residual window as the experiment names it.
    pub window: ResidualWindow,
    /// The run's step and duration.
    pub options: SimulationOptions,
}

/// A run with its metrics.
#[derive(Clone, Debug, PartialEq)]
pub struct ControlledRun<const DOF: usize> {
    /// The run.
    pub trajectory: Trajectory<DOF>,
    /// Its metrics.
    pub metrics: RunMetrics,
}

/// The metrics and the designs of a run, as `flexarm simulate --json` prints them.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunReport {
    /// The run's payload, kg.
    pub payload_kg: f64,
    /// The metrics.
    pub metrics: RunMetrics,
    /// The shaper, if any.
    pub shaper: Option<Shaper>,
    /// The LQR design, if any.
    pub lqr: Option<controller::LqrDesign>,
}

impl ControlPlan {
    /// Designs the experiment's shaper and controller for the arm of `spec` (modes, tip
    /// loads; the payload is replaced by each design payload, which defaults to
    /// `payload_kg`, the run's), at the run's `options`.
    ///
    /// # Errors
    /// [`ControlError`] from a design.
    pub fn new(
        spec: &Spec,
        experiment: &Experiment,
        payload_kg: f64,
        options: SimulationOptions,
    ) -> Result<ControlPlan, ControlError> {
        let steps = options.step_count()?;
        let h = options.step;
        let design_model = |kg: Option<f64>| -> Result<ModalModel, ControlError> {
            Ok(ModalModel::new(
                &spec.with_payload_mass(kg.unwrap_or(payload_kg))?,
            )?)
        };
        let shaper = match &experiment.shaper {
            Some(shaper_spec) => {
                let model = design_model(shaper_spec.design_payload_kg)?;
                Some(design_shaper(&model, 0.0, shaper_spec, "shaper.cancel")?)
            }
            None => None,
        };
        let torque = match &shaper {
            Some(shaper) => shaped_torque(shaper, &experiment.torque, h, steps + 1)?,
            None => experiment.torque.clone(),
        };
        let controller = match &experiment.controller {
            None => None,
            Some(controller_spec) => {
                let per_period = JointController::steps_per_period(controller_spec.period, h)?;
                match &controller_spec.law {
                    ControlLaw::Pd { .. } => Some(JointController::pd(
                        &controller_spec.law,
                        &controller_spec.reference,
                        per_period,
                    )),
                    ControlLaw::Lqr {
                        weights,
                        design_payload_kg,
                    } => {
                        let model = design_model(*design_payload_kg)?;
                        let setpoint = controller_spec.reference.end();
                        let period = per_period as f64 * h;
                        let design = crate::with_arm!(&model, _DOF, |arm| {
                            controller::design_lqr(&arm, &model, setpoint, weights, period)
                        })??;
                        Some(JointController::lqr(
                            design,
                            &controller_spec.reference,
                            per_period,
                        ))
                    }
                }
            }
        };
        Ok(ControlPlan {
            torque,
            shaper,
            controller,
            window: experiment.residual.unwrap_or(ResidualWindow {
                from: None,
                to: None,
            }),
            options,
        })
    }

    /// Runs the plan on `arm` from rest at `Q = 0` (see the module doc).
    ///
    /// # Errors
    /// [`ControlError::Simulation`] from the run.
    pub fn simulate<const DOF: usize, B: Dynamics<DOF>>(
        &self,
        arm: &Arm<B, DOF>,
    ) -> Result<Trajectory<DOF>, ControlError> {
        let h = self.options.step;
        let rest = [0.0; DOF];
        Ok(match &self.controller {
            None => simulate(arm, &self.torque, rest, rest, &self.options)?,
            Some(controller) => {
                let torque = self.torque.for_motors::<2>()?;
                let mut held = [0.0; 2];
                let per_period = controller.steps_per_period;
                let law = |t: f64, q: &[f64; DOF], qd: &[f64; DOF]| {
                    let k = (t / h).round() as usize;
                    if k.is_multiple_of(per_period) {
                        held = controller.torque(t, q, qd);
                    }
                    let feed_forward = held_over_step(&torque, t, h);
                    Ok([held[0] + feed_forward[0], held[1] + feed_forward[1]])
                };
                simulate_with_feedback(arm, law, rest, rest, &self.options)?
            }
        })
    }

    /// Runs the plan on `arm` (its model `model`, for the tip deflections) and measures it.
    ///
    /// # Errors
    /// [`ControlError`] from the run or the metrics.
    pub fn run<const DOF: usize, B: Dynamics<DOF>>(
        &self,
        arm: &Arm<B, DOF>,
        model: &ModalModel,
    ) -> Result<ControlledRun<DOF>, ControlError> {
        let trajectory = self.simulate(arm)?;
        let metrics = self.metrics(&trajectory, model)?;
        Ok(ControlledRun {
            trajectory,
            metrics,
        })
    }

    /// The metrics of a run of this plan (see [`metrics`]).
    ///
    /// # Errors
    /// [`ControlError::Metrics`] for an empty window or a move that does not end without a
    /// named window start.
    pub fn metrics<const DOF: usize>(
        &self,
        trajectory: &Trajectory<DOF>,
        model: &ModalModel,
    ) -> Result<RunMetrics, ControlError> {
        let h = self.options.step;
        let move_time = match &self.controller {
            None => command_end(&trajectory.torque, h),
            Some(controller) => {
                let torque = self.torque.for_motors::<2>()?;
                let feed_forward: Vec<[f64; 2]> = trajectory
                    .time
                    .iter()
                    .map(|&t| held_over_step(&torque, t, h))
                    .collect();
                let not_before = command_end(&feed_forward, h).unwrap_or(self.options.duration);
                settling_time(trajectory, &controller.reference, not_before)
            }
        };
        let from = self
            .window
            .from
            .or(move_time)
            .ok_or(MetricsError::NoMoveEnd)?;
        let to = self.window.to.unwrap_or(self.options.duration);
        let phi_tip = [
            model.constants[0].phi_tip.as_slice(),
            model.constants[1].phi_tip.as_slice(),
        ];
        Ok(run_metrics(trajectory, phi_tip, (from, to), move_time)?)
    }

    /// The report of a run's metrics with the designs.
    pub fn report(&self, payload_kg: f64, metrics: RunMetrics) -> RunReport {
        RunReport {
            payload_kg,
            metrics,
            shaper: self.shaper.clone(),
            lqr: self.controller.as_ref().and_then(|c| c.lqr.clone()),
        }
    }
}
