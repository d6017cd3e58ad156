//! One-sided power spectral density of a uniformly sampled real signal: the periodogram, via
//! rustfft (MODEL.md, Table III).
//!
//! Estimator (the same as `scipy.signal.periodogram(..., scaling="density",
//! detrend="constant")`): the record `x_n`, `n = 0 … L−1`, has its mean removed and is
//! multiplied by the window `w_n`; with `X_k = Σ_n w_n x_n e^{−2πi kn/L}` and sampling
//! frequency `f_s = 1/Δt`, `P_k = c_k |X_k|² / (f_s Σ_n w_n²)`, `c_k = 2` except `c_0 = 1` and
//! (even `L`) `c_{L/2} = 1`, at `f_k = k f_s / L`, `k = 0 … ⌊L/2⌋`. Units: signal unit² per
//! Hz. Parseval: `Σ_k P_k Δf = Σ (w x)² / Σ w²`, the window-weighted mean square (the
//! variance for the rectangular window).
//!
//! Window: periodic ("DFT-even") Hann `w_n = ½ (1 − cos(2πn/L))`, or rectangular.

use rustfft::num_complex::Complex;
use rustfft::FftPlanner;

/// Data window applied to the record before the FFT.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Window {
    /// `w_n = 1` (no taper; best resolution, most leakage).
    Rectangular,
    /// Periodic Hann `w_n = ½ (1 − cos(2πn/L))` (sidelobes fall 18 dB/octave).
    Hann,
}

impl Window {
    /// The `length` window coefficients.
    pub fn coefficients(self, length: usize) -> Vec<f64> {
        match self {
            Window::Rectangular => vec![1.0; length],
            Window::Hann => (0..length)
                .map(|n| 0.5 * (1.0 - (std::f64::consts::TAU * n as f64 / length as f64).cos()))
                .collect(),
        }
    }
}

/// A one-sided power spectral density.
#[derive(Clone, Debug, PartialEq)]
pub struct Psd {
    /// Bin frequencies `f_k = k / (L Δt)`, Hz, from 0 to the Nyquist frequency.
    pub frequency: Vec<f64>,
    /// Density `P_k`, signal unit² / Hz (e.g. (m/s²)²/Hz for an acceleration).
    pub density: Vec<f64>,
    /// Bin spacing `Δf = 1 / (L Δt)`, Hz.
    pub resolution: f64,
    /// Window used.
    pub window: Window,
}

/// Why a spectrum could not be computed.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SpectrumError {
    /// The signal has fewer than two samples.
    #[error("spectrum: need at least 2 samples, got {0}")]
    TooShort(usize),
    /// The sample interval is not a positive finite number.
    #[error("spectrum: sample interval must be positive and finite, got {0} s")]
    InvalidSampleInterval(f64),
    /// A sample is NaN or infinite.
    #[error("spectrum: sample {} is not finite ({value})", .index + 1)]
    NotFinite {
        /// Sample index, from 0 (the message numbers samples from 1).
        index: usize,
        /// The value.
        value: f64,
    },
}

/// The PSD (periodogram) of `signal` sampled every `sample_interval` s (see the module doc).
pub fn periodogram(
    signal: &[f64],
    sample_interval: f64,
    window: Window,
) -> Result<Psd, SpectrumError> {
    let length = signal.len();
    if length < 2 {
        return Err(SpectrumError::TooShort(length));
    }
    if !(sample_interval > 0.0 && sample_interval.is_finite()) {
        return Err(SpectrumError::InvalidSampleInterval(sample_interval));
    }
    if let Some((index, &value)) = signal.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(SpectrumError::NotFinite { index, value });
    }

    let coefficients = window.coefficients(length);
    let window_energy: f64 = coefficients.iter().map(|w| w * w).sum();
    let sampling_frequency = 1.0 / sample_interval;
    let scale = 1.0 / (sampling_frequency * window_energy);
    let mean = signal.iter().sum::<f64>() / length as f64;
    let mut buffer: Vec<Complex<f64>> = signal
        .iter()
        .zip(&coefficients)
        .map(|(&x, &w)| Complex::new(w * (x - mean), 0.0))
        .collect();
    FftPlanner::<f64>::new()
        .plan_fft_forward(length)
        .process(&mut buffer);
    let bins = length / 2 + 1;
    let density = (0..bins)
        .map(|k| {
            // One-sided: fold the negative frequencies onto the positive ones, except for
            // DC and (even length) Nyquist, which have no mirror image.
            let is_unpaired = k == 0 || (length.is_multiple_of(2) && k == length / 2);
            let fold = if is_unpaired { 1.0 } else { 2.0 };
            fold * buffer[k].norm_sqr() * scale
        })
        .collect();
    let resolution = sampling_frequency / length as f64;
    Ok(Psd {
        frequency: (0..bins).map(|k| k as f64 * resolution).collect(),
        density,
        resolution,
        window,
    })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Deterministic uniform noise in [−1, 1) (64-bit LCG, Knuth's constants).
    pub(crate) fn lcg_noise(n: usize, seed: u64) -> Vec<f64> {
        let mut state = seed;
        (0..n)
            .map(|_| {
                state = state
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1_442_695_040_888_963_407);
                (state >> 11) as f64 / (1_u64 << 53) as f64 * 2.0 - 1.0
            })
            .collect()
    }

    /// Four standard deviations of a weighted mean square `Σ u_n x_n² / Σ u_n` of
    /// independent uniform noise, relative to its mean: `Var(x²)/E[x²]² = 4/5` for a uniform
    /// distribution, so `σ_rel = √(4/5 · Σ u²) / Σ u`.
    fn noise_power_tolerance(weights: &[f64]) -> f64 {
        let sum: f64 = weights.iter().sum();
        let sum_squares: f64 = weights.iter().map(|u| u * u).sum();
        4.0 * (0.8 * sum_squares).sqrt() / sum
    }

    /// `Σ_k P_k Δf`, signal unit²: the (window-weighted) mean square of the signal.
    fn total_power(psd: &Psd) -> f64 {
        psd.density.iter().sum::<f64>() * psd.resolution
    }

    /// `Σ P_k Δf` over the bins with `low ≤ f_k ≤ high` (Hz), signal unit².
    fn band_power(psd: &Psd, low: f64, high: f64) -> f64 {
        psd.frequency
            .iter()
            .zip(&psd.density)
            .filter(|(&f, _)| f >= low && f <= high)
            .map(|(_, &p)| p)
            .sum::<f64>()
            * psd.resolution
    }

    fn variance(x: &[f64]) -> f64 {
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / x.len() as f64
    }

    #[test]
    fn rectangular_periodogram_power_equals_the_variance_exactly() {
        for n in [1000, 1001] {
            let signal: Vec<f64> = lcg_noise(n, 7).iter().map(|v| 3.0 + 2.0 * v).collect();
            let psd = periodogram(&signal, 1e-3, Window::Rectangular).expect("psd");
            let power = total_power(&psd);
            assert!(
                (power - variance(&signal)).abs() < 1e-12 * variance(&signal),
                "n = {n}: Σ P Δf = {power}, variance = {}",
                variance(&signal)
            );
        }
    }

    #[test]
    fn hann_periodogram_power_is_the_window_weighted_mean_square_and_close_to_the_variance() {
        let signal = lcg_noise(4096, 11);
        let psd = periodogram(&signal, 0.01, Window::Hann).expect("psd");
        let mean = signal.iter().sum::<f64>() / signal.len() as f64;
        let w = Window::Hann.coefficients(signal.len());
        let weighted: f64 = signal
            .iter()
            .zip(&w)
            .map(|(x, w)| (w * (x - mean)).powi(2))
            .sum::<f64>()
            / w.iter().map(|w| w * w).sum::<f64>();
        assert!((total_power(&psd) - weighted).abs() < 1e-12 * weighted);
        // For white noise the window weighting only adds sampling scatter: within four
        // standard deviations of the variance.
        let squared_window: Vec<f64> = w.iter().map(|w| w * w).collect();
        let relative = (total_power(&psd) - variance(&signal)).abs() / variance(&signal);
        let tolerance = noise_power_tolerance(&squared_window);
        assert!(
            relative < tolerance,
            "relative difference {relative}, 4σ = {tolerance}"
        );
    }

    #[test]
    fn sine_of_amplitude_a_has_power_a_squared_over_two() {
        let (amplitude, interval, n) = (1.7, 1e-3, 5000);
        // On a bin (10 Hz = bin 50 of 0.2 Hz): exact for the periodic Hann window.
        // Between bins (12.34 Hz): the power leaks into neighbours; sum a ±2 Hz band.
        for (frequency, tolerance) in [(10.0, 1e-12), (12.34, 1e-5)] {
            let signal: Vec<f64> = (0..n)
                .map(|k| {
                    amplitude * (std::f64::consts::TAU * frequency * k as f64 * interval).sin()
                })
                .collect();
            let psd = periodogram(&signal, interval, Window::Hann).expect("psd");
            assert!((psd.resolution - 0.2).abs() < 1e-12);
            let power = band_power(&psd, frequency - 2.0, frequency + 2.0);
            let expected = amplitude * amplitude / 2.0;
            assert!(
                (power - expected).abs() < tolerance * expected,
                "{frequency} Hz: band power {power}, expected {expected}"
            );
        }
    }

    #[test]
    fn invalid_spectrum_inputs_are_errors() {
        assert_eq!(
            periodogram(&[1.0], 1e-3, Window::Hann),
            Err(SpectrumError::TooShort(1))
        );
        assert_eq!(
            periodogram(&[1.0, 2.0], 0.0, Window::Hann),
            Err(SpectrumError::InvalidSampleInterval(0.0))
        );
        assert!(matches!(
            periodogram(&[1.0, f64::NAN], 1e-3, Window::Hann),
            Err(SpectrumError::NotFinite { index: 1, .. })
        ));
    }
}
