//! `flexarm eval`: the terms of eq. 27 at one state `(Q, Q̇)` from the generated closed form of
//! the model's mode count: `M(Q)`, `f(θ, θ̇)`, `g(Q, Q̇)`, `K`, `D`, `T`, `U` and the positions
//! of `p_2`, `p_3`; as JSON or readable.

use std::io::Write;

use clap::Args;
use model_spec::ModalModel;
use serde::Serialize;

use super::{coordinate_names, parse_state, CliResult, ModelArgs};
use validate::model::generated::generated_dof;
use validate::model::{Arm, Dynamics};

/// Options of `flexarm eval`.
#[derive(Debug, Args)]
pub struct EvalArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Generalised coordinates `θ1,θ2,q11,…,q1n,q21,…,q2n` (rad, rad, modal units), comma-separated.
    #[arg(long = "q", value_name = "VALUES", allow_hyphen_values = true)]
    pub q: String,
    /// Velocities `θ̇1,θ̇2,q̇11,…` (rad/s, modal units per s), comma-separated.
    #[arg(long = "qdot", value_name = "VALUES", allow_hyphen_values = true)]
    pub qdot: String,
    /// Print exactly {"mass_matrix","f","g","stiffness","damping","kinetic_energy",
    /// "potential_energy","tip_positions"} as JSON.
    #[arg(long)]
    pub json: bool,
}

/// The JSON document (exactly these keys).
#[derive(Debug, Serialize, PartialEq)]
struct EvalJson {
    /// `M(Q)`, SI units.
    mass_matrix: Vec<Vec<f64>>,
    /// `f(θ, θ̇)`: rigid Coriolis and centrifugal terms.
    f: Vec<f64>,
    /// `g(Q, Q̇)`: joint–modal interaction terms.
    g: Vec<f64>,
    /// `K`, N/m in the modal block.
    stiffness: Vec<Vec<f64>>,
    /// `D`, N s/m in the modal block.
    damping: Vec<Vec<f64>>,
    /// `T(Q, Q̇)`, J.
    kinetic_energy: f64,
    /// `U(q)`, J.
    potential_energy: f64,
    /// `[p_2, p_3]`, m.
    tip_positions: Vec<[f64; 2]>,
}

/// The terms of eq. 27 of `arm` at `(q, qd)` (slices of `DOF` entries, checked by the caller).
fn evaluate<const DOF: usize, B: Dynamics<DOF>>(
    arm: &Arm<B, DOF>,
    q: &[f64],
    qd: &[f64],
) -> EvalJson {
    let q: [f64; DOF] = std::array::from_fn(|k| q[k]);
    let qd: [f64; DOF] = std::array::from_fn(|k| qd[k]);
    let rows = |matrix: &[[f64; DOF]; DOF]| matrix.iter().map(|row| row.to_vec()).collect();
    let (rigid, coupling) = arm.dynamics.rigid_and_coupling_terms(&q, &qd);
    EvalJson {
        mass_matrix: rows(&arm.dynamics.mass_matrix(&q)),
        f: rigid.to_vec(),
        g: coupling.to_vec(),
        stiffness: rows(arm.matrices.stiffness()),
        damping: rows(arm.matrices.damping()),
        kinetic_energy: arm.dynamics.kinetic_energy(&q, &qd),
        potential_energy: arm.dynamics.potential_energy(&q),
        tip_positions: arm.dynamics.tip_positions(&q).to_vec(),
    }
}

/// Runs `flexarm eval`.
pub fn run(args: &EvalArgs) -> CliResult {
    let spec = args.model.spec()?;
    let model = ModalModel::new(&spec)?;
    let modes = model.modes_per_link();
    // Check the mode count before the vectors, so that an unsupported count is named as such.
    generated_dof(modes)?;
    let q = parse_state("q", &args.q, modes)?;
    let qd = parse_state("qdot", &args.qdot, modes)?;
    let terms = validate::with_arm!(&model, DOF, |arm| evaluate(&arm, &q, &qd))?;
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if args.json {
        writeln!(out, "{}", serde_json::to_string(&terms)?)?;
    } else {
        write_readable(&mut out, &terms, modes)?;
    }
    out.flush()?;
    Ok(())
}

fn write_matrix(out: &mut impl Write, name: &str, matrix: &[Vec<f64>]) -> std::io::Result<()> {
    writeln!(out, "{name}:")?;
    for row in matrix {
        let cells: Vec<String> = row.iter().map(|&v| super::matrix_entry(v, 15, 8)).collect();
        writeln!(out, "  [{}]", cells.join(" "))?;
    }
    Ok(())
}

fn write_vector(out: &mut impl Write, name: &str, values: &[f64]) -> std::io::Result<()> {
    let cells: Vec<String> = values
        .iter()
        .map(|&v| super::matrix_entry(v, 15, 8))
        .collect();
    writeln!(out, "{name}: [{}]", cells.join(" "))
}

fn write_readable(out: &mut impl Write, terms: &EvalJson, modes: usize) -> std::io::Result<()> {
    writeln!(
        out,
        "generated closed form, {modes} mode(s) per link; coordinates {}",
        coordinate_names(modes).join(", ")
    )?;
    write_matrix(out, "mass matrix M(Q)", &terms.mass_matrix)?;
    write_vector(out, "f(θ, θ̇) (rigid Coriolis/centrifugal)", &terms.f)?;
    write_vector(out, "g(Q, Q̇) (joint–modal interaction)", &terms.g)?;
    write_matrix(out, "stiffness K", &terms.stiffness)?;
    write_matrix(out, "damping D", &terms.damping)?;
    writeln!(out, "kinetic energy T = {:e} J", terms.kinetic_energy)?;
    writeln!(out, "potential energy U = {:e} J", terms.potential_energy)?;
    for (name, point) in ["p2 (joint 2)", "p3 (tip)"]
        .iter()
        .zip(&terms.tip_positions)
    {
        writeln!(out, "{name} = ({:e}, {:e}) m", point[0], point[1])?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::StateError;
    use super::*;

    #[test]
    fn a_state_of_the_right_length_parses() {
        assert_eq!(
            parse_state("q", "0.1, -0.2,0,0,1e-3,0", 2),
            Ok(vec![0.1, -0.2, 0.0, 0.0, 1e-3, 0.0])
        );
    }

    #[test]
    fn a_wrong_count_says_how_many_were_expected() {
        let error = parse_state("q", "1,2,3", 2).expect_err("too few");
        assert_eq!(
            error.to_string(),
            "--q: expected 6 comma-separated values (θ1, θ2, q11, q12, q21, q22) for 2 mode(s) \
             per link, got 3"
        );
        assert!(matches!(
            parse_state("qdot", "", 1),
            Err(StateError::Count {
                expected: 4,
                found: 0,
                ..
            })
        ));
    }

    #[test]
    fn text_and_infinities_are_refused() {
        assert!(matches!(
            parse_state("q", "1,x,0,0", 1),
            Err(StateError::NotANumber { index: 2, .. })
        ));
        assert!(matches!(
            parse_state("q", "1,inf,0,0", 1),
            Err(StateError::NotFinite { index: 2, .. })
        ));
    }
}
