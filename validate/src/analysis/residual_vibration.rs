//! Residual vibration: what is left of a run's end-point accelerations once the motor torques
//! have ended, the number a shaper or a controller is judged by.
//!
//! The torques end at the first sample `k_e` from which the held torques of both motors are
//! exactly zero to the end of the record. The residual vibration of a signal `a_k` is its RMS
//! `√(Σ_{k ≥ k_e} a_k² / (N − k_e))` and its peak `max_{k ≥ k_e} |a_k|` over those samples;
//! a record whose torque is still on at its last sample has none. Sample `k_e` already belongs
//! to the free motion: a run's outputs at `t_k` use the torque held from `t_k` on.

/// RMS and peak of a signal over the residual window, in the signal's unit (m/s² for the
/// end-point accelerations).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ResidualVibration {
    /// `√(mean a_k²)` over the window.
    pub rms: f64,
    /// `max |a_k|` over the window.
    pub peak: f64,
}

/// The first sample `k_e` from which every held torque is zero to the end of the record, or
/// `None` if the torque is still on at the last sample (or there is no sample).
pub fn torque_end<const MOTORS: usize>(torque: &[[f64; MOTORS]]) -> Option<usize> {
    let last_on = torque
        .iter()
        .rposition(|pair| pair.iter().any(|&t| t != 0.0));
    match last_on {
        None if torque.is_empty() => None,
        None => Some(0),
        Some(k) if k + 1 < torque.len() => Some(k + 1),
        Some(_) => None,
    }
}

/// RMS and peak of `window` (the samples from `k_e` on), or `None` for an empty window.
pub fn residual_vibration(window: &[f64]) -> Option<ResidualVibration> {
    if window.is_empty() {
        return None;
    }
    let sum_of_squares: f64 = window.iter().map(|a| a * a).sum();
    Some(ResidualVibration {
        rms: (sum_of_squares / window.len() as f64).sqrt(),
        peak: window.iter().fold(0.0, |peak, a| peak.max(a.abs())),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_torques_end_at_the_first_sample_of_the_zero_tail() {
        let on = [0.1, 0.0];
        let off = [0.0, 0.0];
        // The bang-bang record: +A, −A, then zero; a motor that is off during the pulse
        // does not end it early.
        assert_eq!(torque_end(&[on, on, [-0.1, 0.0], off, off]), Some(3));
        assert_eq!(torque_end(&[[0.0, 0.2], off, [0.0, -0.2], off]), Some(3));
        // A pulse that stops and starts again ends only after its last nonzero sample.
        assert_eq!(torque_end(&[on, off, on, off]), Some(3));
        // No torque at all: the whole record is residual. −0.0 is zero.
        assert_eq!(torque_end(&[off, [-0.0, 0.0]]), Some(0));
        // Still on at the end (a step): no residual window.
        assert_eq!(torque_end(&[off, on]), None);
        assert_eq!(torque_end::<2>(&[]), None);
    }

    #[test]
    fn a_sampled_sine_over_whole_periods_has_rms_amplitude_over_root_two() {
        // Σ sin²(2π k / n) over a whole period is n / 2 exactly (n > 2), so the RMS is
        // A / √2; the peak of a cosine sampled at k = 0 is A.
        let amplitude = 0.37;
        let per_period = 40;
        let window: Vec<f64> = (0..3 * per_period)
            .map(|k| amplitude * (std::f64::consts::TAU * k as f64 / per_period as f64).cos())
            .collect();
        let residual = residual_vibration(&window).expect("a nonempty window");
        assert!((residual.rms - amplitude / 2f64.sqrt()).abs() < 1e-15);
        assert_eq!(residual.peak, amplitude);
    }

    #[test]
    fn a_constant_signal_has_its_magnitude_as_rms_and_peak_and_an_empty_window_has_none() {
        let residual = residual_vibration(&[-0.25; 7]).expect("a nonempty window");
        assert_eq!(
            residual,
            ResidualVibration {
                rms: 0.25,
                peak: 0.25
            }
        );
        assert_eq!(residual_vibration(&[]), None);
    }
}
