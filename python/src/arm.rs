//! One generated module (`generated::modes1/2/3`) and its constant matrices behind an
//! object-safe interface over slices, so that one Python class holds a model of any mode
//! count and any number of links: `validate::with_arm!` picks the module once, when the model
//! is built (a chain of one, three or four links: `validate::with_numeric_chain!`, the numeric
//! reference model), and every call afterwards is a virtual call into code compiled for that
//! structure's `DOF` and `LINKS`.
//!
//! Every method takes slices of exactly [`AnyArm::dof`] entries (the bindings check the shapes
//! first) and calls the same `validate` function the `flexarm` command calls.

use model_spec::{ModalModel, Torque};
use validate::dynamics::{forward_dynamics, DynamicsError};
use validate::linear::modal::{HubCondition, ModalError, ModalSystem};
use validate::linear::modal_report::{chain_modal_report, linear_summary};
use validate::linear::state_space::{
    linearise, LinearisationError, OperatingPoint, Output, StateSpace,
};
use validate::model::generated::{BackendError, MODEL_LINKS};
use validate::model::{Arm, Linearisable};
use validate::simulate::{
    simulate, simulate_with_feedback, IntegratorStats, SimulationError, SimulationOptions,
    Trajectory,
};

/// A state-feedback torque over slices: `(t, Q, Q̇) → [τ_1, …, τ_n]` (one per motor), as
/// [`simulate_with_feedback`] takes it.
pub type Feedback<'a> = dyn FnMut(f64, &[f64], &[f64]) -> Result<Vec<f64>, String> + 'a;

/// A simulated run with its columns flattened row-major (the CSV of `flexarm simulate`).
pub struct Run {
    /// `t_k`, s; `N` samples.
    pub time: Vec<f64>,
    /// `Q(t_k)`, `N × DOF`.
    pub q: Vec<f64>,
    /// `Q̇(t_k)`, `N × DOF`.
    pub qd: Vec<f64>,
    /// The held torques `[τ_1, …, τ_n]`, `N × n` for `n` links.
    pub torque: Vec<f64>,
    /// End-point transverse accelerations `[a_1, …, a_n]`, `N × n`.
    pub tip_acceleration: Vec<f64>,
    /// `T + U`, J; `N` samples.
    pub energy: Vec<f64>,
    /// The run's steps and evaluations of `Q̈`.
    pub stats: IntegratorStats,
    /// The arm's links `n`, the width of `torque` and `tip_acceleration`.
    pub links: usize,
}

impl<const DOF: usize, const LINKS: usize> From<Trajectory<DOF, LINKS>> for Run {
    fn from(trajectory: Trajectory<DOF, LINKS>) -> Run {
        Run {
            links: LINKS,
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
    /// As `flexarm modal --json` prints it (a chain's report for a chain).
    pub report: serde_json::Value,
    /// Hubs-free mode shapes in all `DOF` coordinates, one row per entry of
    /// `report.hubs_free.undamped_hz`, mass-normalised (`φᵀ M φ = 1`).
    pub hubs_free_shapes: Vec<Vec<f64>>,
    /// Hubs-clamped mode shapes (rigid entries zero), one row per entry of
    /// `report.hubs_clamped.undamped_hz`.
    pub hubs_clamped_shapes: Vec<Vec<f64>>,
}

/// The model of one generated module, over slices (see the module doc).
pub trait AnyArm: Send + Sync {
    /// Number of generalised coordinates, `L (1 + n)` (two links: `2 + 2 n`).
    fn dof(&self) -> usize;
    /// Number of links `L`, of motors and of joint angles.
    fn links(&self) -> usize;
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
        torque: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError>;
    /// `T(Q, Q̇)`, J.
    fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> f64;
    /// `U(q)`, J.
    fn potential_energy(&self, q: &[f64]) -> f64;
    /// Each link's end `[p_2, …, p_{L+1}]`, m.
    fn tip_positions(&self, q: &[f64]) -> Vec<[f64; 2]>;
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
    /// The modal analysis at rest at `θ1 = 0`, `θ2 … θL = joint_angles`, `q = 0`.
    fn modal(&self, joint_angles: &[f64]) -> Result<Modal, ModalError>;
    /// The exact linearisation at `(Q, Q̇, τ)` with the named outputs
    /// (`validate::linear::state_space::linearise`).
    fn linearise(
        &self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        outputs: &[Output],
    ) -> Result<StateSpace, LinearisationError>;
}

/// The model of `modal_model` in its generated module, or a chain of one, three or four
/// links on the numeric reference model.
///
/// # Errors
/// [`BackendError::UnsupportedModesPerLink`] if no module has its modes per link,
/// [`BackendError::UnsupportedChain`] for a chain the numeric model is not instantiated for.
pub fn arm_of(modal_model: &ModalModel) -> Result<Box<dyn AnyArm>, BackendError> {
    if modal_model.spec.links.len() == MODEL_LINKS {
        validate::with_arm!(modal_model, DOF, |arm| {
            Box::new(Module::<DOF, 2, _> {
                arm,
                model: modal_model.clone(),
                modal: two_link_modal::<DOF, _>,
            }) as Box<dyn AnyArm>
        })
    } else {
        validate::with_numeric_chain!(modal_model, DOF, LINKS, |arm| {
            Box::new(Module::<DOF, LINKS, _> {
                arm,
                model: modal_model.clone(),
                modal: chain_modal::<DOF, LINKS, _>,
            }) as Box<dyn AnyArm>
        })
    }
}

/// How a structure's modal analysis is reported: the two-link summary of `flexarm modal`,
/// or a chain's.
type ModalOf<const DOF: usize, const LINKS: usize, B> =
    fn(&Arm<B, DOF, LINKS>, &ModalModel, &[f64; DOF]) -> Result<serde_json::Value, ModalError>;

/// The arm of `DOF` coordinates and `LINKS` links: a backend and its constant matrices.
struct Module<const DOF: usize, const LINKS: usize, B> {
    arm: Arm<B, DOF, LINKS>,
    /// The modes and modal constants (the tip deflections of the linearised outputs).
    model: ModalModel,
    /// The report of its modal analysis.
    modal: ModalOf<DOF, LINKS, B>,
}

/// `flexarm modal --json` of a two-link arm at `q`.
fn two_link_modal<const DOF: usize, B: Linearisable<DOF>>(
    arm: &Arm<B, DOF>,
    model: &ModalModel,
    q: &[f64; DOF],
) -> Result<serde_json::Value, ModalError> {
    let summary = linear_summary(arm, q, model.modes_per_link())?;
    Ok(serde_json::to_value(summary.report()).unwrap_or_default())
}

/// `flexarm modal --json` of a chain at `q`.
fn chain_modal<const DOF: usize, const LINKS: usize, B: Linearisable<DOF, LINKS>>(
    arm: &Arm<B, DOF, LINKS>,
    model: &ModalModel,
    q: &[f64; DOF],
) -> Result<serde_json::Value, ModalError> {
    let report = chain_modal_report(
        &ModalSystem::of_arm(arm, q),
        model.modes_per_link(),
        q[1..LINKS].to_vec(),
        model.spec.payload.mass,
    )?;
    Ok(serde_json::to_value(report).unwrap_or_default())
}

/// The first `N` entries of `values` (the bindings pass exactly `N`: `DOF` coordinates,
/// `LINKS` torques).
fn state<const N: usize>(values: &[f64]) -> [f64; N] {
    std::array::from_fn(|i| values[i])
}

impl<const DOF: usize, const LINKS: usize, B: Linearisable<DOF, LINKS> + Send + 'static> AnyArm
    for Module<DOF, LINKS, B>
{
    fn dof(&self) -> usize {
        DOF
    }

    fn links(&self) -> usize {
        LINKS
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
        torque: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError> {
        let force = self.arm.matrices.generalised_force(state(torque));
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

    fn tip_positions(&self, q: &[f64]) -> Vec<[f64; 2]> {
        self.arm.dynamics.tip_positions(&state(q)).to_vec()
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
        // The callable's result has one entry per motor (the bindings check its shape).
        let feedback = |t: f64, q: &[f64; DOF], qd: &[f64; DOF]| {
            feedback(t, q, qd).map(|torque| state::<LINKS>(&torque))
        };
        simulate_with_feedback(&self.arm, feedback, state(q0), state(qd0), options).map(Run::from)
    }

    fn modal(&self, joint_angles: &[f64]) -> Result<Modal, ModalError> {
        let mut q = [0.0; DOF];
        q[1..LINKS].copy_from_slice(joint_angles);
        let report = (self.modal)(&self.arm, &self.model, &q)?;
        let linearised = ModalSystem::of_arm(&self.arm, &q);
        let shapes = |hubs| -> Result<Vec<Vec<f64>>, ModalError> {
            Ok(linearised
                .natural_modes(hubs)?
                .into_iter()
                .map(|mode| mode.shape)
                .collect())
        };
        Ok(Modal {
            report,
            hubs_free_shapes: shapes(HubCondition::Free)?,
            hubs_clamped_shapes: shapes(HubCondition::Clamped)?,
        })
    }

    fn linearise(
        &self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        outputs: &[Output],
    ) -> Result<StateSpace, LinearisationError> {
        let point = OperatingPoint {
            q: state(q),
            qd: state(qd),
            tau: state(tau),
        };
        linearise(&self.arm, &self.model, &point, outputs)
    }
}
