//! `flexarm exact`: the lowest natural frequencies of the continuous arm of any number of
//! links linearised at rest at `θ2 = --theta2` (later joints straight) or at
//! `--joint-angles θ2,…,θn` (`validate::linear::exact`: exact dynamic stiffness of the beams,
//! no assumed modes), hubs free (flexible modes only, the rigid zeros, one per joint,
//! dropped) and hubs clamped; as a table or as JSON.

use std::io::Write;

use clap::Args;

use super::{parse_angle, ArmArgs, CliResult};
use validate::linear::exact::{
    exact_frequencies, exact_frequencies_at, DEFAULT_FREQUENCY_COUNT, MAX_FREQUENCY_COUNT,
};

/// Options of `flexarm exact`.
#[derive(Debug, Args)]
pub struct ExactArgs {
    #[command(flatten)]
    pub arm: ArmArgs,
    /// Joint-2 angle θ2 of the configuration, rad, later joints straight (θ1 does not change
    /// the linearisation; a one-link arm has no joint 2).
    #[arg(
        long,
        value_name = "RAD",
        default_value_t = 0.0,
        allow_negative_numbers = true,
        value_parser = parse_angle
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
    /// Number of frequencies per hub condition (1 to 200).
    #[arg(
        long,
        value_name = "N",
        default_value_t = DEFAULT_FREQUENCY_COUNT,
        allow_negative_numbers = true,
        value_parser = parse_count
    )]
    pub count: usize,
    /// Print JSON: {"theta2", "payload_kg", "hubs_free_hz", "hubs_clamped_hz"} for two links;
    /// for any other number "joint_angles": [θ2, …] in place of "theta2".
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
    let frequencies = match &args.joint_angles {
        Some(angles) => exact_frequencies_at(&spec, angles, args.count)?,
        None => exact_frequencies(&spec, args.theta2, args.count)?,
    };
    let links = spec.links.len();
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if args.json {
        writeln!(out, "{}", serde_json::to_string(&frequencies)?)?;
    } else {
        writeln!(out, "{}", spec.name)?;
        let configuration = match frequencies.joint_angles.as_slice() {
            [] => "at rest".to_string(),
            [theta2] => format!("at rest at θ2 = {} rad", super::readable_number(*theta2)),
            angles => {
                let named: Vec<String> = angles
                    .iter()
                    .enumerate()
                    .map(|(k, &angle)| format!("θ{} = {}", k + 2, super::readable_number(angle)))
                    .collect();
                format!("at rest at {} rad", named.join(", "))
            }
        };
        let arm = match links {
            2 => "the continuous arm".to_string(),
            1 => "the continuous one-link arm".to_string(),
            n => format!("the continuous {n}-link arm"),
        };
        writeln!(
            out,
            "exact natural frequencies of {arm} linearised {configuration}, \
             payload M_p = {} kg (Euler–Bernoulli links, no assumed modes)",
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
        let rigid = match links {
            1 => "θ1 also turns rigidly".to_string(),
            2 => "θ1 and θ2 also move rigidly".to_string(),
            n => format!("θ1 to θ{n} also move rigidly"),
        };
        writeln!(out, "hubs free: flexible modes only ({rigid} at 0 Hz)")?;
    }
    out.flush()?;
    Ok(())
}
