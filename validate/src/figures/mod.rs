//! Figures: the style every figure shares (DejaVu Sans embedded from the `dejavu` crate, the
//! Okabe–Ito colours, white ground), text set where the font puts it ([`text`]), and writing a
//! figure as SVG and PNG. The figures: line charts ([`chart`]: the paper's Figures 2–5 and the
//! mode shapes of [`modes`]; grids of charts: the accuracy study's error figures of
//! [`accuracy`]), the deflected arm in the plane ([`arm`]: geometry and drawing; [`modal`]: the
//! linearised modes drawn as the deflected arm) and an animated GIF of a run ([`animation`]).
//!
//! A figure is a [`Picture`]: it draws itself on any plotters backend, so the SVG and the PNG
//! of one figure come from the same code. SVG output is deterministic (the same inputs give
//! the same bytes), which lets a test compare the committed figures with fresh ones.

pub mod animation;
pub mod arm;
pub mod chart;
pub mod modal;
pub mod modes;
pub mod text;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use rayon::prelude::*;

use text::Typeset;

/// The font family name the figures use (registered by [`register_fonts`]).
pub const FONT: &str = "sans-serif";

/// Six colours that stay distinct in print and for common colour-vision deficiencies
/// (Okabe–Ito, without yellow).
pub const COLOURS: [RGBColor; 6] = [
    RGBColor(0, 0, 0),
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
];

/// The grey of reference drawings (the undeformed arm) and grid lines' darker kin.
pub const GREY: RGBColor = RGBColor(150, 150, 150);

/// The colour of curve `index`.
pub fn colour(index: usize) -> RGBColor {
    COLOURS[index % COLOURS.len()]
}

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
    /// The output directory could not be created.
    #[error("plots: cannot create {path}: {message}")]
    Directory {
        /// The directory.
        path: PathBuf,
        /// The operating system's message.
        message: String,
    },
}

/// A failure while drawing, before the file it was for is known.
#[derive(Debug)]
pub enum DrawError {
    /// plotters failed (its message).
    Plotters(String),
    /// Nothing finite to draw in the figure with this title.
    NoData(String),
}

impl DrawError {
    /// The error of drawing the file `path`.
    fn in_file(self, path: &Path) -> PlotError {
        match self {
            DrawError::Plotters(message) => PlotError::Draw {
                path: path.to_path_buf(),
                message,
            },
            DrawError::NoData(title) => PlotError::NoData { title },
        }
    }
}

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for DrawError {
    fn from(error: DrawingAreaErrorKind<E>) -> Self {
        DrawError::Plotters(error.to_string())
    }
}

/// A figure that draws itself on any backend.
pub trait Picture: Sync {
    /// Size in pixels (PNG) and user units (SVG).
    fn size(&self) -> (u32, u32);
    /// Draws the whole figure on `root` (which covers [`Picture::size`]).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError>;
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

/// Draws `picture` as an SVG file.
pub fn render_svg(picture: &impl Picture, path: &Path) -> Result<(), PlotError> {
    register_fonts()?;
    let root = Typeset::vector(SVGBackend::new(path, picture.size())).into_area();
    picture.draw(&root).map_err(|error| error.in_file(path))?;
    root.present()
        .map_err(|error| DrawError::from(error).in_file(path))
}

/// Draws `picture` as a PNG file.
pub fn render_png(picture: &impl Picture, path: &Path) -> Result<(), PlotError> {
    register_fonts()?;
    let root = Typeset::raster(BitMapBackend::new(path, picture.size())).into_area();
    picture.draw(&root).map_err(|error| error.in_file(path))?;
    root.present()
        .map_err(|error| DrawError::from(error).in_file(path))
}

/// Writes each `(stem, picture)` into `directory` (created if missing) as `<stem>.svg` and
/// `<stem>.png`, in parallel; returns the files written, SVG before PNG for each stem, in the
/// order given.
pub fn write_svg_and_png<P: Picture>(
    pictures: &[(String, P)],
    directory: &Path,
) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(directory).map_err(|error| PlotError::Directory {
        path: directory.to_path_buf(),
        message: error.to_string(),
    })?;
    let jobs: Vec<(PathBuf, &P, bool)> = pictures
        .iter()
        .flat_map(|(stem, picture)| {
            [
                (directory.join(format!("{stem}.svg")), picture, true),
                (directory.join(format!("{stem}.png")), picture, false),
            ]
        })
        .collect();
    jobs.par_iter()
        .map(|(path, picture, svg)| {
            if *svg {
                render_svg(*picture, path)?;
            } else {
                render_png(*picture, path)?;
            }
            Ok(path.clone())
        })
        .collect()
}
