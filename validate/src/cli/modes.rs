//! `flexarm modes`: the clamped–mass modes of both links of a spec (MODEL.md "Mode shapes"),
//! as a table or as JSON; with `--plot DIR`, also one figure per link of the mode shapes
//! (`modes_link1`, `modes_link2`, SVG and PNG).

use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use model_spec::ModalModel;
use serde::Serialize;

use super::{write_plot, CliResult, ModelArgs};
use validate::figures::modes::mode_shape_figures;

/// Options of `flexarm modes`.
#[derive(Debug, Args)]
pub struct ModesArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Print JSON instead of a table: links[].tip_mass (kg), tip_inertia (kg m²) and
    /// modes[].beta (1/m), omega (rad/s), frequency_hz, phi_tip, dphi_tip (1/m).
    #[arg(long)]
    pub json: bool,
    /// Also draw the mode shapes φ_ij(x) of each link into DIR (created if missing) as
    /// modes_link1.svg/.png and modes_link2.svg/.png.
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
}

/// The JSON form of one mode.
#[derive(Debug, Serialize)]
struct ModeJson {
    /// β, 1/m.
    beta: f64,
    /// ω, rad/s.
    omega: f64,
    /// ω/2π, Hz.
    frequency_hz: f64,
    /// φ(l), dimensionless.
    phi_tip: f64,
    /// φ'(l), 1/m.
    dphi_tip: f64,
}

/// The JSON form of one link.
#[derive(Debug, Serialize)]
struct LinkJson {
    /// M_E, kg.
    tip_mass: f64,
    /// I_E, kg m².
    tip_inertia: f64,
    modes: Vec<ModeJson>,
}

/// The JSON document.
#[derive(Debug, Serialize)]
struct ModesJson {
    links: Vec<LinkJson>,
}

/// Runs `flexarm modes`.
pub fn run(args: &ModesArgs) -> CliResult {
    let spec = args.model.spec()?;
    let model = ModalModel::new(&spec)?;
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if args.json {
        let text = serde_json::to_string(&modes_json(&model))?;
        writeln!(out, "{text}")?;
    } else {
        write_table(&mut out, &model)?;
    }
    if let Some(directory) = &args.plot {
        write_plot(&mut out, &mode_shape_figures(&model), directory, args.json)?;
    }
    out.flush()?;
    Ok(())
}

fn modes_json(model: &ModalModel) -> ModesJson {
    let links = model
        .links
        .iter()
        .zip(&model.constants)
        .map(|(link, constants)| LinkJson {
            tip_mass: link.tip.mass,
            tip_inertia: link.tip.inertia,
            modes: link
                .modes
                .iter()
                .enumerate()
                .map(|(j, mode)| ModeJson {
                    beta: mode.beta,
                    omega: mode.omega,
                    frequency_hz: mode.frequency_hz(),
                    phi_tip: constants.phi_tip[j],
                    dphi_tip: constants.dphi_tip[j],
                })
                .collect(),
        })
        .collect();
    ModesJson { links }
}

fn write_table(out: &mut impl Write, model: &ModalModel) -> std::io::Result<()> {
    let spec = &model.spec;
    writeln!(out, "{}", spec.name)?;
    writeln!(
        out,
        "tip loads: {}, payload M_p = {} kg, J_p = {} kg m², {} modes per link",
        spec.tip_loads, spec.payload.mass, spec.payload.inertia, spec.modes_per_link
    )?;
    for (index, (link, constants)) in model.links.iter().zip(&model.constants).enumerate() {
        writeln!(out)?;
        writeln!(
            out,
            "link {}: rho = {} kg/m, EI = {} N m², l = {} m; tip mass M_E = {} kg, tip inertia I_E = {} kg m²",
            index + 1,
            link.link.rho,
            link.link.ei,
            link.link.length,
            link.tip.mass,
            link.tip.inertia
        )?;
        writeln!(
            out,
            "{:>4} {:>12} {:>14} {:>12} {:>14} {:>14} {:>14} {:>14}",
            "mode", "βl", "ω (rad/s)", "f (Hz)", "φ(l)", "φ'(l) (1/m)", "K_jj (N/m)", "d_j (N s/m)"
        )?;
        for (j, mode) in link.modes.iter().enumerate() {
            writeln!(
                out,
                "{:>4} {:>12.7} {:>14.6} {:>12.6} {:>14.6e} {:>14.6e} {:>14.6e} {:>14.6e}",
                j + 1,
                mode.beta_l,
                mode.omega,
                mode.frequency_hz(),
                constants.phi_tip[j],
                constants.dphi_tip[j],
                constants.stiffness[j][j],
                constants.damping[j]
            )?;
        }
    }
    Ok(())
}
