//! The work–precision study of the integrators (benches/README.md "Integrators",
//! docs/ACCURACY.md "Integrators"): the paper's manoeuvre (bang-bang torque, 5 s, no
//! payload) with 2 and 3 modes per link in the `physical` and `hinged` bases, integrated by
//! RK4 at several steps and by each adaptive integrator at several tolerances; for each run
//! the error of `θ = (θ1, θ2)` at 5 s and its largest error over the run's 1 ms samples
//! against a DOP853 reference at `rtol = atol = 1e-13`, and the wall time (the fastest of
//! repeated runs, state-only outputs).
//!
//! ```sh
//! cargo run --release -p benches --example work_precision -- [OUT_DIR] [FILTER ...]
//! ```
//!
//! A filter restricts the study: a method (`rk4`, `dopri5`, `dop853`, `sdirk4`, `rodas4`) or a model
//! (`physical:3`, `hinged:2`); without a filter of a kind, all of that kind run.
//!
//! Writes the table to standard output and each reference's `θ` samples to
//! `OUT_DIR/reference_{basis}_{modes}.csv` (default `target/work_precision`), which
//! `benches/work_precision_scipy.py` reads to score SciPy's `solve_ivp` on the same model.

use std::io::Write;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use model_spec::{Experiment, ModalModel, Spec, TipLoadPreset};
use validate::model::{Arm, Dynamics};
use validate::simulate::{
    simulate, Integrator, IntegratorStats, Outputs, SimulationOptions, Tolerances, Trajectory,
};

/// Runs each configuration again until this much time has been spent on it (at least twice).
const TIMING_BUDGET: Duration = Duration::from_millis(300);

struct Row {
    method: String,
    setting: String,
    end_error: f64,
    max_error: f64,
    seconds: f64,
    stats: IntegratorStats,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out_dir = args
        .next()
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("target/work_precision"));
    let (models, methods): (Vec<String>, Vec<String>) = args.partition(|arg| arg.contains(':'));
    for method in &methods {
        if Integrator::parse(method).is_none() {
            let known: Vec<&str> = Integrator::ALL.iter().map(|i| i.name()).collect();
            return Err(format!("unknown method `{method}`: {}", known.join(", ")).into());
        }
    }
    std::fs::create_dir_all(&out_dir)?;
    let experiment = Experiment::paper();
    println!("| basis | modes | method | step or tolerance | error θ(5 s), rad | max error, rad | wall time, ms | steps (rejected) | Q̈ evaluations | Jacobians |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for basis in [TipLoadPreset::Physical, TipLoadPreset::Hinged] {
        for modes in [2, 3] {
            let name = format!("{}:{modes}", basis.as_str());
            if !models.is_empty() && !models.contains(&name) {
                continue;
            }
            let spec = Spec::paper()
                .with_modes_per_link(modes)?
                .with_tip_loads(basis);
            let model = ModalModel::new(&spec)?;
            let rows = validate::with_arm!(&model, DOF, |arm| study(
                &arm,
                &experiment,
                &out_dir.join(format!("reference_{}_{modes}.csv", basis.as_str())),
                &methods
            ))??;
            for row in rows {
                println!(
                    "| {} | {modes} | {} | {} | {:.2e} | {:.2e} | {:.3} | {} ({}) | {} | {} |",
                    basis.as_str(),
                    row.method,
                    row.setting,
                    row.end_error,
                    row.max_error,
                    row.seconds * 1e3,
                    row.stats.accepted_steps,
                    row.stats.rejected_steps,
                    row.stats.acceleration_evaluations,
                    row.stats.jacobian_evaluations
                );
            }
        }
    }
    Ok(())
}

/// Every run of one model, scored against its reference (written to `reference_path`).
fn study<const DOF: usize, B: Dynamics<DOF>>(
    arm: &Arm<B, DOF>,
    experiment: &Experiment,
    reference_path: &std::path::Path,
    methods: &[String],
) -> Result<Vec<Row>, Box<dyn std::error::Error>> {
    let wanted = |method: &str| methods.is_empty() || methods.iter().any(|m| m == method);
    let sample_step = 1e-3;
    let duration = experiment.duration;
    let adaptive = |integrator, tol: f64| {
        SimulationOptions::new(sample_step, duration)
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
        arm,
        &experiment.torque,
        [0.0; DOF],
        [0.0; DOF],
        &adaptive(Integrator::Dop853, 1e-13),
    )?;
    let mut file = std::io::BufWriter::new(std::fs::File::create(reference_path)?);
    writeln!(file, "t,theta1,theta2")?;
    for (t, q) in reference.time.iter().zip(&reference.q) {
        writeln!(file, "{t:?},{:?},{:?}", q[0], q[1])?;
    }
    file.flush()?;

    let mut rows = Vec::new();
    let mut run = |method: &str, setting: String, options: SimulationOptions| {
        if !wanted(method) {
            return;
        }
        let mut best = f64::INFINITY;
        let mut result: Option<Trajectory<DOF>> = None;
        let started = Instant::now();
        let mut repeats = 0;
        while repeats < 2 || started.elapsed() < TIMING_BUDGET {
            let start = Instant::now();
            let outcome = simulate(arm, &experiment.torque, [0.0; DOF], [0.0; DOF], &options);
            best = best.min(start.elapsed().as_secs_f64());
            match outcome {
                Ok(trajectory) => result = Some(trajectory),
                Err(error) => {
                    println!("<!-- {method} {setting}: {error} -->");
                    return;
                }
            }
            repeats += 1;
        }
        let trajectory = result.expect("a run");
        let (end_error, max_error) = theta_errors(&trajectory, &reference);
        rows.push(Row {
            method: method.to_string(),
            setting,
            end_error,
            max_error,
            seconds: best,
            stats: trajectory.stats,
        });
    };
    // RK4 from the paper's 1 ms down, each step a whole fraction of the 1 ms samples.
    for fraction in [1, 2, 3, 4, 5, 6, 8, 10, 12, 16, 20, 24, 32] {
        let step = duration / (5000.0 * f64::from(fraction));
        run(
            "rk4",
            format!("h = {:.4} ms", step * 1e3),
            SimulationOptions::new(step, duration).with_outputs(Outputs::State),
        );
    }
    for integrator in Integrator::ALL.into_iter().filter(|i| i.is_adaptive()) {
        for j in 0..=12 {
            let tol = 10f64.powf(-3.0 - 0.5 * f64::from(j));
            if integrator == Integrator::Sdirk4 && tol < 1e-9 {
                continue;
            }
            run(
                integrator.name(),
                format!("tol = {tol:.1e}"),
                adaptive(integrator, tol),
            );
        }
    }
    Ok(rows)
}

/// The largest `|θ_i − θ_i,ref|` at 5 s and over the samples the two runs share (the
/// reference's 1 ms samples; a finer RK4 run is read at every m-th sample).
fn theta_errors<const DOF: usize>(
    run: &Trajectory<DOF>,
    reference: &Trajectory<DOF>,
) -> (f64, f64) {
    let every = ((run.len() - 1) / (reference.len() - 1)).max(1);
    let error_at = |k: usize| {
        let (q, r) = (&run.q[k * every], &reference.q[k]);
        (q[0] - r[0]).abs().max((q[1] - r[1]).abs())
    };
    let last = reference.len() - 1;
    let max = (0..=last).map(error_at).fold(0.0, f64::max);
    (error_at(last), max)
}
