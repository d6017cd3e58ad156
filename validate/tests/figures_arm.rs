//! The drawn arm is the modelled arm: the curve of link 2 that the figures and the animation
//! draw (`validate::figures::arm`, from the mode shapes of `model_spec` and MODEL.md's
//! kinematics) ends at the tip `p_3` and starts at joint 2 `p_2` that the generated
//! `tip_positions` (derived symbolically) give at the same state, to round-off, for every
//! mode count, both tip-load presets and with and without payload. The curve of link 1 ends
//! where link 2 starts.

mod common;
use common::SplitMix64;
use model_spec::{ModalModel, Spec, TipLoadPreset};
use validate::figures::arm::{ArmGeometry, POINTS_PER_LINK};
use validate::model::Dynamics;
use validate::with_arm;

/// Round-off bound on a position of a 1 m arm, m (some 45 ulps of 1).
const TOLERANCE: f64 = 1e-14;
/// Random states per configuration.
const STATES: usize = 200;

fn distance(a: (f64, f64), b: [f64; 2]) -> f64 {
    (a.0 - b[0]).hypot(a.1 - b[1])
}

#[test]
fn the_drawn_joint_2_and_tip_are_the_generated_tip_positions() {
    let mut rng = SplitMix64(0x5EED_F1C5);
    for modes in generated::MODULES {
        for preset in [TipLoadPreset::Physical, TipLoadPreset::AsPrinted] {
            for payload_kg in [0.0, 0.1] {
                let spec = Spec::paper()
                    .with_modes_per_link(modes)
                    .expect("modes")
                    .with_tip_loads(preset)
                    .with_payload_mass(payload_kg)
                    .expect("payload");
                let model = ModalModel::new(&spec).expect("model");
                let geometry = ArmGeometry::new(&model, POINTS_PER_LINK).expect("two links");
                let worst = with_arm!(&model, DOF, |arm| {
                    let mut worst: f64 = 0.0;
                    for _ in 0..STATES {
                        let (q, _) = rng.state::<DOF>();
                        let [p2, p3] = arm.dynamics.tip_positions(&q);
                        let shape = geometry.shape(&q, 1.0).expect("shape");
                        let link1_end = shape.links[0][shape.links[0].len() - 1];
                        worst = worst
                            .max(distance(shape.tip(), p3))
                            .max(distance(shape.joint2(), p2))
                            .max(distance(link1_end, p2));
                    }
                    worst
                })
                .expect("backend");
                println!("{modes} modes, {preset}, {payload_kg} kg: worst {worst:.2e} m");
                assert!(
                    worst <= TOLERANCE,
                    "{modes} modes, {preset}, {payload_kg} kg: drawn and generated points differ \
                     by {worst:e} m"
                );
            }
        }
    }
}

#[test]
fn the_drawn_arm_bends_with_its_modal_coordinates() {
    // Only q11 ≠ 0 at θ = 0: link 1 bends by φ11(x) q11 across the x axis, and link 2 is
    // carried along, turned by link 1's tip slope.
    let model = ModalModel::new(&Spec::paper()).expect("model");
    let geometry = ArmGeometry::new(&model, POINTS_PER_LINK).expect("two links");
    let q11 = 0.01;
    let shape = geometry
        .shape(&[0.0, 0.0, q11, 0.0, 0.0, 0.0], 1.0)
        .expect("shape");
    let mode = &model.links[0].modes[0];
    let length = model.spec.links[0].length;
    for (k, &(x, y)) in shape.links[0].iter().enumerate() {
        let station = length * k as f64 / (POINTS_PER_LINK - 1) as f64;
        assert!((x - station).abs() < 1e-15, "x at station {k}");
        assert!(
            (y - mode.phi(station) * q11).abs() < 1e-15,
            "v at station {k}"
        );
    }
    let slope = mode.dphi(length) * q11;
    let (x2, y2) = shape.joint2();
    let (xt, yt) = shape.tip();
    // E_1 [l2, 0] = [l2, slope l2].
    let l2 = model.spec.links[1].length;
    assert!((xt - x2 - l2).abs() < 1e-15 && (yt - y2 - slope * l2).abs() < 1e-15);
}
