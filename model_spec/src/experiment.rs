//! Experiment files: the torque input, the RK4 step and duration, and the payload masses of a
//! simulation campaign (MODEL.md "The paper's experiment"), read from TOML and validated.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::spec::{check_finite, check_non_negative, check_positive, SpecError};

/// The embedded paper experiment (`model_spec/experiments/paper_payload_sweep.toml`).
pub const PAPER_EXPERIMENT_TOML: &str = include_str!("../experiments/paper_payload_sweep.toml");

/// The motor torques `[τ_1, τ_2]` as functions of time.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum TorqueProfile {
    /// `+amplitude` for `0 ≤ t < width`, `−amplitude` for `width ≤ t < 2 width`, then 0.
    BangBang {
        /// `[motor 1, motor 2]`, N m.
        amplitude: [f64; 2],
        /// Duration of each half, s.
        width: f64,
    },
    /// `amplitude` for `t ≥ 0`.
    Step {
        /// `[motor 1, motor 2]`, N m.
        amplitude: [f64; 2],
    },
    /// No input (free response).
    Zero,
    /// Samples read from a CSV file with columns `t` (s), `tau1`, `tau2` (N m).
    Samples {
        /// The CSV file; [`Experiment::from_path`] makes a relative path relative to the
        /// experiment file's directory.
        path: PathBuf,
    },
}

impl TorqueProfile {
    /// `[τ_1(t), τ_2(t)]` in N m for the closed-form kinds; `None` for [`TorqueProfile::Samples`]
    /// (whose data live in a file). Negative times give 0.
    pub fn analytic_torque(&self, t: f64) -> Option<[f64; 2]> {
        match self {
            TorqueProfile::BangBang { amplitude, width } => Some(if (0.0..*width).contains(&t) {
                *amplitude
            } else if (*width..2.0 * width).contains(&t) {
                [-amplitude[0], -amplitude[1]]
            } else {
                [0.0, 0.0]
            }),
            TorqueProfile::Step { amplitude } => {
                Some(if t >= 0.0 { *amplitude } else { [0.0, 0.0] })
            }
            TorqueProfile::Zero => Some([0.0, 0.0]),
            TorqueProfile::Samples { .. } => None,
        }
    }

    /// The `kind` name used in experiment files.
    pub fn kind(&self) -> &'static str {
        match self {
            TorqueProfile::BangBang { .. } => "bang_bang",
            TorqueProfile::Step { .. } => "step",
            TorqueProfile::Zero => "zero",
            TorqueProfile::Samples { .. } => "samples",
        }
    }
}

/// A validated simulation campaign: one run per payload.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Experiment {
    /// Human-readable name.
    pub name: String,
    /// Motor torque input.
    pub torque: TorqueProfile,
    /// RK4 step `h`, s (> 0, ≤ `duration`).
    pub step: f64,
    /// Length of the record, s (> 0).
    pub duration: f64,
    /// Payload masses `M_p`, kg (each ≥ 0, at least one).
    pub payloads_kg: Vec<f64>,
}

/// The experiment file as written.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ExperimentFile {
    name: String,
    duration: f64,
    step: f64,
    payloads_kg: Vec<f64>,
    torque: TorqueFile,
}

/// The `[torque]` table as written; which keys are required depends on `kind`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TorqueFile {
    kind: String,
    amplitude: Option<Vec<f64>>,
    width: Option<f64>,
    path: Option<PathBuf>,
}

impl TorqueFile {
    fn into_profile(self) -> Result<TorqueProfile, SpecError> {
        let kind = self.kind.as_str();
        let required = |field: &str| {
            SpecError::invalid(
                format!("torque.{field}"),
                format!("is required for kind \"{kind}\""),
                "nothing",
            )
        };
        let unused = |field: &str, present: bool| {
            if present {
                Err(SpecError::invalid(
                    format!("torque.{field}"),
                    format!("is not used by kind \"{kind}\""),
                    "a value",
                ))
            } else {
                Ok(())
            }
        };
        let amplitude = |values: Option<Vec<f64>>| -> Result<[f64; 2], SpecError> {
            match values.as_deref() {
                Some([first, second]) => Ok([*first, *second]),
                Some(other) => Err(SpecError::invalid(
                    "torque.amplitude",
                    "must have 2 entries [motor 1, motor 2]",
                    format!("{} entries", other.len()),
                )),
                None => Err(required("amplitude")),
            }
        };
        match kind {
            "bang_bang" => {
                unused("path", self.path.is_some())?;
                Ok(TorqueProfile::BangBang {
                    amplitude: amplitude(self.amplitude)?,
                    width: self.width.ok_or_else(|| required("width"))?,
                })
            }
            "step" => {
                unused("width", self.width.is_some())?;
                unused("path", self.path.is_some())?;
                Ok(TorqueProfile::Step {
                    amplitude: amplitude(self.amplitude)?,
                })
            }
            "zero" => {
                unused("amplitude", self.amplitude.is_some())?;
                unused("width", self.width.is_some())?;
                unused("path", self.path.is_some())?;
                Ok(TorqueProfile::Zero)
            }
            "samples" => {
                unused("amplitude", self.amplitude.is_some())?;
                unused("width", self.width.is_some())?;
                Ok(TorqueProfile::Samples {
                    path: self.path.ok_or_else(|| required("path"))?,
                })
            }
            other => Err(SpecError::invalid(
                "torque.kind",
                "unknown kind; must be \"bang_bang\", \"step\", \"zero\" or \"samples\"",
                format!("{other:?}"),
            )),
        }
    }
}

impl Experiment {
    /// Parses and validates an experiment from TOML text.
    pub fn from_toml_str(text: &str) -> Result<Experiment, SpecError> {
        let file: ExperimentFile = toml::from_str(text).map_err(SpecError::parse)?;
        let experiment = Experiment {
            name: file.name,
            torque: file.torque.into_profile()?,
            step: file.step,
            duration: file.duration,
            payloads_kg: file.payloads_kg,
        };
        experiment.validate()?;
        Ok(experiment)
    }

    /// Reads, parses and validates an experiment file; a relative `samples` path is made
    /// relative to the file's directory. Every error names the path.
    pub fn from_path(path: &Path) -> Result<Experiment, SpecError> {
        let text = std::fs::read_to_string(path).map_err(|source| SpecError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let mut experiment = Experiment::from_toml_str(&text).map_err(|e| e.in_file(path))?;
        if let TorqueProfile::Samples { path: samples } = &mut experiment.torque {
            if samples.is_relative() {
                if let Some(directory) = path.parent() {
                    *samples = directory.join(&*samples);
                }
            }
        }
        Ok(experiment)
    }

    /// The paper's experiment (the embedded `experiments/paper_payload_sweep.toml`).
    pub fn paper() -> Experiment {
        // The embedded file is checked by the test `embedded_paper_experiment_is_section_four`.
        Experiment::from_toml_str(PAPER_EXPERIMENT_TOML)
            .expect("the embedded experiments/paper_payload_sweep.toml is a valid experiment")
    }

    /// Checks every field; the error names the first offending field (payloads numbered
    /// from 1).
    pub fn validate(&self) -> Result<(), SpecError> {
        check_positive("duration", self.duration)?;
        check_positive("step", self.step)?;
        if self.step > self.duration {
            return Err(SpecError::invalid(
                "step",
                format!("must be <= duration ({} s)", self.duration),
                format!("{}", self.step),
            ));
        }
        if self.payloads_kg.is_empty() {
            return Err(SpecError::invalid(
                "payloads_kg",
                "must list at least one payload",
                "an empty list",
            ));
        }
        for (index, payload) in self.payloads_kg.iter().enumerate() {
            check_non_negative(&format!("payloads_kg[{}]", index + 1), *payload)?;
        }
        match &self.torque {
            TorqueProfile::BangBang { amplitude, width } => {
                check_finite("torque.amplitude[1]", amplitude[0])?;
                check_finite("torque.amplitude[2]", amplitude[1])?;
                check_positive("torque.width", *width)?;
            }
            TorqueProfile::Step { amplitude } => {
                check_finite("torque.amplitude[1]", amplitude[0])?;
                check_finite("torque.amplitude[2]", amplitude[1])?;
            }
            TorqueProfile::Zero => {}
            TorqueProfile::Samples { path } => {
                if path.as_os_str().is_empty() {
                    return Err(SpecError::invalid(
                        "torque.path",
                        "must not be empty",
                        "\"\"",
                    ));
                }
            }
        }
        Ok(())
    }

    /// Number of RK4 steps, `round(duration / step)`.
    pub fn steps(&self) -> usize {
        (self.duration / self.step).round() as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_paper_experiment_is_section_four() {
        let experiment = Experiment::paper();
        assert_eq!(
            experiment.torque,
            TorqueProfile::BangBang {
                amplitude: [0.2, 0.2],
                width: 1.0
            }
        );
        assert_eq!(experiment.step, 0.001);
        assert_eq!(experiment.duration, 5.0);
        assert_eq!(experiment.steps(), 5000);
        assert_eq!(
            experiment.payloads_kg,
            vec![0.0, 0.02, 0.04, 0.06, 0.08, 0.1]
        );
    }

    #[test]
    fn bang_bang_is_positive_then_negative_then_zero() {
        let torque = Experiment::paper().torque;
        assert_eq!(torque.analytic_torque(0.0), Some([0.2, 0.2]));
        assert_eq!(torque.analytic_torque(0.999), Some([0.2, 0.2]));
        assert_eq!(torque.analytic_torque(1.0), Some([-0.2, -0.2]));
        assert_eq!(torque.analytic_torque(1.999), Some([-0.2, -0.2]));
        assert_eq!(torque.analytic_torque(2.0), Some([0.0, 0.0]));
        assert_eq!(torque.analytic_torque(-0.1), Some([0.0, 0.0]));
    }
}
