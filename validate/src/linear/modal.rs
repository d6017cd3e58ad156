//! Linearised modal analysis of `M Q̈ + D Q̇ + K Q = 0` at a fixed configuration: undamped
//! natural frequencies and mass-normalised mode shapes from `K φ = ω² M φ` (Cholesky
//! `M = L Lᵀ` and the symmetric eigenproblem of `L⁻¹ K L⁻ᵀ`), and damped frequencies and
//! damping ratios from the eigenvalues `λ` of the state matrix `[[0, I], [−M⁻¹K, −M⁻¹D]]`
//! (`ω_d = |Im λ|`, `ζ = −Re λ / |λ|`).
//!
//! The leading `rigid_coordinates` entries of `Q` (the hub angles θ1, θ2) carry no stiffness
//! and no damping. Two boundary conditions at the hubs are analysed:
//! - [`HubCondition::Free`]: the arm as simulated (hubs free to turn). The rigid coordinates
//!   are eliminated exactly: their rows of the equations read `M_rr r̈ + M_rf q̈ = 0`, so
//!   `r̈ = −M_rr⁻¹ M_rf q̈`, and the flexible coordinates obey
//!   `(M_ff − M_fr M_rr⁻¹ M_rf) q̈ + D_ff q̇ + K_ff q = 0` (a Schur complement). This gives
//!   the same flexible frequencies as the full problem without its zero eigenvalues, whose
//!   Jordan blocks in the state matrix would otherwise perturb the damped eigenvalues at the
//!   `√ε` level. The shapes are completed with `r = −M_rr⁻¹ M_rf q`.
//! - [`HubCondition::Clamped`]: hubs held fixed; the rigid rows and columns are deleted.
//!
//! Computed with faer (dense LLᵀ, self-adjoint and real non-symmetric eigensolvers).

use crate::model::{Arm, Dynamics};
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::prelude::*;
use faer::{Mat, Side};

/// Number of rigid (hub-angle) coordinates leading `Q` in the arm model (θ1, θ2).
pub const HUB_COORDINATES: usize = 2;

/// A damped mode pairs with a natural mode if `| |λ| − ω | ≤ PAIRING_TOLERANCE · ω`.
pub const PAIRING_TOLERANCE: f64 = 0.2;

/// Boundary condition at the hubs for the modal analysis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HubCondition {
    /// Hubs free to rotate (the simulated arm; rigid modes eliminated).
    Free,
    /// Hubs clamped (rigid rows and columns deleted).
    Clamped,
}

/// A complex eigenvalue `λ = re + i im` of a state matrix, 1/s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ComplexEigenvalue {
    /// Real part, 1/s (negative for a decaying mode).
    pub re: f64,
    /// Imaginary part, rad/s.
    pub im: f64,
}

impl ComplexEigenvalue {
    /// Modulus `|λ|`, 1/s.
    pub fn modulus(&self) -> f64 {
        self.re.hypot(self.im)
    }
}

/// An undamped natural mode of `K φ = ω² M φ`.
#[derive(Clone, Debug, PartialEq)]
pub struct NaturalMode {
    /// Natural angular frequency `ω`, rad/s.
    pub angular_frequency: f64,
    /// Natural frequency `ω / 2π`, Hz.
    pub frequency_hz: f64,
    /// Mode shape in all `DOF` coordinates (rad for hub angles, modal units otherwise),
    /// mass-normalised `φᵀ M φ = 1` with the full `M`; for clamped hubs the rigid entries are
    /// zero. Sign: the entry of largest magnitude is positive.
    pub shape: Vec<f64>,
}

/// A damped oscillatory mode: one complex-conjugate pair `λ, λ̄` of the state matrix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DampedMode {
    /// The eigenvalue of the pair with `Im λ > 0`, 1/s.
    pub eigenvalue: ComplexEigenvalue,
    /// Damped angular frequency `ω_d = |Im λ|`, rad/s.
    pub damped_angular_frequency: f64,
    /// Damped frequency `ω_d / 2π`, Hz.
    pub damped_frequency_hz: f64,
    /// `|λ|`, rad/s: the undamped frequency for proportional damping.
    pub undamped_angular_frequency: f64,
    /// Damping ratio `ζ = −Re λ / |λ|` (dimensionless).
    pub damping_ratio: f64,
}

/// Modal results for one hub condition; flexible modes only, ascending in frequency.
#[derive(Clone, Debug, PartialEq)]
pub struct ModalAnalysis {
    /// The hub condition analysed.
    pub hubs: HubCondition,
    /// Undamped modes, ascending in `ω`.
    pub natural: Vec<NaturalMode>,
    /// Oscillatory damped modes, ascending in `|λ|`.
    pub damped: Vec<DampedMode>,
    /// Real eigenvalues (overdamped, non-oscillatory motions), 1/s, ascending in magnitude.
    /// Empty for light damping.
    pub overdamped: Vec<f64>,
}

impl ModalAnalysis {
    /// The damped mode of each natural mode, in the order of `natural`: each damped mode, in
    /// ascending `|λ|`, takes the natural mode not yet taken that is nearest in `ω` to its
    /// `|λ|`, if within [`PAIRING_TOLERANCE`]; a natural mode left without one is
    /// overdamped (`None`).
    pub fn damped_partners(&self) -> Vec<Option<DampedMode>> {
        let mut paired = vec![None; self.natural.len()];
        for damped in &self.damped {
            let candidate = self
                .natural
                .iter()
                .enumerate()
                .filter(|(index, _)| paired[*index].is_none())
                .map(|(index, natural)| {
                    let mismatch = (damped.undamped_angular_frequency - natural.angular_frequency)
                        .abs()
                        / natural.angular_frequency.max(f64::MIN_POSITIVE);
                    (index, mismatch)
                })
                .min_by(|a, b| a.1.total_cmp(&b.1));
            if let Some((index, mismatch)) = candidate {
                if mismatch <= PAIRING_TOLERANCE {
                    paired[index] = Some(*damped);
                }
            }
        }
        paired
    }
}

/// Why a modal analysis failed.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ModalError {
    /// An input matrix entry is NaN or infinite.
    #[error("{matrix}[{}][{}] is not finite ({value})", .row + 1, .col + 1)]
    NotFinite {
        /// `mass`, `stiffness` or `damping`.
        matrix: &'static str,
        /// Row index, from 0 (the message numbers rows and columns from 1).
        row: usize,
        /// Column index, from 0.
        col: usize,
        /// The entry.
        value: f64,
    },
    /// The (reduced) mass matrix has no Cholesky factor.
    #[error("{which} mass matrix is not positive definite")]
    MassNotPositiveDefinite {
        /// Which matrix: `full`, `rigid block`, `flexible (hubs free)`, `flexible (hubs clamped)`.
        which: &'static str,
    },
    /// Stiffness or damping acts on a rigid coordinate, so the exact elimination of the hub
    /// angles does not apply.
    #[error(
        "{matrix}[{}][{}] = {value} couples rigid coordinate {}; hub rows and columns must be zero",
        .row + 1,
        .col + 1,
        .rigid + 1
    )]
    RigidCoordinateLoaded {
        /// `stiffness` or `damping`.
        matrix: &'static str,
        /// The rigid coordinate, from 0 (the message numbers coordinates from 1).
        rigid: usize,
        /// Row index, from 0.
        row: usize,
        /// Column index, from 0.
        col: usize,
        /// The non-zero entry.
        value: f64,
    },
    /// More rigid coordinates than coordinates.
    #[error("{rigid} rigid coordinates requested but the model has only {dof} coordinates")]
    TooManyRigidCoordinates {
        /// Requested number of rigid coordinates.
        rigid: usize,
        /// Number of coordinates `DOF`.
        dof: usize,
    },
    /// `L⁻¹ K L⁻ᵀ` has a clearly negative eigenvalue: `K` is not positive semidefinite.
    #[error("stiffness is not positive semidefinite: ω² = {omega_squared} (rad/s)²")]
    NegativeStiffness {
        /// The negative eigenvalue, (rad/s)².
        omega_squared: f64,
    },
    /// faer's eigensolver did not converge.
    #[error("eigensolver did not converge ({0})")]
    EigenNoConvergence(&'static str),
}

/// The constant-coefficient linearisation `M Q̈ + D Q̇ + K Q = 0` at one configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct ModalSystem<const DOF: usize> {
    /// Mass matrix `M` at the configuration, SI units.
    pub mass: [[f64; DOF]; DOF],
    /// Stiffness `K` (zero rigid rows and columns).
    pub stiffness: [[f64; DOF]; DOF],
    /// Damping `D` (zero rigid rows and columns).
    pub damping: [[f64; DOF]; DOF],
    /// Number of leading rigid coordinates (no stiffness, no damping): the joint angles, one
    /// per link ([`HUB_COORDINATES`] for the paper's arm).
    pub rigid_coordinates: usize,
}

impl<const DOF: usize> ModalSystem<DOF> {
    /// The arm linearised at configuration `q` (at rest: the bias is quadratic in `Q̇`, so
    /// it drops out of the linearisation), with its joint angles, one per link, as the rigid
    /// coordinates.
    pub fn of_arm<const LINKS: usize, B: Dynamics<DOF, LINKS>>(
        arm: &Arm<B, DOF, LINKS>,
        q: &[f64; DOF],
    ) -> ModalSystem<DOF> {
        ModalSystem {
            mass: arm.dynamics.mass_matrix(q),
            stiffness: *arm.matrices.stiffness(),
            damping: *arm.matrices.damping(),
            rigid_coordinates: LINKS,
        }
    }

    /// Undamped natural modes of the flexible coordinates, ascending.
    pub fn natural_modes(&self, hubs: HubCondition) -> Result<Vec<NaturalMode>, ModalError> {
        let reduced = self.reduce(hubs)?;
        let n = reduced.mass.nrows();
        let mass_factor =
            reduced
                .mass
                .llt(Side::Lower)
                .map_err(|_| ModalError::MassNotPositiveDefinite {
                    which: reduced.mass_name,
                })?;
        let lower = mass_factor.L();
        // L⁻¹ K L⁻ᵀ: X = L⁻¹ K, then L⁻¹ Xᵀ (= L⁻¹ K L⁻ᵀ as K is symmetric).
        let mut scaled = reduced.stiffness.clone();
        solve_lower_triangular_in_place(lower, scaled.as_mut(), Par::Seq);
        let mut scaled_t = scaled.transpose().to_owned();
        solve_lower_triangular_in_place(lower, scaled_t.as_mut(), Par::Seq);
        // Symmetrise away the round-off before the self-adjoint solver.
        let symmetric = Mat::from_fn(n, n, |i, j| 0.5 * (scaled_t[(i, j)] + scaled_t[(j, i)]));
        let eigen = symmetric
            .self_adjoint_eigen(Side::Lower)
            .map_err(|_| ModalError::EigenNoConvergence("self-adjoint L⁻¹KL⁻ᵀ"))?;
        let omega_squared = eigen.S().column_vector();
        let largest = (0..n).map(|i| omega_squared[i].abs()).fold(0.0, f64::max);
        // φ_f = L⁻ᵀ y: then φ_fᵀ M_eff φ_f = yᵀ y = 1.
        let mut shapes_flexible = eigen.U().to_owned();
        solve_upper_triangular_in_place(lower.transpose(), shapes_flexible.as_mut(), Par::Seq);
        let shapes_rigid = reduced.complete_rigid(&shapes_flexible);

        let mut modes = Vec::with_capacity(n);
        for mode in 0..n {
            let w2 = omega_squared[mode];
            // Round-off can leave a zero eigenvalue slightly negative; anything beyond that
            // means K is indefinite, which no beam stiffness is.
            if w2 < -1e-12 * largest.max(f64::MIN_POSITIVE) {
                return Err(ModalError::NegativeStiffness { omega_squared: w2 });
            }
            let angular_frequency = w2.max(0.0).sqrt();
            let mut shape = vec![0.0; DOF];
            for (i, value) in shape.iter_mut().enumerate().take(self.rigid_coordinates) {
                *value = shapes_rigid.as_ref().map_or(0.0, |r| r[(i, mode)]);
            }
            for i in 0..n {
                shape[self.rigid_coordinates + i] = shapes_flexible[(i, mode)];
            }
            let dominant =
                shape
                    .iter()
                    .copied()
                    .fold(0.0_f64, |a, b| if b.abs() > a.abs() { b } else { a });
            if dominant < 0.0 {
                shape.iter_mut().for_each(|v| *v = -*v);
            }
            modes.push(NaturalMode {
                angular_frequency,
                frequency_hz: angular_frequency / std::f64::consts::TAU,
                shape,
            });
        }
        Ok(modes)
    }

    /// Damped modes of the flexible coordinates from the state-matrix eigenvalues:
    /// `(oscillatory pairs ascending in |λ|, real eigenvalues ascending in magnitude)`.
    pub fn damped_modes(
        &self,
        hubs: HubCondition,
    ) -> Result<(Vec<DampedMode>, Vec<f64>), ModalError> {
        let reduced = self.reduce(hubs)?;
        let eigenvalues = state_eigenvalues(
            &reduced.mass,
            &reduced.stiffness,
            &reduced.damping,
            reduced.mass_name,
        )?;
        let mut oscillatory = Vec::new();
        let mut overdamped = Vec::new();
        for lambda in eigenvalues {
            // faer's real Schur form returns real eigenvalues with an exactly zero imaginary
            // part and complex ones in exact conjugate pairs; keep one of each pair.
            if lambda.im > 0.0 {
                let modulus = lambda.modulus();
                oscillatory.push(DampedMode {
                    eigenvalue: lambda,
                    damped_angular_frequency: lambda.im,
                    damped_frequency_hz: lambda.im / std::f64::consts::TAU,
                    undamped_angular_frequency: modulus,
                    damping_ratio: -lambda.re / modulus,
                });
            } else if lambda.im == 0.0 {
                overdamped.push(lambda.re);
            }
        }
        oscillatory.sort_by(|a, b| {
            a.undamped_angular_frequency
                .total_cmp(&b.undamped_angular_frequency)
        });
        overdamped.sort_by(|a, b| a.abs().total_cmp(&b.abs()));
        Ok((oscillatory, overdamped))
    }

    /// Natural and damped modes for one hub condition.
    pub fn analyse(&self, hubs: HubCondition) -> Result<ModalAnalysis, ModalError> {
        let natural = self.natural_modes(hubs)?;
        let (damped, overdamped) = self.damped_modes(hubs)?;
        Ok(ModalAnalysis {
            hubs,
            natural,
            damped,
            overdamped,
        })
    }

    /// All `2 DOF` eigenvalues of the full state matrix `[[0, I], [−M⁻¹K, −M⁻¹D]]`, 1/s, in
    /// faer's order (rigid coordinates give zero eigenvalues, perturbed by round-off).
    pub fn state_matrix_eigenvalues(&self) -> Result<Vec<ComplexEigenvalue>, ModalError> {
        self.check_finite()?;
        state_eigenvalues(
            &to_faer(&self.mass),
            &to_faer(&self.stiffness),
            &to_faer(&self.damping),
            "full",
        )
    }

    fn check_finite(&self) -> Result<(), ModalError> {
        for (matrix, values) in [
            ("mass", &self.mass),
            ("stiffness", &self.stiffness),
            ("damping", &self.damping),
        ] {
            for (row, entries) in values.iter().enumerate() {
                for (col, &value) in entries.iter().enumerate() {
                    if !value.is_finite() {
                        return Err(ModalError::NotFinite {
                            matrix,
                            row,
                            col,
                            value,
                        });
                    }
                }
            }
        }
        Ok(())
    }

    /// The flexible-coordinate matrices for a hub condition (see the module doc).
    fn reduce(&self, hubs: HubCondition) -> Result<Reduced, ModalError> {
        self.check_finite()?;
        let r = self.rigid_coordinates;
        if r > DOF {
            return Err(ModalError::TooManyRigidCoordinates { rigid: r, dof: DOF });
        }
        let n = DOF - r;
        let stiffness = Mat::from_fn(n, n, |i, j| self.stiffness[r + i][r + j]);
        let damping = Mat::from_fn(n, n, |i, j| self.damping[r + i][r + j]);
        let mass_flexible = Mat::from_fn(n, n, |i, j| self.mass[r + i][r + j]);
        match hubs {
            HubCondition::Clamped => Ok(Reduced {
                mass: mass_flexible,
                stiffness,
                damping,
                mass_name: "flexible (hubs clamped)",
                rigid_coupling: None,
            }),
            HubCondition::Free => {
                for (matrix, values) in [("stiffness", &self.stiffness), ("damping", &self.damping)]
                {
                    for rigid in 0..r {
                        for other in 0..DOF {
                            for (row, col) in [(rigid, other), (other, rigid)] {
                                let value = values[row][col];
                                if value != 0.0 {
                                    return Err(ModalError::RigidCoordinateLoaded {
                                        matrix,
                                        rigid,
                                        row,
                                        col,
                                        value,
                                    });
                                }
                            }
                        }
                    }
                }
                if r == 0 {
                    return Ok(Reduced {
                        mass: mass_flexible,
                        stiffness,
                        damping,
                        mass_name: "flexible (hubs free)",
                        rigid_coupling: None,
                    });
                }
                let mass_rigid = Mat::from_fn(r, r, |i, j| self.mass[i][j]);
                let mass_rigid_flexible = Mat::from_fn(r, n, |i, j| self.mass[i][r + j]);
                let rigid_factor = mass_rigid.llt(Side::Lower).map_err(|_| {
                    ModalError::MassNotPositiveDefinite {
                        which: "rigid block",
                    }
                })?;
                // M_rr⁻¹ M_rf: how the hubs counter-rotate when the flexible coordinates move.
                let rigid_response = rigid_factor.solve(&mass_rigid_flexible);
                let correction = mass_rigid_flexible.transpose() * &rigid_response;
                let mass = Mat::from_fn(n, n, |i, j| {
                    let value = mass_flexible[(i, j)] - correction[(i, j)];
                    let mirrored = mass_flexible[(j, i)] - correction[(j, i)];
                    0.5 * (value + mirrored)
                });
                Ok(Reduced {
                    mass,
                    stiffness,
                    damping,
                    mass_name: "flexible (hubs free)",
                    rigid_coupling: Some(rigid_response),
                })
            }
        }
    }
}

/// Flexible-coordinate matrices of one hub condition.
struct Reduced {
    mass: Mat<f64>,
    stiffness: Mat<f64>,
    damping: Mat<f64>,
    mass_name: &'static str,
    /// `M_rr⁻¹ M_rf` for free hubs (rigid part of a shape is `−M_rr⁻¹ M_rf φ_f`).
    rigid_coupling: Option<Mat<f64>>,
}

impl Reduced {
    fn complete_rigid(&self, shapes_flexible: &Mat<f64>) -> Option<Mat<f64>> {
        self.rigid_coupling
            .as_ref()
            .map(|coupling| -(coupling * shapes_flexible))
    }
}

fn to_faer<const DOF: usize>(values: &[[f64; DOF]; DOF]) -> Mat<f64> {
    Mat::from_fn(DOF, DOF, |i, j| values[i][j])
}

/// Eigenvalues of `[[0, I], [−M⁻¹K, −M⁻¹D]]` for dense `M`, `K`, `D` of equal size.
fn state_eigenvalues(
    mass: &Mat<f64>,
    stiffness: &Mat<f64>,
    damping: &Mat<f64>,
    mass_name: &'static str,
) -> Result<Vec<ComplexEigenvalue>, ModalError> {
    let n = mass.nrows();
    if n == 0 {
        return Ok(Vec::new());
    }
    let factor = mass
        .llt(Side::Lower)
        .map_err(|_| ModalError::MassNotPositiveDefinite { which: mass_name })?;
    let stiffness_term = factor.solve(stiffness);
    let damping_term = factor.solve(damping);
    let state = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => 0.0,
        (true, false) => {
            if j - n == i {
                1.0
            } else {
                0.0
            }
        }
        (false, true) => -stiffness_term[(i - n, j)],
        (false, false) => -damping_term[(i - n, j - n)],
    });
    let eigenvalues = state
        .eigenvalues()
        .map_err(|_| ModalError::EigenNoConvergence("state matrix"))?;
    Ok(eigenvalues
        .into_iter()
        .map(|lambda| ComplexEigenvalue {
            re: lambda.re,
            im: lambda.im,
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Relative closeness; the tolerances below are a few hundred ulps, far below any
    /// physical difference the tests distinguish.
    fn assert_close(actual: f64, expected: f64, relative: f64, what: &str) {
        let error = (actual - expected).abs();
        assert!(
            error <= relative * expected.abs().max(1e-300),
            "{what}: got {actual}, expected {expected} (relative error {})",
            error / expected.abs()
        );
    }

    /// Two masses on a line, `x1` absolute (rigid, "hub") and `u = x2 − x1` (flexible):
    /// `T = ½ m1 ẋ1² + ½ m2 (ẋ1 + u̇)²`, `U = ½ k u²`, damper `c` on `u̇`.
    fn free_free_pair(m1: f64, m2: f64, k: f64, c: f64) -> ModalSystem<2> {
        ModalSystem {
            mass: [[m1 + m2, m2], [m2, m2]],
            stiffness: [[0.0, 0.0], [0.0, k]],
            damping: [[0.0, 0.0], [0.0, c]],
            rigid_coordinates: 1,
        }
    }

    #[test]
    fn free_hub_frequency_uses_the_reduced_mass_and_clamped_uses_the_tip_mass() {
        let (m1, m2, k) = (3.0, 0.5, 200.0);
        let model = free_free_pair(m1, m2, k, 0.0);
        let reduced_mass = m1 * m2 / (m1 + m2);
        let free = model.natural_modes(HubCondition::Free).expect("modes");
        assert_eq!(free.len(), 1);
        assert_close(
            free[0].angular_frequency,
            (k / reduced_mass).sqrt(),
            1e-13,
            "free ω",
        );
        assert_close(
            free[0].frequency_hz,
            (k / reduced_mass).sqrt() / std::f64::consts::TAU,
            1e-13,
            "free f",
        );
        let clamped = model.natural_modes(HubCondition::Clamped).expect("modes");
        assert_eq!(clamped.len(), 1);
        assert_close(
            clamped[0].angular_frequency,
            (k / m2).sqrt(),
            1e-13,
            "clamped ω",
        );
    }

    #[test]
    fn free_hub_mode_shape_keeps_the_centre_of_mass_still_and_is_mass_normalised() {
        let (m1, m2, k) = (3.0, 0.5, 200.0);
        let model = free_free_pair(m1, m2, k, 0.0);
        let mode = &model.natural_modes(HubCondition::Free).expect("modes")[0];
        // Momentum (m1 + m2) ẋ1 + m2 u̇ = 0 in a free vibration: x1 = −m2/(m1+m2) u.
        assert_close(
            mode.shape[0],
            -m2 / (m1 + m2) * mode.shape[1],
            1e-13,
            "x1/u",
        );
        let phi = &mode.shape;
        let generalised_mass: f64 = (0..2)
            .flat_map(|i| (0..2).map(move |j| (i, j)))
            .map(|(i, j)| phi[i] * model.mass[i][j] * phi[j])
            .sum();
        assert_close(generalised_mass, 1.0, 1e-13, "φᵀMφ");
        assert!(phi[1] > 0.0, "largest entry is positive");
    }

    #[test]
    fn two_mass_chain_matches_the_textbook_frequencies_and_shapes() {
        // Wall–k–m–k–m: ω² = (3 ∓ √5)/2 · k/m, shapes [1, (1 ± √5)/2].
        let (m, k) = (2.0, 50.0);
        let model = ModalSystem {
            mass: [[m, 0.0], [0.0, m]],
            stiffness: [[2.0 * k, -k], [-k, k]],
            damping: [[0.0; 2]; 2],
            rigid_coordinates: 0,
        };
        let modes = model.natural_modes(HubCondition::Clamped).expect("modes");
        let root5 = 5.0_f64.sqrt();
        assert_close(
            modes[0].angular_frequency,
            ((3.0 - root5) / 2.0 * k / m).sqrt(),
            1e-13,
            "ω1",
        );
        assert_close(
            modes[1].angular_frequency,
            ((3.0 + root5) / 2.0 * k / m).sqrt(),
            1e-13,
            "ω2",
        );
        assert_close(
            modes[0].shape[1] / modes[0].shape[0],
            (1.0 + root5) / 2.0,
            1e-12,
            "mode 1 ratio",
        );
        assert_close(
            modes[1].shape[1] / modes[1].shape[0],
            (1.0 - root5) / 2.0,
            1e-12,
            "mode 2 ratio",
        );
        // Free and clamped agree when there is no rigid coordinate.
        assert_eq!(
            model.natural_modes(HubCondition::Free).expect("modes"),
            modes
        );
    }

    #[test]
    fn damping_ratio_and_damped_frequency_match_the_single_oscillator_formulas() {
        let (m1, m2, k, c) = (3.0, 0.5, 200.0, 0.8);
        let model = free_free_pair(m1, m2, k, c);
        for (hubs, modal_mass) in [
            (HubCondition::Free, m1 * m2 / (m1 + m2)),
            (HubCondition::Clamped, m2),
        ] {
            let (damped, overdamped) = model.damped_modes(hubs).expect("modes");
            assert!(overdamped.is_empty());
            assert_eq!(damped.len(), 1);
            let omega_n = (k / modal_mass).sqrt();
            let zeta = c / (2.0 * (k * modal_mass).sqrt());
            assert_close(damped[0].damping_ratio, zeta, 1e-12, "ζ");
            assert_close(damped[0].undamped_angular_frequency, omega_n, 1e-12, "|λ|");
            assert_close(
                damped[0].damped_angular_frequency,
                omega_n * (1.0 - zeta * zeta).sqrt(),
                1e-12,
                "ω_d",
            );
        }
    }

    #[test]
    fn overdamped_motion_is_reported_as_real_eigenvalues() {
        // m ü + c u̇ + k u = 0 with c² > 4 k m: λ = (−c ± √(c² − 4km)) / 2m.
        let (m, k, c) = (1.0, 4.0, 10.0);
        let model = ModalSystem {
            mass: [[m]],
            stiffness: [[k]],
            damping: [[c]],
            rigid_coordinates: 0,
        };
        let (damped, overdamped) = model.damped_modes(HubCondition::Clamped).expect("modes");
        assert!(damped.is_empty());
        let root = (c * c - 4.0 * k * m).sqrt();
        assert_eq!(overdamped.len(), 2);
        assert_close(overdamped[0], (-c + root) / (2.0 * m), 1e-12, "slow root");
        assert_close(overdamped[1], (-c - root) / (2.0 * m), 1e-12, "fast root");
    }

    #[test]
    fn free_hub_reduction_matches_the_full_problem_without_its_rigid_modes() {
        // A 4-DOF arm-like system: 2 rigid coordinates inertially coupled to 2 flexible ones.
        let mass = [
            [2.0, 0.4, 0.3, 0.1],
            [0.4, 1.0, 0.05, 0.2],
            [0.3, 0.05, 0.5, 0.02],
            [0.1, 0.2, 0.02, 0.4],
        ];
        let mut stiffness = [[0.0; 4]; 4];
        stiffness[2][2] = 300.0;
        stiffness[3][3] = 900.0;
        stiffness[2][3] = 40.0;
        stiffness[3][2] = 40.0;
        let mut damping = [[0.0; 4]; 4];
        damping[2][2] = 0.1 * 300.0_f64.sqrt();
        damping[3][3] = 0.1 * 900.0_f64.sqrt();
        let model = ModalSystem {
            mass,
            stiffness,
            damping,
            rigid_coordinates: 2,
        };
        let natural = model.natural_modes(HubCondition::Free).expect("modes");
        let (damped, _) = model.damped_modes(HubCondition::Free).expect("modes");
        // Full problem: the state matrix has four (near-)zero eigenvalues from the two rigid
        // coordinates and the flexible pairs; the non-zero ones must be the reduced ones.
        let mut full: Vec<ComplexEigenvalue> = model
            .state_matrix_eigenvalues()
            .expect("eigenvalues")
            .into_iter()
            .filter(|l| l.im > 0.0)
            .collect();
        full.sort_by(|a, b| a.modulus().total_cmp(&b.modulus()));
        assert_eq!(full.len(), 2);
        for (reduced, full) in damped.iter().zip(&full) {
            assert_close(reduced.eigenvalue.re, full.re, 1e-9, "Re λ");
            assert_close(reduced.eigenvalue.im, full.im, 1e-9, "Im λ");
        }
        // Each undamped shape satisfies K φ = ω² M φ in the full coordinates.
        for mode in &natural {
            let w2 = mode.angular_frequency.powi(2);
            for i in 0..4 {
                let k_phi: f64 = (0..4).map(|j| stiffness[i][j] * mode.shape[j]).sum();
                let m_phi: f64 = (0..4).map(|j| mass[i][j] * mode.shape[j]).sum();
                assert!(
                    (k_phi - w2 * m_phi).abs() <= 1e-10 * (w2 * m_phi.abs()).max(1.0),
                    "row {i}: Kφ = {k_phi}, ω²Mφ = {}",
                    w2 * m_phi
                );
            }
        }
        assert!(natural[0].angular_frequency < natural[1].angular_frequency);
    }

    #[test]
    fn bad_inputs_give_errors_naming_the_cause() {
        let mut model = free_free_pair(1.0, 1.0, 10.0, 0.0);
        model.mass[1][1] = f64::NAN;
        assert!(matches!(
            model.natural_modes(HubCondition::Free),
            Err(ModalError::NotFinite {
                matrix: "mass",
                row: 1,
                col: 1,
                ..
            })
        ));
        let mut loaded = free_free_pair(1.0, 1.0, 10.0, 0.0);
        loaded.stiffness[0][0] = 5.0;
        assert!(matches!(
            loaded.natural_modes(HubCondition::Free),
            Err(ModalError::RigidCoordinateLoaded {
                matrix: "stiffness",
                ..
            })
        ));
        // A person reads the entry numbered from 1, as in the paper.
        assert_eq!(
            model
                .natural_modes(HubCondition::Free)
                .unwrap_err()
                .to_string(),
            "mass[2][2] is not finite (NaN)"
        );
        assert_eq!(
            loaded
                .natural_modes(HubCondition::Free)
                .unwrap_err()
                .to_string(),
            "stiffness[1][1] = 5 couples rigid coordinate 1; hub rows and columns must be zero"
        );
        // Clamped hubs ignore the rigid rows, so the load on them does not matter there.
        assert!(loaded.natural_modes(HubCondition::Clamped).is_ok());
        let indefinite_mass = ModalSystem {
            mass: [[1.0, 2.0], [2.0, 1.0]],
            stiffness: [[1.0, 0.0], [0.0, 1.0]],
            damping: [[0.0; 2]; 2],
            rigid_coordinates: 0,
        };
        assert!(matches!(
            indefinite_mass.natural_modes(HubCondition::Clamped),
            Err(ModalError::MassNotPositiveDefinite { .. })
        ));
        let negative_stiffness = ModalSystem {
            mass: [[1.0]],
            stiffness: [[-4.0]],
            damping: [[0.0]],
            rigid_coordinates: 0,
        };
        assert!(matches!(
            negative_stiffness.natural_modes(HubCondition::Clamped),
            Err(ModalError::NegativeStiffness { .. })
        ));
        let too_many = ModalSystem {
            rigid_coordinates: 3,
            ..free_free_pair(1.0, 1.0, 1.0, 0.0)
        };
        assert!(matches!(
            too_many.natural_modes(HubCondition::Free),
            Err(ModalError::TooManyRigidCoordinates { rigid: 3, dof: 2 })
        ));
    }
}
