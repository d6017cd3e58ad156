//! The arm behind one interface whatever its number of modes: the generated closed form
//! picked at run time by `validate::with_arm!` and erased to a [`Plant`], so that an instance
//! holds one boxed plant and the exported functions never see `DOF`. Every evaluation is the
//! project's own: `Q̈` from `validate::dynamics::forward_dynamics`, a step from
//! `validate::simulate::rk4_step` with the torque held over it, the outputs from the
//! backend's tip kinematics and `validate::model::tip_deflections`, the directional derivatives
//! from `validate::linear::state_space::linearise`.

use model_spec::{ModalModel, Spec};
use validate::dynamics::{forward_dynamics, DynamicsError};
use validate::linear::state_space::{
    linearise, LinearisationError, OperatingPoint, Output, StateSpace,
};
use validate::model::{tip_deflections, Arm, Linearisable};
use validate::simulate::rk4_step;

/// What the outputs of the FMU are at one state and input.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Outputs {
    /// `v_1(l_1)`, `v_2(l_2)`, m.
    pub tip_deflections: [f64; 2],
    /// `p_2`, `p_3` (x, y), m.
    pub positions: [[f64; 2]; 2],
    /// `a_1 = n_1ᵀ p̈_2`, `a_2 = n_2ᵀ p̈_3`, m/s².
    pub transverse_accelerations: [f64; 2],
    /// `T + U`, J.
    pub energy: f64,
}

/// The arm of one spec, whatever its `DOF`. Slices are of length `DOF`.
pub trait Plant: Send {
    /// The number of generalised coordinates `2 + 2 n`.
    fn dof(&self) -> usize;
    /// `Q̈` at `(Q, Q̇)` under the motor torques `tau`, written into `qdd`.
    fn accelerations(
        &self,
        state: (&[f64], &[f64]),
        tau: [f64; 2],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError>;
    /// `Q̈` (into `qdd`) and the outputs at `(Q, Q̇)` under `tau`.
    fn evaluate(
        &self,
        state: (&[f64], &[f64]),
        tau: [f64; 2],
        qdd: &mut [f64],
    ) -> Result<Outputs, DynamicsError>;
    /// The exact linearisation at `(Q, Q̇, τ)`: `A`, `B` and, for every output of
    /// `Output::all` in its order, `C`, `D` (`validate::linear::state_space::linearise`,
    /// from the generated Jacobians).
    fn linearisation(
        &self,
        state: (&[f64], &[f64]),
        tau: [f64; 2],
    ) -> Result<StateSpace, LinearisationError>;
    /// `steps` RK4 steps of `h` from `t`, `tau` held, the state updated in place.
    fn advance(
        &self,
        state: (&mut [f64], &mut [f64]),
        tau: [f64; 2],
        steps: (f64, f64, usize),
    ) -> Result<(), DynamicsError>;
}

/// The generated arm of `DOF` coordinates with the modal model it was built from (for the
/// tip deflections).
struct ArmPlant<B, const DOF: usize> {
    arm: Arm<B, DOF>,
    model: ModalModel,
}

/// `slice` as an array of `DOF` (the instance sizes every slice from [`Plant::dof`]).
fn array<const DOF: usize>(slice: &[f64]) -> [f64; DOF] {
    std::array::from_fn(|i| slice[i])
}

impl<B: Linearisable<DOF> + Send, const DOF: usize> Plant for ArmPlant<B, DOF> {
    fn dof(&self) -> usize {
        DOF
    }

    fn linearisation(
        &self,
        (q, qd): (&[f64], &[f64]),
        tau: [f64; 2],
    ) -> Result<StateSpace, LinearisationError> {
        let point = OperatingPoint {
            q: array(q),
            qd: array(qd),
            tau,
        };
        let outputs = Output::all(2, self.model.modes_per_link());
        linearise(&self.arm, &self.model, &point, &outputs)
    }

    fn accelerations(
        &self,
        (q, qd): (&[f64], &[f64]),
        tau: [f64; 2],
        qdd: &mut [f64],
    ) -> Result<(), DynamicsError> {
        let force = self.arm.matrices.generalised_force(tau);
        let solved = forward_dynamics(&self.arm, (&array(q), &array(qd)), &force, 0.0)?;
        qdd.copy_from_slice(&solved.qdd);
        Ok(())
    }

    fn evaluate(
        &self,
        (q, qd): (&[f64], &[f64]),
        tau: [f64; 2],
        qdd: &mut [f64],
    ) -> Result<Outputs, DynamicsError> {
        let (q, qd): ([f64; DOF], [f64; DOF]) = (array(q), array(qd));
        let force = self.arm.matrices.generalised_force(tau);
        let mut mass = [[0.0; DOF]; DOF];
        let solved = validate::dynamics::forward_dynamics_into(
            &self.arm,
            (&q, &qd),
            &force,
            0.0,
            &mut mass,
        )?;
        qdd.copy_from_slice(&solved);
        let sample = self.arm.dynamics.sample_outputs(&q, &qd, &solved, &mass);
        let normals = sample.link_normals;
        let accelerations = sample.tip_accelerations;
        Ok(Outputs {
            tip_deflections: tip_deflections(&self.model, &q),
            positions: self.arm.dynamics.tip_positions(&q),
            transverse_accelerations: [0, 1].map(|link| {
                normals[link][0] * accelerations[link][0]
                    + normals[link][1] * accelerations[link][1]
            }),
            energy: sample.energy,
        })
    }

    fn advance(
        &self,
        (q, qd): (&mut [f64], &mut [f64]),
        tau: [f64; 2],
        (t, h, steps): (f64, f64, usize),
    ) -> Result<(), DynamicsError> {
        let force = self.arm.matrices.generalised_force(tau);
        let (mut position, mut rate): ([f64; DOF], [f64; DOF]) = (array(q), array(qd));
        for k in 0..steps {
            let time = t + k as f64 * h;
            let qdd = forward_dynamics(&self.arm, (&position, &rate), &force, time)?.qdd;
            (position, rate) = rk4_step(&self.arm, (&position, &rate), &qdd, &force, time, h)?;
        }
        q.copy_from_slice(&position);
        qd.copy_from_slice(&rate);
        Ok(())
    }
}

/// Why a spec gives no plant.
#[derive(Debug, thiserror::Error)]
pub enum PlantError {
    /// The modal model (mode shapes) cannot be built.
    #[error(transparent)]
    Model(#[from] model_spec::ModelError),
    /// No generated module fits.
    #[error(transparent)]
    Backend(#[from] validate::model::generated::BackendError),
}

/// The plant of `spec`: its modal model and the generated module that fits it.
pub fn plant(spec: &Spec) -> Result<Box<dyn Plant>, PlantError> {
    let model = ModalModel::new(spec)?;
    let boxed = validate::with_generated!(&model, |Backend, DOF| {
        let arm = Backend::arm(&model)?;
        Ok::<Box<dyn Plant>, PlantError>(Box::new(ArmPlant::<Backend, DOF> {
            arm,
            model: model.clone(),
        }))
    })?;
    Ok(boxed)
}
