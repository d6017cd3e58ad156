//! `flexarm linearise`: the JSON document has exactly the keys and shapes, the plain
//! output lists the matrices and eigenvalues, and bad input is an `error: …` naming it with
//! exit code 2.

mod common;
use common::{flexarm, json, sorted_keys};

#[test]
fn json_at_rest_has_the_documented_keys_and_shapes() {
    let document = json(&["linearise", "--modes", "2", "--json"]);
    assert_eq!(
        sorted_keys(&document),
        [
            "A",
            "B",
            "C",
            "D",
            "discrete",
            "eigenvalues",
            "inputs",
            "outputs",
            "state"
        ]
    );
    let names = |key: &str| -> Vec<String> {
        document[key]
            .as_array()
            .expect("names")
            .iter()
            .map(|v| v.as_str().expect("a name").to_string())
            .collect()
    };
    assert_eq!(
        names("state"),
        [
            "theta1", "theta2", "q11", "q12", "q21", "q22", "dtheta1", "dtheta2", "dq11", "dq12",
            "dq21", "dq22"
        ]
    );
    assert_eq!(names("inputs"), ["tau1", "tau2"]);
    assert_eq!(names("outputs"), ["theta1", "theta2", "a1", "a2"]);
    let shape = |key: &str| {
        let rows = document[key].as_array().expect("rows");
        (rows.len(), rows[0].as_array().expect("a row").len())
    };
    assert_eq!(shape("A"), (12, 12));
    assert_eq!(shape("B"), (12, 2));
    assert_eq!(shape("C"), (4, 12));
    assert_eq!(shape("D"), (4, 2));
    assert_eq!(document["eigenvalues"].as_array().expect("pairs").len(), 12);
    assert!(document["discrete"].is_null());
    // The upper blocks of A are [0, I]; θ1 is read straight from the state.
    assert_eq!(document["A"][0][6], 1.0);
    assert_eq!(document["C"][0][0], 1.0);
    // The accelerations feel the torque directly at rest: D is non-zero there only.
    assert_eq!(document["D"][0][0], 0.0);
    assert!(document["D"][2][0].as_f64().expect("a number").abs() > 0.0);
}

#[test]
fn discrete_json_carries_the_step_and_the_hold_matrices() {
    let document = json(&[
        "linearise",
        "--modes",
        "1",
        "--q",
        "0.3,0.2,0.01,0",
        "--tau",
        "0.1,0",
        "--outputs",
        "p3x,p3y,v2",
        "--discrete",
        "0.001",
        "--json",
    ]);
    assert_eq!(document["discrete"]["step"], 0.001);
    assert_eq!(document["discrete"]["A"].as_array().expect("rows").len(), 8);
    assert_eq!(
        document["discrete"]["B"][0]
            .as_array()
            .expect("a row")
            .len(),
        2
    );
    assert_eq!(document["outputs"].as_array().expect("names").len(), 3);
}

#[test]
fn plain_output_lists_matrices_and_eigenvalues_with_frequencies_and_damping_ratios() {
    let output = flexarm(&["linearise", "--modes", "2"]);
    assert!(output.status.success());
    let text = String::from_utf8(output.stdout).expect("UTF-8");
    for needle in [
        "A:",
        "B:",
        "C:",
        "D:",
        "eigenvalues of A",
        "f (Hz)",
        "ζ",
        "dtheta1",
    ] {
        assert!(text.contains(needle), "missing `{needle}` in\n{text}");
    }
    // The exact zeros of `A` at rest are written as zeros, without a sign.
    assert!(text.contains("0.000000e0"), "{text}");
    assert!(!text.contains("-0.000000e0"), "{text}");
}

#[test]
fn help_texts_are_plain_words() {
    for command in [
        "simulate",
        "modal",
        "linearise",
        "reproduce",
        "equilibrium",
        "exact",
    ] {
        let output = flexarm(&[command, "--help"]);
        assert!(output.status.success(), "{command}");
        let text = String::from_utf8_lossy(&output.stdout);
        assert!(
            !text.contains("[`"),
            "{command} --help shows rustdoc links:\n{text}"
        );
    }
}

/// Runs `flexarm linearise ARGS` and returns its stderr, asserting exit code 2.
fn refused(args: &[&str]) -> String {
    let mut all = vec!["linearise"];
    all.extend_from_slice(args);
    let output = flexarm(&all);
    assert_eq!(output.status.code(), Some(2), "{args:?}");
    String::from_utf8(output.stderr).expect("UTF-8")
}

#[test]
fn bad_input_is_an_error_naming_it() {
    let wrong_length = refused(&["--modes", "2", "--q", "0,0,0"]);
    assert!(
        wrong_length.starts_with("error: --q: expected 6"),
        "{wrong_length}"
    );
    let nan = refused(&["--modes", "1", "--q", "0,NaN,0,0"]);
    assert!(
        nan.starts_with("error: --q: value 2 is not finite"),
        "{nan}"
    );
    let tau = refused(&["--tau", "1"]);
    assert!(tau.starts_with("error: --tau: expected 2"), "{tau}");
    let output = refused(&["--outputs", "theta1,tip"]);
    assert!(
        output.starts_with("error: --outputs: unknown output `tip`"),
        "{output}"
    );
    for step in ["0", "-0.001", "nan"] {
        let message = refused(&["--discrete", step]);
        assert!(
            message.starts_with("error: --discrete must be a positive step"),
            "{message}"
        );
    }
}
