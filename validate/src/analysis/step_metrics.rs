//! Step-response metrics of Table II as MATLAB's `stepinfo` defines them (MODEL.md): with
//! `y_f` the final sample, rise time from 10 % to 90 % of `y_f`, settling time the last time
//! `|y − y_f| > 2 % |y_f|`, overshoot `100 (max(y / y_f) − 1)` %, with every crossing
//! interpolated linearly between samples.
//!
//! Working on `s = y / y_f` makes the definitions sign-independent, so a response that
//! settles at a negative value is handled like a positive one.

/// Thresholds of the metrics, as fractions of the final value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepMetricsOptions {
    /// Lower rise-time level, fraction of `y_f` (MATLAB: 0.1).
    pub rise_low: f64,
    /// Upper rise-time level, fraction of `y_f` (MATLAB: 0.9).
    pub rise_high: f64,
    /// Settling band half-width, fraction of `|y_f|` (MATLAB: 0.02).
    pub settling_band: f64,
}

impl Default for StepMetricsOptions {
    /// MATLAB's `stepinfo` thresholds: 10 %–90 % rise, 2 % settling band.
    fn default() -> Self {
        StepMetricsOptions {
            rise_low: 0.1,
            rise_high: 0.9,
            settling_band: 0.02,
        }
    }
}

/// The metrics of one response. Times are measured from the first sample time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepMetrics {
    /// `y_f`, the last sample (same unit as `y`, rad for joint angles).
    pub final_value: f64,
    /// Time to go from `rise_low · y_f` to `rise_high · y_f` (first crossings), s.
    pub rise_time: f64,
    /// Last time `|y − y_f| > settling_band · |y_f|`, from the first sample time, s
    /// (0 if the response never leaves the band).
    pub settling_time: f64,
    /// `100 (max(y / y_f) − 1)`, % (≥ 0 because the last sample itself gives 1).
    pub overshoot_percent: f64,
    /// `y` at the sample where `y / y_f` is largest (same unit as `y`).
    pub peak_value: f64,
    /// Time of that sample, from the first sample time, s.
    pub peak_time: f64,
}

/// Why step metrics could not be computed.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum StepMetricsError {
    /// No samples.
    #[error("step metrics: the record is empty")]
    Empty,
    /// Time and value vectors differ in length.
    #[error("step metrics: {times} times but {values} values")]
    LengthMismatch {
        /// Number of time samples.
        times: usize,
        /// Number of values.
        values: usize,
    },
    /// The final value is zero, so the relative metrics are undefined.
    #[error(
        "step metrics: the final value is zero, so rise, settling and overshoot are undefined"
    )]
    ZeroFinalValue,
    /// A time or value is NaN or infinite.
    #[error("step metrics: {what} at sample {} is not finite ({value})", .index + 1)]
    NotFinite {
        /// `time` or `value`.
        what: &'static str,
        /// Sample index, from 0 (the message numbers samples from 1).
        index: usize,
        /// The offending number.
        value: f64,
    },
    /// Times do not strictly increase.
    #[error(
        "step metrics: time {time} at sample {} does not exceed the previous time",
        .index + 1
    )]
    TimesNotIncreasing {
        /// Sample index, from 0 (the message numbers samples from 1).
        index: usize,
        /// The offending time.
        time: f64,
    },
    /// A threshold is outside its range (`0 < rise_low < rise_high ≤ 1`, `settling_band > 0`).
    #[error("step metrics: invalid option {field} = {value}")]
    InvalidOption {
        /// The option name.
        field: &'static str,
        /// Its value.
        value: f64,
    },
}

/// [`step_metrics_with`] with MATLAB's default thresholds.
pub fn step_metrics(time: &[f64], y: &[f64]) -> Result<StepMetrics, StepMetricsError> {
    step_metrics_with(time, y, &StepMetricsOptions::default())
}

/// Rise time, settling time and overshoot of the record `y(time)` (see the module doc).
pub fn step_metrics_with(
    time: &[f64],
    y: &[f64],
    options: &StepMetricsOptions,
) -> Result<StepMetrics, StepMetricsError> {
    validate(time, y, options)?;
    let final_value = y[y.len() - 1];
    if final_value == 0.0 {
        return Err(StepMetricsError::ZeroFinalValue);
    }
    let start = time[0];
    let normalised = |k: usize| y[k] / final_value;

    let rise_start = first_crossing(time, &normalised, options.rise_low);
    let rise_end = first_crossing(time, &normalised, options.rise_high);

    // Settling: the last sample outside the band, then the interpolated exit from it. The
    // last sample has zero error, so a sample outside the band always has a successor.
    let band = options.settling_band;
    let error = |k: usize| normalised(k) - 1.0;
    let settling_time = match (0..y.len()).rev().find(|&k| error(k).abs() > band) {
        None => 0.0,
        Some(k) => {
            let boundary = band.copysign(error(k));
            interpolate_time(time, k, error(k), error(k + 1), boundary) - start
        }
    };

    let (peak_index, peak_ratio) =
        (0..y.len())
            .map(|k| (k, normalised(k)))
            .fold((0, f64::NEG_INFINITY), |best, candidate| {
                if candidate.1 > best.1 {
                    candidate
                } else {
                    best
                }
            });

    Ok(StepMetrics {
        final_value,
        rise_time: rise_end - rise_start,
        settling_time,
        overshoot_percent: 100.0 * (peak_ratio - 1.0),
        peak_value: y[peak_index],
        peak_time: time[peak_index] - start,
    })
}

fn validate(time: &[f64], y: &[f64], options: &StepMetricsOptions) -> Result<(), StepMetricsError> {
    if time.len() != y.len() {
        return Err(StepMetricsError::LengthMismatch {
            times: time.len(),
            values: y.len(),
        });
    }
    if y.is_empty() {
        return Err(StepMetricsError::Empty);
    }
    for (index, (&t, &value)) in time.iter().zip(y).enumerate() {
        for (what, number) in [("time", t), ("value", value)] {
            if !number.is_finite() {
                return Err(StepMetricsError::NotFinite {
                    what,
                    index,
                    value: number,
                });
            }
        }
        if index > 0 && t <= time[index - 1] {
            return Err(StepMetricsError::TimesNotIncreasing { index, time: t });
        }
    }
    let StepMetricsOptions {
        rise_low,
        rise_high,
        settling_band,
    } = *options;
    if !(rise_low > 0.0 && rise_low < 1.0) {
        return Err(StepMetricsError::InvalidOption {
            field: "rise_low",
            value: rise_low,
        });
    }
    if !(rise_high > rise_low && rise_high <= 1.0) {
        return Err(StepMetricsError::InvalidOption {
            field: "rise_high",
            value: rise_high,
        });
    }
    if !(settling_band > 0.0 && settling_band.is_finite()) {
        return Err(StepMetricsError::InvalidOption {
            field: "settling_band",
            value: settling_band,
        });
    }
    Ok(())
}

/// First time the normalised response reaches `level` (`level ≤ 1`, so the last sample, at
/// 1, always qualifies), interpolated between the samples around the crossing; the first
/// sample time if the response starts at or above the level.
fn first_crossing(time: &[f64], normalised: &impl Fn(usize) -> f64, level: f64) -> f64 {
    let n = time.len();
    let k = (0..n).find(|&k| normalised(k) >= level).unwrap_or(n - 1);
    if k == 0 {
        time[0]
    } else {
        interpolate_time(time, k - 1, normalised(k - 1), normalised(k), level)
    }
}

/// Time where the straight line through `(time[k], a)` and `(time[k+1], b)` takes `value`.
fn interpolate_time(time: &[f64], k: usize, a: f64, b: f64, value: f64) -> f64 {
    time[k] + (time[k + 1] - time[k]) * (value - a) / (b - a)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sampled(duration: f64, interval: f64, signal: impl Fn(f64) -> f64) -> (Vec<f64>, Vec<f64>) {
        let n = (duration / interval).round() as usize;
        let time: Vec<f64> = (0..=n).map(|k| k as f64 * interval).collect();
        let values = time.iter().map(|&t| signal(t)).collect();
        (time, values)
    }

    #[test]
    fn ramp_rises_in_eighty_percent_of_its_duration() {
        // y = t on [0, 2]: y_f = 2, 10 % at t = 0.2, 90 % at t = 1.8; linear interpolation
        // of a linear signal is exact. Settling: |t − 2| > 0.04 until t = 1.96.
        let (time, y) = sampled(2.0, 0.03, |t| t.min(2.0));
        let metrics = step_metrics(&time, &y).expect("metrics");
        assert_eq!(metrics.final_value, 2.0);
        assert!((metrics.rise_time - 1.6).abs() < 1e-12, "{metrics:?}");
        assert!((metrics.settling_time - 1.96).abs() < 1e-12, "{metrics:?}");
        assert!(metrics.overshoot_percent.abs() < 1e-12);
    }

    #[test]
    fn first_order_lag_rises_in_tau_ln9_and_settles_in_tau_ln50() {
        let tau = 0.7;
        let interval = 1e-3;
        // 30 τ: the final sample equals 1 to e^{−30} ≈ 1e-13.
        let (time, y) = sampled(30.0 * tau, interval, |t| 1.0 - (-t / tau).exp());
        let metrics = step_metrics(&time, &y).expect("metrics");
        // Linear interpolation of e^{−t/τ} errs by at most Δt² /(8τ) in time.
        let interpolation_error = interval * interval / (8.0 * tau);
        assert!(
            (metrics.rise_time - tau * 9.0_f64.ln()).abs() < 2.0 * interpolation_error,
            "{metrics:?}"
        );
        assert!(
            (metrics.settling_time - tau * 50.0_f64.ln()).abs() < interpolation_error,
            "{metrics:?}"
        );
        assert!(metrics.overshoot_percent.abs() < 1e-10);
    }

    #[test]
    fn underdamped_second_order_overshoot_is_exp_of_minus_pi_zeta_over_root() {
        let zeta: f64 = 0.3;
        let omega_n = std::f64::consts::TAU; // 1 Hz
        let omega_d = omega_n * (1.0 - zeta * zeta).sqrt();
        let response = |t: f64| {
            1.0 - (-zeta * omega_n * t).exp()
                * ((omega_d * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (omega_d * t).sin())
        };
        let interval = 1e-4;
        let (time, y) = sampled(20.0, interval, response);
        let metrics = step_metrics(&time, &y).expect("metrics");
        let expected = 100.0 * (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
        // The sampled maximum misses the true peak by at most |y''| Δt² / 8, y'' ≈ ω_n².
        let sampling_error = 100.0 * omega_n * omega_n * interval * interval / 8.0;
        assert!(
            (metrics.overshoot_percent - expected).abs() < sampling_error,
            "got {}, expected {expected}",
            metrics.overshoot_percent
        );
        assert!((metrics.peak_time - std::f64::consts::PI / omega_d).abs() < interval);
    }

    #[test]
    fn negative_final_value_gives_the_same_metrics_as_the_mirrored_response() {
        let tau = 0.4;
        let (time, y) = sampled(15.0, 1e-3, |t| 1.0 - (-t / tau).exp() * (1.0 + 0.5 * t));
        let mirrored: Vec<f64> = y.iter().map(|v| -v).collect();
        let positive = step_metrics(&time, &y).expect("metrics");
        let negative = step_metrics(&time, &mirrored).expect("metrics");
        assert_eq!(negative.final_value, -positive.final_value);
        assert_eq!(negative.rise_time, positive.rise_time);
        assert_eq!(negative.settling_time, positive.settling_time);
        assert_eq!(negative.overshoot_percent, positive.overshoot_percent);
        assert_eq!(negative.peak_value, -positive.peak_value);
    }

    #[test]
    fn response_that_never_leaves_the_band_settles_at_time_zero() {
        let time = [0.0, 1.0, 2.0];
        let y = [1.0, 1.01, 1.0];
        let metrics = step_metrics(&time, &y).expect("metrics");
        assert_eq!(metrics.settling_time, 0.0);
        assert_eq!(metrics.rise_time, 0.0);
        assert!((metrics.overshoot_percent - 1.0).abs() < 1e-12);
    }

    #[test]
    fn bad_records_are_errors_not_panics() {
        assert_eq!(step_metrics(&[], &[]), Err(StepMetricsError::Empty));
        assert_eq!(
            step_metrics(&[0.0, 1.0], &[0.0]),
            Err(StepMetricsError::LengthMismatch {
                times: 2,
                values: 1
            })
        );
        assert_eq!(
            step_metrics(&[0.0, 1.0], &[1.0, 0.0]),
            Err(StepMetricsError::ZeroFinalValue)
        );
        assert!(matches!(
            step_metrics(&[0.0, 1.0], &[f64::NAN, 1.0]),
            Err(StepMetricsError::NotFinite {
                what: "value",
                index: 0,
                ..
            })
        ));
        assert!(matches!(
            step_metrics(&[0.0, 0.0], &[0.0, 1.0]),
            Err(StepMetricsError::TimesNotIncreasing { index: 1, .. })
        ));
        let bad_options = StepMetricsOptions {
            rise_low: 0.9,
            rise_high: 0.1,
            settling_band: 0.02,
        };
        assert!(matches!(
            step_metrics_with(&[0.0, 1.0], &[0.0, 1.0], &bad_options),
            Err(StepMetricsError::InvalidOption {
                field: "rise_high",
                ..
            })
        ));
    }
}
