//! The time response against the geometrically exact finite-element reference of
//! `validate/reference/` (Exudyn, ANCF cable links, the same bodies, torques and Kelvin–Voigt
//! damping): its committed runs are read from CSV, and a run of the model is measured
//! against one by the largest differences of `θ1`, `θ2` and the tip deflections over windows
//! `[0, T]` that start at rest.
//!
//! The reference's `v_2` is link 2's tip displacement transverse to hub 2's frame; the
//! model's `v_2(l_2) = Σ φ_2j(l_2) q_2j` is the same quantity for the kinematics with a
//! rotation `E_1`, and differs from it by the factor `√(1 + v_1'(l_1)²)` for the paper's
//! first-order `E_1` (MODEL.md), about 2 % in the paper's run.

use crate::model::tip_deflections;
use crate::simulate::Trajectory;
use model_spec::ModalModel;

/// A run of the reference: samples at `time`, rad and m.
#[derive(Clone, Debug, PartialEq)]
pub struct ReferenceRun {
    /// Sample times, s, ascending from 0.
    pub time: Vec<f64>,
    /// `[θ1, θ2]`, rad.
    pub theta: Vec<[f64; 2]>,
    /// `[v1(l1), v2(l2)]`, m.
    pub tip_deflection: Vec<[f64; 2]>,
}

/// Why a reference file could not be read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ReferenceError {
    /// The header is not `t,theta1,theta2,v1,v2`.
    #[error("reference CSV: expected the header `t,theta1,theta2,v1,v2`, got `{0}`")]
    Header(String),
    /// A line does not hold five finite numbers.
    #[error("reference CSV line {line}: expected five finite numbers, got `{text}`")]
    Line {
        /// Line number, from 1.
        line: usize,
        /// The line.
        text: String,
    },
    /// No samples, or times that do not ascend.
    #[error("reference CSV: {0}")]
    Samples(&'static str),
}

/// The largest differences of a run from the reference over `[0, window_s]`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct WindowDistance {
    /// End of the window, s.
    pub window_s: f64,
    /// `max |Δθ1|`, `max |Δθ2|`, rad.
    pub theta_rad: [f64; 2],
    /// `max |Δv1|`, `max |Δv2|`, m.
    pub tip_deflection_m: [f64; 2],
}

impl ReferenceRun {
    /// Reads the reference's CSV: lines starting with `#` are comments (the run's settings),
    /// then the header `t,theta1,theta2,v1,v2` and one line per sample.
    ///
    /// # Errors
    /// [`ReferenceError`] naming the line that breaks the format.
    pub fn from_csv_str(text: &str) -> Result<ReferenceRun, ReferenceError> {
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, line)| !line.starts_with('#') && !line.trim().is_empty());
        match lines.next() {
            Some((_, header)) if header.trim() == "t,theta1,theta2,v1,v2" => {}
            Some((_, header)) => return Err(ReferenceError::Header(header.to_string())),
            None => return Err(ReferenceError::Samples("no header and no samples")),
        }
        let mut run = ReferenceRun {
            time: Vec::new(),
            theta: Vec::new(),
            tip_deflection: Vec::new(),
        };
        for (index, line) in lines {
            let values: Vec<f64> = line
                .split(',')
                .map(|field| field.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .ok()
                .filter(|values: &Vec<f64>| {
                    values.len() == 5 && values.iter().all(|v| v.is_finite())
                })
                .ok_or_else(|| ReferenceError::Line {
                    line: index + 1,
                    text: line.to_string(),
                })?;
            run.time.push(values[0]);
            run.theta.push([values[1], values[2]]);
            run.tip_deflection.push([values[3], values[4]]);
        }
        if run.time.is_empty() {
            return Err(ReferenceError::Samples("no samples"));
        }
        if run.time.windows(2).any(|pair| pair[1] <= pair[0]) {
            return Err(ReferenceError::Samples("the times do not ascend"));
        }
        Ok(run)
    }

    /// `trajectory`, a run of `model`, as a record of this kind: `θ1`, `θ2` and the tip
    /// deflections `v_i(l_i)` ([`tip_deflections`]) at every `stride`-th sample (a stride of
    /// 0 is taken as 1), so that runs at different steps and mode counts compare at common
    /// times.
    pub fn from_trajectory<const DOF: usize>(
        model: &ModalModel,
        trajectory: &Trajectory<DOF>,
        stride: usize,
    ) -> ReferenceRun {
        let samples = (0..trajectory.time.len()).step_by(stride.max(1));
        let mut run = ReferenceRun {
            time: Vec::with_capacity(samples.len()),
            theta: Vec::with_capacity(samples.len()),
            tip_deflection: Vec::with_capacity(samples.len()),
        };
        for sample in samples {
            let q = &trajectory.q[sample];
            run.time.push(trajectory.time[sample]);
            run.theta.push([q[0], q[1]]);
            run.tip_deflection.push(tip_deflections(model, q));
        }
        run
    }

    /// The largest differences of `trajectory` (a run of `model` sampled at the reference's
    /// times: the sample of the run nearest each reference time is compared, and both records
    /// must share their sample times to within a microsecond) over each window `[0, T]`.
    pub fn distance<const DOF: usize>(
        &self,
        model: &ModalModel,
        trajectory: &Trajectory<DOF>,
        windows_s: &[f64],
    ) -> Vec<WindowDistance> {
        self.distance_to(
            &ReferenceRun::from_trajectory(model, trajectory, 1),
            windows_s,
        )
    }

    /// The largest differences of `other` from this record over each window `[0, T]`, at
    /// this record's times that `other` also holds (to within a microsecond).
    pub fn distance_to(&self, other: &ReferenceRun, windows_s: &[f64]) -> Vec<WindowDistance> {
        windows_s
            .iter()
            .map(|&window_s| {
                let mut distance = WindowDistance {
                    window_s,
                    theta_rad: [0.0; 2],
                    tip_deflection_m: [0.0; 2],
                };
                for (k, &time) in self.time.iter().enumerate() {
                    if time > window_s + 1e-9 {
                        break;
                    }
                    let Some(sample) = nearest_sample(&other.time, time) else {
                        continue;
                    };
                    for i in 0..2 {
                        distance.theta_rad[i] = distance.theta_rad[i]
                            .max((other.theta[sample][i] - self.theta[k][i]).abs());
                        distance.tip_deflection_m[i] = distance.tip_deflection_m[i].max(
                            (other.tip_deflection[sample][i] - self.tip_deflection[k][i]).abs(),
                        );
                    }
                }
                distance
            })
            .collect()
    }
}

/// The index of the sample at `time` (within 1 µs) of ascending `times`, if there is one.
fn nearest_sample(times: &[f64], time: f64) -> Option<usize> {
    let index = times.partition_point(|&t| t < time - 1e-6);
    (index < times.len() && (times[index] - time).abs() <= 1e-6).then_some(index)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reference_csv_is_read_with_its_comments_and_bad_lines_are_named() {
        let run = ReferenceRun::from_csv_str("# {\"exudyn\": \"1.13.6\"}\nt,theta1,theta2,v1,v2\n0,0,0,0,0\n0.001,1e-6,2e-3,-4e-6,-3e-7\n")
            .expect("a valid file");
        assert_eq!(run.time, [0.0, 0.001]);
        assert_eq!(run.theta[1], [1e-6, 2e-3]);
        assert_eq!(run.tip_deflection[1], [-4e-6, -3e-7]);
        assert_eq!(
            ReferenceRun::from_csv_str("t,theta1,theta2,v1,v2\n0,0,0,0\n")
                .unwrap_err()
                .to_string(),
            "reference CSV line 2: expected five finite numbers, got `0,0,0,0`"
        );
        assert!(matches!(
            ReferenceRun::from_csv_str("time,a,b\n"),
            Err(ReferenceError::Header(_))
        ));
        assert!(matches!(
            ReferenceRun::from_csv_str("t,theta1,theta2,v1,v2\n0,0,0,0,0\n0,0,0,0,0\n"),
            Err(ReferenceError::Samples(_))
        ));
    }

    #[test]
    fn samples_are_matched_by_time() {
        let times = [0.0, 0.001, 0.002];
        assert_eq!(nearest_sample(&times, 0.001 + 1e-9), Some(1));
        assert_eq!(nearest_sample(&times, 0.0015), None);
        assert_eq!(nearest_sample(&times, 0.003), None);
    }
}
