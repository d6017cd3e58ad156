//! Peak picking in a sampled spectrum by topographic prominence (the definition of
//! `scipy.signal.find_peaks` / `peak_prominences` without a window length), with parabolic
//! interpolation of the peak frequency from the three samples around each peak.
//!
//! A peak is a local maximum (a flat top counts once, at its middle sample; the two end
//! samples are never peaks). Its prominence is its height above the higher of its two
//! bases, where each base is the lowest sample between the peak and the nearest strictly
//! higher sample on that side (or the end of the data).
//!
//! For PSDs, which span many decades, use [`PeakScale::Logarithmic`]: prominence is then
//! measured in decades of `log10 y`, and the parabola is fitted to `log y` — exact for a
//! Gaussian-shaped peak and close to the Hann window's main lobe.

/// The scale on which prominence and the interpolating parabola are computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PeakScale {
    /// On the values as given (prominence in the values' unit).
    Linear,
    /// On `log10` of the values (prominence in decades); all values must be positive.
    Logarithmic,
}

/// Which peaks to report.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PeakOptions {
    /// Minimum prominence, in the unit of [`PeakOptions::scale`] (decades for logarithmic).
    pub min_prominence: f64,
    /// Scale for prominence and interpolation.
    pub scale: PeakScale,
    /// Keep at most this many peaks, the most prominent ones (`None`: all).
    pub max_peaks: Option<usize>,
    /// Lowest bin frequency a reported peak may have, Hz (prominence still sees all data).
    pub min_frequency: f64,
    /// Highest bin frequency a reported peak may have, Hz.
    pub max_frequency: f64,
}

impl Default for PeakOptions {
    /// Every peak on a logarithmic scale, over all frequencies.
    fn default() -> Self {
        PeakOptions {
            min_prominence: 0.0,
            scale: PeakScale::Logarithmic,
            max_peaks: None,
            min_frequency: 0.0,
            max_frequency: f64::INFINITY,
        }
    }
}

/// One spectral peak.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Peak {
    /// Index of the peak sample (middle of a flat top).
    pub index: usize,
    /// Frequency of the peak sample, Hz.
    pub bin_frequency: f64,
    /// Interpolated peak frequency (vertex of the parabola through the peak sample and its
    /// two neighbours, on the chosen scale), Hz.
    pub frequency: f64,
    /// Value at the peak sample (input unit).
    pub value: f64,
    /// Value at the parabola's vertex (input unit).
    pub interpolated_value: f64,
    /// Prominence, in the unit of the scale (decades for logarithmic).
    pub prominence: f64,
    /// Index of the lowest sample on the left between the peak and higher ground.
    pub left_base: usize,
    /// Index of the lowest sample on the right between the peak and higher ground.
    pub right_base: usize,
}

/// Why peaks could not be picked.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PeakError {
    /// `frequency` and `values` differ in length.
    #[error("peaks: {frequencies} frequencies but {values} values")]
    LengthMismatch {
        /// Number of frequencies.
        frequencies: usize,
        /// Number of values.
        values: usize,
    },
    /// A frequency or value is NaN or infinite.
    #[error("peaks: {what} at sample {} is not finite ({value})", .index + 1)]
    NotFinite {
        /// `frequency` or `value`.
        what: &'static str,
        /// Sample index, from 0 (the message numbers samples from 1).
        index: usize,
        /// The number.
        value: f64,
    },
    /// Frequencies do not strictly increase.
    #[error(
        "peaks: frequency at sample {} does not exceed the previous one",
        .index + 1
    )]
    FrequenciesNotIncreasing {
        /// Sample index, from 0 (the message numbers samples from 1).
        index: usize,
    },
    /// A value is not positive on a logarithmic scale.
    #[error(
        "peaks: value {value} at sample {} is not positive, so it has no logarithm",
        .index + 1
    )]
    NonPositiveForLogarithm {
        /// Sample index, from 0 (the message numbers samples from 1).
        index: usize,
        /// The value.
        value: f64,
    },
    /// An option is out of range.
    #[error("peaks: invalid option {field} = {value}")]
    InvalidOption {
        /// The option name.
        field: &'static str,
        /// Its value.
        value: f64,
    },
}

/// Peaks of `values(frequency)` by prominence, ascending in frequency.
pub fn find_peaks(
    frequency: &[f64],
    values: &[f64],
    options: &PeakOptions,
) -> Result<Vec<Peak>, PeakError> {
    if frequency.len() != values.len() {
        return Err(PeakError::LengthMismatch {
            frequencies: frequency.len(),
            values: values.len(),
        });
    }
    if !(options.min_prominence >= 0.0 && options.min_prominence.is_finite()) {
        return Err(PeakError::InvalidOption {
            field: "min_prominence",
            value: options.min_prominence,
        });
    }
    if options.min_frequency.is_nan() || options.max_frequency.is_nan() {
        return Err(PeakError::InvalidOption {
            field: "min_frequency/max_frequency",
            value: f64::NAN,
        });
    }
    for (index, (&f, &v)) in frequency.iter().zip(values).enumerate() {
        for (what, number) in [("frequency", f), ("value", v)] {
            if !number.is_finite() {
                return Err(PeakError::NotFinite {
                    what,
                    index,
                    value: number,
                });
            }
        }
        if index > 0 && f <= frequency[index - 1] {
            return Err(PeakError::FrequenciesNotIncreasing { index });
        }
        if options.scale == PeakScale::Logarithmic && v <= 0.0 {
            return Err(PeakError::NonPositiveForLogarithm { index, value: v });
        }
    }
    let scaled: Vec<f64> = match options.scale {
        PeakScale::Linear => values.to_vec(),
        PeakScale::Logarithmic => values.iter().map(|v| v.log10()).collect(),
    };

    let mut peaks: Vec<Peak> = local_maxima(&scaled)
        .into_iter()
        .filter(|&i| frequency[i] >= options.min_frequency && frequency[i] <= options.max_frequency)
        .map(|i| {
            let (prominence, left_base, right_base) = prominence(&scaled, i);
            let (frequency_at_vertex, vertex) = parabolic_vertex(
                [frequency[i - 1], frequency[i], frequency[i + 1]],
                [scaled[i - 1], scaled[i], scaled[i + 1]],
            );
            let interpolated_value = match options.scale {
                PeakScale::Linear => vertex,
                PeakScale::Logarithmic => 10f64.powf(vertex),
            };
            Peak {
                index: i,
                bin_frequency: frequency[i],
                frequency: frequency_at_vertex,
                value: values[i],
                interpolated_value,
                prominence,
                left_base,
                right_base,
            }
        })
        .filter(|peak| peak.prominence >= options.min_prominence)
        .collect();

    if let Some(limit) = options.max_peaks {
        peaks.sort_by(|a, b| {
            b.prominence
                .total_cmp(&a.prominence)
                .then(a.index.cmp(&b.index))
        });
        peaks.truncate(limit);
        peaks.sort_by_key(|peak| peak.index);
    }
    Ok(peaks)
}

/// Indices of local maxima; a flat top bounded by lower samples counts once, at its middle
/// (rounded down, as scipy does). End samples are never maxima.
fn local_maxima(y: &[f64]) -> Vec<usize> {
    let mut maxima = Vec::new();
    let n = y.len();
    let mut i = 1;
    while i + 1 < n {
        if y[i - 1] < y[i] {
            // Walk to the end of a possible flat top.
            let mut ahead = i + 1;
            while ahead + 1 < n && y[ahead] == y[i] {
                ahead += 1;
            }
            if y[ahead] < y[i] {
                maxima.push((i + ahead - 1) / 2);
                i = ahead;
                continue;
            }
        }
        i += 1;
    }
    maxima
}

/// `(prominence, left_base, right_base)` of the peak at `peak`.
fn prominence(y: &[f64], peak: usize) -> (f64, usize, usize) {
    let height = y[peak];
    let mut left_base = peak;
    let mut left_min = height;
    let mut i = peak;
    while i > 0 && y[i - 1] <= height {
        i -= 1;
        if y[i] < left_min {
            left_min = y[i];
            left_base = i;
        }
    }
    let mut right_base = peak;
    let mut right_min = height;
    let mut i = peak;
    while i + 1 < y.len() && y[i + 1] <= height {
        i += 1;
        if y[i] < right_min {
            right_min = y[i];
            right_base = i;
        }
    }
    (height - left_min.max(right_min), left_base, right_base)
}

/// Vertex `(x, y)` of the parabola through three points with `x[0] < x[1] < x[2]` and
/// `y[1]` the largest (uneven spacing allowed, e.g. across masked bins); `(x[1], y[1])` when
/// the points are collinear or the parabola opens upwards (a flat top).
fn parabolic_vertex(x: [f64; 3], y: [f64; 3]) -> (f64, f64) {
    // y = y1 + B u + A u² in u = x − x1, through u = left < 0 and u = right > 0.
    let (left, right) = (x[0] - x[1], x[2] - x[1]);
    let (left_slope, right_slope) = ((y[0] - y[1]) / left, (y[2] - y[1]) / right);
    let curvature = (left_slope - right_slope) / (left - right);
    if curvature >= 0.0 || !curvature.is_finite() {
        return (x[1], y[1]);
    }
    let slope = left_slope - curvature * left;
    // y1 is the largest sample, so the vertex lies between the outer points; the clamp only
    // guards against round-off.
    let offset = (-slope / (2.0 * curvature)).clamp(left, right);
    (
        x[1] + offset,
        y[1] + slope * offset + curvature * offset * offset,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::spectrum::{periodogram, Window};

    fn linear(min_prominence: f64) -> PeakOptions {
        PeakOptions {
            min_prominence,
            scale: PeakScale::Linear,
            ..PeakOptions::default()
        }
    }

    #[test]
    fn prominence_is_height_above_the_higher_base_as_in_scipy() {
        // scipy's bases are the lowest samples nearest the peak: for the peak at 3 the left
        // minimum 0 occurs at 2 and at 0, and the base is 2.
        let x = [0.0, 1.0, 0.0, 3.0, 1.0, 2.0, 0.0];
        let f: Vec<f64> = (0..x.len()).map(|k| k as f64).collect();
        let peaks = find_peaks(&f, &x, &linear(0.0)).expect("peaks");
        let summary: Vec<(usize, f64, usize, usize)> = peaks
            .iter()
            .map(|p| (p.index, p.prominence, p.left_base, p.right_base))
            .collect();
        assert_eq!(
            summary,
            vec![(1, 1.0, 0, 2), (3, 3.0, 2, 6), (5, 1.0, 4, 6)]
        );
        let prominent = find_peaks(&f, &x, &linear(1.5)).expect("peaks");
        assert_eq!(prominent.len(), 1);
        assert_eq!(prominent[0].index, 3);
    }

    #[test]
    fn flat_top_counts_once_at_its_middle_and_edges_are_not_peaks() {
        let f: Vec<f64> = (0..7).map(f64::from).collect();
        let odd =
            find_peaks(&f, &[5.0, 0.0, 2.0, 2.0, 2.0, 0.0, 5.0], &linear(0.0)).expect("peaks");
        assert_eq!(odd.len(), 1);
        assert_eq!(odd[0].index, 3);
        assert_eq!(odd[0].frequency, 3.0, "flat top: no interpolation offset");
        let even =
            find_peaks(&f[..6], &[0.0, 2.0, 2.0, 0.0, 1.0, 1.0], &linear(0.0)).expect("peaks");
        assert_eq!(even.iter().map(|p| p.index).collect::<Vec<_>>(), vec![1]);
    }

    #[test]
    fn parabolic_interpolation_is_exact_for_a_gaussian_on_the_log_scale() {
        let centre = 7.37;
        let f: Vec<f64> = (0..40).map(|k| 0.5 * f64::from(k)).collect();
        let y: Vec<f64> = f
            .iter()
            .map(|&x| 3.0 * (-(x - centre).powi(2) / 2.0).exp())
            .collect();
        let peaks = find_peaks(&f, &y, &PeakOptions::default()).expect("peaks");
        assert_eq!(peaks.len(), 1);
        assert!((peaks[0].frequency - centre).abs() < 1e-12, "{peaks:?}");
        assert!((peaks[0].interpolated_value - 3.0).abs() < 1e-12);
        assert_eq!(peaks[0].bin_frequency, 7.5);
    }

    #[test]
    fn parabolic_interpolation_handles_uneven_spacing() {
        // A log-Gaussian sampled on an uneven grid: the log-parabola through any three
        // points is the Gaussian's own, so the vertex is exact.
        let centre: f64 = 2.3;
        let f: [f64; 8] = [0.0, 0.7, 1.1, 2.0, 2.9, 3.1, 4.4, 5.0];
        let y: Vec<f64> = f.iter().map(|&x| (-(x - centre).powi(2)).exp()).collect();
        let peaks = find_peaks(&f, &y, &PeakOptions::default()).expect("peaks");
        assert_eq!(peaks.len(), 1);
        assert_eq!(peaks[0].bin_frequency, 2.0);
        assert!((peaks[0].frequency - centre).abs() < 1e-12, "{peaks:?}");
        assert!((peaks[0].interpolated_value - 1.0).abs() < 1e-12);
    }

    #[test]
    fn two_tones_in_noise_are_recovered_within_one_bin() {
        // 3 Hz and 27 Hz in a 4.9 s record (Δf = 0.204 Hz, so neither tone sits on a bin)
        // with deterministic noise 40 dB below the weaker tone.
        let interval = 1e-3;
        let n = 4900;
        let noise = crate::analysis::spectrum::tests::lcg_noise(n, 42);
        let signal: Vec<f64> = (0..n)
            .map(|k| {
                let t = k as f64 * interval;
                (std::f64::consts::TAU * 3.0 * t).sin()
                    + 0.3 * (std::f64::consts::TAU * 27.0 * t).sin()
                    + 0.003 * noise[k]
            })
            .collect();
        let psd = periodogram(&signal, interval, Window::Hann).expect("psd");
        let options = PeakOptions {
            max_peaks: Some(2),
            min_frequency: 0.5,
            ..PeakOptions::default()
        };
        let peaks = find_peaks(&psd.frequency, &psd.density, &options).expect("peaks");
        assert_eq!(peaks.len(), 2);
        for (peak, tone) in peaks.iter().zip([3.0, 27.0]) {
            assert!(
                (peak.frequency - tone).abs() < psd.resolution,
                "tone {tone} Hz found at {} Hz (bin {} Hz)",
                peak.frequency,
                peak.bin_frequency
            );
            assert!(
                (peak.frequency - tone).abs() <= (peak.bin_frequency - tone).abs(),
                "interpolation moved the {tone} Hz estimate away from the tone"
            );
            assert!(
                peak.prominence > 3.0,
                "{tone} Hz: {} decades",
                peak.prominence
            );
        }
    }

    #[test]
    fn invalid_peak_inputs_are_errors() {
        assert!(matches!(
            find_peaks(&[0.0, 1.0], &[1.0], &PeakOptions::default()),
            Err(PeakError::LengthMismatch { .. })
        ));
        assert!(matches!(
            find_peaks(&[0.0, 1.0, 2.0], &[1.0, 0.0, 1.0], &PeakOptions::default()),
            Err(PeakError::NonPositiveForLogarithm { index: 1, .. })
        ));
        assert!(matches!(
            find_peaks(&[0.0, 0.0], &[1.0, 1.0], &linear(0.0)),
            Err(PeakError::FrequenciesNotIncreasing { index: 1 })
        ));
        assert!(matches!(
            find_peaks(&[0.0, 1.0], &[1.0, f64::INFINITY], &linear(0.0)),
            Err(PeakError::NotFinite {
                what: "value",
                index: 1,
                ..
            })
        ));
        assert!(matches!(
            find_peaks(&[0.0], &[1.0], &linear(-1.0)),
            Err(PeakError::InvalidOption {
                field: "min_prominence",
                ..
            })
        ));
    }
}
