//! `flexarm` with arms of one and three links: `exact`, `modes`, `modal`, `simulate`,
//! `linearise` and `equilibrium` run for any number of links and say which joints they
//! describe; the commands that run the two-link closed form only exit with 2 and a message
//! naming the cause, never a panic.

mod common;
use common::{flexarm, json, numbers, sorted_keys};

const ONE_LINK: &str = "model_spec/specs/one_link.toml";
const THREE_LINKS: &str = "model_spec/specs/three_links.toml";

#[test]
fn exact_runs_for_one_and_three_links_and_names_their_joint_angles() {
    let one = json(&["exact", "--spec", ONE_LINK, "--json"]);
    assert_eq!(
        sorted_keys(&one),
        [
            "hubs_clamped_hz",
            "hubs_free_hz",
            "joint_angles",
            "payload_kg"
        ]
    );
    assert_eq!(numbers(&one["joint_angles"]), Vec::<f64>::new());
    // The one-link cantilever (hubs clamped) of Table I: (1.8751)² √(EI / ρ l⁴) / 2π.
    let cantilever = 1.875_104_068_711_961_f64.powi(2) * (1.0 / (0.2 * 0.5_f64.powi(4))).sqrt()
        / std::f64::consts::TAU;
    let clamped = numbers(&one["hubs_clamped_hz"]);
    assert!(
        (clamped[0] - cantilever).abs() < 1e-9 * cantilever,
        "{clamped:?}"
    );
    let three = json(&[
        "exact",
        "--spec",
        THREE_LINKS,
        "--json",
        "--joint-angles",
        "0.4,-1.1",
        "--count",
        "3",
    ]);
    assert_eq!(numbers(&three["joint_angles"]), [0.4, -1.1]);
    assert_eq!(numbers(&three["hubs_free_hz"]).len(), 3);
    let output = flexarm(&["exact", "--spec", THREE_LINKS, "--count", "2"]);
    let text = String::from_utf8_lossy(&output.stdout);
    assert!(
        text.contains("3-link arm") && text.contains("θ1 to θ3"),
        "{text}"
    );
}

#[test]
fn modes_prints_every_link_of_a_chain() {
    let document = json(&["modes", "--spec", THREE_LINKS, "--json"]);
    let links = document["links"].as_array().expect("links");
    assert_eq!(links.len(), 3);
    assert_eq!(links[1]["tip_mass"].as_f64(), Some(1.1));
}

#[test]
fn commands_of_the_two_link_closed_form_refuse_other_link_counts_naming_the_cause() {
    for spec in [ONE_LINK, THREE_LINKS] {
        for command in [
            vec!["eval", "--q", "0,0,0,0,0,0", "--qdot", "0,0,0,0,0,0"],
            vec!["convergence"],
            vec!["robustness"],
        ] {
            let mut args = command.clone();
            args.extend(["--spec", spec]);
            let output = flexarm(&args);
            let message = String::from_utf8_lossy(&output.stderr);
            assert_eq!(output.status.code(), Some(2), "{args:?}: {message}");
            assert!(
                message.contains("the closed form covers 2 links so far"),
                "{args:?}: {message}"
            );
        }
    }
}

#[test]
fn modal_runs_for_one_and_three_links_and_agrees_with_the_exact_chain() {
    for (spec, args) in [
        (ONE_LINK, vec![]),
        (THREE_LINKS, vec!["--tip-loads", "hinged", "--modes", "2"]),
    ] {
        let mut modal_args = vec!["modal", "--spec", spec, "--json"];
        modal_args.extend(&args);
        let modal = json(&modal_args);
        assert_eq!(
            sorted_keys(&modal),
            [
                "hubs_clamped",
                "hubs_free",
                "joint_angles",
                "max_stable_step_s",
                "payload_kg"
            ]
        );
        let exact = json(&["exact", "--spec", spec, "--json", "--count", "3"]);
        let assumed = numbers(&modal["hubs_free"]["undamped_hz"]);
        let exact_free = numbers(&exact["hubs_free_hz"]);
        // Rayleigh–Ritz: above the exact frequency; the lowest within 0.01 %.
        assert!(
            assumed[0] >= exact_free[0] * (1.0 - 1e-12),
            "{spec}: {assumed:?}"
        );
        assert!(
            (assumed[0] - exact_free[0]).abs() < 1e-4 * exact_free[0],
            "{spec}: {assumed:?} against {exact_free:?}"
        );
        let shares = modal["hubs_free"]["strain_energy_share"]
            .as_array()
            .expect("shares");
        let links = if spec == ONE_LINK { 1 } else { 3 };
        assert!(shares.iter().all(|share| numbers(share).len() == links));
    }
    let output = flexarm(&["modal", "--spec", THREE_LINKS]);
    let text = String::from_utf8_lossy(&output.stdout);
    assert!(
        text.contains("3-link arm") && text.contains("θ3 = 0 rad"),
        "{text}"
    );
}

#[test]
fn modal_of_a_chain_refuses_bad_angles_unknown_structures_and_plots_naming_the_cause() {
    for (args, expected) in [
        (
            vec!["modal", "--spec", THREE_LINKS, "--joint-angles", "0.1"],
            "joint_angles: 1 given for 3 links; expected 2",
        ),
        (
            vec!["modal", "--spec", ONE_LINK, "--theta2", "0.2"],
            "a one-link arm has no joint 2",
        ),
        (
            vec!["modal", "--spec", THREE_LINKS, "--modes", "5"],
            "3 links with 5 modes per link: the analysis of a chain covers 1 link with 1 to 6 \
             modes, 3 links with 1 to 3 modes, 4 links with 1 to 2 modes",
        ),
        (
            vec![
                "modal",
                "--spec",
                THREE_LINKS,
                "--plot",
                "/tmp/flexarm_chain_plot",
            ],
            "--plot: the mode-shape figures draw two links so far; this arm has 3",
        ),
    ] {
        let output = flexarm(&args);
        let message = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {message}");
        assert!(message.contains(expected), "{args:?}: {message}");
    }
}

#[test]
fn simulate_runs_chains_with_a_column_per_joint_and_refuses_a_torque_for_other_motors() {
    // One link under RK4, three links under DOPRI5: the header names every joint, mode,
    // motor and link, and the first torque row is the experiment's amplitudes.
    for (spec, experiment, integrator, header) in [
        (
            ONE_LINK,
            "model_spec/experiments/one_link_bang_bang.toml",
            "rk4",
            "t,theta1,q11,q12,dtheta1,dq11,dq12,tau1,a1,energy",
        ),
        (
            THREE_LINKS,
            "model_spec/experiments/three_links_bang_bang.toml",
            "dopri5",
            "t,theta1,theta2,theta3,q11,q12,q21,q22,q31,q32,dtheta1,dtheta2,dtheta3,dq11,dq12,\
             dq21,dq22,dq31,dq32,tau1,tau2,tau3,a1,a2,a3,energy",
        ),
    ] {
        let output = flexarm(&[
            "simulate",
            "--spec",
            spec,
            "--experiment",
            experiment,
            "--duration",
            "0.05",
            "--integrator",
            integrator,
        ]);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(output.status.success(), "{spec}: {stderr}");
        assert!(
            stderr.contains("running on the numeric reference model"),
            "{spec}: {stderr}"
        );
        let stdout = String::from_utf8_lossy(&output.stdout);
        let mut lines = stdout.lines();
        assert_eq!(lines.next(), Some(header));
        let links = header.split(',').filter(|c| c.starts_with("tau")).count();
        let first: Vec<f64> = lines
            .next()
            .expect("the sample at t = 0")
            .split(',')
            .map(|field| field.parse().expect("a number"))
            .collect();
        // t, Q, Q̇, τ, a, energy: 2 + 2 DOF + 2 links columns.
        let dof = (first.len() - 2 - 2 * links) / 2;
        let torques = &first[1 + 2 * dof..][..links];
        assert!(torques.iter().all(|&tau| tau == 0.2), "{spec}: {first:?}");
        assert_eq!(stdout.lines().count(), 1 + 51, "{spec}: 51 samples");
    }
    // The paper's experiment has two amplitudes: refused for three motors, naming the field.
    let output = flexarm(&["simulate", "--spec", THREE_LINKS, "--duration", "0.01"]);
    let message = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{message}");
    assert!(
        message.contains("torque.amplitude: 2 entries for 3 links; expected 3"),
        "{message}"
    );
    // What covers two links only is refused naming it.
    for extra in [vec!["--metrics"], vec!["--model", "linearised"]] {
        let mut args = vec![
            "simulate",
            "--spec",
            ONE_LINK,
            "--experiment",
            "model_spec/experiments/one_link_bang_bang.toml",
            "--duration",
            "0.01",
        ];
        args.extend(extra.iter().copied());
        let output = flexarm(&args);
        let message = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {message}");
        assert!(message.contains("two links so far"), "{args:?}: {message}");
    }
}

#[test]
fn linearise_and_equilibrium_run_chains_with_one_input_and_angle_per_joint() {
    // Three links at rest: 18 states, 3 inputs, the default outputs every joint angle and
    // end-point acceleration; A's flexible eigenvalues are those of `flexarm modal`.
    let document = json(&["linearise", "--spec", THREE_LINKS, "--json"]);
    let names = |key: &str| -> Vec<String> {
        document[key]
            .as_array()
            .expect(key)
            .iter()
            .map(|name| name.as_str().expect("a name").to_string())
            .collect()
    };
    assert_eq!(names("inputs"), ["tau1", "tau2", "tau3"]);
    assert_eq!(
        names("outputs"),
        ["theta1", "theta2", "theta3", "a1", "a2", "a3"]
    );
    assert_eq!(names("state").len(), 18);
    assert_eq!(names("state")[..4], ["theta1", "theta2", "theta3", "q11"]);
    let modal = json(&["modal", "--spec", THREE_LINKS, "--json"]);
    let lowest = modal["hubs_free"]["damped_hz"][0]
        .as_f64()
        .expect("a frequency");
    let from_a = document["eigenvalues"]
        .as_array()
        .expect("eigenvalues")
        .iter()
        .map(|pair| pair[1].as_f64().expect("Im λ") / (2.0 * std::f64::consts::PI))
        .filter(|hz| *hz > 0.0)
        .fold(f64::INFINITY, f64::min);
    assert!(
        (from_a - lowest).abs() < 1e-8 * lowest,
        "{from_a} against {lowest}"
    );
    // A torque per motor, and a count that does not fit is refused naming the option.
    let output = flexarm(&["linearise", "--spec", ONE_LINK, "--tau", "0.1,0.2"]);
    let message = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{message}");
    assert!(
        message.contains("--tau: expected 1 comma-separated values (tau1), got 2"),
        "{message}"
    );

    // Equilibrium of one link under gravity: one holding torque, one tip deflection, the tip
    // position; two angles for one link are refused naming the option.
    let document = json(&[
        "equilibrium",
        "--spec",
        ONE_LINK,
        "--theta",
        "1.2",
        "--gravity",
        "0.5",
        "--json",
    ]);
    for key in ["holding_torque", "tip_deflection_m", "tip_positions"] {
        assert_eq!(document[key].as_array().map(Vec::len), Some(1), "{key}");
    }
    assert!(document["holding_torque"][0].as_f64().expect("τ1") > 0.0);
    let output = flexarm(&["equilibrium", "--spec", ONE_LINK, "--theta", "0.1,0.2"]);
    let message = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{message}");
    assert!(
        message.contains("--theta: expected 1 comma-separated values (theta1), got 2"),
        "{message}"
    );
}
