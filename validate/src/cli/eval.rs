//! `flexarm eval`: the terms of eq. 27 at one state `(Q, Q̇)`, straight from the generated
//! closed form of the model's mode count (the module `generated::with_module!` picks): `M(Q)`, `f(θ, θ̇)`,
//! `g(Q, Q̇)`, `K`, `D`, `T`, `U` and the positions of `p_2`, `p_3`; as JSON or readable.

use std::io::Write;

use clap::Args;
use model_spec::ModalModel;
use serde::Serialize;

use super::{coordinate_names, CliResult, ModelArgs};
use validate::model::generated::{generated_dof, BackendError};
use validate::model::Dynamics;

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

/// Why the state vectors were rejected.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum StateError {
    /// Wrong number of values.
    #[error(
        "--{option}: expected {expected} comma-separated values ({names}) for {modes} mode(s) \
         per link, got {found}"
    )]
    Count {
        /// `q` or `qdot`.
        option: &'static str,
        /// `2 + 2 n`.
        expected: usize,
        /// The coordinate names.
        names: String,
        /// Modes per link.
        modes: usize,
        /// Number of values given.
        found: usize,
    },
    /// A value is not a number.
    #[error("--{option}: value {index} `{text}` is not a number")]
    NotANumber {
        /// `q` or `qdot`.
        option: &'static str,
        /// 1-based position.
        index: usize,
        /// The text.
        text: String,
    },
    /// A value is NaN or infinite.
    #[error("--{option}: value {index} is not finite ({value})")]
    NotFinite {
        /// `q` or `qdot`.
        option: &'static str,
        /// 1-based position.
        index: usize,
        /// The value.
        value: f64,
    },
}

/// Parses `text` as exactly `2 + 2 · modes` finite comma-separated numbers.
pub fn parse_state(option: &'static str, text: &str, modes: usize) -> Result<Vec<f64>, StateError> {
    let names = coordinate_names(modes);
    let fields: Vec<&str> = if text.trim().is_empty() {
        Vec::new()
    } else {
        text.split(',').map(str::trim).collect()
    };
    if fields.len() != names.len() {
        let listed = if option == "qdot" {
            names
                .iter()
                .map(|n| format!("d{n}"))
                .collect::<Vec<_>>()
                .join(", ")
        } else {
            names.join(", ")
        };
        return Err(StateError::Count {
            option,
            expected: names.len(),
            names: listed,
            modes,
            found: fields.len(),
        });
    }
    fields
        .iter()
        .enumerate()
        .map(|(index, field)| {
            let value: f64 = field.parse().map_err(|_| StateError::NotANumber {
                option,
                index: index + 1,
                text: (*field).to_string(),
            })?;
            if value.is_finite() {
                Ok(value)
            } else {
                Err(StateError::NotFinite {
                    option,
                    index: index + 1,
                    value,
                })
            }
        })
        .collect()
}

/// Evaluates the generated module `module` at `(q, qd)`.
macro_rules! evaluate_module {
    ($module:ident, $model:expr, $q:expr, $qd:expr) => {{
        use validate::model::generated::GeneratedParams;
        let backend = <$module::Params as GeneratedParams>::Backend::new($model)?;
        let params = backend.params();
        let mut q = [0.0; $module::DOF];
        q.copy_from_slice($q);
        let mut qd = [0.0; $module::DOF];
        qd.copy_from_slice($qd);
        let trig = generated::JointTrig::from_angles(q[0], q[1]);
        let mut mass = [[0.0; $module::DOF]; $module::DOF];
        $module::mass_matrix(params, &q, &trig, &mut mass);
        let (rigid, coupling) = backend.rigid_and_coupling_terms(&q, &qd);
        let mut stiffness = [[0.0; $module::DOF]; $module::DOF];
        $module::stiffness_matrix(params, &mut stiffness);
        let mut damping = [[0.0; $module::DOF]; $module::DOF];
        $module::damping_matrix(params, &mut damping);
        let mut tips = [[0.0; 2]; 2];
        $module::tip_positions(params, &q, &trig, &mut tips);
        EvalJson {
            mass_matrix: mass.iter().map(|row| row.to_vec()).collect(),
            f: rigid.to_vec(),
            g: coupling.to_vec(),
            stiffness: stiffness.iter().map(|row| row.to_vec()).collect(),
            damping: damping.iter().map(|row| row.to_vec()).collect(),
            kinetic_energy: $module::kinetic_energy(params, &q, &qd, &trig),
            potential_energy: $module::potential_energy(params, &q, &trig),
            tip_positions: tips.to_vec(),
        }
    }};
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
    let terms = generated::with_module!(modes, module => evaluate_module!(module, &model, &q, &qd))
        .ok_or(BackendError::UnsupportedModesPerLink {
            modes_per_link: modes,
        })?;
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
        let cells: Vec<String> = row.iter().map(|v| format!("{v:>15.8e}")).collect();
        writeln!(out, "  [{}]", cells.join(" "))?;
    }
    Ok(())
}

fn write_vector(out: &mut impl Write, name: &str, values: &[f64]) -> std::io::Result<()> {
    let cells: Vec<String> = values.iter().map(|v| format!("{v:>15.8e}")).collect();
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
