//! The figures of a reproduced payload sweep, written as SVG and PNG:
//! - Figures 2–5 of the paper: the joint angles `θ_1(t)`, `θ_2(t)` and the PSDs of the
//!   end-point accelerations `a_1`, `a_2` (log scale), one curve per payload, as line charts
//!   ([`crate::figures::chart`]);
//! - `arm_snapshots`: the arm itself at `t = w/2, w, 3w/2, 2w` and at the end of the run
//!   (`w`: the bang-bang half-period; the paper's 0.5, 1, 1.5, 2 and 5 s) for the lightest and
//!   the heaviest payload, overlaid ([`crate::figures::arm`]);
//!
//! The set the documentation embeds, with the accuracy study's error figures, is
//! `crate::studies::docs_figures`.

use std::path::{Path, PathBuf};

use model_spec::{ModalModel, Torque};

use crate::figures::arm::{
    deflection_note, ArmDrawing, ArmGeometry, ArmPanel, ArmPlot, Bodies, LegendEntry, Pen,
    POINTS_PER_LINK,
};
use crate::figures::chart::{Curve, Figure, LegendPosition};
use crate::figures::{colour, write_svg_and_png, PlotError};
use crate::paper::{PresetReproduction, ReproduceError, Reproduction};

/// The modal coordinates in the snapshot figure are drawn multiplied by this factor (1: to
/// scale; the Table I links bend by centimetres, which shows at scale).
pub const SNAPSHOT_DEFLECTION_SCALE: f64 = 5.0;

/// Size of the snapshot figure, px.
const SNAPSHOT_SIZE: (u32, u32) = (900, 820);

/// At most this many points per time-series curve (the record is thinned by a whole stride;
/// at 1 ms sampling a stride of 2 still resolves 30 Hz with 16 points per period).
const MAX_CURVE_POINTS: usize = 2600;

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
    let figures: Vec<(String, Figure)> = paper_figures(preset)
        .into_iter()
        .map(|(stem, figure)| (format!("{stem}{suffix}"), figure))
        .collect();
    write_svg_and_png(&figures, directory)
}

/// The file-name suffix of preset number `index` of a reproduction: none for the first,
/// `_<preset>` for the others.
pub fn preset_suffix(reproduction: &Reproduction, index: usize) -> String {
    if index == 0 {
        String::new()
    } else {
        format!("_{}", reproduction.presets[index].preset)
    }
}

/// The snapshot times: `w/2, w, 3w/2, 2w` for a bang-bang torque of half-period `w` (those
/// before the end of the run), and the end of the run.
fn snapshot_times(reproduction: &Reproduction) -> Vec<f64> {
    let end = reproduction.experiment.duration;
    let mut times: Vec<f64> = match &reproduction.experiment.torque {
        Torque::BangBang { width, .. } => [0.5, 1.0, 1.5, 2.0]
            .iter()
            .map(|k| k * width)
            .filter(|&t| t < end)
            .collect(),
        _ => Vec::new(),
    };
    times.push(end);
    times
}

/// The index of the sample nearest `time`.
fn nearest_sample(time_s: &[f64], time: f64) -> usize {
    let after = time_s.partition_point(|&t| t < time).min(time_s.len() - 1);
    match after.checked_sub(1) {
        Some(before) if time - time_s[before] <= time_s[after] - time => before,
        _ => after,
    }
}

/// The arm snapshot figure of preset `index` (see the module doc): colour by time, solid for
/// the lightest payload and dashed for the heaviest.
pub fn arm_snapshot_figure(
    reproduction: &Reproduction,
    index: usize,
) -> Result<ArmPlot, ReproduceError> {
    let preset = &reproduction.presets[index];
    let times = snapshot_times(reproduction);
    let runs = match (preset.runs.first(), preset.runs.last()) {
        (Some(first), Some(last)) if preset.runs.len() > 1 => vec![(first, false), (last, true)],
        (Some(only), _) => vec![(only, false)],
        _ => Vec::new(),
    };
    let grams = |kg: f64| format!("{:.0} g", kg * 1e3);
    let mut drawings = Vec::new();
    let mut legend: Vec<LegendEntry> = times
        .iter()
        .enumerate()
        .map(|(k, t)| LegendEntry {
            label: format!("t = {t} s"),
            pen: Pen::solid(colour(k), 2),
        })
        .collect();
    for &(run, dashed) in &runs {
        let spec = reproduction
            .base_spec
            .with_tip_loads(preset.preset)
            .with_payload_mass(run.payload_kg)?;
        let geometry = ArmGeometry::new(&ModalModel::new(&spec)?, POINTS_PER_LINK)?;
        for (k, &time) in times.iter().enumerate() {
            let sample = nearest_sample(&run.time_s, time);
            let shape = geometry.shape(&run.coordinates[sample], SNAPSHOT_DEFLECTION_SCALE)?;
            drawings.push(ArmDrawing {
                shape,
                pen: Pen {
                    colour: colour(k),
                    width: 2,
                    dashed,
                },
                bodies: Bodies::Shown {
                    payload: run.payload_kg > 0.0,
                },
            });
        }
        legend.push(LegendEntry {
            label: format!("{} payload", grams(run.payload_kg)),
            pen: Pen {
                colour: colour(0),
                width: 2,
                dashed,
            },
        });
    }
    Ok(ArmPlot {
        title: format!(
            "The arm under the bang-bang torque (tip loads: {})",
            preset.preset
        ),
        notes: vec![format!(
            "{}; hubs as rings, payload as a disc",
            deflection_note(SNAPSHOT_DEFLECTION_SCALE)
        )],
        panels: vec![ArmPanel {
            caption: String::new(),
            drawings,
            legend,
        }],
        columns: 1,
        size: SNAPSHOT_SIZE,
    })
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
}
