//! Experiment files: the torque input, the RK4 step and duration, and the payload masses of a
//! simulation campaign (MODEL.md "The paper's experiment"), read from TOML and validated. A
//! `samples` torque's CSV file is read with the experiment, so an [`Experiment`] holds every
//! number a run needs.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::control::{ControllerFile, ControllerSpec, ResidualWindow, ShaperFile, ShaperSpec};
use crate::integrator::Integrator;
use crate::spec::{check_non_negative, check_positive, SpecError, MAX_LINKS};
use crate::torque::{samples_path, Torque};

/// The embedded paper experiment (`model_spec/experiments/paper_payload_sweep.toml`).
pub const PAPER_EXPERIMENT_TOML: &str = include_str!("../experiments/paper_payload_sweep.toml");

/// A validated simulation campaign: one run per payload.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Experiment {
    /// Human-readable name.
    pub name: String,
    /// Motor torque input.
    pub torque: Torque,
    /// RK4 step `h`, s (> 0, ≤ `duration`).
    pub step: f64,
    /// Length of the record, s (> 0).
    pub duration: f64,
    /// Payload masses `M_p`, kg (each ≥ 0, at least one).
    pub payloads_kg: Vec<f64>,
    /// The input shaper applied to `torque`, if any (`[shaper]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shaper: Option<ShaperSpec>,
    /// The joint feedback added to `torque`, if any (`[controller]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub controller: Option<ControllerSpec>,
    /// The window of the residual-vibration metrics, if named (`[residual]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub residual: Option<ResidualWindow>,
    /// The time integrator (`integrator = "dop853"`); default RK4 at `step`. `step` stays
    /// the sampling step of the record for every integrator.
    #[serde(skip_serializing_if = "is_rk4")]
    pub integrator: Integrator,
    /// The adaptive integrators' relative tolerance (`0 < rtol < 1`); `None`: the default.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rtol: Option<f64>,
    /// The adaptive integrators' absolute tolerance (`> 0`); `None`: the default.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub atol: Option<f64>,
}

fn is_rk4(integrator: &Integrator) -> bool {
    *integrator == Integrator::Rk4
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
    integrator: Option<String>,
    rtol: Option<f64>,
    atol: Option<f64>,
    shaper: Option<ShaperFile>,
    controller: Option<ControllerFile>,
    residual: Option<ResidualWindow>,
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
    /// The torque this table describes; a `samples` file is read from `path`, relative to
    /// `directory` (the experiment file's) when one is known.
    fn into_torque(self, directory: Option<&Path>) -> Result<Torque, SpecError> {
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
        // One value per motor; its count is checked against the arm's links when a run is
        // set up (`Torque::for_motors`), since an experiment does not know its arm.
        let amplitude = |values: Option<Vec<f64>>| -> Result<Vec<f64>, SpecError> {
            match values {
                Some(values) if (1..=MAX_LINKS).contains(&values.len()) => Ok(values),
                Some(values) => Err(SpecError::invalid(
                    "torque.amplitude",
                    format!("must have one entry per motor, 1 to {MAX_LINKS}"),
                    format!("{} entries", values.len()),
                )),
                None => Err(required("amplitude")),
            }
        };
        match kind {
            "bang_bang" => {
                unused("path", self.path.is_some())?;
                Ok(Torque::BangBang {
                    amplitude: amplitude(self.amplitude)?,
                    width: self.width.ok_or_else(|| required("width"))?,
                })
            }
            "step" => {
                unused("width", self.width.is_some())?;
                unused("path", self.path.is_some())?;
                Ok(Torque::Step {
                    amplitude: amplitude(self.amplitude)?,
                })
            }
            "zero" => {
                unused("amplitude", self.amplitude.is_some())?;
                unused("width", self.width.is_some())?;
                unused("path", self.path.is_some())?;
                Ok(Torque::Zero)
            }
            "samples" => {
                unused("amplitude", self.amplitude.is_some())?;
                unused("width", self.width.is_some())?;
                let path = self.path.ok_or_else(|| required("path"))?;
                if path.as_os_str().is_empty() {
                    return Err(SpecError::invalid(
                        "torque.path",
                        "must not be empty",
                        "\"\"",
                    ));
                }
                Torque::from_csv_path(&samples_path(&path, directory))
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
    /// Parses and validates an experiment from TOML text; a relative `samples` path is taken
    /// relative to the current directory.
    pub fn from_toml_str(text: &str) -> Result<Experiment, SpecError> {
        Experiment::parse(text, None)
    }

    /// Reads, parses and validates an experiment file; a relative `samples` path is made
    /// relative to the file's directory. Every error names the path.
    pub fn from_path(path: &Path) -> Result<Experiment, SpecError> {
        let text = std::fs::read_to_string(path).map_err(|source| SpecError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Experiment::parse(&text, path.parent()).map_err(|e| e.in_file(path))
    }

    /// Parses and validates `text`, reading a `samples` file relative to `directory`.
    fn parse(text: &str, directory: Option<&Path>) -> Result<Experiment, SpecError> {
        let file: ExperimentFile = toml::from_str(text).map_err(SpecError::parse)?;
        let experiment = Experiment {
            name: file.name,
            torque: file.torque.into_torque(directory)?,
            step: file.step,
            duration: file.duration,
            payloads_kg: file.payloads_kg,
            integrator: match file.integrator.as_deref() {
                None => Integrator::Rk4,
                Some(name) => Integrator::parse(name).ok_or_else(|| {
                    let names: Vec<String> = Integrator::ALL
                        .iter()
                        .map(|i| format!("{:?}", i.name()))
                        .collect();
                    let (last, others) = names.split_last().expect("at least one integrator");
                    SpecError::invalid(
                        "integrator",
                        format!(
                            "unknown integrator; must be {} or {last}",
                            others.join(", ")
                        ),
                        format!("{name:?}"),
                    )
                })?,
            },
            rtol: file.rtol,
            atol: file.atol,
            shaper: file.shaper.map(ShaperFile::into_spec).transpose()?,
            controller: file
                .controller
                .map(|controller| controller.into_spec(directory))
                .transpose()?,
            residual: file.residual,
        };
        experiment.validate()?;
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
        if let Some(rtol) = self.rtol {
            if !(rtol > 0.0 && rtol < 1.0) {
                return Err(SpecError::invalid(
                    "rtol",
                    "must be > 0 and < 1",
                    format!("{rtol}"),
                ));
            }
        }
        if let Some(atol) = self.atol {
            check_positive("atol", atol)?;
        }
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
        if let Some(shaper) = &self.shaper {
            shaper.validate()?;
        }
        if let Some(controller) = &self.controller {
            controller.validate()?;
        }
        if let Some(window) = &self.residual {
            window.validate(self.duration)?;
        }
        self.torque.validate()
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
            Torque::BangBang {
                amplitude: vec![0.2, 0.2],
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
    fn an_unknown_integrator_is_refused_naming_the_known_ones() {
        let text = format!("integrator = \"euler\"\n{PAPER_EXPERIMENT_TOML}");
        let message = Experiment::from_toml_str(&text).unwrap_err().to_string();
        assert!(
            message.contains(
                "unknown integrator; must be \"rk4\", \"dopri5\", \"dop853\", \"sdirk4\", \"rodas4\" or \"rodas5p\""
            ),
            "{message}"
        );
    }

    #[test]
    fn bang_bang_is_positive_then_negative_then_zero() {
        let torque = Experiment::paper().torque;
        let torque = torque.for_motors::<2>().expect("two motors");
        assert_eq!(torque.at(0.0), [0.2, 0.2]);
        assert_eq!(torque.at(0.999), [0.2, 0.2]);
        assert_eq!(torque.at(1.0), [-0.2, -0.2]);
        assert_eq!(torque.at(1.999), [-0.2, -0.2]);
        assert_eq!(torque.at(2.0), [0.0, 0.0]);
        assert_eq!(torque.at(-0.1), [0.0, 0.0]);
    }
}
