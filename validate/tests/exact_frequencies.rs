//! The exact frequencies of the continuous arm (`validate::linear::exact`) against closed
//! forms: single beams whose frequency equations are textbook, the arm in limits where it
//! becomes such a beam, and the project's own clamped–mass roots.

use model_spec::frequency::frequency_roots;
use model_spec::{LinkSpec, Spec};
use validate::linear::exact::{
    exact_frequencies, BeamStructure, ContinuousArm, ExactError, Member, RigidBody,
};
use validate::linear::modal::HubCondition;

/// Every closed-form comparison below holds to this relative error.
const CLOSED_FORM_TOLERANCE: f64 = 1e-9;

/// A link that is not Table I's, so that the units are exercised.
const BEAM: LinkSpec = LinkSpec {
    rho: 0.3,
    ei: 2.5,
    length: 0.7,
};

/// The root of `f` in `[a, b]` (a sign change) by bisection to adjacent doubles.
fn bisect(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let (mut lo, mut hi) = (a, b);
    let f_lo = f(lo);
    assert!(f_lo * f(hi) < 0.0, "no sign change on [{a}, {b}]");
    loop {
        let mid = lo + 0.5 * (hi - lo);
        if mid <= lo || mid >= hi {
            return mid;
        }
        if (f(mid) > 0.0) == (f_lo > 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
}

/// Roots of the cantilever equation `1 + cos s cosh s = 0`, written `cos s + 1/cosh s = 0`
/// (well conditioned), one in each `((k − ½)π − ½, (k − ½)π + ½)`.
fn cantilever_roots(count: usize) -> Vec<f64> {
    (1..=count)
        .map(|k| {
            let centre = (k as f64 - 0.5) * std::f64::consts::PI;
            bisect(|s| s.cos() + 1.0 / s.cosh(), centre - 0.5, centre + 0.5)
        })
        .collect()
}

/// Roots of `tan s = tanh s` (pinned–free and clamped–pinned beams), written
/// `sin s cosh s − cos s sinh s = 0` divided by `cosh s`, one in each `(kπ, kπ + π/2)`.
fn tan_tanh_roots(count: usize) -> Vec<f64> {
    (1..=count)
        .map(|k| {
            let start = k as f64 * std::f64::consts::PI;
            bisect(
                |s| s.sin() - s.cos() * s.tanh(),
                start + 1e-3,
                start + 0.5 * std::f64::consts::PI,
            )
        })
        .collect()
}

/// `βl = l (ρ ω² / EI)^{1/4}` of `link` at `ω`.
fn beta_l(link: &LinkSpec, omega: f64) -> f64 {
    link.length * (link.rho * omega * omega / link.ei).powf(0.25)
}

fn assert_relative(actual: f64, expected: f64, tolerance: f64, what: &str) {
    let error = (actual - expected).abs() / expected.abs();
    assert!(
        error <= tolerance,
        "{what}: got {actual}, expected {expected} (relative error {error:.3e})"
    );
}

fn row(n: usize, entries: &[(usize, f64)]) -> Vec<f64> {
    let mut row = vec![0.0; n];
    for &(i, value) in entries {
        row[i] = value;
    }
    row
}

/// One beam clamped at `x = 0` with a tip mass and rotary inertia; coordinates
/// `[w(l), w'(l)]`.
fn clamped_mass_beam(link: LinkSpec, tip_mass: f64, tip_inertia: f64) -> BeamStructure {
    BeamStructure::new(
        2,
        vec![Member {
            link,
            ends: [
                row(2, &[]),
                row(2, &[]),
                row(2, &[(0, 1.0)]),
                row(2, &[(1, 1.0)]),
            ],
        }],
        vec![
            RigidBody {
                inertia: tip_mass,
                motion: row(2, &[(0, 1.0)]),
            },
            RigidBody {
                inertia: tip_inertia,
                motion: row(2, &[(1, 1.0)]),
            },
        ],
    )
    .expect("a valid beam")
}

/// An arm of two identical links with no hub, motor or payload loads.
fn bare_arm(link: LinkSpec, payload_kg: f64, theta2: f64) -> ContinuousArm {
    ContinuousArm {
        links: vec![link, link],
        hub_inertia: vec![0.0, 0.0],
        motor_mass: vec![0.0],
        payload_mass: payload_kg,
        payload_inertia: 0.0,
        joint_angles: vec![theta2],
    }
}

fn beta_ls(structure: &BeamStructure, link: &LinkSpec, count: usize) -> Vec<f64> {
    structure
        .natural_frequencies(count)
        .expect("frequencies")
        .iter()
        .map(|&omega| beta_l(link, omega))
        .collect()
}

#[test]
fn a_single_cantilever_has_the_textbook_roots() {
    let cantilever = clamped_mass_beam(BEAM, 0.0, 0.0);
    assert_eq!(cantilever.rigid_modes(), 0);
    let roots = beta_ls(&cantilever, &BEAM, 6);
    for (k, (root, expected)) in roots.iter().zip(cantilever_roots(6)).enumerate() {
        assert_relative(
            *root,
            expected,
            CLOSED_FORM_TOLERANCE,
            &format!("cantilever βl {}", k + 1),
        );
    }
    // The textbook's printed values, to their 6 digits.
    for (root, printed) in roots.iter().zip([1.87510, 4.69409, 7.85476]) {
        assert!((root - printed).abs() < 5e-6, "{root} vs {printed}");
    }
}

#[test]
fn a_clamped_mass_beam_has_the_project_s_own_clamped_mass_roots() {
    // model_spec's frequency equation (eq. 23) for one link, the paper's tip loads among them.
    let spec = Spec::paper().with_payload_mass(0.1).expect("valid");
    let paper_tips = spec.tip_loads().expect("tip loads");
    let link = spec.links[0];
    let mass = link.rho * link.length;
    for (tip_mass, tip_inertia) in [
        (paper_tips[0].mass, paper_tips[0].inertia),
        (paper_tips[1].mass, paper_tips[1].inertia),
        (0.03, 0.0),
        (0.0, 2e-3),
        (5.0, 0.4),
    ] {
        let structure = clamped_mass_beam(link, tip_mass, tip_inertia);
        let expected = frequency_roots(
            tip_mass / mass,
            tip_inertia / (mass * link.length * link.length),
            6,
        )
        .expect("roots");
        for (k, (root, expected)) in beta_ls(&structure, &link, 6)
            .iter()
            .zip(expected)
            .enumerate()
        {
            assert_relative(
                *root,
                expected,
                CLOSED_FORM_TOLERANCE,
                &format!("tip ({tip_mass} kg, {tip_inertia} kg m²) βl {}", k + 1),
            );
        }
    }
}

#[test]
fn two_identical_links_joined_rigidly_are_one_cantilever_of_twice_the_length() {
    // Hubs clamped (θ1, θ2 held) at θ2 = 0, no loads: a straight cantilever of length 2l.
    let arm = bare_arm(BEAM, 0.0, 0.0);
    let structure = arm.structure(HubCondition::Clamped).expect("structure");
    assert_eq!(structure.rigid_modes(), 0);
    let double = LinkSpec {
        length: 2.0 * BEAM.length,
        ..BEAM
    };
    for (k, (root, expected)) in beta_ls(&structure, &double, 6)
        .iter()
        .zip(cantilever_roots(6))
        .enumerate()
    {
        assert_relative(
            *root,
            expected,
            CLOSED_FORM_TOLERANCE,
            &format!("2l cantilever βL {}", k + 1),
        );
    }
}

#[test]
fn a_pinned_free_beam_without_hub_inertia_has_one_rigid_mode_and_the_tan_tanh_roots() {
    // Coordinates [w'(0), w(l), w'(l)]; w(0) = 0 (the pin), no rotary inertia at the pin.
    let pinned_free = BeamStructure::new(
        3,
        vec![Member {
            link: BEAM,
            ends: [
                row(3, &[]),
                row(3, &[(0, 1.0)]),
                row(3, &[(1, 1.0)]),
                row(3, &[(2, 1.0)]),
            ],
        }],
        vec![RigidBody {
            inertia: 0.0,
            motion: row(3, &[(0, 1.0)]),
        }],
    )
    .expect("a valid beam");
    assert_eq!(pinned_free.rigid_modes(), 1, "the rotation about the pin");
    let roots = beta_ls(&pinned_free, &BEAM, 5);
    for (k, (root, expected)) in roots.iter().zip(tan_tanh_roots(5)).enumerate() {
        assert_relative(
            *root,
            expected,
            CLOSED_FORM_TOLERANCE,
            &format!("pinned–free βl {}", k + 1),
        );
    }
    assert!((roots[0] - 3.92660).abs() < 5e-6, "{}", roots[0]);
}

#[test]
fn a_huge_payload_pins_the_tip_of_the_arm() {
    // M_p → ∞ holds link 2's tip still (J_p = 0 leaves it free to turn), with an error of
    // order (link mass / M_p) ~ 1e-13 here; the one mode that moves the payload goes to 0.
    let huge = 1e12;
    let arm = bare_arm(BEAM, huge, 0.0);
    // Hubs clamped: a straight beam of length 2l, clamped at the hub, pinned at the tip.
    let double = LinkSpec {
        length: 2.0 * BEAM.length,
        ..BEAM
    };
    // Its lowest mode is the payload bouncing on the cantilever's tip stiffness 3EI/L³.
    let clamped = arm.structure(HubCondition::Clamped).expect("structure");
    let omega = clamped.natural_frequencies(6).expect("frequencies");
    let tip_stiffness = 3.0 * BEAM.ei / double.length.powi(3);
    assert_relative(
        omega[0] * omega[0] * huge,
        tip_stiffness,
        CLOSED_FORM_TOLERANCE,
        "payload on the tip stiffness",
    );
    let pinned: Vec<f64> = omega[1..].iter().map(|&w| beta_l(&double, w)).collect();
    for (k, (root, expected)) in pinned.iter().zip(tan_tanh_roots(5)).enumerate() {
        assert_relative(
            *root,
            expected,
            CLOSED_FORM_TOLERANCE,
            &format!("clamped–pinned βL {}", k + 1),
        );
    }
    // Hubs free, no hub inertia: pinned at the hub, hinged at joint 2, pinned at the tip.
    // Modes antisymmetric about the hinge keep it still (each span pinned–pinned, βl = kπ);
    // symmetric ones free its shear (each span pinned–free, tan βl = tanh βl).
    let free = arm.structure(HubCondition::Free).expect("structure");
    assert_eq!(free.rigid_modes(), 2);
    let mut expected: Vec<f64> = (1..=3)
        .map(|k| k as f64 * std::f64::consts::PI)
        .chain(tan_tanh_roots(3))
        .collect();
    expected.sort_by(f64::total_cmp);
    for (k, (root, expected)) in beta_ls(&free, &BEAM, 6).iter().zip(expected).enumerate() {
        assert_relative(
            *root,
            expected,
            CLOSED_FORM_TOLERANCE,
            &format!("pinned–hinged–pinned βl {}", k + 1),
        );
    }
}

#[test]
fn a_vanishing_payload_tends_to_the_arm_without_payload() {
    // The frequencies move by O(M_p / m) as the payload goes to zero: no singular limit.
    let spec = Spec::paper();
    for theta2 in [0.0, 1.1] {
        let without = exact_frequencies(&spec, theta2, 6).expect("exact");
        let tiny = exact_frequencies(&spec.with_payload_mass(1e-12).expect("valid"), theta2, 6)
            .expect("exact");
        for (a, b) in without
            .hubs_free_hz
            .iter()
            .chain(&without.hubs_clamped_hz)
            .zip(tiny.hubs_free_hz.iter().chain(&tiny.hubs_clamped_hz))
        {
            assert_relative(*b, *a, CLOSED_FORM_TOLERANCE, "tiny payload");
            assert!(b <= a, "a payload cannot raise a frequency: {b} > {a}");
        }
    }
}

#[test]
fn the_arm_has_two_rigid_modes_with_free_hubs_and_none_with_clamped_hubs() {
    for theta2 in [
        0.0,
        0.4,
        std::f64::consts::FRAC_PI_2,
        2.5,
        std::f64::consts::PI,
    ] {
        let arm = ContinuousArm::new(&Spec::paper().with_payload_mass(0.05).unwrap(), theta2)
            .expect("arm");
        assert_eq!(arm.structure(HubCondition::Free).unwrap().rigid_modes(), 2);
        assert_eq!(
            arm.structure(HubCondition::Clamped).unwrap().rigid_modes(),
            0
        );
    }
}

#[test]
fn frequencies_are_even_in_theta2_and_free_hubs_cannot_tell_theta2_from_pi_minus_theta2() {
    // θ2 enters as cos θ2 (link 2's base moves by cos θ2 · w1(l1)) and sin² θ2 (the axial
    // inertia): even in θ2. With free hubs, reversing link 2's deflection and base angle maps
    // cos θ2 to −cos θ2, so θ2 and π − θ2 give the same frequencies; with θ2 held they differ.
    let spec = Spec::paper().with_payload_mass(0.07).unwrap();
    let theta2 = 0.8;
    let at = |angle: f64| exact_frequencies(&spec, angle, 6).expect("exact");
    let (plus, minus, mirrored) = (at(theta2), at(-theta2), at(std::f64::consts::PI - theta2));
    for (a, b) in plus.hubs_free_hz.iter().zip(&minus.hubs_free_hz) {
        assert_relative(*b, *a, 1e-12, "free, −θ2");
    }
    for (a, b) in plus.hubs_clamped_hz.iter().zip(&minus.hubs_clamped_hz) {
        assert_relative(*b, *a, 1e-12, "clamped, −θ2");
    }
    for (a, b) in plus.hubs_free_hz.iter().zip(&mirrored.hubs_free_hz) {
        assert_relative(*b, *a, 1e-12, "free, π − θ2");
    }
    assert!(
        (plus.hubs_clamped_hz[0] - mirrored.hubs_clamped_hz[0]).abs() > 1e-3,
        "clamped hubs see the fold: {} vs {}",
        plus.hubs_clamped_hz[0],
        mirrored.hubs_clamped_hz[0]
    );
}

#[test]
fn the_count_steps_by_one_at_each_reported_frequency() {
    // J(ω) just below and just above each root differs by exactly one: no root is skipped,
    // none is reported twice.
    let spec = Spec::paper().with_payload_mass(0.1).unwrap();
    let arm = ContinuousArm::new(&spec, 0.6).unwrap();
    for hubs in [HubCondition::Free, HubCondition::Clamped] {
        let structure = arm.structure(hubs).unwrap();
        let roots = structure.natural_frequencies(8).unwrap();
        for (k, &root) in roots.iter().enumerate() {
            let below = structure.eigenvalue_count(root * (1.0 - 1e-9)).unwrap();
            let above = structure.eigenvalue_count(root * (1.0 + 1e-9)).unwrap();
            assert_eq!(
                below,
                structure.rigid_modes() + k,
                "{hubs:?} root {}",
                k + 1
            );
            assert_eq!(above, below + 1, "{hubs:?} root {}", k + 1);
        }
    }
}

#[test]
fn bad_input_is_an_error_naming_the_cause() {
    let spec = Spec::paper();
    let message = |error: ExactError| error.to_string();
    assert!(message(exact_frequencies(&spec, f64::NAN, 6).unwrap_err()).contains("theta2"));
    assert!(message(exact_frequencies(&spec, 0.0, 0).unwrap_err()).contains("count"));
    let mut negative = spec.clone();
    negative.links[1].length = -0.5;
    assert!(message(exact_frequencies(&negative, 0.0, 6).unwrap_err()).contains("link[2].length"));
    let error = BeamStructure::new(
        1,
        vec![Member {
            link: LinkSpec {
                rho: f64::NAN,
                ..BEAM
            },
            ends: [row(1, &[]), row(1, &[]), row(1, &[(0, 1.0)]), row(1, &[])],
        }],
        vec![],
    )
    .unwrap_err();
    assert!(message(error).contains("member[1].rho"));
    let error = BeamStructure::new(
        2,
        vec![],
        vec![RigidBody {
            inertia: -1.0,
            motion: vec![1.0, 0.0],
        }],
    )
    .unwrap_err();
    assert!(message(error).contains("body[1].inertia"));
}
