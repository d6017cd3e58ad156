//! Claims about the numeric energy-based reference model (`validate::model::numeric`) that need no
//! generated code: its `M` is the Hessian of its `T`, its `U` is `½ qᵀ K q` with `model_spec`'s
//! `K`, its rigid limit is the textbook two-link arm, `h` satisfies the power identity, the tip
//! kinematics are those of MODEL.md, and the quadrature has converged.
#![allow(
    clippy::needless_range_loop,
    reason = "index loops mirror the index notation of the formulas they check"
)]

mod common;
use common::SplitMix64;
use model_spec::{ModalModel, Spec, TipLoadPreset};
use validate::model::generated::BackendError;
use validate::model::numeric::NumericModel;
use validate::model::{Dynamics, ModelMatrices};

/// The paper's arm with `modes` modes per link, the given tip-load preset, a 0.1 kg payload
/// and a nonzero payload inertia (so that every term of `T` is exercised).
fn modal_model(modes: usize, preset: TipLoadPreset) -> ModalModel {
    let mut spec = Spec::paper()
        .with_modes_per_link(modes)
        .and_then(|spec| spec.with_payload_mass(0.1))
        .expect("the paper's spec accepts the generated mode counts and a 0.1 kg payload");
    spec.tip_loads = preset;
    spec.payload.inertia = 2e-4;
    ModalModel::new(&spec).expect("the paper's spec has mode shapes")
}

fn numeric<const DOF: usize>(model: &ModalModel) -> NumericModel<DOF> {
    NumericModel::<DOF>::new(model).expect("DOF matches the modes per link")
}

fn quadratic_form<const DOF: usize>(m: &[[f64; DOF]; DOF], x: &[f64; DOF], y: &[f64; DOF]) -> f64 {
    (0..DOF)
        .map(|a| (0..DOF).map(|b| x[a] * m[a][b] * y[b]).sum::<f64>())
        .sum()
}

/// Runs `check` for every tip-load preset and the mode count of every generated module
/// (`generated::MODULES`, whose `DOF` constants [`with_dof!`] dispatches on); each check asserts its
/// claim state by state and returns the worst discrepancy it saw, which is printed
/// (`--nocapture`) under `claim`.
fn for_each_model(claim: &str, check: impl Fn(&ModalModel) -> f64) {
    let mut worst = 0.0_f64;
    for preset in TipLoadPreset::ALL {
        for modes in generated::MODULES {
            worst = worst.max(check(&modal_model(modes, preset)));
        }
    }
    eprintln!("{claim}: worst {worst:.2e}");
}

/// Runs `$body` with the const `DOF` of the model's modes per link (a generated module's
/// count: `generated::with_module!` picks the module whose `DOF` it is).
macro_rules! with_dof {
    ($model:expr, $dof:ident => $body:expr) => {
        generated::with_module!($model.modes_per_link(), module => {
            const $dof: usize = module::DOF;
            $body
        })
        .expect("test models have the mode count of a generated module")
    };
}

fn check_mass_matrix_spd<const DOF: usize>(model: &ModalModel) -> f64 {
    let arm = numeric::<DOF>(model);
    let mut rng = SplitMix64(0x5eed_0001);
    let mut worst = 0.0_f64;
    for _ in 0..50 {
        let (q, _) = rng.state::<DOF>();
        let m = arm.mass_matrix(&q);
        let scale = m.iter().flatten().fold(0.0_f64, |s, x| s.max(x.abs()));
        for a in 0..DOF {
            for b in 0..DOF {
                worst = worst.max((m[a][b] - m[b][a]).abs() / scale);
                assert!(
                    (m[a][b] - m[b][a]).abs() <= 1e-14 * scale,
                    "M[{a}][{b}] = {} vs M[{b}][{a}] = {}",
                    m[a][b],
                    m[b][a]
                );
            }
        }
        let matrix = nalgebra::DMatrix::<f64>::from_fn(DOF, DOF, |a, b| m[a][b]);
        let eigen = matrix.symmetric_eigen();
        let smallest = eigen.eigenvalues.min();
        assert!(smallest > 0.0, "M has eigenvalue {smallest} at {q:?}");
    }
    worst
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_at_random_states() {
    for_each_model(
        "M asymmetry |M_ab − M_ba| / max|M|",
        |model| with_dof!(model, DOF => check_mass_matrix_spd::<DOF>(model)),
    );
}

fn check_kinetic_energy_quadratic_form<const DOF: usize>(model: &ModalModel) -> f64 {
    let arm = numeric::<DOF>(model);
    let mut rng = SplitMix64(0x5eed_0002);
    let mut worst = 0.0_f64;
    for _ in 0..50 {
        let (q, qd) = rng.state::<DOF>();
        let energy = arm.kinetic_energy(&q, &qd);
        let form = 0.5 * quadratic_form(&arm.mass_matrix(&q), &qd, &qd);
        let relative = (energy - form).abs() / energy.abs();
        worst = worst.max(relative);
        assert!(
            relative <= 1e-12,
            "T = {energy}, ½Q̇ᵀMQ̇ = {form}, rel {relative:e}"
        );
    }
    worst
}

#[test]
fn kinetic_energy_equals_half_qdot_mass_matrix_qdot() {
    for_each_model(
        "|T − ½Q̇ᵀMQ̇| / T",
        |model| with_dof!(model, DOF => check_kinetic_energy_quadratic_form::<DOF>(model)),
    );
}

fn check_strain_energy<const DOF: usize>(model: &ModalModel) -> f64 {
    let arm = numeric::<DOF>(model);
    let matrices = ModelMatrices::<DOF>::from_modal(model).expect("DOF matches");
    let mut rng = SplitMix64(0x5eed_0003);
    let mut worst = 0.0_f64;
    for _ in 0..50 {
        let (q, _) = rng.state::<DOF>();
        let energy = arm.potential_energy(&q);
        let form = 0.5 * quadratic_form(matrices.stiffness(), &q, &q);
        let relative = (energy - form).abs() / energy.abs();
        worst = worst.max(relative);
        assert!(
            relative <= 1e-12,
            "U = {energy}, ½qᵀKq = {form}, rel {relative:e}"
        );
    }
    worst
}

#[test]
fn strain_energy_equals_half_q_stiffness_q_with_model_spec_constants() {
    for_each_model(
        "|U − ½qᵀKq| / U",
        |model| with_dof!(model, DOF => check_strain_energy::<DOF>(model)),
    );
}

/// The textbook rigid two-link arm: uniform rods `m_i`, `l_i`; hub inertia `J_h1`; at joint 2
/// a point mass `M_h2` and the hub inertia `J_h2` turning with link 2; at the tip a point mass
/// `M_p` and inertia `J_p`. Returns `M(θ2)` and `∂M/∂θ2`.
fn textbook_rigid_mass_matrix(model: &ModalModel, theta2: f64) -> ([[f64; 2]; 2], [[f64; 2]; 2]) {
    let spec = &model.spec;
    let [l1, l2] = [spec.links[0].length, spec.links[1].length];
    let [m1, m2] = [spec.links[0].rho * l1, spec.links[1].rho * l2];
    let [j_h1, j_h2] = [spec.hub.inertia[0], spec.hub.inertia[1]];
    let (m_h2, m_p, j_p) = (
        spec.hub.motor_mass[0],
        spec.payload.mass,
        spec.payload.inertia,
    );
    // Link 2, hub 2 and payload about joint 2.
    let distal = j_h2 + m2 * l2 * l2 / 3.0 + m_p * l2 * l2 + j_p;
    // First moment of link 2 plus payload about joint 2, times l1.
    let coupling = (m2 * l2 / 2.0 + m_p * l2) * l1;
    let (sin2, cos2) = theta2.sin_cos();
    let m11 =
        j_h1 + m1 * l1 * l1 / 3.0 + (m_h2 + m2 + m_p) * l1 * l1 + distal + 2.0 * coupling * cos2;
    let m12 = distal + coupling * cos2;
    let mass = [[m11, m12], [m12, distal]];
    let d_mass = [
        [-2.0 * coupling * sin2, -coupling * sin2],
        [-coupling * sin2, 0.0],
    ];
    (mass, d_mass)
}

fn check_rigid_limit<const DOF: usize>(model: &ModalModel) -> f64 {
    let arm = numeric::<DOF>(model);
    let mut rng = SplitMix64(0x5eed_0004);
    let mut worst = 0.0_f64;
    for _ in 0..50 {
        let (mut q, mut qd) = rng.state::<DOF>();
        q[2..].fill(0.0);
        qd[2..].fill(0.0);
        let (rigid_mass, d_mass_d_theta2) = textbook_rigid_mass_matrix(model, q[1]);
        let m = arm.mass_matrix(&q);
        for a in 0..2 {
            for b in 0..2 {
                let relative = (m[a][b] - rigid_mass[a][b]).abs() / rigid_mass[0][0];
                worst = worst.max(relative);
                assert!(
                    relative <= 1e-12,
                    "M[{a}][{b}]: {} vs {}",
                    m[a][b],
                    rigid_mass[a][b]
                );
            }
        }
        // f_k = Σ_ij Γ_kij θ̇_i θ̇_j, Γ_kij = ½(∂M_ki/∂θ_j + ∂M_kj/∂θ_i − ∂M_ij/∂θ_k);
        // only θ2 enters M.
        let derivative = |row: usize, col: usize, wrt: usize| {
            if wrt == 1 {
                d_mass_d_theta2[row][col]
            } else {
                0.0
            }
        };
        let (f, g) = arm.rigid_and_coupling_terms(&q, &qd);
        let scale = rigid_mass[0][0] * (qd[0] * qd[0] + qd[1] * qd[1]);
        for k in 0..2 {
            let mut christoffel = 0.0;
            for i in 0..2 {
                for j in 0..2 {
                    let gamma =
                        0.5 * (derivative(k, i, j) + derivative(k, j, i) - derivative(i, j, k));
                    christoffel += gamma * qd[i] * qd[j];
                }
            }
            worst = worst.max((f[k] - christoffel).abs() / scale);
            assert!(
                (f[k] - christoffel).abs() <= 1e-12 * scale,
                "f[{k}] = {} vs textbook {christoffel}",
                f[k]
            );
        }
        // At q = q̇ = 0, h is f by definition, so g vanishes.
        assert!(g.iter().all(|&x| x.abs() <= 1e-12 * scale), "g = {g:?}");
    }
    worst
}

#[test]
fn rigid_limit_mass_matrix_and_rigid_terms_equal_the_textbook_two_link_arm() {
    for_each_model(
        "rigid limit vs textbook (M rel. to M11, f rel. to M11 |θ̇|²)",
        |model| with_dof!(model, DOF => check_rigid_limit::<DOF>(model)),
    );
}

fn check_modal_blocks_at_zero_deflection<const DOF: usize>(model: &ModalModel) -> f64 {
    let arm = numeric::<DOF>(model);
    let spec = &model.spec;
    let n = model.modes_per_link();
    let l2 = spec.links[1].length;
    let m2 = spec.links[1].rho * l2;
    let (m_p, j_p) = (spec.payload.mass, spec.payload.inertia);
    // The body beyond joint 2 (motor 2, link 2, payload) carried rigidly by link 1's tip:
    // its mass, first moment and inertia about joint 2.
    let distal_mass = spec.hub.motor_mass[0] + m2 + m_p;
    let distal_first_moment = m2 * l2 / 2.0 + m_p * l2;
    let distal_inertia = spec.hub.inertia[1] + m2 * l2 * l2 / 3.0 + m_p * l2 * l2 + j_p;
    let tip =
        |link: usize, j: usize| model.links[link].modes[j].derivatives(spec.links[link].length);
    let mut rng = SplitMix64(0x5eed_000a);
    let mut worst = 0.0_f64;
    for _ in 0..20 {
        let (mut q, _) = rng.state::<DOF>();
        q[2..].fill(0.0);
        let m = arm.mass_matrix(&q);
        let cos2 = q[1].cos();
        for j in 0..n {
            for k in 0..n {
                let ([phi_j, dphi_j, ..], [phi_k, dphi_k, ..]) = (tip(0, j), tip(0, k));
                // |ṗ_2 + ω × x e_x2|² with ṗ_2 = φ(l_1) q̇ along T_1 e_y, ω = φ'(l_1) q̇.
                let link1 = model.constants[0].modal_mass[j][k]
                    + distal_mass * phi_j * phi_k
                    + distal_first_moment * cos2 * (phi_j * dphi_k + dphi_j * phi_k)
                    + distal_inertia * dphi_j * dphi_k;
                let ([phi_j, dphi_j, ..], [phi_k, dphi_k, ..]) = (tip(1, j), tip(1, k));
                let link2 = model.constants[1].modal_mass[j][k]
                    + m_p * phi_j * phi_k
                    + j_p * dphi_j * dphi_k;
                let (a, b) = (2 + j, 2 + k);
                worst = worst.max((m[a][b] - link1).abs() / link1.abs().max(m2));
                assert!(
                    (m[a][b] - link1).abs() <= 1e-12 * link1.abs().max(m2),
                    "link 1 block [{j}][{k}]: {} vs {link1}",
                    m[a][b]
                );
                let (a, b) = (2 + n + j, 2 + n + k);
                worst = worst.max((m[a][b] - link2).abs() / link2.abs().max(m2));
                assert!(
                    (m[a][b] - link2).abs() <= 1e-12 * link2.abs().max(m2),
                    "link 2 block [{j}][{k}]: {} vs {link2}",
                    m[a][b]
                );
            }
        }
    }
    worst
}

#[test]
fn modal_blocks_at_zero_deflection_are_the_link_plus_the_body_it_carries() {
    for_each_model(
        "modal blocks at q = 0 vs carried-body formula",
        |model| with_dof!(model, DOF => check_modal_blocks_at_zero_deflection::<DOF>(model)),
    );
}

#[test]
fn physical_preset_modes_are_mass_normalised_in_the_numeric_mass_matrix() {
    // With the physical tip loads the mode shapes carry exactly the body beyond each link's
    // tip, so at zero deflection and θ2 = ±π/2 (where link 2's first moment does not couple
    // to link 1's tip translation) the modal blocks of M are m_i I (MODEL.md normalisation).
    let mut worst = 0.0_f64;
    for modes in generated::MODULES {
        let model = modal_model(modes, TipLoadPreset::Physical);
        let masses = [0, 1].map(|link| model.spec.links[link].rho * model.spec.links[link].length);
        for theta2 in [std::f64::consts::FRAC_PI_2, -std::f64::consts::FRAC_PI_2] {
            let block = with_dof!(model, DOF => {
                let mut q = [0.0; DOF];
                q[0] = 0.4;
                q[1] = theta2;
                let m = numeric::<DOF>(&model).mass_matrix(&q);
                let n = modes;
                (0..2)
                    .flat_map(|link| {
                        (0..n).flat_map(move |j| (0..n).map(move |k| (link, j, k)))
                    })
                    .map(|(link, j, k)| {
                        let offset = 2 + link * n;
                        (link, j, k, m[offset + j][offset + k])
                    })
                    .collect::<Vec<_>>()
            });
            for (link, j, k, value) in block {
                let expected = if j == k { masses[link] } else { 0.0 };
                let error = (value - expected).abs() / masses[link];
                worst = worst.max(error);
                assert!(
                    error <= 1e-12,
                    "{modes} modes, θ2 = {theta2}: link {link} block [{j}][{k}] = {value}, expected {expected}"
                );
            }
        }
    }
    eprintln!("physical-preset modal blocks vs m_i I: worst {worst:.2e}");
}

/// `Ṁ = d/ds M(Q + s Q̇)` at `s = 0` by the eighth-order central difference.
fn mass_matrix_rate_by_finite_difference<const DOF: usize>(
    arm: &NumericModel<DOF>,
    q: &[f64; DOF],
    qd: &[f64; DOF],
) -> [[f64; DOF]; DOF] {
    const COEFFICIENTS: [f64; 4] = [4.0 / 5.0, -1.0 / 5.0, 4.0 / 105.0, -1.0 / 280.0];
    // |s Q̇|∞ = 0.01: truncation (0.01)^8 ≈ 1e-16, rounding ≈ 1e-16 / 0.01.
    let step = 0.01 / qd.iter().fold(0.0_f64, |s, x| s.max(x.abs()));
    let mut rate = [[0.0; DOF]; DOF];
    for (index, coefficient) in COEFFICIENTS.iter().enumerate() {
        let offset = (index + 1) as f64 * step;
        let forward = arm.mass_matrix(&std::array::from_fn(|k| q[k] + offset * qd[k]));
        let backward = arm.mass_matrix(&std::array::from_fn(|k| q[k] - offset * qd[k]));
        for a in 0..DOF {
            for b in 0..DOF {
                rate[a][b] += coefficient * (forward[a][b] - backward[a][b]) / step;
            }
        }
    }
    rate
}

fn check_power_identity<const DOF: usize>(model: &ModalModel) -> f64 {
    let arm = numeric::<DOF>(model);
    let mut rng = SplitMix64(0x5eed_0005);
    let mut worst = 0.0_f64;
    for _ in 0..30 {
        let (q, qd) = rng.state::<DOF>();
        let (f, g) = arm.rigid_and_coupling_terms(&q, &qd);
        let power: f64 = (0..DOF).map(|k| qd[k] * (f[k] + g[k])).sum();
        let rate = mass_matrix_rate_by_finite_difference(&arm, &q, &qd);
        let half_form = 0.5 * quadratic_form(&rate, &qd, &qd);
        // Scale: |Q̇|² times the size of Ṁ; the difference quotient is good to ~1e-13 of it.
        let rate_norm = rate.iter().flatten().map(|x| x * x).sum::<f64>().sqrt();
        let scale = rate_norm * qd.iter().map(|x| x * x).sum::<f64>();
        worst = worst.max((power - half_form).abs() / scale);
        assert!(
            (power - half_form).abs() <= 1e-10 * scale,
            "Q̇ᵀh = {power}, ½Q̇ᵀṀQ̇ = {half_form}, scale {scale}"
        );
    }
    worst
}

#[test]
fn power_of_the_bias_equals_half_qdot_mdot_qdot() {
    for_each_model(
        "|Q̇ᵀh − ½Q̇ᵀṀQ̇| / (‖Ṁ‖_F |Q̇|²)",
        |model| with_dof!(model, DOF => check_power_identity::<DOF>(model)),
    );
}

fn check_bias_by_finite_differences<const DOF: usize>(model: &ModalModel) -> f64 {
    let arm = numeric::<DOF>(model);
    let mut rng = SplitMix64(0x5eed_0009);
    let mut worst = 0.0_f64;
    for _ in 0..20 {
        let (q, qd) = rng.state::<DOF>();
        let (f, g) = arm.rigid_and_coupling_terms(&q, &qd);
        let h: [f64; DOF] = std::array::from_fn(|k| f[k] + g[k]);
        // Ṁ Q̇ from the difference quotient of M, ∂T/∂Q_k by the eighth-order central
        // difference of T in Q_k: both independent of the automatic differentiation.
        let rate = mass_matrix_rate_by_finite_difference(&arm, &q, &qd);
        const COEFFICIENTS: [f64; 4] = [4.0 / 5.0, -1.0 / 5.0, 4.0 / 105.0, -1.0 / 280.0];
        let step = 1e-2;
        let by_difference: [f64; DOF] = std::array::from_fn(|a| {
            let mdot_qd: f64 = (0..DOF).map(|b| rate[a][b] * qd[b]).sum();
            let mut gradient = 0.0;
            for (index, coefficient) in COEFFICIENTS.iter().enumerate() {
                let offset = (index + 1) as f64 * step;
                let mut forward = q;
                let mut backward = q;
                forward[a] += offset;
                backward[a] -= offset;
                gradient += coefficient
                    * (arm.kinetic_energy(&forward, &qd) - arm.kinetic_energy(&backward, &qd))
                    / step;
            }
            mdot_qd - gradient
        });
        let relative = relative_difference(&h, &by_difference);
        worst = worst.max(relative);
        assert!(
            relative <= 1e-9,
            "h = {h:?} vs {by_difference:?}: rel {relative:e}"
        );
    }
    worst
}

#[test]
fn bias_equals_finite_difference_lagrange_terms() {
    for_each_model(
        "‖h − h_FD‖ / ‖h_FD‖",
        |model| with_dof!(model, DOF => check_bias_by_finite_differences::<DOF>(model)),
    );
}

fn check_rigid_forward_kinematics<const DOF: usize>(model: &ModalModel) -> f64 {
    let arm = numeric::<DOF>(model);
    let [l1, l2] = [model.spec.links[0].length, model.spec.links[1].length];
    let mut rng = SplitMix64(0x5eed_0006);
    let mut worst = 0.0_f64;
    for _ in 0..50 {
        let (mut q, _) = rng.state::<DOF>();
        q[2..].fill(0.0);
        let (theta1, theta12) = (q[0], q[0] + q[1]);
        let joint2 = [l1 * theta1.cos(), l1 * theta1.sin()];
        let tip = [
            joint2[0] + l2 * theta12.cos(),
            joint2[1] + l2 * theta12.sin(),
        ];
        let [p2, p3] = arm.tip_positions(&q);
        for axis in 0..2 {
            worst = worst
                .max((p2[axis] - joint2[axis]).abs())
                .max((p3[axis] - tip[axis]).abs());
            assert!(
                (p2[axis] - joint2[axis]).abs() <= 1e-15,
                "p2 {p2:?} vs {joint2:?}"
            );
            assert!(
                (p3[axis] - tip[axis]).abs() <= 1e-15,
                "p3 {p3:?} vs {tip:?}"
            );
        }
        let [n1, n2] = arm.link_normals(&q);
        let expected = [
            [-theta1.sin(), theta1.cos()],
            [-theta12.sin(), theta12.cos()],
        ];
        for axis in 0..2 {
            assert!((n1[axis] - expected[0][axis]).abs() <= 1e-15);
            assert!((n2[axis] - expected[1][axis]).abs() <= 1e-15);
        }
    }
    worst
}

#[test]
fn tip_positions_and_normals_at_zero_deflection_are_rigid_forward_kinematics() {
    for_each_model(
        "rigid forward kinematics, max abs error",
        |model| with_dof!(model, DOF => check_rigid_forward_kinematics::<DOF>(model)),
    );
}

fn check_tip_accelerations<const DOF: usize>(model: &ModalModel) -> f64 {
    let arm = numeric::<DOF>(model);
    let mut rng = SplitMix64(0x5eed_0007);
    let mut worst = 0.0_f64;
    for _ in 0..30 {
        let (q, qd) = rng.state::<DOF>();
        let qdd: [f64; DOF] = std::array::from_fn(|_| rng.symmetric(50.0));
        let accelerations = arm.tip_accelerations(&q, &qd, &qdd);
        // d²/dt² p(Q + Q̇ t + ½ Q̈ t²) at t = 0 by the eighth-order central second difference.
        const COEFFICIENTS: [f64; 5] = [
            -205.0 / 72.0,
            8.0 / 5.0,
            -1.0 / 5.0,
            8.0 / 315.0,
            -1.0 / 560.0,
        ];
        let step = 1e-2 / qd.iter().fold(0.0_f64, |s, x| s.max(x.abs()));
        let position = |t: f64| {
            arm.tip_positions(&std::array::from_fn(|k| {
                q[k] + qd[k] * t + 0.5 * qdd[k] * t * t
            }))
        };
        let mut expected = position(0.0).map(|p| p.map(|x| COEFFICIENTS[0] * x));
        for (index, coefficient) in COEFFICIENTS.iter().enumerate().skip(1) {
            let t = index as f64 * step;
            let (forward, backward) = (position(t), position(-t));
            for point in 0..2 {
                for axis in 0..2 {
                    expected[point][axis] +=
                        coefficient * (forward[point][axis] + backward[point][axis]);
                }
            }
        }
        for point in 0..2 {
            let norm = accelerations[point][0].hypot(accelerations[point][1]);
            for axis in 0..2 {
                let by_difference = expected[point][axis] / (step * step);
                worst = worst.max((accelerations[point][axis] - by_difference).abs() / norm);
                assert!(
                    (accelerations[point][axis] - by_difference).abs() <= 1e-8 * norm,
                    "p̈_{}[{axis}] = {} vs {by_difference}",
                    point + 2,
                    accelerations[point][axis]
                );
            }
        }
    }
    worst
}

#[test]
fn tip_accelerations_are_second_time_derivatives_of_tip_positions() {
    for_each_model(
        "tip accelerations vs second difference, rel.",
        |model| with_dof!(model, DOF => check_tip_accelerations::<DOF>(model)),
    );
}

fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
    let difference: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    let norm: f64 = b.iter().map(|y| y * y).sum();
    (difference / norm).sqrt()
}

fn check_quadrature_convergence<const DOF: usize>(model: &ModalModel) -> f64 {
    let coarse = NumericModel::<DOF>::new(model).expect("DOF matches");
    let points = coarse.quadrature_points();
    let fine = NumericModel::<DOF>::with_quadrature_points(model, 2 * points).expect("DOF matches");
    let mut rng = SplitMix64(0x5eed_0008);
    let mut worst = 0.0_f64;
    for _ in 0..20 {
        let (q, qd) = rng.state::<DOF>();
        let mass = |arm: &NumericModel<DOF>| arm.mass_matrix(&q).concat();
        let bias = |arm: &NumericModel<DOF>| {
            let (f, g) = arm.rigid_and_coupling_terms(&q, &qd);
            [f, g].concat()
        };
        let energies =
            |arm: &NumericModel<DOF>| vec![arm.kinetic_energy(&q, &qd), arm.potential_energy(&q)];
        for (name, c, f) in [
            ("M", mass(&coarse), mass(&fine)),
            ("f, g", bias(&coarse), bias(&fine)),
            ("T, U", energies(&coarse), energies(&fine)),
        ] {
            let relative = relative_difference(&c, &f);
            worst = worst.max(relative);
            assert!(
                relative <= 1e-13,
                "{name}: {points} vs {} points differ by {relative:e}",
                2 * points
            );
        }
    }
    worst
}

#[test]
fn default_quadrature_agrees_with_twice_as_many_points() {
    for_each_model(
        "40 vs 80 Gauss points, rel.",
        |model| with_dof!(model, DOF => check_quadrature_convergence::<DOF>(model)),
    );
}

#[test]
fn wrong_number_of_coordinates_is_an_error_naming_both_sizes() {
    let model = modal_model(2, TipLoadPreset::Physical);
    let error = NumericModel::<4>::new(&model).expect_err("2 modes per link need DOF = 6");
    assert_eq!(
        error,
        BackendError::DofMismatch {
            modes_per_link: 2,
            expected: 6,
            dof: 4
        }
    );
    assert!(error.to_string().contains("6 generalised coordinates"));
    assert!(ModelMatrices::<8>::from_modal(&model).is_err());
    assert_eq!(
        NumericModel::<6>::with_quadrature_points(&model, 0).expect_err("no points"),
        BackendError::TooFewQuadraturePoints { points: 0 }
    );
}

#[test]
fn model_matrices_place_stiffness_and_damping_in_the_modal_block() {
    let model = modal_model(2, TipLoadPreset::Physical);
    let matrices = ModelMatrices::<6>::from_modal(&model).expect("DOF = 6 for 2 modes");
    for k in 0..6 {
        for axis in 0..2 {
            assert_eq!(matrices.stiffness()[axis][k], 0.0);
            assert_eq!(matrices.stiffness()[k][axis], 0.0);
            assert_eq!(matrices.damping()[axis][k], 0.0);
        }
    }
    for link in 0..2 {
        let constants = &model.constants[link];
        for j in 0..2 {
            let row = 2 + 2 * link + j;
            assert_eq!(matrices.damping()[row][row], constants.damping[j]);
            for k in 0..2 {
                assert_eq!(
                    matrices.stiffness()[row][2 + 2 * link + k],
                    constants.stiffness[j][k]
                );
            }
        }
    }
    // Links do not couple through K or D.
    assert_eq!(matrices.stiffness()[2][4], 0.0);
    assert_eq!(matrices.damping()[3][5], 0.0);
    assert_eq!(
        matrices.gear_ratio.as_slice(),
        model.spec.hub.gear_ratio.as_slice()
    );
}
