//! `flexarm simulate --model linearised` runs the LTI model about rest, `M(0) Q̈ + D Q̇ + K Q =
//! B τ`: its run equals a plain RK4 of `ẋ = A x + B u` built here by hand from `M(0)`, `K`, `D`
//! and the gear ratios (dense matrices, no `validate` integrator), and its end-point
//! accelerations are the `a1`, `a2` rows of the state-space model at rest, `C x + D u`.

mod common;
use common::flexarm;

use model_spec::{Experiment, ModalModel, Spec};
use nalgebra::{DMatrix, DVector};
use validate::linear::state_space::{linearise, OperatingPoint, Output};
use validate::model::generated::GeneratedModes2;
use validate::model::lti::LtiAtRest;
use validate::model::{Arm, Dynamics, ModelMatrices};
use validate::simulate::torque::held_over_step;
use validate::simulate::{simulate, SimulationOptions, Trajectory};

const DOF: usize = GeneratedModes2::DOF;

/// `A = [[0, I], [−M⁻¹K, −M⁻¹D]]` and `B = [[0], [M⁻¹ B_τ]]` of the model at rest.
fn hand_built(model: &ModalModel) -> (DMatrix<f64>, DMatrix<f64>) {
    let backend = GeneratedModes2::new(model).unwrap();
    let matrices = ModelMatrices::<DOF>::from_modal(model).unwrap();
    let mass = backend.mass_matrix(&[0.0; DOF]);
    let m = DMatrix::from_fn(DOF, DOF, |i, j| mass[i][j]);
    let k = DMatrix::from_fn(DOF, DOF, |i, j| matrices.stiffness()[i][j]);
    let d = DMatrix::from_fn(DOF, DOF, |i, j| matrices.damping()[i][j]);
    let mut input = DMatrix::zeros(DOF, 2);
    input[(0, 0)] = matrices.gear_ratio[0];
    input[(1, 1)] = matrices.gear_ratio[1];
    let m_inv = m.try_inverse().unwrap();
    let mut a = DMatrix::zeros(2 * DOF, 2 * DOF);
    a.view_mut((0, DOF), (DOF, DOF))
        .copy_from(&DMatrix::identity(DOF, DOF));
    a.view_mut((DOF, 0), (DOF, DOF)).copy_from(&(-&m_inv * k));
    a.view_mut((DOF, DOF), (DOF, DOF)).copy_from(&(-&m_inv * d));
    let mut b = DMatrix::zeros(2 * DOF, 2);
    b.view_mut((DOF, 0), (DOF, 2)).copy_from(&(m_inv * input));
    (a, b)
}

/// A run from rest of the paper's experiment on the model linearised at rest.
fn linearised_run(
    model: &ModalModel,
    experiment: &Experiment,
    options: &SimulationOptions,
) -> Trajectory<DOF> {
    let arm = GeneratedModes2::arm(model).unwrap();
    let linearised = Arm::new(LtiAtRest::of_arm(&arm), arm.matrices.clone());
    simulate(
        &linearised,
        &experiment.torque,
        [0.0; DOF],
        [0.0; DOF],
        options,
    )
    .unwrap()
}

#[test]
fn the_linearised_run_is_an_lti_rk4_of_a_and_b() {
    let model = ModalModel::new(&Spec::paper().with_payload_mass(0.05).unwrap()).unwrap();
    let experiment = Experiment::paper();
    let options = SimulationOptions::new(1e-3, 2.5);
    let run = linearised_run(&model, &experiment, &options);

    let (a, b) = hand_built(&model);
    let h = options.step;
    let mut x = DVector::<f64>::zeros(2 * DOF);
    let mut worst = 0.0_f64;
    let mut scale = 0.0_f64;
    let torque = experiment.torque.for_motors::<2>().expect("two motors");
    for (k, (q, qd)) in run.q.iter().zip(&run.qd).enumerate() {
        for i in 0..DOF {
            worst = worst
                .max((x[i] - q[i]).abs())
                .max((x[DOF + i] - qd[i]).abs());
            scale = scale.max(q[i].abs()).max(qd[i].abs());
        }
        let tau = held_over_step(&torque, k as f64 * h, h);
        let u = DVector::from_column_slice(&tau);
        let f = |x: &DVector<f64>| &a * x + &b * &u;
        let k1 = f(&x);
        let k2 = f(&(&x + &k1 * (h / 2.0)));
        let k3 = f(&(&x + &k2 * (h / 2.0)));
        let k4 = f(&(&x + &k3 * h));
        x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
    }
    assert!(
        scale > 0.1,
        "the run moves the arm: largest |Q|, |Q̇| = {scale}"
    );
    assert!(
        worst <= 1e-10 * scale,
        "largest difference {worst:.3e} at scale {scale:.3e}"
    );
}

#[test]
fn its_end_point_accelerations_are_the_state_space_outputs_at_rest() {
    let model = ModalModel::new(&Spec::paper()).unwrap();
    let experiment = Experiment::paper();
    let run = linearised_run(&model, &experiment, &SimulationOptions::new(1e-3, 1.5));
    let arm = GeneratedModes2::arm(&model).unwrap();
    let outputs = [
        Output::TransverseAcceleration { link: 0 },
        Output::TransverseAcceleration { link: 1 },
    ];
    let system = linearise(&arm, &model, &OperatingPoint::<DOF>::rest(), &outputs).unwrap();
    let mut worst = 0.0_f64;
    let mut scale = 0.0_f64;
    for k in 0..run.len() {
        let x = DVector::from_iterator(2 * DOF, run.q[k].iter().chain(run.qd[k].iter()).copied());
        let u = DVector::from_column_slice(&run.torque[k]);
        let y = &system.c * x + &system.d * u;
        for link in 0..2 {
            worst = worst.max((y[link] - run.tip_acceleration[k][link]).abs());
            scale = scale.max(y[link].abs());
        }
    }
    assert!(scale > 0.1, "the run accelerates the end points: {scale}");
    assert!(
        worst <= 1e-10 * scale,
        "largest difference {worst:.3e} at scale {scale:.3e}"
    );
}

#[test]
fn the_cli_runs_the_linearised_model_and_refuses_it_with_the_numeric_backend() {
    let full = flexarm(&["simulate", "--duration", "0.5"]);
    let linearised = flexarm(&["simulate", "--duration", "0.5", "--model", "linearised"]);
    assert!(full.status.success() && linearised.status.success());
    assert_ne!(
        full.stdout, linearised.stdout,
        "the two models give different runs"
    );
    let refused = flexarm(&[
        "simulate",
        "--duration",
        "0.5",
        "--model",
        "linearised",
        "--backend",
        "numeric",
    ]);
    assert_eq!(refused.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert!(stderr.starts_with("error: --model linearised"), "{stderr}");
    let unknown = flexarm(&["simulate", "--model", "tangent"]);
    assert_eq!(unknown.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&unknown.stderr).contains("--model"));
}
