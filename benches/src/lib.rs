//! What the benchmarks and the allocation test share: the paper's model at a chosen number of
//! modes per link, a representative non-trivial state, the forward dynamics
//! `Q̈ = M⁻¹ (B τ − f − g − D Q̇ − K Q)` (MODEL.md eq. 27) computed exactly as
//! `validate::simulate` computes it, the paper's run, and the reading of criterion's medians
//! to print numeric / generated ratios.

pub mod lanes;

use std::path::{Path, PathBuf};
use std::time::SystemTime;

use model_spec::{Experiment, ModalModel, ModelError, Spec, SpecError, Torque};
use validate::model::{Arm, Dynamics};
use validate::simulate::SimulationOptions;

/// Why a benchmark could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    /// The spec rejected a payload or a number of modes.
    #[error("spec: {0}")]
    Spec(#[from] SpecError),
    /// The modal model could not be built.
    #[error("modal model: {0}")]
    Model(#[from] ModelError),
}

/// The modal model of the paper's arm (`Spec::paper()`, no payload, `physical` tip loads)
/// with `modes_per_link` assumed modes per link.
///
/// # Errors
/// [`SetupError::Spec`] for a mode count the spec refuses, [`SetupError::Model`] if the
/// mode shapes cannot be found.
pub fn paper_model(modes_per_link: usize) -> Result<ModalModel, SetupError> {
    let spec = Spec::paper().with_modes_per_link(modes_per_link)?;
    Ok(ModalModel::new(&spec)?)
}

/// A deterministic state away from every special configuration (no zero angle, no zero
/// rate, modal coordinates of a few thousandths of a modal unit), so that no
/// term of `M`, `f` or `g` vanishes: `(Q, Q̇)`, rad, rad/s and modal units.
pub fn representative_state<const DOF: usize>() -> ([f64; DOF], [f64; DOF]) {
    let q = std::array::from_fn(|i| match i {
        0 => 0.7,
        1 => -0.4,
        _ => 2e-3 * (1.0 + i as f64) * if i % 2 == 0 { 1.0 } else { -1.0 },
    });
    let qd = std::array::from_fn(|i| match i {
        0 => 1.3,
        1 => -0.9,
        _ => 5e-2 * (1.0 + 0.5 * i as f64) * if i % 2 == 0 { -1.0 } else { 1.0 },
    });
    (q, qd)
}

/// `Q̈ = M⁻¹ (B τ − h − D Q̇ − K Q)`: `validate::dynamics::forward_dynamics`, the function
/// every RK4 stage evaluates, with the factor of `M` dropped. `None` if a value is not finite
/// or `M` is not positive definite.
pub fn joint_acceleration<const DOF: usize, B: Dynamics<DOF>>(
    arm: &Arm<B, DOF>,
    q: &[f64; DOF],
    qd: &[f64; DOF],
    force: &[f64; DOF],
) -> Option<[f64; DOF]> {
    validate::dynamics::forward_dynamics(arm, (q, qd), force, 0.0)
        .ok()
        .map(|solved| solved.qdd)
}

/// The paper's experiment (`Experiment::paper()`: 5 s from rest, bang-bang 0.2 N m for 1 s
/// each way) at step `step` (s), or at its own 1 ms if `None`: the torque and the
/// integration settings.
pub fn paper_run(step: Option<f64>) -> (Torque, SimulationOptions) {
    let experiment = Experiment::paper();
    let step = step.unwrap_or(experiment.step);
    (
        experiment.torque,
        SimulationOptions::new(step, experiment.duration),
    )
}

/// Where criterion writes its results: `$CARGO_TARGET_DIR/criterion`, else the workspace's
/// `target/criterion` (criterion's own default when the target directory is not moved).
pub fn criterion_directory() -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(dir) => PathBuf::from(dir).join("criterion"),
        None => Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("..")
            .join("target")
            .join("criterion"),
    }
}

/// The median (ns) of benchmark `group/function/parameter` from the latest criterion run
/// (`new/estimates.json`) if that run finished at or after `since`; `None` if it has not been
/// run since then or the file is unreadable.
pub fn criterion_median_ns(
    group: &str,
    function: &str,
    parameter: &str,
    since: SystemTime,
) -> Option<f64> {
    let path = criterion_directory()
        .join(group)
        .join(function)
        .join(parameter)
        .join("new")
        .join("estimates.json");
    let written = std::fs::metadata(&path).and_then(|m| m.modified()).ok()?;
    if written < since {
        return None;
    }
    let text = std::fs::read_to_string(path).ok()?;
    let estimates: serde_json::Value = serde_json::from_str(&text).ok()?;
    estimates["median"]["point_estimate"].as_f64()
}

/// Whether the bench binary is measuring: `cargo bench` passes `--bench`; `cargo test`
/// passes nothing (criterion then runs each benchmark once, untimed) and `--list` only lists,
/// so no fresh median exists to compare.
pub fn measuring(args: &[String]) -> bool {
    args.iter().any(|a| a == "--bench") && !args.iter().any(|a| a == "--test" || a == "--list")
}

/// Prints, for each group and each modes-per-link count, the medians of the `numeric` and
/// `generated` benchmarks measured since `since` (the start of this bench binary) and their
/// ratio numeric / generated, as a markdown table ("not measured" where a benchmark did not
/// run, e.g. under a filter).
pub fn print_ratios(groups: &[&str], modes: &[usize], since: SystemTime) {
    println!();
    println!(
        "| benchmark | modes/link | generated median | numeric median | numeric / generated |"
    );
    println!("|---|---|---|---|---|");
    for group in groups {
        for n in modes {
            let parameter = n.to_string();
            let generated = criterion_median_ns(group, "generated", &parameter, since);
            let numeric = criterion_median_ns(group, "numeric", &parameter, since);
            let shown = |v: Option<f64>| v.map_or("not measured".to_string(), format_duration);
            let ratio = match (generated, numeric) {
                (Some(g), Some(n)) => format!("{:.0}×", n / g),
                _ => "—".to_string(),
            };
            println!(
                "| {group} | {n} | {} | {} | {ratio} |",
                shown(generated),
                shown(numeric)
            );
        }
    }
}

/// `nanoseconds` with a unit that keeps three significant figures readable.
pub fn format_duration(nanoseconds: f64) -> String {
    if nanoseconds < 1e3 {
        format!("{nanoseconds:.0} ns")
    } else if nanoseconds < 1e6 {
        format!("{:.2} µs", nanoseconds / 1e3)
    } else if nanoseconds < 1e9 {
        format!("{:.2} ms", nanoseconds / 1e6)
    } else {
        format!("{:.2} s", nanoseconds / 1e9)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use validate::model::generated::GeneratedModes2;
    use validate::model::numeric::NumericModel;

    #[test]
    fn acceleration_of_generated_and_numeric_backends_agree() {
        let model = paper_model(2).expect("model");
        let generated = GeneratedModes2::arm(&model).expect("generated");
        let numeric = Arm::new(
            NumericModel::<6>::new(&model).expect("numeric"),
            generated.matrices.clone(),
        );
        let (q, qd) = representative_state::<6>();
        let force = generated.matrices.generalised_force([0.2, -0.1]);
        let a = joint_acceleration(&generated, &q, &qd, &force).expect("generated Q̈");
        let b = joint_acceleration(&numeric, &q, &qd, &force).expect("numeric Q̈");
        let scale = a.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(scale > 0.1, "the state must move the arm (|Q̈| = {scale})");
        for (x, y) in a.iter().zip(&b) {
            assert!(
                (x - y).abs() < 1e-9 * scale,
                "generated {a:?}, numeric {b:?}"
            );
        }
    }

    #[test]
    fn paper_run_is_five_seconds_of_bang_bang_at_the_requested_step() {
        let (torque, options) = paper_run(None);
        assert_eq!(options.step_count().expect("steps"), 5_000);
        let torque = torque.for_motors::<2>().expect("two motors");
        assert_eq!(torque.at(0.5), [0.2, 0.2]);
        assert_eq!(torque.at(1.5), [-0.2, -0.2]);
        assert_eq!(torque.at(2.5), [0.0, 0.0]);
        let (_, half) = paper_run(Some(5e-4));
        assert_eq!(half.step_count().expect("steps"), 10_000);
    }
}
