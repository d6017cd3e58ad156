//! `flexarm convergence`: the mode-count convergence study (`validate::studies::convergence`)
//! at one payload and joint angle: for each tip-load preset and 1 to 6 modes per link, the
//! assumed-modes frequencies linearised at rest and their relative errors against the exact
//! continuous arm, hubs free and clamped, and the largest stable RK4 step; as Markdown tables
//! or JSON, and with `--plot DIR` the error figure as SVG and PNG.

use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use model_spec::{TipLoadPreset, MAX_MODES_PER_LINK};

use super::{parse_angle, write_plot, ArmArgs, CliResult};
use validate::studies::accuracy_figures::accuracy_figures;
use validate::studies::convergence::{convergence_study, ConvergenceStudy, REPORTED_FREQUENCIES};

/// Options of `flexarm convergence`.
#[derive(Debug, Args)]
pub struct ConvergenceArgs {
    #[command(flatten)]
    pub arm: ArmArgs,
    /// Joint-2 angle θ2 of the configuration, rad.
    #[arg(
        long,
        value_name = "RAD",
        default_value_t = 0.0,
        allow_negative_numbers = true,
        value_parser = parse_angle
    )]
    pub theta2: f64,
    /// Print JSON: {"theta2", "payload_kg", "exact": {"hubs_free_hz", "hubs_clamped_hz"},
    /// "assumed_modes": [{"tip_loads", "modes_per_link", "hubs_free_hz", "hubs_clamped_hz",
    /// "hubs_free_error", "hubs_clamped_error", "max_stable_step_s"}, …]}.
    #[arg(long)]
    pub json: bool,
    /// Also write the error figure into DIR (created if missing):
    /// accuracy_hubs_free.svg/.png and accuracy_hubs_clamped.svg/.png.
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
}

/// Runs `flexarm convergence`.
pub fn run(args: &ConvergenceArgs) -> CliResult {
    let spec = args.arm.spec()?;
    let study = convergence_study(&spec, args.theta2)?;
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if args.json {
        writeln!(out, "{}", serde_json::to_string(&study)?)?;
    } else {
        write_tables(&mut out, &spec.name, &study)?;
    }
    if let Some(directory) = &args.plot {
        write_plot(&mut out, &accuracy_figures(&study), directory, args.json)?;
    }
    out.flush()?;
    Ok(())
}

/// A signed relative error in the tables: `+1.234e-3`.
fn signed(error: f64) -> String {
    format!("{error:+.3e}")
}

fn write_tables(out: &mut impl Write, name: &str, study: &ConvergenceStudy) -> std::io::Result<()> {
    writeln!(
        out,
        "Convergence of the assumed-modes model (spec: {name}) at payload M_p = {} kg, \
         θ2 = {} rad",
        study.payload_kg, study.theta2
    )?;
    writeln!(out)?;
    writeln!(out, "Exact natural frequencies of the continuous arm (Hz):")?;
    writeln!(out)?;
    let columns: Vec<String> = (1..=REPORTED_FREQUENCIES)
        .map(|k| format!("f{k}"))
        .collect();
    writeln!(out, "| hubs | {} |", columns.join(" | "))?;
    writeln!(out, "|---|{}", "---:|".repeat(REPORTED_FREQUENCIES))?;
    for (case, exact) in [
        ("free", &study.exact.hubs_free_hz),
        ("clamped", &study.exact.hubs_clamped_hz),
    ] {
        let values: Vec<String> = exact
            .iter()
            .take(REPORTED_FREQUENCIES)
            .map(|f| format!("{f:.6}"))
            .collect();
        writeln!(out, "| {case} | {} |", values.join(" | "))?;
    }
    for (case, free) in [("free", true), ("clamped", false)] {
        writeln!(out)?;
        writeln!(
            out,
            "Hubs {case}: relative error (assumed − exact) / exact of the {REPORTED_FREQUENCIES} \
             lowest frequencies:"
        )?;
        writeln!(out)?;
        writeln!(out, "| tip loads | modes/link | {} |", columns.join(" | "))?;
        writeln!(out, "|---|---:|{}", "---:|".repeat(REPORTED_FREQUENCIES))?;
        for row in &study.assumed_modes {
            let errors = if free {
                &row.hubs_free_error
            } else {
                &row.hubs_clamped_error
            };
            let cells: Vec<String> = (0..REPORTED_FREQUENCIES)
                .map(|k| errors.get(k).map_or("—".to_string(), |&e| signed(e)))
                .collect();
            writeln!(
                out,
                "| {} | {} | {} |",
                row.tip_loads,
                row.modes_per_link,
                cells.join(" | ")
            )?;
        }
    }
    writeln!(out)?;
    writeln!(
        out,
        "Largest RK4 step simulate's stability check allows (ms; state matrix at Q = 0, the \
         spec's damping):"
    )?;
    writeln!(out)?;
    let modes: Vec<String> = (1..=MAX_MODES_PER_LINK).map(|n| n.to_string()).collect();
    writeln!(out, "| tip loads | {} |", modes.join(" | "))?;
    writeln!(out, "|---|{}", "---:|".repeat(MAX_MODES_PER_LINK))?;
    for preset in TipLoadPreset::ALL {
        let cells: Vec<String> = (1..=MAX_MODES_PER_LINK)
            .map(|n| {
                study
                    .row(preset, n)
                    .and_then(|row| row.max_stable_step_s)
                    .map_or("unlimited".to_string(), |step| format!("{:.4}", step * 1e3))
            })
            .collect();
        writeln!(out, "| {preset} | {} |", cells.join(" | "))?;
    }
    Ok(())
}
