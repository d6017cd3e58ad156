//! Motor torque inputs `τ(t) = [τ_1, τ_2]` (N m, `t` in s from the start of a run): the
//! paper's bang-bang profile, a step, zero, and a sampled record read from CSV `t,tau1,tau2`
//! with a zero-order hold (MODEL.md, "The paper's experiment").
//!
//! An experiment file names one in its `[torque]` table ([`crate::Experiment`]); the
//! simulation reads it at the start of each integration step (`validate::simulate::torque`).
//! Rules on the numbers are checked by [`Torque::validate`], whose errors name the field
//! (`torque.width`, `torque.amplitude[2]`, numbered from 1); a CSV record's errors name the
//! line ([`TorqueError`]).

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::spec::{check_finite, check_positive, SpecError};

/// A motor-torque input `τ(t)`, N m.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Torque {
    /// The paper's bang-bang profile: `+amplitude` for `0 ≤ t < width`, `−amplitude` for
    /// `width ≤ t < 2 width`, zero otherwise (also zero for `t < 0`).
    BangBang {
        /// Torque of `[motor 1, motor 2]` during the first (accelerating) half, N m.
        amplitude: [f64; 2],
        /// Duration of each half of the profile, s (> 0).
        width: f64,
    },
    /// A step: `amplitude` for `t ≥ 0`, zero before.
    Step {
        /// Torque of `[motor 1, motor 2]` after the step, N m.
        amplitude: [f64; 2],
    },
    /// No torque at any time (free response).
    Zero,
    /// A sampled record with a zero-order hold: `values[k]` holds on
    /// `times[k] ≤ t < times[k + 1]`; the last value holds after the last time; the torque is
    /// zero before the first time.
    Samples {
        /// Sample times, s, finite and strictly increasing, at least one.
        times: Vec<f64>,
        /// `[τ_1, τ_2]` at each sample time, N m, finite; as many as `times`.
        values: Vec<[f64; 2]>,
    },
}

/// Why a torque CSV record was rejected; lines are numbered from 1.
#[derive(Debug, thiserror::Error)]
pub enum TorqueError {
    /// The CSV file could not be read.
    #[error("cannot read the file: {0}")]
    Io(#[from] std::io::Error),
    /// A data line does not have the three fields `t,tau1,tau2`.
    #[error("line {line}: expected 3 fields `t,tau1,tau2`, found {found}")]
    FieldCount {
        /// Line number in the CSV text, from 1.
        line: usize,
        /// Number of comma-separated fields found.
        found: usize,
    },
    /// A field is not a number.
    #[error("line {line}: field `{field}` is not a number: `{text}`")]
    NotANumber {
        /// Line number in the CSV text, from 1.
        line: usize,
        /// Field name (`t`, `tau1` or `tau2`).
        field: &'static str,
        /// The offending text.
        text: String,
    },
    /// A field is NaN or infinite.
    #[error("line {line}: `{field}` must be finite, got {value}")]
    NotFinite {
        /// Line number in the CSV text, from 1.
        line: usize,
        /// Field name (`t`, `tau1` or `tau2`).
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A time does not exceed the one before it.
    #[error("line {line}: time {time} s does not exceed the previous time {previous} s")]
    TimesNotIncreasing {
        /// Line number in the CSV text, from 1.
        line: usize,
        /// The offending time, s.
        time: f64,
        /// The previous time, s.
        previous: f64,
    },
    /// The record holds no samples.
    #[error("no data (need at least one `t,tau1,tau2` line)")]
    Empty,
}

impl Torque {
    /// A sampled torque record, validated (see [`Torque::validate`]).
    ///
    /// # Errors
    /// [`SpecError::Invalid`] naming `torque.times[k]` or `torque.values[k][j]`.
    pub fn from_samples(times: Vec<f64>, values: Vec<[f64; 2]>) -> Result<Torque, SpecError> {
        let torque = Torque::Samples { times, values };
        torque.validate()?;
        Ok(torque)
    }

    /// Parses CSV text with lines `t,tau1,tau2` (s, N m, N m).
    ///
    /// Blank lines and lines starting with `#` are skipped. The first remaining line may be
    /// the header `t,tau1,tau2` (any field that does not parse as a number on the first line
    /// marks it as a header). Every number must be finite and the times strictly increasing.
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
                        line: line_number,
                        field: name,
                        value: *number,
                    });
                }
            }
            if let Some(&previous) = times.last() {
                if numbers[0] <= previous {
                    return Err(TorqueError::TimesNotIncreasing {
                        line: line_number,
                        time: numbers[0],
                        previous,
                    });
                }
            }
            times.push(numbers[0]);
            values.push([numbers[1], numbers[2]]);
        }
        if times.is_empty() {
            return Err(TorqueError::Empty);
        }
        Ok(Torque::Samples { times, values })
    }

    /// Reads and parses a CSV file `t,tau1,tau2`; see [`Torque::from_csv_str`].
    ///
    /// # Errors
    /// [`SpecError::TorqueSamples`] naming the file and the line.
    pub fn from_csv_path(path: &Path) -> Result<Torque, SpecError> {
        let in_file = |source: TorqueError| SpecError::TorqueSamples {
            path: path.to_path_buf(),
            source,
        };
        let text = std::fs::read_to_string(path).map_err(|error| in_file(error.into()))?;
        Torque::from_csv_str(&text).map_err(in_file)
    }

    /// Checks the numbers: finite amplitudes, a positive finite width, and for a sampled
    /// record at least one sample, as many values as times, all finite, times strictly
    /// increasing.
    ///
    /// # Errors
    /// [`SpecError::Invalid`] naming the first offending field, numbered from 1
    /// (`torque.amplitude[2]`, `torque.width`, `torque.times[3]`, `torque.values[3][1]`).
    pub fn validate(&self) -> Result<(), SpecError> {
        let check_amplitude = |amplitude: &[f64; 2]| {
            check_finite("torque.amplitude[1]", amplitude[0])?;
            check_finite("torque.amplitude[2]", amplitude[1])
        };
        match self {
            Torque::BangBang { amplitude, width } => {
                check_amplitude(amplitude)?;
                check_positive("torque.width", *width)
            }
            Torque::Step { amplitude } => check_amplitude(amplitude),
            Torque::Zero => Ok(()),
            Torque::Samples { times, values } => validate_samples(times, values),
        }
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

    /// The `kind` name used in experiment files.
    pub fn kind(&self) -> &'static str {
        match self {
            Torque::BangBang { .. } => "bang_bang",
            Torque::Step { .. } => "step",
            Torque::Zero => "zero",
            Torque::Samples { .. } => "samples",
        }
    }
}

/// The rules of a sampled record (see [`Torque::validate`]). A field's name is formatted only
/// when it breaks a rule, so that a valid record is checked without allocating (a run
/// validates its torque, and `validate/tests/simulate_allocations.rs` counts every allocation).
fn validate_samples(times: &[f64], values: &[[f64; 2]]) -> Result<(), SpecError> {
    if times.is_empty() {
        return Err(SpecError::invalid(
            "torque.times",
            "must list at least one sample",
            "an empty list",
        ));
    }
    if times.len() != values.len() {
        return Err(SpecError::invalid(
            "torque.values",
            format!("must have one entry per time ({})", times.len()),
            format!("{} entries", values.len()),
        ));
    }
    for (index, (&time, value)) in times.iter().zip(values).enumerate() {
        let number = index + 1;
        if !time.is_finite() {
            return check_finite(&format!("torque.times[{number}]"), time);
        }
        for (motor, &component) in value.iter().enumerate() {
            if !component.is_finite() {
                return check_finite(
                    &format!("torque.values[{number}][{}]", motor + 1),
                    component,
                );
            }
        }
        if index > 0 && time <= times[index - 1] {
            return Err(SpecError::invalid(
                format!("torque.times[{number}]"),
                format!("must exceed the previous time ({} s)", times[index - 1]),
                format!("{time}"),
            ));
        }
    }
    Ok(())
}

/// Where a `samples` profile's CSV file is: `path` as written, made relative to `directory`
/// (the experiment file's) if it is relative and a directory is known.
pub(crate) fn samples_path(path: &Path, directory: Option<&Path>) -> PathBuf {
    match directory {
        Some(directory) if path.is_relative() => directory.join(path),
        _ => path.to_path_buf(),
    }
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
        assert!(torque.validate().is_ok());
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
        assert_eq!(
            not_number.to_string(),
            "line 3: field `tau1` is not a number: `x`"
        );
        let infinite = Torque::from_csv_str("0,1,inf\n").unwrap_err();
        assert!(matches!(
            infinite,
            TorqueError::NotFinite {
                line: 1,
                field: "tau2",
                ..
            }
        ));
        let backwards = Torque::from_csv_str("0,1,1\n1,1,1\n1,2,2\n").unwrap_err();
        assert!(matches!(
            backwards,
            TorqueError::TimesNotIncreasing { line: 3, .. }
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
    fn a_missing_csv_file_is_an_error_naming_the_path() {
        let path = Path::new("/nonexistent/torque.csv");
        let error = Torque::from_csv_path(path).unwrap_err();
        assert!(matches!(
            error,
            SpecError::TorqueSamples {
                source: TorqueError::Io(_),
                ..
            }
        ));
        assert_eq!(error.field(), Some("torque.path"));
        assert!(
            error.to_string().contains("/nonexistent/torque.csv"),
            "{error}"
        );
    }

    #[test]
    fn invalid_numbers_are_rejected_naming_the_field_from_one() {
        assert!(paper_bang_bang().validate().is_ok());
        let message = |torque: Torque| torque.validate().unwrap_err().to_string();
        assert_eq!(
            message(Torque::BangBang {
                amplitude: [0.2, 0.2],
                width: 0.0,
            }),
            "torque.width: must be > 0, got 0"
        );
        assert_eq!(
            message(Torque::Step {
                amplitude: [f64::NAN, 0.0],
            }),
            "torque.amplitude[1]: must be a finite number, got NaN"
        );
        assert_eq!(
            message(Torque::Samples {
                times: vec![0.0, 1.0],
                values: vec![[0.0, 0.0]],
            }),
            "torque.values: must have one entry per time (2), got 1 entries"
        );
        assert_eq!(
            message(Torque::Samples {
                times: vec![0.0, 1.0],
                values: vec![[0.0, 0.0], [0.0, f64::INFINITY]],
            }),
            "torque.values[2][2]: must be a finite number, got inf"
        );
        assert_eq!(
            message(Torque::Samples {
                times: vec![0.0, 1.0, 1.0],
                values: vec![[0.0, 0.0]; 3],
            }),
            "torque.times[3]: must exceed the previous time (1 s), got 1"
        );
        assert_eq!(
            message(Torque::Samples {
                times: vec![],
                values: vec![],
            }),
            "torque.times: must list at least one sample, got an empty list"
        );
    }
}
