//! The assumed-modes model linearised at rest against the exact continuous arm
//! (`validate::studies::convergence`): the Rayleigh–Ritz property over a seeded sweep, the
//! route to `M(Q₀)` for mode counts beyond the generated code, and what the study shows.

mod common;
use common::SplitMix64;

use model_spec::{ModalModel, Spec, TipLoadPreset, MAX_MODES_PER_LINK};
use validate::linear::exact::exact_frequencies;
use validate::linear::modal::{HubCondition, ModalSystem, HUB_COORDINATES};
use validate::linear::modal_report::linear_summary;
use validate::model::numeric::NumericModel;
use validate::model::{Dynamics, ModelMatrices};
use validate::studies::convergence::{convergence_study, linearised_frequencies};

/// Relative round-off allowed in the Rayleigh–Ritz inequalities: the assumed-modes side
/// carries the quadrature of the mode shapes and two eigensolvers, the exact side its
/// eigenvalue count; both are good to ~1e-13.
const ROUND_OFF: f64 = 1e-11;

#[test]
fn assumed_modes_frequencies_bound_the_exact_ones_from_above_and_fall_as_modes_are_added() {
    // Presets × 1..=6 modes × payloads in [0, 0.1] kg × θ2 in [0, π] × both hub conditions;
    // the corners of the range and seeded random points inside it.
    let mut rng = SplitMix64(0xacc0_7a1e);
    let mut configurations = vec![(0.0, 0.0), (0.1, std::f64::consts::PI), (0.1, 0.0)];
    for _ in 0..5 {
        let payload = 0.05 + rng.symmetric(0.05);
        let theta2 = std::f64::consts::FRAC_PI_2 + rng.symmetric(std::f64::consts::FRAC_PI_2);
        configurations.push((payload, theta2));
    }
    let mut checked = 0;
    for (payload, theta2) in configurations {
        let spec = Spec::paper()
            .with_payload_mass(payload)
            .expect("valid payload");
        let exact = exact_frequencies(&spec, theta2, 2 * MAX_MODES_PER_LINK).expect("exact");
        for preset in TipLoadPreset::ALL {
            let mut previous: Option<(Vec<f64>, Vec<f64>)> = None;
            for n in 1..=MAX_MODES_PER_LINK {
                let variant = spec
                    .with_tip_loads(preset)
                    .with_modes_per_link(n)
                    .expect("valid");
                let assumed = linearised_frequencies(&variant, theta2)
                    .expect("linearised")
                    .frequencies;
                let label = format!("{preset}, {n} modes, {payload:.4} kg, θ2 = {theta2:.4}");
                for (case, assumed, exact) in [
                    ("free", &assumed.hubs_free_hz, &exact.hubs_free_hz),
                    ("clamped", &assumed.hubs_clamped_hz, &exact.hubs_clamped_hz),
                ] {
                    assert_eq!(assumed.len(), 2 * n, "{label}, {case}");
                    for (k, (a, e)) in assumed.iter().zip(exact.iter()).enumerate() {
                        assert!(
                            *a >= e * (1.0 - ROUND_OFF),
                            "{label}, hubs {case}, mode {}: assumed {a} Hz below exact {e} Hz",
                            k + 1
                        );
                        checked += 1;
                    }
                }
                if let Some((free, clamped)) = &previous {
                    for (case, fewer, more) in [
                        ("free", free, &assumed.hubs_free_hz),
                        ("clamped", clamped, &assumed.hubs_clamped_hz),
                    ] {
                        for (k, (f, m)) in fewer.iter().zip(more.iter()).enumerate() {
                            assert!(
                                *m <= f * (1.0 + ROUND_OFF),
                                "{label}, hubs {case}, mode {}: rose from {f} to {m} Hz",
                                k + 1
                            );
                        }
                    }
                }
                previous = Some((assumed.hubs_free_hz, assumed.hubs_clamped_hz));
            }
        }
    }
    assert_eq!(checked, 8 * 3 * 2 * (2 + 4 + 6 + 8 + 10 + 12));
}

#[test]
fn the_numeric_route_gives_the_generated_model_s_frequencies_where_both_exist() {
    // For the mode counts of the generated modules the study's M(Q₀) (numeric model) and
    // `flexarm modal`'s (generated closed form) are the same matrix, so the frequencies agree.
    for n in generated::MODULES {
        let spec = Spec::paper()
            .with_payload_mass(0.04)
            .unwrap()
            .with_modes_per_link(n)
            .unwrap();
        let theta2 = 0.9;
        let study = linearised_frequencies(&spec, theta2)
            .expect("linearised")
            .frequencies;
        let model = ModalModel::new(&spec).unwrap();
        let summary = validate::with_arm!(&model, D, |arm| {
            let mut q = [0.0; D];
            q[1] = theta2;
            linear_summary(&arm, &q, n)
        })
        .expect("generated module")
        .expect("summary");
        let generated_free: Vec<f64> = summary.hubs_free.iter().map(|m| m.natural_hz).collect();
        for (a, b) in study
            .hubs_free_hz
            .iter()
            .zip(&generated_free)
            .chain(study.hubs_clamped_hz.iter().zip(&summary.hubs_clamped_hz))
        {
            assert!((a - b).abs() <= 1e-9 * b, "{n} modes: {a} vs {b}");
        }
    }
}

#[test]
fn forty_quadrature_points_resolve_six_modes_per_link() {
    // The sixth modes reach βl ≈ 17; the numeric model's default 40 points per link must give
    // the same linearised frequencies as 80, to the round-off of a 14-coordinate generalised
    // eigenproblem whose frequencies span four decades (measured: 7e-12).
    const DOF: usize = 2 + 2 * MAX_MODES_PER_LINK;
    for preset in TipLoadPreset::ALL {
        let spec = Spec::paper()
            .with_tip_loads(preset)
            .with_modes_per_link(MAX_MODES_PER_LINK)
            .unwrap();
        let theta2 = 0.5;
        let default = linearised_frequencies(&spec, theta2).unwrap().frequencies;
        let model = ModalModel::new(&spec).unwrap();
        let fine = NumericModel::<DOF>::with_quadrature_points(&model, 80).unwrap();
        let matrices = ModelMatrices::<DOF>::from_modal(&model).unwrap();
        let mut rest = [0.0; DOF];
        rest[1] = theta2;
        let linearised = ModalSystem {
            mass: fine.mass_matrix(&rest),
            stiffness: *matrices.stiffness(),
            damping: *matrices.damping(),
            rigid_coordinates: HUB_COORDINATES,
        };
        for (hubs, coarse) in [
            (HubCondition::Free, &default.hubs_free_hz),
            (HubCondition::Clamped, &default.hubs_clamped_hz),
        ] {
            let fine_hz: Vec<f64> = linearised
                .natural_modes(hubs)
                .unwrap()
                .iter()
                .map(|m| m.frequency_hz)
                .collect();
            for (a, b) in coarse.iter().zip(&fine_hz) {
                assert!((a - b).abs() <= 1e-10 * b, "{preset} {hubs:?}: {a} vs {b}");
            }
        }
    }
}

#[test]
fn the_study_has_every_preset_and_mode_count_with_signed_relative_errors() {
    let spec = Spec::paper().with_payload_mass(0.1).unwrap();
    let study = convergence_study(&spec, 0.0).expect("study");
    assert_eq!(study.exact.hubs_free_hz.len(), 2 * MAX_MODES_PER_LINK);
    assert_eq!(
        study.assumed_modes.len(),
        TipLoadPreset::ALL.len() * MAX_MODES_PER_LINK
    );
    for preset in TipLoadPreset::ALL {
        for n in 1..=MAX_MODES_PER_LINK {
            let row = study.row(preset, n).expect("row");
            for (assumed, exact, error) in [
                (
                    &row.hubs_free_hz,
                    &study.exact.hubs_free_hz,
                    &row.hubs_free_error,
                ),
                (
                    &row.hubs_clamped_hz,
                    &study.exact.hubs_clamped_hz,
                    &row.hubs_clamped_error,
                ),
            ] {
                assert_eq!(error.len(), 2 * n);
                for k in 0..2 * n {
                    let expected = (assumed[k] - exact[k]) / exact[k];
                    assert!((error[k] - expected).abs() <= 1e-15 * expected.abs().max(1e-300));
                }
            }
            let step = row.max_stable_step_s.expect("damped modes limit the step");
            assert!(step > 0.0 && step.is_finite());
        }
    }
    assert!(convergence_study(&spec, f64::NAN).is_err());
}

#[test]
fn hinged_converges_for_free_hubs_and_physical_for_clamped_hubs() {
    // The claims of docs/ACCURACY.md, at 0 and 100 g and two joint angles: with 2 modes per
    // link the hinged basis has the four lowest hubs-free frequencies within 1e-4, where
    // physical misses one of them by more than 5 %; with the hubs held it is the other way
    // round, and hinged stays a percent off even with 6 modes.
    for payload in [0.0, 0.1] {
        for theta2 in [0.0, 1.0] {
            let spec = Spec::paper().with_payload_mass(payload).unwrap();
            let study = convergence_study(&spec, theta2).expect("study");
            let worst = |preset: TipLoadPreset, n: usize, free: bool| {
                let row = study.row(preset, n).expect("row");
                let errors = if free {
                    &row.hubs_free_error
                } else {
                    &row.hubs_clamped_error
                };
                errors[..4].iter().fold(0.0_f64, |a, &e| a.max(e.abs()))
            };
            let label = format!("{payload} kg, θ2 = {theta2}");
            assert!(worst(TipLoadPreset::Hinged, 2, true) < 1e-4, "{label}");
            assert!(worst(TipLoadPreset::Physical, 2, true) > 5e-2, "{label}");
            assert!(worst(TipLoadPreset::Physical, 3, false) < 1e-5, "{label}");
            assert!(worst(TipLoadPreset::Hinged, 6, false) > 1e-2, "{label}");
        }
    }
}

#[test]
fn the_hinged_basis_keeps_the_papers_step_stable_with_three_modes() {
    // simulate's check refuses 1 ms for physical with 3 modes per link (limit 0.72 ms); with
    // the hinged basis the same check allows it (limit 5.3 ms).
    let step = |preset: TipLoadPreset| {
        let spec = Spec::paper()
            .with_tip_loads(preset)
            .with_modes_per_link(3)
            .unwrap();
        linearised_frequencies(&spec, 0.0)
            .unwrap()
            .max_stable_step_s
            .expect("limited")
    };
    assert!(step(TipLoadPreset::Physical) < 1e-3);
    assert!(step(TipLoadPreset::Hinged) > 1e-3);
}
