//! Physics claims about simulated runs of the real model (generated closed form, 2 modes per
//! link, Table I with a 60 g payload): energy is conserved without damping and the RK4 drift
//! falls at fourth order or faster; with damping and no torque energy never increases; along a
//! driven run the power balance `dE/dt = G τ·θ̇ − q̇ᵀ D q̇` holds to the integrator's order; the
//! joint angles converge at fourth order when the step is halved.

use model_spec::Torque;
use model_spec::{ModalModel, Spec};
use validate::model::generated::GeneratedModes2;
use validate::model::{Arm, ModelMatrices};
use validate::simulate::{simulate, SimulationOptions, Trajectory};

const DOF: usize = GeneratedModes2::DOF;

fn model() -> ModalModel {
    ModalModel::new(&Spec::paper().with_payload_mass(0.06).unwrap()).unwrap()
}

/// A deflected start at rest: both links bent in their first modes by 1 cm.
fn deflected() -> [f64; DOF] {
    let mut q = [0.0; DOF];
    q[2] = 0.01;
    q[4] = 0.01;
    q
}

fn run(
    matrices: &ModelMatrices<DOF>,
    torque: &Torque,
    q0: [f64; DOF],
    step: f64,
    duration: f64,
) -> Trajectory<DOF> {
    let model = model();
    let arm = Arm::new(GeneratedModes2::new(&model).unwrap(), matrices.clone());
    simulate(
        &arm,
        torque,
        q0,
        [0.0; DOF],
        &SimulationOptions::new(step, duration),
    )
    .unwrap()
}

fn undamped() -> ModelMatrices<DOF> {
    let matrices = ModelMatrices::<DOF>::from_modal(&model()).unwrap();
    ModelMatrices::new(
        *matrices.stiffness(),
        [[0.0; DOF]; DOF],
        matrices.gear_ratio,
    )
}

fn max_relative_drift(t: &Trajectory<DOF>) -> f64 {
    let e0 = t.energy[0];
    t.energy
        .iter()
        .map(|e| ((e - e0) / e0).abs())
        .fold(0.0, f64::max)
}

#[test]
fn energy_is_conserved_without_damping_and_drift_falls_at_fourth_order() {
    let matrices = undamped();
    let drifts: Vec<f64> = [0.4e-3, 0.2e-3, 0.1e-3]
        .iter()
        .map(|&h| max_relative_drift(&run(&matrices, &Torque::Zero, deflected(), h, 5.0)))
        .collect();
    println!("energy drift over 5 s at h = 0.4, 0.2, 0.1 ms: {drifts:?}");
    assert!(drifts[2] < 1e-6, "drift {} at 0.1 ms", drifts[2]);
    for pair in drifts.windows(2) {
        assert!(
            pair[0] / pair[1] >= 16.0,
            "drift fell only {}-fold when the step halved",
            pair[0] / pair[1]
        );
    }
}

#[test]
fn energy_never_increases_with_damping_and_no_torque() {
    let matrices = ModelMatrices::<DOF>::from_modal(&model()).unwrap();
    let t = run(&matrices, &Torque::Zero, deflected(), 1e-3, 5.0);
    let e0 = t.energy[0];
    for (k, pair) in t.energy.windows(2).enumerate() {
        assert!(
            pair[1] <= pair[0] + 1e-12 * e0,
            "energy rose from {} to {} at step {k}",
            pair[0],
            pair[1]
        );
    }
    assert!(
        t.energy.last().unwrap() < &(0.5 * e0),
        "damping removed less than half the energy in 5 s"
    );
}

/// `E(T) − E(0) − ∫ (G τ·θ̇ − q̇ᵀ D q̇) dt`, relative to the work done by the motors. The
/// torque is constant over each step, so its work over a step is exactly `G τ_k·Δθ`; the
/// dissipation is integrated by Simpson's rule over pairs of steps (the torque switches at
/// whole seconds, at pair boundaries, so the integrand is smooth inside each pair).
fn power_balance_residual(matrices: &ModelMatrices<DOF>, step: f64) -> f64 {
    let torque = Torque::BangBang {
        amplitude: vec![0.2, 0.2],
        width: 1.0,
    };
    let t = run(matrices, &torque, [0.0; DOF], step, 3.0);
    let gear = matrices.gear_ratio;
    let dissipation = |k: usize| -> f64 {
        let qd = &t.qd[k];
        (0..DOF)
            .map(|a| {
                (0..DOF)
                    .map(|b| qd[a] * matrices.damping()[a][b] * qd[b])
                    .sum::<f64>()
            })
            .sum()
    };
    let mut work = 0.0;
    let mut dissipated = 0.0;
    for k in 0..t.len() - 1 {
        work += (0..2)
            .map(|i| gear[i] * t.torque[k][i] * (t.q[k + 1][i] - t.q[k][i]))
            .sum::<f64>();
    }
    for k in (0..t.len() - 2).step_by(2) {
        dissipated += step / 3.0 * (dissipation(k) + 4.0 * dissipation(k + 1) + dissipation(k + 2));
    }
    let change = t.energy[t.len() - 1] - t.energy[0];
    (change - work + dissipated).abs() / work.abs()
}

#[test]
fn power_balance_holds_to_the_integrators_order() {
    // Asymptotic fourth order sets in below 1 ms: the fast, strongly damped second mode of
    // link 2 (|λ| ≈ 200–300 s⁻¹) makes the 1 ms → 0.5 ms ratio about 8.
    let matrices = ModelMatrices::<DOF>::from_modal(&model()).unwrap();
    let residuals: Vec<f64> = [0.5e-3, 0.25e-3, 0.125e-3]
        .iter()
        .map(|&h| power_balance_residual(&matrices, h))
        .collect();
    println!(
        "power balance residual (relative to motor work) at h = 0.5, 0.25, 0.125 ms: {residuals:?}"
    );
    assert!(residuals[0] < 1e-5, "residual {} at 0.5 ms", residuals[0]);
    for pair in residuals.windows(2) {
        assert!(
            pair[0] / pair[1] >= 12.0,
            "residual fell only {}-fold when the step halved",
            pair[0] / pair[1]
        );
    }
}

#[test]
fn joint_angles_converge_at_fourth_order() {
    let matrices = ModelMatrices::<DOF>::from_modal(&model()).unwrap();
    let torque = Torque::BangBang {
        amplitude: vec![0.2, 0.2],
        width: 1.0,
    };
    let finals: Vec<[f64; 2]> = [1e-3, 0.5e-3, 0.25e-3]
        .iter()
        .map(|&h| {
            let t = run(&matrices, &torque, [0.0; DOF], h, 5.0);
            let last = t.q[t.len() - 1];
            [last[0], last[1]]
        })
        .collect();
    let [coarse, medium, fine] = [finals[0], finals[1], finals[2]];
    for joint in 0..2 {
        let ratio = (coarse[joint] - medium[joint]) / (medium[joint] - fine[joint]);
        println!("θ{} convergence ratio {ratio}", joint + 1);
        assert!(
            (13.0..=19.0).contains(&ratio),
            "θ{} converges with ratio {ratio}, not ≈ 16",
            joint + 1
        );
    }
}
