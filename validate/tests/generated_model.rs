//! Claims about the generated closed form itself (issue: codegen tests), for 1, 2 and 3 modes
//! per link with the paper's parameters and a payload: the mass matrix is symmetric positive
//! definite; `f` vanishes without joint rates and `g` without deflection; the rigid part is
//! the textbook rigid two-link arm; the passivity identity `Q̇ᵀh = ½ Q̇ᵀ Ṁ Q̇` holds; the tip
//! positions of the undeflected arm are the rigid forward kinematics.

mod common;
use common::SplitMix64 as Rng;
use generated::JointTrig;
use model_spec::{ModalModel, Spec, TipLoadPreset};
use nalgebra::DMatrix;

fn model(modes: usize, preset: TipLoadPreset, payload_kg: f64) -> ModalModel {
    let mut spec = Spec::paper()
        .with_modes_per_link(modes)
        .unwrap()
        .with_payload_mass(payload_kg)
        .unwrap();
    spec.tip_loads = preset;
    spec.payload.inertia = 1e-4;
    ModalModel::new(&spec).unwrap()
}

fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
    let diff: f64 = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt();
    let scale: f64 = b.iter().map(|y| y * y).sum::<f64>().sqrt().max(1e-300);
    diff / scale
}

macro_rules! generated_model_tests {
    ($module:ident, $modes:expr) => {
        mod $module {
            use super::*;
            use generated::$module::*;

            fn params() -> Params {
                Params::from_source(&model($modes, TipLoadPreset::Physical, 0.06))
            }

            fn trig(q: &[f64; DOF]) -> JointTrig {
                JointTrig::from_angles(q[0], q[1])
            }

            fn mass(p: &Params, q: &[f64; DOF]) -> [[f64; DOF]; DOF] {
                let mut m = [[0.0; DOF]; DOF];
                mass_matrix(p, q, &trig(q), &mut m);
                m
            }

            #[test]
            fn mass_matrix_is_symmetric_positive_definite() {
                let p = params();
                let mut rng = Rng(1);
                for _ in 0..200 {
                    let (q, _) = rng.state::<DOF>();
                    let m = mass(&p, &q);
                    for a in 0..DOF {
                        for b in 0..DOF {
                            assert_eq!(m[a][b], m[b][a], "M is not symmetric at {q:?}");
                        }
                    }
                    let matrix = DMatrix::from_fn(DOF, DOF, |a, b| m[a][b]);
                    let eigen = matrix.symmetric_eigen();
                    assert!(
                        eigen.eigenvalues.iter().all(|&l| l > 0.0),
                        "M not positive definite at {q:?}: {}",
                        eigen.eigenvalues
                    );
                }
            }

            #[test]
            fn rigid_terms_vanish_without_joint_rates() {
                let p = params();
                let mut rng = Rng(2);
                for _ in 0..100 {
                    let (q, mut qd) = rng.state::<DOF>();
                    qd[0] = 0.0;
                    qd[1] = 0.0;
                    let mut f = [1.0; DOF];
                    rigid_terms(&p, &q, &qd, &trig(&q), &mut f);
                    assert!(f.iter().all(|&v| v == 0.0), "f = {f:?} at θ̇ = 0");
                }
            }

            #[test]
            fn coupling_terms_vanish_without_deflection() {
                let p = params();
                let mut rng = Rng(3);
                for _ in 0..100 {
                    let (mut q, mut qd) = rng.state::<DOF>();
                    for k in 2..DOF {
                        q[k] = 0.0;
                        qd[k] = 0.0;
                    }
                    let mut g = [1.0; DOF];
                    coupling_terms(&p, &q, &qd, &trig(&q), &mut g);
                    assert!(g.iter().all(|&v| v.abs() < 1e-15), "g = {g:?} at q = q̇ = 0");
                }
            }

            /// The rigid two-link arm with the same masses: link i a distributed mass with
            /// moments m_i, ∫ρx, ∫ρx² about its joint; motor 2 a point mass at joint 2 with
            /// hub inertia J_h2 turning with link 2; the payload a point mass with inertia J_p.
            fn textbook_rigid(
                p: &Params,
                theta2: f64,
                rates: [f64; 2],
            ) -> ([[f64; 2]; 2], [f64; 2]) {
                let (s2, c2) = theta2.sin_cos();
                let inertia2 = p.sxx2 + p.mp * p.l2 * p.l2 + p.jh2 + p.jp;
                let moment2 = p.sx2 + p.mp * p.l2;
                let m11 = p.jh1
                    + p.sxx1
                    + (p.mh2 + p.m2 + p.mp) * p.l1 * p.l1
                    + inertia2
                    + 2.0 * moment2 * p.l1 * c2;
                let m12 = inertia2 + moment2 * p.l1 * c2;
                let [w1, w2] = rates;
                let coriolis = [
                    -moment2 * p.l1 * s2 * (2.0 * w1 * w2 + w2 * w2),
                    moment2 * p.l1 * s2 * w1 * w1,
                ];
                ([[m11, m12], [m12, inertia2]], coriolis)
            }

            #[test]
            fn rigid_part_is_the_textbook_two_link_arm() {
                let p = params();
                let mut rng = Rng(4);
                for _ in 0..100 {
                    let (mut q, qd) = rng.state::<DOF>();
                    for k in 2..DOF {
                        q[k] = 0.0;
                    }
                    let (m_rigid, f_rigid) = textbook_rigid(&p, q[1], [qd[0], qd[1]]);
                    let m = mass(&p, &q);
                    let block = [m[0][0], m[0][1], m[1][0], m[1][1]];
                    let expected = [m_rigid[0][0], m_rigid[0][1], m_rigid[1][0], m_rigid[1][1]];
                    assert!(
                        relative_difference(&block, &expected) < 1e-14,
                        "{block:?} vs {expected:?}"
                    );
                    let mut f = [0.0; DOF];
                    rigid_terms(&p, &q, &qd, &trig(&q), &mut f);
                    assert!(
                        relative_difference(&f[..2], &f_rigid) < 1e-13,
                        "{f:?} vs {f_rigid:?}"
                    );
                }
            }

            #[test]
            fn passivity_identity_holds() {
                // Q̇ᵀ h = ½ Q̇ᵀ Ṁ Q̇, with Ṁ = dM(Q + εQ̇)/dε at 0 by an 8th-order central difference.
                let p = params();
                let mut rng = Rng(5);
                let weights = [
                    (1.0, 4.0 / 5.0),
                    (2.0, -1.0 / 5.0),
                    (3.0, 4.0 / 105.0),
                    (4.0, -1.0 / 280.0),
                ];
                let eps = 1e-3;
                for _ in 0..100 {
                    let (q, qd) = rng.state::<DOF>();
                    let mut mdot = [[0.0; DOF]; DOF];
                    for (k, w) in weights {
                        let shifted = |sign: f64| {
                            let mut qs = q;
                            for i in 0..DOF {
                                qs[i] += sign * k * eps * qd[i];
                            }
                            mass(&p, &qs)
                        };
                        let (plus, minus) = (shifted(1.0), shifted(-1.0));
                        for a in 0..DOF {
                            for b in 0..DOF {
                                mdot[a][b] += w * (plus[a][b] - minus[a][b]) / eps;
                            }
                        }
                    }
                    let mut f = [0.0; DOF];
                    let mut g = [0.0; DOF];
                    rigid_terms(&p, &q, &qd, &trig(&q), &mut f);
                    coupling_terms(&p, &q, &qd, &trig(&q), &mut g);
                    let power: f64 = (0..DOF).map(|a| qd[a] * (f[a] + g[a])).sum();
                    let half_mdot: f64 = (0..DOF)
                        .flat_map(|a| (0..DOF).map(move |b| (a, b)))
                        .map(|(a, b)| 0.5 * qd[a] * mdot[a][b] * qd[b])
                        .sum();
                    let scale: f64 = (0..DOF)
                        .map(|a| (qd[a] * (f[a] + g[a])).abs())
                        .sum::<f64>()
                        .max(1e-12);
                    assert!(
                        (power - half_mdot).abs() < 1e-8 * scale,
                        "Q̇ᵀh = {power}, ½Q̇ᵀṀQ̇ = {half_mdot}"
                    );
                }
            }

            #[test]
            fn kinetic_and_strain_energy_are_the_quadratic_forms() {
                let p = params();
                let mut rng = Rng(6);
                let mut k = [[0.0; DOF]; DOF];
                stiffness_matrix(&p, &mut k);
                for _ in 0..100 {
                    let (q, qd) = rng.state::<DOF>();
                    let m = mass(&p, &q);
                    let quadratic = |a: &[[f64; DOF]; DOF], v: &[f64; DOF]| -> f64 {
                        0.5 * (0..DOF)
                            .map(|i| (0..DOF).map(|j| v[i] * a[i][j] * v[j]).sum::<f64>())
                            .sum::<f64>()
                    };
                    let t = kinetic_energy(&p, &q, &qd, &trig(&q));
                    assert!(
                        (t - quadratic(&m, &qd)).abs() < 1e-12 * t.abs(),
                        "T = {t} vs ½Q̇ᵀMQ̇ = {}",
                        quadratic(&m, &qd)
                    );
                    let u = potential_energy(&p, &q, &trig(&q));
                    assert!((u - quadratic(&k, &q)).abs() < 1e-12 * u.abs().max(1e-300));
                }
            }

            #[test]
            fn undeflected_tip_positions_are_rigid_forward_kinematics() {
                let p = params();
                let mut rng = Rng(7);
                for _ in 0..100 {
                    let (mut q, _) = rng.state::<DOF>();
                    for k in 2..DOF {
                        q[k] = 0.0;
                    }
                    let mut tips = [[0.0; 2]; 2];
                    tip_positions(&p, &q, &trig(&q), &mut tips);
                    let joint2 = [p.l1 * q[0].cos(), p.l1 * q[0].sin()];
                    let tip = [
                        joint2[0] + p.l2 * (q[0] + q[1]).cos(),
                        joint2[1] + p.l2 * (q[0] + q[1]).sin(),
                    ];
                    // Positions are sums of terms of size l_i: round-off is relative to the arm's
                    // reach, not to |p| (the tip can pass near the base).
                    let reach = p.l1 + p.l2;
                    for (got, want) in [(tips[0], joint2), (tips[1], tip)] {
                        let error = (got[0] - want[0]).hypot(got[1] - want[1]);
                        assert!(error < 1e-14 * reach, "{got:?} vs {want:?}");
                    }
                }
            }
        }
    };
}

generated_model_tests!(modes1, 1);
generated_model_tests!(modes2, 2);
generated_model_tests!(modes3, 3);
