//! RK4's stability region, and the largest step that keeps a linear system's eigenvalues in
//! it.
//!
//! RK4 applied to `x' = λ x` multiplies `x` by `R(hλ)` per step, with the stability function
//! `R(z) = 1 + z + z²/2 + z³/6 + z⁴/24`; a run is stable when `|R(hλ)| ≤ 1` for every
//! eigenvalue `λ` of the linearised state matrix. [`stability_limit_of`] finds the largest
//! such `h` for a set of eigenvalues; the simulation checks its step with it for the arm at
//! `Q = 0`, and the modal report states it.

use crate::linear::modal::ComplexEigenvalue;

/// The RK4 stability limit of the linearised arm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StabilityLimit {
    /// Largest step `h` for which `h λ` stays in RK4's stability region for every decaying
    /// eigenvalue `λ`, s; `f64::INFINITY` if no eigenvalue limits the step.
    pub max_step: f64,
    /// The eigenvalue that sets [`StabilityLimit::max_step`], 1/s.
    pub limiting_eigenvalue: Option<ComplexEigenvalue>,
}
/// `|R(z)|` for RK4's stability function `R(z) = 1 + z + z²/2 + z³/6 + z⁴/24`, `z = x + iy`.
fn rk4_amplification(x: f64, y: f64) -> f64 {
    // Horner in complex arithmetic: R = 1 + z(1 + z(1/2 + z(1/6 + z/24))).
    let mut re = 1.0 / 6.0 + x / 24.0;
    let mut im = y / 24.0;
    for coefficient in [0.5, 1.0, 1.0] {
        let (r, i) = (re * x - im * y, re * y + im * x);
        re = r + coefficient;
        im = i;
    }
    re.hypot(im)
}

/// The largest `h` such that `h' λ` lies in RK4's stability region `|R(h' λ)| ≤ 1` for every
/// `0 < h' ≤ h`, s. This is the exact region test, not the real-axis rule `h |λ| < 2.785`
/// (the boundary is at `h|λ| = 2.785` for real `λ` and `2√2 ≈ 2.828` for imaginary `λ`).
///
/// Found by scanning `s = h |λ|` in steps of 0.01 up to 4 (the region lies inside
/// `|z| < 2.9`) for the first exit, then bisecting to full precision. Returns infinity for
/// `λ = 0` (RK4 is exact there) and for growing modes `Re λ > 10⁻⁹ |λ|`, whose growth is the
/// model's, not the integrator's. A round-off positive real part below that is treated as 0.
pub fn rk4_step_limit(lambda: ComplexEigenvalue) -> f64 {
    let modulus = lambda.modulus();
    if modulus == 0.0 || !modulus.is_finite() || lambda.re > 1e-9 * modulus {
        return f64::INFINITY;
    }
    let direction = (lambda.re.min(0.0) / modulus, lambda.im / modulus);
    // A 1e-12 slack keeps the undamped (imaginary-axis) case, where |R| = 1 − O(s⁶) near 0,
    // from being misjudged by round-off.
    let inside = |s: f64| rk4_amplification(s * direction.0, s * direction.1) <= 1.0 + 1e-12;
    let mut stable = 0.0;
    let mut unstable = f64::NAN;
    for k in 1..=400 {
        let s = 0.01 * f64::from(k);
        if inside(s) {
            stable = s;
        } else {
            unstable = s;
            break;
        }
    }
    if unstable.is_nan() {
        return f64::INFINITY;
    }
    for _ in 0..60 {
        let middle = 0.5 * (stable + unstable);
        if inside(middle) {
            stable = middle;
        } else {
            unstable = middle;
        }
    }
    stable / modulus
}

/// The smallest [`rk4_step_limit`] over `eigenvalues`.
pub fn stability_limit_of(eigenvalues: &[ComplexEigenvalue]) -> StabilityLimit {
    let mut limit = StabilityLimit {
        max_step: f64::INFINITY,
        limiting_eigenvalue: None,
    };
    for &lambda in eigenvalues {
        let step = rk4_step_limit(lambda);
        if step < limit.max_step {
            limit = StabilityLimit {
                max_step: step,
                limiting_eigenvalue: Some(lambda),
            };
        }
    }
    limit
}
#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rk4_step_limit_is_the_exact_region_boundary() {
        // Real axis: the boundary is the root of R(−s) = −1 (about 2.785), not 2.78 or 2√2.
        let real = rk4_step_limit(ComplexEigenvalue { re: -1.0, im: 0.0 });
        assert!((rk4_amplification(-real, 0.0) - 1.0).abs() < 1e-12);
        assert!(rk4_amplification(-real - 1e-6, 0.0) > 1.0);
        assert!((2.785..2.786).contains(&real));
        // Imaginary axis: |R(iy)|² = 1 − y⁶/72 + y⁸/576, boundary y = 2√2.
        let imaginary = rk4_step_limit(ComplexEigenvalue { re: 0.0, im: -50.0 });
        assert!((imaginary * 50.0 - 2.0 * 2.0_f64.sqrt()).abs() < 1e-9);
        // Scaling: the limit is inversely proportional to |λ|.
        let scaled = rk4_step_limit(ComplexEigenvalue {
            re: -300.0,
            im: 400.0,
        });
        let unit = rk4_step_limit(ComplexEigenvalue { re: -0.6, im: 0.8 });
        assert!((scaled * 500.0 - unit).abs() < 1e-12 * unit);
        assert!((rk4_amplification(-0.6 * unit, 0.8 * unit) - 1.0).abs() < 1e-9);
        // Zero and growing eigenvalues set no limit.
        assert_eq!(
            rk4_step_limit(ComplexEigenvalue { re: 0.0, im: 0.0 }),
            f64::INFINITY
        );
        assert_eq!(
            rk4_step_limit(ComplexEigenvalue { re: 5.0, im: 1.0 }),
            f64::INFINITY
        );
    }
}
