//! The foreshortened kinematics (MODEL.md "Foreshortening") behind `Dynamics`: without damping
//! or torque the arm conserves `T + U` from a deflected state, with an RK4 drift that shrinks
//! at fourth order in `h`; at `q = 0` (the rigid arm) and in the rigid terms `f` it is the
//! paper's model to round-off, and its `M` departs from the paper's at first order in `q`
//! (its joint block at second order); the backends
//! refuse a model of the other kinematics. With a tilted gravity vector `G`, `U` agree with the
//! numeric reference to 1e-10, and the linearisation's `∂Q̈/∂(Q, Q̇, τ)` (from the generated
//! `acceleration_jacobian_terms`, `gravity_stiffness`) equals num-dual derivatives of the
//! numeric model's `Q̈` to 1e-9. (Generated = numeric at random states without gravity is in
//! `cross_check.rs`.)

mod common;
use common::SplitMix64;

use model_spec::{DampingSpec, GravitySpec, ModalModel, Spec, TipLoadPreset, Torque};
use nalgebra::DMatrix;
use validate::linear::state_space::{acceleration_jacobians, OperatingPoint};
use validate::model::generated::{
    BackendError, GeneratedModes2, GeneratedModes2Foreshortened, FORESHORTENED_MODES_PER_LINK,
};
use validate::model::numeric::NumericModel;
use validate::model::Dynamics;
use validate::simulate::{simulate, SimulationOptions};
use validate::with_arm;

/// The paper's spec with `modes` modes per link, the given preset and payload, both
/// kinematics.
fn models(modes: usize, preset: TipLoadPreset, payload: f64) -> (ModalModel, ModalModel) {
    let spec = Spec::paper()
        .with_modes_per_link(modes)
        .and_then(|spec| spec.with_payload_mass(payload))
        .expect("a valid spec")
        .with_tip_loads(preset);
    (
        ModalModel::new(&spec).expect("mode shapes"),
        ModalModel::new(&spec.with_foreshortening(true)).expect("mode shapes"),
    )
}

/// `‖a − b‖ / ‖b‖`.
fn relative(a: &[f64], b: &[f64]) -> f64 {
    let difference: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    let norm: f64 = b.iter().map(|y| y * y).sum();
    (difference / norm).sqrt()
}

/// The largest `|E(t) − E(0)|` of a free, undamped run of `model` over 0.5 s from the
/// deflected state `q0` at rest, with step `step`, and `E(0)`.
fn energy_drift(model: &ModalModel, step: f64) -> (f64, f64) {
    with_arm!(model, DOF, |arm| {
        let mut q0 = [0.0; DOF];
        let n = (DOF - 2) / 2;
        // Both links bent in their first mode, with a little of every other.
        for link in 0..2 {
            for mode in 0..n {
                q0[2 + link * n + mode] = if mode == 0 { 0.02 } else { 2e-3 };
            }
        }
        let qd0 = std::array::from_fn(|k| if k < 2 { 1.0 } else { 0.0 });
        let options = SimulationOptions::new(step, 0.5);
        let run = simulate(&arm, &Torque::Zero, q0, qd0, &options).expect("the free run succeeds");
        let start = run.energy[0];
        let drift = run
            .energy
            .iter()
            .fold(0.0_f64, |worst, e| worst.max((e - start).abs()));
        (drift, start)
    })
    .expect("a foreshortened module for the model")
}

#[test]
fn free_undamped_arm_conserves_energy_with_fourth_order_drift() {
    let spec = Spec::paper()
        .with_damping(DampingSpec::SqrtStiffnessFactor(0.0))
        .expect("no damping is valid")
        .with_foreshortening(true);
    let model = ModalModel::new(&spec).expect("mode shapes");
    let (coarse, energy) = energy_drift(&model, 2.5e-4);
    let (fine, _) = energy_drift(&model, 1.25e-4);
    let order = (coarse / fine).log2();
    eprintln!(
        "foreshortened, 2 modes: energy drift over 0.5 s {coarse:.3e} J at h = 0.25 ms, \
         {fine:.3e} J at h = 0.125 ms (of E = {energy:.4e} J); observed order {order:.2}"
    );
    assert!(coarse < 1e-7 * energy, "drift {coarse:e} J of {energy:e} J");
    assert!(order > 3.5, "the drift shrinks at order {order:.2}, not 4");
}

#[test]
fn rigid_arm_and_rigid_terms_are_the_papers() {
    let mut rng = SplitMix64(0xf0e5_0001);
    let mut worst = [0.0_f64; 4];
    for modes in FORESHORTENED_MODES_PER_LINK {
        for preset in TipLoadPreset::ALL {
            let (paper, foreshortened) = models(modes, preset, 0.1);
            let papers = with_arm!(&paper, DOF, |arm| {
                with_arm!(&foreshortened, FORESHORTENED_DOF, |other| {
                    assert_eq!(DOF, FORESHORTENED_DOF);
                    let mut worst = [0.0_f64; 4];
                    for _ in 0..200 {
                        let mut q: [f64; DOF] = std::array::from_fn(|k| {
                            rng.symmetric(if k < 2 { std::f64::consts::PI } else { 0.05 })
                        });
                        let qd: [f64; DOF] = std::array::from_fn(|_| rng.symmetric(5.0));
                        let qd: [f64; FORESHORTENED_DOF] = std::array::from_fn(|k| qd[k]);
                        let as_other = |v: &[f64; DOF]| -> [f64; FORESHORTENED_DOF] {
                            std::array::from_fn(|k| v[k])
                        };
                        // f depends on θ, θ̇ alone: the same at any q.
                        let (rigid, _) = arm
                            .dynamics
                            .rigid_and_coupling_terms(&q, &std::array::from_fn(|k| qd[k]));
                        let (other_rigid, _) =
                            other.dynamics.rigid_and_coupling_terms(&as_other(&q), &qd);
                        worst[0] = worst[0].max(relative(&other_rigid, &rigid));
                        // At q = 0 the links are straight: u = 0, E_1 = I, u̇ = 0.
                        for value in q.iter_mut().skip(2) {
                            *value = 0.0;
                        }
                        let mass = arm.dynamics.mass_matrix(&q);
                        let other_mass = other.dynamics.mass_matrix(&as_other(&q));
                        worst[1] =
                            worst[1].max(relative(other_mass.as_flattened(), mass.as_flattened()));
                        let positions = arm.dynamics.tip_positions(&q);
                        let other_positions = other.dynamics.tip_positions(&as_other(&q));
                        worst[2] = worst[2].max(relative(
                            other_positions.as_flattened(),
                            positions.as_flattened(),
                        ));
                        let energy = arm
                            .dynamics
                            .kinetic_energy(&q, &std::array::from_fn(|k| qd[k]));
                        let other_energy = other.dynamics.kinetic_energy(&as_other(&q), &qd);
                        worst[3] = worst[3].max((other_energy - energy).abs() / energy);
                    }
                    worst
                })
            })
            .and_then(|inner| inner)
            .expect("both modules exist");
            for (w, p) in worst.iter_mut().zip(papers) {
                *w = w.max(p);
            }
        }
    }
    eprintln!(
        "foreshortened against the paper's: f {:.1e}, M(q = 0) {:.1e}, p(q = 0) {:.1e}, \
         T(q = 0) {:.1e}",
        worst[0], worst[1], worst[2], worst[3]
    );
    for value in worst {
        assert!(value < 1e-13, "{worst:?}");
    }
}

#[test]
fn mass_matrix_departs_from_the_papers_at_the_order_the_kinematics_say() {
    // The points move by `u = O(q²)` and `E_1` by `O(s²)`, so the joint block `M_θθ` (from
    // `∂r/∂θ`) departs at second order; the axial velocity `u̇ = −Σ q_j q̇_k Ψ_jk` is first
    // order in `q` and meets the rigid motion in the rows and columns of `q`, so the whole `M`
    // departs at first order.
    let (paper, foreshortened) = models(2, TipLoadPreset::Physical, 0.1);
    let arm = GeneratedModes2::new(&paper).expect("2 modes");
    let other = GeneratedModes2Foreshortened::new(&foreshortened).expect("2 modes");
    let state = |scale: f64| {
        [
            0.3,
            -0.7,
            0.02 * scale,
            -3e-3 * scale,
            -0.015 * scale,
            2e-3 * scale,
        ]
    };
    let joints = |m: &[[f64; 6]; 6]| [m[0][0], m[0][1], m[1][0], m[1][1]];
    let differences = |scale: f64| {
        let q = state(scale);
        let (mass, other_mass) = (arm.mass_matrix(&q), other.mass_matrix(&q));
        (
            relative(other_mass.as_flattened(), mass.as_flattened()),
            relative(&joints(&other_mass), &joints(&mass)),
        )
    };
    let ((whole, joint), (whole_half, joint_half)) = (differences(1.0), differences(0.5));
    let (whole_order, joint_order) = ((whole / whole_half).log2(), (joint / joint_half).log2());
    eprintln!(
        "‖ΔM‖/‖M‖: {whole:.3e} at q, {whole_half:.3e} at q/2 (order {whole_order:.3}); \
         joint block {joint:.3e}, {joint_half:.3e} (order {joint_order:.3})"
    );
    assert!(whole > 1e-6, "foreshortening changes M: {whole:e}");
    assert!((whole_order - 1.0).abs() < 0.1, "order {whole_order}");
    assert!(
        (joint_order - 2.0).abs() < 0.1,
        "joint block order {joint_order}"
    );
}

#[test]
fn backends_refuse_a_model_of_the_other_kinematics() {
    let (paper, foreshortened) = models(2, TipLoadPreset::Physical, 0.0);
    assert_eq!(
        GeneratedModes2::new(&foreshortened).map(|_| ()),
        Err(BackendError::KinematicsMismatch {
            foreshortening: true
        })
    );
    assert_eq!(
        GeneratedModes2Foreshortened::new(&paper).map(|_| ()),
        Err(BackendError::KinematicsMismatch {
            foreshortening: false
        })
    );
    // The one dispatch picks the module of the model's kinematics.
    let picked = with_arm!(&foreshortened, DOF, |arm| {
        let named = std::any::type_name_of_val(&arm.dynamics);
        (DOF, named.ends_with("GeneratedModes2Foreshortened"))
    });
    assert_eq!(picked, Ok((6, true)));
    let picked = with_arm!(&paper, DOF, |arm| {
        std::any::type_name_of_val(&arm.dynamics).ends_with("GeneratedModes2")
    });
    assert_eq!(picked, Ok(true));
    // A mode count without a foreshortened module is refused, naming the counts there are.
    let three = ModalModel::new(
        &Spec::paper()
            .with_modes_per_link(3)
            .expect("3 modes")
            .with_foreshortening(true),
    )
    .expect("mode shapes");
    let refused = with_arm!(&three, DOF, |_arm| DOF).expect_err("no module");
    assert_eq!(
        refused,
        BackendError::UnsupportedForeshortenedModesPerLink { modes_per_link: 3 }
    );
    assert!(
        refused
            .to_string()
            .contains("`modes_per_link` must be 1 or 2"),
        "{refused}"
    );
}

#[test]
fn gravity_and_linearisation_agree_with_the_numeric_reference() {
    let mut worst = [0.0_f64; 3];
    for modes in FORESHORTENED_MODES_PER_LINK {
        for preset in TipLoadPreset::ALL {
            let spec = Spec::paper()
                .with_modes_per_link(modes)
                .and_then(|spec| spec.with_payload_mass(0.1))
                .and_then(|spec| {
                    spec.with_gravity(GravitySpec {
                        acceleration: 9.81,
                        direction: [0.3, -1.0],
                    })
                })
                .expect("a valid spec")
                .with_tip_loads(preset)
                .with_foreshortening(true);
            let model = ModalModel::new(&spec).expect("mode shapes");
            let found = with_arm!(&model, DOF, |arm| {
                let numeric = NumericModel::<DOF>::new(&model).expect("DOF fits the model");
                let mut rng = SplitMix64(0xf0e5_0100 + modes as u64);
                let mut worst = [0.0_f64; 3];
                for _ in 0..100 {
                    let (q, qd) = rng.state::<DOF>();
                    worst[0] = worst[0].max(relative(
                        &arm.dynamics.gravity_terms(&q),
                        &numeric.gravity_terms(&q),
                    ));
                    // U_g passes through zero: against the scale of the potential energy.
                    let scale = 9.81 * 1.3 * 1.0;
                    worst[1] = worst[1].max(
                        (arm.dynamics.potential_energy(&q) - numeric.potential_energy(&q)).abs()
                            / scale,
                    );
                    let point = OperatingPoint {
                        q,
                        qd,
                        tau: [rng.symmetric(0.5), rng.symmetric(0.5)],
                    };
                    let exact = acceleration_jacobians(&arm, &point).expect("the point is regular");
                    let blocks = DMatrix::from_fn(DOF, 2 * DOF + 2, |i, k| {
                        if k < DOF {
                            exact.by_q[(i, k)]
                        } else if k < 2 * DOF {
                            exact.by_qd[(i, k - DOF)]
                        } else {
                            exact.by_tau[(i, k - 2 * DOF)]
                        }
                    });
                    let reference = numeric
                        .acceleration_jacobian_by_ad(&arm.matrices, &point.q, &point.qd, &point.tau)
                        .expect("M is positive definite");
                    worst[2] = worst[2].max((&blocks - &reference).norm() / reference.norm());
                }
                worst
            })
            .expect("a foreshortened module");
            for (w, f) in worst.iter_mut().zip(found) {
                *w = w.max(f);
            }
        }
    }
    eprintln!(
        "foreshortened with gravity: G {:.1e}, U {:.1e} (of g M l), ∂Q̈ {:.1e}",
        worst[0], worst[1], worst[2]
    );
    assert!(worst[0] <= 1e-10 && worst[1] <= 1e-10, "{worst:?}");
    assert!(worst[2] <= 1e-9, "{worst:?}");
}
