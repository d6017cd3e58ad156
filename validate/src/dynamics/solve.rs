//! `M x = b` for the small symmetric positive definite mass matrix of eq. 27, by the
//! factorisation `M = L D Lᵀ` (`L` unit lower triangular, `D` diagonal) on fixed-size arrays:
//!
//! `D_j = M_jj − Σ_{k<j} L_jk² D_k`, `L_ij = (M_ij − Σ_{k<j} L_ik D_k L_jk) / D_j` (`i > j`),
//!
//! then `L y = b`, `z = D⁻¹ y`, `Lᵀ x = z`. `DOF` is a const generic, so every loop has a
//! fixed trip count and the compiler unrolls it; there is no square root (unlike Cholesky)
//! and each `1 / D_j` is formed once and then multiplied, since a division costs several
//! multiplications. Measured against nalgebra's Cholesky and other orderings in
//! `benches/benches/solve.rs`.
//!
//! `M` is symmetric positive definite exactly when every pivot `D_j > 0`. The factorisation
//! reads only the lower triangle of `M` (the generated `M` is symmetric by construction).
//! The arithmetic is generic over the scalar type `S` (`f64`, or SIMD lanes of `f64` that
//! factorise several matrices at once, lane by lane with the operations of the `f64` case);
//! the pivot check is made on `f64` ([`LdlFactor::new`]) or lane by lane by the caller
//! ([`LdlFactor::new_unchecked`], [`LdlFactor::inverse_pivots`]).

use std::ops::{Add, Div, Mul, Sub};

/// What the factorisation needs of a number: IEEE `+`, `−`, `×`, `÷` and the constant 1.
pub trait FactorScalar:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + From<f64>
{
}

impl<T> FactorScalar for T where
    T: Copy + Add<Output = T> + Sub<Output = T> + Mul<Output = T> + Div<Output = T> + From<f64>
{
}

/// `M = L D Lᵀ` of a symmetric `DOF × DOF` matrix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LdlFactor<S, const DOF: usize> {
    /// `L` below the diagonal, `lower[i][j]` for `j < i`; the rest is zero and unused.
    lower: [[S; DOF]; DOF],
    /// `1 / D_j` (the pivots themselves are not needed again).
    inverse_pivots: [S; DOF],
}

/// `M` has a pivot `D_j` that is not positive (or is not a finite number, or so small that
/// `1 / D_j` overflows): it is not positive definite, or not finite.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NotPositiveDefinite {
    /// The first such pivot, from 0.
    pub pivot: usize,
}

impl<const DOF: usize> LdlFactor<f64, DOF> {
    /// The factor of `mass`, if it is positive definite.
    ///
    /// # Errors
    /// [`NotPositiveDefinite`] with the first pivot `D_j` whose reciprocal is not `> 0` and
    /// finite: `D_j ≤ 0`, NaN, infinite (which would silently zero its coordinate's
    /// acceleration) or below `1 / f64::MAX`.
    #[inline(always)]
    pub fn new(mass: &[[f64; DOF]; DOF]) -> Result<Self, NotPositiveDefinite> {
        let factor = Self::new_unchecked(mass);
        let valid = |&inverse: &f64| inverse > 0.0 && inverse.is_finite();
        match factor.inverse_pivots.iter().position(|d| !valid(d)) {
            None => Ok(factor),
            Some(pivot) => Err(NotPositiveDefinite { pivot }),
        }
    }
}

impl<S: FactorScalar, const DOF: usize> LdlFactor<S, DOF> {
    /// The factorisation of the lower triangle of `mass`, without the pivot check: a
    /// pivot that is not positive makes the factor meaningless (not an error). The caller
    /// checks [`LdlFactor::inverse_pivots`], as [`LdlFactor::new`] does for `f64`.
    #[inline(always)]
    pub fn new_unchecked(mass: &[[S; DOF]; DOF]) -> Self {
        let zero = S::from(0.0);
        let one = S::from(1.0);
        let mut lower = [[zero; DOF]; DOF];
        let mut inverse_pivots = [zero; DOF];
        // Row by row: `scaled[k] = L_ik D_k` (k < i) is row i of `L D`, which the rest of the
        // row and the pivot reuse; each row writes its entries before reading them.
        let mut scaled = [zero; DOF];
        for i in 0..DOF {
            for j in 0..i {
                let mut sum = mass[i][j];
                for k in 0..j {
                    sum = sum - scaled[k] * lower[j][k];
                }
                scaled[j] = sum;
                lower[i][j] = sum * inverse_pivots[j];
            }
            let mut pivot = mass[i][i];
            for k in 0..i {
                pivot = pivot - scaled[k] * lower[i][k];
            }
            inverse_pivots[i] = one / pivot;
        }
        LdlFactor {
            lower,
            inverse_pivots,
        }
    }

    /// The reciprocal pivots `1 / D_j`; `M` is positive definite exactly when all pivots are
    /// `> 0`, and then every `1 / D_j` is `> 0` and finite unless `D_j < 1 / f64::MAX`.
    pub fn inverse_pivots(&self) -> &[S; DOF] {
        &self.inverse_pivots
    }

    /// `x = M⁻¹ b`.
    #[inline(always)]
    pub fn solve(&self, b: &[S; DOF]) -> [S; DOF] {
        let mut x = *b;
        self.solve_in_place(&mut x);
        x
    }

    /// `b ← M⁻¹ b`: the one-column case of [`LdlFactor::solve_columns_in_place`].
    #[inline(always)]
    pub fn solve_in_place(&self, b: &mut [S; DOF]) {
        let mut column = b.map(|value| [value]);
        self.solve_columns_in_place(&mut column);
        *b = column.map(|[value]| value);
    }

    /// `X ← M⁻¹ X` for `C` right-hand sides at once, `X` row-major (`x[i][c]` is entry `i`
    /// of column `c`): `L Y = X` forward, `Z = D⁻¹ Y`, `Lᵀ X = Z` backward, on whole rows,
    /// so that the columns' independent chains stand side by side for the processor to
    /// overlap; each column goes through the operations of its own one-column solve.
    #[inline(always)]
    pub fn solve_columns_in_place<const C: usize>(&self, x: &mut [[S; C]; DOF]) {
        for i in 0..DOF {
            let (solved, rest) = x.split_at_mut(i);
            let row = &mut rest[0];
            for (&l, solved_row) in self.lower[i][..i].iter().zip(solved.iter()) {
                for (value, &y) in row.iter_mut().zip(solved_row) {
                    *value = *value - l * y;
                }
            }
        }
        for (row, &inverse) in x.iter_mut().zip(&self.inverse_pivots) {
            for value in row.iter_mut() {
                *value = *value * inverse;
            }
        }
        for i in (0..DOF).rev() {
            let (head, solved) = x.split_at_mut(i + 1);
            let row = &mut head[i];
            for (lower_row, solved_row) in self.lower[i + 1..].iter().zip(solved.iter()) {
                let l = lower_row[i];
                for (value, &x) in row.iter_mut().zip(solved_row) {
                    *value = *value - l * x;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SMatrix;

    /// SplitMix64: a deterministic stream of uniform numbers in `[−1, 1)`.
    struct Uniform(u64);

    impl Uniform {
        fn next(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^= z >> 31;
            (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    /// `R Rᵀ + DOF I` with `R` uniform in `[−1, 1)`, scaled by `10^e` with `e` in `[−3, 3)`:
    /// symmetric positive definite, condition number below about 10.
    fn random_spd<const DOF: usize>(rng: &mut Uniform) -> [[f64; DOF]; DOF] {
        let r: [[f64; DOF]; DOF] = std::array::from_fn(|_| std::array::from_fn(|_| rng.next()));
        let scale = 10f64.powf(3.0 * rng.next());
        std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                let product: f64 = (0..DOF).map(|k| r[i][k] * r[j][k]).sum();
                scale * (product + if i == j { DOF as f64 } else { 0.0 })
            })
        })
    }

    fn solutions_agree_with_nalgebra<const DOF: usize>() {
        let mut rng = Uniform(0x1d1 + DOF as u64);
        for _ in 0..200 {
            let mass = random_spd::<DOF>(&mut rng);
            let b: [f64; DOF] = std::array::from_fn(|_| 10.0 * rng.next());
            let x = LdlFactor::new(&mass).expect("positive definite").solve(&b);
            let reference = SMatrix::<f64, DOF, DOF>::from_fn(|i, j| mass[i][j])
                .cholesky()
                .expect("positive definite")
                .solve(&SMatrix::<f64, DOF, 1>::from_fn(|i, _| b[i]));
            let norm = reference.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            for i in 0..DOF {
                assert!(
                    (x[i] - reference[i]).abs() <= 1e-12 * norm,
                    "DOF {DOF}, entry {i}: LDLᵀ {}, nalgebra {}",
                    x[i],
                    reference[i]
                );
            }
        }
    }

    #[test]
    fn solutions_agree_with_nalgebras_cholesky_for_4_6_and_8_coordinates() {
        solutions_agree_with_nalgebra::<4>();
        solutions_agree_with_nalgebra::<6>();
        solutions_agree_with_nalgebra::<8>();
    }

    #[test]
    fn many_columns_at_once_have_the_bits_of_their_own_solves() {
        let mut rng = Uniform(0xc015);
        let mass = random_spd::<6>(&mut rng);
        let factor = LdlFactor::new(&mass).expect("positive definite");
        let columns: [[f64; 6]; 5] = std::array::from_fn(|_| std::array::from_fn(|_| rng.next()));
        let mut rows: [[f64; 5]; 6] =
            std::array::from_fn(|i| std::array::from_fn(|c| columns[c][i]));
        factor.solve_columns_in_place(&mut rows);
        for (c, column) in columns.iter().enumerate() {
            let solved = factor.solve(column);
            for i in 0..6 {
                assert_eq!(
                    rows[i][c].to_bits(),
                    solved[i].to_bits(),
                    "column {c}, entry {i}"
                );
            }
        }
    }

    #[test]
    fn the_factor_reproduces_the_matrix() {
        let mut rng = Uniform(0xfac7);
        let mass = random_spd::<6>(&mut rng);
        let factor = LdlFactor::new(&mass).expect("positive definite");
        let largest = mass.iter().flatten().fold(0.0_f64, |m, v| m.max(v.abs()));
        for (i, row) in mass.iter().enumerate() {
            for (j, &entry) in row.iter().enumerate().take(i + 1) {
                let l = |r: usize, c: usize| match r.cmp(&c) {
                    std::cmp::Ordering::Greater => factor.lower[r][c],
                    std::cmp::Ordering::Equal => 1.0,
                    std::cmp::Ordering::Less => 0.0,
                };
                let pivot = |k: usize| 1.0 / factor.inverse_pivots[k];
                let product: f64 = (0..6).map(|k| l(i, k) * pivot(k) * l(j, k)).sum();
                assert!((product - entry).abs() <= 1e-14 * largest);
            }
        }
    }

    #[test]
    fn an_indefinite_or_nan_matrix_is_refused_at_its_first_bad_pivot() {
        // Leading 2 × 2 block has determinant 1 − 4 < 0: D_1 = 1 − 2² / 1 = −3.
        let indefinite = [[1.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        assert_eq!(
            LdlFactor::new(&indefinite),
            Err(NotPositiveDefinite { pivot: 1 })
        );
        for bad in [0.0, -0.0, f64::NAN, f64::INFINITY, 1e-310] {
            let matrix = [[1.0, 0.0], [0.0, bad]];
            assert_eq!(
                LdlFactor::new(&matrix).map(|_| ()),
                Err(NotPositiveDefinite { pivot: 1 }),
                "pivot {bad}"
            );
        }
        // nalgebra agrees that these have no Cholesky factor.
        assert!(SMatrix::<f64, 3, 3>::from_fn(|i, j| indefinite[i][j])
            .cholesky()
            .is_none());
    }
}
