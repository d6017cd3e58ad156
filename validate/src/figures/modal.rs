//! Figures of the linearised modes (`flexarm modal --plot`): for hubs free (the arm as
//! simulated) and hubs clamped, one panel per flexible mode of `M Q̈ + D Q̇ + K Q = 0` at
//! the linearisation configuration `Q_0` ([`crate::linear::modal`]), drawn as the deflected arm
//! at `Q_0 + a φ` over the undeformed arm at `Q_0` in grey, with the natural frequency and
//! the damping ratio of the mode.
//!
//! The mass-normalised shapes `φ` have no displacement unit of their own, so each is drawn
//! with the amplitude `a` at which the largest displacement of a drawn point from the
//! undeformed arm is [`DISPLAY_FRACTION`] of the reach `l_1 + l_2` (found by bisection on
//! the drawn geometry itself, so the figure's statement holds as drawn).

use crate::linear::modal::{HubCondition, ModalError, ModalSystem, NaturalMode};

use super::arm::{ArmDrawing, ArmError, ArmGeometry, ArmPanel, ArmPlot, ArmShape, Bodies, Pen};
use super::colour;

/// The largest displacement drawn, as a fraction of the reach `l_1 + l_2`.
pub const DISPLAY_FRACTION: f64 = 0.15;

/// Size of one panel, px.
const PANEL_SIZE: (u32, u32) = (520, 300);

/// Height of the figure's heading, px.
const HEADING_HEIGHT: u32 = 84;

/// Why a modal figure could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ModalFigureError {
    /// The modal analysis failed.
    #[error("modal analysis: {0}")]
    Modal(#[from] ModalError),
    /// The arm could not be drawn.
    #[error(transparent)]
    Arm(#[from] ArmError),
    /// No amplitude gives the display size (the mode does not move the arm).
    #[error("mode {mode} ({hubs}) does not move the arm; it cannot be drawn")]
    Motionless {
        /// 1-based mode number.
        mode: usize,
        /// `hubs free` or `hubs clamped`.
        hubs: &'static str,
    },
}

/// The largest distance between corresponding points of two shapes, m.
fn largest_displacement(shape: &ArmShape, reference: &ArmShape) -> f64 {
    shape
        .points()
        .zip(reference.points())
        .map(|(a, b)| (a.0 - b.0).hypot(a.1 - b.1))
        .fold(0.0, f64::max)
}

/// The amplitude `a > 0` at which `Q_0 + a φ` moves some drawn point by `target` metres
/// (bisection to round-off), and the shape there.
fn display_amplitude(
    geometry: &ArmGeometry,
    q0: &[f64],
    shape: &[f64],
    reference: &ArmShape,
    target: f64,
) -> Result<Option<(f64, ArmShape)>, ArmError> {
    let at = |a: f64| -> Result<ArmShape, ArmError> {
        let q: Vec<f64> = q0.iter().zip(shape).map(|(q, phi)| q + a * phi).collect();
        geometry.shape(&q, 1.0)
    };
    let largest_entry = shape.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    if largest_entry == 0.0 {
        return Ok(None);
    }
    // Grow an upper bound from a tiny amplitude (whole doublings), then bisect.
    let mut high = 1e-6 / largest_entry;
    let mut doublings = 0;
    while largest_displacement(&at(high)?, reference) < target {
        high *= 2.0;
        doublings += 1;
        if doublings > 200 {
            return Ok(None);
        }
    }
    let mut low = 0.0;
    for _ in 0..80 {
        let middle = 0.5 * (low + high);
        if largest_displacement(&at(middle)?, reference) < target {
            low = middle;
        } else {
            high = middle;
        }
    }
    Ok(Some((high, at(high)?)))
}

/// The figures `modal_hubs_free` and `modal_hubs_clamped` of `linearised` at `q0`;
/// `context` (the model and configuration, one line) goes under each title.
pub fn modal_figures<const DOF: usize>(
    linearised: &ModalSystem<DOF>,
    q0: &[f64; DOF],
    geometry: &ArmGeometry,
    reach: f64,
    context: &str,
) -> Result<Vec<(String, ArmPlot)>, ModalFigureError> {
    let reference = geometry.shape(q0, 1.0)?;
    let target = DISPLAY_FRACTION * reach;
    [
        (
            HubCondition::Free,
            "hubs free",
            "modal_hubs_free",
            "as simulated",
        ),
        (
            HubCondition::Clamped,
            "hubs clamped",
            "modal_hubs_clamped",
            "hub angles held fixed",
        ),
    ]
    .into_iter()
    .map(|(hubs, name, stem, meaning)| {
        let analysis = linearised.analyse(hubs)?;
        let partners = analysis.damped_partners();
        let panels = analysis
            .natural
            .iter()
            .zip(&partners)
            .enumerate()
            .map(|(index, (mode, damped))| {
                let (_, deflected) =
                    display_amplitude(geometry, q0, &mode.shape, &reference, target)?.ok_or(
                        ModalFigureError::Motionless {
                            mode: index + 1,
                            hubs: name,
                        },
                    )?;
                Ok(panel(
                    index,
                    mode,
                    damped.map(|d| d.damping_ratio),
                    &reference,
                    deflected,
                ))
            })
            .collect::<Result<Vec<_>, ModalFigureError>>()?;
        let columns = panels.len().div_ceil(2).max(1);
        let rows = panels.len().div_ceil(columns).max(1) as u32;
        let plot = ArmPlot {
            title: format!("Linearised modes, {name} ({meaning})"),
            notes: vec![
                context.to_string(),
                format!(
                    "undeformed arm in grey; each mode drawn at the amplitude that moves the \
                     arm by at most {:.0} % of l1 + l2 = {:.3} m",
                    100.0 * DISPLAY_FRACTION,
                    target
                ),
            ],
            panels,
            columns,
            size: (
                columns as u32 * PANEL_SIZE.0,
                rows * PANEL_SIZE.1 + HEADING_HEIGHT,
            ),
        };
        Ok((stem.to_string(), plot))
    })
    .collect()
}

/// The panel of mode `index` (0-based).
fn panel(
    index: usize,
    mode: &NaturalMode,
    damping_ratio: Option<f64>,
    reference: &ArmShape,
    deflected: ArmShape,
) -> ArmPanel {
    let damping = match damping_ratio {
        Some(zeta) => format!("ζ = {zeta:.4}"),
        None => "overdamped".to_string(),
    };
    ArmPanel {
        caption: format!(
            "mode {}: f = {:.3} Hz, {damping}",
            index + 1,
            mode.frequency_hz
        ),
        drawings: vec![
            ArmDrawing {
                shape: reference.clone(),
                pen: Pen::undeformed(),
                bodies: Bodies::Hidden,
            },
            ArmDrawing {
                shape: deflected,
                pen: Pen::solid(colour(1 + index % 5), 3),
                bodies: Bodies::Shown { payload: false },
            },
        ],
        legend: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use model_spec::{ModalModel, Spec};

    #[test]
    fn each_mode_is_drawn_at_the_stated_displacement() {
        let model = ModalModel::new(&Spec::paper()).expect("model");
        assert_eq!(model.modes_per_link(), 2);
        let geometry = ArmGeometry::new(&model, 21).expect("two links");
        let mut q0 = vec![0.0; 6];
        q0[1] = 0.4;
        let reach = model.spec.links[0].length + model.spec.links[1].length;
        let figures = crate::with_arm!(&model, DOF, |arm| {
            let q: [f64; DOF] = std::array::from_fn(|k| q0[k]);
            let linearised = ModalSystem::of_arm(&arm, &q);
            modal_figures(&linearised, &q, &geometry, reach, "test")
        })
        .expect("backend")
        .expect("figures");
        assert_eq!(figures.len(), 2);
        let reference = geometry.shape(&q0, 1.0).expect("reference");
        for (stem, plot) in &figures {
            assert!(stem.starts_with("modal_hubs_"));
            assert_eq!(plot.panels.len(), 4, "2 modes per link: 4 flexible modes");
            for panel in &plot.panels {
                assert!(panel.caption.contains("Hz"), "{}", panel.caption);
                let drawn = largest_displacement(&panel.drawings[1].shape, &reference);
                assert!(
                    (drawn - DISPLAY_FRACTION * reach).abs() <= 1e-9 * reach,
                    "{stem}: {drawn} m"
                );
                assert_eq!(panel.drawings[0].shape, reference);
            }
        }
    }
}
