//! The control tables of an experiment file: `[shaper]` (an input shaper applied to the
//! `[torque]` by convolution), `[controller]` (a joint-space feedback law run at a control
//! period with a zero-order hold, added to the `[torque]` as feed-forward) and `[residual]`
//! (the window over which the residual vibration is measured), parsed and validated. What
//! they mean and how they run is `validate::control`; here are only the numbers and their
//! rules. Every error names its field (`shaper.tolerance`, `controller.kp[2]`, numbered from
//! 1).

use serde::{Deserialize, Serialize};

use crate::spec::{check_finite, check_non_negative, check_positive, SpecError};

/// The kinds of input shaper (Singer & Seering 1990).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShaperKind {
    /// Zero vibration: two impulses per mode.
    Zv,
    /// Zero vibration and zero derivative: three impulses per mode.
    Zvd,
    /// Extra insensitive: three impulses per mode, residual `tolerance` at the design
    /// frequency.
    Ei,
}

impl ShaperKind {
    /// Every kind, in the order of the shaping literature.
    pub const ALL: [ShaperKind; 3] = [ShaperKind::Zv, ShaperKind::Zvd, ShaperKind::Ei];

    /// The name in files and on the command line: `zv`, `zvd`, `ei`.
    pub fn as_str(self) -> &'static str {
        match self {
            ShaperKind::Zv => "zv",
            ShaperKind::Zvd => "zvd",
            ShaperKind::Ei => "ei",
        }
    }

    /// The kind of a name (`zv`, `zvd`, `ei`).
    ///
    /// # Errors
    /// [`SpecError::Invalid`] naming `field` for any other name.
    pub fn from_name(field: &str, name: &str) -> Result<ShaperKind, SpecError> {
        ShaperKind::ALL
            .into_iter()
            .find(|kind| kind.as_str() == name)
            .ok_or_else(|| {
                SpecError::invalid(
                    field,
                    "unknown shaper; must be \"zv\", \"zvd\" or \"ei\"",
                    format!("{name:?}"),
                )
            })
    }
}

impl std::fmt::Display for ShaperKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Which hubs-free modes a shaper cancels.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum CancelledModes {
    /// The `n` lowest (`cancel = 2`).
    Lowest(usize),
    /// These modes, numbered from 1 in ascending frequency (`cancel = [1, 3]`).
    Numbers(Vec<usize>),
}

impl CancelledModes {
    /// The modes as 0-based indices into the ascending hubs-free modes, checked against the
    /// `available` modes.
    ///
    /// # Errors
    /// [`SpecError::Invalid`] naming `field` for none, zero, a repeat, or a mode beyond
    /// `available`.
    pub fn indices(&self, field: &str, available: usize) -> Result<Vec<usize>, SpecError> {
        match self {
            CancelledModes::Lowest(n) if (1..=available).contains(n) => Ok((0..*n).collect()),
            CancelledModes::Lowest(n) => Err(SpecError::invalid(
                field,
                format!("must be 1 to {available} (the arm's hubs-free modes)"),
                format!("{n}"),
            )),
            CancelledModes::Numbers(numbers) => {
                if numbers.is_empty() {
                    return Err(SpecError::invalid(
                        field,
                        "must list at least one mode",
                        "an empty list",
                    ));
                }
                let mut indices = Vec::with_capacity(numbers.len());
                for (position, &number) in numbers.iter().enumerate() {
                    let entry = format!("{field}[{}]", position + 1);
                    if !(1..=available).contains(&number) {
                        return Err(SpecError::invalid(
                            entry,
                            format!("must be a mode number 1 to {available}"),
                            format!("{number}"),
                        ));
                    }
                    if indices.contains(&(number - 1)) {
                        return Err(SpecError::invalid(
                            entry,
                            "repeats a mode",
                            format!("{number}"),
                        ));
                    }
                    indices.push(number - 1);
                }
                Ok(indices)
            }
        }
    }
}

/// Residual vibration allowed by an EI shaper at its design frequency unless told.
pub const DEFAULT_EI_TOLERANCE: f64 = 0.05;

/// The `[shaper]` table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ShaperSpec {
    /// ZV, ZVD or EI.
    pub kind: ShaperKind,
    /// The modes cancelled (multi-mode shapers are the convolution of one per mode).
    pub cancel: CancelledModes,
    /// The payload the shaper is designed for, kg; `None`: the run's payload.
    pub design_payload_kg: Option<f64>,
    /// EI's residual vibration at the design frequency, a fraction (0 < V < 1).
    pub tolerance: f64,
}

/// The `[shaper]` table as written.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ShaperFile {
    kind: String,
    cancel: Option<CancelledModes>,
    design_payload_kg: Option<f64>,
    tolerance: Option<f64>,
}

impl ShaperFile {
    pub(crate) fn into_spec(self) -> Result<ShaperSpec, SpecError> {
        let kind = ShaperKind::from_name("shaper.kind", &self.kind)?;
        if kind != ShaperKind::Ei && self.tolerance.is_some() {
            return Err(SpecError::invalid(
                "shaper.tolerance",
                format!("is used by kind \"ei\" only, not \"{kind}\""),
                "a value",
            ));
        }
        let spec = ShaperSpec {
            kind,
            cancel: self.cancel.unwrap_or(CancelledModes::Lowest(2)),
            design_payload_kg: self.design_payload_kg,
            tolerance: self.tolerance.unwrap_or(DEFAULT_EI_TOLERANCE),
        };
        spec.validate()?;
        Ok(spec)
    }
}

impl ShaperSpec {
    /// Checks the numbers (the mode numbers are checked against the arm when it is designed).
    ///
    /// # Errors
    /// [`SpecError::Invalid`] naming the field.
    pub fn validate(&self) -> Result<(), SpecError> {
        if let Some(kg) = self.design_payload_kg {
            check_non_negative("shaper.design_payload_kg", kg)?;
        }
        check_tolerance("shaper.tolerance", self.tolerance)?;
        if let CancelledModes::Lowest(0) = self.cancel {
            return Err(SpecError::invalid(
                "shaper.cancel",
                "must be at least 1",
                "0",
            ));
        }
        Ok(())
    }
}

/// `0 < V < 1`, finite.
pub fn check_tolerance(field: &str, value: f64) -> Result<(), SpecError> {
    check_positive(field, value)?;
    if value < 1.0 {
        Ok(())
    } else {
        Err(SpecError::invalid(
            field,
            "must be < 1 (a fraction of the unshaped vibration)",
            format!("{value}"),
        ))
    }
}

/// What a joint controller tracks.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Reference {
    /// Constant hub angles `[θ1, θ2]`, rad.
    Setpoint {
        /// The angles, rad.
        theta: [f64; 2],
    },
    /// Hub angles against time, linear between samples, the last held after the end; the
    /// reference rates are the slopes.
    Trajectory {
        /// Sample times, s, strictly increasing, the first ≥ 0.
        times: Vec<f64>,
        /// `[θ1, θ2]` at each time, rad.
        theta: Vec<[f64; 2]>,
    },
}

impl Reference {
    /// `(θ_ref, θ̇_ref)` at `t`: before the first sample the first value, after the last the
    /// last (rates zero there).
    pub fn at(&self, t: f64) -> ([f64; 2], [f64; 2]) {
        match self {
            Reference::Setpoint { theta } => (*theta, [0.0; 2]),
            Reference::Trajectory { times, theta } => {
                let last = times.len() - 1;
                if t <= times[0] {
                    return (theta[0], [0.0; 2]);
                }
                if t >= times[last] {
                    return (theta[last], [0.0; 2]);
                }
                let k = times.partition_point(|&s| s <= t) - 1;
                let span = times[k + 1] - times[k];
                let fraction = (t - times[k]) / span;
                let angle =
                    [0, 1].map(|j| theta[k][j] + fraction * (theta[k + 1][j] - theta[k][j]));
                let rate = [0, 1].map(|j| (theta[k + 1][j] - theta[k][j]) / span);
                (angle, rate)
            }
        }
    }

    /// The final hub angles, rad.
    pub fn end(&self) -> [f64; 2] {
        match self {
            Reference::Setpoint { theta } => *theta,
            Reference::Trajectory { theta, .. } => theta[theta.len() - 1],
        }
    }
}

/// LQR weights: `x = [Q − Q*; Q̇]`, cost `Σ xᵀ W x + uᵀ R u` per control period with diagonal
/// `W`, `R`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LqrWeights {
    /// Weight of the hub-angle errors `θ_i − θ_i*`, 1/rad².
    pub theta: [f64; 2],
    /// Weight of the hub rates, 1/(rad/s)².
    pub theta_rate: [f64; 2],
    /// Weight of every modal coordinate `q_ij`.
    pub modal: f64,
    /// Weight of every modal rate `q̇_ij`.
    pub modal_rate: f64,
    /// Weight of the torques, 1/(N m)² (> 0).
    pub torque: [f64; 2],
}

/// The feedback law of a `[controller]`.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ControlLaw {
    /// `τ_i = kp_i (θ_ref,i − θ_i) + kd_i (θ̇_ref,i − θ̇_i)`.
    Pd {
        /// Proportional gains, N m/rad (≥ 0).
        kp: [f64; 2],
        /// Derivative gains, N m s/rad (≥ 0).
        kd: [f64; 2],
    },
    /// `τ = −K (x − x_ref)`, `K` the discrete LQR gain of the arm linearised at rest at the
    /// reference's end and held over the control period.
    Lqr {
        /// The weights.
        weights: LqrWeights,
        /// The payload the gain is designed for, kg; `None`: the run's payload.
        design_payload_kg: Option<f64>,
    },
}

/// The `[controller]` table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ControllerSpec {
    /// The law.
    pub law: ControlLaw,
    /// What it tracks.
    pub reference: Reference,
    /// Control period, s: the law is evaluated every `period` and held (zero-order hold);
    /// `None`: every step of the run.
    pub period: Option<f64>,
}

/// The `[controller]` table as written.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ControllerFile {
    kind: String,
    period: Option<f64>,
    setpoint: Option<Vec<f64>>,
    reference: Option<std::path::PathBuf>,
    kp: Option<Vec<f64>>,
    kd: Option<Vec<f64>>,
    theta_weight: Option<Vec<f64>>,
    theta_rate_weight: Option<Vec<f64>>,
    modal_weight: Option<f64>,
    modal_rate_weight: Option<f64>,
    torque_weight: Option<Vec<f64>>,
    design_payload_kg: Option<f64>,
}

/// A two-entry list `[joint 1, joint 2]` named `controller.<field>`.
fn pair(field: &str, values: Option<Vec<f64>>) -> Result<Option<[f64; 2]>, SpecError> {
    match values.as_deref() {
        None => Ok(None),
        Some([first, second]) => {
            check_finite(&format!("controller.{field}[1]"), *first)?;
            check_finite(&format!("controller.{field}[2]"), *second)?;
            Ok(Some([*first, *second]))
        }
        Some(other) => Err(SpecError::invalid(
            format!("controller.{field}"),
            "must have 2 entries [joint 1, joint 2]",
            format!("{} entries", other.len()),
        )),
    }
}

impl ControllerFile {
    /// The controller this table describes; a `reference` CSV is read relative to
    /// `directory`.
    pub(crate) fn into_spec(
        self,
        directory: Option<&std::path::Path>,
    ) -> Result<ControllerSpec, SpecError> {
        let kind = self.kind.clone();
        let required = |field: &str| {
            SpecError::invalid(
                format!("controller.{field}"),
                format!("is required for kind \"{kind}\""),
                "nothing",
            )
        };
        let unused = |field: &str, present: bool| {
            if present {
                Err(SpecError::invalid(
                    format!("controller.{field}"),
                    format!("is not used by kind \"{kind}\""),
                    "a value",
                ))
            } else {
                Ok(())
            }
        };
        let setpoint = pair("setpoint", self.setpoint)?;
        let reference = match (setpoint, self.reference) {
            (Some(theta), None) => Reference::Setpoint { theta },
            (None, Some(path)) => {
                let path = match directory {
                    Some(directory) if path.is_relative() => directory.join(path),
                    _ => path,
                };
                reference_from_csv_path(&path)?
            }
            (Some(_), Some(_)) => {
                return Err(SpecError::invalid(
                    "controller.reference",
                    "cannot be given with controller.setpoint; give one",
                    "both",
                ))
            }
            (None, None) => {
                return Err(SpecError::invalid(
                    "controller.setpoint",
                    "is required (or controller.reference, a CSV file t,theta1,theta2)",
                    "nothing",
                ))
            }
        };
        let law = match kind.as_str() {
            "pd" => {
                for (field, present) in [
                    ("theta_weight", self.theta_weight.is_some()),
                    ("theta_rate_weight", self.theta_rate_weight.is_some()),
                    ("modal_weight", self.modal_weight.is_some()),
                    ("modal_rate_weight", self.modal_rate_weight.is_some()),
                    ("torque_weight", self.torque_weight.is_some()),
                    ("design_payload_kg", self.design_payload_kg.is_some()),
                ] {
                    unused(field, present)?;
                }
                ControlLaw::Pd {
                    kp: pair("kp", self.kp)?.ok_or_else(|| required("kp"))?,
                    kd: pair("kd", self.kd)?.ok_or_else(|| required("kd"))?,
                }
            }
            "lqr" => {
                unused("kp", self.kp.is_some())?;
                unused("kd", self.kd.is_some())?;
                ControlLaw::Lqr {
                    weights: LqrWeights {
                        theta: pair("theta_weight", self.theta_weight)?
                            .ok_or_else(|| required("theta_weight"))?,
                        theta_rate: pair("theta_rate_weight", self.theta_rate_weight)?
                            .unwrap_or([0.0; 2]),
                        modal: self.modal_weight.unwrap_or(0.0),
                        modal_rate: self.modal_rate_weight.unwrap_or(0.0),
                        torque: pair("torque_weight", self.torque_weight)?
                            .ok_or_else(|| required("torque_weight"))?,
                    },
                    design_payload_kg: self.design_payload_kg,
                }
            }
            other => {
                return Err(SpecError::invalid(
                    "controller.kind",
                    "unknown kind; must be \"pd\" or \"lqr\"",
                    format!("{other:?}"),
                ))
            }
        };
        let spec = ControllerSpec {
            law,
            reference,
            period: self.period,
        };
        spec.validate()?;
        Ok(spec)
    }
}

/// A reference trajectory from CSV lines `t,theta1,theta2` (s, rad, rad), read as a torque
/// record is (same header, comment and line rules).
fn reference_from_csv_path(path: &std::path::Path) -> Result<Reference, SpecError> {
    let text = std::fs::read_to_string(path).map_err(|source| SpecError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    // The CSV grammar is the torque record's: reuse its reader, then rename the columns.
    match crate::Torque::from_csv_str(&text) {
        Ok(crate::Torque::Samples { times, values }) => {
            // Every row has as many entries as the first (the reader checks it).
            let columns = values.first().map_or(0, Vec::len) + 1;
            let theta = values
                .iter()
                .map(|row| <[f64; 2]>::try_from(row.as_slice()))
                .collect::<Result<Vec<_>, _>>()
                .map_err(|_| {
                    SpecError::invalid(
                        "controller.reference",
                        "must have the 3 columns t,theta1,theta2",
                        format!("{columns} columns in {}", path.display()),
                    )
                })?;
            let reference = Reference::Trajectory { times, theta };
            check_reference(&reference)?;
            Ok(reference)
        }
        Ok(_) => unreachable!("from_csv_str returns samples"),
        Err(error) => Err(SpecError::invalid(
            "controller.reference",
            format!(
                "{} (columns t,theta1,theta2)",
                error.to_string().replace("tau", "theta")
            ),
            format!("{}", path.display()),
        )),
    }
}

fn check_reference(reference: &Reference) -> Result<(), SpecError> {
    match reference {
        Reference::Setpoint { theta } => {
            for (j, value) in theta.iter().enumerate() {
                check_finite(&format!("controller.setpoint[{}]", j + 1), *value)?;
            }
        }
        Reference::Trajectory { times, theta } => {
            if times.is_empty() || times.len() != theta.len() {
                return Err(SpecError::invalid(
                    "controller.reference",
                    "must hold at least one sample, one angle pair per time",
                    format!("{} times, {} angle pairs", times.len(), theta.len()),
                ));
            }
            check_non_negative("controller.reference.t[1]", times[0])?;
        }
    }
    Ok(())
}

impl ControllerSpec {
    /// Checks the numbers.
    ///
    /// # Errors
    /// [`SpecError::Invalid`] naming the field.
    pub fn validate(&self) -> Result<(), SpecError> {
        if let Some(period) = self.period {
            check_positive("controller.period", period)?;
        }
        check_reference(&self.reference)?;
        match &self.law {
            ControlLaw::Pd { kp, kd } => {
                for (j, (p, d)) in kp.iter().zip(kd).enumerate() {
                    check_non_negative(&format!("controller.kp[{}]", j + 1), *p)?;
                    check_non_negative(&format!("controller.kd[{}]", j + 1), *d)?;
                }
            }
            ControlLaw::Lqr {
                weights,
                design_payload_kg,
            } => {
                for (field, values) in [
                    ("theta_weight", weights.theta),
                    ("theta_rate_weight", weights.theta_rate),
                ] {
                    for (j, value) in values.iter().enumerate() {
                        check_non_negative(&format!("controller.{field}[{}]", j + 1), *value)?;
                    }
                }
                for (j, value) in weights.torque.iter().enumerate() {
                    check_positive(&format!("controller.torque_weight[{}]", j + 1), *value)?;
                }
                check_non_negative("controller.modal_weight", weights.modal)?;
                check_non_negative("controller.modal_rate_weight", weights.modal_rate)?;
                if let Some(kg) = design_payload_kg {
                    check_non_negative("controller.design_payload_kg", *kg)?;
                }
            }
        }
        Ok(())
    }
}

/// The `[residual]` table: the window `[from, to]` (s) over which the residual vibration is
/// measured.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResidualWindow {
    /// Start of the window, s (≥ 0); `None`: the end of the move.
    pub from: Option<f64>,
    /// End of the window, s; `None`: the end of the run.
    pub to: Option<f64>,
}

impl ResidualWindow {
    /// Checks the numbers against the run's `duration`.
    ///
    /// # Errors
    /// [`SpecError::Invalid`] naming `residual.from` or `residual.to`.
    pub fn validate(&self, duration: f64) -> Result<(), SpecError> {
        if let Some(from) = self.from {
            check_non_negative("residual.from", from)?;
            if from >= duration {
                return Err(SpecError::invalid(
                    "residual.from",
                    format!("must be < duration ({duration} s)"),
                    format!("{from}"),
                ));
            }
        }
        if let Some(to) = self.to {
            check_positive("residual.to", to)?;
            if to > duration {
                return Err(SpecError::invalid(
                    "residual.to",
                    format!("must be <= duration ({duration} s)"),
                    format!("{to}"),
                ));
            }
            if let Some(from) = self.from {
                if to <= from {
                    return Err(SpecError::invalid(
                        "residual.to",
                        format!("must be > residual.from ({from} s)"),
                        format!("{to}"),
                    ));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cancel_by_count_is_the_lowest_modes_and_by_number_is_one_based() {
        let lowest = CancelledModes::Lowest(2).indices("shaper.cancel", 4);
        assert_eq!(lowest.unwrap(), vec![0, 1]);
        let chosen = CancelledModes::Numbers(vec![1, 3]).indices("shaper.cancel", 4);
        assert_eq!(chosen.unwrap(), vec![0, 2]);
        let beyond = CancelledModes::Numbers(vec![5]).indices("shaper.cancel", 4);
        assert_eq!(beyond.unwrap_err().field(), Some("shaper.cancel[1]"));
        let repeat = CancelledModes::Numbers(vec![2, 2]).indices("shaper.cancel", 4);
        assert_eq!(repeat.unwrap_err().field(), Some("shaper.cancel[2]"));
    }

    #[test]
    fn a_reference_trajectory_is_linear_between_samples_and_held_after() {
        let reference = Reference::Trajectory {
            times: vec![0.0, 1.0],
            theta: vec![[0.0, 0.0], [0.5, -1.0]],
        };
        assert_eq!(reference.at(0.5), ([0.25, -0.5], [0.5, -1.0]));
        assert_eq!(reference.at(2.0), ([0.5, -1.0], [0.0, 0.0]));
        assert_eq!(reference.end(), [0.5, -1.0]);
    }
}
