//! Static equilibria of chains of one, three and four links under gravity, on the numeric
//! reference model (`validate::linear::equilibrium`), against the rigid chain written out by
//! hand: with links 10⁸ times stiffer than Table I's the deflections vanish, and the
//! torque that holds joint `k` is the moment about it of the weight of everything beyond it,
//! `g Σ m (x_m − x_k)` (uniform rods at their centres, the motors at their joints, the payload
//! at the tip).

mod common;
use common::four_links;
use model_spec::{GravitySpec, ModalModel, Spec};
use validate::linear::equilibrium::static_equilibrium;
use validate::model::Dynamics;

const ONE_LINK: &str = include_str!("../../model_spec/specs/one_link.toml");
const THREE_LINKS: &str = include_str!("../../model_spec/specs/three_links.toml");
const G: f64 = 9.81;

/// The holding torques of the rigid chain at joint angles `theta` under `g⃗ = (0, −G)`.
fn rigid_holding_torques(spec: &Spec, theta: &[f64]) -> Vec<f64> {
    let links = spec.links.len();
    let mut joints = vec![[0.0, 0.0]];
    let mut centres = Vec::new();
    let mut angle = 0.0;
    for (link, &joint_angle) in spec.links.iter().zip(theta) {
        angle += joint_angle;
        let [x, y] = *joints.last().expect("a joint");
        let (sin, cos) = f64::sin_cos(angle);
        centres.push(x + 0.5 * link.length * cos);
        joints.push([x + link.length * cos, y + link.length * sin]);
    }
    (0..links)
        .map(|k| {
            let x_k = joints[k][0];
            let rods: f64 = (k..links)
                .map(|i| spec.links[i].rho * spec.links[i].length * (centres[i] - x_k))
                .sum();
            let motors: f64 = (k + 1..links)
                .map(|j| spec.hub.motor_mass[j - 1] * (joints[j][0] - x_k))
                .sum();
            let payload = spec.payload.mass * (joints[links][0] - x_k);
            G * (rods + motors + payload) / spec.hub.gear_ratio[k]
        })
        .collect()
}

#[test]
fn stiff_chains_are_held_by_the_moments_of_their_weight() {
    for (spec, theta) in [
        (Spec::from_toml_str(ONE_LINK).expect("one link"), vec![0.4]),
        (
            Spec::from_toml_str(THREE_LINKS).expect("three links"),
            vec![0.4, -0.3, 0.6],
        ),
        (four_links([2.0, 1.0, 1.5, 1.0]), vec![-0.2, 0.5, 0.3, -0.7]),
    ] {
        let links = spec.links.len();
        let mut stiff = spec.clone();
        for link in &mut stiff.links {
            link.ei *= 1e8;
        }
        let stiff = stiff
            .with_gravity(GravitySpec {
                acceleration: G,
                direction: [0.0, -1.0],
            })
            .expect("gravity");
        let model = ModalModel::new(&stiff).expect("modal model");
        let (holding, tip) = validate::with_numeric_chain!(&model, DOF, LINKS, |arm| {
            let equilibrium = static_equilibrium(&arm, std::array::from_fn(|k| theta[k]))
                .expect("an equilibrium");
            (
                equilibrium.holding_torque.to_vec(),
                arm.dynamics.tip_positions(&equilibrium.q)[LINKS - 1],
            )
        })
        .expect("a listed chain");
        let by_hand = rigid_holding_torques(&spec, &theta);
        for (joint, (numeric, rigid)) in holding.iter().zip(&by_hand).enumerate() {
            assert!(
                (numeric - rigid).abs() <= 1e-7 * rigid.abs().max(1e-3),
                "{links} links, joint {}: {numeric} N m against {rigid} N m by hand",
                joint + 1
            );
        }
        // The stiff chain's tip is where the rigid chain's is.
        let angle: Vec<f64> = theta
            .iter()
            .scan(0.0, |sum, t| {
                *sum += t;
                Some(*sum)
            })
            .collect();
        let rigid_tip: [f64; 2] = [0, 1].map(|axis| {
            spec.links
                .iter()
                .zip(&angle)
                .map(|(link, a)| link.length * if axis == 0 { a.cos() } else { a.sin() })
                .sum()
        });
        for axis in 0..2 {
            assert!(
                (tip[axis] - rigid_tip[axis]).abs() < 1e-6,
                "{links} links: tip {tip:?} against {rigid_tip:?}"
            );
        }
    }
}
