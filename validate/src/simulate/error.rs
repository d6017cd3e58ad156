//! Why a run did not start or stopped: every variant names the option, the quantity, the
//! coordinate or the time.

use crate::dynamics::DynamicsError;
use crate::linear::modal::ModalError;
use crate::model::coordinate_name;
use model_spec::SpecError;

#[cfg(doc)]
use super::{simulate_with_feedback, SimulationOptions, MAX_SAMPLES};

/// Why a simulation did not run or stopped.
#[derive(Debug, thiserror::Error)]
pub enum SimulationError {
    /// An option is out of range.
    #[error("simulation option `{field}` = {value}: {reason}")]
    InvalidOption {
        /// Option name.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What is required.
        reason: &'static str,
    },
    /// The duration is not a whole number of steps.
    #[error("duration {duration} s is not a whole number of steps of {step} s")]
    DurationNotWholeSteps {
        /// Requested duration, s.
        duration: f64,
        /// Requested step, s.
        step: f64,
    },
    /// The run would store more than [`MAX_SAMPLES`] samples.
    #[error("{steps} steps exceed the limit of {limit}")]
    TooManySteps {
        /// Requested number of steps.
        steps: f64,
        /// Largest allowed number of steps.
        limit: usize,
    },
    /// The torque input breaks a rule (the error names the field).
    #[error(transparent)]
    Torque(#[from] SpecError),
    /// The initial state has a NaN or infinite entry.
    #[error("initial {which}[{}] is not finite ({value})", .index + 1)]
    InitialStateNotFinite {
        /// `q0` or `qd0`.
        which: &'static str,
        /// Coordinate index, from 0 (the message numbers coordinates from 1).
        index: usize,
        /// The value.
        value: f64,
    },
    /// The step lies outside RK4's stability region for the linearised arm.
    #[error(
        "step {step} s cannot be stable: RK4 needs h ≤ {max_stable_step:.6e} s for the \
         linearised eigenvalue λ = {eigenvalue_re:.6e} ± {eigenvalue_im_abs:.6e}i 1/s at Q = 0; \
         use a step of at most {max_stable_step:.6e} s, for example {suggested_step} s \
         ({suggested_steps} steps of the {duration} s run)"
    )]
    UnstableStep {
        /// Requested step, s.
        step: f64,
        /// Largest stable step, s.
        max_stable_step: f64,
        /// Real part of the limiting eigenvalue, 1/s.
        eigenvalue_re: f64,
        /// `|Im λ|` of the limiting eigenvalue, rad/s.
        eigenvalue_im_abs: f64,
        /// The largest stable step that divides the duration into whole steps, s.
        suggested_step: f64,
        /// `duration / suggested_step`.
        suggested_steps: u64,
        /// The run's duration, s.
        duration: f64,
    },
    /// The linearisation for the stability check failed.
    #[error("stability check: {0}")]
    Stability(#[from] ModalError),
    /// Eq. 27 could not be solved for `Q̈` at the initial state.
    #[error("at the initial state: {0}")]
    InitialDynamics(DynamicsError),
    /// Eq. 27 could not be solved for `Q̈` during the run: the state left the range where
    /// the mass matrix is positive definite and every term finite, which a run reaches
    /// only by diverging (a torque far beyond the arm's range, or an unstable step).
    #[error(
        "the run diverged: {source}; at the start of that step the largest coordinate was {} = {value:.6e}",
        coordinate_name(*.index, *.dof)
    )]
    DynamicsDiverged {
        /// What failed, with the stage time.
        source: DynamicsError,
        /// The coordinate of largest magnitude at the start of the failed step, from 0.
        index: usize,
        /// Its value (rad or m).
        value: f64,
        /// The number of coordinates, to name the coordinate.
        dof: usize,
    },
    /// A NaN or infinity appeared in the state.
    #[error(
        "{quantity} is not finite at t = {time} s (entry {}); the run stopped",
        .index + 1
    )]
    NotFinite {
        /// Sample time, s.
        time: f64,
        /// `position` or `velocity`.
        quantity: &'static str,
        /// Coordinate index, from 0 (the message numbers entries from 1).
        index: usize,
    },
    /// A state-feedback torque input ([`simulate_with_feedback`]) failed.
    #[error("the torque input failed at t = {time} s: {message}")]
    TorqueInput {
        /// Start of the step, s.
        time: f64,
        /// The input's reason.
        message: String,
    },
    /// A state-feedback torque input returned a NaN or infinite torque.
    #[error("torque tau{motor} is not finite at t = {time} s ({value}); the run stopped")]
    TorqueNotFinite {
        /// Start of the step, s.
        time: f64,
        /// The motor, 1 or 2.
        motor: usize,
        /// The value.
        value: f64,
    },
    /// An adaptive integrator needed a step below the resolution of the time.
    #[error(
        "the adaptive step fell to {step:e} s at t = {time} s: the tolerances cannot be met \
         there; loosen rtol or atol, or use another integrator"
    )]
    StepSizeTooSmall {
        /// Time of the step, s.
        time: f64,
        /// The step, s.
        step: f64,
    },
    /// The state passed the divergence bound.
    #[error(
        "the run diverged at t = {time} s: |{quantity}[{}]| = {value:e} exceeds {bound:e}",
        .index + 1
    )]
    Diverged {
        /// Sample time, s.
        time: f64,
        /// `position` or `velocity`.
        quantity: &'static str,
        /// Coordinate index, from 0 (the message numbers coordinates from 1).
        index: usize,
        /// The value.
        value: f64,
        /// The bound, [`SimulationOptions::divergence_bound`].
        bound: f64,
    },
}
