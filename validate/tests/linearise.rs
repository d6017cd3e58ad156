//! The exact linearisation (`validate::linear::state_space`) against independent routes:
//! - `A`, `B` equal the forward-mode AD (num-dual) derivatives of the numeric energy-based
//!   model's `Q̈ = M⁻¹(B_τ τ − h − D Q̇ − K Q)` (`NumericModel::acceleration_jacobian_by_ad`: its
//!   `M`, `h` by quadrature + AD, the solve by nalgebra in dual numbers) to 1e-9 relative, at
//!   200 seeded states for 1, 2, 3 modes per link and every tip-load preset;
//! - `A`, `B` and the output rows `C`, `D` equal central differences of the generated
//!   closed form's `Q̈` and outputs to 1e-6;
//! - at rest the eigenvalues of `A` are the modal analysis' (hubs free) to 1e-10 plus four
//!   exact rigid zeros;
//! - the zero-order-hold `A_d`, `B_d` are exact for the double integrator and reproduce a
//!   fine RK4 step response of the continuous LTI model.
//!
//! Norm: per state, `‖X − X_ref‖_F / ‖X_ref‖_F` over the lower blocks `∂Q̈/∂(Q, Q̇, τ)`.

mod common;
use common::SplitMix64;
use model_spec::{ModalModel, Spec, TipLoadPreset};
use nalgebra::DMatrix;
use validate::dynamics::forward_dynamics;
use validate::linear::modal::{ComplexEigenvalue, HubCondition, ModalSystem};
use validate::linear::state_space::{
    acceleration_jacobians, linearise, state_matrices, state_matrices_into, AccelerationJacobians,
    OperatingPoint, Output, StateSpace,
};
use validate::model::numeric::NumericModel;
use validate::model::{Arm, Dynamics};
use validate::with_arm;

/// Every tip-load preset of `model_spec`.
const PRESETS: [TipLoadPreset; 2] = [TipLoadPreset::Physical, TipLoadPreset::AsPrinted];

fn model(modes: usize, preset: TipLoadPreset) -> ModalModel {
    let spec = Spec::paper()
        .with_modes_per_link(modes)
        .expect("1–3 modes")
        .with_tip_loads(preset);
    ModalModel::new(&spec).expect("the paper's spec has mode shapes")
}

/// A random operating point in the cross-check's range, with torques up to 0.5 N m.
fn random_point<const DOF: usize>(rng: &mut SplitMix64) -> OperatingPoint<DOF> {
    let (q, qd) = rng.state::<DOF>();
    OperatingPoint {
        q,
        qd,
        tau: [rng.symmetric(0.5), rng.symmetric(0.5)],
    }
}

/// `[∂Q̈/∂Q | ∂Q̈/∂Q̇ | ∂Q̈/∂τ]` as one `DOF × (2 DOF + 2)` matrix.
fn lower_blocks<const DOF: usize>(j: &AccelerationJacobians<DOF>) -> DMatrix<f64> {
    DMatrix::from_fn(DOF, 2 * DOF + 2, |i, k| {
        if k < DOF {
            j.by_q[(i, k)]
        } else if k < 2 * DOF {
            j.by_qd[(i, k - DOF)]
        } else {
            j.by_tau[(i, k - 2 * DOF)]
        }
    })
}

fn relative(actual: &DMatrix<f64>, reference: &DMatrix<f64>) -> f64 {
    (actual - reference).norm() / reference.norm()
}

#[test]
fn a_and_b_equal_the_num_dual_derivatives_of_the_numeric_models_acceleration() {
    const STATES: usize = 200;
    for modes in 1..=3 {
        for preset in PRESETS {
            let model = model(modes, preset);
            let worst = with_arm!(&model, DOF, |generated| {
                let numeric = NumericModel::<DOF>::new(&model).expect("DOF fits the model");
                let mut rng = SplitMix64(0x11ea_0000 + modes as u64);
                let mut worst = 0.0_f64;
                for _ in 0..STATES {
                    let point = random_point::<DOF>(&mut rng);
                    let exact =
                        acceleration_jacobians(&generated, &point).expect("the point is regular");
                    let reference = numeric
                        .acceleration_jacobian_by_ad(
                            &generated.matrices,
                            &point.q,
                            &point.qd,
                            &point.tau,
                        )
                        .expect("M is positive definite");
                    worst = worst.max(relative(&lower_blocks(&exact), &reference));
                }
                worst
            })
            .expect("1–3 modes have generated code");
            println!("{modes} mode(s), {preset:?}: worst relative difference {worst:.2e}");
            assert!(worst <= 1e-9, "{modes} mode(s), {preset:?}: {worst:e}");
        }
    }
}

/// Central difference of `f` in each of the `n` directions of `x` (step `h · max(1, |x_k|)`).
fn central_differences(
    x: &[f64],
    relative_step: f64,
    f: impl Fn(&[f64]) -> Vec<f64>,
) -> DMatrix<f64> {
    let rows = f(x).len();
    let mut jacobian = DMatrix::zeros(rows, x.len());
    for k in 0..x.len() {
        let h = relative_step * x[k].abs().max(1.0);
        let (mut plus, mut minus) = (x.to_vec(), x.to_vec());
        plus[k] += h;
        minus[k] -= h;
        let (fp, fm) = (f(&plus), f(&minus));
        for i in 0..rows {
            jacobian[(i, k)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    jacobian
}

/// `(Q, Q̇, τ)` from one flat vector.
fn split<const DOF: usize>(x: &[f64]) -> OperatingPoint<DOF> {
    OperatingPoint {
        q: std::array::from_fn(|k| x[k]),
        qd: std::array::from_fn(|k| x[DOF + k]),
        tau: [x[2 * DOF], x[2 * DOF + 1]],
    }
}

fn flat<const DOF: usize>(point: &OperatingPoint<DOF>) -> Vec<f64> {
    point
        .q
        .iter()
        .chain(&point.qd)
        .chain(&point.tau)
        .copied()
        .collect()
}

/// Every output of the model at a point, the nonlinear way: `Q̈` by the forward dynamics,
/// tip kinematics and normals from the `Dynamics` trait.
fn nonlinear_outputs<const DOF: usize, B: Dynamics<DOF>>(
    arm: &Arm<B, DOF>,
    model: &ModalModel,
    point: &OperatingPoint<DOF>,
) -> Vec<f64> {
    let force = arm.matrices.generalised_force(point.tau);
    let qdd = forward_dynamics(arm, (&point.q, &point.qd), &force, 0.0)
        .expect("regular point")
        .qdd;
    let tips = arm.dynamics.tip_positions(&point.q);
    let accelerations = arm.dynamics.tip_accelerations(&point.q, &point.qd, &qdd);
    let normals = arm.dynamics.link_normals(&point.q);
    let n = model.modes_per_link();
    Output::all(2, n)
        .iter()
        .map(|output| match *output {
            Output::JointAngle { joint } => point.q[joint],
            Output::ModalCoordinate { link, mode } => point.q[2 + link * n + mode],
            Output::TipDeflection { link } => model.constants[link]
                .phi_tip
                .iter()
                .enumerate()
                .map(|(mode, phi)| phi * point.q[2 + link * n + mode])
                .sum(),
            Output::EndPoint { point: p, axis } => tips[p][axis],
            Output::TransverseAcceleration { link } => {
                normals[link][0] * accelerations[link][0]
                    + normals[link][1] * accelerations[link][1]
            }
        })
        .collect()
}

#[test]
fn a_b_c_d_equal_central_differences_of_the_generated_closed_form() {
    const STATES: usize = 50;
    for modes in 1..=3 {
        for preset in PRESETS {
            let model = model(modes, preset);
            let (worst_ab, worst_cd) = with_arm!(&model, DOF, |generated| {
                let mut rng = SplitMix64(0xcd00 + modes as u64);
                let (mut worst_ab, mut worst_cd) = (0.0_f64, 0.0_f64);
                for _ in 0..STATES {
                    let point = random_point::<DOF>(&mut rng);
                    let system = linearise(&generated, &model, &point, &Output::all(2, modes))
                        .expect("regular point");
                    let outputs =
                        |x: &[f64]| nonlinear_outputs(&generated, &model, &split::<DOF>(x));
                    let acceleration = |x: &[f64]| {
                        let p = split::<DOF>(x);
                        let force = generated.matrices.generalised_force(p.tau);
                        forward_dynamics(&generated, (&p.q, &p.qd), &force, 0.0)
                            .expect("regular point")
                            .qdd
                            .to_vec()
                    };
                    let x = flat(&point);
                    let fd_lower = central_differences(&x, 1e-6, acceleration);
                    let exact = acceleration_jacobians(&generated, &point).expect("regular point");
                    worst_ab = worst_ab.max(relative(&lower_blocks(&exact), &fd_lower));
                    let fd_outputs = central_differences(&x, 1e-6, outputs);
                    let mut cd = DMatrix::zeros(system.c.nrows(), 2 * DOF + 2);
                    cd.view_mut((0, 0), (system.c.nrows(), 2 * DOF))
                        .copy_from(&system.c);
                    cd.view_mut((0, 2 * DOF), (system.c.nrows(), 2))
                        .copy_from(&system.d);
                    worst_cd = worst_cd.max(relative(&cd, &fd_outputs));
                }
                (worst_ab, worst_cd)
            })
            .expect("1–3 modes have generated code");
            println!(
                "{modes} mode(s), {preset:?}: A, B vs central differences {worst_ab:.2e}, \
                 C, D {worst_cd:.2e}"
            );
            assert!(worst_ab <= 1e-6, "A, B: {worst_ab:e}");
            assert!(worst_cd <= 1e-6, "C, D: {worst_cd:e}");
        }
    }
}

/// At rest with free hubs the columns of `A` for θ1, θ2 and their rates are exactly zero once
/// the hub angles are removed (`K`, `D` have no rigid columns, `h` and its derivatives vanish
/// with `Q̇` and `Q̈`), so `A` has exactly four zero eigenvalues in two 2 × 2 Jordan blocks.
/// An eigensolver run on the full `A` perturbs the other eigenvalues through those blocks:
/// measured worst 3.9e-10 relative for 3 modes per link (as printed), six times the
/// round-off scale `ε ‖A‖_F / |λ_min|` = 6.8e-11 of the flexible eigenvalues. So
/// `StateSpace::eigenvalues` removes the exactly zero columns first, as the modal analysis
/// eliminates the hub angles by a Schur complement; what is left is the same flexible
/// problem by two computations (`(M⁻¹)_ff` from one Cholesky solve of the full `M`, against
/// `M_ff − M_fr M_rr⁻¹ M_rf` inverted), which agree within that round-off scale (measured
/// worst 3.9e-11 for 3 modes per link, 7.3e-12 for 2): 1e-10 relative.
#[test]
fn at_rest_the_eigenvalues_of_a_are_the_modal_analysis_plus_four_exact_rigid_zeros() {
    for modes in 1..=3 {
        for preset in PRESETS {
            let model = model(modes, preset);
            let (system, damped, overdamped) = with_arm!(&model, DOF, |generated| {
                let system = linearise(
                    &generated,
                    &model,
                    &OperatingPoint::<DOF>::rest(),
                    &Output::DEFAULT,
                )
                .expect("rest is regular");
                let modal = ModalSystem::of_arm(&generated, &[0.0; DOF]);
                let (damped, overdamped) = modal
                    .damped_modes(HubCondition::Free)
                    .expect("modal analysis");
                (system, damped, overdamped)
            })
            .expect("1–3 modes have generated code");
            let eigenvalues = system.eigenvalues().expect("eigenvalues");
            let (rigid, flexible): (Vec<&ComplexEigenvalue>, Vec<&ComplexEigenvalue>) =
                eigenvalues.iter().partition(|l| l.re == 0.0 && l.im == 0.0);
            assert_eq!(
                rigid.len(),
                4,
                "{modes} mode(s), {preset:?}: {eigenvalues:?}"
            );
            let mut expected: Vec<(f64, f64)> = damped
                .iter()
                .flat_map(|m| {
                    [
                        (m.eigenvalue.re, m.eigenvalue.im),
                        (m.eigenvalue.re, -m.eigenvalue.im),
                    ]
                })
                .chain(overdamped.iter().map(|&r| (r, 0.0)))
                .collect();
            assert_eq!(expected.len(), flexible.len());
            let mut worst = 0.0_f64;
            for lambda in &flexible {
                let (index, distance) = expected
                    .iter()
                    .enumerate()
                    .map(|(i, &(re, im))| (i, (lambda.re - re).hypot(lambda.im - im)))
                    .min_by(|a, b| a.1.total_cmp(&b.1))
                    .expect("one left");
                worst = worst.max(distance / lambda.modulus());
                expected.swap_remove(index);
            }
            println!("{modes} mode(s), {preset:?}: eigenvalues vs modal analysis {worst:.2e}");
            assert!(worst <= 1e-10, "{modes} mode(s), {preset:?}: {worst:e}");
        }
    }
}

/// A state-space model with given `A`, `B` and no outputs.
fn bare(a: DMatrix<f64>, b: DMatrix<f64>) -> StateSpace {
    let n = a.nrows();
    StateSpace {
        state: (0..n).map(|i| format!("x{i}")).collect(),
        inputs: (0..b.ncols()).map(|i| format!("u{i}")).collect(),
        outputs: Vec::new(),
        c: DMatrix::zeros(0, n),
        d: DMatrix::zeros(0, b.ncols()),
        a,
        b,
    }
}

#[test]
fn zero_order_hold_of_the_double_integrator_is_exact() {
    let system = bare(
        DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]),
        DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
    );
    for h in [1e-3, 0.1, 2.5] {
        let discrete = system.discretise(h).expect("positive step");
        let a = DMatrix::from_row_slice(2, 2, &[1.0, h, 0.0, 1.0]);
        let b = DMatrix::from_row_slice(2, 1, &[h * h / 2.0, h]);
        assert!(
            (&discrete.a - &a).norm() <= 1e-15 * a.norm(),
            "A_d {}",
            discrete.a
        );
        assert!(
            (&discrete.b - &b).norm() <= 1e-15 * b.norm(),
            "B_d {}",
            discrete.b
        );
    }
}

#[test]
fn zero_order_hold_reproduces_a_fine_rk4_step_response_of_the_lti_model() {
    let model = model(2, TipLoadPreset::Physical);
    let system = with_arm!(&model, DOF, |generated| {
        linearise(
            &generated,
            &model,
            &OperatingPoint::<DOF>::rest(),
            &Output::DEFAULT,
        )
        .expect("rest is regular")
    })
    .expect("2 modes have generated code");
    let step = 1e-3;
    let discrete = system.discretise(step).expect("positive step");
    let u = DMatrix::from_row_slice(2, 1, &[0.2, -0.1]);
    // The continuous LTI model ẋ = A x + B u under the held step, RK4 at step/200.
    let substeps = 200;
    let h = step / substeps as f64;
    let rate = |x: &DMatrix<f64>| &system.a * x + &system.b * &u;
    let mut x_rk4 = DMatrix::zeros(system.a.nrows(), 1);
    let mut x_zoh = x_rk4.clone();
    let mut worst = 0.0_f64;
    for _ in 0..200 {
        for _ in 0..substeps {
            let k1 = rate(&x_rk4);
            let k2 = rate(&(&x_rk4 + &k1 * (h / 2.0)));
            let k3 = rate(&(&x_rk4 + &k2 * (h / 2.0)));
            let k4 = rate(&(&x_rk4 + &k3 * h));
            x_rk4 += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        }
        x_zoh = &discrete.a * &x_zoh + &discrete.b * &u;
        worst = worst.max((&x_zoh - &x_rk4).norm() / x_rk4.norm());
    }
    println!("ZOH vs RK4 over 0.2 s: {worst:.2e}");
    assert!(worst <= 1e-9, "{worst:e}");
}

#[test]
fn state_matrices_into_reused_buffers_equals_state_matrices() {
    let model = model(2, TipLoadPreset::Physical);
    with_arm!(&model, DOF, |arm| {
        let mut rng = SplitMix64(0x1a7e);
        // Buffers of the wrong shape, then reused ones full of the previous point's values.
        let (mut a, mut b) = (DMatrix::from_element(3, 5, f64::NAN), DMatrix::zeros(1, 1));
        for _ in 0..5 {
            let point = random_point::<DOF>(&mut rng);
            state_matrices_into(&arm, &point, (&mut a, &mut b)).expect("regular point");
            let (a_new, b_new) = state_matrices(&arm, &point).expect("regular point");
            assert_eq!((a.shape(), b.shape()), ((2 * DOF, 2 * DOF), (2 * DOF, 2)));
            assert!(a
                .iter()
                .zip(a_new.iter())
                .all(|(x, y)| x.to_bits() == y.to_bits()));
            assert!(b
                .iter()
                .zip(b_new.iter())
                .all(|(x, y)| x.to_bits() == y.to_bits()));
        }
    })
    .expect("the 2-mode module fits");
}

#[test]
fn bad_points_and_steps_give_errors_naming_them() {
    let model = model(1, TipLoadPreset::Physical);
    with_arm!(&model, DOF, |generated| {
        let mut point = OperatingPoint::<DOF>::rest();
        point.qd[2] = f64::NAN;
        let error = acceleration_jacobians(&generated, &point).expect_err("NaN");
        assert_eq!(error.to_string(), "Q̇ entry 3 is not finite (NaN)");
    })
    .expect("1 mode has generated code");
    assert_eq!(Output::defaults(2), Output::DEFAULT);
    let error = Output::parse("a3", 2, 2).expect_err("no a3");
    assert!(error
        .to_string()
        .starts_with("unknown output `a3` (known: theta1, theta2, q11"));
    let system = bare(DMatrix::zeros(1, 1), DMatrix::zeros(1, 1));
    for step in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        assert!(system.discretise(step).is_err(), "step {step}");
    }
}

#[test]
fn the_numeric_models_linearisation_by_automatic_differentiation_equals_the_closed_forms() {
    // Every output row, at seeded states, with gravity (whose stiffness both routes carry):
    // the route of the chains without a generated module, checked where both exist.
    const STATES: usize = 20;
    for modes in 1..=3 {
        let spec = Spec::paper()
            .with_modes_per_link(modes)
            .expect("1–3 modes")
            .with_gravity(model_spec::GravitySpec {
                acceleration: 9.81,
                direction: [0.3, -1.0],
            })
            .expect("gravity");
        let model = ModalModel::new(&spec).expect("modal model");
        let worst = with_arm!(&model, DOF, |generated| {
            let numeric = NumericModel::<DOF>::arm(&model).expect("DOF fits the model");
            let outputs = Output::all(2, modes);
            let mut rng = SplitMix64(0x00ad_0000 + modes as u64);
            let mut worst = 0.0_f64;
            for _ in 0..STATES {
                let point = random_point::<DOF>(&mut rng);
                let exact = linearise(&generated, &model, &point, &outputs).expect("regular");
                let by_ad = linearise(&numeric, &model, &point, &outputs).expect("regular");
                assert_eq!((&by_ad.state, &by_ad.inputs), (&exact.state, &exact.inputs));
                for (ad, closed) in [
                    (&by_ad.a, &exact.a),
                    (&by_ad.b, &exact.b),
                    (&by_ad.c, &exact.c),
                    (&by_ad.d, &exact.d),
                ] {
                    worst = worst.max(relative(ad, closed));
                }
            }
            worst
        })
        .expect("1–3 modes have generated code");
        println!("{modes} mode(s): worst relative difference {worst:.2e}");
        assert!(worst <= 1e-9, "{modes} mode(s): {worst:e}");
    }
}

#[test]
fn a_chains_linearisation_at_rest_has_the_frequencies_of_its_modal_analysis() {
    // One, three and four links: the eigenvalues of A (hubs free, the rigid zeros deflated)
    // against the chain's modal analysis, two routes from the numeric model's M at rest.
    let one = Spec::from_toml_str(include_str!("../../model_spec/specs/one_link.toml")).unwrap();
    let three =
        Spec::from_toml_str(include_str!("../../model_spec/specs/three_links.toml")).unwrap();
    for spec in [one, three, common::four_links([1.0; 4])] {
        let links = spec.links.len();
        let model = ModalModel::new(&spec).expect("modal model");
        let modal = validate::linear::modal_report::chain_modal(&model, &vec![0.0; links - 1])
            .expect("modal analysis");
        let eigenvalues = validate::with_numeric_chain!(&model, DOF, LINKS, |arm| {
            let outputs = Output::all(LINKS, model.modes_per_link());
            let system = linearise(
                &arm,
                &model,
                &OperatingPoint::<DOF, LINKS>::rest(),
                &outputs,
            )
            .expect("regular");
            assert_eq!(system.b.ncols(), LINKS);
            assert_eq!(system.inputs.last(), Some(&format!("tau{LINKS}")));
            system.eigenvalues().expect("eigenvalues")
        })
        .expect("a listed chain");
        let mut damped_hz: Vec<f64> = eigenvalues
            .iter()
            .filter(|lambda| lambda.im > 0.0)
            .map(|lambda| lambda.im / (2.0 * std::f64::consts::PI))
            .collect();
        damped_hz.sort_by(f64::total_cmp);
        assert_eq!(
            damped_hz.len(),
            modal.hubs_free.damped_hz.len(),
            "{links} links"
        );
        for (state_space, analysed) in damped_hz.iter().zip(&modal.hubs_free.damped_hz) {
            assert!(
                (state_space - analysed).abs() <= 1e-8 * analysed,
                "{links} links: {state_space} Hz from A, {analysed} Hz from the modal analysis"
            );
        }
    }
}
