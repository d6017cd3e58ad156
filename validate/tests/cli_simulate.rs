//! `flexarm simulate` runs as a program: the CSV has the documented header, one row per step
//! including t = 0, full-precision numbers; the two backends agree; an RK4 step that cannot
//! be stable and other bad input are refused with `error: …` and exit code 2.

mod common;
use common::flexarm;

use std::process::Output;

fn stdout_of(args: &[&str]) -> String {
    let output = flexarm(args);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout).expect("UTF-8")
}

/// The data rows of a CSV text as numbers.
fn rows(csv: &str) -> Vec<Vec<f64>> {
    csv.lines()
        .skip(1)
        .map(|line| {
            line.split(',')
                .map(|field| field.parse::<f64>().expect("a number"))
                .collect()
        })
        .collect()
}

fn assert_refused(output: &Output, expected: &[&str]) {
    assert_eq!(output.status.code(), Some(2), "exit code");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.starts_with("error: "), "{stderr}");
    for text in expected {
        assert!(stderr.contains(text), "missing {text:?} in {stderr}");
    }
    assert!(!stderr.contains("panicked"), "{stderr}");
}

const HEADER: &str =
    "t,theta1,theta2,q11,q12,q21,q22,dtheta1,dtheta2,dq11,dq12,dq21,dq22,tau1,tau2,a1,a2,energy";

#[test]
fn the_default_run_is_the_papers_first_payload_with_one_row_per_step() {
    let path = std::env::temp_dir().join(format!("flexarm_simulate_{}.csv", std::process::id()));
    let message = stdout_of(&["simulate", "--out", path.to_str().unwrap()]);
    assert!(message.contains("5001 samples"), "{message}");
    let csv = std::fs::read_to_string(&path).expect("the CSV file");
    let _ = std::fs::remove_file(&path);
    assert_eq!(csv.lines().next(), Some(HEADER));
    let data = rows(&csv);
    assert_eq!(data.len(), 5001, "t = 0 … 5 s every 1 ms");
    for (k, row) in data.iter().enumerate() {
        assert_eq!(row.len(), 18);
        assert!(
            (row[0] - k as f64 * 1e-3).abs() < 1e-12,
            "row {k}: t = {}",
            row[0]
        );
    }
    // From rest at Q = 0 under +0.2 N m; the torque reverses at 1 s and stops at 2 s.
    assert!(data[0][1..13].iter().all(|&v| v == 0.0));
    assert_eq!((data[0][13], data[0][14]), (0.2, 0.2));
    assert_eq!((data[1000][13], data[1500][14]), (-0.2, -0.2));
    assert_eq!((data[2000][13], data[5000][14]), (0.0, 0.0));
    // The joint-2 angle ends several radians round (Fig. 3), the energy is positive.
    assert!(data[5000][2] > 5.0, "θ2(5 s) = {}", data[5000][2]);
    assert!(data[5000][17] > 0.0);
}

#[test]
fn numbers_are_written_in_full_precision() {
    let csv = stdout_of(&["simulate", "--duration", "0.01"]);
    let line = csv.lines().nth(10).expect("row 10");
    // θ2 at 9 ms: a shortest round-trip decimal has far more than six digits.
    let theta2 = line.split(',').nth(2).expect("theta2");
    let digits = theta2.chars().filter(char::is_ascii_digit).count();
    assert!(digits > 12, "{theta2}");
    let value: f64 = theta2.parse().expect("number");
    assert_eq!(format!("{value:?}"), theta2, "round trip");
}

#[test]
fn generated_and_numeric_backends_give_the_same_run() {
    let args = ["simulate", "--duration", "0.02", "--payload-kg", "0.05"];
    let generated = rows(&stdout_of(&args));
    let mut numeric_args = args.to_vec();
    numeric_args.extend(["--backend", "numeric"]);
    let numeric = rows(&stdout_of(&numeric_args));
    assert_eq!(generated.len(), 21);
    assert_eq!(numeric.len(), 21);
    for (g, n) in generated.iter().zip(&numeric) {
        for (column, (a, b)) in g.iter().zip(n).enumerate() {
            let scale = a.abs().max(b.abs()).max(1e-12);
            assert!(
                (a - b).abs() <= 1e-8 * scale,
                "t = {}: column {column}: {a} vs {b}",
                g[0]
            );
        }
    }
}

#[test]
fn three_modes_get_more_columns_and_need_a_smaller_step() {
    let csv = stdout_of(&[
        "simulate",
        "--modes",
        "3",
        "--step",
        "0.0002",
        "--duration",
        "0.002",
    ]);
    assert_eq!(
        csv.lines().next(),
        Some(
            "t,theta1,theta2,q11,q12,q13,q21,q22,q23,dtheta1,dtheta2,dq11,dq12,dq13,dq21,dq22,\
             dq23,tau1,tau2,a1,a2,energy"
        )
    );
    assert_eq!(rows(&csv).len(), 11);
    assert!(rows(&csv).iter().all(|row| row.len() == 22));
}

#[test]
fn three_modes_at_the_papers_step_are_refused_with_the_largest_stable_step() {
    let output = flexarm(&["simulate", "--modes", "3"]);
    assert_refused(
        &output,
        &["step 0.001 s cannot be stable", "use a step of at most"],
    );
    assert!(output.stdout.is_empty(), "no partial CSV");
    // The step the message suggests is one the run accepts.
    let message = String::from_utf8_lossy(&output.stderr).into_owned();
    let suggested = message
        .split("for example ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .expect("a suggested step");
    let accepted = flexarm(&[
        "simulate",
        "--modes",
        "3",
        "--step",
        suggested,
        "--out",
        "/dev/null",
    ]);
    assert!(
        accepted.status.success(),
        "{suggested}: {}",
        String::from_utf8_lossy(&accepted.stderr)
    );
}

/// A torque far beyond the arm's range: the run stops, and says that it diverged, when, and
/// in which coordinate.
#[test]
fn a_diverging_run_says_that_it_diverged_when_and_where() {
    let dir = std::env::temp_dir().join(format!("flexarm-diverge-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let experiment = dir.join("huge_torque.toml");
    std::fs::write(
        &experiment,
        "name = \"2000 N m\"\nduration = 1.0\nstep = 0.001\npayloads_kg = [0.0]\n\n\
         [torque]\nkind = \"bang_bang\"\namplitude = [2000.0, 2000.0]\nwidth = 0.5\n",
    )
    .unwrap();
    let output = flexarm(&["simulate", "--experiment", experiment.to_str().unwrap()]);
    assert_refused(
        &output,
        &["the run diverged", "at t = ", "the largest coordinate was"],
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn unsupported_mode_counts_and_bad_files_are_clear_errors() {
    assert_refused(
        &flexarm(&["simulate", "--modes", "4"]),
        &["no generated closed-form module for 4 modes per link"],
    );
    assert_refused(
        &flexarm(&["simulate", "--experiment", "no/such/experiment.toml"]),
        &["no/such/experiment.toml"],
    );
    assert_refused(
        &flexarm(&["simulate", "--duration", "0.0105"]),
        &["not a whole number of steps"],
    );
    assert_refused(&flexarm(&["simulate", "--payload-kg", "-1"]), &["payload"]);
}

#[test]
fn a_non_positive_step_or_duration_is_refused_naming_the_option() {
    for (flag, value) in [("--step", "-0.001"), ("--step", "0"), ("--duration", "-5")] {
        let output = flexarm(&["simulate", flag, value]);
        assert_refused(&output, &[flag.trim_start_matches("--"), "positive"]);
    }
}

/// `--foreshortening true` runs the foreshortened closed form: from rest, where the links are
/// straight, it starts as the paper's kinematics do and departs from them once they bend; 3 modes per link have no foreshortened module and are refused.
#[test]
fn foreshortening_is_an_option_of_the_run() {
    let args = |foreshortening: &str| {
        stdout_of(&[
            "simulate",
            "--duration",
            "0.5",
            "--foreshortening",
            foreshortening,
        ])
    };
    let (paper, foreshortened) = (rows(&args("false")), rows(&args("true")));
    assert_eq!(paper, rows(&stdout_of(&["simulate", "--duration", "0.5"])));
    assert_eq!(paper.len(), foreshortened.len());
    // At rest the links are straight and both kinematics agree, end-point accelerations and
    // energy included, to round-off.
    for (a, b) in paper[0].iter().zip(&foreshortened[0]) {
        assert!(
            (a - b).abs() <= 1e-12 * a.abs().max(1e-9),
            "{:?} vs {:?}",
            paper[0],
            foreshortened[0]
        );
    }
    let last = paper.len() - 1;
    assert!(
        (paper[last][1] - foreshortened[last][1]).abs() > 1e-4,
        "θ1(0.5 s): {} and {}",
        paper[last][1],
        foreshortened[last][1]
    );
    assert_refused(
        &flexarm(&[
            "simulate",
            "--modes",
            "3",
            "--foreshortening",
            "true",
            "--step",
            "0.0002",
        ]),
        &["no generated closed-form module of the foreshortened kinematics for 3 modes per link"],
    );
}

#[test]
fn an_adaptive_integrator_keeps_the_samples_and_reports_its_cost() {
    let args = [
        "simulate",
        "--duration",
        "0.5",
        "--integrator",
        "dop853",
        "--rtol",
        "1e-9",
        "--atol",
        "1e-11",
    ];
    let output = flexarm(&args);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let adaptive = rows(&String::from_utf8(output.stdout).expect("UTF-8"));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("dop853 (rtol 1e-9, atol 1e-11): ") && stderr.contains("evaluations of Q̈"),
        "{stderr}"
    );
    // RK4 at 0.1 ms, every tenth sample: its error (about 1e-10 rad) is far below the bound.
    let rk4: Vec<Vec<f64>> = rows(&stdout_of(&[
        "simulate",
        "--duration",
        "0.5",
        "--step",
        "0.0001",
    ]))
    .into_iter()
    .step_by(10)
    .collect();
    assert_eq!(adaptive.len(), 501);
    assert_eq!(rk4.len(), 501);
    for (a, r) in adaptive.iter().zip(&rk4) {
        assert!((a[0] - r[0]).abs() < 1e-12, "the same sample times");
        // θ1, θ2 agree to the adaptive run's tolerance.
        assert!(
            (a[1] - r[1]).abs() < 1e-7 && (a[2] - r[2]).abs() < 1e-7,
            "t = {}",
            a[0]
        );
    }
}

#[test]
fn bad_integrators_and_tolerances_are_refused_naming_the_option() {
    assert_refused(
        &flexarm(&["simulate", "--integrator", "euler"]),
        &[
            "unknown integrator \"euler\"",
            "rk4, dopri5, dop853, sdirk4, rodas4, rodas5p",
        ],
    );
    for (option, value) in [
        ("--rtol", "0"),
        ("--rtol", "1"),
        ("--rtol", "NaN"),
        ("--atol", "-1"),
    ] {
        assert_refused(
            &flexarm(&["simulate", "--integrator", "dopri5", option, value]),
            &[option],
        );
    }
}
