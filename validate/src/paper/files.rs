//! The files of a reproduction in one directory, as `flexarm reproduce` writes them and
//! `flexarm.reproduce` (Python) writes them: `table2.md/.csv`, `table3.md/.csv`, `fig2`–`fig5`
//! and `arm_snapshots` (`.svg`, `.png`; the first preset's, the others' with a `_<preset>`
//! suffix) unless the figures are skipped, and `results.json` last (it records the wall time
//! including the files); and any text files of a command (`write_text_files`).

use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;

use super::plots::{arm_snapshot_figure, preset_suffix, write_paper_figures};
use super::report::{results_json, table2_csv, table2_markdown, table3_csv, table3_markdown};
use super::{ReproduceError, Reproduction};
use crate::figures::{write_svg_and_png, PlotError};

/// Why the files of a reproduction could not be written.
#[derive(Debug, thiserror::Error)]
pub enum FilesError {
    /// The directory could not be created or a file written.
    #[error("cannot {action} {}: {source}", path.display())]
    Io {
        /// `create` or `write`.
        action: &'static str,
        /// The directory or file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A figure could not be drawn or written.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// The arm snapshots could not be computed.
    #[error(transparent)]
    Reproduce(#[from] ReproduceError),
    /// `results.json` could not be serialised.
    #[error("results.json: {0}")]
    Json(#[from] serde_json::Error),
}

/// Writes the files of `reproduction` into `out` (created if missing) and returns their
/// paths in the order written. `start` is when the reproduction began and `compute_time_s`
/// how long its simulation and analysis took, both recorded in `results.json`.
///
/// # Errors
/// [`FilesError`] naming the file or directory that could not be written.
pub fn write_reproduction_files(
    reproduction: &Reproduction,
    out: &Path,
    figures: bool,
    start: Instant,
    compute_time_s: f64,
) -> Result<Vec<PathBuf>, FilesError> {
    // 1. The tables.
    let mut written = write_text_files(
        out,
        &[
            ("table2.md", &table2_markdown(reproduction)),
            ("table2.csv", &table2_csv(reproduction)),
            ("table3.md", &table3_markdown(reproduction)),
            ("table3.csv", &table3_csv(reproduction)),
        ],
    )?;
    // 2. The figures of each preset, in parallel (each preset's files are its own).
    if figures {
        let per_preset: Vec<Vec<PathBuf>> = (0..reproduction.presets.len())
            .into_par_iter()
            .map(|index| -> Result<Vec<PathBuf>, FilesError> {
                let suffix = preset_suffix(reproduction, index);
                let mut written = write_paper_figures(&reproduction.presets[index], out, &suffix)?;
                let snapshots = arm_snapshot_figure(reproduction, index)?;
                written.extend(write_svg_and_png(
                    &[(format!("arm_snapshots{suffix}"), snapshots)],
                    out,
                )?);
                Ok(written)
            })
            .collect::<Result<_, _>>()?;
        written.extend(per_preset.into_iter().flatten());
    }
    // 3. results.json, with the wall time so far.
    let wall_time_s = start.elapsed().as_secs_f64();
    let json = results_json(reproduction, wall_time_s, compute_time_s)?;
    written.push(write(&out.join("results.json"), &json)?);
    Ok(written)
}

/// Writes each `(name, text)` of `files` into `out` (created if missing) and returns their
/// paths in that order: the tables of a reproduction, and the variant study's `variants.md`
/// and `variants.json` (`flexarm reproduce --variants`).
///
/// # Errors
/// [`FilesError`] naming the file or directory that could not be written.
pub fn write_text_files(out: &Path, files: &[(&str, &str)]) -> Result<Vec<PathBuf>, FilesError> {
    create_directory(out)?;
    files
        .iter()
        .map(|(name, text)| write(&out.join(name), text))
        .collect()
}

fn create_directory(out: &Path) -> Result<(), FilesError> {
    std::fs::create_dir_all(out).map_err(|source| FilesError::Io {
        action: "create",
        path: out.to_path_buf(),
        source,
    })
}

fn write(path: &Path, text: &str) -> Result<PathBuf, FilesError> {
    std::fs::write(path, text).map_err(|source| FilesError::Io {
        action: "write",
        path: path.to_path_buf(),
        source,
    })?;
    Ok(path.to_path_buf())
}
