//! The numeric model of a chain of one, three or four links at rest, against two independent
//! computations: its joint-angle block of `M` is the rigid arm's inertia matrix written out
//! by hand (uniform rods, point motors, hub and payload inertias), and its assumed-modes
//! frequencies lie above the exact frequencies of the continuous chain (Rayleigh–Ritz) and
//! close to them.

mod common;
use common::four_links;
use model_spec::{ModalModel, Spec, TipLoadPreset};
use validate::linear::exact::exact_frequencies_at;
use validate::linear::modal_report::chain_modal;
use validate::model::numeric::CHAIN_STRUCTURES;

const ONE_LINK: &str = include_str!("../../model_spec/specs/one_link.toml");
const THREE_LINKS: &str = include_str!("../../model_spec/specs/three_links.toml");

/// `M_kl` of the rigid chain at joint angles `θ` by hand: a point at `s` along link `i` has
/// `∂p/∂θ_k = Σ_{k ≤ j < i} l_j e⊥(φ_j) + s e⊥(φ_i)` for `k ≤ i` (`φ_i = Σ_{j ≤ i} θ_j`,
/// `e⊥(φ) = (−sin φ, cos φ)`), so a uniform rod gives
/// `ρ (l A_k·A_l + l²/2 (A_k·B_l + B_k·A_l) + l³/3 B_k·B_l)`; motor `i` sits at joint `i`, hub
/// `i` and the payload turn with `φ_i` and `φ_n`.
fn rigid_inertia(spec: &Spec, theta: &[f64]) -> Vec<Vec<f64>> {
    let n = spec.links.len();
    let mut phi = vec![0.0; n];
    let mut angle = 0.0;
    for i in 0..n {
        angle += theta[i];
        phi[i] = angle;
    }
    let normal = |i: usize| [-phi[i].sin(), phi[i].cos()];
    // `A_k` at link i's base: the joints k ≤ j < i carry link j's length along e⊥(φ_j).
    let base = |i: usize, k: usize| -> [f64; 2] {
        let mut a = [0.0, 0.0];
        for j in k..i {
            let e = normal(j);
            a[0] += spec.links[j].length * e[0];
            a[1] += spec.links[j].length * e[1];
        }
        a
    };
    let dot = |a: [f64; 2], b: [f64; 2]| a[0] * b[0] + a[1] * b[1];
    let tip = |k: usize| {
        let mut a = base(n - 1, k);
        let e = normal(n - 1);
        a[0] += spec.links[n - 1].length * e[0];
        a[1] += spec.links[n - 1].length * e[1];
        a
    };
    let entry = |k: usize, l: usize| {
        let mut sum = 0.0;
        for i in k.max(l)..n {
            let link = &spec.links[i];
            let (ak, al, b) = (base(i, k), base(i, l), normal(i));
            let length = link.length;
            sum += link.rho
                * (length * dot(ak, al)
                    + length * length / 2.0 * (dot(ak, b) + dot(b, al))
                    + length.powi(3) / 3.0 * dot(b, b));
            sum += spec.hub.inertia[i];
            if i >= 1 {
                sum += spec.hub.motor_mass[i - 1] * dot(base(i, k), base(i, l));
            }
        }
        sum + spec.payload.mass * dot(tip(k), tip(l)) + spec.payload.inertia
    };
    (0..n)
        .map(|k| (0..n).map(|l| entry(k, l)).collect())
        .collect()
}

#[test]
fn a_chains_joint_angle_block_at_rest_is_the_rigid_arm_built_by_hand() {
    let three = Spec::from_toml_str(THREE_LINKS)
        .unwrap()
        .with_payload_mass(0.1)
        .unwrap();
    for (spec, theta) in [
        (Spec::from_toml_str(ONE_LINK).unwrap(), vec![0.0]),
        (three, vec![0.0, 0.4, -1.1]),
        (four_links([1.0; 4]), vec![0.0, 0.3, -0.7, 1.2]),
    ] {
        let model = ModalModel::new(&spec).expect("modal model");
        let links = spec.links.len();
        let block = validate::with_numeric_chain!(&model, DOF, LINKS, |arm| {
            let mut q = [0.0; DOF];
            q[..LINKS].copy_from_slice(&theta);
            let mass = arm.dynamics.mass_matrix_in(&q);
            (0..links)
                .map(|k| (0..links).map(|l| mass[k][l]).collect::<Vec<f64>>())
                .collect::<Vec<_>>()
        })
        .expect("numeric chain");
        let by_hand = rigid_inertia(&spec, &theta);
        for k in 0..links {
            for l in 0..links {
                assert!(
                    (block[k][l] - by_hand[k][l]).abs() < 1e-13 * by_hand[0][0],
                    "{links} links, M[{k}][{l}]: {} against {}",
                    block[k][l],
                    by_hand[k][l]
                );
            }
        }
    }
}

#[test]
fn each_assumed_modes_frequency_of_a_chain_lies_above_the_exact_one_and_close_to_it() {
    let three = Spec::from_toml_str(THREE_LINKS).unwrap();
    let cases = [
        (Spec::from_toml_str(ONE_LINK).unwrap(), vec![], 3),
        (
            Spec::from_toml_str(ONE_LINK)
                .unwrap()
                .with_payload_mass(0.1)
                .unwrap(),
            vec![],
            2,
        ),
        (three.clone(), vec![0.4, -1.1], 2),
        (three, vec![0.0, 0.0], 3),
        (four_links([1.0; 4]), vec![0.3, -0.7, 1.2], 1),
        (four_links([1.0; 4]), vec![0.0, 0.0, 0.0], 2),
    ];
    for (base, angles, modes) in cases {
        for preset in [TipLoadPreset::Physical, TipLoadPreset::Hinged] {
            let spec = base
                .clone()
                .with_modes_per_link(modes)
                .unwrap()
                .with_tip_loads(preset);
            let model = ModalModel::new(&spec).expect("modal model");
            let report = chain_modal(&model, &angles).expect("chain modal");
            let exact =
                exact_frequencies_at(&spec, &angles, 3 * spec.links.len() * modes).expect("exact");
            let what = format!("{} links, {modes} modes, {preset}", spec.links.len());
            for (assumed, exact) in [
                (&report.hubs_free.undamped_hz, &exact.hubs_free_hz),
                (&report.hubs_clamped.undamped_hz, &exact.hubs_clamped_hz),
            ] {
                for (index, (a, e)) in assumed.iter().zip(exact).enumerate() {
                    assert!(
                        *a >= e * (1.0 - 1e-9),
                        "{what}: mode {} at {a} Hz below the exact {e} Hz",
                        index + 1
                    );
                }
            }
            // With two or more modes per link the lowest hubs-free mode within 0.1 % (one
            // mode of `physical` on the bent four-link chain is 11 % high: its tip body is
            // the rest of the chain laid straight).
            let (a, e) = (report.hubs_free.undamped_hz[0], exact.hubs_free_hz[0]);
            if modes >= 2 {
                assert!((a - e) / e < 1e-3, "{what}: {a} Hz against {e} Hz");
            }
        }
    }
}

#[test]
fn every_listed_chain_structure_has_its_numeric_model_and_no_other_does() {
    let chain = |links: usize| match links {
        1 => Spec::from_toml_str(ONE_LINK).unwrap(),
        3 => Spec::from_toml_str(THREE_LINKS).unwrap(),
        _ => four_links([1.0; 4]),
    };
    for links in [1, 3, 4] {
        for modes in 1..=model_spec::MAX_MODES_PER_LINK {
            let spec = chain(links).with_modes_per_link(modes).unwrap();
            let model = ModalModel::new(&spec).expect("modal model");
            let built = validate::with_numeric_chain!(&model, DOF, LINKS, |arm| (
                arm.dynamics.link_count(),
                DOF,
                LINKS
            ));
            if CHAIN_STRUCTURES.contains(&(links, modes)) {
                assert_eq!(built.expect("listed"), (links, links * (1 + modes), links));
            } else {
                assert_eq!(
                    built.unwrap_err(),
                    validate::model::generated::BackendError::UnsupportedChain {
                        links,
                        modes_per_link: modes
                    }
                );
            }
        }
    }
}
