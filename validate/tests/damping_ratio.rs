//! The spec option `[damping] ratio = ζ` (MODEL.md "Damping") gives every assumed mode of
//! either link the modal damping ratio ζ: through the damping matrix `D` the simulation uses
//! together with `K` and the uncoupled link's modal mass by quadrature, and independently from the mode's
//! natural frequency and the modal mass of the normalisation. It also checks the note's
//! conversion: `0.1 √K` is `ζ = 0.05 / √(m_i / 1 kg)`.

use model_spec::{DampingSpec, ModalModel, Spec, TipLoadPreset};
use validate::model::generated::SUPPORTED_MODES_PER_LINK;

const RATIO: f64 = 0.05;

fn model(modes: usize, payload_kg: f64, damping: DampingSpec) -> ModalModel {
    let mut spec = Spec::paper()
        .with_modes_per_link(modes)
        .unwrap()
        .with_payload_mass(payload_kg)
        .unwrap();
    spec.tip_loads = TipLoadPreset::Physical;
    spec.damping = damping;
    ModalModel::new(&spec).unwrap()
}

#[test]
fn every_mode_of_the_uncoupled_link_has_the_damping_ratio_of_the_spec() {
    for modes in SUPPORTED_MODES_PER_LINK {
        for payload_kg in [0.0, 0.5] {
            let model = model(modes, payload_kg, DampingSpec::Ratio(RATIO));
            validate::with_arm!(&model, DOF, |arm| {
                // Route 1: ζ = d / (2 √(k m)) of the single mode `m q̈ + d q̇ + k q = 0` of
                // the uncoupled link (clamped at its hub, carrying its tip loads), with `k`
                // and `d` from the matrices of eq. 27 the simulation uses and `m` the mode's
                // mass by quadrature, `∫ρφ² + M_E φ(l)² + I_E φ'(l)²`.
                let tips = model.spec.tip_loads().expect("tip loads");
                for (index, constants) in model.constants.iter().enumerate() {
                    for j in 0..modes {
                        let k = 2 + index * modes + j;
                        let mass = constants.modal_mass[j][j]
                            + tips[index].mass * constants.phi_tip[j].powi(2)
                            + tips[index].inertia * constants.dphi_tip[j].powi(2);
                        let ratio = arm.matrices.damping()[k][k]
                            / (2.0 * (arm.matrices.stiffness()[k][k] * mass).sqrt());
                        assert!(
                            (ratio - RATIO).abs() <= 1e-9 * RATIO,
                            "{modes} modes, {payload_kg} kg, coordinate {}: ζ = {ratio}",
                            k + 1
                        );
                    }
                }
            })
            .unwrap();
            // Route 2: from the mode's natural frequency ω_ij (the frequency equation) and
            // the normalisation's modal mass m_i = ρ_i l_i, d_ij = 2 ζ ω_ij m_i.
            for (link, constants) in model.links.iter().zip(&model.constants) {
                let modal_mass = link.link.rho * link.link.length;
                for (mode, &damping) in link.modes.iter().zip(&constants.damping) {
                    let expected = 2.0 * RATIO * mode.omega * modal_mass;
                    assert!(
                        (damping - expected).abs() <= 1e-12 * expected,
                        "{damping} vs {expected}"
                    );
                }
            }
        }
    }
}

#[test]
fn the_paper_factor_is_a_ratio_that_scales_with_the_inverse_root_of_the_modal_mass() {
    let paper = model(2, 0.0, DampingSpec::SqrtStiffnessFactor(0.1));
    for (index, link) in paper.links.iter().enumerate() {
        let modal_mass = link.link.rho * link.link.length;
        let equivalent = model(2, 0.0, DampingSpec::Ratio(0.05 / modal_mass.sqrt()));
        for (factor, ratio) in paper.constants[index]
            .damping
            .iter()
            .zip(&equivalent.constants[index].damping)
        {
            assert!(
                (factor - ratio).abs() <= 1e-9 * factor,
                "{factor} vs {ratio}"
            );
        }
    }
}
