//! `flexarm exact`: the lowest natural frequencies of the continuous arm linearised at rest
//! at `θ2 = --theta2` (`validate::linear::exact`: exact dynamic stiffness of the two beams,
//! no assumed modes), hubs free (flexible modes only, the two rigid zeros dropped) and hubs
//! clamped; as a table or as JSON.

use std::io::Write;

use clap::Args;

use super::{parse_angle, ArmArgs, CliResult};
use validate::linear::exact::{exact_frequencies, DEFAULT_FREQUENCY_COUNT, MAX_FREQUENCY_COUNT};

/// Options of `flexarm exact`.
#[derive(Debug, Args)]
pub struct ExactArgs {
    #[command(flatten)]
    pub arm: ArmArgs,
    /// Joint-2 angle θ2 of the configuration, rad (θ1 does not change the linearisation).
    #[arg(
        long,
        value_name = "RAD",
        default_value_t = 0.0,
        allow_negative_numbers = true,
        value_parser = parse_angle
    )]
    pub theta2: f64,
    /// Number of frequencies per hub condition (1 to 200).
    #[arg(
        long,
        value_name = "N",
        default_value_t = DEFAULT_FREQUENCY_COUNT,
        allow_negative_numbers = true,
        value_parser = parse_count
    )]
    pub count: usize,
    /// Print JSON: {"theta2", "payload_kg", "hubs_free_hz", "hubs_clamped_hz"}.
    #[arg(long)]
    pub json: bool,
}

/// `--count`: a whole number from 1 to [`MAX_FREQUENCY_COUNT`].
fn parse_count(text: &str) -> Result<usize, String> {
    match text.parse::<i64>() {
        Ok(n) if (1..=MAX_FREQUENCY_COUNT as i64).contains(&n) => Ok(n as usize),
        _ => Err(format!(
            "must be a whole number from 1 to {MAX_FREQUENCY_COUNT}, got {text:?}"
        )),
    }
}

/// Runs `flexarm exact`.
pub fn run(args: &ExactArgs) -> CliResult {
    let spec = args.arm.spec()?;
    let frequencies = exact_frequencies(&spec, args.theta2, args.count)?;
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if args.json {
        writeln!(out, "{}", serde_json::to_string(&frequencies)?)?;
    } else {
        writeln!(out, "{}", spec.name)?;
        writeln!(
            out,
            "exact natural frequencies of the continuous arm linearised at rest at θ2 = {} rad, \
             payload M_p = {} kg (Euler–Bernoulli links, no assumed modes)",
            super::readable_number(args.theta2),
            spec.payload.mass
        )?;
        writeln!(out)?;
        writeln!(
            out,
            "{:>4} {:>18} {:>18}",
            "mode", "hubs free (Hz)", "hubs clamped (Hz)"
        )?;
        for (index, (free, clamped)) in frequencies
            .hubs_free_hz
            .iter()
            .zip(&frequencies.hubs_clamped_hz)
            .enumerate()
        {
            writeln!(out, "{:>4} {free:>18.9} {clamped:>18.9}", index + 1)?;
        }
        writeln!(out)?;
        writeln!(
            out,
            "hubs free: flexible modes only (θ1 and θ2 also move rigidly at 0 Hz)"
        )?;
    }
    out.flush()?;
    Ok(())
}
