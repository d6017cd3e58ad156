//! The accuracy study's error figures (`flexarm convergence --plot`, and in `docs/figures/`
//! through `flexarm reproduce --docs`): for each hub condition, one chart for each of the
//! [`REPORTED_FREQUENCIES`] lowest frequencies, the signed relative error
//! `(assumed − exact) / exact` of the assumed-modes model linearised at rest against the
//! exact continuous arm ([`crate::studies::convergence`]), against modes per link on a log
//! scale, one line per tip-load preset.

use model_spec::TipLoadPreset;

use crate::figures::chart::{Curve, Figure, LegendPosition, Panels};
use crate::linear::modal::HubCondition;
use crate::studies::convergence::{ConvergenceStudy, REPORTED_FREQUENCIES};

/// The file stems of the two figures, hubs free first.
pub const ACCURACY_FIGURES: [&str; 2] = ["accuracy_hubs_free", "accuracy_hubs_clamped"];

/// Both error figures of `study`, with their file stems ([`ACCURACY_FIGURES`]).
pub fn accuracy_figures(study: &ConvergenceStudy) -> Vec<(String, Panels)> {
    [HubCondition::Free, HubCondition::Clamped]
        .into_iter()
        .zip(ACCURACY_FIGURES)
        .map(|(hubs, stem)| (stem.to_string(), error_figure(study, hubs)))
        .collect()
}

/// The error figure of one hub condition: one chart per reported frequency (the 1-mode model
/// has only two frequencies; a non-positive error, which Rayleigh–Ritz allows only at
/// round-off, is left off the log scale).
pub fn error_figure(study: &ConvergenceStudy, hubs: HubCondition) -> Panels {
    let (case, exact) = match hubs {
        HubCondition::Free => ("hubs free", &study.exact.hubs_free_hz),
        HubCondition::Clamped => ("hubs clamped", &study.exact.hubs_clamped_hz),
    };
    let charts = (0..REPORTED_FREQUENCIES)
        .map(|k| Figure {
            title: format!("frequency {} (exact {:.4} Hz)", k + 1, exact[k]),
            x_label: "modes per link".to_string(),
            y_label: "(assumed − exact) / exact".to_string(),
            log_y: true,
            legend: LegendPosition::UpperRight,
            markers: true,
            curves: TipLoadPreset::ALL
                .iter()
                .map(|&preset| preset_curve(study, hubs, preset, k))
                .collect(),
        })
        .collect();
    Panels {
        title: format!(
            "Assumed-modes frequencies against the exact arm, {case} (payload {} g, θ2 = {} rad)",
            study.payload_kg * 1e3,
            study.theta2
        ),
        columns: 2,
        charts,
    }
}

/// The error of frequency `k` (0-based) of `preset` against modes per link.
fn preset_curve(
    study: &ConvergenceStudy,
    hubs: HubCondition,
    preset: TipLoadPreset,
    k: usize,
) -> Curve {
    let (x, y) = study
        .assumed_modes
        .iter()
        .filter(|row| row.tip_loads == preset)
        .filter_map(|row| {
            let errors = match hubs {
                HubCondition::Free => &row.hubs_free_error,
                HubCondition::Clamped => &row.hubs_clamped_error,
            };
            errors.get(k).map(|&e| (row.modes_per_link as f64, e))
        })
        .unzip();
    Curve {
        label: preset.to_string(),
        x,
        y,
    }
}
