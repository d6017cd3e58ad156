//! The modal constants are the integrals they claim to be, to round-off, and reach the
//! generated code under the right `Constant` names.

use generated::{Constant, ConstantSource};
use model_spec::{GaussLegendre, LinkConstants, ModalModel, Spec, TipLoadPreset};

fn models() -> Vec<ModalModel> {
    let mut out = Vec::new();
    for preset in TipLoadPreset::ALL {
        for payload in [0.0, 0.1] {
            let spec = Spec::paper()
                .with_tip_loads(preset)
                .with_payload_mass(payload)
                .unwrap()
                .with_modes_per_link(6)
                .unwrap();
            out.push(ModalModel::new(&spec).unwrap());
        }
    }
    out
}

fn close(a: f64, b: f64, tolerance: f64) -> bool {
    (a - b).abs() <= tolerance
}

#[test]
fn rigid_moments_are_exact() {
    for model in models() {
        for (link, c) in model.spec.links.iter().zip(&model.constants) {
            let (rho, l) = (link.rho, link.length);
            assert!(close(c.mass, rho * l, 1e-16));
            assert!(close(c.first_moment, rho * l * l / 2.0, 1e-16));
            assert!(close(c.second_moment, rho * l.powi(3) / 3.0, 1e-16));
        }
    }
}

#[test]
fn constants_do_not_change_with_twice_the_quadrature_panels() {
    let finer = GaussLegendre::new(32, 8);
    for model in models() {
        for (index, modes) in model.links.iter().enumerate() {
            let coarse = &model.constants[index];
            let fine = LinkConstants::from_modes(modes, model.spec.damping, &finer);
            let m = coarse.mass;
            let n = modes.modes.len();
            for j in 0..n {
                assert!(close(coarse.int_phi[j], fine.int_phi[j], 1e-14 * m));
                assert!(close(coarse.int_x_phi[j], fine.int_x_phi[j], 1e-14 * m));
                for k in 0..n {
                    assert!(close(
                        coarse.modal_mass[j][k],
                        fine.modal_mass[j][k],
                        1e-14 * m
                    ));
                    let scale = (coarse.stiffness[j][j] * coarse.stiffness[k][k]).sqrt();
                    assert!(close(
                        coarse.stiffness[j][k],
                        fine.stiffness[j][k],
                        1e-13 * scale
                    ));
                }
            }
        }
    }
}

#[test]
fn modal_first_and_second_moments_match_their_closed_forms() {
    // From EI φ'''' = ρ ω² φ, i.e. φ = φ''''/β⁴:
    // ∫ρφ = ρ [φ''']₀ˡ / β⁴ and ∫ρxφ = ρ [x φ''' − φ'']₀ˡ / β⁴.
    for model in models() {
        for (modes, c) in model.links.iter().zip(&model.constants) {
            let (rho, l) = (modes.link.rho, modes.link.length);
            for (j, mode) in modes.modes.iter().enumerate() {
                let b4 = mode.beta.powi(4);
                let tip = mode.derivatives(l);
                let base = mode.derivatives(0.0);
                let int_phi = rho * (tip[3] - base[3]) / b4;
                let int_x_phi = rho * (l * tip[3] - tip[2] + base[2]) / b4;
                assert!(
                    close(c.int_phi[j], int_phi, 1e-13 * c.mass),
                    "{} vs {int_phi}",
                    c.int_phi[j]
                );
                assert!(close(c.int_x_phi[j], int_x_phi, 1e-13 * c.mass * l));
            }
        }
    }
}

#[test]
fn stiffness_is_omega_squared_times_link_mass_and_diagonal() {
    let mut worst: f64 = 0.0;
    for model in models() {
        for (modes, c) in model.links.iter().zip(&model.constants) {
            for (j, mj) in modes.modes.iter().enumerate() {
                for (k, mk) in modes.modes.iter().enumerate() {
                    let expected = if j == k {
                        mj.omega * mj.omega * c.mass
                    } else {
                        0.0
                    };
                    let residual =
                        (c.stiffness[j][k] - expected).abs() / (mj.omega * mk.omega * c.mass);
                    worst = worst.max(residual);
                }
            }
        }
    }
    assert!(worst < 1e-9, "{worst}");
}

#[test]
fn link_modal_mass_plus_tip_terms_is_link_mass_times_identity() {
    for model in models() {
        for (modes, c) in model.links.iter().zip(&model.constants) {
            let n = modes.modes.len();
            for j in 0..n {
                for k in 0..n {
                    let total = c.modal_mass[j][k]
                        + modes.tip.mass * c.phi_tip[j] * c.phi_tip[k]
                        + modes.tip.inertia * c.dphi_tip[j] * c.dphi_tip[k];
                    let expected = if j == k { c.mass } else { 0.0 };
                    assert!(close(total, expected, 1e-10 * c.mass));
                    assert_eq!(c.modal_mass[j][k], c.modal_mass[k][j]);
                    assert_eq!(c.stiffness[j][k], c.stiffness[k][j]);
                }
            }
        }
    }
}

#[test]
fn damping_is_the_factor_times_the_square_root_of_the_stiffness() {
    let model = ModalModel::new(&Spec::paper()).unwrap();
    for c in &model.constants {
        for j in 0..2 {
            assert_eq!(c.damping[j], 0.1 * c.stiffness[j][j].sqrt());
        }
    }
}

#[test]
fn constant_source_supplies_every_constant_by_zero_based_index() {
    let spec = Spec::paper()
        .with_payload_mass(0.06)
        .unwrap()
        .with_modes_per_link(3)
        .unwrap();
    let model = ModalModel::new(&spec).unwrap();
    for link in 0..2 {
        let c = &model.constants[link];
        assert_eq!(
            model.constant(Constant::Length { link }),
            spec.links[link].length
        );
        assert_eq!(model.constant(Constant::LinkMass { link }), c.mass);
        assert_eq!(
            model.constant(Constant::LinkFirstMoment { link }),
            c.first_moment
        );
        assert_eq!(
            model.constant(Constant::LinkSecondMoment { link }),
            c.second_moment
        );
        for mode in 0..3 {
            assert_eq!(
                model.constant(Constant::ModalFirstMoment { link, mode }),
                c.int_phi[mode]
            );
            assert_eq!(
                model.constant(Constant::ModalSecondMoment { link, mode }),
                c.int_x_phi[mode]
            );
            assert_eq!(
                model.constant(Constant::ModalDamping { link, mode }),
                c.damping[mode]
            );
            assert_eq!(
                model.constant(Constant::ModalDamping { link, mode }),
                0.1 * c.stiffness[mode][mode].sqrt()
            );
            assert_eq!(
                model.constant(Constant::TipDeflection { link, mode }),
                c.phi_tip[mode]
            );
            assert_eq!(
                model.constant(Constant::TipSlope { link, mode }),
                c.dphi_tip[mode]
            );
            for col in 0..3 {
                let row = mode;
                assert_eq!(
                    model.constant(Constant::ModalMass { link, row, col }),
                    c.modal_mass[row][col]
                );
                assert_eq!(
                    model.constant(Constant::ModalStiffness { link, row, col }),
                    c.stiffness[row][col]
                );
            }
        }
        assert_eq!(
            model.constant(Constant::HubInertia { joint: link }),
            spec.hub.inertia[link]
        );
        assert_eq!(
            model.constant(Constant::GearRatio { joint: link }),
            spec.hub.gear_ratio[link]
        );
    }
    assert_eq!(model.constant(Constant::Motor2Mass), 1.0);
    assert_eq!(model.constant(Constant::PayloadMass), 0.06);
    assert_eq!(model.constant(Constant::PayloadInertia), 0.0);
    // Tip values are those of the mode shapes at x = l.
    let mode = &model.links[1].modes[2];
    assert_eq!(
        model.constant(Constant::TipSlope { link: 1, mode: 2 }),
        mode.dphi(0.5)
    );
}

#[test]
fn constants_outside_the_model_are_nan_and_an_error() {
    let model = ModalModel::new(&Spec::paper()).unwrap();
    for constant in [
        Constant::TipDeflection { link: 0, mode: 2 },
        Constant::ModalMass {
            link: 1,
            row: 0,
            col: 2,
        },
        Constant::Length { link: 2 },
        Constant::HubInertia { joint: 2 },
    ] {
        assert!(model.constant(constant).is_nan());
        let message = model.try_constant(constant).unwrap_err().to_string();
        assert!(message.contains("2 modes per link"), "{message}");
    }
}

#[test]
fn invalid_specs_are_rejected_by_the_model_with_the_field() {
    let mut spec = Spec::paper();
    spec.links[1].ei = -1.0;
    let message = ModalModel::new(&spec).unwrap_err().to_string();
    assert_eq!(message, "link[2].ei: must be > 0, got -1");
}
