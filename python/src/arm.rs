//! One generated module (`generated::modes1/2/3`) and its constant matrices behind an
//! object-safe interface over slices, so that one Python class holds a model of any mode
//! count: `validate::with_arm!` picks the module once, when the model is built, and every
//! call afterwards is a virtual call into code compiled for that module's `DOF`.
//!
//! Every method takes slices of exactly [`AnyArm::dof`] entries (the bindings check the shapes
//! first) and calls the same `validate` function the `flexarm` command calls.

use model_spec::{ModalModel, Torque};
use validate::dynamics::{forward_dynamics, DynamicsError};
use validate::linear::modal::{HubCondition, ModalError, ModalSystem};
use validate::linear::modal_report::{linear_summary, ModalReport};
use validate::linear::state_space::{
    linearise, LinearisationError, OperatingPoint, Output, StateSpace,
};
use validate::model::generated::BackendError;
use validate::model::{Arm, Linearisable};
use validate::simulate::{
    simulate, simulate_with_feedback, IntegratorStats, SimulationError, SimulationOptions,
    Trajectory,
};

/// A state-feedback torque over slices: `(t, Q, Q̇) → [τ_1, τ_2]`, as
/// [`simulate_with_feedback`] takes it.
pub type Feedback<'a> = dyn FnMut(f64, &[f64], &[f64]) -> Result<[f64; 2], String> + 'a;

/// A simulated run with its columns flattened row-major (the CSV of `flexarm simulate`).
pub struct Run {
    /// `t_k`, s; `N` samples.
    pub time: Vec<f64>,
    /// `Q(t_k)`, `N × DOF`.
    pub q: Vec<f64>,
    /// `Q̇(t_k)`, `N × DOF`.
    pub qd: Vec<f64>,
    /// The held torques `[τ_1, τ_2]`, `N × 2`.
    pub torque: Vec<f64>,
    /// End-point transverse accelerations `[a_1, a_2]`, `N × 2`.
    pub tip_acceleration: Vec<f64>,
    /// `T + U`, J; `N` samples.
    pub energy: Vec<f64>,
    /// The run's steps and evaluations of `Q̈`.
    pub stats: IntegratorStats,
}

impl<const DOF: usize> From<Trajectory<DOF>> for Run {
    fn from(trajectory: Trajectory<DOF>) -> Run {
        Run {
            q: trajectory.q.concat(),
            qd: trajectory.qd.concat(),
            torque: trajectory.torque.concat(),
            tip_acceleration: trajectory.tip_acceleration.concat(),
            time: trajectory.time,
            energy: trajectory.energy,
            stats: trajectory.stats,
        }
    }
}

/// The linearised modal analysis at rest at one configuration: the report of
/// `flexarm modal --json` and the undamped mode shapes behind its frequencies.
pub struct Modal {
    /// As `flexarm modal --json` prints it.
    pub report: ModalReport,
    /// Hubs-free mode shapes in all `DOF` coordinates, one row per entry of
    /// `report.hubs_free.undamped_hz`, mass-normalised (`φᵀ M φ = 1`).
    pub hubs_free_shapes: Vec<Vec<f64>>,
    /// Hubs-clamped mode shapes (rigid entries zero), one row per entry of
    /// `report.hubs_clamped.undamped_hz`.
    pub hubs_clamped_shapes: Vec<Vec<f64>>,
}

/// The model of one generated module, over slices (see the module doc).
pub trait AnyArm: Send + Sync {
    /// Number of generalised coordinates, `2 + 2 n`.
    fn dof(&self) -> usize;
    /// `M(Q)`, row-major into `mass` (`DOF²` entries).
    fn mass_matrix(&self, q: &[f64], mass: &mut [f64]);
    /// `f(θ, θ̇)` and `g(Q, Q̇)`.
    fn rigid_and_coupling_terms(&self, q: &[f64], qd: &[f64], f: &mut [f64], g: &mut [f64]);
    /// The bias `h + G = f + g + G` (`G = 0` without gravity), from the backend's `mass_matrix_and_bias`
    /// that the simulation calls.
    fn bias(&self, q: &[f64], qd: &[f64], h: &mut [f64]);
    /// `Q̈ = M⁻¹ (B τ − h − G − D Q̇ − K Q)`, one evaluation of `forward_dynamics`.
    fn acceleration(
        &self,
        q: &[f64],
        qd: &[f64],
        torque: [f64; 2],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError>;
    /// `T(Q, Q̇)`, J.
    fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> f64;
    /// `U(q)`, J.
    fn potential_energy(&self, q: &[f64]) -> f64;
    /// `[p_2, p_3]`, m.
    fn tip_positions(&self, q: &[f64]) -> [[f64; 2]; 2];
    /// `K`, row-major.
    fn stiffness(&self) -> Vec<f64>;
    /// `D`, row-major.
    fn damping(&self) -> Vec<f64>;
    /// A run under an open-loop torque, as `flexarm simulate` makes it.
    fn simulate(
        &self,
        torque: &Torque,
        q0: &[f64],
        qd0: &[f64],
        options: &SimulationOptions,
    ) -> Result<Run, SimulationError>;
    /// A run under a state-feedback torque.
    fn simulate_with_feedback(
        &self,
        feedback: &mut Feedback<'_>,
        q0: &[f64],
        qd0: &[f64],
        options: &SimulationOptions,
    ) -> Result<Run, SimulationError>;
    /// The modal analysis at rest at `θ1 = 0`, `θ2 = theta2`, `q = 0`.
    fn modal(&self, theta2: f64, modes_per_link: usize) -> Result<Modal, ModalError>;
    /// The exact linearisation at `(Q, Q̇, τ)` with the named outputs
    /// (`validate::linear::state_space::linearise`).
    fn linearise(
        &self,
        q: &[f64],
        qd: &[f64],
        tau: [f64; 2],
        outputs: &[Output],
    ) -> Result<StateSpace, LinearisationError>;
}

/// The model of `modal_model` in its generated module.
///
/// # Errors
/// [`BackendError::UnsupportedModesPerLink`] if no module has its modes per link.
pub fn arm_of(modal_model: &ModalModel) -> Result<Box<dyn AnyArm>, BackendError> {
    validate::with_arm!(modal_model, DOF, |arm| {
        Box::new(Module::<DOF, _> {
            arm,
            model: modal_model.clone(),
        }) as Box<dyn AnyArm>
    })
}

/// The arm of `DOF` coordinates: a backend and its constant matrices.
struct Module<const DOF: usize, B> {
    arm: Arm<B, DOF>,
    /// The modes and modal constants (the tip deflections of the linearised outputs).
    model: ModalModel,
}

/// The first `DOF` entries of `values` (the bindings pass exactly `DOF`).
fn state<const DOF: usize>(values: &[f64]) -> [f64; DOF] {
    std::array::from_fn(|i| values[i])
}

impl<const DOF: usize, B: Linearisable<DOF> + Send + 'static> AnyArm for Module<DOF, B> {
    fn dof(&self) -> usize {
        DOF
    }

    fn mass_matrix(&self, q: &[f64], mass: &mut [f64]) {
        let matrix = self.arm.dynamics.mass_matrix(&state(q));
        mass.copy_from_slice(matrix.as_flattened());
    }

    fn rigid_and_coupling_terms(&self, q: &[f64], qd: &[f64], f: &mut [f64], g: &mut [f64]) {
        let (rigid, coupling) = self
            .arm
            .dynamics
            .rigid_and_coupling_terms(&state(q), &state(qd));
        f.copy_from_slice(&rigid);
        g.copy_from_slice(&coupling);
    }

    fn bias(&self, q: &[f64], qd: &[f64], h: &mut [f64]) {
        let (_, bias) = self
            .arm
            .dynamics
            .mass_matrix_and_bias(&state(q), &state(qd));
        h.copy_from_slice(&bias);
    }

    fn acceleration(
        &self,
        q: &[f64],
        qd: &[f64],
        torque: [f64; 2],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError> {
        let force = self.arm.matrices.generalised_force(torque);
        // `time` only labels errors; a single evaluation has no time of its own.
        let solved = forward_dynamics(&self.arm, (&state(q), &state(qd)), &force, 0.0)?;
        qdd.copy_from_slice(&solved.qdd);
        Ok(())
    }

    fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> f64 {
        self.arm.dynamics.kinetic_energy(&state(q), &state(qd))
    }

    fn potential_energy(&self, q: &[f64]) -> f64 {
        self.arm.dynamics.potential_energy(&state(q))
    }

    fn tip_positions(&self, q: &[f64]) -> [[f64; 2]; 2] {
        self.arm.dynamics.tip_positions(&state(q))
    }

    fn stiffness(&self) -> Vec<f64> {
        self.arm.matrices.stiffness().as_flattened().to_vec()
    }

    fn damping(&self) -> Vec<f64> {
        self.arm.matrices.damping().as_flattened().to_vec()
    }

    fn simulate(
        &self,
        torque: &Torque,
        q0: &[f64],
        qd0: &[f64],
        options: &SimulationOptions,
    ) -> Result<Run, SimulationError> {
        simulate(&self.arm, torque, state(q0), state(qd0), options).map(Run::from)
    }

    fn simulate_with_feedback(
        &self,
        feedback: &mut Feedback<'_>,
        q0: &[f64],
        qd0: &[f64],
        options: &SimulationOptions,
    ) -> Result<Run, SimulationError> {
        let feedback = |t: f64, q: &[f64; DOF], qd: &[f64; DOF]| feedback(t, q, qd);
        simulate_with_feedback(&self.arm, feedback, state(q0), state(qd0), options).map(Run::from)
    }

    fn modal(&self, theta2: f64, modes_per_link: usize) -> Result<Modal, ModalError> {
        let mut q = [0.0; DOF];
        q[1] = theta2;
        let summary = linear_summary(&self.arm, &q, modes_per_link)?;
        let linearised = ModalSystem::of_arm(&self.arm, &q);
        let shapes = |hubs| -> Result<Vec<Vec<f64>>, ModalError> {
            Ok(linearised
                .natural_modes(hubs)?
                .into_iter()
                .map(|mode| mode.shape)
                .collect())
        };
        Ok(Modal {
            report: summary.report(),
            hubs_free_shapes: shapes(HubCondition::Free)?,
            hubs_clamped_shapes: shapes(HubCondition::Clamped)?,
        })
    }

    fn linearise(
        &self,
        q: &[f64],
        qd: &[f64],
        tau: [f64; 2],
        outputs: &[Output],
    ) -> Result<StateSpace, LinearisationError> {
        let point = OperatingPoint {
            q: state(q),
            qd: state(qd),
            tau,
        };
        linearise(&self.arm, &self.model, &point, outputs)
    }
}
