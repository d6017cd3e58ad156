//! The strain energy of the curvature of the deformed centre line beyond its quadratic part
//! (MODEL.md, "Foreshortening": the strain energy). An inextensible link whose points move by
//! `u(x) = −½ ∫₀ˣ v'²` has the curvature `κ = v'' / √(1 − v'²)`, so
//! `½ EI κ² = ½ EI v''² (1 + v'² + …)`. The foreshortened model keeps the fourth-order term,
//! the order of the foreshortening itself:
//!
//! `U_κ(q) = ½ Σ_i EI_i ∫₀^{l_i} v_i''² v_i'² dx = ½ Σ_i EI_i Σ_jklm S^i_jklm q_ij q_ik q_il q_im`,
//!
//! with `S^i` the fully symmetrised `C^i_jklm = ∫ φ_j'' φ_k'' φ_l' φ_m' dx` of model_spec
//! (`ForeshorteningConstants::curvature_slope`): the average of `C` over the six ways to
//! choose which pair of the four indices carries the curvatures. Then
//!
//! - the force `∂U_κ/∂q_a = 2 EI Σ_bcd S_abcd q_b q_c q_d`,
//! - the stiffness `∂²U_κ/∂q_a∂q_b = 6 EI Σ_cd S_abcd q_c q_d`,
//!
//! both zero at `q = 0`: the term changes no frequency about rest, only the response once the
//! links bend. It is a polynomial with constant coefficients, like `½ qᵀ K q`, and is
//! evaluated here for the generated backends, outside the generated code (decision 0016);
//! the numeric reference model integrates `v''² v'²` at its quadrature nodes instead.

use model_spec::ModalModel;

/// The quartic strain energy `U_κ` of both links, its gradient and its Hessian.
#[derive(Clone, Debug, PartialEq)]
pub struct CurvatureStrain {
    /// Modes per link `n`.
    modes_per_link: usize,
    /// `EI_i S^i_abcd`, link-major, each link's `n⁴` entries flattened `[a][b][c][d]`.
    coefficients: Vec<f64>,
}

impl CurvatureStrain {
    /// The term of `model` if its kinematics are foreshortened, `None` for the paper's
    /// (whose strain energy is `½ qᵀ K q` alone).
    pub fn of_model(model: &ModalModel) -> Option<CurvatureStrain> {
        model.spec.foreshortening.then(|| Self::of_constants(model))
    }

    /// The term of `model`'s foreshortening constants, whatever its kinematics, for the
    /// two-link model with the same count `n` on both links (`n` is link 1's).
    pub fn of_constants(model: &ModalModel) -> CurvatureStrain {
        let n = model.modes_per_link();
        let mut coefficients = Vec::with_capacity(2 * n.pow(4));
        for (constants, link) in model.foreshortening.iter().zip(&model.spec.links) {
            let c = &constants.curvature_slope;
            for a in 0..n {
                for b in 0..n {
                    for d3 in 0..n {
                        for d4 in 0..n {
                            let (x, y, z, w) = (a, b, d3, d4);
                            let symmetric = (c[x][y][z][w]
                                + c[x][z][y][w]
                                + c[x][w][y][z]
                                + c[y][z][x][w]
                                + c[y][w][x][z]
                                + c[z][w][x][y])
                                / 6.0;
                            coefficients.push(link.ei * symmetric);
                        }
                    }
                }
            }
        }
        CurvatureStrain {
            modes_per_link: n,
            coefficients,
        }
    }

    /// Link `link`'s `EI S` and its modal coordinates inside `Q`.
    fn link<'a, const DOF: usize>(
        &'a self,
        q: &'a [f64; DOF],
        link: usize,
    ) -> (&'a [f64], &'a [f64]) {
        let n = self.modes_per_link;
        let size = n.pow(4);
        (
            &self.coefficients[link * size..(link + 1) * size],
            &q[2 + link * n..2 + (link + 1) * n],
        )
    }

    /// `U_κ(q)`, J.
    pub fn energy<const DOF: usize>(&self, q: &[f64; DOF]) -> f64 {
        let n = self.modes_per_link;
        let mut energy = 0.0;
        for link in 0..2 {
            let (s, modal) = self.link(q, link);
            let mut sum = 0.0;
            for (abc, value) in s.chunks_exact(n).zip(third_order(modal)) {
                let row: f64 = abc.iter().zip(modal).map(|(s, q)| s * q).sum();
                sum += row * value;
            }
            energy += 0.5 * sum;
        }
        energy
    }

    /// Adds `∂U_κ/∂Q` to `force` (zero in the joint-angle rows).
    pub fn add_force<const DOF: usize>(&self, q: &[f64; DOF], force: &mut [f64; DOF]) {
        let n = self.modes_per_link;
        for link in 0..2 {
            let (s, modal) = self.link(q, link);
            for a in 0..n {
                let mut sum = 0.0;
                for b in 0..n {
                    for c in 0..n {
                        let qbc = modal[b] * modal[c];
                        let row = &s[((a * n + b) * n + c) * n..][..n];
                        let inner: f64 = row.iter().zip(modal).map(|(s, q)| s * q).sum();
                        sum += qbc * inner;
                    }
                }
                force[2 + link * n + a] += 2.0 * sum;
            }
        }
    }

    /// Adds `∂²U_κ/∂Q²` to `stiffness` (zero in the joint-angle rows and columns).
    pub fn add_stiffness<const DOF: usize>(
        &self,
        q: &[f64; DOF],
        stiffness: &mut [[f64; DOF]; DOF],
    ) {
        let n = self.modes_per_link;
        for link in 0..2 {
            let (s, modal) = self.link(q, link);
            let offset = 2 + link * n;
            for a in 0..n {
                for b in 0..n {
                    let mut sum = 0.0;
                    for c in 0..n {
                        let row = &s[((a * n + b) * n + c) * n..][..n];
                        let inner: f64 = row.iter().zip(modal).map(|(s, q)| s * q).sum();
                        sum += modal[c] * inner;
                    }
                    stiffness[offset + a][offset + b] += 6.0 * sum;
                }
            }
        }
    }
}

/// The products `q_a q_b q_c` in the order `[a][b][c]`, as an iterator (no allocation).
fn third_order(modal: &[f64]) -> impl Iterator<Item = f64> + '_ {
    modal.iter().flat_map(move |&qa| {
        modal
            .iter()
            .flat_map(move |&qb| modal.iter().map(move |&qc| qa * qb * qc))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use model_spec::Spec;

    fn strain(modes: usize) -> (CurvatureStrain, usize) {
        let spec = Spec::paper()
            .with_modes_per_link(modes)
            .unwrap()
            .with_foreshortening(true);
        let model = ModalModel::new(&spec).unwrap();
        (CurvatureStrain::of_model(&model).unwrap(), modes)
    }

    #[test]
    fn the_paper_kinematics_have_no_curvature_term() {
        let model = ModalModel::new(&Spec::paper()).unwrap();
        assert!(CurvatureStrain::of_model(&model).is_none());
    }

    #[test]
    fn force_and_stiffness_are_the_derivatives_of_the_energy() {
        // The energy is a quartic and the force a cubic, so Richardson's combination of
        // central differences at h and h/2, (4 D(h/2) − D(h)) / 3, has no truncation error
        // left (the next term of the series is the fifth derivative): it differs from the
        // analytic derivative by round-off only.
        let (strain, _) = strain(2);
        let q: [f64; 6] = [0.3, -0.2, 0.021, -0.004, -0.013, 0.006];
        let mut force = [0.0; 6];
        strain.add_force(&q, &mut force);
        let mut stiffness = [[0.0; 6]; 6];
        strain.add_stiffness(&q, &mut stiffness);
        let shifted = |a: usize, delta: f64| {
            let mut p = q;
            p[a] += delta;
            p
        };
        let force_at = |p: &[f64; 6]| {
            let mut f = [0.0; 6];
            strain.add_force(p, &mut f);
            f
        };
        let richardson = |difference: &dyn Fn(f64) -> f64, h: f64| {
            (4.0 * difference(h / 2.0) - difference(h)) / 3.0
        };
        let largest_force = force.iter().fold(0.0_f64, |m, f| m.max(f.abs()));
        let largest_stiffness = stiffness
            .iter()
            .flatten()
            .fold(0.0_f64, |m, k| m.max(k.abs()));
        let h = 1e-3;
        for a in 0..6 {
            let energy_difference = |h: f64| {
                (strain.energy(&shifted(a, h)) - strain.energy(&shifted(a, -h))) / (2.0 * h)
            };
            let by_difference = richardson(&energy_difference, h);
            assert!(
                (force[a] - by_difference).abs() <= 1e-9 * largest_force,
                "∂U/∂Q_{}: {} against {by_difference}",
                a + 1,
                force[a]
            );
            for (b, row) in stiffness.iter().enumerate() {
                let force_difference = |h: f64| {
                    (force_at(&shifted(a, h))[b] - force_at(&shifted(a, -h))[b]) / (2.0 * h)
                };
                let by_difference = richardson(&force_difference, h);
                assert!(
                    (row[a] - by_difference).abs() <= 1e-9 * largest_stiffness,
                    "∂²U/∂Q_{}∂Q_{}: {} against {by_difference}",
                    b + 1,
                    a + 1,
                    row[a]
                );
            }
        }
        assert_eq!(force[..2], [0.0, 0.0]);
        assert!(stiffness[..2].iter().flatten().all(|&k| k == 0.0));
    }

    #[test]
    fn the_energy_is_quartic_and_positive() {
        let (strain, _) = strain(3);
        let q: [f64; 8] = [0.0, 0.0, 0.01, -0.003, 0.001, -0.02, 0.004, 0.0005];
        let doubled: [f64; 8] = std::array::from_fn(|k| 2.0 * q[k]);
        let energy = strain.energy(&q);
        assert!(energy > 0.0);
        assert!((strain.energy(&doubled) - 16.0 * energy).abs() <= 1e-13 * energy);
    }
}
