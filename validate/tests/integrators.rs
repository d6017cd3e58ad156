//! The adaptive integrators against exact motions and against RK4: their error follows the
//! tolerance, the torque's switches end steps (so a run equals RK4 with steps that end
//! there), a state feedback sees the sampled state, and bad tolerances are refused naming
//! the option. (Each method's order and dense output: `simulate::adaptive`'s unit tests.)

use model_spec::Torque;
use validate::model::linear_system::LinearSystem;
use validate::model::{Arm, ModelMatrices};
use validate::simulate::{
    simulate, simulate_with_feedback, Integrator, SimulationError, SimulationOptions, Tolerances,
};

/// Every integrator that chooses its steps by a tolerance.
fn adaptive() -> impl Iterator<Item = Integrator> {
    Integrator::ALL.into_iter().filter(|i| i.is_adaptive())
}

/// The methods that solve with the Jacobian of `Q̈`.
fn is_implicit(integrator: Integrator) -> bool {
    matches!(
        integrator,
        Integrator::Sdirk4 | Integrator::Rodas4 | Integrator::Rodas5p
    )
}

/// A free hub (`J = 1`, gear ratio 2) and a damped spring-mass mode (`m = 1`, `k = 400`,
/// `c = 0.8`: ω = 20 rad/s, ζ = 0.02).
fn hub_and_mode() -> Arm<LinearSystem<2>, 2> {
    let system = LinearSystem::new([[1.0, 0.0], [0.0, 1.0]], [[0.0, 0.0], [0.0, 400.0]]);
    let matrices = ModelMatrices::new(system.stiffness, [[0.0, 0.0], [0.0, 0.8]], [2.0, 1.0]);
    Arm::new(system, matrices)
}

/// The exact motion of [`hub_and_mode`] from `θ = 0`, `q = 1` at rest under a constant
/// torque `τ_1`: `θ = τ_1 t²` (`θ̈ = 2 τ_1`), `q` the damped free vibration.
fn exact(t: f64, tau: f64) -> [f64; 4] {
    let (omega, zeta) = (20.0_f64, 0.02_f64);
    let omega_d = omega * (1.0 - zeta * zeta).sqrt();
    let decay = (-zeta * omega * t).exp();
    let (s, c) = (omega_d * t).sin_cos();
    [
        tau * t * t,
        decay * (c + zeta * omega / omega_d * s),
        2.0 * tau * t,
        -decay * omega * omega / omega_d * s,
    ]
}

fn options(integrator: Integrator, tol: f64, duration: f64) -> SimulationOptions {
    SimulationOptions::new(0.01, duration).with_integrator(
        integrator,
        Tolerances {
            rtol: tol,
            atol: tol,
        },
    )
}

/// The largest error of the state over the samples.
fn largest_error(integrator: Integrator, tol: f64) -> f64 {
    let torque = Torque::Step {
        amplitude: vec![0.3, 0.0],
    };
    let run = simulate(
        &hub_and_mode(),
        &torque,
        [0.0, 1.0],
        [0.0; 2],
        &options(integrator, tol, 2.0),
    )
    .expect("run");
    let mut largest = 0.0_f64;
    for k in 0..run.len() {
        let expected = exact(run.time[k], 0.3);
        let got = [run.q[k][0], run.q[k][1], run.qd[k][0], run.qd[k][1]];
        for (g, e) in got.iter().zip(expected) {
            largest = largest.max((g - e).abs());
        }
    }
    largest
}

#[test]
fn the_error_follows_the_tolerance() {
    for integrator in adaptive() {
        let (loose, tight) = (1e-5, 1e-8);
        let (at_loose, at_tight) = (
            largest_error(integrator, loose),
            largest_error(integrator, tight),
        );
        // Over 40 periods of a mode whose velocity reaches 20 (the norm is relative), the
        // error stays within a few hundred tolerances, and a thousandfold tighter tolerance
        // gives an error a thousandfold smaller, within a factor 3.
        for (tol, error) in [(loose, at_loose), (tight, at_tight)] {
            assert!(
                error < 300.0 * tol,
                "{integrator} at {tol:e}: error {error:e}"
            );
        }
        let ratio = at_loose / at_tight;
        assert!(
            (300.0..3000.0).contains(&ratio),
            "{integrator}: errors {at_loose:e} at {loose:e}, {at_tight:e} at {tight:e}"
        );
    }
}

#[test]
fn torque_switches_end_steps_so_a_run_equals_rk4_with_steps_that_end_there() {
    // Edges at 0.37 s and 0.74 s: on the 10 ms sample grid, inside every step a tolerance
    // would choose. RK4 at 0.1 ms holds the same torque between the same edges.
    let torque = Torque::BangBang {
        amplitude: vec![0.5, -0.2],
        width: 0.37,
    };
    let arm = hub_and_mode();
    let rk4 = simulate(
        &arm,
        &torque,
        [0.0, 0.5],
        [0.0; 2],
        &SimulationOptions::new(1e-4, 1.5),
    )
    .expect("RK4 run");
    for integrator in adaptive() {
        let tol = if is_implicit(integrator) {
            1e-11
        } else {
            1e-12
        };
        let run = simulate(
            &arm,
            &torque,
            [0.0, 0.5],
            [0.0; 2],
            &options(integrator, tol, 1.5),
        )
        .expect("adaptive run");
        assert_eq!(run.len(), 151);
        for k in 0..run.len() {
            assert_eq!(run.time[k], k as f64 * 0.01);
            assert_eq!(
                run.torque[k],
                rk4.torque[100 * k],
                "{integrator}: τ at sample {k}"
            );
            for i in 0..2 {
                let (a, b) = (run.q[k][i], rk4.q[100 * k][i]);
                assert!(
                    (a - b).abs() < 1e-8,
                    "{integrator}: Q{} at {} s: {a} vs {b}",
                    i + 1,
                    run.time[k]
                );
            }
        }
        // The hub is a double integrator under a piecewise-constant torque: the steps that
        // end at the edges integrate it exactly, so θ1 at 1.5 s is the exact one.
        // θ̈ = +a over [0, w), −a over [w, 2w): at rest from 2w on, at θ = a w².
        let (w, a) = (0.37, 2.0 * 0.5);
        let exact_theta = a * w * w;
        assert!(
            (run.q[run.len() - 1][0] - exact_theta).abs() < 1e-9,
            "{integrator}: θ1(1.5 s) = {}, exact {exact_theta}",
            run.q[run.len() - 1][0]
        );
    }
}

#[test]
fn a_state_feedback_is_called_at_each_sample_with_the_state_there() {
    // PD on the hub (θ̈ = 2 u): under a torque held over each sample the hub is a double
    // integrator, which each method integrates exactly, so the run follows the sampled-data
    // recursion θ_{k+1} = θ_k + h θ̇_k + h² u_k, θ̇_{k+1} = θ̇_k + 2 h u_k.
    let arm = hub_and_mode();
    let (h, target, kp, kd) = (0.01, 0.5, 4.0, 3.0);
    for integrator in adaptive() {
        let mut calls = Vec::new();
        let run = simulate_with_feedback(
            &arm,
            |t: f64, q: &[f64; 2], qd: &[f64; 2]| {
                calls.push((t, q[0], qd[0]));
                Ok([-kp * (q[0] - target) - kd * qd[0], 0.0])
            },
            [0.0; 2],
            [0.0; 2],
            &options(integrator, 1e-10, 2.0),
        )
        .expect("run");
        assert_eq!(calls.len(), run.len());
        let (mut theta, mut rate) = (0.0_f64, 0.0_f64);
        for (k, &(t, q, qd)) in calls.iter().enumerate() {
            assert_eq!((t, q, qd), (run.time[k], run.q[k][0], run.qd[k][0]));
            assert!(
                (q - theta).abs() < 1e-9 && (qd - rate).abs() < 1e-9,
                "{integrator} at {t}"
            );
            let u = -kp * (theta - target) - kd * rate;
            (theta, rate) = (theta + h * rate + h * h * u, rate + 2.0 * h * u);
        }
    }
}

#[test]
fn bad_tolerances_are_refused_naming_the_option() {
    let arm = hub_and_mode();
    for (rtol, atol, field) in [
        (0.0, 1e-6, "rtol"),
        (-1e-3, 1e-6, "rtol"),
        (f64::NAN, 1e-6, "rtol"),
        (1.0, 1e-6, "rtol"),
        (1e-3, 0.0, "atol"),
        (1e-3, -1.0, "atol"),
        (1e-3, f64::NAN, "atol"),
        (1e-3, f64::INFINITY, "atol"),
    ] {
        let options = SimulationOptions::new(0.01, 1.0)
            .with_integrator(Integrator::Dop853, Tolerances { rtol, atol });
        let error = simulate(&arm, &Torque::Zero, [0.0; 2], [0.0; 2], &options).unwrap_err();
        assert!(
            matches!(error, SimulationError::InvalidOption { field: f, .. } if f == field),
            "rtol {rtol}, atol {atol}: {error}"
        );
        assert!(error.to_string().contains(&format!("`{field}`")), "{error}");
    }
}

#[test]
fn runs_report_their_steps_and_evaluations() {
    let arm = hub_and_mode();
    let torque = Torque::Step {
        amplitude: vec![0.3, 0.0],
    };
    let rk4 = simulate(
        &arm,
        &torque,
        [0.0, 1.0],
        [0.0; 2],
        &SimulationOptions::new(0.01, 1.0),
    )
    .expect("run");
    assert_eq!(
        (
            rk4.stats.accepted_steps,
            rk4.stats.rejected_steps,
            rk4.stats.acceleration_evaluations
        ),
        (100, 0, 401)
    );
    for integrator in adaptive() {
        let run = simulate(
            &arm,
            &torque,
            [0.0, 1.0],
            [0.0; 2],
            &options(integrator, 1e-8, 1.0),
        )
        .expect("run");
        let stats = run.stats;
        assert!(stats.accepted_steps > 0, "{integrator}: {stats:?}");
        let per_step = match integrator {
            Integrator::Dopri5 => 6,
            Integrator::Dop853 => 12,
            _ => 5,
        };
        assert!(
            stats.acceleration_evaluations
                >= per_step * (stats.accepted_steps + stats.rejected_steps),
            "{integrator}: {stats:?}"
        );
        assert_eq!(stats.jacobian_evaluations > 0, is_implicit(integrator));
    }
}

#[test]
fn the_implicit_methods_keep_the_global_error_near_the_tolerance_on_the_stiff_arm() {
    // `physical` with 3 modes per link, whose linearisation has a real eigenvalue near
    // −3 900 1/s: the paper's bang-bang torque over 2 s (both switches), against DOP853 at
    // 1e-12. SDIRK4's Newton threshold shrinks with the tolerance, so its iteration error
    // stays below the truncation error; the Rosenbrock methods have no iteration, but their
    // order needs the exact Jacobian (the closed form). Either way θ's error follows the tolerance.
    use model_spec::{Experiment, ModalModel, Spec, TipLoadPreset};
    let spec = Spec::paper()
        .with_modes_per_link(3)
        .expect("3 modes")
        .with_tip_loads(TipLoadPreset::Physical);
    let model = ModalModel::new(&spec).expect("model");
    let torque = Experiment::paper().torque;
    let errors = validate::with_arm!(&model, DOF, |arm| {
        let run = |integrator, tol| {
            simulate(
                &arm,
                &torque,
                [0.0; DOF],
                [0.0; DOF],
                &SimulationOptions::new(1e-3, 2.0).with_integrator(
                    integrator,
                    Tolerances {
                        rtol: tol,
                        atol: tol,
                    },
                ),
            )
            .expect("run")
        };
        let reference = run(Integrator::Dop853, 1e-12);
        [Integrator::Sdirk4, Integrator::Rodas4, Integrator::Rodas5p].map(|integrator| {
            [1e-5, 1e-7].map(|tol| {
                let implicit = run(integrator, tol);
                let largest = (0..reference.len())
                    .map(|k| {
                        (0..2)
                            .map(|i| (implicit.q[k][i] - reference.q[k][i]).abs())
                            .fold(0.0, f64::max)
                    })
                    .fold(0.0, f64::max);
                (integrator, tol, largest)
            })
        })
    })
    .expect("generated module for 3 modes");
    for (integrator, tol, error) in errors.into_iter().flatten() {
        eprintln!("{integrator} at {tol:e}: largest |Δθ| {error:e} rad");
        assert!(
            error < 3.0 * tol,
            "{integrator} at {tol:e}: largest |Δθ| {error:e} rad"
        );
    }
}
