//! The modal constants of the foreshortened kinematics are the integrals they claim to be:
//! exact for polynomial shapes, equal to their single-integral forms (integration by parts)
//! for the mode shapes, unchanged by a finer rule, symmetric in their indices, and reach the
//! generated code under their `Constant` names.

use generated::{Constant, ConstantSource};
use model_spec::{ForeshorteningConstants, GaussLegendre, ModalModel, Spec, TipLoadPreset};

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

/// The scale of the constants that carry `Ψ_jk`: `√(Ψ_jj(l) Ψ_kk(l))`.
fn scale(c: &ForeshorteningConstants, j: usize, k: usize) -> f64 {
    (c.tip[j][j] * c.tip[k][k]).sqrt()
}

#[test]
fn monomial_shapes_give_the_closed_forms() {
    // φ_j = x^{a_j}: Ψ_jk = a_j a_k x^{p} / p with p = a_j + a_k − 1, and every integral is
    // one of a monomial.
    let (rho, l) = (0.3, 0.7);
    let powers = [2.0, 3.0, 5.0];
    let constants = ForeshorteningConstants::from_shapes(
        rho,
        l,
        powers.len(),
        |j, x| {
            let a: f64 = powers[j];
            [
                x.powf(a),
                a * x.powf(a - 1.0),
                a * (a - 1.0) * x.powf(a - 2.0),
            ]
        },
        &GaussLegendre::modal(),
    );
    let psi = |j: usize, k: usize| {
        let p = powers[j] + powers[k] - 1.0;
        (powers[j] * powers[k] / p, p)
    };
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-13 * b.abs();
    for j in 0..3 {
        for k in 0..3 {
            let (c, p) = psi(j, k);
            assert!(close(constants.tip[j][k], c * l.powf(p)));
            assert!(close(
                constants.integral[j][k],
                rho * c * l.powf(p + 1.0) / (p + 1.0)
            ));
            assert!(close(
                constants.first_moment[j][k],
                rho * c * l.powf(p + 2.0) / (p + 2.0)
            ));
            for (i, a) in powers.iter().enumerate() {
                assert!(
                    close(
                        constants.modal_moment[i][j][k],
                        rho * c * l.powf(p + a + 1.0) / (p + a + 1.0)
                    ),
                    "∫ρ φ_{i} Ψ_{j}{k}"
                );
            }
            for m in 0..3 {
                for n in 0..3 {
                    let (d, q) = psi(m, n);
                    assert!(close(
                        constants.product[j][k][m][n],
                        rho * c * d * l.powf(p + q + 1.0) / (p + q + 1.0)
                    ));
                    // φ_j'' φ_k'' φ_m' φ_n' is the monomial of power
                    // a_j + a_k + a_m + a_n − 6, times its coefficients.
                    let [aj, ak, am, an] = [powers[j], powers[k], powers[m], powers[n]];
                    let power = aj + ak + am + an - 6.0;
                    let coefficient = aj * (aj - 1.0) * ak * (ak - 1.0) * am * an;
                    assert!(
                        close(
                            constants.curvature_slope[j][k][m][n],
                            coefficient * l.powf(power + 1.0) / (power + 1.0)
                        ),
                        "∫ φ_{j}'' φ_{k}'' φ_{m}' φ_{n}'"
                    );
                }
            }
        }
    }
}

#[test]
fn constants_equal_their_single_integral_forms() {
    // By parts: ∫₀^l Ψ = ∫ (l − ξ) φ_j'φ_k' dξ, ∫₀^l x Ψ = ∫ ½ (l² − ξ²) φ_j'φ_k' dξ, and
    // ∫₀^l φ_i Ψ = ∫ (Φ_i(l) − Φ_i(ξ)) φ_j'φ_k' dξ with Φ_i(x) = ∫₀ˣ φ_i = (φ_i'''(x) −
    // φ_i'''(0)) / β_i⁴ (the beam equation φ'''' = β⁴ φ); Ψ(l) = ∫₀^l φ_j'φ_k'.
    let rule = GaussLegendre::modal();
    let mut worst = 0.0_f64;
    for model in models() {
        for (modes, c) in model.links.iter().zip(&model.foreshortening) {
            let (rho, l) = (modes.link.rho, modes.link.length);
            let n = modes.modes.len();
            let antiderivative = |i: usize, x: f64| {
                let mode = &modes.modes[i];
                (mode.derivatives(x)[3] - mode.derivatives(0.0)[3]) / mode.beta.powi(4)
            };
            for j in 0..n {
                for k in 0..n {
                    let slopes = |x: f64| modes.modes[j].dphi(x) * modes.modes[k].dphi(x);
                    let s = scale(c, j, k);
                    let tip = rule.integrate(0.0, l, slopes);
                    let integral = rho * rule.integrate(0.0, l, |x| (l - x) * slopes(x));
                    let moment =
                        rho * rule.integrate(0.0, l, |x| 0.5 * (l * l - x * x) * slopes(x));
                    let mut errors = vec![
                        (c.tip[j][k] - tip).abs() / s,
                        (c.integral[j][k] - integral).abs() / (rho * l * s),
                        (c.first_moment[j][k] - moment).abs() / (rho * l * l * s),
                    ];
                    for i in 0..n {
                        let value = rho
                            * rule.integrate(0.0, l, |x| {
                                (antiderivative(i, l) - antiderivative(i, x)) * slopes(x)
                            });
                        errors.push((c.modal_moment[i][j][k] - value).abs() / (rho * l * s));
                    }
                    for error in errors {
                        worst = worst.max(error);
                    }
                }
            }
        }
    }
    eprintln!("worst relative difference from the single-integral forms: {worst:.1e}");
    assert!(worst < 1e-12, "{worst:e}");
}

#[test]
fn constants_do_not_change_with_twice_the_quadrature_panels() {
    let finer = GaussLegendre::new(32, 8);
    let mut worst = 0.0_f64;
    for model in models() {
        for (modes, coarse) in model.links.iter().zip(&model.foreshortening) {
            let fine = ForeshorteningConstants::from_modes(modes, &finer);
            let (rho, l) = (modes.link.rho, modes.link.length);
            let n = modes.modes.len();
            for j in 0..n {
                for k in 0..n {
                    let s = scale(coarse, j, k);
                    let mut errors = vec![
                        (coarse.tip[j][k] - fine.tip[j][k]).abs() / s,
                        (coarse.integral[j][k] - fine.integral[j][k]).abs() / (rho * l * s),
                        (coarse.first_moment[j][k] - fine.first_moment[j][k]).abs()
                            / (rho * l * l * s),
                    ];
                    for i in 0..n {
                        errors.push(
                            (coarse.modal_moment[i][j][k] - fine.modal_moment[i][j][k]).abs()
                                / (rho * l * s),
                        );
                        for m in 0..n {
                            let t = s * scale(coarse, i, m);
                            errors.push(
                                (coarse.product[j][k][i][m] - fine.product[j][k][i][m]).abs()
                                    / (rho * l * t),
                            );
                            // Scaled by the largest entry of its (j, k) curvature block.
                            let block = coarse.curvature_slope[j][k]
                                .iter()
                                .flatten()
                                .chain(coarse.curvature_slope[j][j].iter().flatten())
                                .chain(coarse.curvature_slope[k][k].iter().flatten())
                                .fold(0.0_f64, |a, b| a.max(b.abs()));
                            errors.push(
                                (coarse.curvature_slope[j][k][i][m]
                                    - fine.curvature_slope[j][k][i][m])
                                    .abs()
                                    / block,
                            );
                        }
                    }
                    for error in errors {
                        worst = worst.max(error);
                    }
                }
            }
        }
    }
    eprintln!("worst relative change with twice the panels: {worst:.1e}");
    assert!(worst < 1e-13, "{worst:e}");
}

#[test]
fn constants_are_symmetric_in_their_indices_bit_for_bit() {
    for model in models() {
        let n = model.modes_per_link();
        for link in 0..2 {
            let value = |constant: Constant| model.try_constant(constant).unwrap().to_bits();
            for j in 0..n {
                for k in 0..n {
                    let (row, col) = (j, k);
                    let swapped = |c: fn(usize, usize, usize) -> Constant| {
                        assert_eq!(value(c(link, row, col)), value(c(link, col, row)));
                    };
                    swapped(|link, row, col| Constant::TipForeshortening { link, row, col });
                    swapped(|link, row, col| Constant::ForeshorteningIntegral { link, row, col });
                    swapped(|link, row, col| Constant::ForeshorteningFirstMoment {
                        link,
                        row,
                        col,
                    });
                    for mode in 0..n {
                        assert_eq!(
                            value(Constant::ForeshorteningModalMoment {
                                link,
                                mode,
                                row: j,
                                col: k
                            }),
                            value(Constant::ForeshorteningModalMoment {
                                link,
                                mode,
                                row: k,
                                col: j
                            })
                        );
                    }
                    for l in 0..n {
                        for m in 0..n {
                            let product = |first: [usize; 2], second: [usize; 2]| {
                                value(Constant::ForeshorteningProduct {
                                    link,
                                    first,
                                    second,
                                })
                            };
                            let reference = product([j, k], [l, m]);
                            assert_eq!(product([k, j], [l, m]), reference);
                            assert_eq!(product([j, k], [m, l]), reference);
                            assert_eq!(product([l, m], [j, k]), reference);
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn constant_names_reach_the_right_values() {
    let model = ModalModel::new(&Spec::paper().with_modes_per_link(3).unwrap()).unwrap();
    let c = &model.foreshortening[1];
    let read = |constant| model.constant(constant);
    assert_eq!(
        read(Constant::TipForeshortening {
            link: 1,
            row: 0,
            col: 2
        }),
        c.tip[0][2]
    );
    assert_eq!(
        read(Constant::ForeshorteningIntegral {
            link: 1,
            row: 1,
            col: 2
        }),
        c.integral[1][2]
    );
    assert_eq!(
        read(Constant::ForeshorteningFirstMoment {
            link: 1,
            row: 2,
            col: 2
        }),
        c.first_moment[2][2]
    );
    assert_eq!(
        read(Constant::ForeshorteningModalMoment {
            link: 1,
            mode: 2,
            row: 0,
            col: 1
        }),
        c.modal_moment[2][0][1]
    );
    assert_eq!(
        read(Constant::ForeshorteningProduct {
            link: 1,
            first: [0, 1],
            second: [2, 2]
        }),
        c.product[0][1][2][2]
    );
    // An index outside the model is NaN through `ConstantSource`, an error through
    // `try_constant`.
    let outside = Constant::ForeshorteningProduct {
        link: 0,
        first: [0, 3],
        second: [0, 0],
    };
    assert!(read(outside).is_nan());
    assert!(model.try_constant(outside).is_err());
    // Ψ_jj(l) = ∫ φ_j'² > 0 and ∫ρ Ψ_jj > 0: a bent link is shorter.
    for c in &model.foreshortening {
        for j in 0..3 {
            assert!(c.tip[j][j] > 0.0 && c.integral[j][j] > 0.0);
        }
    }
}
