//! The exact frequencies of a chain of one to four continuous links
//! (`validate::linear::exact::ContinuousArm` for any number of links) against independent
//! routes: the characteristic equation of one beam with hub inertia, tip mass and tip inertia
//! solved by bisection on its determinant; links joined rigidly against one link as long as
//! all of them; the one-link clamped–mass mode shapes of `model_spec`; and, for two links,
//! the two-link structure written out coordinate by coordinate, to the bit.

use model_spec::{LinkSpec, ModalModel, Spec};
use validate::linear::exact::{
    exact_frequencies, exact_frequencies_at, BeamStructure, ContinuousArm, Member, RigidBody,
};
use validate::linear::modal::HubCondition;
use validate::model::generated::BackendError;
use validate::model::numeric::NumericModel;
use validate::model::Dynamics;

/// A link that is not Table I's, so that the units are exercised.
const BEAM: LinkSpec = LinkSpec {
    rho: 0.3,
    ei: 2.5,
    length: 0.7,
};

const ONE_LINK: &str = include_str!("../../model_spec/specs/one_link.toml");
const THREE_LINKS: &str = include_str!("../../model_spec/specs/three_links.toml");

fn assert_relative(actual: f64, expected: f64, tolerance: f64, what: &str) {
    let error = (actual - expected).abs() / expected.abs();
    assert!(
        error <= tolerance,
        "{what}: got {actual}, expected {expected} (relative error {error:.3e})"
    );
}

/// A chain of `links` copies of `link` with hub inertias `hubs`, motor masses `motors` and
/// payload `(mass, inertia)` (the spec's other fields as Table I's).
fn chain_spec(link: LinkSpec, hubs: &[f64], motors: &[f64], payload: (f64, f64)) -> Spec {
    let mut spec = Spec::from_toml_str(ONE_LINK).expect("one_link.toml");
    spec.links = vec![link; hubs.len()];
    spec.hub.inertia = hubs.to_vec();
    spec.hub.gear_ratio = vec![1.0; hubs.len()];
    spec.hub.motor_mass = motors.to_vec();
    spec.payload.mass = payload.0;
    spec.payload.inertia = payload.1;
    spec.validate().expect("a valid chain");
    spec
}

/// `det a` of a 4 × 4 matrix by Gaussian elimination with partial pivoting.
fn det4(mut a: [[f64; 4]; 4]) -> f64 {
    let mut det = 1.0;
    for col in 0..4 {
        let pivot = (col..4)
            .max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))
            .unwrap();
        if a[pivot][col] == 0.0 {
            return 0.0;
        }
        if pivot != col {
            a.swap(pivot, col);
            det = -det;
        }
        det *= a[col][col];
        let pivot_row = a[col];
        for row in &mut a[col + 1..] {
            let factor = row[col] / pivot_row[col];
            for (entry, &pivot) in row.iter_mut().zip(&pivot_row).skip(col) {
                *entry -= factor * pivot;
            }
        }
    }
    det
}

/// The characteristic determinant, at `σ = βl`, of one uniform beam with `w(0) = 0`, a hub
/// of inertia `η ρ l³` at `x = 0` (`EI w''(0) = −ω² J_h w'(0)`; `None`: clamped,
/// `w'(0) = 0`) and a tip mass `μ ρ l` and inertia `ι ρ l³` at `x = l`
/// (`EI w''(l) = ω² J_p w'(l)`, `EI w'''(l) = −ω² M w(l)`), on
/// `w = A cos βx + B sin βx + C cosh βx + D sinh βx`; the tip rows are divided by `cosh σ`.
fn hub_beam_determinant(sigma: f64, hub: Option<f64>, mu: f64, iota: f64) -> f64 {
    let (sin, cos) = sigma.sin_cos();
    let (sinh, cosh) = (sigma.sinh(), sigma.cosh());
    let s3 = sigma.powi(3);
    let base = match hub {
        Some(eta) => [-1.0, eta * s3, 1.0, eta * s3],
        None => [0.0, 1.0, 0.0, 1.0],
    };
    let moment = [
        -cos + iota * s3 * sin,
        -sin - iota * s3 * cos,
        cosh - iota * s3 * sinh,
        sinh - iota * s3 * cosh,
    ];
    let shear = [
        sin + mu * sigma * cos,
        -cos + mu * sigma * sin,
        sinh + mu * sigma * cosh,
        cosh + mu * sigma * sinh,
    ];
    det4([
        [1.0, 0.0, 1.0, 0.0],
        base,
        moment.map(|v| v / cosh),
        shear.map(|v| v / cosh),
    ])
}

/// The first `count` roots `σ > 0.05` of `f`, by a scan in steps of 0.01 and bisection of
/// each sign change to adjacent doubles.
fn roots(f: impl Fn(f64) -> f64, count: usize) -> Vec<f64> {
    let mut found = Vec::new();
    let mut lo = 0.05;
    while found.len() < count {
        let hi = lo + 0.01;
        let (f_lo, f_hi) = (f(lo), f(hi));
        if f_lo == 0.0 {
            found.push(lo);
        } else if f_lo * f_hi < 0.0 {
            let (mut a, mut b) = (lo, hi);
            loop {
                let mid = a + 0.5 * (b - a);
                if mid <= a || mid >= b {
                    break;
                }
                if (f(mid) > 0.0) == (f_lo > 0.0) {
                    a = mid;
                } else {
                    b = mid;
                }
            }
            found.push(0.5 * (a + b));
        }
        lo = hi;
        assert!(lo < 40.0, "fewer than {count} roots below σ = 40");
    }
    found
}

/// `σ = l (ρ ω² / EI)^{1/4}` at `hz`.
fn sigma_of(link: &LinkSpec, hz: f64) -> f64 {
    let omega = std::f64::consts::TAU * hz;
    link.length * (link.rho * omega * omega / link.ei).powf(0.25)
}

#[test]
fn one_link_with_hub_inertia_tip_mass_and_tip_inertia_has_the_roots_of_its_characteristic_equation()
{
    let (hub, mass, inertia) = (0.004, 0.15, 2e-4);
    let spec = chain_spec(BEAM, &[hub], &[], (mass, inertia));
    let exact = exact_frequencies(&spec, 0.0, 5).expect("exact");
    let rho_l = BEAM.rho * BEAM.length;
    let rho_l3 = rho_l * BEAM.length * BEAM.length;
    let (eta, mu, iota) = (hub / rho_l3, mass / rho_l, inertia / rho_l3);
    for (hubs, frequencies, hub_term) in [
        (HubCondition::Free, &exact.hubs_free_hz, Some(eta)),
        (HubCondition::Clamped, &exact.hubs_clamped_hz, None),
    ] {
        let expected = roots(|s| hub_beam_determinant(s, hub_term, mu, iota), 5);
        for (k, (&hz, root)) in frequencies.iter().zip(expected).enumerate() {
            assert_relative(
                sigma_of(&BEAM, hz),
                root,
                1e-9,
                &format!("{hubs:?} σ{}", k + 1),
            );
        }
    }
}

#[test]
fn equal_links_joined_rigidly_are_one_link_as_long_as_all_of_them() {
    // Hubs clamped (every joint held) at straight joints, no motor mass or hub inertia at
    // the inner joints: the chain is one beam of n times the length with the same payload.
    let payload = (0.07, 3e-4);
    for links in [2, 3] {
        let mut hubs = vec![0.0; links];
        hubs[0] = 0.02;
        let chain = chain_spec(BEAM, &hubs, &vec![0.0; links - 1], payload);
        let long = LinkSpec {
            length: links as f64 * BEAM.length,
            ..BEAM
        };
        let single = chain_spec(long, &[0.02], &[], payload);
        let joined = exact_frequencies_at(&chain, &vec![0.0; links - 1], 6).expect("chain");
        let one = exact_frequencies(&single, 0.0, 6).expect("one link");
        for (k, (a, b)) in joined
            .hubs_clamped_hz
            .iter()
            .zip(&one.hubs_clamped_hz)
            .enumerate()
        {
            assert_relative(
                *a,
                *b,
                1e-11,
                &format!("{links} links, clamped mode {}", k + 1),
            );
        }
    }
}

#[test]
fn one_link_physical_modes_are_the_exact_cantilever_with_its_tip_mass() {
    let (mass, inertia) = (0.12, 5e-4);
    let spec = chain_spec(BEAM, &[0.02], &[], (mass, inertia))
        .with_modes_per_link(6)
        .expect("six modes");
    let model = ModalModel::new(&spec).expect("modal model");
    let exact = exact_frequencies(&spec, 0.0, 6).expect("exact");
    let link = &model.links[0];
    assert_eq!((link.tip.mass, link.tip.inertia), (mass, inertia));
    for (j, (mode, &hz)) in link.modes.iter().zip(&exact.hubs_clamped_hz).enumerate() {
        assert_relative(mode.frequency_hz(), hz, 1e-9, &format!("mode {}", j + 1));
        // The shape at the exact frequency: clamped base, and at the tip
        // EI φ'' = ω² J_p φ' and EI φ''' = −ω² M φ, relative to the terms' size.
        let omega_squared = (std::f64::consts::TAU * hz).powi(2);
        let [phi0, dphi0, ..] = mode.derivatives(0.0);
        assert!(phi0.abs() < 1e-12 && dphi0.abs() < 1e-12, "mode {}", j + 1);
        let [phi, dphi, ddphi, dddphi] = mode.derivatives(BEAM.length);
        let moment = BEAM.ei * ddphi - omega_squared * inertia * dphi;
        let shear = BEAM.ei * dddphi + omega_squared * mass * phi;
        assert!(
            moment.abs() <= 1e-8 * (BEAM.ei * ddphi).abs().max(1.0),
            "mode {}",
            j + 1
        );
        assert!(
            shear.abs() <= 1e-8 * (BEAM.ei * dddphi).abs().max(1.0),
            "mode {}",
            j + 1
        );
    }
}

/// The two-link arm's structure written out coordinate by coordinate (hubs free:
/// `[w1'(0), w1(l1), w1'(l1), w2'(0), w2(l2), w2'(l2)]`; clamped:
/// `[w1(l1), w1'(l1), w2(l2), w2'(l2)]`), as `validate::linear::exact`'s module doc derives
/// it.
fn two_link_structure(spec: &Spec, theta2: f64, hubs: HubCondition) -> BeamStructure {
    let (sin, cos) = theta2.sin_cos();
    let free = hubs == HubCondition::Free;
    let n = if free { 6 } else { 4 };
    let at = |index: Option<usize>, factor: f64| {
        let mut row = vec![0.0; n];
        if let Some(i) = index {
            row[i] = factor;
        }
        row
    };
    let (hub_slope, joint, slope1, slope2, tip, tip_slope) = if free {
        (Some(0), 1, 2, 3, 4, 5)
    } else {
        (None, 0, 1, 1, 2, 3)
    };
    let members = vec![
        Member {
            link: spec.links[0],
            ends: [
                at(None, 1.0),
                at(hub_slope, 1.0),
                at(Some(joint), 1.0),
                at(Some(slope1), 1.0),
            ],
        },
        Member {
            link: spec.links[1],
            ends: [
                at(Some(joint), cos),
                at(Some(slope2), 1.0),
                at(Some(tip), 1.0),
                at(Some(tip_slope), 1.0),
            ],
        },
    ];
    let mut bodies = vec![
        RigidBody {
            inertia: spec.hub.motor_mass[0],
            motion: at(Some(joint), 1.0),
        },
        RigidBody {
            inertia: spec.links[1].rho * spec.links[1].length + spec.payload.mass,
            motion: at(Some(joint), sin),
        },
        RigidBody {
            inertia: spec.hub.inertia[1],
            motion: at(Some(slope2), 1.0),
        },
        RigidBody {
            inertia: spec.payload.mass,
            motion: at(Some(tip), 1.0),
        },
        RigidBody {
            inertia: spec.payload.inertia,
            motion: at(Some(tip_slope), 1.0),
        },
    ];
    if free {
        bodies.push(RigidBody {
            inertia: spec.hub.inertia[0],
            motion: at(hub_slope, 1.0),
        });
    }
    BeamStructure::new(n, members, bodies).expect("the two-link structure")
}

#[test]
fn the_two_link_chain_is_the_two_link_structure_written_out_to_the_bit() {
    let mut loaded = Spec::paper().with_payload_mass(0.1).unwrap();
    loaded.payload.inertia = 3e-4;
    for spec in [Spec::paper(), loaded] {
        for theta2 in [0.0, 0.7, 2.5] {
            let arm = ContinuousArm::new(&spec, theta2).expect("arm");
            for hubs in [HubCondition::Free, HubCondition::Clamped] {
                let chain = arm.structure(hubs).expect("chain").natural_frequencies(6);
                let written = two_link_structure(&spec, theta2, hubs).natural_frequencies(6);
                let bits =
                    |values: Vec<f64>| values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(
                    bits(chain.expect("chain frequencies")),
                    bits(written.expect("written frequencies")),
                    "θ2 = {theta2}, {hubs:?}, payload {}",
                    spec.payload.mass
                );
            }
        }
    }
}

#[test]
fn a_chain_has_one_rigid_mode_per_free_joint_and_its_count_steps_by_one_at_each_frequency() {
    let spec = Spec::from_toml_str(THREE_LINKS)
        .unwrap()
        .with_payload_mass(0.05)
        .unwrap();
    let arm = ContinuousArm::at_joint_angles(&spec, &[0.4, -1.1]).expect("arm");
    for (hubs, rigid) in [(HubCondition::Free, 3), (HubCondition::Clamped, 0)] {
        let structure = arm.structure(hubs).expect("structure");
        assert_eq!(structure.rigid_modes(), rigid, "{hubs:?}");
        let omegas = structure.natural_frequencies(4).expect("frequencies");
        for (k, omega) in omegas.iter().enumerate() {
            let below = structure.eigenvalue_count(omega * (1.0 - 1e-9)).unwrap();
            let above = structure.eigenvalue_count(omega * (1.0 + 1e-9)).unwrap();
            assert_eq!(
                (below, above),
                (rigid + k, rigid + k + 1),
                "{hubs:?} root {}",
                k + 1
            );
        }
    }
}

#[test]
fn joint_angles_are_one_per_joint_after_the_first() {
    let three = Spec::from_toml_str(THREE_LINKS).unwrap();
    let message = exact_frequencies_at(&three, &[0.1], 3)
        .unwrap_err()
        .to_string();
    assert_eq!(
        message,
        "joint_angles: 1 given for 3 links; expected 2 (θ2 to θ3)"
    );
    let message = exact_frequencies_at(&three, &[0.1, f64::NAN], 3)
        .unwrap_err()
        .to_string();
    assert!(message.starts_with("joint_angles[2] (theta3)"), "{message}");
    let one = Spec::from_toml_str(ONE_LINK).unwrap();
    let message = exact_frequencies(&one, 0.3, 3).unwrap_err().to_string();
    assert!(
        message.starts_with("theta2: a one-link arm has no joint 2"),
        "{message}"
    );
}

#[test]
fn the_two_link_closed_form_and_simulation_refuse_other_link_counts() {
    for (text, links) in [(ONE_LINK, 1), (THREE_LINKS, 3)] {
        let model = ModalModel::new(&Spec::from_toml_str(text).unwrap()).expect("modal model");
        let expected = BackendError::LinkCount { links };
        let generated = validate::with_arm!(&model, DOF, |arm| arm
            .dynamics
            .kinetic_energy(&[0.0; DOF], &[0.0; DOF]));
        assert_eq!(generated.unwrap_err(), expected);
        let numeric = validate::with_numeric_arm!(&model, DOF, |arm| arm.matrices.gear_ratio);
        assert_eq!(numeric.unwrap_err(), expected);
        // The numeric model itself covers the chain: `DOF = L (1 + n)`.
        let chain = validate::with_numeric_chain!(&model, DOF, LINKS, |arm| (
            arm.dynamics.link_count(),
            DOF,
            LINKS
        ))
        .expect("numeric chain");
        assert_eq!(chain, (links, links * (1 + model.modes_per_link()), links));
        assert!(matches!(
            NumericModel::<5>::new(&model).unwrap_err(),
            BackendError::DofMismatch { dof: 5, .. }
        ));
        let message = expected.to_string();
        assert!(
            message.starts_with(&format!(
                "{links} link{}: the closed form covers 2 links so far",
                if links == 1 { "" } else { "s" }
            )),
            "{message}"
        );
    }
    // Two links with different mode counts: the closed form needs one count.
    let mut spec = Spec::paper();
    spec.modes_per_link = model_spec::ModesPerLink::PerLink(vec![2, 3]);
    let model = ModalModel::new(&spec).expect("modal model");
    let error = validate::with_arm!(&model, DOF, |arm| arm.matrices.gear_ratio).unwrap_err();
    assert_eq!(
        error.to_string(),
        "modes_per_link = [2, 3]: the closed form and the numeric model need the same number \
         of modes on every link"
    );
}
