//! Motor torque inputs `τ(t) = [τ_1, τ_2]` (N m) for the simulation: the paper's bang-bang
//! profile, a step, zero, and sampled CSV records, each read with a zero-order hold.
//!
//! The simulation samples the torque at the start of each integration step and holds it
//! over the step (MODEL.md, "The paper's experiment"); [`Torque::held_over_step`] is that
//! sample. Experiment files' `model_spec::TorqueProfile` converts with `Torque::try_from`.

use std::path::{Path, PathBuf};

/// Fraction of a step by which [`Torque::held_over_step`] looks past the step start.
///
/// Why: step start times are computed as `k · h` in floating point, and `k · h` can land one
/// ulp below a switching instant that it equals in exact arithmetic (e.g. a bang-bang edge at
/// `w = k h`). Without this offset the old value would be held for a whole extra step. The
/// offset is far below any step and any sensible switching time resolution, so it moves no
/// edge that is really inside a step.
pub const SWITCH_TOLERANCE: f64 = 1e-9;

/// A motor-torque input `τ(t)`, N m, `t` in s from the start of the run.
#[derive(Clone, Debug, PartialEq)]
pub enum Torque {
    /// The paper's bang-bang profile: `+amplitude` for `0 ≤ t < width`, `−amplitude` for
    /// `width ≤ t < 2 width`, zero otherwise (also zero for `t < 0`).
    BangBang {
        /// Torque level of each motor during the first (accelerating) half, N m.
        amplitude: [f64; 2],
        /// Duration of each half of the profile, s (> 0).
        width: f64,
    },
    /// A step: `amplitude` for `t ≥ 0`, zero before.
    Step {
        /// Torque of each motor after the step, N m.
        amplitude: [f64; 2],
    },
    /// No torque at any time.
    Zero,
    /// A sampled record with a zero-order hold: `values[k]` holds on
    /// `times[k] ≤ t < times[k + 1]`; the last value holds after the last time; the torque is
    /// zero before the first time.
    Samples {
        /// Sample times, s, finite and strictly increasing, at least one.
        times: Vec<f64>,
        /// `[τ_1, τ_2]` at each sample time, N m, finite; same length as `times`.
        values: Vec<[f64; 2]>,
    },
}

/// Why a torque definition or a torque CSV file was rejected.
#[derive(Debug, thiserror::Error)]
pub enum TorqueError {
    /// The CSV file could not be read.
    #[error("cannot read torque file {path}: {source}")]
    Io {
        /// The file that failed.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// A CSV data line does not have the three fields `t,tau1,tau2`.
    #[error("torque CSV line {line}: expected 3 fields `t,tau1,tau2`, found {found}")]
    FieldCount {
        /// 1-based line number in the CSV text.
        line: usize,
        /// Number of comma-separated fields found.
        found: usize,
    },
    /// A CSV field is not a number.
    #[error("torque CSV line {line}: field `{field}` is not a number: `{text}`")]
    NotANumber {
        /// 1-based line number in the CSV text.
        line: usize,
        /// Field name (`t`, `tau1` or `tau2`).
        field: &'static str,
        /// The offending text.
        text: String,
    },
    /// A CSV field or a profile parameter is NaN or infinite.
    #[error("torque {location}: `{field}` must be finite, got {value}")]
    NotFinite {
        /// Where: `CSV line N` or `profile`.
        location: String,
        /// Field name.
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// Sample times do not strictly increase.
    #[error("torque samples: time {time} s at sample {index} does not exceed the previous time {previous} s")]
    TimesNotIncreasing {
        /// 0-based sample index of the offending time.
        index: usize,
        /// The offending time, s.
        time: f64,
        /// The previous time, s.
        previous: f64,
    },
    /// A sampled record holds no samples.
    #[error("torque samples: no data (need at least one `t,tau1,tau2` line)")]
    Empty,
    /// `times` and `values` have different lengths.
    #[error("torque samples: {times} times but {values} values")]
    LengthMismatch {
        /// Length of `times`.
        times: usize,
        /// Length of `values`.
        values: usize,
    },
    /// The bang-bang width is not positive.
    #[error("bang-bang torque: `width` must be positive, got {0} s")]
    NonPositiveWidth(f64),
}

impl Torque {
    /// Check the parameters: finite amplitudes, positive finite width, valid samples.
    pub fn validate(&self) -> Result<(), TorqueError> {
        let profile = || "profile".to_string();
        match self {
            Torque::BangBang { amplitude, width } => {
                check_finite_pair(amplitude, profile)?;
                if !width.is_finite() {
                    return Err(TorqueError::NotFinite {
                        location: profile(),
                        field: "width",
                        value: *width,
                    });
                }
                if *width <= 0.0 {
                    return Err(TorqueError::NonPositiveWidth(*width));
                }
                Ok(())
            }
            Torque::Step { amplitude } => check_finite_pair(amplitude, profile),
            Torque::Zero => Ok(()),
            Torque::Samples { times, values } => validate_samples(times, values),
        }
    }

    /// A sampled torque record, validated.
    pub fn from_samples(times: Vec<f64>, values: Vec<[f64; 2]>) -> Result<Torque, TorqueError> {
        validate_samples(&times, &values)?;
        Ok(Torque::Samples { times, values })
    }

    /// Parse CSV text with lines `t,tau1,tau2` (s, N m, N m).
    ///
    /// Blank lines and lines starting with `#` are skipped. The first remaining line may be
    /// the header `t,tau1,tau2` (any field that does not parse as a number on the first line
    /// marks it as a header). Times must strictly increase.
    pub fn from_csv_str(text: &str) -> Result<Torque, TorqueError> {
        const FIELDS: [&str; 3] = ["t", "tau1", "tau2"];
        let mut times = Vec::new();
        let mut values = Vec::new();
        let mut first_content_line = true;
        for (index, raw_line) in text.lines().enumerate() {
            let line_number = index + 1;
            let line = raw_line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            if fields.len() != 3 {
                return Err(TorqueError::FieldCount {
                    line: line_number,
                    found: fields.len(),
                });
            }
            let is_header = first_content_line && fields.iter().any(|f| f.parse::<f64>().is_err());
            first_content_line = false;
            if is_header {
                continue;
            }
            let mut numbers = [0.0; 3];
            for ((number, text), name) in numbers.iter_mut().zip(&fields).zip(FIELDS) {
                *number = text.parse::<f64>().map_err(|_| TorqueError::NotANumber {
                    line: line_number,
                    field: name,
                    text: (*text).to_string(),
                })?;
                if !number.is_finite() {
                    return Err(TorqueError::NotFinite {
                        location: format!("CSV line {line_number}"),
                        field: name,
                        value: *number,
                    });
                }
            }
            if let Some(&previous) = times.last() {
                if numbers[0] <= previous {
                    return Err(TorqueError::TimesNotIncreasing {
                        index: times.len(),
                        time: numbers[0],
                        previous,
                    });
                }
            }
            times.push(numbers[0]);
            values.push([numbers[1], numbers[2]]);
        }
        Torque::from_samples(times, values)
    }

    /// Read and parse a CSV file `t,tau1,tau2`; see [`Torque::from_csv_str`].
    pub fn from_csv_path(path: &Path) -> Result<Torque, TorqueError> {
        let text = std::fs::read_to_string(path).map_err(|source| TorqueError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Torque::from_csv_str(&text)
    }

    /// The torque `[τ_1, τ_2]` at time `t` (s), N m, exactly as the variant defines it.
    pub fn at(&self, t: f64) -> [f64; 2] {
        match self {
            Torque::BangBang { amplitude, width } => {
                if t < 0.0 || t >= 2.0 * width {
                    [0.0; 2]
                } else if t < *width {
                    *amplitude
                } else {
                    [-amplitude[0], -amplitude[1]]
                }
            }
            Torque::Step { amplitude } => {
                if t >= 0.0 {
                    *amplitude
                } else {
                    [0.0; 2]
                }
            }
            Torque::Zero => [0.0; 2],
            Torque::Samples { times, values } => {
                // Number of sample times ≤ t; the held sample is the last of them.
                let held = times.partition_point(|&sample_time| sample_time <= t);
                if held == 0 {
                    [0.0; 2]
                } else {
                    values[held - 1]
                }
            }
        }
    }

    /// The torque held over the integration step `[t_start, t_start + step)`: the value at
    /// the step start, where a switching instant within [`SWITCH_TOLERANCE`]` · step` after
    /// the start counts as at the start (see there for why).
    pub fn held_over_step(&self, t_start: f64, step: f64) -> [f64; 2] {
        self.at(t_start + SWITCH_TOLERANCE * step)
    }
}

/// The experiment file's torque profile as a runtime torque; a `samples` profile reads its
/// CSV file (the path as given: [`model_spec::Experiment::from_path`] has already made a
/// relative path relative to the experiment file).
impl TryFrom<&model_spec::TorqueProfile> for Torque {
    type Error = TorqueError;

    fn try_from(profile: &model_spec::TorqueProfile) -> Result<Torque, TorqueError> {
        use model_spec::TorqueProfile;
        let torque = match profile {
            TorqueProfile::BangBang { amplitude, width } => Torque::BangBang {
                amplitude: *amplitude,
                width: *width,
            },
            TorqueProfile::Step { amplitude } => Torque::Step {
                amplitude: *amplitude,
            },
            TorqueProfile::Zero => Torque::Zero,
            TorqueProfile::Samples { path } => Torque::from_csv_path(path)?,
        };
        torque.validate()?;
        Ok(torque)
    }
}

fn check_finite_pair(
    amplitude: &[f64; 2],
    location: impl Fn() -> String,
) -> Result<(), TorqueError> {
    for (value, field) in amplitude.iter().zip(["amplitude[0]", "amplitude[1]"]) {
        if !value.is_finite() {
            return Err(TorqueError::NotFinite {
                location: location(),
                field,
                value: *value,
            });
        }
    }
    Ok(())
}

fn validate_samples(times: &[f64], values: &[[f64; 2]]) -> Result<(), TorqueError> {
    if times.len() != values.len() {
        return Err(TorqueError::LengthMismatch {
            times: times.len(),
            values: values.len(),
        });
    }
    if times.is_empty() {
        return Err(TorqueError::Empty);
    }
    for (index, (&time, value)) in times.iter().zip(values).enumerate() {
        let location = || format!("sample {index}");
        if !time.is_finite() {
            return Err(TorqueError::NotFinite {
                location: location(),
                field: "t",
                value: time,
            });
        }
        for (component, field) in value.iter().zip(["tau1", "tau2"]) {
            if !component.is_finite() {
                return Err(TorqueError::NotFinite {
                    location: location(),
                    field,
                    value: *component,
                });
            }
        }
        if index > 0 && time <= times[index - 1] {
            return Err(TorqueError::TimesNotIncreasing {
                index,
                time,
                previous: times[index - 1],
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_bang_bang() -> Torque {
        Torque::BangBang {
            amplitude: [0.2, 0.2],
            width: 1.0,
        }
    }

    #[test]
    fn bang_bang_switches_sign_at_width_and_stops_at_twice_width() {
        let torque = paper_bang_bang();
        assert_eq!(torque.at(-1e-12), [0.0, 0.0]);
        assert_eq!(torque.at(0.0), [0.2, 0.2]);
        assert_eq!(torque.at(0.999_999), [0.2, 0.2]);
        assert_eq!(torque.at(1.0), [-0.2, -0.2]);
        assert_eq!(torque.at(1.999_999), [-0.2, -0.2]);
        assert_eq!(torque.at(2.0), [0.0, 0.0]);
        assert_eq!(torque.at(4.0), [0.0, 0.0]);
    }

    #[test]
    fn held_torque_is_not_shifted_by_round_off_in_step_start_times() {
        // h = 0.3 is stored slightly below 3/10, so the step start k·h can round to one ulp
        // below the correctly rounded edge time 3k/10. For those k the held value must be
        // the one after the edge, although `at(k·h)` (exact semantics) still gives the one
        // before it.
        let step = 0.3;
        let mut checked = 0;
        for k in 1..200_u32 {
            let start = f64::from(k) * step;
            let edge = f64::from(3 * k) / 10.0;
            if start < edge {
                let torque = Torque::BangBang {
                    amplitude: [1.0, -1.0],
                    width: edge,
                };
                assert_eq!(torque.at(start), [1.0, -1.0], "k = {k}: at() is exact");
                assert_eq!(
                    torque.held_over_step(start, step),
                    [-1.0, 1.0],
                    "k = {k}: the edge at k·h holds over the step starting there"
                );
                checked += 1;
            }
        }
        assert!(checked > 0, "no round-off case found to exercise");
    }

    #[test]
    fn step_is_zero_before_and_amplitude_after() {
        let torque = Torque::Step {
            amplitude: [0.5, -0.25],
        };
        assert_eq!(torque.at(-0.1), [0.0, 0.0]);
        assert_eq!(torque.at(0.0), [0.5, -0.25]);
        assert_eq!(torque.at(100.0), [0.5, -0.25]);
        assert_eq!(Torque::Zero.at(3.0), [0.0, 0.0]);
    }

    #[test]
    fn samples_are_held_from_their_time_until_the_next() {
        let torque = Torque::from_samples(
            vec![0.0, 0.5, 1.0],
            vec![[1.0, 2.0], [3.0, 4.0], [0.0, 0.0]],
        )
        .expect("valid samples");
        assert_eq!(torque.at(-0.01), [0.0, 0.0]);
        assert_eq!(torque.at(0.0), [1.0, 2.0]);
        assert_eq!(torque.at(0.499), [1.0, 2.0]);
        assert_eq!(torque.at(0.5), [3.0, 4.0]);
        assert_eq!(torque.at(0.75), [3.0, 4.0]);
        assert_eq!(torque.at(1.0), [0.0, 0.0]);
        assert_eq!(torque.at(7.0), [0.0, 0.0]);
    }

    #[test]
    fn csv_with_header_comments_and_blank_lines_parses() {
        let text = "# recorded torque\nt, tau1, tau2\n\n0.0,0.2,0.2\n1.0,-0.2,-0.2\n2.0,0,0\n";
        let torque = Torque::from_csv_str(text).expect("valid CSV");
        assert_eq!(
            torque,
            Torque::Samples {
                times: vec![0.0, 1.0, 2.0],
                values: vec![[0.2, 0.2], [-0.2, -0.2], [0.0, 0.0]],
            }
        );
        let headerless = Torque::from_csv_str("0,1,2\n").expect("valid CSV");
        assert_eq!(headerless.at(0.0), [1.0, 2.0]);
    }

    #[test]
    fn csv_errors_name_the_line_and_field() {
        let wrong_count = Torque::from_csv_str("t,tau1,tau2\n0,1\n").unwrap_err();
        assert!(matches!(
            wrong_count,
            TorqueError::FieldCount { line: 2, found: 2 }
        ));
        let not_number = Torque::from_csv_str("t,tau1,tau2\n0,1,2\n1,x,2\n").unwrap_err();
        assert!(matches!(
            not_number,
            TorqueError::NotANumber {
                line: 3,
                field: "tau1",
                ..
            }
        ));
        assert!(not_number.to_string().contains("line 3"));
        let infinite = Torque::from_csv_str("0,1,inf\n").unwrap_err();
        assert!(matches!(
            infinite,
            TorqueError::NotFinite { field: "tau2", .. }
        ));
        let backwards = Torque::from_csv_str("0,1,1\n1,1,1\n1,2,2\n").unwrap_err();
        assert!(matches!(
            backwards,
            TorqueError::TimesNotIncreasing { index: 2, .. }
        ));
        assert!(matches!(
            Torque::from_csv_str("t,tau1,tau2\n# nothing\n").unwrap_err(),
            TorqueError::Empty
        ));
        // A header is only accepted as the first content line.
        assert!(matches!(
            Torque::from_csv_str("0,1,1\nt,tau1,tau2\n").unwrap_err(),
            TorqueError::NotANumber {
                line: 2,
                field: "t",
                ..
            }
        ));
    }

    #[test]
    fn missing_csv_file_error_names_the_path() {
        let path = Path::new("/nonexistent/torque.csv");
        let error = Torque::from_csv_path(path).unwrap_err();
        assert!(matches!(error, TorqueError::Io { .. }));
        assert!(error.to_string().contains("/nonexistent/torque.csv"));
    }

    #[test]
    fn invalid_profiles_are_rejected_by_validate() {
        assert!(paper_bang_bang().validate().is_ok());
        let zero_width = Torque::BangBang {
            amplitude: [0.2, 0.2],
            width: 0.0,
        };
        assert!(matches!(
            zero_width.validate(),
            Err(TorqueError::NonPositiveWidth(_))
        ));
        let nan_amplitude = Torque::Step {
            amplitude: [f64::NAN, 0.0],
        };
        assert!(matches!(
            nan_amplitude.validate(),
            Err(TorqueError::NotFinite {
                field: "amplitude[0]",
                ..
            })
        ));
        let mismatched = Torque::Samples {
            times: vec![0.0, 1.0],
            values: vec![[0.0, 0.0]],
        };
        assert!(matches!(
            mismatched.validate(),
            Err(TorqueError::LengthMismatch {
                times: 2,
                values: 1
            })
        ));
    }

    #[test]
    fn experiment_profiles_map_to_torques_that_agree_with_model_spec() {
        use model_spec::TorqueProfile;
        let profiles = [
            TorqueProfile::BangBang {
                amplitude: [0.2, -0.1],
                width: 1.0,
            },
            TorqueProfile::Step {
                amplitude: [0.5, 0.25],
            },
            TorqueProfile::Zero,
        ];
        for profile in &profiles {
            let torque = Torque::try_from(profile).expect("valid profile");
            for k in -10..400 {
                let t = f64::from(k) * 0.01;
                assert_eq!(
                    Some(torque.at(t)),
                    profile.analytic_torque(t),
                    "{} at t = {t}",
                    profile.kind()
                );
            }
        }
        let invalid = TorqueProfile::BangBang {
            amplitude: [0.2, 0.2],
            width: 0.0,
        };
        assert!(matches!(
            Torque::try_from(&invalid),
            Err(TorqueError::NonPositiveWidth(_))
        ));
    }

    #[test]
    fn samples_profile_reads_its_csv_file() {
        let path = std::env::temp_dir().join(format!(
            "validate-torque-adapter-{}.csv",
            std::process::id()
        ));
        std::fs::write(&path, "t,tau1,tau2\n0,0.2,0.2\n1,-0.2,-0.2\n2,0,0\n").expect("write CSV");
        let profile = model_spec::TorqueProfile::Samples { path: path.clone() };
        let torque = Torque::try_from(&profile);
        std::fs::remove_file(&path).expect("remove CSV");
        let torque = torque.expect("valid CSV");
        assert_eq!(torque.at(0.5), [0.2, 0.2]);
        assert_eq!(torque.at(1.5), [-0.2, -0.2]);
        let missing = model_spec::TorqueProfile::Samples {
            path: path.with_extension("missing"),
        };
        assert!(matches!(
            Torque::try_from(&missing),
            Err(TorqueError::Io { .. })
        ));
    }
}
