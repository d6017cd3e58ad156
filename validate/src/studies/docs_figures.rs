//! The figures the documentation embeds (README.md, REPRODUCTION.md, docs/ACCURACY.md):
//! Figures 2–5 of every preset and the arm snapshots from a reproduction, link 1's mode
//! shapes, and the accuracy study's error figures. `flexarm reproduce --docs` writes them into
//! `docs/figures/`, and a test compares them with the committed files.

use std::path::{Path, PathBuf};

use model_spec::ModalModel;

use super::accuracy_figures::{accuracy_figures, ACCURACY_FIGURES};
use super::convergence::{convergence_study, ConvergenceError};
use super::time_domain_figure::{time_domain_figure, TimeDomainFigureError, TIME_DOMAIN_FIGURE};
use crate::figures::chart::Figure;
use crate::figures::modes::mode_shape_figures;
use crate::figures::write_svg_and_png;
use crate::paper::plots::{arm_snapshot_figure, paper_figures, preset_suffix};
use crate::paper::{ReproduceError, Reproduction};

/// Why the documentation's figures could not be written.
#[derive(Debug, thiserror::Error)]
pub enum DocsFiguresError {
    /// A figure of the reproduction failed.
    #[error(transparent)]
    Reproduce(#[from] ReproduceError),
    /// The accuracy study behind the error figures failed.
    #[error("accuracy study: {0}")]
    Convergence(#[from] ConvergenceError),
    /// The time-domain figure against the FE reference failed.
    #[error("time-domain figure: {0}")]
    TimeDomain(#[from] TimeDomainFigureError),
}

/// The figures the documentation embeds (README.md, REPRODUCTION.md, docs/ACCURACY.md), as
/// file stems; each is written as `<stem>.svg` and `<stem>.png` by [`write_docs_figures`].
pub const DOCS_FIGURES: [&str; 19] = [
    "fig2",
    "fig3",
    "fig4",
    "fig5",
    "fig4_normalised",
    "fig5_normalised",
    "fig2_as_printed",
    "fig3_as_printed",
    "fig4_as_printed",
    "fig5_as_printed",
    "fig2_hinged",
    "fig3_hinged",
    "fig4_hinged",
    "fig5_hinged",
    "arm_snapshots",
    "modes_link1",
    ACCURACY_FIGURES[0],
    ACCURACY_FIGURES[1],
    TIME_DOMAIN_FIGURE,
];

/// Writes exactly the figures of [`DOCS_FIGURES`] into `directory`: Figures 2–5 of every
/// preset, the arm snapshots of the first preset, the mode shapes of link 1 of the
/// reproduction's base spec (its own payload and tip loads), and the accuracy study's error
/// figures for the base spec's arm at `θ2 = 0` (docs/ACCURACY.md; the same figures as
/// `flexarm convergence --plot`), and the time response against the FE reference
/// (docs/ACCURACY.md, "Time domain"). Returns the files written.
pub fn write_docs_figures(
    reproduction: &Reproduction,
    directory: &Path,
) -> Result<Vec<PathBuf>, DocsFiguresError> {
    let wanted = |stem: &String| DOCS_FIGURES.contains(&stem.as_str());
    let mut charts: Vec<(String, Figure)> = Vec::new();
    for (index, preset) in reproduction.presets.iter().enumerate() {
        let suffix = preset_suffix(reproduction, index);
        charts.extend(
            paper_figures(preset)
                .into_iter()
                .map(|(stem, figure)| (format!("{stem}{suffix}"), figure)),
        );
    }
    let model = ModalModel::new(&reproduction.base_spec).map_err(ReproduceError::from)?;
    charts.extend(mode_shape_figures(&model));
    charts.retain(|(stem, _)| wanted(stem));
    let mut written = write_svg_and_png(&charts, directory).map_err(ReproduceError::from)?;
    let snapshots = vec![(
        "arm_snapshots".to_string(),
        arm_snapshot_figure(reproduction, 0)?,
    )];
    written.extend(write_svg_and_png(&snapshots, directory).map_err(ReproduceError::from)?);
    let study = convergence_study(&reproduction.base_spec, 0.0)?;
    written.extend(
        write_svg_and_png(&accuracy_figures(&study), directory).map_err(ReproduceError::from)?,
    );
    let time_domain = vec![(TIME_DOMAIN_FIGURE.to_string(), time_domain_figure()?)];
    written.extend(write_svg_and_png(&time_domain, directory).map_err(ReproduceError::from)?);
    Ok(written)
}
