//! Mode-shape figures (`flexarm modes --plot`): for each link, the clamped–mass shapes
//! `φ_ij(x)`, `0 ≤ x ≤ l_i`, exactly as the model uses them (MODEL.md "Mode shapes":
//! normalised so that `∫ρφ_j φ_k dx + M_E φ_j(l) φ_k(l) + I_E φ_j'(l) φ_k'(l) = m_i δ_jk`,
//! signed so that `φ_ij''(0) > 0`), one curve per mode with its `βl` and frequency in the
//! legend.

use model_spec::ModalModel;

use super::chart::{Curve, Figure, LegendPosition};

/// Points per curve: a mode with `βl ≈ 8` (the third of a light link) has under two
/// half-waves, so 201 points draw it smoothly.
const POINTS_PER_CURVE: usize = 201;

/// The positions `x_k = l k / (N − 1)`, `k = 0 … N − 1`, ending exactly at `l`.
pub fn stations(length: f64, points: usize) -> Vec<f64> {
    let last = points.max(2) - 1;
    (0..=last)
        .map(|k| {
            if k == last {
                length
            } else {
                length * k as f64 / last as f64
            }
        })
        .collect()
}

/// One figure per link, with file stems `modes_link1`, `modes_link2`.
pub fn mode_shape_figures(model: &ModalModel) -> Vec<(String, Figure)> {
    let spec = &model.spec;
    model
        .links
        .iter()
        .enumerate()
        .map(|(index, link)| {
            let x = stations(link.link.length, POINTS_PER_CURVE);
            let curves = link
                .modes
                .iter()
                .enumerate()
                .map(|(j, mode)| Curve {
                    label: format!(
                        "mode {}: βl = {:.4}, f = {:.2} Hz",
                        j + 1,
                        mode.beta_l,
                        mode.frequency_hz()
                    ),
                    x: x.clone(),
                    y: x.iter().map(|&x| mode.phi(x)).collect(),
                })
                .collect();
            let figure = Figure {
                title: format!(
                    "Mode shapes of link {} (tip loads: {}, M_E = {:.4} kg, I_E = {:.3e} kg m²)",
                    index + 1,
                    spec.tip_loads,
                    link.tip.mass,
                    link.tip.inertia
                ),
                x_label: format!("position along link {} x (m)", index + 1),
                y_label: format!(
                    "φ{}j(x), normalised to the link mass m{} = {:.3} kg",
                    index + 1,
                    index + 1,
                    link.link.rho * link.link.length
                ),
                log_y: false,
                legend: LegendPosition::UpperLeft,
                markers: false,
                curves,
            };
            (format!("modes_link{}", index + 1), figure)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use model_spec::Spec;

    #[test]
    fn stations_end_exactly_at_the_tip() {
        let x = stations(0.3, 7);
        assert_eq!(x.len(), 7);
        assert_eq!(x[0], 0.0);
        assert_eq!(x[6], 0.3);
        assert!(x.windows(2).all(|pair| pair[0] < pair[1]));
    }

    #[test]
    fn the_curves_are_the_model_mode_shapes() {
        let model = ModalModel::new(&Spec::paper()).expect("model");
        let figures = mode_shape_figures(&model);
        assert_eq!(figures.len(), 2);
        for (index, (stem, figure)) in figures.iter().enumerate() {
            assert_eq!(stem, &format!("modes_link{}", index + 1));
            let link = &model.links[index];
            assert_eq!(figure.curves.len(), link.modes.len());
            for (curve, mode) in figure.curves.iter().zip(&link.modes) {
                assert!(curve.label.contains(&format!("{:.4}", mode.beta_l)));
                // Clamped base, and the tip value the modal constants use.
                assert_eq!(curve.y[0], 0.0);
                assert_eq!(curve.x.last(), Some(&link.link.length));
                assert_eq!(curve.y.last(), Some(&mode.phi(link.link.length)));
            }
        }
    }
}
