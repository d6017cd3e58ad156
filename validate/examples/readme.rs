//! The README's Rust example: the paper's arm with a 100 g payload, built from its spec and
//! simulated through the paper's 5 s manoeuvre. Run it with
//! `cargo run --release -p validate --example readme`; `validate/tests/docs_shell_blocks.rs`
//! checks that the README shows exactly these lines from `use` to the end.

use model_spec::{Experiment, ModalModel, Spec};
use validate::model::generated::GeneratedModes2;
use validate::simulate::{simulate, SimulationOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // Table I with a 100 g payload, 2 modes per link: mode shapes and modal constants
    let model = ModalModel::new(&Spec::paper().with_payload_mass(0.1)?)?;
    // The generated closed form (M, h, energies, tips) with its K, D and gear ratios
    let arm = GeneratedModes2::arm(&model)?;
    let paper = Experiment::paper(); // the bang-bang torque, 1 ms RK4 step, 5 s
    let options = SimulationOptions::new(paper.step, paper.duration);
    let rest = [0.0; 6]; // Q = [θ1, θ2, q11, q12, q21, q22] and Q̇ at t = 0
    let run = simulate(&arm, &paper.torque, rest, rest, &options)?;
    let a2 = run.tip_acceleration_of(1).unwrap(); // link 2's end-point acceleration, m/s²
    let peak = a2.iter().fold(0.0, |m: f64, a| m.max(a.abs()));
    let theta = &run.q[5000][..2]; // θ1, θ2 at t = 5 s
    println!("θ(5 s) = {theta:.4?} rad, peak |a2| = {peak:.3} m/s²");
    Ok(())
}
