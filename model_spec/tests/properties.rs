//! Property tests: random valid specs give modes that satisfy every condition; random invalid
//! specs and random text give errors, never panics.

mod common;

use common::residuals;
use model_spec::{
    clamped_mass_modes, DampingSpec, Experiment, GaussLegendre, LinkSpec, ModalModel, ModesPerLink,
    Spec, TipLoad, TipLoadPreset,
};
use proptest::prelude::*;

/// A log-uniform positive number in `[lo, hi]`.
fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.ln()..hi.ln()).prop_map(f64::exp)
}

/// Zero a quarter of the time, else log-uniform in `[lo, hi]`.
fn zero_or(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![1 => Just(0.0), 3 => log_uniform(lo, hi)]
}

fn link() -> impl Strategy<Value = LinkSpec> {
    (
        log_uniform(0.05, 5.0),
        log_uniform(0.1, 100.0),
        log_uniform(0.1, 2.0),
    )
        .prop_map(|(rho, ei, length)| LinkSpec { rho, ei, length })
}

fn valid_spec() -> impl Strategy<Value = Spec> {
    (
        (link(), link()),
        (zero_or(1e-4, 0.1), zero_or(1e-4, 0.1), zero_or(1e-2, 5.0)),
        (zero_or(1e-3, 1.0), zero_or(1e-5, 1e-2)),
        1usize..=6,
        prop_oneof![
            Just(TipLoadPreset::Physical),
            Just(TipLoadPreset::AsPrinted),
            Just(TipLoadPreset::Hinged)
        ],
        0.0..0.5f64,
    )
        .prop_map(
            |((l1, l2), (j1, j2, motor), (payload, payload_inertia), n, preset, factor)| {
                let mut spec = Spec::paper();
                spec.name = "random".to_string();
                spec.links = vec![l1, l2];
                spec.hub.inertia = vec![j1, j2];
                spec.hub.motor_mass = vec![motor];
                spec.payload.mass = payload;
                spec.payload.inertia = payload_inertia;
                spec.modes_per_link = ModesPerLink::Every(n);
                spec.tip_loads = preset;
                spec.damping = DampingSpec::SqrtStiffnessFactor(factor);
                spec
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn random_valid_specs_give_modes_that_satisfy_every_condition(spec in valid_spec()) {
        let model = ModalModel::new(&spec).unwrap();
        let rule = GaussLegendre::modal();
        for (index, link) in model.links.iter().enumerate() {
            prop_assert_eq!(Some(link.modes.len()), spec.modes_per_link.uniform());
            residuals(link, &rule).assert_within_tolerances(&format!("link {}", index + 1));
            prop_assert!(link.modes.windows(2).all(|w| w[0].beta_l < w[1].beta_l));
            prop_assert!(link.modes.iter().all(|m| m.ddphi(0.0) > 0.0));
        }
        // The text form reads back to the same spec.
        prop_assert_eq!(Spec::from_toml_str(&spec.to_toml()).unwrap(), spec);
    }

    #[test]
    fn tip_loads_up_to_ten_thousand_link_masses_give_valid_modes(
        mass_ratio in zero_or(1e-3, 1e4),
        inertia_ratio in zero_or(1e-3, 1e4),
        n in 1usize..=6,
    ) {
        let link = LinkSpec { rho: 0.2, ei: 1.0, length: 0.5 };
        let m = link.mass();
        let tip = TipLoad { mass: mass_ratio * m, inertia: inertia_ratio * m * 0.25 };
        let modes = clamped_mass_modes(&link, tip, n).unwrap();
        residuals(&modes, &GaussLegendre::modal())
            .assert_within_tolerances(&format!("μ = {mass_ratio}, ι = {inertia_ratio}"));
    }
}

/// Which field a corruption hits, and the bad value.
#[derive(Clone, Debug)]
enum Corruption {
    Link {
        index: usize,
        field: usize,
        value: f64,
    },
    NonNegative {
        field: usize,
        value: f64,
    },
    GearRatio {
        index: usize,
        value: f64,
    },
    Modes(usize),
}

fn bad_positive() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(-0.0),
        -1e3..-1e-9f64,
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY)
    ]
}

fn bad_non_negative() -> impl Strategy<Value = f64> {
    prop_oneof![
        -1e3..-1e-9f64,
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY)
    ]
}

fn corruption() -> impl Strategy<Value = Corruption> {
    prop_oneof![
        (0usize..2, 0usize..3, bad_positive()).prop_map(|(index, field, value)| Corruption::Link {
            index,
            field,
            value
        }),
        (0usize..7, bad_non_negative())
            .prop_map(|(field, value)| Corruption::NonNegative { field, value }),
        (0usize..2, bad_positive())
            .prop_map(|(index, value)| Corruption::GearRatio { index, value }),
        prop_oneof![Just(0usize), 7usize..1000].prop_map(Corruption::Modes),
    ]
}

/// Applies the corruption and returns the field name the error must carry.
fn corrupt(spec: &mut Spec, corruption: &Corruption) -> String {
    match *corruption {
        Corruption::Link {
            index,
            field,
            value,
        } => {
            let link = &mut spec.links[index];
            let (slot, name) = match field {
                0 => (&mut link.rho, "rho"),
                1 => (&mut link.ei, "ei"),
                _ => (&mut link.length, "length"),
            };
            *slot = value;
            format!("link[{}].{name}", index + 1)
        }
        Corruption::NonNegative { field: 5, value } => {
            spec.damping = DampingSpec::SqrtStiffnessFactor(value);
            "damping.sqrt_stiffness_factor".to_string()
        }
        Corruption::NonNegative { field: 6, value } => {
            spec.damping = DampingSpec::Ratio(value);
            "damping.ratio".to_string()
        }
        Corruption::NonNegative { field, value } => {
            let (slot, name) = match field {
                0 => (&mut spec.hub.inertia[0], "hub.inertia[1]"),
                1 => (&mut spec.hub.inertia[1], "hub.inertia[2]"),
                2 => (&mut spec.hub.motor_mass[0], "hub.motor2_mass"),
                3 => (&mut spec.payload.mass, "payload.mass"),
                _ => (&mut spec.payload.inertia, "payload.inertia"),
            };
            *slot = value;
            name.to_string()
        }
        Corruption::GearRatio { index, value } => {
            spec.hub.gear_ratio[index] = value;
            format!("hub.gear_ratio[{}]", index + 1)
        }
        Corruption::Modes(n) => {
            spec.modes_per_link = ModesPerLink::Every(n);
            "modes_per_link".to_string()
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn random_invalid_specs_are_errors_naming_the_field(
        spec in valid_spec(),
        corruption in corruption(),
    ) {
        let mut spec = spec;
        let field = corrupt(&mut spec, &corruption);
        let error = spec.validate().unwrap_err();
        prop_assert_eq!(error.field(), Some(field.as_str()));
        prop_assert!(ModalModel::new(&spec).is_err());
        // The same spec written as TOML (nan and inf are TOML literals) fails the same way.
        let message = Spec::from_toml_str(&spec.to_toml()).unwrap_err().to_string();
        prop_assert!(message.starts_with(&format!("{field}: ")), "{}", message);
    }

    #[test]
    fn random_text_is_an_error_not_a_panic(text in "\\PC{0,200}") {
        prop_assert!(Spec::from_toml_str(&text).is_err());
        prop_assert!(Experiment::from_toml_str(&text).is_err());
    }

    #[test]
    fn randomly_edited_paper_files_never_panic(
        position in 0usize..2000,
        length in 0usize..8,
        replacement in "[ -~\\n]{0,8}",
    ) {
        for original in [model_spec::spec::PAPER_SPEC_TOML, model_spec::experiment::PAPER_EXPERIMENT_TOML] {
            let bytes = original.as_bytes();
            let start = position % bytes.len();
            let end = (start + length).min(bytes.len());
            let mut text = String::from_utf8_lossy(&bytes[..start]).into_owned();
            text.push_str(&replacement);
            text.push_str(&String::from_utf8_lossy(&bytes[end..]));
            // Either outcome is fine; what matters is that an accepted file is valid.
            if let Ok(spec) = Spec::from_toml_str(&text) {
                prop_assert!(spec.validate().is_ok());
                prop_assert!(ModalModel::new(&spec).is_ok());
            }
            if let Ok(experiment) = Experiment::from_toml_str(&text) {
                prop_assert!(experiment.validate().is_ok());
            }
        }
    }
}
