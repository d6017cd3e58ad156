//! One-sided power spectral density of a uniformly sampled real signal (periodogram and
//! Welch averaging, via rustfft), and the bang-bang input's energy spectrum used to
//! normalise a response spectrum by its input (MODEL.md, Table III).
//!
//! Estimator (the same as `scipy.signal.welch(..., scaling="density", detrend="constant")`):
//! each segment `x_n`, `n = 0 … L−1`, has its mean removed and is multiplied by the window
//! `w_n`; with `X_k = Σ_n w_n x_n e^{−2πi kn/L}` and sampling frequency `f_s = 1/Δt`,
//! `P_k = c_k |X_k|² / (f_s Σ_n w_n²)`, `c_k = 2` except `c_0 = 1` and (even `L`)
//! `c_{L/2} = 1`, at `f_k = k f_s / L`, `k = 0 … ⌊L/2⌋`. Welch averages `P_k` over
//! segments. Units: signal unit² per Hz. Parseval: `Σ_k P_k Δf = Σ (w x)² / Σ w²`, the
//! window-weighted mean square (the variance for the rectangular window).
//!
//! Window: periodic ("DFT-even") Hann `w_n = ½ (1 − cos(2πn/L))`, or rectangular.

use rustfft::num_complex::Complex;
use rustfft::FftPlanner;

/// Data window applied to each segment before the FFT.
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
    /// Number of averaged segments (1 for a periodogram).
    pub segments: usize,
    /// Window used.
    pub window: Window,
}

impl Psd {
    /// `Σ_k P_k Δf`, signal unit²: the (window-weighted) mean square of the signal.
    pub fn total_power(&self) -> f64 {
        self.density.iter().sum::<f64>() * self.resolution
    }

    /// `Σ P_k Δf` over the bins with `low ≤ f_k ≤ high` (Hz), signal unit².
    pub fn band_power(&self, low: f64, high: f64) -> f64 {
        self.frequency
            .iter()
            .zip(&self.density)
            .filter(|(&f, _)| f >= low && f <= high)
            .map(|(_, &p)| p)
            .sum::<f64>()
            * self.resolution
    }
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
    #[error("spectrum: sample {index} is not finite ({value})")]
    NotFinite {
        /// Sample index.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The Welch segment is shorter than 2 samples or longer than the signal.
    #[error("spectrum: segment length {segment} must be between 2 and the signal length {signal}")]
    InvalidSegmentLength {
        /// Requested segment length, samples.
        segment: usize,
        /// Signal length, samples.
        signal: usize,
    },
    /// The overlap is not shorter than the segment.
    #[error("spectrum: overlap {overlap} must be less than the segment length {segment}")]
    InvalidOverlap {
        /// Requested overlap, samples.
        overlap: usize,
        /// Segment length, samples.
        segment: usize,
    },
    /// The input density or mask for normalisation does not match the response's bins.
    #[error("spectrum: input density or mask has {input} bins but the response has {response}")]
    BinMismatch {
        /// Bins of the input density or mask.
        input: usize,
        /// Bins of the response PSD.
        response: usize,
    },
    /// A bang-bang parameter for normalisation is invalid (zero or non-finite amplitude,
    /// non-positive width).
    #[error("spectrum: bang-bang {field} = {value} is invalid")]
    InvalidBangBang {
        /// `amplitude` or `width`.
        field: &'static str,
        /// The value.
        value: f64,
    },
    /// The normalisation floor is not in `[0, 1)`.
    #[error("spectrum: relative floor must be in [0, 1), got {0}")]
    InvalidFloor(f64),
}

/// Single-segment PSD (periodogram) of `signal` sampled every `sample_interval` s.
pub fn periodogram(
    signal: &[f64],
    sample_interval: f64,
    window: Window,
) -> Result<Psd, SpectrumError> {
    welch(signal, sample_interval, signal.len(), 0, window)
}

/// Welch PSD: segments of `segment_length` samples starting every
/// `segment_length − overlap` samples (a trailing partial segment is dropped), each
/// mean-removed, windowed and transformed; their densities are averaged.
pub fn welch(
    signal: &[f64],
    sample_interval: f64,
    segment_length: usize,
    overlap: usize,
    window: Window,
) -> Result<Psd, SpectrumError> {
    if signal.len() < 2 {
        return Err(SpectrumError::TooShort(signal.len()));
    }
    if !(sample_interval > 0.0 && sample_interval.is_finite()) {
        return Err(SpectrumError::InvalidSampleInterval(sample_interval));
    }
    if let Some((index, &value)) = signal.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(SpectrumError::NotFinite { index, value });
    }
    if segment_length < 2 || segment_length > signal.len() {
        return Err(SpectrumError::InvalidSegmentLength {
            segment: segment_length,
            signal: signal.len(),
        });
    }
    if overlap >= segment_length {
        return Err(SpectrumError::InvalidOverlap {
            overlap,
            segment: segment_length,
        });
    }

    let coefficients = window.coefficients(segment_length);
    let window_energy: f64 = coefficients.iter().map(|w| w * w).sum();
    let sampling_frequency = 1.0 / sample_interval;
    let scale = 1.0 / (sampling_frequency * window_energy);
    let bins = segment_length / 2 + 1;
    let fft = FftPlanner::<f64>::new().plan_fft_forward(segment_length);
    let mut buffer = vec![Complex::new(0.0, 0.0); segment_length];
    let mut density = vec![0.0; bins];
    let hop = segment_length - overlap;
    let mut segments = 0;
    let mut start = 0;
    while start + segment_length <= signal.len() {
        let segment = &signal[start..start + segment_length];
        let mean = segment.iter().sum::<f64>() / segment_length as f64;
        for ((slot, &x), &w) in buffer.iter_mut().zip(segment).zip(&coefficients) {
            *slot = Complex::new(w * (x - mean), 0.0);
        }
        fft.process(&mut buffer);
        for (k, value) in density.iter_mut().enumerate() {
            // One-sided: fold the negative frequencies onto the positive ones, except for
            // DC and (even length) Nyquist, which have no mirror image.
            let is_unpaired =
                k == 0 || (segment_length.is_multiple_of(2) && k == segment_length / 2);
            let fold = if is_unpaired { 1.0 } else { 2.0 };
            *value += fold * buffer[k].norm_sqr() * scale;
        }
        segments += 1;
        start += hop;
    }
    density.iter_mut().for_each(|p| *p /= segments as f64);
    let resolution = sampling_frequency / segment_length as f64;
    Ok(Psd {
        frequency: (0..bins).map(|k| k as f64 * resolution).collect(),
        density,
        resolution,
        segments,
        window,
    })
}

/// Energy spectrum `|U(f)|²` of the bang-bang pulse `u = +A` on `[0, w)`, `−A` on `[w, 2w)`,
/// zero elsewhere, with `U(f) = ∫ u(t) e^{−iωt} dt = A (1 − e^{−iωw})² / (iω)`, `ω = 2πf`:
/// `|U|² = A² |1 − e^{−iωw}|⁴ / ω² = 16 A² sin⁴(ωw/2) / ω²`, (N m)² s² for `A` in N m, `w`
/// in s and `f` in Hz. It has double zeros at `f = k / w` (every whole Hz for `w = 1 s`)
/// and vanishes at `f = 0` (the pulse has zero mean).
pub fn bang_bang_energy_spectrum(amplitude: f64, width: f64, frequency_hz: f64) -> f64 {
    let omega = std::f64::consts::TAU * frequency_hz;
    if omega == 0.0 {
        return 0.0;
    }
    let half_phase_sine = (0.5 * omega * width).sin();
    16.0 * amplitude * amplitude * half_phase_sine.powi(4) / (omega * omega)
}

/// [`bang_bang_energy_spectrum`] at each of `frequencies` (Hz).
pub fn bang_bang_energy_spectrum_at(amplitude: f64, width: f64, frequencies: &[f64]) -> Vec<f64> {
    frequencies
        .iter()
        .map(|&f| bang_bang_energy_spectrum(amplitude, width, f))
        .collect()
}

/// `sin⁴(π f w)`: the fraction of its `16 A² / ω²` envelope that the bang-bang energy
/// spectrum reaches at `f` (Hz) for half-width `w` (s); 0 at the input's zeros `f = k / w`, 1
/// midway between them.
pub fn bang_bang_envelope_fraction(width: f64, frequency_hz: f64) -> f64 {
    (std::f64::consts::PI * frequency_hz * width).sin().powi(4)
}

/// A response spectrum divided by its input's spectrum where the input has energy: an
/// estimate of `|H(f)|²` up to a constant.
#[derive(Clone, Debug, PartialEq)]
pub struct NormalisedSpectrum {
    /// Bin frequencies, Hz (those of the response PSD).
    pub frequency: Vec<f64>,
    /// `P_y(f) / S_u(f)` where `S_u(f) > floor · max S_u`, `None` where the input is too weak
    /// for the ratio to mean anything (near its zeros). Unit: response PSD unit / input unit.
    pub gain: Vec<Option<f64>>,
}

impl NormalisedSpectrum {
    /// The bins that have a gain, as `(frequencies, gains)`, skipping masked bins; for peak
    /// picking across the input's zeros (the gaps widen the local bin spacing there).
    pub fn valid_bins(&self) -> (Vec<f64>, Vec<f64>) {
        self.frequency
            .iter()
            .zip(&self.gain)
            .filter_map(|(&f, gain)| gain.map(|g| (f, g)))
            .unzip()
    }

    /// Index ranges `start..end` of consecutive bins that have a gain, in order.
    pub fn valid_runs(&self) -> Vec<std::ops::Range<usize>> {
        let mut runs = Vec::new();
        let mut start = None;
        for (k, gain) in self.gain.iter().enumerate() {
            match (gain.is_some(), start) {
                (true, None) => start = Some(k),
                (false, Some(s)) => {
                    runs.push(s..k);
                    start = None;
                }
                _ => {}
            }
        }
        if let Some(s) = start {
            runs.push(s..self.gain.len());
        }
        runs
    }
}

/// Divide `response` bin by bin by `input_density` (the input's spectrum on the same bins)
/// where `keep` is true and the input is positive; see [`relative_floor_mask`] and
/// [`bang_bang_mask`] for `keep`.
///
/// Which input spectrum: the PSD of the sampled torque computed with the same estimator and
/// window as the response is the better choice, because the window smears both alike; the
/// exact [`bang_bang_energy_spectrum_at`] is not smeared, so the ratio is biased upward next
/// to the input's zeros, where the response's leakage from the neighbouring lobes dominates.
pub fn normalise_by_input(
    response: &Psd,
    input_density: &[f64],
    keep: &[bool],
) -> Result<NormalisedSpectrum, SpectrumError> {
    let bins = response.density.len();
    for length in [input_density.len(), keep.len()] {
        if length != bins {
            return Err(SpectrumError::BinMismatch {
                input: length,
                response: bins,
            });
        }
    }
    check_finite(input_density)?;
    let gain = response
        .density
        .iter()
        .zip(input_density)
        .zip(keep)
        .map(|((&p, &s), &keep)| (keep && s > 0.0).then(|| p / s))
        .collect();
    Ok(NormalisedSpectrum {
        frequency: response.frequency.clone(),
        gain,
    })
}

/// Bins where `input_density` exceeds `relative_floor` (in `[0, 1)`) times its maximum.
/// The bang-bang input falls as `1/ω²`, so this also drops its high-frequency lobes; use
/// [`bang_bang_mask`] to drop only the neighbourhoods of its zeros.
pub fn relative_floor_mask(
    input_density: &[f64],
    relative_floor: f64,
) -> Result<Vec<bool>, SpectrumError> {
    if !(0.0..1.0).contains(&relative_floor) {
        return Err(SpectrumError::InvalidFloor(relative_floor));
    }
    check_finite(input_density)?;
    let floor = relative_floor * input_density.iter().copied().fold(0.0, f64::max);
    Ok(input_density.iter().map(|&s| s > floor).collect())
}

/// Bins `f > 0` where the bang-bang input of half-width `width` (s) reaches at least
/// `min_envelope_fraction` (in `[0, 1)`) of its `16 A²/ω²` envelope
/// ([`bang_bang_envelope_fraction`]): everything except the neighbourhoods of its zeros
/// `f = k / w`. With a Hann window the leakage fills the zeros over about ±2 bins, so
/// fractions around 0.1 and up are sensible.
pub fn bang_bang_mask(
    frequencies: &[f64],
    width: f64,
    min_envelope_fraction: f64,
) -> Result<Vec<bool>, SpectrumError> {
    if !(width.is_finite() && width > 0.0) {
        return Err(SpectrumError::InvalidBangBang {
            field: "width",
            value: width,
        });
    }
    if !(0.0..1.0).contains(&min_envelope_fraction) {
        return Err(SpectrumError::InvalidFloor(min_envelope_fraction));
    }
    Ok(frequencies
        .iter()
        .map(|&f| f > 0.0 && bang_bang_envelope_fraction(width, f) >= min_envelope_fraction)
        .collect())
}

/// [`normalise_by_input`] with the exact bang-bang spectrum of amplitude `amplitude` (N m)
/// and half-width `width` (s) and the [`bang_bang_mask`] with `min_envelope_fraction`.
pub fn normalise_by_bang_bang(
    response: &Psd,
    amplitude: f64,
    width: f64,
    min_envelope_fraction: f64,
) -> Result<NormalisedSpectrum, SpectrumError> {
    if !(amplitude.is_finite() && amplitude != 0.0) {
        return Err(SpectrumError::InvalidBangBang {
            field: "amplitude",
            value: amplitude,
        });
    }
    let keep = bang_bang_mask(&response.frequency, width, min_envelope_fraction)?;
    let input = bang_bang_energy_spectrum_at(amplitude, width, &response.frequency);
    normalise_by_input(response, &input, &keep)
}

fn check_finite(values: &[f64]) -> Result<(), SpectrumError> {
    match values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        Some((index, &value)) => Err(SpectrumError::NotFinite { index, value }),
        None => Ok(()),
    }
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

    fn variance(x: &[f64]) -> f64 {
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / x.len() as f64
    }

    #[test]
    fn rectangular_periodogram_power_equals_the_variance_exactly() {
        for n in [1000, 1001] {
            let signal: Vec<f64> = lcg_noise(n, 7).iter().map(|v| 3.0 + 2.0 * v).collect();
            let psd = periodogram(&signal, 1e-3, Window::Rectangular).expect("psd");
            let power = psd.total_power();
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
        assert!((psd.total_power() - weighted).abs() < 1e-12 * weighted);
        // For white noise the window weighting only adds sampling scatter: within four
        // standard deviations of the variance.
        let squared_window: Vec<f64> = w.iter().map(|w| w * w).collect();
        let relative = (psd.total_power() - variance(&signal)).abs() / variance(&signal);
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
            let power = psd.band_power(frequency - 2.0, frequency + 2.0);
            let expected = amplitude * amplitude / 2.0;
            assert!(
                (power - expected).abs() < tolerance * expected,
                "{frequency} Hz: band power {power}, expected {expected}"
            );
        }
    }

    #[test]
    fn welch_with_one_full_segment_is_the_periodogram_and_averages_noise_power() {
        let signal = lcg_noise(4000, 3);
        let single = welch(&signal, 1e-3, 4000, 0, Window::Hann).expect("psd");
        assert_eq!(
            single,
            periodogram(&signal, 1e-3, Window::Hann).expect("psd")
        );
        let averaged = welch(&signal, 1e-3, 500, 250, Window::Hann).expect("psd");
        assert_eq!(averaged.segments, 15);
        assert_eq!(averaged.density.len(), 251);
        assert!((averaged.resolution - 2.0).abs() < 1e-12);
        // Exactly the mean of the segments' window-weighted mean squares (Parseval per
        // segment), and statistically close to the variance.
        let w = Window::Hann.coefficients(500);
        let window_energy: f64 = w.iter().map(|w| w * w).sum();
        let mut weights = vec![0.0; signal.len()];
        let mut segment_powers = 0.0;
        for segment in 0..15 {
            let start = 250 * segment;
            let piece = &signal[start..start + 500];
            let mean = piece.iter().sum::<f64>() / 500.0;
            segment_powers += piece
                .iter()
                .zip(&w)
                .map(|(x, w)| (w * (x - mean)).powi(2))
                .sum::<f64>()
                / window_energy;
            for (n, w) in w.iter().enumerate() {
                weights[start + n] += w * w;
            }
        }
        let exact = segment_powers / 15.0;
        assert!((averaged.total_power() - exact).abs() < 1e-12 * exact);
        let relative = (averaged.total_power() - variance(&signal)).abs() / variance(&signal);
        let tolerance = noise_power_tolerance(&weights);
        assert!(
            relative < tolerance,
            "relative difference {relative}, 4σ = {tolerance}"
        );
    }

    #[test]
    fn bang_bang_spectrum_matches_the_fourier_transform_of_the_sampled_pulse() {
        // A zero-order-hold signal's continuous transform is Δt · DFT · e^{−iωΔt/2}
        // · sinc(ωΔt/2), so |U|² = |Δt X_k|² sinc²(π f Δt) exactly.
        let (amplitude, width, interval, n) = (0.2, 1.0, 1e-3, 8000);
        let signal: Vec<f64> = (0..n)
            .map(|k| {
                let t = k as f64 * interval;
                if t < width {
                    amplitude
                } else if t < 2.0 * width {
                    -amplitude
                } else {
                    0.0
                }
            })
            .collect();
        let mut buffer: Vec<Complex<f64>> = signal.iter().map(|&x| Complex::new(x, 0.0)).collect();
        FftPlanner::<f64>::new()
            .plan_fft_forward(n)
            .process(&mut buffer);
        let largest = bang_bang_energy_spectrum(amplitude, width, 0.371);
        for (k, bin) in buffer.iter().enumerate().take(400).skip(1) {
            let f = k as f64 / (n as f64 * interval);
            let x = std::f64::consts::PI * f * interval;
            let sampled = (interval * bin.norm()).powi(2) * (x.sin() / x).powi(2);
            let formula = bang_bang_energy_spectrum(amplitude, width, f);
            assert!(
                (sampled - formula).abs() < 1e-9 * largest,
                "f = {f} Hz: sampled {sampled}, formula {formula}"
            );
        }
        // Double zeros at whole multiples of 1/w.
        assert!(bang_bang_energy_spectrum(amplitude, width, 3.0) < 1e-30);
        assert_eq!(bang_bang_energy_spectrum(amplitude, width, 0.0), 0.0);
    }

    #[test]
    fn normalisation_divides_where_the_input_has_energy_and_masks_its_zeros() {
        let psd = Psd {
            frequency: vec![0.0, 0.5, 1.0, 1.5, 2.0],
            density: vec![1.0, 4.0, 9.0, 16.0, 25.0],
            resolution: 0.5,
            segments: 1,
            window: Window::Hann,
        };
        let input = bang_bang_energy_spectrum_at(1.0, 1.0, &psd.frequency);
        let keep = relative_floor_mask(&input, 1e-6).expect("mask");
        let normalised = normalise_by_input(&psd, &input, &keep).expect("normalised");
        assert_eq!(normalised.gain[0], None);
        assert_eq!(normalised.gain[2], None);
        assert_eq!(normalised.gain[4], None);
        assert_eq!(normalised.gain[1], Some(4.0 / input[1]));
        assert_eq!(normalised.gain[3], Some(16.0 / input[3]));
        assert_eq!(normalised.valid_runs(), vec![1..2, 3..4]);
        assert_eq!(
            normalise_by_input(&psd, &input[..3], &keep),
            Err(SpectrumError::BinMismatch {
                input: 3,
                response: 5
            })
        );
        assert_eq!(
            relative_floor_mask(&input, 1.0),
            Err(SpectrumError::InvalidFloor(1.0))
        );
    }

    #[test]
    fn bang_bang_normalisation_recovers_the_transfer_function_away_from_input_zeros() {
        // A response PSD that is exactly |H|² |U|² with |H(f)|² = 1 / (1 + f²):
        let frequency: Vec<f64> = (0..=200).map(|k| 0.2 * f64::from(k)).collect();
        let transfer = |f: f64| 1.0 / (1.0 + f * f);
        let density = frequency
            .iter()
            .map(|&f| transfer(f) * bang_bang_energy_spectrum(0.2, 1.0, f))
            .collect();
        let psd = Psd {
            frequency,
            density,
            resolution: 0.2,
            segments: 1,
            window: Window::Hann,
        };
        let normalised = normalise_by_bang_bang(&psd, 0.2, 1.0, 0.1).expect("normalised");
        for (&f, gain) in normalised.frequency.iter().zip(&normalised.gain) {
            // Whole-Hz bins (and DC) are zeros of the input; 0.2 and 0.8 past them have
            // sin⁴ = 0.119 ≥ 0.1, so only the zeros themselves are masked.
            let near_zero = (f - f.round()).abs() < 1e-9;
            match gain {
                Some(g) => {
                    assert!(!near_zero, "{f} Hz kept");
                    assert!((g - transfer(f)).abs() < 1e-12 * transfer(f), "{f} Hz");
                }
                None => assert!(near_zero, "{f} Hz masked"),
            }
        }
        // The high-frequency lobes survive (a floor relative to the maximum would drop them).
        assert!(normalised.gain[196].is_some(), "39.2 Hz");
        let (kept_frequencies, kept_gains) = normalised.valid_bins();
        assert_eq!(kept_frequencies.len(), 160);
        assert_eq!(kept_gains.len(), 160);
        assert!(kept_frequencies.windows(2).all(|w| w[0] < w[1]));
        assert!(matches!(
            normalise_by_bang_bang(&psd, 0.0, 1.0, 0.1),
            Err(SpectrumError::InvalidBangBang {
                field: "amplitude",
                ..
            })
        ));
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
        assert!(matches!(
            welch(&[0.0; 10], 1e-3, 20, 0, Window::Hann),
            Err(SpectrumError::InvalidSegmentLength { .. })
        ));
        assert!(matches!(
            welch(&[0.0; 10], 1e-3, 5, 5, Window::Hann),
            Err(SpectrumError::InvalidOverlap { .. })
        ));
    }
}
