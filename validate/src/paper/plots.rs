//! Figures 2–5 of the paper from a reproduced payload sweep: the joint angles `θ_1(t)`,
//! `θ_2(t)` and the PSDs of the end-point accelerations `a_1`, `a_2` (log scale), one curve
//! per payload, as SVG and PNG with plotters. Text is set in DejaVu Sans, embedded from the
//! `dejavu` crate and registered with plotters' `ab_glyph` font table, so no system font or
//! library is needed.

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;
use rayon::prelude::*;

use crate::paper::PresetReproduction;

/// The font family name the figures use (registered by [`register_fonts`]).
const FONT: &str = "sans-serif";

/// Figure size in pixels (PNG) and user units (SVG).
pub const FIGURE_SIZE: (u32, u32) = (1000, 650);

/// At most this many points per time-series curve (the record is thinned by a whole stride;
/// at 1 ms sampling a stride of 2 still resolves 30 Hz with 16 points per period).
const MAX_CURVE_POINTS: usize = 2600;

/// A PSD axis spans at most this many decades below its largest value (the input's zeros
/// go down to round-off).
const PSD_DECADES: f64 = 10.0;

/// Why a figure could not be drawn or written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The embedded font was rejected by plotters.
    #[error("plots: the embedded DejaVu Sans font could not be registered")]
    Font,
    /// plotters failed to draw or write a figure.
    #[error("plots: cannot draw {path}: {message}")]
    Draw {
        /// The file being drawn.
        path: PathBuf,
        /// plotters' message.
        message: String,
    },
    /// A figure has no data to draw.
    #[error("plots: {title}: no finite data to draw")]
    NoData {
        /// The figure's title.
        title: String,
    },
}

/// Where the legend goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LegendPosition {
    /// Top right corner.
    UpperRight,
    /// Bottom right corner.
    LowerRight,
    /// Top left corner.
    UpperLeft,
}

/// One labelled curve.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// Legend entry.
    pub label: String,
    /// Abscissae (unit of the x axis).
    pub x: Vec<f64>,
    /// Ordinates (unit of the y axis).
    pub y: Vec<f64>,
}

/// A line chart.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// Title above the chart.
    pub title: String,
    /// x-axis description with unit.
    pub x_label: String,
    /// y-axis description with unit.
    pub y_label: String,
    /// Logarithmic y axis (positive values only).
    pub log_y: bool,
    /// Where the legend goes.
    pub legend: LegendPosition,
    /// Mark every point with a dot (for sparsely sampled curves).
    pub markers: bool,
    /// The curves, drawn in order.
    pub curves: Vec<Curve>,
}

/// Registers DejaVu Sans as the figures' font (once per process).
pub fn register_fonts() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_ok()
            && plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold()).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(PlotError::Font)
    }
}

/// Six colours that stay distinct in print and for common colour-vision deficiencies
/// (Okabe–Ito, without yellow).
const COLOURS: [RGBColor; 6] = [
    RGBColor(0, 0, 0),
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
];

/// The colour of curve `index`.
fn colour(index: usize) -> RGBColor {
    COLOURS[index % COLOURS.len()]
}

/// Every `stride`-th point, with the last point kept, so a curve has at most `limit` points.
fn thinned(values: &[f64], limit: usize) -> Vec<f64> {
    let stride = values.len().div_ceil(limit.max(1)).max(1);
    let mut out: Vec<f64> = values.iter().step_by(stride).copied().collect();
    if !(values.len() - 1).is_multiple_of(stride) {
        if let Some(&last) = values.last() {
            out.push(last);
        }
    }
    out
}

/// Figures 2–5 of one preset's sweep, each with its file stem: `fig2` (θ_1), `fig3` (θ_2),
/// `fig4`, `fig5` (PSD of a_1, a_2), and the supplements `fig4_normalised`,
/// `fig5_normalised` (the PSD divided by the input's at the input's lobe centres, Table
/// III's "reproduced" estimate).
pub fn paper_figures(preset: &PresetReproduction) -> Vec<(String, Figure)> {
    let payload_label = |kg: f64| format!("{:.0} g payload", kg * 1e3);
    let angles = |link: usize, number: usize| Figure {
        title: format!(
            "Fig. {number}. Angular position of link {} (tip loads: {})",
            link + 1,
            preset.preset
        ),
        x_label: "time t (s)".to_string(),
        y_label: format!("θ{} (rad)", link + 1),
        log_y: false,
        legend: if link == 0 {
            LegendPosition::UpperLeft
        } else {
            LegendPosition::LowerRight
        },
        markers: false,
        curves: preset
            .runs
            .iter()
            .map(|run| Curve {
                label: payload_label(run.payload_kg),
                x: thinned(&run.time_s, MAX_CURVE_POINTS),
                y: thinned(&run.joint_angles[link], MAX_CURVE_POINTS),
            })
            .collect(),
    };
    let spectra = |link: usize, number: usize| Figure {
        title: format!(
            "Fig. {number}. PSD of the end-point acceleration of link {} (tip loads: {})",
            link + 1,
            preset.preset
        ),
        x_label: "frequency f (Hz)".to_string(),
        y_label: format!("PSD of a{} ((m/s²)²/Hz)", link + 1),
        log_y: true,
        legend: LegendPosition::UpperRight,
        markers: false,
        curves: preset
            .runs
            .iter()
            .map(|run| Curve {
                label: payload_label(run.payload_kg),
                x: run.links[link].spectra.frequency_hz.clone(),
                y: run.links[link].spectra.psd.clone(),
            })
            .collect(),
    };
    let normalised = |link: usize, number: usize| Figure {
        title: format!(
            "Fig. {number} normalised: PSD of a{} / PSD of τ at the input's lobe centres ({})",
            link + 1,
            preset.preset
        ),
        x_label: "frequency f (Hz)".to_string(),
        y_label: "P_a / P_τ ((m/s²)²/(N m)²)".to_string(),
        log_y: true,
        legend: LegendPosition::UpperRight,
        markers: true,
        curves: preset
            .runs
            .iter()
            .map(|run| Curve {
                label: payload_label(run.payload_kg),
                x: run.links[link].spectra.lobe_centre_hz.clone(),
                y: run.links[link].spectra.normalised_gain.clone(),
            })
            .collect(),
    };
    vec![
        ("fig2".to_string(), angles(0, 2)),
        ("fig3".to_string(), angles(1, 3)),
        ("fig4".to_string(), spectra(0, 4)),
        ("fig5".to_string(), spectra(1, 5)),
        ("fig4_normalised".to_string(), normalised(0, 4)),
        ("fig5_normalised".to_string(), normalised(1, 5)),
    ]
}

/// Writes the figures of [`paper_figures`] into `directory` as `<stem><suffix>.svg` and
/// `.png`, in parallel; returns the files written.
pub fn write_paper_figures(
    preset: &PresetReproduction,
    directory: &Path,
    suffix: &str,
) -> Result<Vec<PathBuf>, PlotError> {
    let figures = paper_figures(preset);
    let jobs: Vec<(PathBuf, &Figure, bool)> = figures
        .iter()
        .flat_map(|(stem, figure)| {
            [
                (directory.join(format!("{stem}{suffix}.svg")), figure, true),
                (directory.join(format!("{stem}{suffix}.png")), figure, false),
            ]
        })
        .collect();
    jobs.par_iter()
        .map(|(path, figure, svg)| {
            if *svg {
                render_svg(figure, path)?;
            } else {
                render_png(figure, path)?;
            }
            Ok(path.clone())
        })
        .collect()
}

/// Draws `figure` as an SVG file.
pub fn render_svg(figure: &Figure, path: &Path) -> Result<(), PlotError> {
    register_fonts()?;
    let root = SVGBackend::new(path, FIGURE_SIZE).into_drawing_area();
    draw(&root, figure, path)?;
    root.present().map_err(|error| draw_error(path, error))
}

/// Draws `figure` as a PNG file.
pub fn render_png(figure: &Figure, path: &Path) -> Result<(), PlotError> {
    register_fonts()?;
    let root = BitMapBackend::new(path, FIGURE_SIZE).into_drawing_area();
    draw(&root, figure, path)?;
    root.present().map_err(|error| draw_error(path, error))
}

fn draw_error(path: &Path, error: impl std::fmt::Display) -> PlotError {
    PlotError::Draw {
        path: path.to_path_buf(),
        message: error.to_string(),
    }
}

/// `[min, max]` of the finite (and, for a log axis, positive) values of every curve.
fn extent<'a>(values: impl Iterator<Item = &'a f64>, positive_only: bool) -> Option<(f64, f64)> {
    values
        .copied()
        .filter(|v| v.is_finite() && (!positive_only || *v > 0.0))
        .fold(None, |range, v| match range {
            None => Some((v, v)),
            Some((low, high)) => Some((low.min(v), high.max(v))),
        })
}

/// The span `end − start` of an axis range.
fn axis_span(range: &Range<f64>) -> f64 {
    (range.end - range.start).abs()
}

/// A tick label with as many decimals as an axis spanning `span` needs (two significant
/// digits of the span), without trailing zeros: 0.02, not 0.020000000000000004.
fn tick_label(value: f64, span: f64) -> String {
    let decimals = if span > 0.0 && span.is_finite() {
        (2.0 - span.log10().floor()).clamp(0.0, 12.0) as usize
    } else {
        3
    };
    let text = format!("{value:.decimals$}");
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    };
    if text == "-0" {
        "0".to_string()
    } else {
        text
    }
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    figure: &Figure,
    path: &Path,
) -> Result<(), PlotError> {
    let no_data = || PlotError::NoData {
        title: figure.title.clone(),
    };
    let (x_min, x_max) =
        extent(figure.curves.iter().flat_map(|c| c.x.iter()), false).ok_or_else(no_data)?;
    let (y_min, y_max) =
        extent(figure.curves.iter().flat_map(|c| c.y.iter()), figure.log_y).ok_or_else(no_data)?;
    let x_range = x_min..if x_max > x_min { x_max } else { x_min + 1.0 };
    if figure.log_y {
        let low = y_min.max(y_max * 10f64.powf(-PSD_DECADES));
        // Whole decades, so the axis starts and ends on a labelled tick.
        let (low, high) = (
            10f64.powf(low.log10().floor()),
            10f64.powf(y_max.log10().ceil()),
        );
        draw_chart(root, figure, path, x_range, (low..high).log_scale())
    } else {
        let span = (y_max - y_min).max(1e-12);
        let margin = 0.05 * span;
        draw_chart(
            root,
            figure,
            path,
            x_range,
            (y_min - margin)..(y_max + margin),
        )
    }
}

fn draw_chart<DB, Y>(
    root: &DrawingArea<DB, Shift>,
    figure: &Figure,
    path: &Path,
    x_range: Range<f64>,
    y_range: Y,
) -> Result<(), PlotError>
where
    DB: DrawingBackend,
    Y: AsRangedCoord<Value = f64>,
    Y::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let failed = |error: DrawingAreaErrorKind<DB::ErrorType>| draw_error(path, error);
    root.fill(&WHITE).map_err(failed)?;
    let mut chart = ChartBuilder::on(root)
        .caption(&figure.title, (FONT, 22).into_font().style(FontStyle::Bold))
        .margin(16)
        .x_label_area_size(52)
        .y_label_area_size(86)
        .build_cartesian_2d(x_range, y_range)
        .map_err(failed)?;
    let log_label = |value: &f64| format!("{value:.0e}");
    let x_span = axis_span(&chart.x_range());
    let y_span = axis_span(&chart.y_range());
    let x_label = move |value: &f64| tick_label(*value, x_span);
    let linear_label = move |value: &f64| tick_label(*value, y_span);
    let y_formatter: &dyn Fn(&f64) -> String = if figure.log_y {
        &log_label
    } else {
        &linear_label
    };
    chart
        .configure_mesh()
        .x_label_formatter(&x_label)
        .x_desc(figure.x_label.as_str())
        .y_desc(figure.y_label.as_str())
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .y_label_formatter(y_formatter)
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(failed)?;
    for (index, curve) in figure.curves.iter().enumerate() {
        let style = colour(index).stroke_width(2);
        let points = curve
            .x
            .iter()
            .zip(&curve.y)
            .filter(|(x, y)| x.is_finite() && y.is_finite() && (!figure.log_y || **y > 0.0))
            .map(|(&x, &y)| (x, y));
        let points: Vec<(f64, f64)> = points.collect();
        if figure.markers {
            chart
                .draw_series(
                    points
                        .iter()
                        .map(|&point| Circle::new(point, 3, colour(index).filled())),
                )
                .map_err(failed)?;
        }
        chart
            .draw_series(LineSeries::new(points, style))
            .map_err(failed)?
            .label(curve.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
    }
    let position = match figure.legend {
        LegendPosition::UpperRight => SeriesLabelPosition::UpperRight,
        LegendPosition::LowerRight => SeriesLabelPosition::LowerRight,
        LegendPosition::UpperLeft => SeriesLabelPosition::UpperLeft,
    };
    chart
        .configure_series_labels()
        .position(position)
        .label_font((FONT, 15))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()
        .map_err(failed)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_the_ends_and_the_limit() {
        let values: Vec<f64> = (0..=5000).map(f64::from).collect();
        let thin = thinned(&values, 2600);
        assert!(thin.len() <= 2601, "{}", thin.len());
        assert_eq!(thin.first(), Some(&0.0));
        assert_eq!(thin.last(), Some(&5000.0));
    }

    #[test]
    fn tick_labels_have_the_decimals_the_axis_needs() {
        assert_eq!(tick_label(0.020000000000000004, 0.2), "0.02");
        assert_eq!(tick_label(-0.000000000000001, 0.2), "0");
        assert_eq!(tick_label(10.0, 100.0), "10");
        assert_eq!(tick_label(2.5, 5.0), "2.5");
    }

    #[test]
    fn a_figure_renders_to_svg_with_its_text() {
        let figure = Figure {
            title: "Test θ figure".to_string(),
            x_label: "time t (s)".to_string(),
            y_label: "PSD ((m/s²)²/Hz)".to_string(),
            log_y: true,
            legend: LegendPosition::UpperRight,
            markers: true,
            curves: vec![Curve {
                label: "0 g payload".to_string(),
                x: vec![1.0, 2.0, 3.0],
                y: vec![1e-3, 1e-1, 1e-5],
            }],
        };
        let path =
            std::env::temp_dir().join(format!("flexarm_plot_test_{}.svg", std::process::id()));
        render_svg(&figure, &path).expect("svg");
        let text = std::fs::read_to_string(&path).expect("svg text");
        let _ = std::fs::remove_file(&path);
        for expected in ["Test θ figure", "time t (s)", "0 g payload", "1e-3"] {
            assert!(text.contains(expected), "missing {expected:?}");
        }
    }

    #[test]
    fn a_figure_without_data_is_an_error() {
        let figure = Figure {
            title: "empty".to_string(),
            x_label: String::new(),
            y_label: String::new(),
            log_y: false,
            legend: LegendPosition::UpperRight,
            markers: false,
            curves: vec![],
        };
        let path = std::env::temp_dir().join("flexarm_plot_empty.svg");
        assert!(matches!(
            render_svg(&figure, &path),
            Err(PlotError::NoData { .. })
        ));
    }
}
