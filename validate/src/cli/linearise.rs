//! `flexarm linearise`: the exact linearisation of the arm at an operating point `(Q, Q̇, τ)`
//! (`validate::linear::state_space`): `A`, `B`, `C`, `D` for named outputs, the eigenvalues of
//! `A` with their frequencies and damping ratios, and optionally the zero-order-hold discrete
//! model; as text or as JSON (matrices row-major).

use std::io::Write;

use clap::Args;
use model_spec::ModalModel;
use nalgebra::DMatrix;
use serde::Serialize;

use super::{parse_chain_state, parse_values, CliResult, ModelArgs};
use validate::linear::modal::ComplexEigenvalue;
use validate::linear::state_space::{linearise, OperatingPoint, Output, StateSpace};
use validate::model::generated::MODEL_LINKS;
use validate::model::numeric::chain_dof;

/// Options of `flexarm linearise`.
#[derive(Debug, Args)]
pub struct LineariseArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Generalised coordinates `θ1,θ2,q11,…,q1n,q21,…,q2n` (rad, modal units; a chain of
    /// L links: `θ1,…,θL,q11,…`), comma-separated [default: all 0].
    #[arg(long = "q", value_name = "VALUES", allow_hyphen_values = true)]
    pub q: Option<String>,
    /// Velocities `θ̇1,θ̇2,q̇11,…`, comma-separated [default: all 0].
    #[arg(long = "qdot", value_name = "VALUES", allow_hyphen_values = true)]
    pub qdot: Option<String>,
    /// Motor torques `τ1,τ2` (`τ1,…,τn` for n links), N m [default: all 0].
    #[arg(long = "tau", value_name = "VALUES", allow_hyphen_values = true)]
    pub tau: Option<String>,
    /// Outputs, comma-separated: theta1, theta2, q11…, v1, v2 (tip deflections), p2x, p2y,
    /// p3x, p3y (end-point positions), a1, a2 (transverse end-point accelerations); for a chain
    /// of n links theta1…thetan, v1…vn, p2x…p(n+1)y, a1…an [default: every joint angle and
    /// end-point acceleration, theta1,theta2,a1,a2 for two links].
    #[arg(long, value_name = "LIST")]
    pub outputs: Option<String>,
    /// Also discretise by zero-order hold at this step, s.
    #[arg(long, value_name = "STEP", allow_negative_numbers = true)]
    pub discrete: Option<f64>,
    /// Print JSON: {"state", "inputs", "outputs", "A", "B", "C", "D", "eigenvalues": [[re, im],
    /// …], "discrete": null | {"step", "A", "B"}}.
    #[arg(long)]
    pub json: bool,
}

/// `discrete` in the JSON.
#[derive(Debug, Serialize)]
struct DiscreteJson {
    step: f64,
    #[serde(rename = "A")]
    a: Vec<Vec<f64>>,
    #[serde(rename = "B")]
    b: Vec<Vec<f64>>,
}

/// The JSON document (exactly these keys).
#[derive(Debug, Serialize)]
struct LineariseJson {
    state: Vec<String>,
    inputs: Vec<String>,
    outputs: Vec<String>,
    #[serde(rename = "A")]
    a: Vec<Vec<f64>>,
    #[serde(rename = "B")]
    b: Vec<Vec<f64>>,
    #[serde(rename = "C")]
    c: Vec<Vec<f64>>,
    #[serde(rename = "D")]
    d: Vec<Vec<f64>>,
    eigenvalues: Vec<[f64; 2]>,
    discrete: Option<DiscreteJson>,
}

/// Row-major rows of a matrix.
fn rows(matrix: &DMatrix<f64>) -> Vec<Vec<f64>> {
    matrix
        .row_iter()
        .map(|row| row.iter().copied().collect())
        .collect()
}

/// Runs `flexarm linearise`.
pub fn run(args: &LineariseArgs) -> CliResult {
    let spec = args.model.spec()?;
    let model = ModalModel::new(&spec)?;
    let modes = model.modes_per_link();
    let links = spec.links.len();
    let chain = links != MODEL_LINKS;
    // Check the structure before the vectors, so that an unsupported one is named as such.
    let dof = if chain {
        chain_dof(&spec)?
    } else {
        validate::model::generated::generated_dof(modes)?
    };
    let zeros = |n: usize| vec![0.0; n];
    let q = match &args.q {
        Some(text) => parse_chain_state("q", text, links, modes)?,
        None => zeros(dof),
    };
    let qd = match &args.qdot {
        Some(text) => parse_chain_state("qdot", text, links, modes)?,
        None => zeros(dof),
    };
    let torque_names: Vec<String> = (1..=links).map(|motor| format!("tau{motor}")).collect();
    let tau = match &args.tau {
        Some(text) => parse_values(
            "tau",
            text,
            &torque_names.iter().map(String::as_str).collect::<Vec<_>>(),
        )?,
        None => zeros(links),
    };
    let outputs = match &args.outputs {
        Some(list) => list
            .split(',')
            .map(|name| Output::parse(name.trim(), links, modes))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|error| format!("--outputs: {error}"))?,
        None => Output::defaults(links),
    };
    if let Some(step) = args.discrete {
        if !(step.is_finite() && step > 0.0) {
            return Err(format!("--discrete must be a positive step in s, got {step}").into());
        }
    }
    let system = if chain {
        eprintln!(
            "no generated module covers {links} link{}: linearising the numeric reference \
             model (its derivatives by automatic differentiation)",
            if links == 1 { "" } else { "s" }
        );
        validate::with_numeric_chain!(&model, DOF, LINKS, |arm| {
            let point = OperatingPoint::<DOF, LINKS> {
                q: std::array::from_fn(|k| q[k]),
                qd: std::array::from_fn(|k| qd[k]),
                tau: std::array::from_fn(|k| tau[k]),
            };
            linearise(&arm, &model, &point, &outputs)
        })??
    } else {
        validate::with_arm!(&model, DOF, |arm| {
            let point = OperatingPoint::<DOF> {
                q: std::array::from_fn(|k| q[k]),
                qd: std::array::from_fn(|k| qd[k]),
                tau: [tau[0], tau[1]],
            };
            linearise(&arm, &model, &point, &outputs)
        })??
    };
    let eigenvalues = system.eigenvalues()?;
    let discrete = args
        .discrete
        .map(|step| system.discretise(step))
        .transpose()?;
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if args.json {
        let document = LineariseJson {
            state: system.state.clone(),
            inputs: system.inputs.clone(),
            outputs: system.outputs.clone(),
            a: rows(&system.a),
            b: rows(&system.b),
            c: rows(&system.c),
            d: rows(&system.d),
            eigenvalues: eigenvalues.iter().map(|l| [l.re, l.im]).collect(),
            discrete: discrete.map(|d| DiscreteJson {
                step: d.step,
                a: rows(&d.a),
                b: rows(&d.b),
            }),
        };
        writeln!(out, "{}", serde_json::to_string(&document)?)?;
    } else {
        write_readable(&mut out, &spec.name, &system, &eigenvalues)?;
        if let Some(d) = &discrete {
            writeln!(out)?;
            writeln!(out, "zero-order hold at step {} s:", d.step)?;
            write_matrix(&mut out, "A_d", &d.a, &system.state, &system.state)?;
            write_matrix(&mut out, "B_d", &d.b, &system.state, &system.inputs)?;
        }
    }
    out.flush()?;
    Ok(())
}

/// A matrix with its row and column names.
fn write_matrix(
    out: &mut impl Write,
    title: &str,
    matrix: &DMatrix<f64>,
    row_names: &[String],
    column_names: &[String],
) -> std::io::Result<()> {
    writeln!(out, "{title}:")?;
    let header: Vec<String> = column_names.iter().map(|n| format!("{n:>14}")).collect();
    writeln!(out, "{:>10} {}", "", header.join(" "))?;
    for (name, row) in row_names.iter().zip(matrix.row_iter()) {
        let cells: Vec<String> = row.iter().map(|&v| super::matrix_entry(v, 14, 6)).collect();
        writeln!(out, "{name:>10} {}", cells.join(" "))?;
    }
    Ok(())
}

fn write_readable(
    out: &mut impl Write,
    spec_name: &str,
    system: &StateSpace,
    eigenvalues: &[ComplexEigenvalue],
) -> std::io::Result<()> {
    writeln!(out, "{spec_name}")?;
    writeln!(
        out,
        "linearised: δẋ = A δx + B δu, δy = C δx + D δu; x = [Q; Q̇], u = motor torques"
    )?;
    writeln!(out)?;
    write_matrix(out, "A", &system.a, &system.state, &system.state)?;
    write_matrix(out, "B", &system.b, &system.state, &system.inputs)?;
    write_matrix(out, "C", &system.c, &system.outputs, &system.state)?;
    write_matrix(out, "D", &system.d, &system.outputs, &system.inputs)?;
    writeln!(out)?;
    writeln!(out, "eigenvalues of A (ascending |λ|):")?;
    writeln!(
        out,
        "{:>4} {:>16} {:>16} {:>14} {:>10}",
        "", "Re λ (1/s)", "Im λ (rad/s)", "f (Hz)", "ζ"
    )?;
    for (index, lambda) in eigenvalues.iter().enumerate() {
        let modulus = lambda.modulus();
        // A zero eigenvalue (a free hub at rest) has no damping ratio.
        let ratio = if modulus > 0.0 {
            format!("{:.4}", -lambda.re / modulus)
        } else {
            "—".to_string()
        };
        writeln!(
            out,
            "{:>4} {:>16.8e} {:>16.8e} {:>14.6} {:>10}",
            index + 1,
            lambda.re,
            lambda.im,
            lambda.im.abs() / std::f64::consts::TAU,
            ratio
        )?;
    }
    Ok(())
}
