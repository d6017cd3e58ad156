//! Line charts: labelled curves on linear or logarithmic axes, with a legend, alone or as a
//! grid of charts under one title ([`Panels`]). The paper's Figures 2–5 (`paper::plots`) and
//! the mode-shape figures ([`super::modes`]) are charts; the accuracy study's error figures
//! ([`super::accuracy`]) are grids of them.

use std::ops::Range;

use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::{colour, DrawError, Picture, FONT};

/// Chart size in pixels (PNG) and user units (SVG).
pub const FIGURE_SIZE: (u32, u32) = (1000, 650);

/// A logarithmic axis spans at most this many decades below its largest value (a PSD's
/// zeros go down to round-off).
const LOG_DECADES: f64 = 10.0;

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

impl Picture for Figure {
    fn size(&self) -> (u32, u32) {
        FIGURE_SIZE
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let no_data = || DrawError::NoData(self.title.clone());
        let (x_min, x_max) =
            extent(self.curves.iter().flat_map(|c| c.x.iter()), false).ok_or_else(no_data)?;
        let (y_min, y_max) =
            extent(self.curves.iter().flat_map(|c| c.y.iter()), self.log_y).ok_or_else(no_data)?;
        let x_range = x_min..if x_max > x_min { x_max } else { x_min + 1.0 };
        if self.log_y {
            let low = y_min.max(y_max * 10f64.powf(-LOG_DECADES));
            // Whole decades, so the axis starts and ends on a labelled tick.
            let (low, high) = (
                10f64.powf(low.log10().floor()),
                10f64.powf(y_max.log10().ceil()),
            );
            self.draw_chart(root, x_range, (low..high).log_scale())
        } else {
            let span = (y_max - y_min).max(1e-12);
            let margin = 0.05 * span;
            self.draw_chart(root, x_range, (y_min - margin)..(y_max + margin))
        }
    }
}

/// Abscissae that are all whole numbers spanning at most this much get one tick per whole
/// number (a mode count is never 1.5).
const MAX_INTEGER_TICK_SPAN: f64 = 20.0;

impl Figure {
    /// One x tick per whole number when every abscissa is a whole number and they span at
    /// most [`MAX_INTEGER_TICK_SPAN`]; `None` leaves the ticks to plotters.
    fn integer_x_ticks(&self) -> Option<usize> {
        let (low, high) = extent(self.curves.iter().flat_map(|c| c.x.iter()), false)?;
        let whole = self
            .curves
            .iter()
            .flat_map(|c| c.x.iter())
            .all(|x| !x.is_finite() || x.fract() == 0.0);
        let span = high - low;
        (whole && (1.0..=MAX_INTEGER_TICK_SPAN).contains(&span)).then(|| span as usize + 1)
    }

    fn draw_chart<DB, Y>(
        &self,
        root: &DrawingArea<DB, Shift>,
        x_range: Range<f64>,
        y_range: Y,
    ) -> Result<(), DrawError>
    where
        DB: DrawingBackend,
        Y: AsRangedCoord<Value = f64>,
        Y::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
    {
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, (FONT, 22).into_font().style(FontStyle::Bold))
            .margin(16)
            .x_label_area_size(52)
            .y_label_area_size(86)
            .build_cartesian_2d(x_range, y_range)?;
        let log_label = |value: &f64| format!("{value:.0e}");
        let x_span = axis_span(&chart.x_range());
        let y_span = axis_span(&chart.y_range());
        let x_label = move |value: &f64| tick_label(*value, x_span);
        let linear_label = move |value: &f64| tick_label(*value, y_span);
        let y_formatter: &dyn Fn(&f64) -> String = if self.log_y {
            &log_label
        } else {
            &linear_label
        };
        let mut mesh = chart.configure_mesh();
        if let Some(count) = self.integer_x_ticks() {
            mesh.x_labels(count);
        }
        mesh.x_label_formatter(&x_label)
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 17))
            .y_label_formatter(y_formatter)
            .light_line_style(RGBColor(235, 235, 235))
            .draw()?;
        for (index, curve) in self.curves.iter().enumerate() {
            let style = colour(index).stroke_width(2);
            let points: Vec<(f64, f64)> = curve
                .x
                .iter()
                .zip(&curve.y)
                .filter(|(x, y)| x.is_finite() && y.is_finite() && (!self.log_y || **y > 0.0))
                .map(|(&x, &y)| (x, y))
                .collect();
            if self.markers {
                chart.draw_series(
                    points
                        .iter()
                        .map(|&point| Circle::new(point, 3, colour(index).filled())),
                )?;
            }
            chart
                .draw_series(LineSeries::new(points, style))?
                .label(curve.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
        }
        let position = match self.legend {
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
            .draw()?;
        Ok(())
    }
}

/// Size of a grid of charts, pixels (PNG) and user units (SVG).
pub const PANELS_SIZE: (u32, u32) = (1400, 1000);

/// Several charts in a grid under one title (the accuracy study's error figure).
#[derive(Clone, Debug, PartialEq)]
pub struct Panels {
    /// Title above the grid.
    pub title: String,
    /// Charts per row (the rows follow from the chart count).
    pub columns: usize,
    /// The charts, row by row.
    pub charts: Vec<Figure>,
}

impl Picture for Panels {
    fn size(&self) -> (u32, u32) {
        PANELS_SIZE
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        if self.charts.is_empty() {
            return Err(DrawError::NoData(self.title.clone()));
        }
        root.fill(&WHITE)?;
        let body = root.titled(&self.title, (FONT, 26).into_font().style(FontStyle::Bold))?;
        let columns = self.columns.max(1);
        let rows = self.charts.len().div_ceil(columns);
        for (area, chart) in body.split_evenly((rows, columns)).iter().zip(&self.charts) {
            chart.draw(area)?;
        }
        Ok(())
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
pub fn tick_label(value: f64, span: f64) -> String {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::figures::{render_svg, PlotError};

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
    #[test]
    fn panels_render_every_chart_under_one_title() {
        let chart = |title: &str| Figure {
            title: title.to_string(),
            x_label: "modes per link".to_string(),
            y_label: "error".to_string(),
            log_y: true,
            legend: LegendPosition::UpperRight,
            markers: true,
            curves: vec![Curve {
                label: "physical".to_string(),
                x: vec![1.0, 2.0, 3.0],
                y: vec![1e-1, 1e-3, 1e-5],
            }],
        };
        let panels = Panels {
            title: "Grid title".to_string(),
            columns: 2,
            charts: vec![
                chart("first chart"),
                chart("second chart"),
                chart("third chart"),
            ],
        };
        let path =
            std::env::temp_dir().join(format!("flexarm_panels_test_{}.svg", std::process::id()));
        render_svg(&panels, &path).expect("svg");
        let text = std::fs::read_to_string(&path).expect("svg text");
        let _ = std::fs::remove_file(&path);
        for expected in ["Grid title", "first chart", "second chart", "third chart"] {
            assert!(text.contains(expected), "missing {expected:?}");
        }
        let empty = Panels {
            charts: vec![],
            ..panels
        };
        assert!(matches!(
            render_svg(&empty, &path),
            Err(PlotError::NoData { .. })
        ));
    }
    #[test]
    fn whole_number_abscissae_get_one_tick_per_whole_number() {
        let figure = Figure {
            title: "ticks".to_string(),
            x_label: String::new(),
            y_label: String::new(),
            log_y: false,
            legend: LegendPosition::UpperRight,
            markers: false,
            curves: vec![Curve {
                label: "curve".to_string(),
                x: vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
                y: vec![0.5, 0.25, 0.125, 0.0625, 0.03125, 0.015625],
            }],
        };
        assert_eq!(figure.integer_x_ticks(), Some(6));
        let path =
            std::env::temp_dir().join(format!("flexarm_ticks_test_{}.svg", std::process::id()));
        render_svg(&figure, &path).expect("svg");
        let text = std::fs::read_to_string(&path).expect("svg text");
        let _ = std::fs::remove_file(&path);
        // The text nodes, one per label.
        let labels: Vec<&str> = text
            .split("<text")
            .skip(1)
            .filter_map(|node| node.split_once('>'))
            .filter_map(|(_, rest)| rest.split_once("</text>"))
            .map(|(content, _)| content.trim())
            .collect();
        for whole in ["1", "2", "3", "4", "5", "6"] {
            assert!(labels.contains(&whole), "no tick {whole}: {labels:?}");
        }
        assert!(!labels.contains(&"1.5"), "{labels:?}");
        let times = Figure {
            curves: vec![Curve {
                label: "curve".to_string(),
                x: vec![0.0, 0.5, 1.0],
                y: vec![0.0, 1.0, 0.0],
            }],
            ..figure
        };
        assert_eq!(times.integer_x_ticks(), None);
    }
}
