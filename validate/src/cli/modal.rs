//! `flexarm modal`: the linearised modal analysis of the arm at rest at `θ1 = 0`,
//! `θ2 = --theta2`, `q = 0` (`M(Q) Q̈ + D Q̇ + K Q = 0`), hubs free and clamped, flexible
//! modes only, ascending; as a table or as JSON; with `--plot DIR`, also the mode shapes drawn
//! as the deflected arm (`modal_hubs_free`, `modal_hubs_clamped`, SVG and PNG).

use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use model_spec::{ModalModel, Spec};

use super::{write_plot, CliResult, ModelArgs};
use validate::figures::arm::{ArmGeometry, POINTS_PER_LINK};
use validate::figures::modal::modal_figures;
use validate::linear::modal::ModalSystem;
use validate::linear::modal_report::{linear_summary, LinearSummary};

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
    let geometry = ArmGeometry::new(&model, POINTS_PER_LINK)?;
    let modes_per_link = model.modes_per_link();
    let reach = spec.links[0].length + spec.links[1].length;
    let configuration = configuration_line(&spec, args.theta2);
    let (summary, figures) = validate::with_arm!(&model, DOF, |arm| {
        let mut q = [0.0; DOF];
        q[1] = args.theta2;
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
        write_table(&mut out, &spec, args.theta2, &summary)?;
    }
    if let Some(directory) = &args.plot {
        write_plot(&mut out, &figures, directory, args.json)?;
    }
    out.flush()?;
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
