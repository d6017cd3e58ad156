//! `flexarm exact` and `flexarm convergence` run as programs: the JSON has the documented
//! shape, follows `--count`, `--payload-kg` and `--theta2`, `--plot` writes the error figure,
//! and bad input exits with 2 and a message naming the cause.

mod common;
use common::{flexarm, json, numbers};

use model_spec::{TipLoadPreset, MAX_MODES_PER_LINK};

fn ascending(values: &[f64]) -> bool {
    values.windows(2).all(|pair| pair[0] < pair[1])
}

#[test]
fn exact_json_has_the_documented_shape() {
    let document = json(&["exact", "--json"]);
    assert_eq!(document["theta2"].as_f64(), Some(0.0));
    assert_eq!(document["payload_kg"].as_f64(), Some(0.0));
    let free = numbers(&document["hubs_free_hz"]);
    let clamped = numbers(&document["hubs_clamped_hz"]);
    assert_eq!(free.len(), 6, "six by default");
    assert_eq!(clamped.len(), 6);
    for values in [&free, &clamped] {
        assert!(ascending(values), "{values:?}");
        assert!(values[0] > 0.1, "flexible modes only: {values:?}");
    }
    // The paper's arm at rest: 2.832 Hz is the lowest flexible mode with free hubs.
    assert!((free[0] - 2.832).abs() < 1e-3, "{free:?}");
}

#[test]
fn exact_follows_count_payload_and_theta2() {
    let three = json(&["exact", "--json", "--count", "3"]);
    assert_eq!(numbers(&three["hubs_free_hz"]).len(), 3);
    assert_eq!(numbers(&three["hubs_clamped_hz"]).len(), 3);
    let bare = numbers(&three["hubs_free_hz"]);
    let loaded = json(&["exact", "--json", "--count", "3", "--payload-kg", "0.1"]);
    assert_eq!(loaded["payload_kg"].as_f64(), Some(0.1));
    let loaded = numbers(&loaded["hubs_free_hz"]);
    assert!(loaded[1] < bare[1], "{loaded:?} vs {bare:?}");
    let bent = json(&["exact", "--json", "--count", "3", "--theta2", "1.2"]);
    assert_eq!(bent["theta2"].as_f64(), Some(1.2));
    let bent = numbers(&bent["hubs_clamped_hz"]);
    let straight = numbers(&three["hubs_clamped_hz"]);
    assert!(
        bent.iter()
            .zip(&straight)
            .any(|(a, b)| (a - b).abs() > 1e-6 * b),
        "{bent:?} vs {straight:?}"
    );
}

#[test]
fn exact_prints_a_readable_table() {
    let output = flexarm(&["exact", "--count", "2"]);
    assert!(output.status.success());
    let text = String::from_utf8_lossy(&output.stdout);
    for expected in ["hubs free (Hz)", "hubs clamped (Hz)", "no assumed modes"] {
        assert!(text.contains(expected), "{text}");
    }
    // A huge angle is written in scientific notation, not as a 309-digit integer.
    let output = flexarm(&["exact", "--count", "1", "--theta2", "1e308"]);
    let text = String::from_utf8_lossy(&output.stdout);
    assert!(text.contains("θ2 = 1e308 rad"), "{text}");
}

#[test]
fn convergence_json_has_every_preset_and_mode_count() {
    let document = json(&["convergence", "--json", "--payload-kg", "0.05"]);
    let exact_free = numbers(&document["exact"]["hubs_free_hz"]);
    let exact_clamped = numbers(&document["exact"]["hubs_clamped_hz"]);
    assert_eq!(exact_free.len(), 2 * MAX_MODES_PER_LINK);
    assert_eq!(exact_clamped.len(), 2 * MAX_MODES_PER_LINK);
    let rows = document["assumed_modes"].as_array().expect("rows");
    assert_eq!(rows.len(), TipLoadPreset::ALL.len() * MAX_MODES_PER_LINK);
    for row in rows {
        let preset = row["tip_loads"].as_str().expect("preset name");
        assert!(TipLoadPreset::from_name(preset).is_ok(), "{preset}");
        let n = row["modes_per_link"].as_u64().expect("modes") as usize;
        for (assumed, error, exact) in [
            ("hubs_free_hz", "hubs_free_error", &exact_free),
            ("hubs_clamped_hz", "hubs_clamped_error", &exact_clamped),
        ] {
            let assumed = numbers(&row[assumed]);
            let error = numbers(&row[error]);
            assert_eq!(assumed.len(), 2 * n);
            assert_eq!(error.len(), 2 * n);
            for k in 0..2 * n {
                // serde_json may read a float back an ulp off, which moves the difference
                // of two nearly equal frequencies by ~1e-16 relative to them.
                let expected = (assumed[k] - exact[k]) / exact[k];
                assert!(
                    (error[k] - expected).abs() <= 1e-14,
                    "{}: {} vs {expected}",
                    k + 1,
                    error[k]
                );
            }
        }
        assert!(row["max_stable_step_s"].as_f64().is_some_and(|h| h > 0.0));
    }
}

#[test]
fn convergence_prints_tables_and_plots_the_error_figure() {
    let directory =
        std::env::temp_dir().join(format!("flexarm_convergence_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&directory);
    let output = flexarm(&["convergence", "--plot", directory.to_str().unwrap()]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let text = String::from_utf8_lossy(&output.stdout);
    for expected in [
        "| hinged | 2 |",
        "Hubs free: relative error",
        "Hubs clamped: relative error",
        "Largest RK4 step",
    ] {
        assert!(text.contains(expected), "{expected}: {text}");
    }
    for stem in ["accuracy_hubs_free", "accuracy_hubs_clamped"] {
        let svg = std::fs::read_to_string(directory.join(format!("{stem}.svg"))).expect("svg");
        assert!(svg.starts_with("<svg"), "{stem}");
        for label in [
            "physical",
            "as_printed",
            "hinged",
            "modes per link",
            "frequency 4",
        ] {
            assert!(svg.contains(label), "{stem}.svg lacks {label}");
        }
        let png = std::fs::read(directory.join(format!("{stem}.png"))).expect("png");
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{stem}.png");
    }
    let _ = std::fs::remove_dir_all(&directory);
}

#[test]
fn bad_input_exits_with_two_and_names_the_cause() {
    for (args, cause) in [
        (vec!["exact", "--count", "-3"], "--count"),
        (vec!["exact", "--count", "0"], "--count"),
        (vec!["exact", "--theta2", "nan"], "--theta2"),
        (vec!["exact", "--payload-kg", "-0.1"], "payload.mass"),
        (vec!["convergence", "--theta2", "inf"], "--theta2"),
        (vec!["convergence", "--payload-kg", "nan"], "payload.mass"),
        (
            vec!["exact", "--spec", "no/such/spec.toml"],
            "no/such/spec.toml",
        ),
        (vec!["modal", "--tip-loads", "heavy"], "hinged"),
    ] {
        let output = flexarm(&args);
        assert_eq!(output.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(stderr.contains("error"), "{args:?}: {stderr}");
        assert!(stderr.contains(cause), "{args:?}: {stderr}");
    }
}

#[test]
fn a_spec_file_with_an_unknown_preset_is_refused_by_exact_and_convergence() {
    let paper = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../model_spec/specs/paper.toml"),
    )
    .expect("paper.toml");
    assert!(paper.contains("tip_loads = \"physical\""));
    let path = std::env::temp_dir().join(format!("flexarm_heavy_{}.toml", std::process::id()));
    std::fs::write(
        &path,
        paper.replace("tip_loads = \"physical\"", "tip_loads = \"heavy\""),
    )
    .expect("write spec");
    for command in ["exact", "convergence"] {
        let output = flexarm(&[command, "--spec", path.to_str().unwrap()]);
        assert_eq!(output.status.code(), Some(2), "{command}");
        let stderr = String::from_utf8_lossy(&output.stderr);
        for cause in ["error", "tip_loads", "unknown preset", "hinged"] {
            assert!(stderr.contains(cause), "{command}: {cause}: {stderr}");
        }
    }
    let _ = std::fs::remove_file(&path);
}

#[test]
fn the_hinged_preset_is_accepted_on_the_command_line() {
    let document = json(&["modal", "--json", "--tip-loads", "hinged"]);
    let free = numbers(&document["hubs_free"]["undamped_hz"]);
    // The hinged basis puts link 1's second mode where the continuous arm has it.
    let exact = numbers(&json(&["exact", "--json", "--count", "4"])["hubs_free_hz"]);
    assert!(
        (free[2] - exact[2]).abs() < 1e-4 * exact[2],
        "{free:?} vs {exact:?}"
    );
}

#[test]
fn convergence_time_compares_every_mode_count_with_the_finest_and_the_reference() {
    let document = json(&[
        "convergence",
        "--time",
        "--spec",
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../model_spec/specs/fe_reference.toml"
        ),
        "--max-modes",
        "3",
        "--duration",
        "0.02",
        "--windows",
        "0.01,0.02",
        "--reference",
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/reference/data/fe_bang_bang_0g.csv"
        ),
        "--json",
    ]);
    assert_eq!(document["foreshortening"].as_bool(), Some(true));
    assert_eq!(document["tip_loads"].as_str(), Some("physical"));
    let runs = document["runs"].as_array().expect("runs");
    let backends: Vec<&str> = runs
        .iter()
        .map(|run| run["backend"].as_str().expect("a backend"))
        .collect();
    // The foreshortened modules cover 1 and 2 modes per link; 3 runs on the numeric model.
    assert_eq!(backends, ["generated", "generated", "numeric"]);
    for run in runs {
        let from_finest = run["from_finest"].as_array().expect("windows");
        let from_reference = run["from_reference"].as_array().expect("windows");
        assert_eq!(from_finest.len(), 2);
        assert_eq!(from_reference.len(), 2);
        let theta = numbers(&from_reference[1]["theta_rad"]);
        assert!(theta.iter().all(|d| d.is_finite() && *d > 0.0), "{theta:?}");
    }
    let finest = numbers(&runs[2]["from_finest"][1]["theta_rad"]);
    assert_eq!(finest, [0.0, 0.0], "the finest run is its own reference");
    let coarsest = numbers(&runs[0]["from_finest"][1]["theta_rad"]);
    assert!(
        coarsest[1] > 1e-3,
        "one mode per link is far from three: {coarsest:?}"
    );
}

#[test]
fn convergence_time_refuses_bad_windows_and_options_without_time() {
    let output = flexarm(&[
        "convergence",
        "--time",
        "--windows",
        "0,1",
        "--max-modes",
        "1",
    ]);
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("windows"), "{stderr}");
    let output = flexarm(&["convergence", "--max-modes", "2"]);
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("--time"), "{stderr}");
}
