//! `flexarm modes` runs as a program: the JSON has exactly the documented shape and values
//! that follow the spec, and a bad spec is a clean error naming the field (exit code 2).

mod common;
use common::{flexarm, json, sorted_keys};

use std::path::PathBuf;

fn temporary_spec(name: &str, text: &str) -> PathBuf {
    let path = std::env::temp_dir().join(format!("flexarm_{}_{name}.toml", std::process::id()));
    std::fs::write(&path, text).expect("temporary file");
    path
}

#[test]
fn json_has_exactly_the_documented_shape() {
    let document = json(&["modes", "--json"]);
    assert_eq!(sorted_keys(&document), ["links"]);
    let links = document["links"].as_array().unwrap();
    assert_eq!(links.len(), 2);
    for link in links {
        assert_eq!(sorted_keys(link), ["modes", "tip_inertia", "tip_mass"]);
        let modes = link["modes"].as_array().unwrap();
        assert_eq!(modes.len(), 2, "the paper spec has two modes per link");
        for mode in modes {
            assert_eq!(
                sorted_keys(mode),
                ["beta", "dphi_tip", "frequency_hz", "omega", "phi_tip"]
            );
            for key in ["beta", "dphi_tip", "frequency_hz", "omega", "phi_tip"] {
                assert!(mode[key].as_f64().unwrap().is_finite());
            }
        }
    }
}

#[test]
fn json_values_follow_the_paper_spec() {
    let document = json(&["modes", "--json"]);
    let links = document["links"].as_array().unwrap();
    // Physical preset, no payload: M_E1 = M_h2 + m_2 = 1.1 kg, I_E1 = J_h2 + m_2 l_2²/3.
    assert!((links[0]["tip_mass"].as_f64().unwrap() - 1.1).abs() < 1e-12);
    assert!((links[0]["tip_inertia"].as_f64().unwrap() - (0.02 + 0.1 * 0.25 / 3.0)).abs() < 1e-12);
    assert_eq!(links[1]["tip_mass"].as_f64().unwrap(), 0.0);
    // A free tip: β = 1.87510407 / 0.5 m, ω = β² √(EI/ρ), f = ω / 2π, φ(l) = 2.
    let mode = &links[1]["modes"][0];
    let beta = mode["beta"].as_f64().unwrap();
    let omega = mode["omega"].as_f64().unwrap();
    assert!((beta - 1.875_104_068_711_961 / 0.5).abs() < 1e-10);
    assert!((omega - beta * beta * 5.0f64.sqrt()).abs() < 1e-10);
    assert!(
        (mode["frequency_hz"].as_f64().unwrap() - omega / (2.0 * std::f64::consts::PI)).abs()
            < 1e-12
    );
    assert!((mode["phi_tip"].as_f64().unwrap() - 2.0).abs() < 1e-10);
}

#[test]
fn payload_option_overrides_the_spec() {
    let document = json(&["modes", "--json", "--payload-kg", "0.1"]);
    let links = document["links"].as_array().unwrap();
    assert!((links[0]["tip_mass"].as_f64().unwrap() - 1.2).abs() < 1e-12);
    assert!((links[1]["tip_mass"].as_f64().unwrap() - 0.1).abs() < 1e-12);
    let loaded = links[1]["modes"][0]["omega"].as_f64().unwrap();
    let free = json(&["modes", "--json"])["links"][1]["modes"][0]["omega"]
        .as_f64()
        .unwrap();
    assert!(loaded < free, "a payload lowers link 2's first frequency");
}

#[test]
fn table_lists_every_mode_of_both_links() {
    let output = flexarm(&["modes", "--modes", "3"]);
    assert!(output.status.success());
    let text = String::from_utf8(output.stdout).unwrap();
    assert!(
        text.contains("link 1:") && text.contains("link 2:"),
        "{text}"
    );
    // βl of the free tip, in the table with seven decimals.
    assert!(
        text.contains("1.8751041") && text.contains("4.6940911") && text.contains("7.8547574"),
        "{text}"
    );
}

#[test]
fn bad_spec_file_is_an_error_naming_the_field() {
    let paper = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../model_spec/specs/paper.toml"
    ))
    .unwrap();
    let bad = paper.replacen("length = 0.5\n", "length = -0.5\n", 1);
    assert_ne!(bad, paper);
    let path = temporary_spec("bad", &bad);
    let output = flexarm(&["modes", "--spec", path.to_str().unwrap()]);
    std::fs::remove_file(&path).unwrap();
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8(output.stderr).unwrap();
    assert!(stderr.starts_with("error: "), "{stderr}");
    assert!(
        stderr.contains("link[2].length: must be > 0, got -0.5"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(output.stdout.is_empty());
}

#[test]
fn missing_spec_file_is_an_error_naming_the_path() {
    let output = flexarm(&["modes", "--spec", "no/such/spec.toml"]);
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8(output.stderr).unwrap();
    assert!(
        stderr.starts_with("error: ") && stderr.contains("no/such/spec.toml"),
        "{stderr}"
    );
}

#[test]
fn negative_payload_is_an_error_naming_the_field() {
    let output = flexarm(&["modes", "--payload-kg", "-0.1"]);
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8(output.stderr).unwrap();
    assert_eq!(
        stderr.trim_end(),
        "error: payload.mass: must be >= 0, got -0.1"
    );
}
