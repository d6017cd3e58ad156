//! The measurement behind docs/decisions/0015: the crate `ode_solvers` (its `Dop853` and
//! `Dopri5`, nalgebra `SVector` states) against `validate::simulate`'s own DOP853 and
//! Dormand–Prince on the same run: the paper's manoeuvre, 2 modes per link, `physical`,
//! 1 ms samples by dense output, the bang-bang switches at 1 s and 2 s as the ends of the
//! crate's integrations, `rtol = atol` from 1e-6 to 1e-12. Prints the error of `θ(5 s)`
//! against the own DOP853 at 1e-13, the wall time (fastest of repeated runs) and the
//! evaluations of `Q̈`.
//!
//! ```sh
//! cargo run --release -p benches --features ode-solvers-comparison --example ode_solvers_comparison
//! ```

use std::cell::Cell;
use std::time::{Duration, Instant};

use model_spec::{Experiment, ModalModel, Spec};
use ode_solvers::SVector;
use validate::dynamics::forward_dynamics;
use validate::model::generated::GeneratedModes2;
use validate::model::Arm;
use validate::simulate::{simulate, Integrator, Outputs, SimulationOptions, Tolerances};

const DOF: usize = 6;
type State = SVector<f64, 12>;

/// `(Q̇, Q̈)` under a constant torque, counting its calls.
struct Segment<'a> {
    arm: &'a Arm<GeneratedModes2, DOF>,
    force: [f64; DOF],
    calls: &'a Cell<u64>,
}

impl ode_solvers::System<f64, State> for Segment<'_> {
    fn system(&self, t: f64, y: &State, dy: &mut State) {
        self.calls.set(self.calls.get() + 1);
        let q: [f64; DOF] = std::array::from_fn(|i| y[i]);
        let qd: [f64; DOF] = std::array::from_fn(|i| y[DOF + i]);
        let qdd = forward_dynamics(self.arm, (&q, &qd), &self.force, t)
            .map(|solved| solved.qdd)
            .unwrap_or([f64::NAN; DOF]);
        for i in 0..DOF {
            dy[i] = qd[i];
            dy[DOF + i] = qdd[i];
        }
    }
}

/// θ(5 s) by the crate, integration by integration between the switches.
fn crate_run(
    arm: &Arm<GeneratedModes2, DOF>,
    dop853: bool,
    tol: f64,
    calls: &Cell<u64>,
) -> [f64; 2] {
    let mut y = State::zeros();
    for (start, end, torque) in [
        (0.0, 1.0, [0.2, 0.2]),
        (1.0, 2.0, [-0.2, -0.2]),
        (2.0, 5.0, [0.0, 0.0]),
    ] {
        let system = Segment {
            arm,
            force: arm.matrices.generalised_force(torque),
            calls,
        };
        y = if dop853 {
            let mut stepper = ode_solvers::Dop853::new(system, start, end, 1e-3, y, tol, tol);
            stepper.integrate().expect("crate run");
            *stepper.y_out().last().expect("a sample")
        } else {
            let mut stepper = ode_solvers::Dopri5::new(system, start, end, 1e-3, y, tol, tol);
            stepper.integrate().expect("crate run");
            *stepper.y_out().last().expect("a sample")
        };
    }
    [y[0], y[1]]
}

/// The fastest of repeated calls of `run` (at least 3, for at least 0.3 s), and its result.
fn timed<T>(mut run: impl FnMut() -> T) -> (f64, T) {
    let started = Instant::now();
    let mut best = f64::INFINITY;
    let mut repeats = 0;
    loop {
        let start = Instant::now();
        let result = run();
        best = best.min(start.elapsed().as_secs_f64());
        repeats += 1;
        if repeats >= 3 && started.elapsed() > Duration::from_millis(300) {
            return (best, result);
        }
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = ModalModel::new(&Spec::paper())?;
    let arm = GeneratedModes2::arm(&model)?;
    let experiment = Experiment::paper();
    let own = |integrator, tol: f64| {
        SimulationOptions::new(1e-3, 5.0)
            .with_outputs(Outputs::State)
            .with_integrator(
                integrator,
                Tolerances {
                    rtol: tol,
                    atol: tol,
                },
            )
    };
    let reference = simulate(
        &arm,
        &experiment.torque,
        [0.0; DOF],
        [0.0; DOF],
        &own(Integrator::Dop853, 1e-13),
    )?;
    let theta_ref = reference.q[reference.len() - 1];
    println!("| method | tol | error θ(5 s), rad | wall time, ms | Q̈ evaluations |");
    println!("|---|---|---|---|---|");
    for (name, integrator, dop853) in [
        ("dop853", Integrator::Dop853, true),
        ("dopri5", Integrator::Dopri5, false),
    ] {
        for tol in [1e-6, 1e-8, 1e-10, 1e-12] {
            let (seconds, run) = timed(|| {
                simulate(
                    &arm,
                    &experiment.torque,
                    [0.0; DOF],
                    [0.0; DOF],
                    &own(integrator, tol),
                )
                .expect("own run")
            });
            let q = run.q[run.len() - 1];
            let error = (q[0] - theta_ref[0]).abs().max((q[1] - theta_ref[1]).abs());
            println!(
                "| own {name} | {tol:.0e} | {error:.2e} | {:.3} | {} |",
                seconds * 1e3,
                run.stats.acceleration_evaluations
            );
            let calls = Cell::new(0);
            let (seconds, theta) = timed(|| {
                calls.set(0);
                crate_run(&arm, dop853, tol, &calls)
            });
            let error = (theta[0] - theta_ref[0])
                .abs()
                .max((theta[1] - theta_ref[1]).abs());
            println!(
                "| ode_solvers {name} | {tol:.0e} | {error:.2e} | {:.3} | {} |",
                seconds * 1e3,
                calls.get()
            );
        }
    }
    Ok(())
}
