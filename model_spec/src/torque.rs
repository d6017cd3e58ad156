//! Motor torque inputs `τ(t) = [τ_1, …, τ_n]`, one per motor of an arm of `n` links (N m,
//! `t` in s from the start of a run): the paper's bang-bang profile, a step, zero, and a
//! sampled record read from CSV `t,tau1,…,taun` with a zero-order hold (MODEL.md, "The
//! paper's experiment").
//!
//! An experiment file names one in its `[torque]` table ([`crate::Experiment`]); the
//! simulation reads it at the start of each integration step (`validate::simulate::torque`).
//! Rules on the numbers are checked by [`Torque::validate`], whose errors name the field
//! (`torque.width`, `torque.amplitude[2]`, numbered from 1); a CSV record's errors name the
//! line ([`TorqueError`]).
//!
//! A torque holds one value per motor in a list, as a file writes it; a run reads it through
//! [`MotorTorque`], which [`Torque::for_motors`] returns once the list's length is checked
//! against the arm's motor count, so that the values a run reads are fixed-size arrays and
//! a torque for the wrong number of motors is an error naming the field, never a panic.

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
        /// Torque of `[motor 1, …, motor n]` during the first (accelerating) half, N m.
        amplitude: Vec<f64>,
        /// Duration of each half of the profile, s (> 0).
        width: f64,
    },
    /// A step: `amplitude` for `t ≥ 0`, zero before.
    Step {
        /// Torque of `[motor 1, …, motor n]` after the step, N m.
        amplitude: Vec<f64>,
    },
    /// No torque at any time (free response).
    Zero,
    /// A sampled record with a zero-order hold: `values[k]` holds on
    /// `times[k] ≤ t < times[k + 1]`; the last value holds after the last time; the torque is
    /// zero before the first time.
    Samples {
        /// Sample times, s, finite and strictly increasing, at least one.
        times: Vec<f64>,
        /// `[τ_1, …, τ_n]` at each sample time, N m, finite; as many as `times`, each with
        /// as many entries as the first.
        values: Vec<Vec<f64>>,
    },
}

/// Why a torque CSV record was rejected; lines are numbered from 1.
#[derive(Debug, thiserror::Error)]
pub enum TorqueError {
    /// The CSV file could not be read.
    #[error("cannot read the file: {0}")]
    Io(#[from] std::io::Error),
    /// A data line does not have the fields `t,tau1,…,taun` of the first line (at least
    /// two: a time and one motor).
    #[error("line {line}: expected {expected} fields `{}`, found {found}", csv_header(*.expected))]
    FieldCount {
        /// Line number in the CSV text, from 1.
        line: usize,
        /// Number of fields expected: the first line's, at least 2.
        expected: usize,
        /// Number of comma-separated fields found.
        found: usize,
    },
    /// A field is not a number.
    #[error("line {line}: field `{field}` is not a number: `{text}`")]
    NotANumber {
        /// Line number in the CSV text, from 1.
        line: usize,
        /// Field name (`t`, `tau1`, `tau2`, …).
        field: String,
        /// The offending text.
        text: String,
    },
    /// A field is NaN or infinite.
    #[error("line {line}: `{field}` must be finite, got {value}")]
    NotFinite {
        /// Line number in the CSV text, from 1.
        line: usize,
        /// Field name (`t`, `tau1`, `tau2`, …).
        field: String,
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
    #[error("no data (need at least one `t,tau1,…` line)")]
    Empty,
}

impl Torque {
    /// A sampled torque record, validated (see [`Torque::validate`]).
    ///
    /// # Errors
    /// [`SpecError::Invalid`] naming `torque.times[k]` or `torque.values[k][j]`.
    pub fn from_samples(times: Vec<f64>, values: Vec<Vec<f64>>) -> Result<Torque, SpecError> {
        let torque = Torque::Samples { times, values };
        torque.validate()?;
        Ok(torque)
    }

    /// Parses CSV text with lines `t,tau1,…,taun` (s, then N m per motor).
    ///
    /// Blank lines and lines starting with `#` are skipped. The first remaining line may be
    /// the header `t,tau1,…` (any field that does not parse as a number on the first line
    /// marks it as a header); it fixes the number of fields, at least two, that every line
    /// must have. Every number must be finite and the times strictly increasing.
    pub fn from_csv_str(text: &str) -> Result<Torque, TorqueError> {
        let mut times = Vec::new();
        let mut values = Vec::new();
        let mut expected = None;
        for (index, raw_line) in text.lines().enumerate() {
            let line_number = index + 1;
            let line = raw_line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            let first_content_line = expected.is_none();
            let count = *expected.get_or_insert(fields.len().max(2));
            if fields.len() != count {
                return Err(TorqueError::FieldCount {
                    line: line_number,
                    expected: count,
                    found: fields.len(),
                });
            }
            if first_content_line && fields.iter().any(|f| f.parse::<f64>().is_err()) {
                continue;
            }
            let mut numbers = Vec::with_capacity(count);
            for (position, text) in fields.iter().enumerate() {
                let name = || csv_field_name(position);
                let number = text.parse::<f64>().map_err(|_| TorqueError::NotANumber {
                    line: line_number,
                    field: name(),
                    text: (*text).to_string(),
                })?;
                if !number.is_finite() {
                    return Err(TorqueError::NotFinite {
                        line: line_number,
                        field: name(),
                        value: number,
                    });
                }
                numbers.push(number);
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
            numbers.remove(0);
            values.push(numbers);
        }
        if times.is_empty() {
            return Err(TorqueError::Empty);
        }
        Ok(Torque::Samples { times, values })
    }

    /// Reads and parses a CSV file `t,tau1,…,taun`; see [`Torque::from_csv_str`].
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

    /// The number of motors the torque drives (the length of its amplitude, or of its first
    /// sample), `None` for [`Torque::Zero`], which drives any number.
    pub fn motors(&self) -> Option<usize> {
        match self {
            Torque::BangBang { amplitude, .. } | Torque::Step { amplitude } => {
                Some(amplitude.len())
            }
            Torque::Zero => None,
            Torque::Samples { values, .. } => values.first().map(Vec::len),
        }
    }

    /// Checks the numbers: at least one motor, finite amplitudes, a positive finite width,
    /// and for a sampled record at least one sample, as many values as times, each with as
    /// many entries as the first, all finite, times strictly increasing.
    ///
    /// # Errors
    /// [`SpecError::Invalid`] naming the first offending field, numbered from 1
    /// (`torque.amplitude[2]`, `torque.width`, `torque.times[3]`, `torque.values[3][1]`).
    pub fn validate(&self) -> Result<(), SpecError> {
        let check_amplitude = |amplitude: &[f64]| {
            if amplitude.is_empty() {
                return Err(SpecError::invalid(
                    "torque.amplitude",
                    "must have one entry per motor",
                    "an empty list",
                ));
            }
            match amplitude.iter().position(|value| !value.is_finite()) {
                Some(motor) => check_finite(
                    &format!("torque.amplitude[{}]", motor + 1),
                    amplitude[motor],
                ),
                None => Ok(()),
            }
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

    /// The torque checked for an arm with `MOTORS` motors (one per link), ready to be read:
    /// [`Torque::validate`]'s rules, and one value per motor.
    ///
    /// # Errors
    /// [`Torque::validate`]'s, or [`SpecError::Count`] naming `torque.amplitude` or
    /// `torque.values` when the torque has another number of values
    /// (`torque.amplitude: 2 entries for 3 links; expected 3`, one motor per link).
    pub fn for_motors<const MOTORS: usize>(&self) -> Result<MotorTorque<'_, MOTORS>, SpecError> {
        self.validate()?;
        if let Some(motors) = self.motors() {
            if motors != MOTORS {
                let field = match self {
                    Torque::Samples { .. } => "torque.values",
                    _ => "torque.amplitude",
                };
                return Err(SpecError::Count {
                    field: field.to_string(),
                    found: motors,
                    links: MOTORS,
                    expected: MOTORS,
                });
            }
        }
        Ok(MotorTorque { torque: self })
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

/// A [`Torque`] checked for `MOTORS` motors ([`Torque::for_motors`]): what a run reads.
#[derive(Clone, Copy, Debug)]
pub struct MotorTorque<'a, const MOTORS: usize> {
    torque: &'a Torque,
}

impl<const MOTORS: usize> MotorTorque<'_, MOTORS> {
    /// The torque `[τ_1, …, τ_MOTORS]` at time `t` (s), N m, exactly as the variant defines
    /// it.
    pub fn at(&self, t: f64) -> [f64; MOTORS] {
        // Every list has `MOTORS` entries: `Torque::for_motors` checked them.
        let values = |list: &[f64]| std::array::from_fn(|motor| list[motor]);
        match self.torque {
            Torque::BangBang { amplitude, width } => {
                if t < 0.0 || t >= 2.0 * width {
                    [0.0; MOTORS]
                } else if t < *width {
                    values(amplitude)
                } else {
                    values(amplitude).map(|value: f64| -value)
                }
            }
            Torque::Step { amplitude } => {
                if t >= 0.0 {
                    values(amplitude)
                } else {
                    [0.0; MOTORS]
                }
            }
            Torque::Zero => [0.0; MOTORS],
            Torque::Samples {
                times,
                values: samples,
            } => {
                // Number of sample times ≤ t; the held sample is the last of them.
                let held = times.partition_point(|&sample_time| sample_time <= t);
                if held == 0 {
                    [0.0; MOTORS]
                } else {
                    values(&samples[held - 1])
                }
            }
        }
    }

    /// The torque input this reads.
    pub fn torque(&self) -> &Torque {
        self.torque
    }
}

/// The header `t,tau1,…` of a torque CSV with `fields` fields.
fn csv_header(fields: usize) -> String {
    (0..fields.max(2))
        .map(csv_field_name)
        .collect::<Vec<_>>()
        .join(",")
}

/// The name of field `position` (from 0) of a torque CSV line: `t`, `tau1`, `tau2`, ….
fn csv_field_name(position: usize) -> String {
    match position {
        0 => "t".to_string(),
        motor => format!("tau{motor}"),
    }
}

/// The rules of a sampled record (see [`Torque::validate`]). A field's name is formatted only
/// when it breaks a rule, so that a valid record is checked without allocating (a run
/// validates its torque, and `validate/tests/simulate_allocations.rs` counts every allocation).
fn validate_samples(times: &[f64], values: &[Vec<f64>]) -> Result<(), SpecError> {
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
    let motors = values[0].len();
    for (index, (&time, value)) in times.iter().zip(values).enumerate() {
        let number = index + 1;
        if !time.is_finite() {
            return check_finite(&format!("torque.times[{number}]"), time);
        }
        if value.len() != motors || motors == 0 {
            return Err(SpecError::invalid(
                format!("torque.values[{number}]"),
                format!("must have one entry per motor, as many as the first sample ({motors}, at least 1)"),
                format!("{} entries", value.len()),
            ));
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
            amplitude: vec![0.2, 0.2],
            width: 1.0,
        }
    }

    #[test]
    fn bang_bang_switches_sign_at_width_and_stops_at_twice_width() {
        let torque = paper_bang_bang();
        let read = torque.for_motors::<2>().expect("two motors");
        assert_eq!(read.at(-1e-12), [0.0, 0.0]);
        assert_eq!(read.at(0.0), [0.2, 0.2]);
        assert_eq!(read.at(0.999_999), [0.2, 0.2]);
        assert_eq!(read.at(1.0), [-0.2, -0.2]);
        assert_eq!(read.at(1.999_999), [-0.2, -0.2]);
        assert_eq!(read.at(2.0), [0.0, 0.0]);
        assert_eq!(read.at(4.0), [0.0, 0.0]);
    }

    #[test]
    fn step_is_zero_before_and_amplitude_after() {
        let torque = Torque::Step {
            amplitude: vec![0.5, -0.25],
        };
        let read = torque.for_motors::<2>().expect("two motors");
        assert_eq!(read.at(-0.1), [0.0, 0.0]);
        assert_eq!(read.at(0.0), [0.5, -0.25]);
        assert_eq!(read.at(100.0), [0.5, -0.25]);
        assert_eq!(
            Torque::Zero.for_motors::<2>().expect("any motors").at(3.0),
            [0.0, 0.0]
        );
    }

    #[test]
    fn samples_are_held_from_their_time_until_the_next() {
        let torque = Torque::from_samples(
            vec![0.0, 0.5, 1.0],
            vec![vec![1.0, 2.0], vec![3.0, 4.0], vec![0.0, 0.0]],
        )
        .expect("valid samples");
        let read = torque.for_motors::<2>().expect("two motors");
        assert_eq!(read.at(-0.01), [0.0, 0.0]);
        assert_eq!(read.at(0.0), [1.0, 2.0]);
        assert_eq!(read.at(0.499), [1.0, 2.0]);
        assert_eq!(read.at(0.5), [3.0, 4.0]);
        assert_eq!(read.at(0.75), [3.0, 4.0]);
        assert_eq!(read.at(1.0), [0.0, 0.0]);
        assert_eq!(read.at(7.0), [0.0, 0.0]);
    }

    #[test]
    fn csv_with_header_comments_and_blank_lines_parses() {
        let text = "# recorded torque\nt, tau1, tau2\n\n0.0,0.2,0.2\n1.0,-0.2,-0.2\n2.0,0,0\n";
        let torque = Torque::from_csv_str(text).expect("valid CSV");
        assert_eq!(
            torque,
            Torque::Samples {
                times: vec![0.0, 1.0, 2.0],
                values: vec![vec![0.2, 0.2], vec![-0.2, -0.2], vec![0.0, 0.0]],
            }
        );
        assert!(torque.validate().is_ok());
        let headerless = Torque::from_csv_str("0,1,2\n").expect("valid CSV");
        assert_eq!(
            headerless.for_motors::<2>().expect("two motors").at(0.0),
            [1.0, 2.0]
        );
    }

    #[test]
    fn csv_errors_name_the_line_and_field() {
        let message = |text: &str| Torque::from_csv_str(text).unwrap_err().to_string();
        assert_eq!(
            message("t,tau1,tau2\n0,1\n"),
            "line 2: expected 3 fields `t,tau1,tau2`, found 2"
        );
        assert_eq!(
            message("0.5\n"),
            "line 1: expected 2 fields `t,tau1`, found 1"
        );
        assert_eq!(
            message("t,tau1,tau2\n0,1,2\n1,x,2\n"),
            "line 3: field `tau1` is not a number: `x`"
        );
        assert_eq!(
            message("0,1,inf\n"),
            "line 1: `tau2` must be finite, got inf"
        );
        assert!(matches!(
            Torque::from_csv_str("0,1,1\n1,1,1\n1,2,2\n").unwrap_err(),
            TorqueError::TimesNotIncreasing { line: 3, .. }
        ));
        assert!(matches!(
            Torque::from_csv_str("t,tau1,tau2\n# nothing\n").unwrap_err(),
            TorqueError::Empty
        ));
        // A header is only accepted as the first content line.
        assert_eq!(
            message("0,1,1\nt,tau1,tau2\n"),
            "line 2: field `t` is not a number: `t`"
        );
    }

    #[test]
    fn a_csv_of_three_motors_is_read_for_three_and_refused_for_two() {
        let torque = Torque::from_csv_str("t,tau1,tau2,tau3\n0,1,2,3\n1,0,0,0\n").expect("CSV");
        assert_eq!(torque.motors(), Some(3));
        let read = torque.for_motors::<3>().expect("three motors");
        assert_eq!(read.at(0.5), [1.0, 2.0, 3.0]);
        assert_eq!(
            torque.for_motors::<2>().unwrap_err().to_string(),
            "torque.values: 3 entries for 2 links; expected 2"
        );
        let step = Torque::Step {
            amplitude: vec![0.1],
        };
        assert_eq!(step.for_motors::<1>().expect("one motor").at(0.0), [0.1]);
        assert_eq!(
            step.for_motors::<3>().unwrap_err().to_string(),
            "torque.amplitude: 1 entry for 3 links; expected 3"
        );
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
                amplitude: vec![0.2, 0.2],
                width: 0.0,
            }),
            "torque.width: must be > 0, got 0"
        );
        assert_eq!(
            message(Torque::Step {
                amplitude: vec![f64::NAN, 0.0],
            }),
            "torque.amplitude[1]: must be a finite number, got NaN"
        );
        assert_eq!(
            message(Torque::Samples {
                times: vec![0.0, 1.0],
                values: vec![vec![0.0, 0.0]],
            }),
            "torque.values: must have one entry per time (2), got 1 entries"
        );
        assert_eq!(
            message(Torque::Samples {
                times: vec![0.0, 1.0],
                values: vec![vec![0.0, 0.0], vec![0.0, f64::INFINITY]],
            }),
            "torque.values[2][2]: must be a finite number, got inf"
        );
        assert_eq!(
            message(Torque::Samples {
                times: vec![0.0, 1.0, 1.0],
                values: vec![vec![0.0, 0.0]; 3],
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
        assert_eq!(
            message(Torque::Samples {
                times: vec![0.0, 1.0],
                values: vec![vec![0.0, 0.0], vec![0.0]],
            }),
            "torque.values[2]: must have one entry per motor, as many as the first sample (2, \
             at least 1), got 1 entries"
        );
        assert_eq!(
            message(Torque::Step { amplitude: vec![] }),
            "torque.amplitude: must have one entry per motor, got an empty list"
        );
    }
}
