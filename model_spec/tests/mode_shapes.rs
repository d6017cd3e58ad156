//! The clamped–mass modes satisfy their boundary conditions, are orthonormal with the tip
//! loads, and reproduce the known limits (free tip, very heavy tip).

mod common;

use common::residuals;
use model_spec::frequency::{eigenvalue_count, frequency_function, frequency_roots};
use model_spec::{
    clamped_mass_modes, GaussLegendre, LinkSpec, ModalModel, Spec, TipLoad, TipLoadPreset,
};

/// Clamped–free roots `βl` of `1 + cos s cosh s = 0`.
const CLAMPED_FREE: [f64; 6] = [
    1.875_104_068_711_961,
    4.694_091_132_974_175,
    7.854_757_438_237_613,
    10.995_540_734_875_47,
    14.137_168_391_046_47,
    17.278_759_532_088_24,
];

/// Clamped–pinned roots `βl` of `tan s = tanh s`.
const CLAMPED_PINNED: [f64; 2] = [3.926_602_312_047_919, 7.068_582_745_628_732];

fn table_one_link() -> LinkSpec {
    LinkSpec {
        rho: 0.2,
        ei: 1.0,
        length: 0.5,
    }
}

#[test]
fn free_tip_roots_are_the_cantilever_values() {
    let modes = clamped_mass_modes(&table_one_link(), TipLoad::default(), 6).unwrap();
    let beta_l: Vec<f64> = modes.modes.iter().map(|m| m.beta_l).collect();
    // The five-digit values.
    for (found, printed) in beta_l.iter().zip([1.87510, 4.69409, 7.85476]) {
        assert!((found - printed).abs() < 5e-6, "{found} vs {printed}");
    }
    // And the full-precision roots of 1 + cos s cosh s = 0.
    for (found, exact) in beta_l.iter().zip(CLAMPED_FREE) {
        assert!((found - exact).abs() < 1e-12, "{found} vs {exact}");
    }
}

#[test]
fn free_tip_frequencies_follow_beta_squared() {
    let link = table_one_link();
    let modes = clamped_mass_modes(&link, TipLoad::default(), 3).unwrap();
    for mode in &modes.modes {
        let expected = mode.beta * mode.beta * (link.ei / link.rho).sqrt();
        assert_eq!(mode.omega, expected);
        assert_eq!(mode.beta, mode.beta_l / link.length);
    }
}

#[test]
fn paper_spec_modes_satisfy_every_condition_for_all_mode_counts_presets_and_payloads() {
    let rule = GaussLegendre::modal();
    let mut worst = common::Residuals::default();
    for preset in TipLoadPreset::ALL {
        for payload in [0.0, 0.1] {
            for n in 1..=6 {
                let spec = Spec::paper()
                    .with_tip_loads(preset)
                    .with_payload_mass(payload)
                    .unwrap()
                    .with_modes_per_link(n)
                    .unwrap();
                let model = ModalModel::new(&spec).unwrap();
                for (index, link) in model.links.iter().enumerate() {
                    let r = residuals(link, &rule);
                    r.assert_within_tolerances(&format!(
                        "{preset}, payload {payload} kg, {n} modes, link {}",
                        index + 1
                    ));
                    worst = worst.max(r);
                }
            }
        }
    }
    eprintln!("largest residuals over the paper spec: {worst:?}");
}

#[test]
fn fewer_modes_are_a_prefix_of_more_modes() {
    let spec = Spec::paper().with_payload_mass(0.04).unwrap();
    let six = ModalModel::new(&spec.with_modes_per_link(6).unwrap()).unwrap();
    for n in 1..6 {
        let fewer = ModalModel::new(&spec.with_modes_per_link(n).unwrap()).unwrap();
        for link in 0..2 {
            assert_eq!(fewer.links[link].modes[..], six.links[link].modes[..n]);
        }
    }
}

#[test]
fn every_mode_has_positive_base_curvature() {
    for preset in TipLoadPreset::ALL {
        let spec = Spec::paper()
            .with_tip_loads(preset)
            .with_modes_per_link(6)
            .unwrap();
        let model = ModalModel::new(&spec).unwrap();
        for link in &model.links {
            for mode in &link.modes {
                assert!(mode.ddphi(0.0) > 0.0);
            }
        }
    }
}

#[test]
fn sixth_mode_derivatives_are_mutually_consistent_integrals() {
    // φ^(k)(x) − φ^(k)(0) = ∫₀ˣ φ^(k+1): catches any cancellation in one of the four forms,
    // at the tip where cosh and sinh are largest.
    let rule = GaussLegendre::new(32, 8);
    for tip in [
        TipLoad::default(),
        TipLoad {
            mass: 1.1,
            inertia: 0.0483,
        },
        TipLoad {
            mass: 0.1,
            inertia: 0.0,
        },
    ] {
        let modes = clamped_mass_modes(&table_one_link(), tip, 6).unwrap();
        let mode = &modes.modes[5];
        let l = modes.link.length;
        for x in [0.1, 0.25, 0.4, 0.5] {
            for k in 0..3 {
                let scale = (0..=200)
                    .map(|i| mode.derivatives(l * i as f64 / 200.0)[k].abs())
                    .fold(0.0, f64::max);
                let integral = rule.integrate(0.0, x, |t| mode.derivatives(t)[k + 1]);
                let change = mode.derivatives(x)[k] - mode.derivatives(0.0)[k];
                assert!(
                    (change - integral).abs() < 1e-12 * scale,
                    "derivative {k} at x = {x}: {change} vs {integral}"
                );
            }
        }
    }
}

#[test]
fn heavy_tip_mass_lowers_the_first_mode_to_the_massless_beam_spring() {
    // M_E = 10⁴ m, I_E = 0: the beam is a massless spring 3EI/l³ under the tip mass, with the
    // beam's own mass entering as Rayleigh's 33/140 m.
    let link = table_one_link();
    let m = link.mass();
    let l = link.length;
    let tip_mass = 1e4 * m;
    let modes = clamped_mass_modes(
        &link,
        TipLoad {
            mass: tip_mass,
            inertia: 0.0,
        },
        3,
    )
    .unwrap();
    let omega2 = modes.modes[0].omega.powi(2);
    let spring = 3.0 * link.ei / l.powi(3);
    assert!((omega2 / (spring / tip_mass) - 1.0).abs() < 1e-4);
    let rayleigh = spring / (tip_mass + 33.0 / 140.0 * m);
    assert!(
        (omega2 / rayleigh - 1.0).abs() < 1e-8,
        "{omega2} vs {rayleigh}"
    );
    residuals(&modes, &GaussLegendre::modal()).assert_within_tolerances("M_E = 1e4 m");
}

#[test]
fn heavy_tip_mass_pins_the_tip_for_the_higher_modes() {
    let link = table_one_link();
    let mut previous_error = f64::INFINITY;
    for ratio in [1e2, 1e3, 1e4] {
        let tip = TipLoad {
            mass: ratio * link.mass(),
            inertia: 0.0,
        };
        let modes = clamped_mass_modes(&link, tip, 3).unwrap();
        let error = modes.modes[1..]
            .iter()
            .zip(CLAMPED_PINNED)
            .map(|(mode, pinned)| (mode.beta_l - pinned).abs())
            .fold(0.0, f64::max);
        assert!(error < previous_error, "converges as the mass grows");
        previous_error = error;
    }
    // From above, roughly like 1/μ.
    assert!(previous_error < 1e-3, "{previous_error}");
}

#[test]
fn root_search_finds_every_sign_change_of_a_dense_scan() {
    // For loads from none to 10⁴ link masses (and inertias), the roots found are exactly the
    // sign changes of the frequency function on a grid of step 1e-3.
    for (mass_ratio, inertia_ratio) in [
        (0.0, 0.0),
        (11.0, 0.96),
        (1.0, 0.0),
        (0.0, 1.0),
        (1e4, 0.0),
        (1e4, 1e4),
        (0.0, 1e4),
        (3.0, 0.02),
    ] {
        let roots = frequency_roots(mass_ratio, inertia_ratio, 6).unwrap();
        let end = roots[5] + 0.5 * (roots[5] - roots[4]);
        let mut changes = Vec::new();
        let mut previous = (0.0, frequency_function(0.0, mass_ratio, inertia_ratio));
        let steps = (end / 1e-3).ceil() as usize;
        for i in 1..=steps {
            let s = end * i as f64 / steps as f64;
            let f = frequency_function(s, mass_ratio, inertia_ratio);
            if f.signum() != previous.1.signum() {
                changes.push((previous.0, s));
            }
            previous = (s, f);
        }
        assert_eq!(
            changes.len(),
            6,
            "μ = {mass_ratio}, ι = {inertia_ratio}: {changes:?}"
        );
        for (root, (lo, hi)) in roots.iter().zip(&changes) {
            assert!(lo <= root && root <= hi, "root {root} not in [{lo}, {hi}]");
            assert!(frequency_function(*root, mass_ratio, inertia_ratio).abs() < 1e-13);
        }
        for (k, root) in roots.iter().enumerate() {
            assert_eq!(
                eigenvalue_count(root * (1.0 - 1e-9), mass_ratio, inertia_ratio),
                k
            );
            assert_eq!(
                eigenvalue_count(root * (1.0 + 1e-9), mass_ratio, inertia_ratio),
                k + 1
            );
        }
    }
}

#[test]
fn tip_loads_lower_every_root() {
    let free = frequency_roots(0.0, 0.0, 6).unwrap();
    for (mass_ratio, inertia_ratio) in [(0.5, 0.0), (0.0, 0.5), (2.0, 0.3)] {
        let loaded = frequency_roots(mass_ratio, inertia_ratio, 6).unwrap();
        for (l, f) in loaded.iter().zip(&free) {
            assert!(l < f);
        }
    }
}

#[test]
fn paper_spec_frequencies() {
    // Printed for the report; the checks are the residual tests above.
    for preset in TipLoadPreset::ALL {
        for payload in [0.0, 0.1] {
            let spec = Spec::paper()
                .with_tip_loads(preset)
                .with_payload_mass(payload)
                .unwrap()
                .with_modes_per_link(6)
                .unwrap();
            let model = ModalModel::new(&spec).unwrap();
            for (i, link) in model.links.iter().enumerate() {
                let values: Vec<String> = link
                    .modes
                    .iter()
                    .map(|m| format!("{:.10}", m.beta_l))
                    .collect();
                eprintln!(
                    "{preset} M_p = {payload}: link {} βl = {}",
                    i + 1,
                    values.join(", ")
                );
                assert!(link.modes.windows(2).all(|w| w[0].beta_l < w[1].beta_l));
            }
        }
    }
}

#[test]
fn extreme_tip_loads_still_satisfy_every_condition() {
    // Tip masses and inertias from none to 10⁴ times the link's (ι = I_E / (ρ l³)).
    let link = table_one_link();
    let m = link.mass();
    let rule = GaussLegendre::modal();
    let mut worst = common::Residuals::default();
    for mass_ratio in [0.0, 1.0, 1e2, 1e4] {
        for inertia_ratio in [0.0, 1.0, 1e2, 1e4] {
            let tip = TipLoad {
                mass: mass_ratio * m,
                inertia: inertia_ratio * m * link.length.powi(2),
            };
            let modes = clamped_mass_modes(&link, tip, 6).unwrap();
            let r = residuals(&modes, &rule);
            r.assert_within_tolerances(&format!("μ = {mass_ratio}, ι = {inertia_ratio}"));
            worst = worst.max(r);
        }
    }
    eprintln!("largest residuals over extreme tip loads: {worst:?}");
}
