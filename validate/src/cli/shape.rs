//! `flexarm shape`: an input shaper (ZV, ZVD or EI) designed from the hubs-free modes of the
//! arm linearised at rest at `θ2 = --theta2` and the given payload, for the `--cancel` lowest
//! modes or the modes `--cancel-modes` names (a multi-mode shaper is the convolution of one
//! per mode); as a table, or as JSON `{"shaper", "impulses": [{"time_s", "amplitude"}],
//! "modes": [{"frequency_hz", "damping_ratio"}], "duration_s"}` with `--json`.

use std::io::Write;

use clap::Args;
use model_spec::{CancelledModes, ModalModel, ShaperKind, ShaperSpec, DEFAULT_EI_TOLERANCE};

use super::{CliResult, ModelArgs};
use validate::control::design_shaper;

/// Options of `flexarm shape`.
#[derive(Debug, Args)]
pub struct ShapeArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// The shaper: zv (two impulses per mode), zvd (three, insensitive to frequency errors)
    /// or ei (three, extra insensitive: --tolerance at the design frequency).
    #[arg(long, value_name = "KIND", value_parser = parse_kind)]
    pub shaper: ShaperKind,
    /// Cancel the K lowest hubs-free modes.
    #[arg(
        long,
        value_name = "K",
        default_value_t = 2,
        conflicts_with = "cancel_modes"
    )]
    pub cancel: usize,
    /// Cancel these hubs-free modes instead, numbered from 1 in ascending frequency
    /// (e.g. 1,3).
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    pub cancel_modes: Option<Vec<usize>>,
    /// EI's residual vibration at the design frequency, a fraction in (0, 1).
    #[arg(long, value_name = "V", allow_negative_numbers = true)]
    pub tolerance: Option<f64>,
    /// Joint-2 angle θ2 of the configuration the modes are computed at, rad.
    #[arg(
        long,
        value_name = "RAD",
        default_value_t = 0.0,
        allow_negative_numbers = true,
        value_parser = super::parse_angle
    )]
    pub theta2: f64,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

fn parse_kind(name: &str) -> Result<ShaperKind, String> {
    ShaperKind::from_name("--shaper", name).map_err(|error| error.to_string())
}

/// Runs `flexarm shape`.
pub fn run(args: &ShapeArgs) -> CliResult {
    if args.tolerance.is_some() && args.shaper != ShaperKind::Ei {
        return Err(format!(
            "--tolerance is used by --shaper ei only, not {}",
            args.shaper
        )
        .into());
    }
    let tolerance = args.tolerance.unwrap_or(DEFAULT_EI_TOLERANCE);
    model_spec::control::check_tolerance("--tolerance", tolerance)?;
    let spec = args.model.spec()?;
    let model = ModalModel::new(&spec)?;
    let shaper_spec = ShaperSpec {
        kind: args.shaper,
        cancel: match &args.cancel_modes {
            Some(numbers) => CancelledModes::Numbers(numbers.clone()),
            None => CancelledModes::Lowest(args.cancel),
        },
        design_payload_kg: None,
        tolerance,
    };
    let field = if args.cancel_modes.is_some() {
        "--cancel-modes"
    } else {
        "--cancel"
    };
    let shaper = design_shaper(&model, args.theta2, &shaper_spec, field)?;
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if args.json {
        writeln!(out, "{}", serde_json::to_string(&shaper)?)?;
    } else {
        writeln!(
            out,
            "{} shaper for {} hubs-free mode(s) at rest at θ2 = {} rad; tip loads {}, payload \
             M_p = {} kg, {} modes per link",
            shaper.shaper.as_str().to_uppercase(),
            shaper.modes.len(),
            super::readable_number(args.theta2),
            spec.tip_loads,
            spec.payload.mass,
            spec.modes_per_link
        )?;
        writeln!(out)?;
        writeln!(out, "{:>6} {:>14} {:>10}", "mode", "f_d (Hz)", "ζ")?;
        for (index, mode) in shaper.modes.iter().enumerate() {
            writeln!(
                out,
                "{:>6} {:>14.6} {:>10.4}",
                index + 1,
                mode.frequency_hz,
                mode.damping_ratio
            )?;
        }
        writeln!(out)?;
        writeln!(out, "{:>8} {:>14} {:>14}", "impulse", "t (s)", "amplitude")?;
        for (index, impulse) in shaper.impulses.iter().enumerate() {
            writeln!(
                out,
                "{:>8} {:>14.6} {:>14.8}",
                index + 1,
                impulse.time_s,
                impulse.amplitude
            )?;
        }
        writeln!(out)?;
        writeln!(out, "duration: {:.6} s", shaper.duration_s)?;
    }
    out.flush()?;
    Ok(())
}
