//! Table III's spectra of the end-point accelerations `a_i = n_iᵀ p̈_{i+1}` (MODEL.md "The
//! paper's experiment"), three ways, because the paper names no estimator:
//!
//! - **raw PSD**: periodogram of the whole record (rectangular window: the transient has
//!   decayed well before the record ends, so no taper is needed), mean removed, zero-padded
//!   to `N` points (a multiple of `2w/Δt`, at least three record lengths) only to sample the
//!   spectrum finely; the density is scaled to the record length, so it is in (m/s²)²/Hz
//!   of the 5 s record. Its peaks are mostly the input's: the bang-bang spectrum
//!   `|U(f)|² = 16 A² sin⁴(π f w) / (2π f)²` has double zeros at `f = k/w`, so the PSD is a
//!   comb of lobes `1/w` wide; the tallest peaks are reported.
//! - **normalised by the input**: `P_a(f) / P_τ(f)` (the periodogram of the sampled torque
//!   `τ_1`, same estimator) evaluated only at the input's lobe centres `f = (k + ½)/w`, where
//!   `sin⁴(π f w) = 1` and the input is strongest. Between the centres the ratio is
//!   dominated by how far the arm's large, configuration-dependent rotation moves the
//!   response's zeros away from the input's, not by the arm's resonances. The gain is so
//!   sampled every `1/w` (1 Hz), the finest the bang-bang input can resolve; peaks are
//!   interpolated by a parabola in `log` gain.
//! - **free decay**: the same periodogram of the record after the input ends (`t ≥ 2w`),
//!   where the arm vibrates freely and no input comb exists.
//!
//! Peaks are picked by topographic prominence in decades (`analysis::peaks`).

use serde::Serialize;

use crate::analysis::peaks::{find_peaks, Peak, PeakError, PeakOptions, PeakScale};
use crate::analysis::spectrum::{periodogram, SpectrumError, Window};

/// How Table III's spectra and peaks are computed (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SpectrumSettings {
    /// Highest frequency analysed and plotted, Hz.
    pub max_frequency_hz: f64,
    /// The zero-padded length is at least this many record lengths.
    pub min_padding_factor: f64,
    /// Number of raw-PSD peaks reported per record, the tallest ones.
    pub raw_peak_count: usize,
    /// Least prominence of a reported peak, decades of the spectrum.
    pub min_prominence_decades: f64,
    /// A spectral peak answers a linearised mode if it lies within
    /// `max(1/w, relative tolerance · f_n)` of the mode's natural frequency `f_n`.
    pub match_relative_tolerance: f64,
}

impl Default for SpectrumSettings {
    /// 0–100 Hz, padding ≥ 3 records, 4 raw peaks, 0.1 decade prominence, 25 % matching.
    fn default() -> Self {
        SpectrumSettings {
            max_frequency_hz: 100.0,
            min_padding_factor: 3.0,
            raw_peak_count: 4,
            min_prominence_decades: 0.1,
            match_relative_tolerance: 0.25,
        }
    }
}

/// One peak of a spectrum.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SpectralPeak {
    /// Interpolated peak frequency, Hz.
    pub frequency_hz: f64,
    /// Prominence, decades.
    pub prominence_decades: f64,
    /// Value of the spectrum at the peak sample (PSD: (m/s²)²/Hz; gain: (m/s²)²/(N m)²).
    pub value: f64,
}

impl From<Peak> for SpectralPeak {
    fn from(peak: Peak) -> Self {
        SpectralPeak {
            frequency_hz: peak.frequency,
            prominence_decades: peak.prominence,
            value: peak.value,
        }
    }
}

/// Why a spectrum of the experiment could not be analysed.
#[derive(Debug, thiserror::Error)]
pub enum SpectraError {
    /// The PSD estimator failed.
    #[error(transparent)]
    Spectrum(#[from] SpectrumError),
    /// Peak picking failed.
    #[error(transparent)]
    Peaks(#[from] PeakError),
    /// The acceleration and torque records differ in length.
    #[error("spectra: {acceleration} acceleration samples but {torque} torque samples")]
    LengthMismatch {
        /// Acceleration samples.
        acceleration: usize,
        /// Torque samples.
        torque: usize,
    },
    /// The bang-bang width is not a positive multiple of the sample interval's scale.
    #[error("spectra: bang-bang width {width} s and sample interval {step} s give no lobe grid")]
    InvalidGrid {
        /// Bang-bang width `w`, s.
        width: f64,
        /// Sample interval, s.
        step: f64,
    },
}

/// The spectra of one link's end-point acceleration in one run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LinkSpectra {
    /// Raw PSD bin frequencies up to the maximum frequency, Hz (bin 0 excluded; not in JSON,
    /// see `flexarm simulate` for the record).
    #[serde(skip)]
    pub frequency_hz: Vec<f64>,
    /// Raw PSD `P_a`, (m/s²)²/Hz, on [`LinkSpectra::frequency_hz`] (not in JSON).
    #[serde(skip)]
    pub psd: Vec<f64>,
    /// The tallest raw-PSD peaks (of prominence ≥ the minimum), ascending in frequency
    /// (mostly input lobes).
    pub raw_peaks: Vec<SpectralPeak>,
    /// Lobe-centre frequencies `(k + ½)/w`, Hz.
    pub lobe_centre_hz: Vec<f64>,
    /// `P_a / P_τ` at the lobe centres, (m/s²)²/(N m)².
    pub normalised_gain: Vec<f64>,
    /// Peaks of the normalised gain, ascending in frequency.
    pub normalised_peaks: Vec<SpectralPeak>,
    /// Peaks of the free-decay PSD (`t ≥ 2w`), ascending in frequency; empty if the record
    /// ends before the input does.
    pub free_decay_peaks: Vec<SpectralPeak>,
}

/// The zero-padded FFT length: the smallest multiple of the lobe period `round(2w/Δt)`
/// samples that is at least `min_padding_factor` record lengths, so that every lobe centre
/// `(k + ½)/w` and every input zero `k/w` falls on a bin.
pub fn padded_length(
    record_len: usize,
    step: f64,
    width: f64,
    min_padding_factor: f64,
) -> Result<usize, SpectraError> {
    let period = (2.0 * width / step).round();
    if !(period.is_finite() && period >= 2.0) {
        return Err(SpectraError::InvalidGrid { width, step });
    }
    let period = period as usize;
    let least = (min_padding_factor.max(1.0) * record_len as f64).ceil() as usize;
    Ok(least.div_ceil(period) * period)
}

/// Periodogram (rectangular window) of `signal` with its mean removed, zero-padded to
/// `padded_len` samples, scaled to the record length: density in signal unit² / Hz.
pub fn record_psd(
    signal: &[f64],
    step: f64,
    padded_len: usize,
) -> Result<(Vec<f64>, Vec<f64>), SpectraError> {
    let mean = signal.iter().sum::<f64>() / signal.len().max(1) as f64;
    let mut padded: Vec<f64> = signal.iter().map(|x| x - mean).collect();
    padded.resize(padded_len.max(signal.len()), 0.0);
    let psd = periodogram(&padded, step, Window::Rectangular)?;
    // periodogram divides by Σw² = the padded length; the record has only `signal.len()`.
    let scale = padded.len() as f64 / signal.len() as f64;
    let density = psd.density.iter().map(|p| p * scale).collect();
    Ok((psd.frequency, density))
}

/// Peaks of a positive spectrum on `log10`, with the settings' prominence, ascending.
fn log_peaks(
    frequency: &[f64],
    values: &[f64],
    settings: &SpectrumSettings,
    max_peaks: Option<usize>,
) -> Result<Vec<SpectralPeak>, SpectraError> {
    // A bin of exactly zero power (possible only at an exact input zero) has no logarithm;
    // the smallest positive number keeps it a deep valley.
    let positive: Vec<f64> = values.iter().map(|v| v.max(f64::MIN_POSITIVE)).collect();
    let options = PeakOptions {
        min_prominence: settings.min_prominence_decades,
        scale: PeakScale::Logarithmic,
        max_peaks,
        min_frequency: 0.0,
        max_frequency: settings.max_frequency_hz,
    };
    Ok(find_peaks(frequency, &positive, &options)?
        .into_iter()
        .map(SpectralPeak::from)
        .collect())
}

/// The three spectra of one link (see the module doc): `acceleration` is `a_i(t_k)`, m/s²,
/// `torque` the motor torque `τ_1(t_k)`, N m, both sampled every `step` s from `t = 0`;
/// `width` is the bang-bang half-width `w`, s.
pub fn analyse_link(
    acceleration: &[f64],
    torque: &[f64],
    step: f64,
    width: f64,
    settings: &SpectrumSettings,
) -> Result<LinkSpectra, SpectraError> {
    if acceleration.len() != torque.len() {
        return Err(SpectraError::LengthMismatch {
            acceleration: acceleration.len(),
            torque: torque.len(),
        });
    }
    let padded_len = padded_length(acceleration.len(), step, width, settings.min_padding_factor)?;
    let (frequency, response) = record_psd(acceleration, step, padded_len)?;
    let (_, input) = record_psd(torque, step, padded_len)?;
    let resolution = frequency[1] - frequency[0];
    let last_bin = frequency
        .iter()
        .rposition(|&f| f <= settings.max_frequency_hz)
        .unwrap_or(0);
    // Bin 0 is the removed mean; the band starts at the first bin.
    let band = 1..=last_bin.max(1).min(frequency.len() - 1);
    let frequency_hz = frequency[band.clone()].to_vec();
    let psd = response[band].to_vec();
    // The tallest peaks, not the most prominent: the input's zeros make every lobe of the
    // comb deeply prominent, and the tallest lobes are what a reader of the raw PSD sees.
    let mut raw_peaks = log_peaks(&frequency_hz, &psd, settings, None)?;
    raw_peaks.sort_by(|a, b| b.value.total_cmp(&a.value));
    raw_peaks.truncate(settings.raw_peak_count);
    raw_peaks.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));

    let mut lobe_centre_hz = Vec::new();
    let mut normalised_gain = Vec::new();
    for lobe in 0.. {
        let centre = (lobe as f64 + 0.5) / width;
        if centre > settings.max_frequency_hz {
            break;
        }
        let bin = (centre / resolution).round() as usize;
        if bin >= frequency.len() {
            break;
        }
        lobe_centre_hz.push(frequency[bin]);
        normalised_gain.push(response[bin] / input[bin].max(f64::MIN_POSITIVE));
    }
    let normalised_peaks = log_peaks(&lobe_centre_hz, &normalised_gain, settings, None)?;

    // The first sample with t ≥ 2w: the torque is zero from there on.
    let input_end = (2.0 * width / step).ceil() as usize;
    let free_decay_peaks = if acceleration.len() > input_end + 2 {
        let (free_frequency, free_psd) = record_psd(&acceleration[input_end..], step, padded_len)?;
        let free_band = 1..=last_bin.max(1).min(free_frequency.len() - 1);
        log_peaks(
            &free_frequency[free_band.clone()],
            &free_psd[free_band],
            settings,
            None,
        )?
    } else {
        Vec::new()
    };

    Ok(LinkSpectra {
        frequency_hz,
        psd,
        raw_peaks,
        lobe_centre_hz,
        normalised_gain,
        normalised_peaks,
        free_decay_peaks,
    })
}

/// The peak that answers linearised mode `mode` of `natural_hz` (all modes' natural
/// frequencies, Hz): among the peaks nearer to this mode's frequency than to any other
/// mode's, the one nearest to it, if within `tolerance_hz`. A peak so answers at most one
/// mode, the one it is closest to.
pub fn answering_peak(
    peaks: &[SpectralPeak],
    natural_hz: &[f64],
    mode: usize,
    tolerance_hz: f64,
) -> Option<SpectralPeak> {
    let target = *natural_hz.get(mode)?;
    let closest_mode = |frequency: f64| {
        natural_hz
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1 - frequency).abs().total_cmp(&(b.1 - frequency).abs()))
            .map(|(index, _)| index)
    };
    let own: Vec<SpectralPeak> = peaks
        .iter()
        .copied()
        .filter(|peak| closest_mode(peak.frequency_hz) == Some(mode))
        .collect();
    nearest_peak(&own, target, tolerance_hz)
}

/// The peak nearest `target_hz` within `tolerance_hz`, if any.
pub fn nearest_peak(
    peaks: &[SpectralPeak],
    target_hz: f64,
    tolerance_hz: f64,
) -> Option<SpectralPeak> {
    peaks
        .iter()
        .copied()
        .filter(|peak| (peak.frequency_hz - target_hz).abs() <= tolerance_hz)
        .min_by(|a, b| {
            (a.frequency_hz - target_hz)
                .abs()
                .total_cmp(&(b.frequency_hz - target_hz).abs())
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn padded_length_puts_lobe_centres_and_zeros_on_bins() {
        // The paper: 5001 samples of 1 ms, w = 1 s: period 2000 samples, ≥ 15003 → 16000.
        let n = padded_length(5001, 1e-3, 1.0, 3.0).expect("grid");
        assert_eq!(n, 16000);
        let resolution = 1.0 / (n as f64 * 1e-3);
        // 0.5 Hz and 1 Hz are whole numbers of bins.
        assert!(((0.5 / resolution) - (0.5 / resolution).round()).abs() < 1e-9);
        assert!(((1.0 / resolution) - (1.0 / resolution).round()).abs() < 1e-9);
    }

    #[test]
    fn the_bang_bang_torque_has_no_power_at_whole_hertz() {
        let step = 1e-3;
        let torque: Vec<f64> = (0..=5000)
            .map(|k| match k {
                0..1000 => 0.2,
                1000..2000 => -0.2,
                _ => 0.0,
            })
            .collect();
        let (frequency, density) = record_psd(&torque, step, 16000).expect("psd");
        let at = |f: f64| {
            density[frequency
                .iter()
                .position(|&x| (x - f).abs() < 1e-9)
                .unwrap()]
        };
        let lobe = at(2.5);
        for zero in [1.0, 2.0, 3.0, 10.0] {
            assert!(at(zero) < 1e-20 * lobe, "{zero} Hz: {}", at(zero));
        }
    }

    #[test]
    fn a_resonance_shows_in_the_normalised_gain_not_in_the_raw_comb() {
        // A lightly damped 7.3 Hz oscillator driven by the bang-bang torque (semi-implicit
        // Euler at 1 ms is enough for a smooth response).
        let (step, width) = (1e-3, 1.0);
        let omega = std::f64::consts::TAU * 7.3;
        let zeta = 0.05;
        let torque: Vec<f64> = (0..=5000)
            .map(|k| match k {
                0..1000 => 0.2,
                1000..2000 => -0.2,
                _ => 0.0,
            })
            .collect();
        let (mut x, mut v) = (0.0_f64, 0.0_f64);
        let mut acceleration = Vec::with_capacity(torque.len());
        for &u in &torque {
            let a = u - 2.0 * zeta * omega * v - omega * omega * x;
            acceleration.push(a);
            v += step * a;
            x += step * v;
        }
        let spectra = analyse_link(
            &acceleration,
            &torque,
            step,
            width,
            &SpectrumSettings::default(),
        )
        .expect("spectra");
        let resonance = nearest_peak(&spectra.normalised_peaks, 7.3, 1.0).expect("a gain peak");
        assert!((resonance.frequency_hz - 7.3).abs() < 0.5, "{resonance:?}");
        let free = nearest_peak(&spectra.free_decay_peaks, 7.3, 1.0).expect("a free-decay peak");
        assert!((free.frequency_hz - 7.3).abs() < 0.1, "{free:?}");
    }

    #[test]
    fn a_peak_answers_only_the_mode_it_is_closest_to() {
        let peak = |f: f64| SpectralPeak {
            frequency_hz: f,
            prominence_decades: 1.0,
            value: 1.0,
        };
        // 3.6 Hz is within 1 Hz of the 2.8 Hz mode but closer to the 3.8 Hz mode.
        let peaks = [peak(3.6), peak(24.0)];
        let natural = [2.8, 3.8, 23.6, 29.5];
        assert_eq!(answering_peak(&peaks, &natural, 0, 1.0), None);
        assert_eq!(
            answering_peak(&peaks, &natural, 1, 1.0).map(|p| p.frequency_hz),
            Some(3.6)
        );
        assert_eq!(
            answering_peak(&peaks, &natural, 2, 5.9).map(|p| p.frequency_hz),
            Some(24.0)
        );
        assert_eq!(answering_peak(&peaks, &natural, 3, 7.4), None);
        assert_eq!(answering_peak(&peaks, &natural, 9, 1.0), None);
    }

    #[test]
    fn nearest_peak_respects_the_tolerance() {
        let peak = |f: f64| SpectralPeak {
            frequency_hz: f,
            prominence_decades: 1.0,
            value: 1.0,
        };
        let peaks = [peak(2.0), peak(5.0), peak(9.0)];
        assert_eq!(
            nearest_peak(&peaks, 4.0, 1.5).map(|p| p.frequency_hz),
            Some(5.0)
        );
        assert_eq!(nearest_peak(&peaks, 7.0, 1.5), None);
    }
}
