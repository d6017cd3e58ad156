//! Every rule of the spec and experiment files has an error that names the field; bad files
//! are errors, never panics.

use std::path::Path;

use model_spec::{DampingSpec, Experiment, ModesPerLink, Spec, SpecError, TipLoadPreset, Torque};

const PAPER: &str = include_str!("../specs/paper.toml");
const SWEEP: &str = include_str!("../experiments/paper_payload_sweep.toml");

/// The paper spec with the first line that starts with `key` (after `skip` earlier matches)
/// replaced by `replacement`.
fn edited(text: &str, key: &str, skip: usize, replacement: &str) -> String {
    let mut seen = 0;
    let mut done = false;
    let lines: Vec<String> = text
        .lines()
        .map(|line| {
            if !done && line.trim_start().starts_with(key) {
                if seen == skip {
                    done = true;
                    return replacement.to_string();
                }
                seen += 1;
            }
            line.to_string()
        })
        .collect();
    assert!(done, "no line {key} #{skip}");
    lines.join("\n")
}

fn spec_error(text: &str) -> String {
    match Spec::from_toml_str(text) {
        Ok(spec) => panic!("accepted an invalid spec: {spec:?}"),
        Err(error) => error.to_string(),
    }
}

fn experiment_error(text: &str) -> String {
    match Experiment::from_toml_str(text) {
        Ok(experiment) => panic!("accepted an invalid experiment: {experiment:?}"),
        Err(error) => error.to_string(),
    }
}

#[test]
fn shipped_files_parse() {
    assert_eq!(Spec::from_toml_str(PAPER).unwrap(), Spec::paper());
    assert_eq!(
        Experiment::from_toml_str(SWEEP).unwrap(),
        Experiment::paper()
    );
    let from_disk = Spec::from_path(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("specs/paper.toml")
            .as_path(),
    );
    assert_eq!(from_disk.unwrap(), Spec::paper());
}

#[test]
fn the_hinged_spec_is_table_one_with_the_hinged_basis() {
    let hinged = Spec::from_path(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("specs/hinged.toml")
            .as_path(),
    )
    .unwrap();
    assert_eq!(hinged.tip_loads, TipLoadPreset::Hinged);
    let mut as_paper = hinged.with_tip_loads(TipLoadPreset::Physical);
    as_paper.name = Spec::paper().name;
    assert_eq!(as_paper, Spec::paper());
}

#[test]
fn the_fe_reference_spec_is_table_one_foreshortened_with_kelvin_voigt_damping() {
    let reference = Spec::from_path(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("specs/fe_reference.toml")
            .as_path(),
    )
    .unwrap();
    assert!(reference.foreshortening);
    assert_eq!(reference.modes_per_link, ModesPerLink::Every(4));
    assert_eq!(reference.damping, DampingSpec::KelvinVoigt(1e-4));
    let mut as_paper = reference
        .with_foreshortening(false)
        .with_modes_per_link(2)
        .and_then(|spec| spec.with_damping(Spec::paper().damping))
        .unwrap();
    as_paper.name = Spec::paper().name;
    assert_eq!(as_paper, Spec::paper());
}

#[test]
fn negative_length_names_the_link_and_field() {
    let text = edited(PAPER, "length", 1, "length = -0.5");
    assert_eq!(spec_error(&text), "link[2].length: must be > 0, got -0.5");
}

#[test]
fn zero_or_negative_link_parameters_are_rejected() {
    for (key, skip, field) in [
        ("rho", 0, "link[1].rho"),
        ("ei", 0, "link[1].ei"),
        ("length", 0, "link[1].length"),
        ("rho", 1, "link[2].rho"),
        ("ei", 1, "link[2].ei"),
    ] {
        for value in ["0.0", "-1.0"] {
            let text = edited(PAPER, key, skip, &format!("{key} = {value}"));
            let message = spec_error(&text);
            assert!(
                message.starts_with(&format!("{field}: must be > 0")),
                "{message}"
            );
        }
    }
}

#[test]
fn negative_masses_and_inertias_are_rejected() {
    for (line, field) in [
        ("inertia = [-0.02, 0.02]", "hub.inertia[1]"),
        ("inertia = [0.02, -0.02]", "hub.inertia[2]"),
        ("motor2_mass = -1.0", "hub.motor2_mass"),
    ] {
        let key = line.split(' ').next().unwrap();
        let message = spec_error(&edited(PAPER, key, 0, line));
        assert!(
            message.starts_with(&format!("{field}: must be >= 0, got -")),
            "{message}"
        );
    }
    let message = spec_error(&edited(PAPER, "mass = 0.0", 0, "mass = -0.1"));
    assert_eq!(message, "payload.mass: must be >= 0, got -0.1");
    let message = spec_error(&edited(PAPER, "inertia = 0.0", 0, "inertia = -0.001"));
    assert_eq!(message, "payload.inertia: must be >= 0, got -0.001");
    let message = spec_error(&edited(
        PAPER,
        "sqrt_stiffness_factor",
        0,
        "sqrt_stiffness_factor = -0.1",
    ));
    assert_eq!(
        message,
        "damping.sqrt_stiffness_factor: must be >= 0, got -0.1"
    );
}

#[test]
fn gear_ratio_must_be_positive() {
    let message = spec_error(&edited(PAPER, "gear_ratio", 0, "gear_ratio = [1.0, 0.0]"));
    assert_eq!(message, "hub.gear_ratio[2]: must be > 0, got 0");
}

#[test]
fn nan_and_infinite_values_are_rejected() {
    for literal in ["nan", "inf", "-inf", "+nan"] {
        let message = spec_error(&edited(PAPER, "ei", 0, &format!("ei = {literal}")));
        assert!(
            message.starts_with("link[1].ei: must be a finite number, got "),
            "{message}"
        );
        let message = spec_error(&edited(
            PAPER,
            "mass = 0.0",
            0,
            &format!("mass = {literal}"),
        ));
        assert!(
            message.starts_with("payload.mass: must be a finite number"),
            "{message}"
        );
    }
}

#[test]
fn modes_per_link_outside_one_to_six_is_rejected() {
    for value in ["0", "7", "-1", "100000000000"] {
        let message = spec_error(&edited(
            PAPER,
            "modes_per_link",
            0,
            &format!("modes_per_link = {value}"),
        ));
        assert_eq!(
            message,
            format!("modes_per_link: must be in 1..=6, got {value}")
        );
    }
    let message = spec_error(&edited(PAPER, "modes_per_link", 0, "modes_per_link = 2.5"));
    assert!(
        message.contains("modes_per_link") && message.contains("line"),
        "{message}"
    );
}

#[test]
fn unknown_preset_is_rejected() {
    let message = spec_error(&edited(PAPER, "tip_loads", 0, "tip_loads = \"heavy\""));
    assert_eq!(
        message,
        "tip_loads: unknown preset; must be \"physical\", \"as_printed\" or \"hinged\", got \"heavy\""
    );
}

#[test]
fn presets_parse() {
    for preset in TipLoadPreset::ALL {
        let line = format!("tip_loads = \"{}\"", preset.as_str());
        let text = edited(PAPER, "tip_loads", 0, &line);
        assert_eq!(Spec::from_toml_str(&text).unwrap().tip_loads, preset);
    }
}

#[test]
fn removing_or_adding_a_link_without_its_hub_entries_is_rejected_naming_the_hub_list() {
    let one_link = PAPER.replacen("[[link]]\nrho = 0.2\nei = 1.0\nlength = 0.5\n\n", "", 1);
    assert_ne!(one_link, PAPER);
    assert_eq!(
        spec_error(&one_link),
        "hub.inertia: 2 entries for 1 link; expected 1"
    );
    let three_links = PAPER.replacen(
        "[hub]",
        "[[link]]\nrho = 0.2\nei = 1.0\nlength = 0.5\n\n[hub]",
        1,
    );
    assert_eq!(
        spec_error(&three_links),
        "hub.inertia: 2 entries for 3 links; expected 3"
    );
}

#[test]
fn unknown_keys_are_rejected_with_their_name_and_line() {
    for (key, text) in [
        ("colour", format!("colour = \"red\"\n{PAPER}")),
        (
            "youngs_modulus",
            edited(PAPER, "ei", 1, "youngs_modulus = 1.0\nei = 1.0"),
        ),
        (
            "torque",
            edited(PAPER, "motor2_mass", 0, "motor2_mass = 1.0\ntorque = 0.1"),
        ),
        ("stiffness", format!("{PAPER}\n[stiffness]\nk = 1.0\n")),
    ] {
        let message = spec_error(&text);
        assert!(
            message.contains(&format!("unknown field `{key}`")),
            "{message}"
        );
        assert!(message.contains("line"), "{message}");
    }
}

#[test]
fn missing_fields_are_named() {
    let message = spec_error(&edited(PAPER, "ei", 0, ""));
    assert!(message.contains("missing field `ei`"), "{message}");
    let message = spec_error(&edited(PAPER, "name", 0, ""));
    assert!(message.contains("missing field `name`"), "{message}");
}

#[test]
fn syntax_errors_keep_tomls_line_and_column() {
    let line = PAPER
        .lines()
        .enumerate()
        .filter(|(_, text)| text.starts_with("rho"))
        .nth(1)
        .map(|(index, _)| index + 1)
        .unwrap();
    let message = spec_error(&edited(PAPER, "rho", 1, "rho = = 0.2"));
    assert!(
        message.contains(&format!("line {line}, column 7")),
        "{message}"
    );
}

#[test]
fn missing_file_names_the_path() {
    let path = Path::new("no/such/dir/spec.toml");
    let error = Spec::from_path(path).unwrap_err();
    assert!(matches!(error, SpecError::Io { .. }));
    assert!(
        error.to_string().contains("no/such/dir/spec.toml"),
        "{error}"
    );
    let error = Experiment::from_path(path).unwrap_err();
    assert!(
        error.to_string().contains("no/such/dir/spec.toml"),
        "{error}"
    );
}

#[test]
fn errors_in_a_file_name_the_file_and_the_field() {
    let path = std::env::temp_dir().join(format!("model_spec_bad_{}.toml", std::process::id()));
    std::fs::write(&path, edited(PAPER, "length", 1, "length = -0.5")).unwrap();
    let error = Spec::from_path(&path).unwrap_err();
    std::fs::remove_file(&path).unwrap();
    assert_eq!(error.field(), Some("link[2].length"));
    let message = error.to_string();
    assert!(message.contains(path.to_str().unwrap()), "{message}");
    assert!(
        message.ends_with("link[2].length: must be > 0, got -0.5"),
        "{message}"
    );
}

#[test]
fn optional_tables_take_their_documented_defaults() {
    let minimal = "name = \"minimal\"\n\
        [[link]]\nrho = 0.2\nei = 1.0\nlength = 0.5\n\
        [[link]]\nrho = 0.2\nei = 1.0\nlength = 0.5\n\
        [hub]\ninertia = [0.02, 0.02]\nmotor2_mass = 1.0\n";
    let spec = Spec::from_toml_str(minimal).unwrap();
    let paper = Spec::paper();
    assert_eq!(spec.modes_per_link, ModesPerLink::Every(2));
    assert_eq!(spec.tip_loads, TipLoadPreset::Physical);
    assert_eq!(spec.hub, paper.hub);
    assert_eq!(spec.payload, paper.payload);
    assert_eq!(spec.damping, paper.damping);
}

#[test]
fn builder_methods_validate() {
    let paper = Spec::paper();
    assert_eq!(
        paper.with_payload_mass(-0.1).unwrap_err().to_string(),
        "payload.mass: must be >= 0, got -0.1"
    );
    assert_eq!(
        paper.with_payload_mass(f64::NAN).unwrap_err().field(),
        Some("payload.mass")
    );
    assert_eq!(
        paper.with_modes_per_link(0).unwrap_err().to_string(),
        "modes_per_link: must be in 1..=6, got 0"
    );
    assert_eq!(paper.with_payload_mass(0.08).unwrap().payload.mass, 0.08);
}

#[test]
fn experiment_rules_name_their_fields() {
    let cases = [
        ("step", "step = 0.0", "step: must be > 0, got 0"),
        ("step", "step = -0.001", "step: must be > 0, got -0.001"),
        ("step", "step = 10.0", "step: must be <= duration (5 s), got 10"),
        ("step", "step = nan", "step: must be a finite number, got NaN"),
        ("duration", "duration = 0.0", "duration: must be > 0, got 0"),
        ("duration", "duration = inf", "duration: must be a finite number, got inf"),
        ("payloads_kg", "payloads_kg = []", "payloads_kg: must list at least one payload, got an empty list"),
        ("payloads_kg", "payloads_kg = [0.0, -0.02]", "payloads_kg[2]: must be >= 0, got -0.02"),
        ("width", "width = 0.0", "torque.width: must be > 0, got 0"),
        ("width", "", "torque.width: is required for kind \"bang_bang\", got nothing"),
        ("amplitude", "amplitude = []", "torque.amplitude: must have one entry per motor, 1 to 4, got 0 entries"),
        ("amplitude", "amplitude = [0.2, 0.2, 0.2, 0.2, 0.2]", "torque.amplitude: must have one entry per motor, 1 to 4, got 5 entries"),
        ("amplitude", "amplitude = [0.2, nan]", "torque.amplitude[2]: must be a finite number, got NaN"),
        (
            "kind",
            "kind = \"ramp\"",
            "torque.kind: unknown kind; must be \"bang_bang\", \"step\", \"zero\" or \"samples\", got \"ramp\"",
        ),
    ];
    for (key, line, expected) in cases {
        assert_eq!(experiment_error(&edited(SWEEP, key, 0, line)), expected);
    }
    let message = experiment_error(&edited(SWEEP, "width", 0, "width = 1.0\nperiod = 2.0"));
    assert!(message.contains("unknown field `period`"), "{message}");
    let message = experiment_error(&format!("seed = 3\n{SWEEP}"));
    assert!(message.contains("unknown field `seed`"), "{message}");
}

#[test]
fn experiment_kinds_parse_and_reject_keys_they_do_not_use() {
    let torque_at = SWEEP.find("[torque]").unwrap();
    let head = &SWEEP[..torque_at];
    let with = |table: &str| format!("{head}[torque]\n{table}\n");
    assert_eq!(
        Experiment::from_toml_str(&with("kind = \"step\"\namplitude = [0.1, -0.1]"))
            .unwrap()
            .torque,
        Torque::Step {
            amplitude: vec![0.1, -0.1]
        }
    );
    assert_eq!(
        Experiment::from_toml_str(&with("kind = \"zero\""))
            .unwrap()
            .torque,
        Torque::Zero
    );
    let csv = std::env::temp_dir().join(format!("model_spec_kinds_{}.csv", std::process::id()));
    std::fs::write(&csv, "t,tau1,tau2\n0,0.1,-0.1\n0.5,0,0\n").unwrap();
    let samples = Experiment::from_toml_str(&with(&format!(
        "kind = \"samples\"\npath = {:?}",
        csv.display().to_string()
    )));
    std::fs::remove_file(&csv).unwrap();
    assert_eq!(
        samples.unwrap().torque,
        Torque::Samples {
            times: vec![0.0, 0.5],
            values: vec![vec![0.1, -0.1], vec![0.0, 0.0]],
        }
    );
    assert_eq!(
        experiment_error(&with("kind = \"zero\"\namplitude = [0.1, 0.1]")),
        "torque.amplitude: is not used by kind \"zero\", got a value"
    );
    assert_eq!(
        experiment_error(&with(
            "kind = \"step\"\namplitude = [0.1, 0.1]\nwidth = 1.0"
        )),
        "torque.width: is not used by kind \"step\", got a value"
    );
    assert_eq!(
        experiment_error(&with("kind = \"samples\"")),
        "torque.path: is required for kind \"samples\", got nothing"
    );
    assert_eq!(
        experiment_error(&with("kind = \"samples\"\npath = \"\"")),
        "torque.path: must not be empty, got \"\""
    );
}

#[test]
fn relative_sample_paths_are_relative_to_the_experiment_file() {
    let directory = std::env::temp_dir().join(format!("model_spec_exp_{}", std::process::id()));
    std::fs::create_dir_all(&directory).unwrap();
    let file = directory.join("samples.toml");
    let torque_at = SWEEP.find("[torque]").unwrap();
    std::fs::write(
        &file,
        format!(
            "{}[torque]\nkind = \"samples\"\npath = \"tau.csv\"\n",
            &SWEEP[..torque_at]
        ),
    )
    .unwrap();
    std::fs::write(
        directory.join("tau.csv"),
        "t,tau1,tau2\n0,0.2,0.2\n1,-0.2,-0.2\n",
    )
    .unwrap();
    let experiment = Experiment::from_path(&file);
    // A bad line names the experiment file, `torque.path`, the CSV file and the line.
    std::fs::write(
        directory.join("tau.csv"),
        "t,tau1,tau2\n0,0.2,0.2\n1,x,-0.2\n",
    )
    .unwrap();
    let bad_line = Experiment::from_path(&file).unwrap_err();
    std::fs::remove_dir_all(&directory).unwrap();
    assert_eq!(
        experiment.unwrap().torque,
        Torque::Samples {
            times: vec![0.0, 1.0],
            values: vec![vec![0.2, 0.2], vec![-0.2, -0.2]],
        }
    );
    assert_eq!(bad_line.field(), Some("torque.path"));
    assert_eq!(
        bad_line.to_string(),
        format!(
            "{}: torque.path `{}`: line 3: field `tau1` is not a number: `x`",
            file.display(),
            directory.join("tau.csv").display()
        )
    );
}

#[test]
fn damping_ratio_is_the_alternative_to_the_sqrt_stiffness_factor() {
    let ratio = edited(PAPER, "sqrt_stiffness_factor", 0, "ratio = 0.05");
    let spec = Spec::from_toml_str(&ratio).unwrap();
    assert_eq!(spec.damping, model_spec::DampingSpec::Ratio(0.05));
    // The spec writes the key it was given, and reads back to the same law.
    assert_eq!(Spec::from_toml_str(&spec.to_toml()).unwrap(), spec);
}

#[test]
fn damping_table_needs_exactly_one_of_its_two_keys() {
    let both = edited(
        PAPER,
        "sqrt_stiffness_factor",
        0,
        "sqrt_stiffness_factor = 0.1\nratio = 0.05",
    );
    assert_eq!(
        spec_error(&both),
        "damping: give exactly one of `sqrt_stiffness_factor`, `ratio` and `kelvin_voigt`, \
         got both (sqrt_stiffness_factor = 0.1, ratio = 0.05)"
    );
    let with_kelvin_voigt = edited(
        PAPER,
        "sqrt_stiffness_factor",
        0,
        "kelvin_voigt = 0.002\nratio = 0.05",
    );
    assert_eq!(
        spec_error(&with_kelvin_voigt),
        "damping: give exactly one of `sqrt_stiffness_factor`, `ratio` and `kelvin_voigt`, \
         got both (ratio = 0.05, kelvin_voigt = 0.002)"
    );
    let all = edited(
        PAPER,
        "sqrt_stiffness_factor",
        0,
        "sqrt_stiffness_factor = 0.1\nratio = 0.05\nkelvin_voigt = 0.002",
    );
    assert_eq!(
        spec_error(&all),
        "damping: give exactly one of `sqrt_stiffness_factor`, `ratio` and `kelvin_voigt`, \
         got all three (sqrt_stiffness_factor = 0.1, ratio = 0.05, kelvin_voigt = 0.002)"
    );
    let neither = edited(PAPER, "sqrt_stiffness_factor", 0, "");
    assert_eq!(
        spec_error(&neither),
        "damping: give exactly one of `sqrt_stiffness_factor`, `ratio` and `kelvin_voigt`, \
         got neither"
    );
}

#[test]
fn kelvin_voigt_damping_is_the_third_alternative() {
    let text = edited(PAPER, "sqrt_stiffness_factor", 0, "kelvin_voigt = 0.002");
    let spec = Spec::from_toml_str(&text).unwrap();
    assert_eq!(spec.damping, model_spec::DampingSpec::KelvinVoigt(0.002));
    assert_eq!(Spec::from_toml_str(&spec.to_toml()).unwrap(), spec);
    // `D = β K`: every modal damping is β times its stiffness.
    let model = model_spec::ModalModel::new(&spec).unwrap();
    for constants in &model.constants {
        for (j, &damping) in constants.damping.iter().enumerate() {
            assert_eq!(damping, 0.002 * constants.stiffness[j][j]);
        }
    }
}

#[test]
fn kelvin_voigt_damping_must_be_finite_and_non_negative() {
    let negative = edited(PAPER, "sqrt_stiffness_factor", 0, "kelvin_voigt = -0.002");
    assert_eq!(
        spec_error(&negative),
        "damping.kelvin_voigt: must be >= 0, got -0.002"
    );
    for literal in ["nan", "inf", "-inf"] {
        let text = edited(
            PAPER,
            "sqrt_stiffness_factor",
            0,
            &format!("kelvin_voigt = {literal}"),
        );
        assert_eq!(
            spec_error(&text),
            format!(
                "damping.kelvin_voigt: must be a finite number, got {}",
                literal.replace("nan", "NaN")
            )
        );
    }
}

#[test]
fn foreshortening_is_off_by_default_and_a_boolean() {
    assert!(!Spec::from_toml_str(PAPER).unwrap().foreshortening);
    let on = edited(PAPER, "foreshortening", 0, "foreshortening = true");
    let spec = Spec::from_toml_str(&on).unwrap();
    assert!(spec.foreshortening);
    assert_eq!(spec, Spec::paper().with_foreshortening(true));
    assert_eq!(Spec::from_toml_str(&spec.to_toml()).unwrap(), spec);
    let absent = edited(PAPER, "foreshortening", 0, "");
    assert_eq!(Spec::from_toml_str(&absent).unwrap(), Spec::paper());
    // Not a boolean: toml's message names the key, with line and column.
    let wrong = edited(PAPER, "foreshortening", 0, "foreshortening = 1");
    let message = spec_error(&wrong);
    assert!(message.contains("foreshortening"), "{message}");
    assert!(message.contains("line "), "{message}");
}

#[test]
fn damping_ratio_must_be_finite_and_non_negative() {
    let negative = edited(PAPER, "sqrt_stiffness_factor", 0, "ratio = -0.05");
    assert_eq!(
        spec_error(&negative),
        "damping.ratio: must be >= 0, got -0.05"
    );
    for literal in ["nan", "inf"] {
        let text = edited(
            PAPER,
            "sqrt_stiffness_factor",
            0,
            &format!("ratio = {literal}"),
        );
        assert_eq!(
            spec_error(&text),
            format!(
                "damping.ratio: must be a finite number, got {}",
                literal.replace("nan", "NaN")
            )
        );
    }
}

#[test]
fn gravity_table_is_optional_and_off_by_default() {
    let spec = Spec::from_toml_str(PAPER).unwrap();
    assert_eq!(spec.gravity, model_spec::GravitySpec::default());
    assert_eq!(spec.gravity.acceleration, 0.0);
    assert_eq!(spec.gravity.direction, [0.0, -1.0]);
    // Only the acceleration given: the direction defaults to the base frame's −y.
    let vertical = format!("{PAPER}\n[gravity]\nacceleration = 9.81\n");
    let spec = Spec::from_toml_str(&vertical).unwrap();
    assert_eq!(spec.gravity.vector(), [0.0, -9.81]);
    assert_eq!(Spec::from_toml_str(&spec.to_toml()).unwrap(), spec);
}

#[test]
fn gravity_direction_is_normalised() {
    let text = format!("{PAPER}\n[gravity]\nacceleration = 10.0\ndirection = [3.0, -4.0]\n");
    let spec = Spec::from_toml_str(&text).unwrap();
    let [gx, gy] = spec.gravity.vector();
    assert!(
        (gx - 6.0).abs() < 1e-15 && (gy + 8.0).abs() < 1e-15,
        "{gx}, {gy}"
    );
}

#[test]
fn bad_gravity_is_an_error_naming_the_field() {
    let with = |table: &str| spec_error(&format!("{PAPER}\n[gravity]\n{table}\n"));
    assert_eq!(
        with("acceleration = -1.0"),
        "gravity.acceleration: must be >= 0, got -1"
    );
    assert_eq!(
        with("acceleration = inf"),
        "gravity.acceleration: must be a finite number, got inf"
    );
    assert_eq!(
        with("acceleration = 9.81\ndirection = [0.0, 0.0]"),
        "gravity.direction: must be nonzero, got [0, 0]"
    );
    assert_eq!(
        with("direction = [nan, -1.0]"),
        "gravity.direction[1]: must be a finite number, got NaN"
    );
    assert!(with("accel = 9.81").contains("unknown field `accel`"));
}
