//! Gravity (MODEL.md "Gravity"): the generated `G = ∂U_g/∂Q`, `U_g` and the accelerations
//! `Q̈` with gravity agree with the numeric reference (quadrature of `U_g` straight from the
//! kinematics, `G` by automatic differentiation) to 1e-10 at seeded states; without damping or
//! torque the arm conserves `T + U_e + U_g`, with an RK4 drift that shrinks at fourth order in
//! `h`; the static deflection under gravity converges, as modes are added, to the cantilever's
//! closed form; in the rigid limit the small oscillations about the hanging equilibrium are
//! the rigid double pendulum's; and the linearisation sees the gravity stiffness.

mod common;
use common::SplitMix64;

use model_spec::{GravitySpec, ModalModel, Spec, TipLoadPreset, Torque};
use nalgebra::{SMatrix, SVector};
use validate::linear::equilibrium::{gravity_stiffness, static_equilibrium};
use validate::linear::modal::{HubCondition, ModalSystem, HUB_COORDINATES};
use validate::linear::state_space::{acceleration_jacobians, OperatingPoint};
use validate::model::generated::{GeneratedModes2, SUPPORTED_MODES_PER_LINK};
use validate::model::numeric::NumericModel;
use validate::model::{Arm, Dynamics};
use validate::simulate::{simulate, SimulationOptions};
use validate::with_arm;

/// Largest accepted relative difference between the generated and the numeric route.
const TOLERANCE: f64 = 1e-10;
/// Random states per configuration.
const STATES: usize = 200;
/// Standard gravity, m/s².
const G: f64 = 9.81;

const VERTICAL: &str = include_str!("../../model_spec/specs/vertical.toml");

/// `‖a − b‖ / ‖b‖` (Euclidean over all entries).
fn relative(a: &[f64], b: &[f64]) -> f64 {
    let difference: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    let norm: f64 = b.iter().map(|y| y * y).sum();
    (difference / norm).sqrt()
}

/// `Q̈ = M⁻¹(B τ − (h + G) − D Q̇ − K Q)` from the backend's `mass_matrix_and_bias`.
fn generated_acceleration<const DOF: usize>(
    arm: &Arm<impl Dynamics<DOF>, DOF>,
    q: &[f64; DOF],
    qd: &[f64; DOF],
    tau: [f64; 2],
) -> [f64; DOF] {
    let (mass, bias) = arm.dynamics.mass_matrix_and_bias(q, qd);
    let force = arm.matrices.generalised_force(tau);
    let rhs = SVector::<f64, DOF>::from(arm.matrices.net_force(q, qd, &force, &bias));
    let solution = SMatrix::<f64, DOF, DOF>::from_fn(|i, j| mass[i][j])
        .cholesky()
        .expect("M is positive definite")
        .solve(&rhs);
    std::array::from_fn(|i| solution[i])
}

/// The largest `U_g` can be: `g` times the whole mass times the reach. `U_g` itself passes
/// through zero, so its differences are measured against this scale.
fn gravity_potential_scale(spec: &Spec) -> f64 {
    let mass =
        spec.links[0].mass() + spec.links[1].mass() + spec.hub.motor_mass[0] + spec.payload.mass;
    spec.gravity.acceleration * mass * (spec.links[0].length + spec.links[1].length)
}

#[test]
fn generated_gravity_agrees_with_the_numeric_reference_at_seeded_states() {
    let mut failures = Vec::new();
    for modes in SUPPORTED_MODES_PER_LINK {
        for preset in TipLoadPreset::ALL {
            for payload in [0.0, 0.1] {
                let seed = 0x9a71_0000 + 10 * modes as u64 + u64::from(payload > 0.0);
                let mut rng = SplitMix64(seed);
                // A direction off the axes, so that both components of g⃗ are exercised.
                let direction = [rng.symmetric(1.0), -1.0];
                let spec = Spec::paper()
                    .with_modes_per_link(modes)
                    .and_then(|spec| spec.with_payload_mass(payload))
                    .and_then(|spec| {
                        spec.with_gravity(GravitySpec {
                            acceleration: G,
                            direction,
                        })
                    })
                    .expect("a valid spec")
                    .with_tip_loads(preset);
                let model = ModalModel::new(&spec).expect("the spec has mode shapes");
                let scale = gravity_potential_scale(&spec);
                let worst = with_arm!(&model, DOF, |generated| {
                    let numeric = NumericModel::<DOF>::new(&model).expect("DOF fits the model");
                    let mut worst = [0.0_f64; 4];
                    for _ in 0..STATES {
                        let (q, qd) = rng.state::<DOF>();
                        let tau = [rng.symmetric(0.5), rng.symmetric(0.5)];
                        let gravity = generated.dynamics.gravity_terms(&q);
                        worst[0] = worst[0].max(relative(&gravity, &numeric.gravity_terms(&q)));
                        let strain = 0.5
                            * (0..DOF)
                                .flat_map(|i| (0..DOF).map(move |j| (i, j)))
                                .map(|(i, j)| q[i] * generated.matrices.stiffness()[i][j] * q[j])
                                .sum::<f64>();
                        let potential = generated.dynamics.potential_energy(&q);
                        let reference = numeric.gravity_potential_in(&q);
                        worst[1] = worst[1].max((potential - strain - reference).abs() / scale);
                        worst[2] =
                            worst[2].max(relative(&[potential], &[numeric.potential_energy(&q)]));
                        let qdd = generated_acceleration(&generated, &q, &qd, tau);
                        let expected = numeric
                            .acceleration_in(&generated.matrices, &q, &qd, &tau)
                            .expect("M is positive definite");
                        worst[3] = worst[3].max(relative(&qdd, &expected));
                    }
                    worst
                })
                .expect("every count of SUPPORTED_MODES_PER_LINK has generated code");
                let label = format!("{modes} mode(s), {preset}, payload {payload} kg");
                eprintln!(
                    "{label}: G {:.1e}, U_g {:.1e} (of g m l), U {:.1e}, Q̈ {:.1e}",
                    worst[0], worst[1], worst[2], worst[3]
                );
                for (name, value) in ["G", "U_g", "U", "Q̈"].iter().zip(worst) {
                    if value > TOLERANCE {
                        failures.push(format!("{label}: {name} differs by {value:e}"));
                    }
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn without_gravity_g_is_exactly_zero_and_the_bias_is_the_velocity_terms() {
    let model = ModalModel::new(&Spec::paper()).unwrap();
    let backend = GeneratedModes2::new(&model).unwrap();
    let mut rng = SplitMix64(7);
    for _ in 0..20 {
        let (q, qd) = rng.state::<{ GeneratedModes2::DOF }>();
        assert_eq!(backend.gravity_terms(&q), [0.0; GeneratedModes2::DOF]);
        let (rigid, coupling) = backend.rigid_and_coupling_terms(&q, &qd);
        let (_, bias) = backend.mass_matrix_and_bias(&q, &qd);
        for k in 0..GeneratedModes2::DOF {
            assert!((bias[k] - (rigid[k] + coupling[k])).abs() <= 1e-12 * (1.0 + bias[k].abs()));
        }
    }
}

/// The largest `|E(t) − E(0)|` of a free run from `Q = 0` at rest (released from horizontal)
/// with step `step` over 1 s.
fn energy_drift(model: &ModalModel, step: f64) -> f64 {
    with_arm!(model, DOF, |arm| {
        let options = SimulationOptions::new(step, 1.0);
        let run = simulate(&arm, &Torque::Zero, [0.0; DOF], [0.0; DOF], &options)
            .expect("the free run succeeds");
        let start = run.energy[0];
        run.energy
            .iter()
            .fold(0.0_f64, |worst, e| worst.max((e - start).abs()))
    })
    .unwrap()
}

#[test]
fn released_arm_conserves_total_energy_with_fourth_order_drift() {
    let spec = Spec::from_toml_str(
        &VERTICAL.replace("sqrt_stiffness_factor = 0.1", "sqrt_stiffness_factor = 0.0"),
    )
    .unwrap();
    let model = ModalModel::new(&spec).unwrap();
    // The arm falls: the energy moves between U_g, T and U_e, on the scale of g m l.
    let scale = gravity_potential_scale(&spec);
    // Steps at which the fastest mode (about 900 rad/s) is resolved, h ω ≤ 0.25: RK4's error
    // is then in its asymptotic, fourth-order regime (at h = 1 ms, h ω ≈ 0.9, it is not).
    let coarse = energy_drift(&model, 2.5e-4);
    let fine = energy_drift(&model, 1.25e-4);
    let order = (coarse / fine).log2();
    eprintln!(
        "energy drift over 1 s: {coarse:.3e} J at h = 0.25 ms, {fine:.3e} J at h = 0.125 ms \
         (of g m l = {scale:.3} J); observed order {order:.2}"
    );
    assert!(coarse < 1e-6 * scale, "drift {coarse:e} J");
    assert!(order > 3.5, "the drift shrinks at order {order:.2}, not 4");
}

/// The static deflection `v_i(l_i)` of link `link` (0-based) at the equilibrium with both
/// joints held at `θ = 0` (the arm horizontal and straight, gravity along −y).
fn tip_deflections(spec: &Spec, modes: usize) -> [f64; 2] {
    let spec = spec.with_modes_per_link(modes).unwrap();
    let model = ModalModel::new(&spec).unwrap();
    with_arm!(&model, DOF, |arm| {
        let equilibrium = static_equilibrium(&arm, [0.0, 0.0]).unwrap();
        std::array::from_fn(|link| {
            let start = HUB_COORDINATES + link * modes;
            model.constants[link]
                .phi_tip
                .iter()
                .zip(&equilibrium.q[start..start + modes])
                .map(|(phi, q)| phi * q)
                .sum()
        })
    })
    .unwrap()
}

#[test]
fn static_deflection_converges_to_the_cantilever_closed_form() {
    let spec = Spec::from_toml_str(VERTICAL)
        .unwrap()
        .with_payload_mass(0.1)
        .unwrap();
    let [link1, link2] = [spec.links[0], spec.links[1]];
    // Link 2, clamped at joint 2 (held) in the frame of link 1's tip: its transverse load is
    // exactly its own weight and the payload's, P = M_p g, at any deflection of link 1.
    let cantilever2 = link2.rho * G * link2.length.powi(4) / (8.0 * link2.ei)
        + spec.payload.mass * G * link2.length.powi(3) / (3.0 * link2.ei);
    // Link 1 carries, besides its own weight, everything beyond it at its tip: the force of
    // motor 2, link 2 and the payload, P = (M_h2 + m_2 + M_p) g, and, link 2 being held
    // straight out, their moment about joint 2, C = (m_2 l_2 / 2 + M_p l_2) g: the closed form
    // gains the tip-moment term C l² / (2 EI).
    let force1 = (spec.hub.motor_mass[0] + link2.mass() + spec.payload.mass) * G;
    let moment1 = (link2.mass() * link2.length / 2.0 + spec.payload.mass * link2.length) * G;
    let cantilever1 = link1.rho * G * link1.length.powi(4) / (8.0 * link1.ei)
        + force1 * link1.length.powi(3) / (3.0 * link1.ei)
        + moment1 * link1.length.powi(2) / (2.0 * link1.ei);
    let mut errors = Vec::new();
    for modes in SUPPORTED_MODES_PER_LINK {
        let [v1, v2] = tip_deflections(&spec, modes);
        // The arm sags: deflections are negative (down).
        let error1 = (v1 + cantilever1).abs() / cantilever1;
        let error2 = (v2 + cantilever2).abs() / cantilever2;
        eprintln!(
            "{modes} mode(s): v1(l1) = {v1:.6e} m (closed form {:.6e}, error {error1:.2e}), \
             v2(l2) = {v2:.6e} m (closed form {:.6e}, error {error2:.2e})",
            -cantilever1, -cantilever2
        );
        errors.push([error1, error2]);
    }
    for pair in errors.windows(2) {
        for (link, (fewer, more)) in pair[0].iter().zip(&pair[1]).enumerate() {
            assert!(
                more < fewer,
                "link {}: the error does not fall as modes are added: {errors:?}",
                link + 1
            );
        }
    }
    let last = errors.last().unwrap();
    assert!(last[0] < 1e-3 && last[1] < 1e-3, "{errors:?}");
}

/// `ω²` of the two-degree-of-freedom problem `K x = ω² M x`, ascending.
fn generalised_eigenvalues(mass: [[f64; 2]; 2], stiffness: [[f64; 2]; 2]) -> [f64; 2] {
    // det(K − λ M) = 0: a λ² + b λ + c = 0.
    let a = mass[0][0] * mass[1][1] - mass[0][1] * mass[1][0];
    let b = -(stiffness[0][0] * mass[1][1] + stiffness[1][1] * mass[0][0]
        - stiffness[0][1] * mass[1][0]
        - stiffness[1][0] * mass[0][1]);
    let c = stiffness[0][0] * stiffness[1][1] - stiffness[0][1] * stiffness[1][0];
    let root = (b * b - 4.0 * a * c).sqrt();
    [(-b - root) / (2.0 * a), (-b + root) / (2.0 * a)]
}

#[test]
fn rigid_limit_hanging_frequencies_are_the_rigid_double_pendulums() {
    let stiff = VERTICAL.replace("ei = 20.0", "ei = 1.0e6");
    let spec = Spec::from_toml_str(&stiff)
        .unwrap()
        .with_payload_mass(0.1)
        .unwrap();
    let mut spec = spec;
    spec.payload.inertia = 1e-3;
    let model = ModalModel::new(&spec).unwrap();
    let hanging = [-std::f64::consts::FRAC_PI_2, 0.0];
    let model_omega_squared = with_arm!(&model, DOF, |arm| {
        let equilibrium = static_equilibrium(&arm, hanging).unwrap();
        // Hanging straight down, gravity is axial in both links: no deflection, no torque.
        for value in &equilibrium.q[HUB_COORDINATES..] {
            assert!(value.abs() < 1e-15, "{:?}", equilibrium.q);
        }
        let linearised = ModalSystem::about_equilibrium(&arm, &equilibrium.q);
        let modes = linearised.natural_modes(HubCondition::Free).unwrap();
        [
            modes[0].angular_frequency.powi(2),
            modes[1].angular_frequency.powi(2),
        ]
    })
    .unwrap();
    // The rigid double pendulum in the absolute angles φ1 = θ1, φ2 = θ1 + θ2 about hanging:
    // hub 1, link 1 (a rod about its end) and the point masses at joint 2 turn with φ1; hub 2,
    // link 2 and the payload with φ2.
    let [link1, link2] = [spec.links[0], spec.links[1]];
    let (l1, l2, m1, m2) = (link1.length, link2.length, link1.mass(), link2.mass());
    let (mh2, mp) = (spec.hub.motor_mass[0], spec.payload.mass);
    let (jh1, jh2, jp) = (
        spec.hub.inertia[0],
        spec.hub.inertia[1],
        spec.payload.inertia,
    );
    let beyond1 = mh2 + m2 + mp;
    let lever2 = m2 * l2 / 2.0 + mp * l2;
    let mass = [
        [jh1 + m1 * l1 * l1 / 3.0 + beyond1 * l1 * l1, lever2 * l1],
        [lever2 * l1, jh2 + jp + m2 * l2 * l2 / 3.0 + mp * l2 * l2],
    ];
    let stiffness = [[G * (m1 * l1 / 2.0 + beyond1 * l1), 0.0], [0.0, G * lever2]];
    let rigid = generalised_eigenvalues(mass, stiffness);
    eprintln!("ω² about hanging: model {model_omega_squared:?}, rigid pendulum {rigid:?}");
    for (model, rigid) in model_omega_squared.iter().zip(rigid) {
        assert!((model - rigid).abs() < 1e-5 * rigid, "{model} vs {rigid}");
    }
}

#[test]
fn gravity_stiffness_is_the_derivative_of_the_gravity_force() {
    let model = ModalModel::new(&Spec::from_toml_str(VERTICAL).unwrap()).unwrap();
    let backend = GeneratedModes2::new(&model).unwrap();
    const DOF: usize = GeneratedModes2::DOF;
    let mut rng = SplitMix64(11);
    for _ in 0..10 {
        let (q, _) = rng.state::<DOF>();
        let stiffness = gravity_stiffness(&backend, &q);
        for k in 0..DOF {
            let step = 1e-6;
            let mut plus = q;
            let mut minus = q;
            plus[k] += step;
            minus[k] -= step;
            let (g_plus, g_minus) = (backend.gravity_terms(&plus), backend.gravity_terms(&minus));
            for i in 0..DOF {
                let central = (g_plus[i] - g_minus[i]) / (2.0 * step);
                assert!(
                    (stiffness[i][k] - central).abs() < 1e-6 * (1.0 + central.abs()),
                    "∂G_{}/∂Q_{}: {} vs {central}",
                    i + 1,
                    k + 1,
                    stiffness[i][k]
                );
            }
        }
    }
}

#[test]
fn linearisation_with_gravity_matches_the_numeric_reference() {
    let model = ModalModel::new(&Spec::from_toml_str(VERTICAL).unwrap()).unwrap();
    let arm = GeneratedModes2::arm(&model).unwrap();
    let matrices = arm.matrices.clone();
    let numeric = NumericModel::<{ GeneratedModes2::DOF }>::new(&model).unwrap();
    let mut rng = SplitMix64(13);
    let (q, qd) = rng.state();
    let point = OperatingPoint {
        q,
        qd,
        tau: [0.1, -0.05],
    };
    let jacobians = acceleration_jacobians(&arm, &point).unwrap();
    let reference = numeric
        .acceleration_jacobian_by_ad(&matrices, &point.q, &point.qd, &point.tau)
        .unwrap();
    let by_q = reference.columns(0, GeneratedModes2::DOF);
    let difference = (jacobians.by_q - by_q).norm() / by_q.norm();
    assert!(difference < 1e-9, "∂Q̈/∂Q differs by {difference:e}");
}
