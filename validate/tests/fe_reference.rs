//! The time response against the geometrically exact finite-element reference committed in
//! `validate/reference/data/` (Exudyn; `validate/reference/README.md`): the paper's bang-bang
//! at 0 and 100 g with Kelvin–Voigt bending damping `β = 1e-4 s` on both sides (`D = β K` on
//! the modal coordinates). The bounds are the distances measured for the paper's kinematics
//! and for the foreshortened ones (`docs/ACCURACY.md`, "Time domain"), so that a regression
//! of the model shows.

use model_spec::{DampingSpec, Experiment, ModalModel, Spec, TipLoadPreset};
use validate::simulate::{simulate, SimulationOptions};
use validate::studies::reference::{ReferenceRun, WindowDistance};

/// The reference's Kelvin–Voigt damping time, s.
const BETA: f64 = 1e-4;

fn reference(payload_grams: u32) -> ReferenceRun {
    let path = format!(
        "{}/reference/data/fe_bang_bang_{payload_grams}g.csv",
        env!("CARGO_MANIFEST_DIR")
    );
    ReferenceRun::from_csv_str(&std::fs::read_to_string(&path).expect("the committed reference"))
        .expect("a valid reference file")
}

/// The paper's run of the generated model (`preset`, `modes` per link, payload, the paper's
/// or the foreshortened kinematics) with `damping.kelvin_voigt = β`, against the reference
/// over `[0, 0.3]`, `[0, 1]` and `[0, 2]` s.
fn distances(
    preset: TipLoadPreset,
    modes: usize,
    payload_grams: u32,
    foreshortening: bool,
) -> Vec<WindowDistance> {
    let spec = Spec::paper()
        .with_modes_per_link(modes)
        .and_then(|spec| spec.with_payload_mass(f64::from(payload_grams) * 1e-3))
        .and_then(|spec| spec.with_damping(DampingSpec::KelvinVoigt(BETA)))
        .expect("a valid spec")
        .with_tip_loads(preset)
        .with_foreshortening(foreshortening);
    let model = ModalModel::new(&spec).expect("mode shapes");
    let experiment = Experiment::paper();
    let step = if modes <= 2 { experiment.step } else { 2.5e-4 };
    let options = SimulationOptions::new(step, 2.0);
    let reference = reference(payload_grams);
    validate::with_arm!(&model, DOF, |arm| {
        let run =
            simulate(&arm, &experiment.torque, [0.0; DOF], [0.0; DOF], &options).expect("the run");
        reference.distance(&model, &run, &[0.3, 1.0, 2.0])
    })
    .expect("a generated module")
}

/// The largest `|Δθ1|`, `|Δθ2|` over `[0, 1]` s measured for the paper's kinematics (2 and 3
/// modes, `physical` and `hinged`), rad, rounded up: 0 g 43.7 and 39.7 mrad, 100 g 75.5 and
/// 65.1 mrad (docs/ACCURACY.md, "Time domain").
const PAPER_KINEMATICS_BOUND: [(u32, [f64; 2]); 2] = [(0, [0.045, 0.041]), (100, [0.077, 0.067])];

#[test]
fn the_paper_kinematics_stay_within_their_measured_distance_of_the_reference() {
    for (payload, bound) in PAPER_KINEMATICS_BOUND {
        for preset in [TipLoadPreset::Physical, TipLoadPreset::Hinged] {
            for modes in [2, 3] {
                let windows = distances(preset, modes, payload, false);
                let first_second = windows[1];
                assert_eq!(first_second.window_s, 1.0);
                for (joint, (&distance, &limit)) in
                    first_second.theta_rad.iter().zip(&bound).enumerate()
                {
                    assert!(
                        distance <= limit,
                        "{payload} g {preset:?} {modes} modes: θ{} {distance:.4} rad beyond {limit}",
                        joint + 1
                    );
                }
                for window in &windows {
                    println!(
                        "{payload} g {preset:?} {modes} modes [0, {}] s: θ1 {:.2} mrad, θ2 {:.2} mrad, v1 {:.2} mm, v2 {:.2} mm",
                        window.window_s,
                        1e3 * window.theta_rad[0],
                        1e3 * window.theta_rad[1],
                        1e3 * window.tip_deflection_m[0],
                        1e3 * window.tip_deflection_m[1]
                    );
                }
            }
        }
    }
}

/// The largest `|Δθ1|`, `|Δθ2|` over `[0, 1]` s measured for the foreshortened model, rad,
/// rounded up: with 2 modes per link `physical` 2.56 and 32.4 mrad at 0 g, 0.88 and 32.5 at
/// 100 g; `hinged` 1.91 and 15.1 at 0 g, 0.39 and 14.6 at 100 g (docs/ACCURACY.md). The θ2
/// difference lies in the first 0.3 s and shrinks with more modes.
const FORESHORTENED_BOUND: [(TipLoadPreset, u32, [f64; 2]); 4] = [
    (TipLoadPreset::Physical, 0, [0.0027, 0.033]),
    (TipLoadPreset::Physical, 100, [0.0010, 0.033]),
    (TipLoadPreset::Hinged, 0, [0.0020, 0.0155]),
    (TipLoadPreset::Hinged, 100, [0.0005, 0.0150]),
];

/// The foreshortened model (untruncated kinematics, the second-order joint rotation and the
/// curvature strain) brings θ1 within 3 mrad of the reference over the first second, where
/// the paper's kinematics are 40 to 75 mrad away.
#[test]
fn foreshortening_brings_theta1_within_a_few_milliradians_of_the_reference() {
    for (preset, payload, bound) in FORESHORTENED_BOUND {
        // One mode per link, for the table of docs/ACCURACY.md (no bound: `physical` with one
        // mode per link is far from converged).
        for window in &distances(preset, 1, payload, true) {
            println!(
                "foreshortened, {payload} g {preset:?}, 1 mode, [0, {}] s: θ1 {:.2} mrad, θ2 {:.2} mrad",
                window.window_s,
                1e3 * window.theta_rad[0],
                1e3 * window.theta_rad[1]
            );
        }
        let windows = distances(preset, 2, payload, true);
        let paper = distances(preset, 2, payload, false);
        for window in &windows {
            println!(
                "foreshortened, {payload} g {preset:?}, 2 modes, [0, {}] s: θ1 {:.2} mrad, θ2 {:.2} mrad, v1 {:.2} mm, v2 {:.2} mm",
                window.window_s,
                1e3 * window.theta_rad[0],
                1e3 * window.theta_rad[1],
                1e3 * window.tip_deflection_m[0],
                1e3 * window.tip_deflection_m[1]
            );
        }
        let first_second = windows[1];
        for (joint, (&distance, &limit)) in first_second.theta_rad.iter().zip(&bound).enumerate() {
            assert!(
                distance <= limit,
                "{payload} g {preset:?}: θ{} {distance:.4} rad beyond {limit}",
                joint + 1
            );
        }
        assert!(
            first_second.theta_rad[0] * 5.0 < paper[1].theta_rad[0],
            "{payload} g {preset:?}: θ1 {} against the paper's kinematics' {}",
            first_second.theta_rad[0],
            paper[1].theta_rad[0]
        );
    }
}
