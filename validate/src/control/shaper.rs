//! Input shapers (Singer & Seering 1990): a sequence of impulses `A_i δ(t − t_i)` whose
//! convolution with any command leaves no residual vibration of the modes it was designed
//! for. For one mode of natural frequency `ω`, damping ratio `ζ`, damped frequency
//! `ω_d = ω √(1 − ζ²)` and damped period `T_d = 2π / ω_d`, with
//! `K = exp(−ζ π / √(1 − ζ²))`:
//!
//! ```text
//! ZV:  A = [1, K] / (1 + K),                 t = [0, T_d/2]
//! ZVD: A = [1, 2K, K²] / (1 + K)²,           t = [0, T_d/2, T_d]
//! EI:  A ∝ [(1 + V')/4, (1 − V')/2 K, (1 + V')/4 K²],   t = [0, T_d/2, T_d]
//! ```
//!
//! The residual vibration of a shaper on a mode, relative to the unshaped command's (a unit
//! impulse at `t = 0`), is `V(ω, ζ) = |Σ A_i e^{ζ ω t_i} e^{i ω_d t_i}|`
//! ([`Shaper::residual_vibration`]). ZV makes it zero at the design mode, ZVD also its
//! derivative in `ω`. EI (extra insensitive) allows `V(ω, ζ) = tolerance` at the design mode
//! so that it stays below the tolerance over a wider band: its impulses are Singer and
//! Seering's undamped EI `[(1 + V')/4, (1 − V')/2, (1 + V')/4]` weighted by `K^(i−1)`, the
//! weighting that turns the undamped ZV and ZVD into the damped ones above, with
//! `V' = V (1 + K)²/4 / (1 − V (1 − K)²/4)`, which makes the residual at the design mode
//! exactly `V` (at `ζ = 0`, `V' = V` and this is Singer and Seering's EI).
//!
//! A shaper for several modes is the convolution of one per mode ([`Shaper::convolve`]):
//! times add, amplitudes multiply, so each factor's zeros survive. Amplitudes are positive
//! and sum to 1, so a shaped command keeps its total impulse and never exceeds the
//! unshaped command's peak.
//!
//! Shaping a command at a run's step `h` ([`Shaper::shape_samples`]): the command is the
//! torque held over each step (`τ_k` on `[k h, (k + 1) h)`), and the shaped command held
//! over step `k` is the mean over that step of the exact convolution. With
//! `t_i / h = m_i + f_i` (`m_i` whole, `0 ≤ f_i < 1`) that is
//! `s_k = Σ_i A_i ((1 − f_i) τ_{k − m_i} + f_i τ_{k − m_i − 1})`, which keeps `Σ_k s_k h`
//! equal to the command's total impulse once the shaped command has ended.

use serde::Serialize;

use model_spec::ShaperKind;

/// An impulse of a shaper.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Impulse {
    /// Time of the impulse, s (the first is at 0).
    pub time_s: f64,
    /// Amplitude (positive; the amplitudes of a shaper sum to 1).
    pub amplitude: f64,
}

/// A mode a shaper is designed to cancel.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ShapedMode {
    /// Damped frequency `ω_d / 2π`, Hz.
    pub frequency_hz: f64,
    /// Damping ratio `ζ` (0 ≤ ζ < 1).
    pub damping_ratio: f64,
}

impl ShapedMode {
    /// The undamped angular frequency `ω = ω_d / √(1 − ζ²)`, rad/s.
    pub fn natural_angular_frequency(&self) -> f64 {
        std::f64::consts::TAU * self.frequency_hz
            / (1.0 - self.damping_ratio * self.damping_ratio).sqrt()
    }
}

/// Why a shaper cannot be designed or applied.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ShaperError {
    /// A mode's frequency is not positive and finite.
    #[error("mode {}: frequency must be > 0 Hz and finite, got {value}", .mode + 1)]
    Frequency {
        /// The mode, 0-based (numbered from 1 in the message).
        mode: usize,
        /// The frequency, Hz.
        value: f64,
    },
    /// A mode's damping ratio is outside `[0, 1)`.
    #[error("mode {}: damping ratio must be in [0, 1) for an oscillating mode, got {value}", .mode + 1)]
    DampingRatio {
        /// The mode, 0-based.
        mode: usize,
        /// The damping ratio.
        value: f64,
    },
    /// EI's tolerance is outside `(0, 1)`.
    #[error("tolerance must be in (0, 1), got {0}")]
    Tolerance(f64),
    /// No mode to design for.
    #[error("a shaper needs at least one mode to cancel")]
    NoMode,
    /// The step of the run is not positive and finite.
    #[error("step must be > 0 s and finite, got {0}")]
    Step(f64),
}

/// A shaper: impulses in ascending time from 0, amplitudes summing to 1.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Shaper {
    /// The kind (each factor of a multi-mode shaper is of this kind).
    pub shaper: ShaperKind,
    /// The impulses, ascending in time, the first at 0.
    pub impulses: Vec<Impulse>,
    /// The modes it cancels, in the order designed.
    pub modes: Vec<ShapedMode>,
    /// The time of the last impulse, s: how much the shaper lengthens a command.
    pub duration_s: f64,
}

/// Impulses closer in time than this (relative to the shaper's length) are merged.
const MERGE_TOLERANCE: f64 = 1e-12;

impl Shaper {
    /// The shaper of `kind` for one mode; `tolerance` is EI's `V` (unused by ZV and ZVD).
    ///
    /// # Errors
    /// [`ShaperError`] for a frequency, damping ratio or tolerance out of range.
    pub fn for_mode(
        kind: ShaperKind,
        mode: ShapedMode,
        tolerance: f64,
    ) -> Result<Shaper, ShaperError> {
        check_mode(0, &mode)?;
        if kind == ShaperKind::Ei && !(tolerance > 0.0 && tolerance < 1.0) {
            return Err(ShaperError::Tolerance(tolerance));
        }
        let zeta = mode.damping_ratio;
        let half_period = 0.5 / mode.frequency_hz;
        let k = (-zeta * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp();
        let (weights, times): (Vec<f64>, Vec<f64>) = match kind {
            ShaperKind::Zv => (vec![1.0, k], vec![0.0, half_period]),
            ShaperKind::Zvd => (
                vec![1.0, 2.0 * k, k * k],
                vec![0.0, half_period, 2.0 * half_period],
            ),
            ShaperKind::Ei => {
                let v = tolerance;
                let undamped = v * (1.0 + k).powi(2) / 4.0 / (1.0 - v * (1.0 - k).powi(2) / 4.0);
                (
                    vec![
                        (1.0 + undamped) / 4.0,
                        (1.0 - undamped) / 2.0 * k,
                        (1.0 + undamped) / 4.0 * k * k,
                    ],
                    vec![0.0, half_period, 2.0 * half_period],
                )
            }
        };
        let total: f64 = weights.iter().sum();
        let impulses: Vec<Impulse> = weights
            .iter()
            .zip(&times)
            .map(|(&weight, &time_s)| Impulse {
                time_s,
                amplitude: weight / total,
            })
            .collect();
        Ok(Shaper {
            shaper: kind,
            duration_s: impulses[impulses.len() - 1].time_s,
            impulses,
            modes: vec![mode],
        })
    }

    /// The shaper of `kind` for every mode of `modes`: the convolution of one per mode.
    ///
    /// # Errors
    /// [`ShaperError::NoMode`] for no modes; else as [`Shaper::for_mode`], naming the mode.
    pub fn for_modes(
        kind: ShaperKind,
        modes: &[ShapedMode],
        tolerance: f64,
    ) -> Result<Shaper, ShaperError> {
        for (index, mode) in modes.iter().enumerate() {
            check_mode(index, mode)?;
        }
        let (first, rest) = modes.split_first().ok_or(ShaperError::NoMode)?;
        let mut shaper = Shaper::for_mode(kind, *first, tolerance)?;
        for mode in rest {
            shaper = shaper.convolve(&Shaper::for_mode(kind, *mode, tolerance)?);
        }
        Ok(shaper)
    }

    /// The convolution `self * other`: an impulse at `t_i + t_j` of amplitude `A_i B_j` for
    /// every pair, those at equal times merged, ascending in time.
    pub fn convolve(&self, other: &Shaper) -> Shaper {
        let mut impulses: Vec<Impulse> = self
            .impulses
            .iter()
            .flat_map(|a| {
                other.impulses.iter().map(move |b| Impulse {
                    time_s: a.time_s + b.time_s,
                    amplitude: a.amplitude * b.amplitude,
                })
            })
            .collect();
        impulses.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
        let length = self.duration_s + other.duration_s;
        let mut merged: Vec<Impulse> = Vec::with_capacity(impulses.len());
        for impulse in impulses {
            match merged.last_mut() {
                Some(last) if impulse.time_s - last.time_s <= MERGE_TOLERANCE * length => {
                    last.amplitude += impulse.amplitude;
                }
                _ => merged.push(impulse),
            }
        }
        let mut modes = self.modes.clone();
        modes.extend_from_slice(&other.modes);
        Shaper {
            shaper: self.shaper,
            duration_s: merged[merged.len() - 1].time_s,
            impulses: merged,
            modes,
        }
    }

    /// The residual vibration `V(ω, ζ) = |Σ A_i e^{ζ ω t_i} e^{i ω_d t_i}|` left by the shaper
    /// on a mode of natural angular frequency `omega` (rad/s) and damping ratio `zeta`,
    /// relative to the unshaped command's (see the module doc).
    pub fn residual_vibration(&self, omega: f64, zeta: f64) -> f64 {
        let omega_d = omega * (1.0 - zeta * zeta).sqrt();
        let (mut cosine, mut sine) = (0.0, 0.0);
        for impulse in &self.impulses {
            let decay = (zeta * omega * impulse.time_s).exp();
            cosine += impulse.amplitude * decay * (omega_d * impulse.time_s).cos();
            sine += impulse.amplitude * decay * (omega_d * impulse.time_s).sin();
        }
        cosine.hypot(sine)
    }

    /// The command `samples` (`τ_k` held over `[k h, (k + 1) h)`) shaped at the step `step`
    /// (see the module doc): as many samples as `samples`, each the mean of the convolution
    /// over its step.
    ///
    /// # Errors
    /// [`ShaperError::Step`] unless `step` is positive and finite.
    pub fn shape_samples(
        &self,
        samples: &[[f64; 2]],
        step: f64,
    ) -> Result<Vec<[f64; 2]>, ShaperError> {
        if !(step.is_finite() && step > 0.0) {
            return Err(ShaperError::Step(step));
        }
        let taps: Vec<(usize, f64, f64)> = self
            .impulses
            .iter()
            .map(|impulse| {
                let delay = impulse.time_s / step;
                // A delay a whole number of steps up to round-off is that whole number.
                let whole = delay.round();
                let delay = if (delay - whole).abs() <= 1e-9 * delay.max(1.0) {
                    whole
                } else {
                    delay
                };
                let steps = delay.floor();
                (steps as usize, delay - steps, impulse.amplitude)
            })
            .collect();
        let at = |k: isize| -> [f64; 2] {
            if k < 0 {
                [0.0; 2]
            } else {
                samples[k as usize]
            }
        };
        Ok((0..samples.len())
            .map(|k| {
                let mut shaped = [0.0; 2];
                for &(steps, fraction, amplitude) in &taps {
                    let later = at(k as isize - steps as isize);
                    let earlier = at(k as isize - steps as isize - 1);
                    for (motor, value) in shaped.iter_mut().enumerate() {
                        *value += amplitude
                            * ((1.0 - fraction) * later[motor] + fraction * earlier[motor]);
                    }
                }
                shaped
            })
            .collect())
    }
}

fn check_mode(index: usize, mode: &ShapedMode) -> Result<(), ShaperError> {
    if !(mode.frequency_hz.is_finite() && mode.frequency_hz > 0.0) {
        return Err(ShaperError::Frequency {
            mode: index,
            value: mode.frequency_hz,
        });
    }
    if !(mode.damping_ratio >= 0.0 && mode.damping_ratio < 1.0) {
        return Err(ShaperError::DampingRatio {
            mode: index,
            value: mode.damping_ratio,
        });
    }
    Ok(())
}
