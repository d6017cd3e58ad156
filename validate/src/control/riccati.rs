//! The discrete algebraic Riccati equation of the LQR,
//!
//! ```text
//! P = Aᵀ P A − Aᵀ P B (R + Bᵀ P B)⁻¹ Bᵀ P A + W,   K = (R + Bᵀ P B)⁻¹ Bᵀ P A,
//! ```
//!
//! solved for its stabilising solution by the structure-preserving doubling algorithm (Chu,
//! Fan & Lin 2005): from `A_0 = A`, `G_0 = B R⁻¹ Bᵀ`, `H_0 = W`,
//!
//! ```text
//! A_{k+1} = A_k (I + G_k H_k)⁻¹ A_k
//! G_{k+1} = G_k + A_k (I + G_k H_k)⁻¹ G_k A_kᵀ
//! H_{k+1} = H_k + A_kᵀ H_k (I + G_k H_k)⁻¹ A_k
//! ```
//!
//! `H_k → P` quadratically when `(A, B)` is stabilisable and `(W^½, A)` detectable: step `k`
//! doubles the horizon of the Riccati recursion (`2^k` periods), so a closed loop whose
//! slowest pole is at `|z| = ρ` needs about `log2(1 / (1 − ρ))` steps, about 20 for a 1 ms
//! control period. Dense `nalgebra` matrices (LU solves); why not another crate:
//! docs/decisions/0011-control-discrete-riccati.md.

use nalgebra::DMatrix;

/// The largest number of doubling steps (a horizon of `2^60` periods).
pub const MAX_DOUBLINGS: usize = 60;

/// Why the Riccati equation has no stabilising solution found.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum RiccatiError {
    /// The matrices do not fit together.
    #[error("Riccati: {0}")]
    Shape(String),
    /// `R` or `I + G H` is singular, or a value is not finite.
    #[error("Riccati: {0} is singular or not finite")]
    Singular(&'static str),
    /// No convergence within [`MAX_DOUBLINGS`] steps: `(A, B)` not stabilisable or the
    /// weights leave an unstable mode undetected.
    #[error(
        "Riccati: no convergence in {MAX_DOUBLINGS} doubling steps (is every unstable or \
         marginal mode weighted and reachable by the torques?)"
    )]
    NoConvergence,
}

/// The stabilising solution `P` of the discrete algebraic Riccati equation for `(A, B)` and
/// the weights `W` (state, symmetric ≥ 0) and `R` (input, symmetric > 0), and the gain `K`.
///
/// # Errors
/// [`RiccatiError`] as named there.
pub fn solve_discrete_riccati(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    w: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), RiccatiError> {
    let n = a.nrows();
    let m = b.ncols();
    if a.ncols() != n || b.nrows() != n || w.shape() != (n, n) || r.shape() != (m, m) {
        return Err(RiccatiError::Shape(format!(
            "A is {:?}, B {:?}, W {:?}, R {:?}",
            a.shape(),
            b.shape(),
            w.shape(),
            r.shape()
        )));
    }
    let r_inverse = r.clone().try_inverse().ok_or(RiccatiError::Singular("R"))?;
    let identity = DMatrix::<f64>::identity(n, n);
    let mut a_k = a.clone();
    let mut g_k = b * &r_inverse * b.transpose();
    let mut h_k = w.clone();
    for _ in 0..MAX_DOUBLINGS {
        let lu = (&identity + &g_k * &h_k).lu();
        let solved_a = lu.solve(&a_k).ok_or(RiccatiError::Singular("I + G H"))?;
        let solved_g = lu.solve(&g_k).ok_or(RiccatiError::Singular("I + G H"))?;
        let h_next = &h_k + a_k.transpose() * &h_k * &solved_a;
        let g_next = &g_k + &a_k * &solved_g * a_k.transpose();
        let a_next = &a_k * &solved_a;
        if !h_next.iter().all(|v| v.is_finite()) {
            return Err(RiccatiError::Singular("the doubling iterate"));
        }
        let change = (&h_next - &h_k).norm();
        let size = h_next.norm();
        // Symmetrise away the round-off of the products.
        h_k = 0.5 * (&h_next + h_next.transpose());
        g_k = 0.5 * (&g_next + g_next.transpose());
        a_k = a_next;
        if change <= 1e-14 * size {
            let gain = (r + b.transpose() * &h_k * b)
                .lu()
                .solve(&(b.transpose() * &h_k * a))
                .ok_or(RiccatiError::Singular("R + Bᵀ P B"))?;
            return Ok((h_k, gain));
        }
    }
    Err(RiccatiError::NoConvergence)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scalar_riccati_equation_has_its_closed_form_root() {
        // P = a² P − a² b² P² / (r + b² P) + w  ⇔  b² P² + (r (1 − a²) − w b²) P − w r = 0.
        let (a, b, w, r) = (1.02_f64, 0.3_f64, 2.0_f64, 0.5_f64);
        let (qa, qb, qc) = (b * b, r * (1.0 - a * a) - w * b * b, -w * r);
        let root = (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
        let one = |v: f64| DMatrix::from_element(1, 1, v);
        let (p, k) = solve_discrete_riccati(&one(a), &one(b), &one(w), &one(r)).unwrap();
        assert!((p[(0, 0)] - root).abs() < 1e-12 * root);
        assert!((k[(0, 0)] - b * root * a / (r + b * b * root)).abs() < 1e-12);
        assert!((a - b * k[(0, 0)]).abs() < 1.0, "the closed loop is stable");
    }

    #[test]
    fn a_sampled_double_integrator_is_stabilised_and_its_riccati_residual_vanishes() {
        let h = 1e-3;
        let a = DMatrix::from_row_slice(2, 2, &[1.0, h, 0.0, 1.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.5 * h * h, h]);
        let w = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![10.0, 1.0]));
        let r = DMatrix::from_element(1, 1, 1.0);
        let (p, k) = solve_discrete_riccati(&a, &b, &w, &r).unwrap();
        let residual = a.transpose() * &p * &a - a.transpose() * &p * &b * &k - &p + &w;
        assert!(residual.norm() < 1e-9 * p.norm(), "{residual}");
        let closed = &a - &b * &k;
        let radius = closed
            .complex_eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max);
        assert!(radius < 1.0);
    }
}
