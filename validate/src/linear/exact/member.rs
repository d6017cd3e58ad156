//! One uniform Euler–Bernoulli beam at frequency `ω`: its exact dynamic stiffness `K(σ)` (in
//! units `EI/l³`, `σ = βl`), free of overflow and cancellation at any `σ`, and the pole-free
//! boundary-value form of the same equations in the beam's solution coefficients, which the
//! root refinement bisects (see the parent module's "Method").

use model_spec::frequency::ScaledBeamFunctions;

/// The exact dynamic stiffness of one uniform member on its end coordinates
/// `[w(0), l w'(0), w(l), l w'(l)]`, in units of `EI/l³`, at `σ = βl > 0`, and `J₀(σ)`, the
/// number of its clamped–clamped frequencies below `σ` (see the module doc, step 1).
///
/// Exactly on a clamped–clamped frequency (`Δ = 0`) the stiffness has a pole; the caller
/// evaluates just above it.
pub fn member_dynamic_stiffness(sigma: f64) -> ([[f64; 4]; 4], usize) {
    let b = ScaledBeamFunctions::at(sigma);
    let delta = b.one_minus_cc;
    let s2 = sigma * sigma;
    let s3 = s2 * sigma;
    let direct_shear = s3 * b.sc_plus_cs / delta;
    let cross_shear = -s3 * b.sinh_plus_sin / delta;
    let shear_moment = s2 * b.ss / delta;
    let cross_shear_moment = s2 * b.cosh_minus_cos / delta;
    let direct_moment = sigma * b.sc_minus_cs / delta;
    let cross_moment = sigma * b.sinh_minus_sin / delta;
    (
        [
            [direct_shear, shear_moment, cross_shear, cross_shear_moment],
            [
                shear_moment,
                direct_moment,
                -cross_shear_moment,
                cross_moment,
            ],
            [
                cross_shear,
                -cross_shear_moment,
                direct_shear,
                -shear_moment,
            ],
            [
                cross_shear_moment,
                cross_moment,
                -shear_moment,
                direct_moment,
            ],
        ],
        b.clamped_clamped_count(),
    )
}

/// Below this `σ` a member's exact solutions are written in the Krylov–Duncan basis, above
/// it in split exponentials (see [`member_boundary_matrices`]).
pub(super) const KRYLOV_BELOW: f64 = 1.0;

/// Which basis a member's exact solutions are written in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum SolutionBasis {
    /// `cos σξ, sin σξ, e^{−σξ}, e^{−σ(1−ξ)}`, for `σ ≥ 1`.
    SplitExponential,
    /// The Krylov–Duncan functions, for `σ < 1`.
    KrylovDuncan,
}

impl SolutionBasis {
    pub(super) fn at(sigma: f64) -> SolutionBasis {
        if sigma < KRYLOV_BELOW {
            SolutionBasis::KrylovDuncan
        } else {
            SolutionBasis::SplitExponential
        }
    }
}

/// `[b, b', b'', b''']` at `ξ = 0` and `ξ = 1` of the four basis functions `b_k(ξ)` of a
/// member's exact solutions `W(ξ) = w(lξ)` (`W'''' = σ⁴ W`), indexed `[end][derivative][k]`.
pub(super) fn basis_end_derivatives(sigma: f64, basis: SolutionBasis) -> [[[f64; 4]; 4]; 2] {
    let mut values = [[[0.0; 4]; 4]; 2];
    match basis {
        SolutionBasis::SplitExponential => {
            let decay = (-sigma).exp();
            let (sin, cos) = sigma.sin_cos();
            for (end, (c, s, near, far)) in [(1.0, 0.0, 1.0, decay), (cos, sin, decay, 1.0)]
                .into_iter()
                .enumerate()
            {
                // cos σξ, sin σξ, e^{−σξ}, e^{−σ(1−ξ)} and their ξ-derivatives.
                let columns = [
                    [c, -sigma * s, -sigma * sigma * c, sigma.powi(3) * s],
                    [s, sigma * c, -sigma * sigma * s, -sigma.powi(3) * c],
                    [
                        near,
                        -sigma * near,
                        sigma * sigma * near,
                        -sigma.powi(3) * near,
                    ],
                    [far, sigma * far, sigma * sigma * far, sigma.powi(3) * far],
                ];
                for (k, column) in columns.iter().enumerate() {
                    for (j, &value) in column.iter().enumerate() {
                        values[end][j][k] = value;
                    }
                }
            }
        }
        SolutionBasis::KrylovDuncan => {
            // K0 = (cosh σξ + cos σξ)/2, K1 = (sinh + sin)/(2σ), K2 = (cosh − cos)/(2σ²),
            // K3 = (sinh − sin)/(2σ³): K_k^{(j)}(0) = δ_jk, K_k' = K_{k−1}, K_0' = σ⁴ K_3.
            let b = ScaledBeamFunctions::at(sigma);
            let growth = sigma.exp();
            let at_one = [
                0.5 * b.cosh_plus_cos * growth,
                0.5 * b.sinh_plus_sin * growth / sigma,
                0.5 * b.cosh_minus_cos * growth / (sigma * sigma),
                0.5 * b.sinh_minus_sin * growth / sigma.powi(3),
            ];
            let sigma4 = sigma.powi(4);
            for j in 0..4 {
                for k in 0..4 {
                    values[0][j][k] = if j == k { 1.0 } else { 0.0 };
                    values[1][j][k] = if k >= j {
                        at_one[k - j]
                    } else {
                        sigma4 * at_one[k + 4 - j]
                    };
                }
            }
        }
    }
    values
}

/// A member's exact solutions at `σ` as two maps of their basis coefficients `c`: to the end
/// coordinates `[W(0), W'(0), W(1), W'(1)] = [w(0), l w'(0), w(l), l w'(l)]`, and to the
/// end forces conjugate to them in units `EI/l³`, `[W'''(0), −W''(0), −W'''(1), W''(1)]`
/// (from `δ(½∫EI w''²) = [EI w'' δw' − EI w''' δw]₀ˡ + ∫EI w'''' δw`, the interior term
/// balancing the inertia). For every `c`, forces `= K(σ) ·` coordinates
/// ([`member_dynamic_stiffness`]); unlike `K`, these maps have no poles.
///
/// The basis is well conditioned at its `σ`: for `σ ≥ 1` the split exponentials
/// `cos σξ, sin σξ, e^{−σξ}, e^{−σ(1−ξ)}` (the growing solution written as decaying from the
/// far end, so every function is of order one on `[0, 1]`); for `σ < 1` the Krylov–Duncan
/// functions, which tend to `1, ξ, ξ²/2, ξ³/6` as `σ → 0`.
pub fn member_boundary_matrices(sigma: f64) -> ([[f64; 4]; 4], [[f64; 4]; 4]) {
    member_boundary_matrices_in(sigma, SolutionBasis::at(sigma))
}

pub(super) fn member_boundary_matrices_in(
    sigma: f64,
    basis: SolutionBasis,
) -> ([[f64; 4]; 4], [[f64; 4]; 4]) {
    let [base, tip] = basis_end_derivatives(sigma, basis);
    let coordinates = [base[0], base[1], tip[0], tip[1]];
    let mut forces = [[0.0; 4]; 4];
    for k in 0..4 {
        forces[0][k] = base[3][k];
        forces[1][k] = -base[2][k];
        forces[2][k] = -tip[3][k];
        forces[3][k] = tip[2][k];
    }
    (coordinates, forces)
}
