//! The scalar-generic generated functions (`generated::modesN::generic`, `S: generated::Scalar`):
//! SIMD lanes (`wide::f64x4`) give, lane by lane, the very bits of four `f64` calls, and
//! forward-mode AD (num-dual) through the generic `mass_matrix_and_bias` gives the same
//! derivatives as the symbolic `acceleration_jacobian_terms`.

mod common;
use common::SplitMix64;
use generated::JointTrig;
use model_spec::{ModalModel, Spec};
use nalgebra::SVector;
use num_dual::{Derivative, DualNum, DualSVec64};
use wide::f64x4;

fn model(modes: usize) -> ModalModel {
    let spec = Spec::paper().with_modes_per_link(modes).expect("1–3 modes");
    ModalModel::new(&spec).expect("the paper's spec has mode shapes")
}

macro_rules! scalar_checks {
    ($module:ident, $modes:literal, $lanes_test:ident, $dual_test:ident) => {
        #[test]
        fn $lanes_test() {
            use generated::$module::{generic, mass_matrix_and_bias, Params, DOF};
            let params = Params::from_source(&model($modes));
            let mut rng = SplitMix64(0x51_3d + $modes);
            let states: [([f64; DOF], [f64; DOF]); 4] = std::array::from_fn(|_| rng.state());
            let lanes = |pick: &dyn Fn(usize) -> f64| f64x4::new(std::array::from_fn(pick));
            let q: [f64x4; DOF] = std::array::from_fn(|k| lanes(&|l| states[l].0[k]));
            let qd: [f64x4; DOF] = std::array::from_fn(|k| lanes(&|l| states[l].1[k]));
            let trigs: [JointTrig; 4] =
                std::array::from_fn(|l| JointTrig::from_angles(states[l].0[0], states[l].0[1]));
            let trig = JointTrig {
                cos: [0, 1].map(|j| lanes(&|l| trigs[l].cos[j])),
                sin: [0, 1].map(|j| lanes(&|l| trigs[l].sin[j])),
            };
            let zero = f64x4::from(0.0);
            let (mut mass, mut bias) = ([[zero; DOF]; DOF], [zero; DOF]);
            generic::mass_matrix_and_bias(&params, &q, &qd, &trig, &mut mass, &mut bias);
            for (lane, (q, qd)) in states.iter().enumerate() {
                let (mut m, mut h) = ([[0.0; DOF]; DOF], [0.0; DOF]);
                mass_matrix_and_bias(&params, q, qd, &trigs[lane], &mut m, &mut h);
                for a in 0..DOF {
                    assert_eq!(bias[a].to_array()[lane].to_bits(), h[a].to_bits());
                    for b in 0..DOF {
                        assert_eq!(mass[a][b].to_array()[lane].to_bits(), m[a][b].to_bits());
                    }
                }
            }
        }

        #[test]
        fn $dual_test() {
            use generated::$module::{acceleration_jacobian_terms, generic, Params, DOF};
            type X = DualSVec64<{ 2 * DOF }>;
            let params = Params::from_source(&model($modes));
            let mut rng = SplitMix64(0xd0a1 + $modes);
            for _ in 0..50 {
                let (q, qd) = rng.state::<DOF>();
                let w: [f64; DOF] = std::array::from_fn(|_| rng.symmetric(50.0));
                let seeded = |value: f64, direction: usize| {
                    let unit = SVector::from_fn(|i, _| if i == direction { 1.0 } else { 0.0 });
                    X::new(value, Derivative::some(unit))
                };
                let qx: [X; DOF] = std::array::from_fn(|k| seeded(q[k], k));
                let qdx: [X; DOF] = std::array::from_fn(|k| seeded(qd[k], DOF + k));
                let trig = JointTrig {
                    cos: [qx[0].cos(), qx[1].cos()],
                    sin: [qx[0].sin(), qx[1].sin()],
                };
                let zero = X::from(0.0);
                let (mut mass, mut bias) = ([[zero; DOF]; DOF], [zero; DOF]);
                generic::mass_matrix_and_bias(&params, &qx, &qdx, &trig, &mut mass, &mut bias);
                let (mut by_q, mut by_qd) = ([[0.0; DOF]; DOF], [[0.0; DOF]; DOF]);
                let trig = JointTrig::from_angles(q[0], q[1]);
                acceleration_jacobian_terms(&params, &q, &qd, &trig, &w, &mut by_q, &mut by_qd);
                let (mut difference, mut norm) = (0.0_f64, 0.0_f64);
                for a in 0..DOF {
                    let dh = bias[a]
                        .eps
                        .unwrap_generic(nalgebra::Const::<{ 2 * DOF }>, nalgebra::U1);
                    for k in 0..DOF {
                        let mut dmw = 0.0;
                        for b in 0..DOF {
                            let dm = mass[a][b]
                                .eps
                                .unwrap_generic(nalgebra::Const::<{ 2 * DOF }>, nalgebra::U1);
                            dmw += dm[k] * w[b];
                        }
                        let ad = [dh[k] + dmw, dh[DOF + k]];
                        for (symbolic, ad) in [by_q[a][k], by_qd[a][k]].into_iter().zip(ad) {
                            difference += (symbolic - ad).powi(2);
                            norm += ad * ad;
                        }
                    }
                }
                let relative = (difference / norm).sqrt();
                assert!(relative <= 1e-12, "{} mode(s): {relative:e}", $modes);
            }
        }
    };
}

scalar_checks!(
    modes1,
    1,
    f64x4_lanes_are_four_f64_calls_1_mode,
    dual_numbers_through_the_generic_closed_form_equal_the_symbolic_jacobians_1_mode
);
scalar_checks!(
    modes2,
    2,
    f64x4_lanes_are_four_f64_calls_2_modes,
    dual_numbers_through_the_generic_closed_form_equal_the_symbolic_jacobians_2_modes
);
scalar_checks!(
    modes3,
    3,
    f64x4_lanes_are_four_f64_calls_3_modes,
    dual_numbers_through_the_generic_closed_form_equal_the_symbolic_jacobians_3_modes
);
