//! The deflected arm in the plane, and its drawings.
//!
//! Geometry (MODEL.md "Coordinates and kinematics"): the point of link `i` at distance `x`
//! from its joint is `r_i(x) = p_i + T_i [x, v_i(x)]ᵀ`, with the deflection
//! `v_i(x) = Σ_j φ_ij(x) q_ij` from the mode shapes of `model_spec`, the frames
//! `T_1 = A(θ1)`, `T_2 = T_1 E_1 A(θ2)`, `E_1 = [[1, −v_1'(l_1)], [v_1'(l_1), 1]]`, and the
//! origins `p_1 = 0`, `p_2 = r_1(l_1)`; the tip is `p_3 = r_2(l_2)`. These are the
//! kinematics the generated `tip_positions` were derived from, so the drawn joint 2 and tip
//! equal them to round-off (a test holds this). A deflection scale `S` draws the arm at
//! `S q` in place of `q` (joint angles unchanged), to make small deflections visible.
//!
//! Drawings: each link as a curve, the hubs as rings, the payload as a disc at the tip, on
//! axes with equal units in x and y ([`ArmPlot`]: one or more panels sharing one view).

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use model_spec::ModalModel;

use crate::model::generated::{two_link_modes, BackendError};

use super::modes::stations;
use super::{DrawError, Picture, FONT, GREY};

/// Points drawn per link: the highest drawn mode (`βl ≈ 8`) has under two half-waves.
pub const POINTS_PER_LINK: usize = 61;

/// Why an arm shape cannot be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ArmError {
    /// `Q` has the wrong number of entries.
    #[error(
        "the arm has {modes_per_link} modes per link, so Q has {expected} entries, but {found} \
         were given"
    )]
    CoordinateCount {
        /// Modes per link of the geometry.
        modes_per_link: usize,
        /// `2 + 2 · modes_per_link`.
        expected: usize,
        /// Entries given.
        found: usize,
    },
    /// A coordinate or the deflection scale is NaN or infinite.
    #[error("{what} is not finite ({value})")]
    NotFinite {
        /// Which input.
        what: String,
        /// Its value.
        value: f64,
    },
}

/// One link sampled along its length.
#[derive(Clone, Debug, PartialEq)]
struct LinkStations {
    /// `x_k`, m, from 0 to exactly `l_i`.
    x: Vec<f64>,
    /// `φ_ij(x_k)`, indexed `[k][j]`.
    phi: Vec<Vec<f64>>,
    /// `φ_ij'(l_i)`, 1/m (the tip slope that turns link 2's frame).
    tip_slope: Vec<f64>,
}

/// The arm's geometry: both links' mode shapes sampled at stations along them.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmGeometry {
    links: [LinkStations; 2],
    modes_per_link: usize,
}

/// The arm drawn at one state: the points `r_i(x_k)` of each link, base to tip, m.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmShape {
    /// Link 1 from `p_1 = 0` to `p_2`, link 2 from `p_2` to the tip `p_3`.
    pub links: [Vec<(f64, f64)>; 2],
}

impl ArmShape {
    /// Joint 2, `p_2 = r_2(0)`.
    pub fn joint2(&self) -> (f64, f64) {
        self.links[1][0]
    }

    /// The tip `p_3 = r_2(l_2)`.
    pub fn tip(&self) -> (f64, f64) {
        self.links[1][self.links[1].len() - 1]
    }

    /// Every point of the shape.
    pub fn points(&self) -> impl Iterator<Item = &(f64, f64)> {
        self.links.iter().flatten()
    }
}

/// `A(θ) v`.
fn rotate(angle: f64, v: [f64; 2]) -> [f64; 2] {
    let (sin, cos) = angle.sin_cos();
    [cos * v[0] - sin * v[1], sin * v[0] + cos * v[1]]
}

/// `Σ_j φ_j q_j`.
fn superpose(shape: &[f64], modal: &[f64]) -> f64 {
    shape.iter().zip(modal).map(|(phi, q)| phi * q).sum()
}

impl ArmGeometry {
    /// The geometry of `model` with `points` stations per link (at least 2).
    ///
    /// # Errors
    /// [`BackendError`] for a model the two-link arm's drawing does not cover
    /// ([`two_link_modes`]).
    pub fn new(model: &ModalModel, points: usize) -> Result<ArmGeometry, BackendError> {
        two_link_modes(&model.spec)?;
        let sample = |link: usize| {
            let modes = &model.links[link].modes;
            let length = model.spec.links[link].length;
            let x = stations(length, points);
            LinkStations {
                phi: x
                    .iter()
                    .map(|&x| modes.iter().map(|mode| mode.phi(x)).collect())
                    .collect(),
                tip_slope: modes.iter().map(|mode| mode.dphi(length)).collect(),
                x,
            }
        };
        Ok(ArmGeometry {
            links: [sample(0), sample(1)],
            modes_per_link: model.modes_per_link(),
        })
    }

    /// Modes per link `n`; `Q` has `2 + 2 n` entries.
    pub fn modes_per_link(&self) -> usize {
        self.modes_per_link
    }

    /// The arm at `Q = [θ1, θ2, q11 … q1n, q21 … q2n]`, the modal coordinates multiplied by
    /// `deflection_scale` (1: the arm as modelled).
    pub fn shape(&self, q: &[f64], deflection_scale: f64) -> Result<ArmShape, ArmError> {
        let n = self.modes_per_link;
        let expected = 2 + 2 * n;
        if q.len() != expected {
            return Err(ArmError::CoordinateCount {
                modes_per_link: n,
                expected,
                found: q.len(),
            });
        }
        if let Some((index, &value)) = q.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(ArmError::NotFinite {
                what: format!("Q[{}]", index + 1),
                value,
            });
        }
        if !deflection_scale.is_finite() {
            return Err(ArmError::NotFinite {
                what: "the deflection scale".to_string(),
                value: deflection_scale,
            });
        }
        let modal: [Vec<f64>; 2] = [0, 1].map(|link| {
            q[2 + link * n..2 + (link + 1) * n]
                .iter()
                .map(|q| deflection_scale * q)
                .collect()
        });
        // r_i(x) = p_i + T_i [x, v_i(x)]: T_i applied as A(θ1), then E_1, then A(θ2).
        let link1: Vec<(f64, f64)> = self.links[0]
            .x
            .iter()
            .zip(&self.links[0].phi)
            .map(|(&x, phi)| {
                let r = rotate(q[0], [x, superpose(phi, &modal[0])]);
                (r[0], r[1])
            })
            .collect();
        let p2 = link1[link1.len() - 1];
        let slope = superpose(&self.links[0].tip_slope, &modal[0]);
        let link2: Vec<(f64, f64)> = self.links[1]
            .x
            .iter()
            .zip(&self.links[1].phi)
            .map(|(&x, phi)| {
                let local = rotate(q[1], [x, superpose(phi, &modal[1])]);
                let turned = [local[0] - slope * local[1], slope * local[0] + local[1]];
                let r = rotate(q[0], turned);
                (p2.0 + r[0], p2.1 + r[1])
            })
            .collect();
        Ok(ArmShape {
            links: [link1, link2],
        })
    }
}

/// The line that states how the deflection is drawn.
pub fn deflection_note(deflection_scale: f64) -> String {
    if deflection_scale == 1.0 {
        "deflection drawn to scale".to_string()
    } else {
        format!("deflection exaggerated: modal coordinates drawn × {deflection_scale}")
    }
}

/// How one arm is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pen {
    /// Line colour.
    pub colour: RGBColor,
    /// Line width, px.
    pub width: u32,
    /// Dashed instead of solid.
    pub dashed: bool,
}

impl Pen {
    /// A solid pen.
    pub fn solid(colour: RGBColor, width: u32) -> Pen {
        Pen {
            colour,
            width,
            dashed: false,
        }
    }

    /// The grey pen of the undeformed arm.
    pub fn undeformed() -> Pen {
        Pen::solid(GREY, 2)
    }
}

/// One arm in a panel.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmDrawing {
    /// Where the arm is.
    pub shape: ArmShape,
    /// How its links are drawn.
    pub pen: Pen,
    /// Which bodies are drawn with the links.
    pub bodies: Bodies,
}

/// The bodies drawn with an arm's links.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bodies {
    /// The links only.
    Hidden,
    /// Rings at the hubs and a dot at the tip: a disc if the arm carries a payload.
    Shown {
        /// Whether there is a payload at the tip.
        payload: bool,
    },
}

/// A legend line.
#[derive(Clone, Debug, PartialEq)]
pub struct LegendEntry {
    /// Its text.
    pub label: String,
    /// The line shown beside it.
    pub pen: Pen,
}

/// One panel: arms drawn over each other, with a caption and a legend.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmPanel {
    /// Caption above the panel.
    pub caption: String,
    /// The arms, drawn in order (later ones on top).
    pub drawings: Vec<ArmDrawing>,
    /// Legend lines (none: no legend).
    pub legend: Vec<LegendEntry>,
}

/// A figure of panels in a grid that share one view of the plane.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmPlot {
    /// Title on top.
    pub title: String,
    /// Lines of text under the title (the deflection scale, the state).
    pub notes: Vec<String>,
    /// The panels, row by row.
    pub panels: Vec<ArmPanel>,
    /// Panels per row.
    pub columns: usize,
    /// Size, px.
    pub size: (u32, u32),
}

/// A rectangle of the plane, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// Smallest x.
    pub x_min: f64,
    /// Largest x.
    pub x_max: f64,
    /// Smallest y.
    pub y_min: f64,
    /// Largest y.
    pub y_max: f64,
}

impl View {
    /// The smallest view holding `points`, widened by `margin` (m) on every side; `None`
    /// without a finite point.
    pub fn around<'a>(points: impl Iterator<Item = &'a (f64, f64)>, margin: f64) -> Option<View> {
        let mut view: Option<View> = None;
        for &(x, y) in points.filter(|(x, y)| x.is_finite() && y.is_finite()) {
            view = Some(match view {
                None => View {
                    x_min: x,
                    x_max: x,
                    y_min: y,
                    y_max: y,
                },
                Some(v) => View {
                    x_min: v.x_min.min(x),
                    x_max: v.x_max.max(x),
                    y_min: v.y_min.min(y),
                    y_max: v.y_max.max(y),
                },
            });
        }
        view.map(|v| View {
            x_min: v.x_min - margin,
            x_max: v.x_max + margin,
            y_min: v.y_min - margin,
            y_max: v.y_max + margin,
        })
    }

    /// This view widened in x or in y, about its centre, to the aspect ratio of a
    /// `width × height` px plotting area, so one metre has one length in both directions.
    fn fitted(&self, width: u32, height: u32) -> View {
        let (width, height) = (f64::from(width.max(1)), f64::from(height.max(1)));
        let span_x = (self.x_max - self.x_min).max(1e-9);
        let span_y = (self.y_max - self.y_min).max(1e-9);
        let metres_per_pixel = (span_x / width).max(span_y / height);
        let (centre_x, centre_y) = (
            0.5 * (self.x_min + self.x_max),
            0.5 * (self.y_min + self.y_max),
        );
        let (half_x, half_y) = (
            0.5 * metres_per_pixel * width,
            0.5 * metres_per_pixel * height,
        );
        View {
            x_min: centre_x - half_x,
            x_max: centre_x + half_x,
            y_min: centre_y - half_y,
            y_max: centre_y + half_y,
        }
    }
}

/// A chart of the plane on `area`.
pub type PlaneChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Margin and label-area sizes of a plane chart, px.
const PLANE_MARGIN: u32 = 8;
const PLANE_X_LABELS: u32 = 34;
const PLANE_Y_LABELS: u32 = 52;
const PLANE_CAPTION: u32 = 24;

/// A chart of `view` on `area` with equal units in x and y, axes in metres, and `caption`
/// on top (empty: none).
pub fn plane_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    view: &View,
    caption: &str,
) -> Result<PlaneChart<'a, DB>, DrawError> {
    let (width, height) = area.dim_in_pixel();
    let caption_height = if caption.is_empty() { 0 } else { PLANE_CAPTION };
    let plot_width = width.saturating_sub(2 * PLANE_MARGIN + PLANE_Y_LABELS);
    let plot_height = height.saturating_sub(2 * PLANE_MARGIN + PLANE_X_LABELS + caption_height);
    let view = view.fitted(plot_width, plot_height);
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(PLANE_MARGIN)
        .x_label_area_size(PLANE_X_LABELS)
        .y_label_area_size(PLANE_Y_LABELS);
    if !caption.is_empty() {
        builder.caption(caption, (FONT, 17));
    }
    let mut chart = builder.build_cartesian_2d(view.x_min..view.x_max, view.y_min..view.y_max)?;
    let x_span = view.x_max - view.x_min;
    let y_span = view.y_max - view.y_min;
    let x_label = move |value: &f64| super::chart::tick_label(*value, x_span);
    let y_label = move |value: &f64| super::chart::tick_label(*value, y_span);
    chart
        .configure_mesh()
        .x_labels(6)
        .y_labels(6)
        .x_label_formatter(&x_label)
        .y_label_formatter(&y_label)
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 14))
        .light_line_style(RGBColor(240, 240, 240))
        .bold_line_style(RGBColor(222, 222, 222))
        .draw()?;
    Ok(chart)
}

/// Radius of the hub rings and of a payload disc, px.
const HUB_RADIUS: u32 = 6;
const PAYLOAD_RADIUS: u32 = 7;
const TIP_RADIUS: u32 = 3;

/// Draws one arm on a plane chart.
pub fn draw_arm<DB: DrawingBackend>(
    chart: &mut PlaneChart<'_, DB>,
    drawing: &ArmDrawing,
) -> Result<(), DrawError> {
    let style = drawing.pen.colour.stroke_width(drawing.pen.width);
    for link in &drawing.shape.links {
        if drawing.pen.dashed {
            chart.draw_series(DashedLineSeries::new(link.iter().copied(), 9, 6, style))?;
        } else {
            chart.draw_series(LineSeries::new(link.iter().copied(), style))?;
        }
    }
    if let Bodies::Shown { payload } = drawing.bodies {
        let ring = drawing.pen.colour.stroke_width(2);
        for joint in [(0.0, 0.0), drawing.shape.joint2()] {
            chart.draw_series(std::iter::once(Circle::new(
                joint,
                HUB_RADIUS,
                WHITE.filled(),
            )))?;
            chart.draw_series(std::iter::once(Circle::new(joint, HUB_RADIUS, ring)))?;
        }
        let radius = if payload { PAYLOAD_RADIUS } else { TIP_RADIUS };
        chart.draw_series(std::iter::once(Circle::new(
            drawing.shape.tip(),
            radius,
            drawing.pen.colour.filled(),
        )))?;
    }
    Ok(())
}

/// Draws the legend `entries` in the upper right corner of the chart.
pub fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut PlaneChart<'a, DB>,
    entries: &[LegendEntry],
) -> Result<(), DrawError> {
    if entries.is_empty() {
        return Ok(());
    }
    for entry in entries {
        let pen = entry.pen;
        chart
            .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())?
            .label(entry.label.as_str())
            .legend(move |(x, y)| {
                // Two segments: touching for a solid pen, apart for a dashed one.
                let style = pen.colour.stroke_width(pen.width);
                let (first_end, second_start) = if pen.dashed { (9, 15) } else { (12, 12) };
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (first_end, 0)], style)
                    + PathElement::new(vec![(second_start, 0), (24, 0)], style)
            });
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font((FONT, 14))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// Height of the title line and of each note line, px.
const TITLE_HEIGHT: u32 = 34;
const NOTE_HEIGHT: u32 = 22;

/// Draws `title` and `notes` on top of `root`; returns the area below them.
pub fn draw_heading<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    notes: &[String],
) -> Result<DrawingArea<DB, Shift>, DrawError> {
    let (width, _) = root.dim_in_pixel();
    let centre = (width / 2) as i32;
    let top = Pos::new(HPos::Center, VPos::Top);
    root.draw_text(
        title,
        &TextStyle::from((FONT, 20).into_font().style(FontStyle::Bold)).pos(top),
        (centre, 8),
    )?;
    for (index, note) in notes.iter().enumerate() {
        let y = TITLE_HEIGHT + index as u32 * NOTE_HEIGHT;
        root.draw_text(
            note,
            &TextStyle::from((FONT, 15).into_font()).pos(top),
            (centre, y as i32),
        )?;
    }
    let heading = TITLE_HEIGHT + notes.len() as u32 * NOTE_HEIGHT + 4;
    Ok(root.split_vertically(heading).1)
}

impl Picture for ArmPlot {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let all_points = self
            .panels
            .iter()
            .flat_map(|panel| panel.drawings.iter())
            .flat_map(|drawing| drawing.shape.points());
        let view =
            View::around(all_points, 0.0).ok_or_else(|| DrawError::NoData(self.title.clone()))?;
        // A margin of 6 % of the larger span keeps hubs and payload discs inside.
        let margin = 0.06 * (view.x_max - view.x_min).max(view.y_max - view.y_min);
        let view = View {
            x_min: view.x_min - margin,
            x_max: view.x_max + margin,
            y_min: view.y_min - margin,
            y_max: view.y_max + margin,
        };
        root.fill(&WHITE)?;
        let body = draw_heading(root, &self.title, &self.notes)?;
        let columns = self.columns.max(1);
        let rows = self.panels.len().div_ceil(columns).max(1);
        let cells = body.split_evenly((rows, columns));
        for (panel, cell) in self.panels.iter().zip(&cells) {
            let mut chart = plane_chart(cell, &view, &panel.caption)?;
            for drawing in &panel.drawings {
                draw_arm(&mut chart, drawing)?;
            }
            draw_legend(&mut chart, &panel.legend)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use model_spec::Spec;

    fn geometry() -> ArmGeometry {
        ArmGeometry::new(&ModalModel::new(&Spec::paper()).expect("model"), 11).expect("two links")
    }

    #[test]
    fn the_undeformed_arm_is_two_straight_segments() {
        let geometry = geometry();
        let shape = geometry
            .shape(&[0.0, std::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0, 0.0], 1.0)
            .expect("shape");
        let spec = Spec::paper();
        let (l1, l2) = (spec.links[0].length, spec.links[1].length);
        assert_eq!(shape.joint2(), (l1, 0.0));
        for &(x, y) in &shape.links[0] {
            assert_eq!(y, 0.0);
            assert!((0.0..=l1).contains(&x));
        }
        // Link 2 turned by a quarter turn: straight up from joint 2.
        let tip = shape.tip();
        assert!(
            (tip.0 - l1).abs() < 1e-15 && (tip.1 - l2).abs() < 1e-15,
            "{tip:?}"
        );
    }

    #[test]
    fn a_deflection_scale_multiplies_the_modal_coordinates() {
        let geometry = geometry();
        let q = [0.3, -0.4, 0.01, -0.002, 0.004, 0.001];
        let scaled = geometry.shape(&q, 5.0).expect("scaled");
        let mut q5 = q;
        q5[2..].iter_mut().for_each(|v| *v *= 5.0);
        assert_eq!(scaled, geometry.shape(&q5, 1.0).expect("direct"));
    }

    #[test]
    fn bad_coordinates_are_errors_naming_the_cause() {
        let geometry = geometry();
        assert!(matches!(
            geometry.shape(&[0.0; 4], 1.0),
            Err(ArmError::CoordinateCount {
                expected: 6,
                found: 4,
                ..
            })
        ));
        let error = geometry
            .shape(&[0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0], 1.0)
            .expect_err("NaN");
        assert!(error.to_string().contains("Q[2]"), "{error}");
        assert!(geometry.shape(&[0.0; 6], f64::INFINITY).is_err());
    }

    #[test]
    fn a_fitted_view_has_equal_units_in_x_and_y() {
        let view = View {
            x_min: 0.0,
            x_max: 2.0,
            y_min: -0.1,
            y_max: 0.1,
        }
        .fitted(400, 300);
        let per_pixel_x = (view.x_max - view.x_min) / 400.0;
        let per_pixel_y = (view.y_max - view.y_min) / 300.0;
        assert!((per_pixel_x - per_pixel_y).abs() < 1e-15);
        assert!(view.x_min <= 0.0 && view.x_max >= 2.0);
        assert!(view.y_min <= -0.1 && view.y_max >= 0.1);
    }
}
