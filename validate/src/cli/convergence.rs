//! `flexarm convergence`: the mode-count convergence study (`validate::studies::convergence`)
//! at one payload and joint angle: for each tip-load preset and 1 to 6 modes per link, the
//! assumed-modes frequencies linearised at rest and their relative errors against the exact
//! continuous arm, hubs free and clamped, and the largest stable RK4 step; as Markdown tables
//! or JSON, and with `--plot DIR` the error figure as SVG and PNG. With `--time`, the
//! time-response study instead (`validate::studies::time_convergence`): one experiment at 1
//! to N modes per link for one preset and kinematics, each run's distance from the finest
//! (and from a reference record) per window.

use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use model_spec::{TipLoadPreset, MAX_MODES_PER_LINK};

use super::{load_experiment, parse_angle, parse_preset, write_plot, ArmArgs, CliResult};
use validate::studies::accuracy_figures::accuracy_figures;
use validate::studies::convergence::{convergence_study, ConvergenceStudy, REPORTED_FREQUENCIES};
use validate::studies::reference::{ReferenceRun, WindowDistance};
use validate::studies::time_convergence::{
    time_convergence, RunBackend, TimeConvergenceRun, TimeConvergenceStudy,
};

/// The windows `[0, T]` of `--time` without `--windows`, s.
const DEFAULT_WINDOWS_S: [f64; 3] = [0.3, 1.0, 2.0];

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
    #[arg(long, value_name = "DIR", conflicts_with = "time")]
    pub plot: Option<PathBuf>,
    /// The time-response study instead: the experiment's torque from rest at 1 to
    /// --max-modes modes per link (the spec's preset and kinematics, --tip-loads and
    /// --foreshortening replacing them), each run's largest |Δθ1|, |Δθ2|, |Δv1|, |Δv2| from
    /// the finest run (and from --reference) over each window [0, T]. A mode count without
    /// a generated module for the kinematics runs on the numeric reference model, about a
    /// thousand times slower per step (minutes per simulated second at 4 to 6 modes); the
    /// runs go in parallel. JSON: {"spec", "tip_loads", "foreshortening", "payload_kg",
    /// "sample_step_s", "duration_s", "windows_s", "runs": [{"modes_per_link", "backend",
    /// "step_s", "from_finest": [{"window_s", "theta_rad", "tip_deflection_m"}, …],
    /// "from_reference"}, …]}.
    #[arg(long)]
    pub time: bool,
    /// With --time: tip-load preset of the runs, replacing the spec's.
    #[arg(long, value_name = "PRESET", value_parser = parse_preset, requires = "time")]
    pub tip_loads: Option<TipLoadPreset>,
    /// With --time: foreshortened kinematics (true) or the paper's (false), replacing the
    /// spec's.
    #[arg(long, value_name = "BOOL", action = clap::ArgAction::Set, requires = "time")]
    pub foreshortening: Option<bool>,
    /// With --time: experiment file (TOML) for the torque and the sample step [default as
    /// `flexarm simulate`]; without --payload-kg its first payload is run.
    #[arg(long, value_name = "FILE", requires = "time")]
    pub experiment: Option<PathBuf>,
    /// With --time: length of the runs, s, replacing the experiment's.
    #[arg(
        long,
        value_name = "S",
        allow_negative_numbers = true,
        requires = "time"
    )]
    pub duration: Option<f64>,
    /// With --time: the finest mode count, 1 to 6 [default: 6].
    #[arg(long, value_name = "N", requires = "time")]
    pub max_modes: Option<usize>,
    /// With --time: window ends T of [0, T], s, comma-separated [default: 0.3,1,2].
    #[arg(
        long,
        value_name = "LIST",
        value_delimiter = ',',
        allow_negative_numbers = true,
        requires = "time"
    )]
    pub windows: Vec<f64>,
    /// With --time: a reference record (CSV `t,theta1,theta2,v1,v2`, as
    /// validate/reference/data/) to measure every run against too.
    #[arg(long, value_name = "FILE.csv", requires = "time")]
    pub reference: Option<PathBuf>,
}

/// Runs `flexarm convergence`.
pub fn run(args: &ConvergenceArgs) -> CliResult {
    if args.time {
        return run_time(args);
    }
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

/// Runs `flexarm convergence --time`.
fn run_time(args: &ConvergenceArgs) -> CliResult {
    let experiment = load_experiment(args.experiment.as_deref())?;
    let mut spec = args.arm.spec()?;
    if args.arm.payload_kg.is_none() {
        spec = spec.with_payload_mass(experiment.payloads_kg[0])?;
    }
    if let Some(preset) = args.tip_loads {
        spec = spec.with_tip_loads(preset);
    }
    if let Some(foreshortening) = args.foreshortening {
        spec = spec.with_foreshortening(foreshortening);
    }
    let reference = match &args.reference {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .map_err(|error| format!("--reference {}: {error}", path.display()))?;
            Some(
                ReferenceRun::from_csv_str(&text)
                    .map_err(|error| format!("--reference {}: {error}", path.display()))?,
            )
        }
        None => None,
    };
    let windows = if args.windows.is_empty() {
        DEFAULT_WINDOWS_S.to_vec()
    } else {
        args.windows.clone()
    };
    let study = time_convergence(
        &spec,
        &experiment.torque,
        experiment.step,
        args.duration.unwrap_or(experiment.duration),
        args.max_modes.unwrap_or(MAX_MODES_PER_LINK),
        &windows,
        reference.as_ref(),
    )?;
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if args.json {
        writeln!(out, "{}", serde_json::to_string(&study)?)?;
    } else {
        write_time_tables(&mut out, &study)?;
    }
    out.flush()?;
    Ok(())
}

/// The `--time` study as Markdown: one table of distances from the finest run, and one from
/// the reference if there is one, in mrad and mm.
fn write_time_tables(out: &mut impl Write, study: &TimeConvergenceStudy) -> std::io::Result<()> {
    writeln!(
        out,
        "Time response against the number of modes (spec: {}, tip loads {}, foreshortening \
         {}, payload M_p = {} kg, {} s recorded every {} s)",
        study.spec,
        study.tip_loads,
        study.foreshortening,
        study.payload_kg,
        study.duration_s,
        study.sample_step_s
    )?;
    let finest = study.runs.len();
    write_distance_table(
        out,
        &format!("Largest distance from the run with {finest} modes per link"),
        study,
        |run| Some(&run.from_finest),
    )?;
    if study.runs.iter().any(|run| run.from_reference.is_some()) {
        write_distance_table(out, "Largest distance from the reference", study, |run| {
            run.from_reference.as_ref()
        })?;
    }
    Ok(())
}

/// One table of the `--time` study: a row per mode count and window, the distances that
/// `distances` picks from the run.
fn write_distance_table(
    out: &mut impl Write,
    title: &str,
    study: &TimeConvergenceStudy,
    distances: impl Fn(&TimeConvergenceRun) -> Option<&Vec<WindowDistance>>,
) -> std::io::Result<()> {
    writeln!(out)?;
    writeln!(out, "{title} (θ in mrad, v in mm):")?;
    writeln!(out)?;
    writeln!(
        out,
        "| modes/link | backend | step (ms) | window (s) | θ1 | θ2 | v1 | v2 |"
    )?;
    writeln!(out, "|---:|---|---:|---:|---:|---:|---:|---:|")?;
    for run in &study.runs {
        let backend = match run.backend {
            RunBackend::Generated => "generated",
            RunBackend::Numeric => "numeric",
        };
        for window in distances(run).into_iter().flatten() {
            writeln!(
                out,
                "| {} | {backend} | {:.4} | {} | {:.2} | {:.2} | {:.3} | {:.3} |",
                run.modes_per_link,
                run.step_s * 1e3,
                window.window_s,
                window.theta_rad[0] * 1e3,
                window.theta_rad[1] * 1e3,
                window.tip_deflection_m[0] * 1e3,
                window.tip_deflection_m[1] * 1e3
            )?;
        }
    }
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
