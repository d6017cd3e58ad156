//! `flexarm equilibrium`: the static equilibrium of the arm under gravity at fixed joint
//! angles (`validate::linear::equilibrium`, Newton on `K q + G_q(θ, q) = 0`): the modal
//! deflections, the motor torques that hold the joints, the tip deflections `v_i(l_i)` and the
//! positions of joint 2 and the tip; and the natural frequencies of small oscillations about
//! it with the gravity stiffness `∂G/∂Q`, the holding torque held constant. As text or JSON.

use std::io::Write;

use clap::Args;
use model_spec::{GravitySpec, ModalModel, Spec};
use serde::Serialize;

use super::{parse_values, CliResult, ModelArgs};
use validate::linear::equilibrium::static_equilibrium;
use validate::linear::modal::{HubCondition, ModalSystem};
use validate::model::generated::MODEL_LINKS;
use validate::model::{
    chain_coordinate_names, check_small_deflections, tip_deflection, Arm, Linearisable,
};

/// Options of `flexarm equilibrium`.
#[derive(Debug, Args)]
pub struct EquilibriumArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Joint angles `θ1,θ2` at which the arm is held, rad (θ1 = 0 points along the base x
    /// axis; θ2 from the tangent at link 1's tip); one per joint for a chain of one, three or
    /// four links (on the numeric reference model).
    #[arg(long, value_name = "RAD,RAD", allow_hyphen_values = true)]
    pub theta: String,
    /// Gravitational acceleration in m/s², replacing the spec's `gravity.acceleration` (the
    /// direction stays the spec's, default [0, -1]).
    #[arg(long, value_name = "M_PER_S2", allow_negative_numbers = true)]
    pub gravity: Option<f64>,
    /// Print JSON: {"q": [q11, …, q1n, q21, …, q2n] (m), "holding_torque": [τ1, τ2], "tip_deflection_m":
    /// [v1(l1), v2(l2)], "tip_positions": [[x, y] of joint 2, [x, y] of the tip]} (a chain: one
    /// entry per link in each list).
    #[arg(long)]
    pub json: bool,
}

/// The JSON document (exactly these keys).
#[derive(Debug, Serialize)]
struct EquilibriumJson {
    q: Vec<f64>,
    holding_torque: Vec<f64>,
    tip_deflection_m: Vec<f64>,
    tip_positions: Vec<[f64; 2]>,
}

/// The natural frequencies about the equilibrium, Hz, or why there are none.
type Frequencies = Result<Vec<f64>, String>;

/// What the command found.
struct Report {
    theta: Vec<f64>,
    document: EquilibriumJson,
    iterations: usize,
    residual: f64,
    hubs_free: Frequencies,
    hubs_clamped: Frequencies,
}

/// The spec with `--gravity` applied, validated.
fn spec_of(args: &EquilibriumArgs) -> Result<Spec, model_spec::SpecError> {
    let spec = args.model.spec()?;
    match args.gravity {
        Some(acceleration) => spec.with_gravity(GravitySpec {
            acceleration,
            ..spec.gravity
        }),
        None => Ok(spec),
    }
}

/// The natural frequencies of `model` with the hubs `hubs`, ascending.
fn frequencies<const DOF: usize>(model: &ModalSystem<DOF>, hubs: HubCondition) -> Frequencies {
    model
        .natural_modes(hubs)
        .map(|modes| modes.iter().map(|mode| mode.frequency_hz).collect())
        .map_err(|error| error.to_string())
}

/// Runs `flexarm equilibrium`.
pub fn run(args: &EquilibriumArgs) -> CliResult {
    let spec = spec_of(args)?;
    let links = spec.links.len();
    let names: Vec<String> = (1..=links).map(|joint| format!("theta{joint}")).collect();
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let theta = parse_values("theta", &args.theta, &names)?;
    let model = ModalModel::new(&spec)?;
    let report = if links == MODEL_LINKS {
        validate::with_arm!(&model, DOF, |arm| report(&arm, &model, &theta))??
    } else {
        eprintln!(
            "no generated module covers {links} link{}: solving on the numeric reference model",
            if links == 1 { "" } else { "s" }
        );
        validate::with_numeric_chain!(&model, DOF, LINKS, |arm| report(&arm, &model, &theta))??
    };
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if args.json {
        writeln!(out, "{}", serde_json::to_string(&report.document)?)?;
    } else {
        write_text(&mut out, &spec, &report)?;
    }
    out.flush()?;
    Ok(())
}

/// The equilibrium of `arm` at the joint angles `theta` (one per link) and the small
/// oscillations about it.
fn report<const DOF: usize, const LINKS: usize, B: Linearisable<DOF, LINKS>>(
    arm: &Arm<B, DOF, LINKS>,
    model: &ModalModel,
    theta: &[f64],
) -> Result<Report, Box<dyn std::error::Error + Send + Sync>> {
    let equilibrium = static_equilibrium(arm, std::array::from_fn(|joint| theta[joint]))?;
    let q = equilibrium.q;
    check_small_deflections(model, &q)?;
    let mut linearised = ModalSystem::about_equilibrium(arm, &q);
    let hubs_free = frequencies(&linearised, HubCondition::Free);
    linearised.rigid_coordinates = LINKS;
    let hubs_clamped = frequencies(&linearised, HubCondition::Clamped);
    Ok(Report {
        theta: theta.to_vec(),
        document: EquilibriumJson {
            q: q[LINKS..].to_vec(),
            holding_torque: equilibrium.holding_torque.to_vec(),
            tip_deflection_m: (0..LINKS)
                .map(|link| tip_deflection(model, &q, link))
                .collect(),
            tip_positions: arm.dynamics.tip_positions(&q).to_vec(),
        },
        iterations: equilibrium.iterations,
        residual: equilibrium.residual,
        hubs_free,
        hubs_clamped,
    })
}

fn write_text(out: &mut impl Write, spec: &Spec, report: &Report) -> std::io::Result<()> {
    let document = &report.document;
    let [gx, gy] = spec.gravity.vector();
    writeln!(out, "{}", spec.name)?;
    let angles: Vec<String> = report
        .theta
        .iter()
        .enumerate()
        .map(|(joint, angle)| format!("θ{} = {angle} rad", joint + 1))
        .collect();
    writeln!(
        out,
        "static equilibrium at {} under g = ({gx}, {gy}) m/s²; tip loads {}, payload M_p = {} \
         kg, {} modes per link",
        angles.join(", "),
        spec.tip_loads,
        spec.payload.mass,
        spec.modes_per_link
    )?;
    writeln!(
        out,
        "Newton: {} iterations, modal residual {:.3e} N",
        report.iterations, report.residual
    )?;
    writeln!(out)?;
    let links = report.theta.len();
    for (name, value) in chain_coordinate_names(links, document.q.len() / links)
        .iter()
        .skip(links)
        .zip(&document.q)
    {
        writeln!(out, "{name:>6} = {value:>16.9e} m")?;
    }
    writeln!(out)?;
    for (joint, torque) in document.holding_torque.iter().enumerate() {
        writeln!(out, "holding torque τ{} = {torque:.9e} N m", joint + 1)?;
    }
    for (link, deflection) in document.tip_deflection_m.iter().enumerate() {
        let number = link + 1;
        writeln!(
            out,
            "tip deflection v{number}(l{number}) = {deflection:.9e} m"
        )?;
    }
    for (link, [x, y]) in document.tip_positions.iter().enumerate() {
        let name = if link + 1 == links {
            "tip".to_string()
        } else {
            format!("joint {}", link + 2)
        };
        writeln!(out, "{name:>7} at ({x:.9}, {y:.9}) m")?;
    }
    writeln!(out)?;
    writeln!(
        out,
        "small oscillations about the equilibrium (K + ∂G/∂Q, holding torque constant):"
    )?;
    for (label, frequencies) in [
        ("hubs free", &report.hubs_free),
        ("hubs clamped", &report.hubs_clamped),
    ] {
        match frequencies {
            Ok(values) => {
                let listed: Vec<String> = values.iter().map(|f| format!("{f:.6}")).collect();
                writeln!(out, "{label:>12}: {} Hz", listed.join(", "))?;
            }
            Err(reason) => writeln!(out, "{label:>12}: none ({reason})")?,
        }
    }
    Ok(())
}
