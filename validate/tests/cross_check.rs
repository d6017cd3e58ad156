//! The generated closed form (`generated::modesN`) agrees with the independent numeric
//! energy-based model (`validate::model::numeric`, quadrature plus automatic differentiation) to
//! round-off: `M`, `f`, `g`, `T`, `U`, tip positions, tip accelerations and link normals at
//! 1000 seeded random states (and `T` is `½ Q̇ᵀ M Q̇` for either model's `M`, the kinetic
//! energy a run records) for every mode count, every tip-load preset and payloads 0 and
//! 0.1 kg; the same for the foreshortened kinematics (`generated::modesN_foreshortened` against
//! the numeric model with `spec.foreshortening`, MODEL.md "Foreshortening").
//!
//! Norm: for each quantity at each state, `‖generated − numeric‖_F / ‖numeric‖_F` (Frobenius,
//! i.e. Euclidean over all entries; absolute value for the scalar energies). The worst value
//! per quantity and configuration is printed (`--nocapture`) and must be ≤ 1e-10.

mod common;
use common::SplitMix64;
use model_spec::{ModalModel, Spec, TipLoadPreset};
use validate::model::generated::{
    supported_modes_text, BackendError, GeneratedModes2, GeneratedModes3,
    FORESHORTENED_MODES_PER_LINK, SUPPORTED_MODES_PER_LINK,
};
use validate::model::numeric::NumericModel;
use validate::model::{half_quadratic_form, Dynamics};
use validate::with_arm;

/// Largest accepted relative difference per quantity and state.
const TOLERANCE: f64 = 1e-10;
/// Random states per configuration.
const STATES: usize = 1000;

/// Names of the compared quantities, in the order of [`Worst::values`].
const QUANTITIES: [&str; 11] = [
    "M",
    "f",
    "g",
    "M (with bias)",
    "h (with M)",
    "T",
    "U",
    "tip p, normals",
    "tip p̈",
    "½ Q̇ᵀ M Q̇ (generated M)",
    "½ Q̇ᵀ M Q̇ (numeric M)",
];

/// Worst relative difference per quantity over the states of one configuration.
struct Worst {
    values: [f64; QUANTITIES.len()],
}

impl Worst {
    fn record(&mut self, quantity: usize, generated: &[f64], numeric: &[f64]) {
        let difference: f64 = generated
            .iter()
            .zip(numeric)
            .map(|(g, n)| (g - n) * (g - n))
            .sum();
        let norm: f64 = numeric.iter().map(|n| n * n).sum();
        let relative = (difference / norm).sqrt();
        assert!(
            relative.is_finite(),
            "{}: relative difference {relative} (numeric norm {norm})",
            QUANTITIES[quantity]
        );
        self.values[quantity] = self.values[quantity].max(relative);
    }
}

fn compare<const DOF: usize>(
    generated: &impl Dynamics<DOF>,
    numeric: &NumericModel<DOF>,
    seed: u64,
) -> Worst {
    let mut rng = SplitMix64(seed);
    let mut worst = Worst {
        values: [0.0; QUANTITIES.len()],
    };
    for _ in 0..STATES {
        let q: [f64; DOF] =
            std::array::from_fn(|k| rng.symmetric(if k < 2 { std::f64::consts::PI } else { 0.05 }));
        let qd: [f64; DOF] = std::array::from_fn(|_| rng.symmetric(5.0));
        let qdd: [f64; DOF] = std::array::from_fn(|_| rng.symmetric(50.0));

        let mass = numeric.mass_matrix(&q);
        let (rigid, coupling) = numeric.rigid_and_coupling_terms(&q, &qd);
        let bias: [f64; DOF] = std::array::from_fn(|k| rigid[k] + coupling[k]);
        let (generated_rigid, generated_coupling) = generated.rigid_and_coupling_terms(&q, &qd);
        let (generated_mass, generated_bias) = generated.mass_matrix_and_bias(&q, &qd);

        worst.record(
            0,
            generated.mass_matrix(&q).as_flattened(),
            mass.as_flattened(),
        );
        worst.record(1, &generated_rigid, &rigid);
        worst.record(2, &generated_coupling, &coupling);
        worst.record(3, generated_mass.as_flattened(), mass.as_flattened());
        worst.record(4, &generated_bias, &bias);
        worst.record(
            5,
            &[generated.kinetic_energy(&q, &qd)],
            &[numeric.kinetic_energy(&q, &qd)],
        );
        worst.record(
            6,
            &[generated.potential_energy(&q)],
            &[numeric.potential_energy(&q)],
        );
        let positions = [generated.tip_positions(&q), generated.link_normals(&q)];
        let expected = [numeric.tip_positions(&q), numeric.link_normals(&q)];
        worst.record(
            7,
            positions.as_flattened().as_flattened(),
            expected.as_flattened().as_flattened(),
        );
        worst.record(
            8,
            generated.tip_accelerations(&q, &qd, &qdd).as_flattened(),
            numeric.tip_accelerations(&q, &qd, &qdd).as_flattened(),
        );
        // What a run records as `T`: the quadratic form of `M` (the Hessian of `T` in `Q̇`),
        // against the quadrature of the energy.
        let kinetic = [numeric.kinetic_energy(&q, &qd)];
        worst.record(9, &[half_quadratic_form(&generated_mass, &qd)], &kinetic);
        worst.record(10, &[half_quadratic_form(&mass, &qd)], &kinetic);
    }
    worst
}

/// Generated = numeric for every mode count of one kinematics, every preset and two
/// payloads: the failures, one line each, and the worst difference per quantity printed.
fn agreement_of_the_kinematics(
    foreshortening: bool,
    mode_counts: &[usize],
    seed: u64,
) -> Vec<String> {
    let kinematics = if foreshortening {
        "foreshortened, "
    } else {
        ""
    };
    let mut failures = Vec::new();
    let mut overall = [0.0_f64; QUANTITIES.len()];
    for &modes in mode_counts {
        for preset in TipLoadPreset::ALL {
            for payload in [0.0, 0.1] {
                let spec = Spec::paper()
                    .with_modes_per_link(modes)
                    .and_then(|spec| spec.with_payload_mass(payload))
                    .expect("the paper's spec accepts the generated mode counts and payloads up to 0.1 kg")
                    .with_tip_loads(preset)
                    .with_foreshortening(foreshortening);
                let model = ModalModel::new(&spec).expect("the paper's spec has mode shapes");
                let seed = seed + 10 * modes as u64 + u64::from(payload > 0.0);
                let worst = with_arm!(&model, DOF, |generated| {
                    let numeric = NumericModel::<DOF>::new(&model).expect("DOF fits the model");
                    assert_eq!(numeric.foreshortening(), foreshortening);
                    compare::<DOF>(&generated.dynamics, &numeric, seed)
                })
                .expect("every listed mode count has generated code");
                let label =
                    format!("{kinematics}{modes} mode(s), {preset:?}, payload {payload} kg");
                let summary: Vec<String> = QUANTITIES
                    .iter()
                    .zip(&worst.values)
                    .map(|(name, value)| format!("{name} {value:.1e}"))
                    .collect();
                eprintln!("{label}: {}", summary.join(", "));
                for (index, value) in worst.values.iter().enumerate() {
                    overall[index] = overall[index].max(*value);
                    if *value > TOLERANCE {
                        failures.push(format!(
                            "{label}: {} differs by {value:e}",
                            QUANTITIES[index]
                        ));
                    }
                }
            }
        }
    }
    let summary: Vec<String> = QUANTITIES
        .iter()
        .zip(&overall)
        .map(|(name, value)| format!("{name} {value:.1e}"))
        .collect();
    eprintln!(
        "{kinematics}worst over all configurations: {}",
        summary.join(", ")
    );
    failures
}

#[test]
fn generated_closed_form_agrees_with_numeric_energy_model_at_random_states() {
    let failures = agreement_of_the_kinematics(false, &SUPPORTED_MODES_PER_LINK, 0xc0ff_ee00);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn foreshortened_closed_form_agrees_with_numeric_energy_model_at_random_states() {
    let failures = agreement_of_the_kinematics(true, &FORESHORTENED_MODES_PER_LINK, 0xf0e5_0000);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn with_arm_refuses_mode_counts_without_generated_code() {
    let spec = Spec::paper();
    let mut model = ModalModel::new(&spec).expect("the paper's spec has mode shapes");
    // A count no module exists for; the dispatcher must refuse it before building anything.
    let unsupported = SUPPORTED_MODES_PER_LINK.iter().max().expect("some module") + 1;
    model.spec.modes_per_link = unsupported.into();
    let result = with_arm!(&model, DOF, |_arm| DOF);
    assert_eq!(
        result,
        Err(BackendError::UnsupportedModesPerLink {
            modes_per_link: unsupported
        })
    );
    // The message names the counts that do have a module.
    let message = result.expect_err("the count is unsupported").to_string();
    assert!(
        message.contains(&format!(
            "modes_per_link` must be {}",
            supported_modes_text()
        )),
        "{message}"
    );
}

#[test]
fn with_arm_binds_the_module_of_the_models_mode_count() {
    for modes in SUPPORTED_MODES_PER_LINK {
        let spec = Spec::paper()
            .with_modes_per_link(modes)
            .expect("the paper's spec accepts the generated mode counts");
        let model = ModalModel::new(&spec).expect("the paper's spec has mode shapes");
        let dof = with_arm!(&model, DOF, |arm| {
            assert_eq!(arm.matrices.stiffness().len(), DOF);
            DOF
        });
        assert_eq!(dof, Ok(2 + 2 * modes));
    }
}

#[test]
fn generated_backend_refuses_a_model_with_another_mode_count() {
    let spec = Spec::paper()
        .with_modes_per_link(3)
        .expect("the paper's spec accepts 3 modes");
    let model = ModalModel::new(&spec).expect("the paper's spec has mode shapes");
    assert_eq!(
        GeneratedModes2::new(&model).map(|_| ()),
        Err(BackendError::DofMismatch {
            modes_per_link: 3,
            expected: 8,
            dof: 6
        })
    );
    assert!(GeneratedModes3::new(&model).is_ok());
}
