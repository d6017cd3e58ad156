//! `flexarm robustness`: every shaper (none, ZV, ZVD, EI) and controller (PD, LQR) designed
//! for the arm at `--design-payload-kg` and run at each of `--payloads-kg` under the
//! experiment's command (`validate::control::robustness`): the residual vibration after the
//! move against the actual payload, as a Markdown table (stdout, and `robustness.md` in
//! `--out`), JSON with `--json`, and the sensitivity figures `robustness_a1`, `robustness_a2`
//! (SVG and PNG) in `--out`.

use std::io::Write;
use std::path::PathBuf;

use clap::Args;
use model_spec::DEFAULT_EI_TOLERANCE;

use super::{load_experiment, written_summary, CliResult, ModelArgs};
use validate::control::robustness::{robustness, RobustnessOptions};
use validate::figures::write_svg_and_png;

/// Options of `flexarm robustness`.
#[derive(Debug, Args)]
pub struct RobustnessArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Experiment file (TOML) whose torque, step and duration are run [default: the paper's
    /// experiment]; its payloads are not used.
    #[arg(long, value_name = "FILE")]
    pub experiment: Option<PathBuf>,
    /// The payload every shaper and controller is designed for, kg.
    #[arg(
        long,
        value_name = "M",
        default_value_t = 0.06,
        allow_negative_numbers = true
    )]
    pub design_payload_kg: f64,
    /// The payloads every method runs at, kg [default: 0 to 0.1 by 0.01].
    #[arg(
        long,
        value_name = "LIST",
        value_delimiter = ',',
        allow_negative_numbers = true
    )]
    pub payloads_kg: Option<Vec<f64>>,
    /// The number of lowest hubs-free modes each shaper cancels.
    #[arg(long, value_name = "K", default_value_t = 2)]
    pub cancel: usize,
    /// EI's residual vibration at the design frequency, a fraction in (0, 1).
    #[arg(long, value_name = "V", default_value_t = DEFAULT_EI_TOLERANCE, allow_negative_numbers = true)]
    pub tolerance: f64,
    /// Directory for robustness.md and the figures (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print JSON instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// Runs `flexarm robustness`.
pub fn run(args: &RobustnessArgs) -> CliResult {
    let experiment = load_experiment(args.experiment.as_deref())?;
    let mut spec = args.model.spec()?;
    spec = spec.with_payload_mass(args.design_payload_kg)?;
    model_spec::control::check_tolerance("--tolerance", args.tolerance)?;
    let payloads_kg = args
        .payloads_kg
        .clone()
        .unwrap_or_else(|| (0..=10).map(|g| f64::from(g) * 0.01).collect());
    if payloads_kg.is_empty() {
        return Err("--payloads-kg must list at least one payload".into());
    }
    for (index, &kg) in payloads_kg.iter().enumerate() {
        if !(kg.is_finite() && kg >= 0.0) {
            return Err(format!(
                "--payloads-kg: payload {} must be >= 0 kg and finite, got {kg}",
                index + 1
            )
            .into());
        }
    }
    let options = RobustnessOptions {
        design_payload_kg: args.design_payload_kg,
        payloads_kg,
        cancel: args.cancel,
        tolerance: args.tolerance,
    };
    let study = robustness(&spec, &experiment, &options)?;
    let table = study.markdown();
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if args.json {
        writeln!(out, "{}", serde_json::to_string(&study)?)?;
    } else {
        write!(out, "{table}")?;
    }
    if let Some(directory) = &args.out {
        std::fs::create_dir_all(directory)
            .map_err(|error| format!("cannot create {}: {error}", directory.display()))?;
        let path = directory.join("robustness.md");
        std::fs::write(&path, &table)
            .map_err(|error| format!("cannot write {}: {error}", path.display()))?;
        let mut written = vec![path];
        written.extend(write_svg_and_png(&study.figures(), directory)?);
        let summary = written_summary(directory, &written);
        // Standard output stays pure JSON under --json.
        if args.json {
            eprintln!("{summary}");
        } else {
            writeln!(out, "\n{summary}")?;
        }
    }
    out.flush()?;
    Ok(())
}
