//! `flexarm modal`: the linearised modal analysis of the arm at rest at `θ1 = 0`,
//! `θ2 = --theta2`, `q = 0` (`M(Q) Q̈ + D Q̇ + K Q = 0`), hubs free and clamped, flexible
//! modes only, ascending; as a table or as JSON; with `--plot DIR`, also the mode shapes drawn
//! as the deflected arm (`modal_hubs_free`, `modal_hubs_clamped`, SVG and PNG).
//!
//! Two links run on the generated closed form; a chain of one, three or four links on the
//! numeric reference model's mass matrix (`with_numeric_chain!`) at the joint angles
//! `--joint-angles θ2,…,θn` (or `--theta2`, later joints straight).

use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use model_spec::{ModalModel, Spec};

use super::{parse_angle, write_plot, CliResult, ModelArgs};
use validate::figures::arm::{ArmGeometry, POINTS_PER_LINK};
use validate::figures::modal::modal_figures;
use validate::linear::exact::ContinuousArm;
use validate::linear::modal::ModalSystem;
use validate::linear::modal_report::{
    chain_modal, linear_summary, ChainModalReport, LinearSummary,
};

/// Options of `flexarm modal`.
#[derive(Debug, Args)]
pub struct ModalArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Joint-2 angle θ2 of the configuration, rad (θ1 and the modal coordinates are 0;
    /// θ1 does not change the linearisation).
    #[arg(
        long,
        value_name = "RAD",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    pub theta2: f64,
    /// Every joint angle after the first, θ2,…,θn, rad (one per link but the first), in
    /// place of --theta2.
    #[arg(
        long,
        value_name = "LIST",
        value_delimiter = ',',
        allow_negative_numbers = true,
        value_parser = parse_angle,
        conflicts_with = "theta2"
    )]
    pub joint_angles: Option<Vec<f64>>,
    /// Print JSON: hubs_free {undamped_hz, damped_hz, damping_ratio, overdamped_per_s,
    /// link, strain_energy_share_link1}, hubs_clamped {undamped_hz, damped_hz,
    /// damping_ratio}, max_stable_step_s; flexible modes only, ascending.
    #[arg(long)]
    pub json: bool,
    /// Also draw each hubs-free and hubs-clamped mode as the deflected arm into DIR (created
    /// if missing): modal_hubs_free.svg/.png and modal_hubs_clamped.svg/.png.
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
}

/// Runs `flexarm modal`.
pub fn run(args: &ModalArgs) -> CliResult {
    if !args.theta2.is_finite() {
        return Err(format!(
            "--theta2 must be a finite angle in rad, got {}",
            args.theta2
        )
        .into());
    }
    let spec = args.model.spec()?;
    let model = ModalModel::new(&spec)?;
    if spec.links.len() != 2 || args.joint_angles.is_some() {
        // The angles checked as `flexarm exact` checks them: one per joint after the first.
        let configuration = match &args.joint_angles {
            Some(angles) => ContinuousArm::at_joint_angles(&spec, angles)?,
            None => ContinuousArm::new(&spec, args.theta2)?,
        };
        if spec.links.len() == 2 {
            return run_two_links(args, &spec, &model, configuration.joint_angles[0]);
        }
        return run_chain(args, &spec, &model, configuration.joint_angles);
    }
    run_two_links(args, &spec, &model, args.theta2)
}

/// `flexarm modal` for two links, on the generated closed form, at joint 2's angle `theta2`.
fn run_two_links(args: &ModalArgs, spec: &Spec, model: &ModalModel, theta2: f64) -> CliResult {
    let geometry = ArmGeometry::new(model, POINTS_PER_LINK)?;
    let modes_per_link = model.modes_per_link();
    let reach = spec.links[0].length + spec.links[1].length;
    let configuration = configuration_line(spec, theta2);
    let (summary, figures) = validate::with_arm!(model, DOF, |arm| {
        let mut q = [0.0; DOF];
        q[1] = theta2;
        let summary = linear_summary(&arm, &q, modes_per_link)?;
        let figures = match &args.plot {
            Some(_) => {
                let linearised = ModalSystem::of_arm(&arm, &q);
                modal_figures(&linearised, &q, &geometry, reach, &configuration)?
            }
            None => Vec::new(),
        };
        (summary, figures)
    })?;
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if args.json {
        writeln!(out, "{}", serde_json::to_string(&summary.report())?)?;
    } else {
        write_table(&mut out, spec, theta2, &summary)?;
    }
    if let Some(directory) = &args.plot {
        write_plot(&mut out, &figures, directory, args.json)?;
    }
    out.flush()?;
    Ok(())
}

/// `flexarm modal` for a chain of one, three or four links at the joint angles `θ2, …, θn`:
/// the numeric model's `M` at rest there with the model's `K` and `D`.
fn run_chain(
    args: &ModalArgs,
    spec: &Spec,
    model: &ModalModel,
    joint_angles: Vec<f64>,
) -> CliResult {
    let links = spec.links.len();
    if args.plot.is_some() {
        return Err(format!(
            "--plot: the mode-shape figures draw two links so far; this arm has {links}"
        )
        .into());
    }
    let report = chain_modal(model, &joint_angles)?;
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if args.json {
        writeln!(out, "{}", serde_json::to_string(&report)?)?;
    } else {
        write_chain_table(&mut out, spec, &report)?;
    }
    out.flush()?;
    Ok(())
}

fn write_chain_table(
    out: &mut impl Write,
    spec: &Spec,
    report: &ChainModalReport,
) -> std::io::Result<()> {
    let links = spec.links.len();
    writeln!(out, "{}", spec.name)?;
    let angles: Vec<String> = report
        .joint_angles
        .iter()
        .enumerate()
        .map(|(k, &angle)| format!("θ{} = {} rad", k + 2, super::readable_number(angle)))
        .collect();
    let at = if angles.is_empty() {
        "θ1 = 0".to_string()
    } else {
        format!("θ1 = 0, {}", angles.join(", "))
    };
    writeln!(
        out,
        "{links}-link arm linearised at rest at {at}, q = 0 (numeric model); tip loads {}, \
         payload M_p = {} kg, {} modes per link",
        spec.tip_loads, spec.payload.mass, spec.modes_per_link
    )?;
    writeln!(out)?;
    writeln!(out, "hubs free (as simulated):")?;
    writeln!(
        out,
        "{:>4} {:>14} {:>6} {:>16}",
        "mode", "f_n (Hz)", "link", "U share of it"
    )?;
    for (index, ((frequency, link), share)) in report
        .hubs_free
        .undamped_hz
        .iter()
        .zip(&report.hubs_free.link)
        .zip(&report.hubs_free.strain_energy_share)
        .enumerate()
    {
        writeln!(
            out,
            "{:>4} {:>14.6} {:>6} {:>16.4}",
            index + 1,
            frequency,
            link,
            share[link - 1]
        )?;
    }
    writeln!(out)?;
    writeln!(out, "hubs clamped:")?;
    writeln!(out, "{:>4} {:>14}", "mode", "f_n (Hz)")?;
    for (index, frequency) in report.hubs_clamped.undamped_hz.iter().enumerate() {
        writeln!(out, "{:>4} {:>14.6}", index + 1, frequency)?;
    }
    Ok(())
}

/// The configuration and model of the analysis, one line.
fn configuration_line(spec: &Spec, theta2: f64) -> String {
    format!(
        "linearised at rest at θ1 = 0, θ2 = {} rad, q = 0; tip loads {}, payload M_p = {} \
         kg, {} modes per link",
        super::readable_number(theta2),
        spec.tip_loads,
        spec.payload.mass,
        spec.modes_per_link
    )
}

fn write_table(
    out: &mut impl Write,
    spec: &Spec,
    theta2: f64,
    summary: &LinearSummary,
) -> std::io::Result<()> {
    writeln!(out, "{}", spec.name)?;
    writeln!(out, "{}", configuration_line(spec, theta2))?;
    writeln!(out)?;
    writeln!(out, "hubs free (as simulated):")?;
    writeln!(
        out,
        "{:>4} {:>14} {:>6} {:>16} {:>14} {:>10}",
        "mode", "f_n (Hz)", "link", "U share link 1", "f_d (Hz)", "ζ"
    )?;
    for (index, mode) in summary.hubs_free.iter().enumerate() {
        let (damped, ratio) = match (mode.damped_hz, mode.damping_ratio) {
            (Some(f), Some(z)) => (format!("{f:.6}"), format!("{z:.4}")),
            _ => ("overdamped".to_string(), "—".to_string()),
        };
        writeln!(
            out,
            "{:>4} {:>14.6} {:>6} {:>16.4} {:>14} {:>10}",
            index + 1,
            mode.natural_hz,
            mode.link + 1,
            mode.strain_energy_share[0],
            damped,
            ratio
        )?;
    }
    if !summary.hubs_free_overdamped_per_s.is_empty() {
        let rates: Vec<String> = summary
            .hubs_free_overdamped_per_s
            .iter()
            .map(|r| format!("{r:.4}"))
            .collect();
        writeln!(
            out,
            "real (overdamped) eigenvalues: {} 1/s",
            rates.join(", ")
        )?;
    }
    writeln!(out)?;
    writeln!(out, "hubs clamped:")?;
    writeln!(out, "{:>4} {:>14}", "mode", "f_n (Hz)")?;
    for (index, frequency) in summary.hubs_clamped_hz.iter().enumerate() {
        writeln!(out, "{:>4} {:>14.6}", index + 1, frequency)?;
    }
    writeln!(out)?;
    writeln!(
        out,
        "largest stable RK4 step (full state matrix here): {:.6e} s",
        summary.max_stable_step_s
    )?;
    Ok(())
}
