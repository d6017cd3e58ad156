//! Text that lands where the font puts it.
//!
//! plotters' `ab_glyph` text drawing places each glyph's pixel box at the pen position and
//! drops the glyph's left side bearing, so a glyph after a narrow one shifts and words show
//! gaps in PNG figures ("tim e t (s)", "payl oad"). Its SVG text, for its part, is set at
//! `font-size = size / 1.24`, while every layout measure (tick label widths, legend boxes)
//! is taken from ab_glyph at the pixel height `size`, i.e. at an em of
//! `size · unitsPerEm / (ascent − descent)`, 6.5 % larger for DejaVu Sans: the legend boxes of
//! the SVG figures were too wide for their text.
//!
//! [`Typeset`] wraps a backend and takes over `draw_text`:
//! - raster output ([`Typeset::raster`]): each glyph is placed by its advance and kerning at
//!   its sub-pixel pen position and rasterised by ab_glyph with its own bearings, then
//!   blended pixel by pixel (rotated for vertical axis labels);
//! - vector output ([`Typeset::vector`]): the text goes to the SVG backend with the size
//!   rescaled so that its `font-size` is the em at which plotters measured the text.
//!
//! The baseline follows the SVG backend's anchors (`dy = 0.76 em` below a top anchor,
//! `0.5 ex` below a centre anchor, `0.5 ex` above a bottom anchor), so a PNG and an SVG of
//! one figure set their text alike.

use std::sync::OnceLock;

use ab_glyph::{point, Font, FontRef, GlyphId, PxScale, ScaleFont};
use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, IntoDrawingArea};
use plotters::style::text_anchor::{HPos, VPos};
use plotters::style::{FontFamily, FontStyle, FontTransform};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};

/// The two faces the figures use, parsed once.
struct Faces {
    regular: FontRef<'static>,
    bold: FontRef<'static>,
}

/// Why text cannot be set.
#[derive(Debug, thiserror::Error)]
#[error("the embedded DejaVu Sans font could not be parsed")]
pub struct FontUnavailable;

fn faces() -> Result<&'static Faces, FontUnavailable> {
    static FACES: OnceLock<Option<Faces>> = OnceLock::new();
    FACES
        .get_or_init(|| {
            Some(Faces {
                regular: FontRef::try_from_slice(dejavu::sans::regular()).ok()?,
                bold: FontRef::try_from_slice(dejavu::sans::bold()).ok()?,
            })
        })
        .as_ref()
        .ok_or(FontUnavailable)
}

/// The face of a plotters font style (DejaVu has no italic here: it falls back to regular,
/// as plotters' own font table does).
fn face(style: FontStyle) -> Result<&'static FontRef<'static>, FontUnavailable> {
    let faces = faces()?;
    Ok(match style {
        FontStyle::Bold => &faces.bold,
        _ => &faces.regular,
    })
}

/// The vertical measures of a face at plotters' size `size` (the font's ascent − descent in
/// px).
#[derive(Clone, Copy, Debug)]
struct Measures {
    /// The em, px.
    em: f32,
    /// The x-height, px (`ex`).
    ex: f32,
}

impl Measures {
    fn of(font: &FontRef<'static>, size: f64) -> Measures {
        let scaled = font.as_scaled(PxScale::from(size as f32));
        let factor = scaled.v_scale_factor();
        let em = font.units_per_em().unwrap_or(scaled.height() / factor) * factor;
        // The x-height is the top of the outline of `x` (font units, y up).
        let ex = font
            .outline(font.glyph_id('x'))
            .map_or(0.5 * em, |outline| outline.bounds.min.y * factor);
        Measures { em, ex }
    }
}

/// One line of text laid out along its baseline.
struct Line {
    /// Each glyph and the pen position of its origin, px from the start of the line.
    glyphs: Vec<(GlyphId, f32)>,
    /// Advance width of the whole line, px (what plotters measures).
    width: f32,
}

impl Line {
    /// Lays `text` out at plotters' size `size` with advances and pair kerning, as plotters'
    /// own measure does.
    fn new(font: &FontRef<'static>, size: f64, text: &str) -> Line {
        let scaled = font.as_scaled(PxScale::from(size as f32));
        let mut glyphs = Vec::with_capacity(text.len());
        let mut pen = 0.0f32;
        let mut previous: Option<GlyphId> = None;
        for c in text.chars() {
            let id = scaled.glyph_id(c);
            if let Some(previous) = previous {
                pen += scaled.kern(previous, id);
            }
            glyphs.push((id, pen));
            pen += scaled.h_advance(id);
            previous = Some(id);
        }
        Line { glyphs, width: pen }
    }
}

/// How a [`Typeset`] backend shows its text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Output {
    /// Text elements (SVG): the viewer sets the glyphs.
    Vector,
    /// Pixels: the glyphs are rasterised here.
    Raster,
}

/// A drawing backend whose text is set by this module (see the module doc); everything
/// else goes to the wrapped backend unchanged.
pub struct Typeset<B> {
    inner: B,
    output: Output,
}

impl<B: DrawingBackend> Typeset<B> {
    /// Wraps a backend that writes text elements (SVG).
    pub fn vector(inner: B) -> Typeset<B> {
        Typeset {
            inner,
            output: Output::Vector,
        }
    }

    /// Wraps a pixel backend (PNG, GIF).
    pub fn raster(inner: B) -> Typeset<B> {
        Typeset {
            inner,
            output: Output::Raster,
        }
    }

    /// The wrapped backend as a plotters drawing area.
    pub fn into_area(self) -> DrawingArea<Typeset<B>, Shift> {
        self.into_drawing_area()
    }

    /// Rasterises `text` glyph by glyph (see the module doc).
    fn rasterise<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        let colour = style.color();
        if colour.alpha == 0.0 {
            return Ok(());
        }
        let font = face(style.style()).map_err(font_error)?;
        let line = Line::new(font, style.size(), text);
        let measures = Measures::of(font, style.size());
        let anchor = style.anchor();
        let start = match anchor.h_pos {
            HPos::Left => 0.0,
            HPos::Center => -0.5 * line.width,
            HPos::Right => -line.width,
        };
        let baseline = match anchor.v_pos {
            VPos::Top => 0.76 * measures.em,
            VPos::Center => 0.5 * measures.ex,
            VPos::Bottom => -0.5 * measures.ex,
        };
        let transform = style.transform();
        let (width, height) = self.inner.get_size();
        let scale = PxScale::from(style.size() as f32);
        for &(id, pen) in &line.glyphs {
            let glyph = id.with_scale_and_position(scale, point(start + pen, baseline));
            let Some(outline) = font.outline_glyph(glyph) else {
                continue; // a space
            };
            let bounds = outline.px_bounds();
            let mut result = Ok(());
            outline.draw(|x, y, coverage| {
                if result.is_err() || coverage <= 0.0 {
                    return;
                }
                // Offsets from the anchor, turned with the text, then placed at the anchor.
                let (dx, dy) = transform.transform(
                    bounds.min.x as i32 + x as i32,
                    bounds.min.y as i32 + y as i32,
                );
                let (px, py) = (pos.0 + dx, pos.1 + dy);
                if px >= 0 && py >= 0 && (px as u32) < width && (py as u32) < height {
                    result = self.inner.draw_pixel(
                        (px, py),
                        BackendColor {
                            alpha: colour.alpha * f64::from(coverage.min(1.0)),
                            rgb: colour.rgb,
                        },
                    );
                }
            });
            result?;
        }
        Ok(())
    }
}

fn font_error<E: std::error::Error + Send + Sync>(error: FontUnavailable) -> DrawingErrorKind<E> {
    DrawingErrorKind::FontError(Box::new(error))
}

/// A text style with another size (the SVG backend writes `font-size = size / 1.24`).
struct Resized<'a, S> {
    style: &'a S,
    size: f64,
}

impl<S: BackendTextStyle> BackendTextStyle for Resized<'_, S> {
    type FontError = S::FontError;

    fn color(&self) -> BackendColor {
        self.style.color()
    }

    fn size(&self) -> f64 {
        self.size
    }

    fn transform(&self) -> FontTransform {
        self.style.transform()
    }

    fn style(&self) -> FontStyle {
        self.style.style()
    }

    fn anchor(&self) -> plotters::style::text_anchor::Pos {
        self.style.anchor()
    }

    fn family(&self) -> FontFamily<'_> {
        self.style.family()
    }

    fn layout_box(&self, text: &str) -> Result<((i32, i32), (i32, i32)), Self::FontError> {
        self.style.layout_box(text)
    }

    fn draw<E, F: FnMut(i32, i32, BackendColor) -> Result<(), E>>(
        &self,
        text: &str,
        pos: BackendCoord,
        draw: F,
    ) -> Result<Result<(), E>, Self::FontError> {
        self.style.draw(text, pos, draw)
    }
}

/// The factor plotters' SVG backend divides a text size by to get its `font-size`.
const SVG_SIZE_DIVISOR: f64 = 1.24;

impl<B: DrawingBackend> DrawingBackend for Typeset<B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.present()
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_path(path, style)
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.fill_polygon(vert, style)
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        match self.output {
            Output::Raster => self.rasterise(text, style, pos),
            Output::Vector => {
                let font = face(style.style()).map_err(font_error)?;
                let em = f64::from(Measures::of(font, style.size()).em);
                let resized = Resized {
                    style,
                    size: em * SVG_SIZE_DIVISOR,
                };
                self.inner.draw_text(text, &resized, pos)
            }
        }
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        self.inner.estimate_text_size(text, style)
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.blit_bitmap(pos, size, src)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::prelude::*;

    /// The columns (x pixels) that a rendering of `text` inks, left to right.
    fn inked_columns(text: &str) -> Vec<bool> {
        super::super::register_fonts().expect("fonts");
        let (width, height) = (400u32, 60u32);
        let mut buffer = vec![255u8; (width * height * 3) as usize];
        {
            let root = Typeset::raster(BitMapBackend::with_buffer(&mut buffer, (width, height)))
                .into_area();
            root.draw_text(
                text,
                &(super::super::FONT, 30).into_font().color(&BLACK),
                (10, 10),
            )
            .expect("text");
            root.present().expect("present");
        }
        (0..width)
            .map(|x| (0..height).any(|y| buffer[((y * width + x) * 3) as usize] < 128))
            .collect()
    }

    /// The blank runs between inked columns, px, left to right.
    fn gaps(columns: &[bool]) -> Vec<f32> {
        let first = columns.iter().position(|&c| c).unwrap_or(0);
        let last = columns.iter().rposition(|&c| c).unwrap_or(0);
        let mut gaps = Vec::new();
        let mut run = 0;
        for &inked in &columns[first..=last] {
            if inked {
                if run > 0 {
                    gaps.push(run as f32);
                }
                run = 0;
            } else {
                run += 1;
            }
        }
        gaps
    }

    /// The blank gaps between the glyphs of `text` from the font's own metrics: glyph `i`
    /// inks `[pen_i + xMin_i s, pen_i + xMax_i s]` (its outline box), merged where they
    /// overlap.
    fn metric_gaps(text: &str, size: f64) -> Vec<f32> {
        let font = face(FontStyle::Normal).expect("font");
        let line = Line::new(font, size, text);
        let factor = font.as_scaled(PxScale::from(size as f32)).h_scale_factor();
        let mut inks: Vec<(f32, f32)> = line
            .glyphs
            .iter()
            .filter_map(|&(id, pen)| {
                let bounds = font.outline(id)?.bounds;
                Some((pen + bounds.min.x * factor, pen + bounds.max.x * factor))
            })
            .collect();
        inks.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut gaps = Vec::new();
        let mut right = inks[0].1;
        for &(left, end) in &inks[1..] {
            if left > right {
                gaps.push(left - right);
            }
            right = right.max(end);
        }
        gaps
    }

    #[test]
    fn the_gaps_between_letters_are_the_fonts() {
        // plotters' own drawing put the glyphs' boxes at the pen and left the gaps after
        // "m" and "l" ("tim e", "payl oad") a side bearing too wide.
        for text in ["time", "load", "time t (s)"] {
            let drawn = gaps(&inked_columns(text));
            let metric = metric_gaps(text, 30.0);
            assert_eq!(drawn.len(), metric.len(), "{text}: {drawn:?} vs {metric:?}");
            for (drawn, metric) in drawn.iter().zip(&metric) {
                // An edge pixel is inked when more than half covered: ±1 px per edge.
                assert!(
                    (drawn - metric).abs() <= 2.0,
                    "{text}: drawn gaps {drawn} px, font metrics {metric} px"
                );
            }
        }
    }

    #[test]
    fn the_inked_width_matches_the_measured_advance_width() {
        let font = face(FontStyle::Normal).expect("font");
        let columns = inked_columns("time t (s)");
        let first = columns.iter().position(|&c| c).expect("ink");
        let last = columns.iter().rposition(|&c| c).expect("ink");
        let advance = Line::new(font, 30.0, "time t (s)").width;
        // Ink spans the advance width less the side bearings of the first and last glyph
        // (about a pixel each at this size).
        let inked = (last - first + 1) as f32;
        assert!(
            (inked - advance).abs() <= 4.0,
            "ink {inked} px, advance {advance} px"
        );
    }

    #[test]
    fn svg_text_is_set_at_the_em_the_layout_measured() {
        super::super::register_fonts().expect("fonts");
        let mut svg = String::new();
        {
            let root = Typeset::vector(SVGBackend::with_string(&mut svg, (200, 100))).into_area();
            root.draw_text(
                "x",
                &TextStyle::from((super::super::FONT, 30).into_font()),
                (0, 0),
            )
            .expect("text");
            root.present().expect("present");
        }
        let font = face(FontStyle::Normal).expect("font");
        let em = Measures::of(font, 30.0).em;
        // DejaVu Sans: unitsPerEm 2048, ascent − descent 2384 font units.
        assert!((em - 30.0 * 2048.0 / 2384.0).abs() < 1e-3, "em {em}");
        let size: f64 = svg
            .split("font-size=\"")
            .nth(1)
            .and_then(|rest| rest.split('"').next())
            .and_then(|value| value.parse().ok())
            .expect("font-size");
        assert!(
            (size - f64::from(em)).abs() < 1e-3,
            "font-size {size}, em {em}"
        );
    }
}
