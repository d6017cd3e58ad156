//! `flexarm`: the command line of the two-link flexible arm project. This file only declares
//! the subcommands and dispatches; each lives in its own `cli/<name>.rs`. Errors print as
//! `error: <message>` on stderr with exit code 2 (clap's own usage errors also exit with 2).

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cli;

/// Closed-form dynamics of a planar two-link flexible manipulator with payload.
#[derive(Debug, Parser)]
#[command(name = "flexarm", version)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Clamped–mass mode shapes of both links: βl, frequencies, tip values, modal stiffness
    /// and damping.
    Modes(cli::modes::ModesArgs),
    /// One run of an experiment (RK4 from rest under its torque), as CSV: t, Q, Q̇, τ, the
    /// end-point accelerations a1, a2 and the energy, one row per step.
    Simulate(cli::simulate::SimulateArgs),
    /// Linearised modal analysis at rest: natural and damped frequencies, hubs free and
    /// clamped.
    Modal(cli::modal::ModalArgs),
    /// The paper's experiment for every tip-load preset: Tables II and III beside the paper's
    /// values, Figures 2–5, results.json.
    Reproduce(cli::reproduce::ReproduceArgs),
    /// The terms of eq. 27 at one state from the generated code: M, f, g, K, D, T, U, tips.
    Eval(cli::eval::EvalArgs),
    /// Exact natural frequencies of the continuous arm at rest (no assumed modes), hubs free
    /// and clamped.
    Exact(cli::exact::ExactArgs),
    /// The assumed-modes frequencies for every tip-load preset and 1 to 6 modes per link
    /// against the exact ones: relative errors, largest stable RK4 step, error figure.
    Convergence(cli::convergence::ConvergenceArgs),
    /// Exact linearisation at an operating point (Q, Q̇, τ): A, B, C, D, eigenvalues,
    /// optionally discretised by zero-order hold.
    Linearise(cli::linearise::LineariseArgs),
    /// Static equilibrium under gravity at fixed joint angles: modal deflections, holding
    /// torques, tip deflections and positions, and the frequencies about it.
    Equilibrium(cli::equilibrium::EquilibriumArgs),
    /// An input shaper (ZV, ZVD, EI) designed from the arm's hubs-free modes: impulse times
    /// and amplitudes.
    Shape(cli::shape::ShapeArgs),
    /// Every shaper and controller designed at one payload and run at others: residual
    /// vibration against the actual payload, table and figures.
    Robustness(cli::robustness::RobustnessArgs),
    /// The arm as an FMI 2.0 FMU (Model Exchange and Co-Simulation) for Simulink, Modelica
    /// tools and Python: inputs τ, states Q, Q̇, outputs θ, tip deflections, end points, a1, a2.
    Fmu(cli::fmu::FmuArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Modes(args) => cli::modes::run(args),
        Command::Simulate(args) => cli::simulate::run(args),
        Command::Modal(args) => cli::modal::run(args),
        Command::Reproduce(args) => cli::reproduce::run(args),
        Command::Eval(args) => cli::eval::run(args),
        Command::Exact(args) => cli::exact::run(args),
        Command::Convergence(args) => cli::convergence::run(args),
        Command::Linearise(args) => cli::linearise::run(args),
        Command::Equilibrium(args) => cli::equilibrium::run(args),
        Command::Shape(args) => cli::shape::run(args),
        Command::Robustness(args) => cli::robustness::run(args),
        Command::Fmu(args) => cli::fmu::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // The reader went away (`flexarm modes | head`): nothing left to report.
        Err(error) if cli::is_broken_pipe(error.as_ref()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error}");
            ExitCode::from(cli::ERROR_EXIT_CODE)
        }
    }
}
