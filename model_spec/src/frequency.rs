//! The frequency equation of a clamped–mass Euler–Bernoulli beam (paper eq. 23) in
//! dimensionless form, a Wittrick–Williams eigenvalue count that brackets its roots without
//! ever skipping one, and bisection to full precision.
//!
//! With `s = βl`, mass ratio `μ = M_E / (ρ l)` and inertia ratio `ι = I_E / (ρ l³)`, the
//! boundary conditions `EI φ''(l) = I_E ω² φ'(l)`, `EI φ'''(l) = −M_E ω² φ(l)` applied to
//! `φ = c₁ (cos βx − cosh βx) + c₂ (sin βx − sinh βx)` give a 2 × 2 system whose determinant
//! is twice
//!
//! `Δ(s) = 1 + cos s cosh s − b (sin s cosh s − cos s sinh s) − a (sin s cosh s + cos s sinh s)
//!        + a b (1 − cos s cosh s)`,  `b = μ s`, `a = ι s³`,
//!
//! which is eq. 23 with `M_L β / ρ → b`, `J_L β³ / ρ → a`. `Δ` grows like `e^s`; everything
//! here is evaluated multiplied by `e^{−s}` (exactly, by writing `cosh s e^{−s} = (1 + e^{−2s})/2`
//! and `sinh s e^{−s} = (1 − e^{−2s})/2`), and for `s < 1` the products that vanish at
//! `s = 0` come from their Taylor series, so nothing overflows or cancels.

use crate::modes::ModeError;

/// Below this `s` the products of trigonometric and hyperbolic functions are summed from their
/// (everywhere convergent) Taylor series, which avoids the cancellation of `1 − cos s cosh s
/// ≈ s⁴/6` and of `sin s cosh s − cos s sinh s ≈ 2 s³/3`.
const SERIES_BELOW: f64 = 1.0;

/// `Σ_{k ≥ k0} c^k y^{4k+r} / (4k+r)!`, summed until the terms stop mattering. For `|y| < 1`
/// (our use) and `|c| ≤ 4` the terms fall by at least a factor 4/(4·5·6·7) per step.
fn quartic_series(y: f64, r: u32, c: f64, k0: u32) -> f64 {
    let y4 = y * y * y * y;
    // First term c^k0 y^(4 k0 + r) / (4 k0 + r)!.
    let first_power = 4 * k0 + r;
    let mut term = c.powi(k0 as i32) * y.powi(first_power as i32);
    for factor in 1..=first_power {
        term /= factor as f64;
    }
    let mut sum = term;
    let mut k = k0;
    while k < k0 + 40 {
        k += 1;
        let n = (4 * k + r) as f64;
        term *= c * y4 / (n * (n - 1.0) * (n - 2.0) * (n - 3.0));
        sum += term;
        if term.abs() <= 1e-18 * sum.abs() {
            break;
        }
    }
    sum
}

/// `[cosh y + cos y, sinh y + sin y, cosh y − cos y, sinh y − sin y]` for `|y| < 1`, from
/// series with positive terms only (cancellation-free).
pub(crate) fn beam_functions_series(y: f64) -> [f64; 4] {
    [
        2.0 * quartic_series(y, 0, 1.0, 0),
        2.0 * quartic_series(y, 1, 1.0, 0),
        2.0 * quartic_series(y, 2, 1.0, 0),
        2.0 * quartic_series(y, 3, 1.0, 0),
    ]
}

/// The functions of `s = βl` that the exact (dynamic) stiffness of a uniform
/// Euler–Bernoulli member is made of: the products of `sin s, cos s` with `sinh s, cosh s`
/// and the sums `sinh s ± sin s`, `cosh s ± cos s`, each multiplied by `e^{−s}` so that
/// nothing overflows, and each free of cancellation (from series below `s = 1`, from
/// `cosh s e^{−s} = (1 + e^{−2s})/2`, `sinh s e^{−s} = (1 − e^{−2s})/2` above).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScaledBeamFunctions {
    /// The argument `s = βl ≥ 0`.
    pub s: f64,
    /// `(1 + cos s cosh s) e^{−s}`.
    pub one_plus_cc: f64,
    /// `(1 − cos s cosh s) e^{−s}`; its zeros are the clamped–clamped frequencies.
    pub one_minus_cc: f64,
    /// `(sin s cosh s − cos s sinh s) e^{−s}`.
    pub sc_minus_cs: f64,
    /// `(sin s cosh s + cos s sinh s) e^{−s}`.
    pub sc_plus_cs: f64,
    /// `sin s sinh s e^{−s}`.
    pub ss: f64,
    /// `(sinh s + sin s) e^{−s}`.
    pub sinh_plus_sin: f64,
    /// `(sinh s − sin s) e^{−s}`.
    pub sinh_minus_sin: f64,
    /// `(cosh s − cos s) e^{−s}`.
    pub cosh_minus_cos: f64,
    /// `(cosh s + cos s) e^{−s}`.
    pub cosh_plus_cos: f64,
}

impl ScaledBeamFunctions {
    /// The functions at `s ≥ 0`.
    pub fn at(s: f64) -> ScaledBeamFunctions {
        let decay = (-s).exp();
        if s < SERIES_BELOW {
            // With p = sin·sinh, q = cos·cosh, f = sin·cosh − cos·sinh, g = sin·cosh + cos·sinh:
            // f' = 2p, p' = g, g' = 2q, q' = −f, so each solves y'''' = −4y, and from their
            // values at 0: q = Σ(−4)^k s^{4k}/(4k)!, f = 4Σ(−4)^k s^{4k+3}/(4k+3)!,
            // g = 2Σ(−4)^k s^{4k+1}/(4k+1)!, p = 2Σ(−4)^k s^{4k+2}/(4k+2)!.
            let one_minus_cc = -quartic_series(s, 0, -4.0, 1);
            let [c_plus, s_plus, c_minus, s_minus] = beam_functions_series(s);
            ScaledBeamFunctions {
                s,
                one_plus_cc: (2.0 - one_minus_cc) * decay,
                one_minus_cc: one_minus_cc * decay,
                sc_minus_cs: 4.0 * quartic_series(s, 3, -4.0, 0) * decay,
                sc_plus_cs: 2.0 * quartic_series(s, 1, -4.0, 0) * decay,
                ss: 2.0 * quartic_series(s, 2, -4.0, 0) * decay,
                sinh_plus_sin: s_plus * decay,
                sinh_minus_sin: s_minus * decay,
                cosh_minus_cos: c_minus * decay,
                cosh_plus_cos: c_plus * decay,
            }
        } else {
            let e2 = decay * decay;
            let cosh_scaled = 0.5 * (1.0 + e2);
            let sinh_scaled = 0.5 * (1.0 - e2);
            let (sin, cos) = s.sin_cos();
            ScaledBeamFunctions {
                s,
                one_plus_cc: decay + cos * cosh_scaled,
                one_minus_cc: decay - cos * cosh_scaled,
                sc_minus_cs: sin * cosh_scaled - cos * sinh_scaled,
                sc_plus_cs: sin * cosh_scaled + cos * sinh_scaled,
                ss: sin * sinh_scaled,
                sinh_plus_sin: sinh_scaled + sin * decay,
                sinh_minus_sin: sinh_scaled - sin * decay,
                cosh_minus_cos: cosh_scaled - cos * decay,
                cosh_plus_cos: cosh_scaled + cos * decay,
            }
        }
    }

    /// `J₀(s)`: the number of eigenvalues of the clamped–clamped member below `s` (the poles
    /// of its dynamic stiffness; see `eigenvalue_count`), consistent with the sign of
    /// [`ScaledBeamFunctions::one_minus_cc`] that divides that stiffness.
    pub fn clamped_clamped_count(&self) -> usize {
        clamped_count(self.s, self.one_minus_cc)
    }
}

/// The frequency function `Δ(s) e^{−s} / ((1 + a)(1 + b))` (see the module doc): its zeros in
/// `s = βl > 0` are exactly the clamped–mass eigenvalues, all simple, and the positive divisor
/// only keeps it of order one for large tip loads. `mass_ratio = M_E/(ρl)`,
/// `inertia_ratio = I_E/(ρl³)`.
pub fn frequency_function(beta_l: f64, mass_ratio: f64, inertia_ratio: f64) -> f64 {
    let s = beta_l;
    let p = ScaledBeamFunctions::at(s);
    let b = mass_ratio * s;
    let a = inertia_ratio * s * s * s;
    (p.one_plus_cc - b * p.sc_minus_cs - a * p.sc_plus_cs + a * b * p.one_minus_cc)
        / ((1.0 + a) * (1.0 + b))
}

/// Number of eigenvalues of the clamped–mass beam with `βl` strictly below `beta_l`, exactly
/// (Wittrick & Williams, Q. J. Mech. Appl. Math. 24 (1971) 263–284):
///
/// `J(s) = J₀(s) + s{K(s)}`.
///
/// `K(s)` is the 2 × 2 dynamic stiffness at the tip coordinates `(v(l), l v'(l))`, in units of
/// `EI/l³`: the cantilever's `[[s³ g, −s² p], [−s² p, s f]] / (1 − cos s cosh s)` minus the
/// tip loads `s⁴ diag(μ, ι)`, with `g = sin s cosh s + cos s sinh s`, `f = sin s cosh s −
/// cos s sinh s`, `p = sin s sinh s` (at `s → 0` it is the static stiffness
/// `[[12, −6], [−6, 4]]`). `s{K}` is its number of negative eigenvalues. `J₀(s)` is
/// the number of eigenvalues of the beam with the tip clamped too (`cos s cosh s = 1`), below
/// `s`; they are the poles of `K`. Why this cannot miss a root: `dK/dω² = −[∫ρ v_a v_b dx] −
/// diag(M_E, I_E)` (`v_a` the beam's response to a unit tip displacement `a`) is negative
/// definite, so the eigenvalues of `K` fall strictly as `s` grows; one
/// crosses zero downwards exactly at each system eigenvalue (`s{K}` +1) and one jumps from −∞
/// to +∞ at each pole (`s{K}` −1, compensated by `J₀` +1). So `J` is a non-decreasing integer
/// function that steps by one at each (simple) root: bisection on `J` isolates every root.
pub fn eigenvalue_count(beta_l: f64, mass_ratio: f64, inertia_ratio: f64) -> usize {
    let mut s = beta_l;
    if s <= 0.0 {
        return 0;
    }
    let mut p = ScaledBeamFunctions::at(s);
    while p.one_minus_cc == 0.0 {
        // Exactly on a pole of K: count just above it (the count is right-continuous there
        // unless the pole is itself a root, which it cannot be: see `clamped_count`).
        s = s.next_up();
        p = ScaledBeamFunctions::at(s);
    }
    let den = p.one_minus_cc;
    // K |1 − cos s cosh s| e^{-s}, which has the same inertia as K.
    let sign = den.signum();
    let s2 = s * s;
    let s4 = s2 * s2;
    let k11 = sign * (s2 * s * p.sc_plus_cs - mass_ratio * s4 * den);
    let k12 = -sign * s2 * p.ss;
    let k22 = sign * (s * p.sc_minus_cs - inertia_ratio * s4 * den);
    clamped_count(s, den) + negative_eigenvalues(k11, k12, k22)
}

/// `J₀(s)`: roots of `cos s cosh s = 1` in `(0, s)`. There is none in `(0, π]` (on `(0, π/2)`
/// `(cos s cosh s)' = cos s cosh s (tanh s − tan s) < 0` from 1, beyond `cos s ≤ 0`), and
/// exactly one in each `(mπ, (m+1)π)`, `m ≥ 1`: at the ends `cos s − sech s` has the signs of
/// `(−1)^m` and `(−1)^{m+1}` (`sech s < sech π < 0.09`); where `|sin s| ≤ sech s tanh s < 0.09`
/// `|cos s| > 0.99` keeps it away from zero, and elsewhere its derivative `−sin s + sech s tanh
/// s` has one sign. So `J₀` is `m − 1` plus one if the root of the current interval is passed,
/// which `den = (1 − cos s cosh s) e^{−s}` tells by its sign: at `s = mπ` it is
/// `e^{−s} − (−1)^m cosh s e^{−s}`, positive for odd `m`, negative for even `m`. Using the very
/// `den` that divides `K` keeps `J₀` and the pole of `K` consistent.
fn clamped_count(s: f64, den: f64) -> usize {
    let m = (s / std::f64::consts::PI).floor() as usize;
    if m == 0 {
        return 0;
    }
    let passed = if m % 2 == 1 { den < 0.0 } else { den > 0.0 };
    m - 1 + usize::from(passed)
}

/// Number of negative eigenvalues of the symmetric `[[a, b], [b, c]]` (Sylvester's inertia).
fn negative_eigenvalues(a: f64, b: f64, c: f64) -> usize {
    let det = a * c - b * b;
    if det < 0.0 {
        1
    } else if det > 0.0 {
        if a < 0.0 {
            2
        } else {
            0
        }
    } else {
        // One eigenvalue is zero, the other is the trace.
        usize::from(a + c < 0.0)
    }
}

/// The `n` lowest roots `βl` of the clamped–mass frequency equation, ascending, each to full
/// double precision.
///
/// 1. Upper bracket: tip loads lower every eigenvalue (Rayleigh), so root `k` lies below the
///    clamped–free root `k`, which is below `kπ`; `J(nπ) ≥ n` is checked, not assumed.
/// 2. Isolation: bisection on the exact count [`eigenvalue_count`] until each interval holds
///    one root.
/// 3. Refinement: bisection on the sign of [`frequency_function`] down to adjacent doubles
///    (the root is simple, so `Δ` changes sign across it).
pub fn frequency_roots(
    mass_ratio: f64,
    inertia_ratio: f64,
    n: usize,
) -> Result<Vec<f64>, ModeError> {
    let count = |s: f64| eigenvalue_count(s, mass_ratio, inertia_ratio);
    let mut upper = (n as f64) * std::f64::consts::PI;
    let mut upper_count = count(upper);
    let mut extensions = 0;
    while upper_count < n {
        // Not expected (see 1.), but cheap insurance.
        extensions += 1;
        if extensions > 4 * n + 8 {
            return Err(ModeError::RootSearch {
                detail: format!("fewer than {n} roots below βl = {upper}"),
            });
        }
        upper += std::f64::consts::PI;
        upper_count = count(upper);
    }

    // Intervals (lo, hi] with their counts; the isolated ones hold exactly one root.
    let mut brackets: Vec<(f64, f64)> = Vec::with_capacity(n);
    let mut pending = vec![(0.0, 0usize, upper, upper_count)];
    while let Some((lo, lo_count, hi, hi_count)) = pending.pop() {
        if lo_count >= n || hi_count == lo_count {
            continue;
        }
        if hi_count == lo_count + 1 {
            brackets.push((lo, hi));
            continue;
        }
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            return Err(ModeError::RootSearch {
                detail: format!("roots too close to separate near βl = {lo}"),
            });
        }
        let mid_count = count(mid);
        pending.push((lo, lo_count, mid, mid_count));
        pending.push((mid, mid_count, hi, hi_count));
    }
    brackets.sort_by(|x, y| x.0.total_cmp(&y.0));
    brackets.truncate(n);

    brackets
        .into_iter()
        .map(|(lo, hi)| refine_root(lo, hi, mass_ratio, inertia_ratio))
        .collect()
}

/// Bisection on the sign of the frequency function in `[lo, hi]` to adjacent doubles.
fn refine_root(lo: f64, hi: f64, mass_ratio: f64, inertia_ratio: f64) -> Result<f64, ModeError> {
    let f = |s: f64| frequency_function(s, mass_ratio, inertia_ratio);
    let (mut lo, mut hi) = (lo, hi);
    let mut f_lo = f(lo);
    let f_hi = f(hi);
    if f_lo == 0.0 && lo > 0.0 {
        return Ok(lo);
    }
    if f_hi == 0.0 {
        return Ok(hi);
    }
    if f_lo.signum() == f_hi.signum() {
        return Err(ModeError::RootSearch {
            detail: format!("no sign change of the frequency function on [{lo}, {hi}]"),
        });
    }
    loop {
        let mid = lo + 0.5 * (hi - lo);
        if mid <= lo || mid >= hi {
            break;
        }
        let f_mid = f(mid);
        if f_mid == 0.0 {
            return Ok(mid);
        }
        if f_mid.signum() == f_lo.signum() {
            lo = mid;
            f_lo = f_mid;
        } else {
            hi = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_and_closed_forms_agree_at_the_switch() {
        // Just below s = 1 the series must give what the closed forms give there (and the
        // closed-form branch just above, checked against the same direct values).
        let below = ScaledBeamFunctions::at(1.0 - 1e-12);
        let s: f64 = 1.0 - 1e-12;
        let (sin, cos) = s.sin_cos();
        let (sinh, cosh) = (s.sinh(), s.cosh());
        let decay = (-s).exp();
        let direct = [
            (1.0 + cos * cosh) * decay,
            (1.0 - cos * cosh) * decay,
            (sin * cosh - cos * sinh) * decay,
            (sin * cosh + cos * sinh) * decay,
            sin * sinh * decay,
            (sinh + sin) * decay,
            (sinh - sin) * decay,
            (cosh - cos) * decay,
            (cosh + cos) * decay,
        ];
        let series = [
            below.one_plus_cc,
            below.one_minus_cc,
            below.sc_minus_cs,
            below.sc_plus_cs,
            below.ss,
            below.sinh_plus_sin,
            below.sinh_minus_sin,
            below.cosh_minus_cos,
            below.cosh_plus_cos,
        ];
        for (d, s) in direct.iter().zip(series) {
            assert!((d - s).abs() < 1e-14, "{d} vs {s}");
        }
        let above = ScaledBeamFunctions::at(1.0);
        let closed = [
            above.one_plus_cc,
            above.one_minus_cc,
            above.sc_minus_cs,
            above.sc_plus_cs,
            above.ss,
            above.sinh_plus_sin,
            above.sinh_minus_sin,
            above.cosh_minus_cos,
            above.cosh_plus_cos,
        ];
        for (d, c) in direct.iter().zip(closed) {
            assert!((d - c).abs() < 1e-12, "{d} vs {c}");
        }
        let [cp, sp, cm, sm] = beam_functions_series(0.7);
        let y: f64 = 0.7;
        assert!((cp - (y.cosh() + y.cos())).abs() < 1e-15);
        assert!((sp - (y.sinh() + y.sin())).abs() < 1e-15);
        assert!((cm - (y.cosh() - y.cos())).abs() < 1e-15);
        assert!((sm - (y.sinh() - y.sin())).abs() < 1e-15);
    }

    #[test]
    fn small_argument_products_keep_relative_precision() {
        // 1 − cos s cosh s = s⁴/6 − s⁸/2520 + …, which the direct form loses at s = 1e-3.
        let s = 1e-3;
        let p = ScaledBeamFunctions::at(s);
        let expected = (s.powi(4) / 6.0 - s.powi(8) / 2520.0) * (-s).exp();
        assert!((p.one_minus_cc - expected).abs() < 1e-15 * expected);
    }

    #[test]
    fn clamped_count_steps_at_the_clamped_clamped_roots() {
        // Clamped–clamped roots: 4.730041, 7.853205, 10.995608.
        let at = |s: f64| clamped_count(s, ScaledBeamFunctions::at(s).one_minus_cc);
        assert_eq!(at(3.0), 0);
        assert_eq!(at(4.7300), 0);
        assert_eq!(at(4.7301), 1);
        assert_eq!(at(7.8532), 1);
        assert_eq!(at(7.8533), 2);
        assert_eq!(at(10.9956), 2);
        assert_eq!(at(10.9957), 3);
    }

    #[test]
    fn count_steps_at_the_clamped_free_roots_without_tip_load() {
        let at = |s: f64| eigenvalue_count(s, 0.0, 0.0);
        assert_eq!(at(0.5), 0);
        assert_eq!(at(1.8750), 0);
        assert_eq!(at(1.8752), 1);
        assert_eq!(at(4.6940), 1);
        assert_eq!(at(4.6942), 2);
        assert_eq!(at(7.8547), 2);
        assert_eq!(at(7.8548), 3);
    }
}
