//! `flexarm eval` runs as a program: the JSON has exactly the documented keys, its numbers
//! are consistent (T = ½ Q̇ᵀ M Q̇, U = ½ Qᵀ K Q, tips of the straight arm), and a state of the
//! wrong length is refused with the expected count (exit code 2).

mod common;
use common::{flexarm, json, numbers, sorted_keys};

use serde_json::Value;

fn matrix(value: &Value) -> Vec<Vec<f64>> {
    value
        .as_array()
        .expect("rows")
        .iter()
        .map(numbers)
        .collect()
}

fn quadratic_form(m: &[Vec<f64>], x: &[f64]) -> f64 {
    let mut sum = 0.0;
    for (i, row) in m.iter().enumerate() {
        for (j, value) in row.iter().enumerate() {
            sum += x[i] * value * x[j];
        }
    }
    sum
}

const Q: &str = "0.3,-0.7,0.002,-0.0005,0.001,0.0003";
const QDOT: &str = "0.8,-1.1,0.05,-0.02,0.03,0.01";

#[test]
fn json_has_exactly_the_documented_keys_and_shapes() {
    let document = json(&["eval", "--q", Q, "--qdot", QDOT, "--json"]);
    let keys = sorted_keys(&document);
    assert_eq!(
        keys,
        [
            "damping",
            "f",
            "g",
            "kinetic_energy",
            "mass_matrix",
            "potential_energy",
            "stiffness",
            "tip_positions"
        ]
    );
    for name in ["mass_matrix", "stiffness", "damping"] {
        let m = matrix(&document[name]);
        assert_eq!(m.len(), 6, "{name}");
        assert!(m.iter().all(|row| row.len() == 6), "{name}");
    }
    assert_eq!(numbers(&document["f"]).len(), 6);
    assert_eq!(numbers(&document["g"]).len(), 6);
    let tips = matrix(&document["tip_positions"]);
    assert_eq!(tips.len(), 2);
    assert!(tips.iter().all(|p| p.len() == 2));
}

#[test]
fn the_energies_are_the_quadratic_forms_of_m_and_k() {
    let document = json(&["eval", "--q", Q, "--qdot", QDOT, "--json"]);
    let q: Vec<f64> = Q.split(',').map(|v| v.parse().unwrap()).collect();
    let qd: Vec<f64> = QDOT.split(',').map(|v| v.parse().unwrap()).collect();
    let mass = matrix(&document["mass_matrix"]);
    for (i, row) in mass.iter().enumerate() {
        for (j, value) in row.iter().enumerate() {
            let scale = row[i].abs().max(1.0);
            assert!((value - mass[j][i]).abs() <= 1e-14 * scale, "M[{i}][{j}]");
        }
    }
    let kinetic = document["kinetic_energy"].as_f64().unwrap();
    let expected = 0.5 * quadratic_form(&mass, &qd);
    assert!(
        (kinetic - expected).abs() <= 1e-12 * expected,
        "{kinetic} vs {expected}"
    );
    let potential = document["potential_energy"].as_f64().unwrap();
    let expected = 0.5 * quadratic_form(&matrix(&document["stiffness"]), &q);
    assert!(
        (potential - expected).abs() <= 1e-12 * expected,
        "{potential} vs {expected}"
    );
    // The rigid rows of K and D are zero.
    for name in ["stiffness", "damping"] {
        let m = matrix(&document[name]);
        assert!(m[0].iter().chain(&m[1]).all(|&v| v == 0.0), "{name}");
    }
}

#[test]
fn the_straight_arm_at_rest_has_its_tips_on_the_x_axis() {
    let document = json(&[
        "eval",
        "--q",
        "0,0,0,0,0,0",
        "--qdot",
        "0,0,0,0,0,0",
        "--json",
    ]);
    let tips = matrix(&document["tip_positions"]);
    assert_eq!(tips, [vec![0.5, 0.0], vec![1.0, 0.0]]);
    assert_eq!(document["kinetic_energy"].as_f64(), Some(0.0));
    assert!(numbers(&document["f"]).iter().all(|&v| v == 0.0));
}

#[test]
fn one_mode_per_link_takes_four_values() {
    let document = json(&[
        "eval",
        "--modes",
        "1",
        "--q",
        "0.1,0.2,0.001,0.002",
        "--qdot",
        "0,0,0,0",
        "--json",
    ]);
    assert_eq!(matrix(&document["mass_matrix"]).len(), 4);
}

#[test]
fn the_readable_form_names_the_terms() {
    let output = flexarm(&["eval", "--q", Q, "--qdot", QDOT]);
    assert!(output.status.success());
    let text = String::from_utf8_lossy(&output.stdout);
    for term in [
        "mass matrix M(Q)",
        "stiffness K",
        "kinetic energy T",
        "p3 (tip)",
    ] {
        assert!(text.contains(term), "missing {term}: {text}");
    }
}

#[test]
fn a_wrong_number_of_values_says_how_many_were_expected() {
    let output = flexarm(&["eval", "--q", "0.1,0.2,0.3", "--qdot", QDOT, "--json"]);
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.starts_with("error: --q: expected 6 comma-separated values"),
        "{stderr}"
    );
    assert!(stderr.contains("got 3"), "{stderr}");
    assert!(output.stdout.is_empty());

    let output = flexarm(&["eval", "--modes", "3", "--q", Q, "--qdot", QDOT]);
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("expected 8"));

    let output = flexarm(&["eval", "--q", "0,0,x,0,0,0", "--qdot", QDOT]);
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("`x` is not a number"));
}
