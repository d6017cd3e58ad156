//! `flexarm equilibrium`: the JSON document has exactly the keys and shapes, the arm
//! held horizontal sags and needs the static moment of its weight at joint 1, the text output
//! reports the equilibrium and the frequencies about it, and bad input is an `error: …` naming
//! it with exit code 2.

mod common;
use common::{flexarm, json, numbers, sorted_keys};

const VERTICAL: &str = "model_spec/specs/vertical.toml";
const G: f64 = 9.81;

#[test]
fn json_has_the_documented_keys_and_shapes() {
    let document = json(&[
        "equilibrium",
        "--spec",
        VERTICAL,
        "--theta",
        "0,0",
        "--modes",
        "3",
        "--json",
    ]);
    let keys = sorted_keys(&document);
    assert_eq!(
        keys,
        ["holding_torque", "q", "tip_deflection_m", "tip_positions"]
    );
    assert_eq!(numbers(&document["q"]).len(), 6);
    assert_eq!(numbers(&document["holding_torque"]).len(), 2);
    let deflection = numbers(&document["tip_deflection_m"]);
    assert_eq!(deflection.len(), 2);
    // Held horizontal, both links sag (gravity pulls along −y, the links' transverse axis).
    assert!(deflection.iter().all(|&v| v < 0.0), "{deflection:?}");
    let positions = document["tip_positions"].as_array().expect("two points");
    assert_eq!(positions.len(), 2);
    let tip = numbers(&positions[1]);
    assert!(
        tip[1] < deflection[0],
        "the tip lies below joint 2: {tip:?}"
    );
}

#[test]
fn holding_torques_of_a_stiff_horizontal_arm_are_the_static_moments_of_its_weight() {
    // Nearly rigid links: the torques are the rigid arm's, g Σ m x about each joint.
    let stiff = std::env::temp_dir().join(format!("flexarm-stiff-{}.toml", std::process::id()));
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../model_spec/specs/vertical.toml"
    ))
    .unwrap()
    .replace("ei = 20.0", "ei = 1.0e7");
    std::fs::write(&stiff, text).unwrap();
    let document = json(&[
        "equilibrium",
        "--spec",
        stiff.to_str().unwrap(),
        "--theta",
        "0,0",
        "--payload-kg",
        "0.1",
        "--json",
    ]);
    std::fs::remove_file(&stiff).unwrap();
    let (l, m, motor2, payload) = (0.5, 0.1, 1.0, 0.1);
    let joint2 = G * (m * l / 2.0 + payload * l);
    // About joint 1: link 1's centre, and everything beyond it at l, plus link 2's and the
    // payload's lever beyond joint 2.
    let joint1 = G * (m * l / 2.0 + (motor2 + m + payload) * l) + joint2;
    let torque = numbers(&document["holding_torque"]);
    for (found, expected) in torque.iter().zip([joint1, joint2]) {
        assert!(
            (found - expected).abs() < 1e-5 * expected,
            "{torque:?} vs {joint1}, {joint2}"
        );
    }
}

#[test]
fn text_output_reports_the_equilibrium_and_its_frequencies() {
    let output = flexarm(&[
        "equilibrium",
        "--spec",
        VERTICAL,
        "--theta=-1.5707963267948966,0",
    ]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let text = String::from_utf8(output.stdout).unwrap();
    for expected in [
        "holding torque τ1",
        "tip deflection v2(l2)",
        "hubs free:",
        "hubs clamped:",
        "q22",
    ] {
        assert!(text.contains(expected), "no {expected:?} in\n{text}");
    }
}

#[test]
fn without_gravity_the_arm_is_undeflected_and_needs_no_torque() {
    let document = json(&["equilibrium", "--theta", "0.3,-0.2", "--json"]);
    assert!(numbers(&document["q"]).iter().all(|&q| q == 0.0));
    assert_eq!(numbers(&document["holding_torque"]), [0.0, 0.0]);
}

#[test]
fn bad_input_is_an_error_naming_it() {
    for (args, message) in [
        (
            &["equilibrium", "--theta", "0"][..],
            "--theta: expected 2 comma-separated values (theta1, theta2), got 1",
        ),
        (
            &["equilibrium", "--theta", "0,x"][..],
            "--theta: value 2 `x` is not a number",
        ),
        (
            &["equilibrium", "--theta", "nan,0"][..],
            "--theta: value 1 is not finite (NaN)",
        ),
        (
            &["equilibrium", "--theta", "0,0", "--gravity", "-1"][..],
            "gravity.acceleration: must be >= 0, got -1",
        ),
        (
            &["equilibrium", "--theta", "0,0", "--modes", "4"][..],
            "no generated closed-form module for 4 modes per link",
        ),
        // 100 kg on Table I's links under gravity: metres of deflection on a 0.5 m link,
        // far outside the model's small deflections.
        (
            &[
                "equilibrium",
                "--theta",
                "0,0",
                "--gravity",
                "9.81",
                "--payload-kg",
                "100",
            ][..],
            "beyond the model's small deflections (at most 10 % of the length)",
        ),
    ] {
        let output = flexarm(args);
        assert_eq!(output.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(stderr.contains(message), "{args:?}: {stderr}");
    }
}
