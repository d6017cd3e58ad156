//! Exact natural frequencies of the continuous arm, linearised about rest: the second,
//! independent route to the frequencies that the assumed-modes model approximates. No mode
//! shape, no modal constant and no Ritz basis enters: each link is a continuous
//! Euler–Bernoulli beam whose exact frequency-domain (dynamic) stiffness is closed-form in
//! `β`, the beams are assembled with the junction conditions, and the Wittrick–Williams count
//! brackets every root so that none is skipped.
//!
//! # The linearised arm (MODEL.md's kinematics at rest, `θ1` arbitrary, `θ2` fixed, `q = 0`)
//! Write `w1(x) = x θ1 + v1(x)` for link 1's absolute transverse displacement and
//! `w2(x) = c w1(l1) + x ψ + v2(x)` for link 2's, with `ψ = θ1 + v1'(l1) + θ2 = w1'(l1) + θ2`
//! the angle of link 2's base (the frame after `E1 A(θ2)`), `c = cos θ2`, `s = sin θ2`.
//! Link 1's tip moves by `w1(l1)` along link 1's normal; of that, `c w1(l1)` is transverse to
//! link 2 and `s w1(l1)` lies along link 2's axis, and since the links are inextensible link 2
//! and the payload translate rigidly by `s w1(l1)` along that axis. Linearised about rest the
//! kinetic and strain energies are exactly the quadratic part of MODEL.md's `T` and `U`:
//!
//! `2T = J_h1 ẇ1'(0)² + ∫ρ1 ẇ1² + [M_h2 + (m2 + M_p) s²] ẇ1(l1)² + J_h2 ψ̇²
//!       + ∫ρ2 ẇ2² + M_p ẇ2(l2)² + J_p ẇ2'(l2)²`,  `2U = ∫EI1 (w1'')² + ∫EI2 (w2'')²`
//!
//! (`ψ̇ = ω2` is hub 2's rate, which turns with link 2's base; `ẇ2'(l2) = ω3` the payload's).
//! Its stationary harmonic motions `w e^{iωt}` are, with `β_i⁴ = ρ_i ω² / EI_i`:
//! - in each link, `EI_i w_i'''' = ρ_i ω² w_i`;
//! - at the hub, `w1(0) = 0` and either `w1'(0)` free with the moment balance
//!   `EI1 w1''(0) = −ω² J_h1 w1'(0)` (**hubs free**: no torque) or `w1'(0) = 0`
//!   (**hubs clamped**: `θ1` held);
//! - at joint 2, `w2(0) = c w1(l1)` and either `w2'(0)` independent, with no moment passing
//!   the joint: `EI1 w1''(l1) = 0` and `EI2 w2''(0) = −ω² J_h2 w2'(0)` (hubs free), or
//!   `w2'(0) = w1'(l1)` (hubs clamped: `θ2` held, slope continuity) with the moment balance
//!   `EI1 w1''(l1) − EI2 w2''(0) = ω² J_h2 w1'(l1)`; and the shear balance
//!   `EI1 w1'''(l1) − c EI2 w2'''(0) = −ω² [M_h2 + (m2 + M_p) s²] w1(l1)`;
//! - at the payload, `EI2 w2''(l2) = ω² J_p w2'(l2)` and `EI2 w2'''(l2) = −ω² M_p w2(l2)`.
//!
//! Undamped. In the hubs-free case `θ1` and `θ2` move rigidly at `ω = 0` (two rigid modes);
//! only the flexible frequencies are reported.
//!
//! # Method
//! 1. **Member dynamic stiffness.** For a uniform beam the exact relation between the end
//!    displacements `[w(0), l w'(0), w(l), l w'(l)]` and the end forces at frequency `ω` is
//!    (in units `EI/l³`, `σ = βl`, `Δ = 1 − cos σ cosh σ`)
//!
//!    `K(σ) = 1/Δ · [[σ³g, σ²p, −σ³S₊, σ²C₋], [σ²p, σf, −σ²C₋, σS₋],
//!                   [−σ³S₊, −σ²C₋, σ³g, −σ²p], [σ²C₋, σS₋, −σ²p, σf]]`
//!
//!    with `g = sin σ cosh σ + cos σ sinh σ`, `f = sin σ cosh σ − cos σ sinh σ`,
//!    `p = sin σ sinh σ`, `S₊ = sinh σ + sin σ`, `S₋ = sinh σ − sin σ`, `C₋ = cosh σ − cos σ`
//!    (its `σ → 0` limit is the static beam stiffness `[[12, 6, −12, 6], …]`). Every entry is
//!    a ratio of functions scaled by `e^{−σ}` and free of cancellation
//!    ([`ScaledBeamFunctions`]), so nothing overflows or cancels at any `σ`.
//! 2. **Assembly.** The global coordinates are the junction displacements and slopes, the
//!    member ends are linear in them (`T_m`, which carries `c` and the clamped-case slope
//!    continuity), and the rigid bodies add `−ω² m a aᵀ` for a body of inertia `m` moving
//!    with `a·u`: `D(ω) = Σ T_mᵀ K_m T_m − ω² Σ m a aᵀ`. `D` is the stationary value of
//!    `U − ω²T` over the beams' interiors, so its zero determinant gives the frequencies.
//! 3. **Counting (Wittrick & Williams 1971).** The number of natural frequencies below `ω` is
//!    `J(ω) = J₀(ω) + s{D(ω)}`: `J₀` is the members' clamped–clamped frequencies below `ω`
//!    (the poles of `D`), `s{D}` the number of negative eigenvalues of `D` (Sylvester's
//!    inertia, from faer's symmetric eigenvalues after a diagonal congruence that keeps rows
//!    of very different size comparable). Bisection on `J` isolates every root, however
//!    close.
//! 4. **Refinement.** Near a member's clamped–clamped frequency `D` has entries of order
//!    `1/Δ` that swamp its small eigenvalue, and higher roots of a beam lie exponentially
//!    close to such poles; so each isolated root is refined on the sign of a second,
//!    pole-free form of the same equations: the determinant of the boundary-value problem in
//!    the members' solution coefficients (split exponentials `cos σξ, sin σξ, e^{−σξ},
//!    e^{−σ(1−ξ)}` for `σ ≥ 1`, Krylov–Duncan functions below), bisected to adjacent doubles.
//!    The two forms are tied together exactly (`f̂ = K(σ) ·` end coordinates for every
//!    solution, a unit test), and the refinement fails loudly if the determinant does not
//!    change sign where the count steps.

use faer::{Mat, Side};
use model_spec::frequency::ScaledBeamFunctions;
use model_spec::{LinkSpec, Spec, SpecError};
use serde::Serialize;

use super::modal::HubCondition;

/// The largest number of frequencies one call may ask for (a guard against a runaway
/// search, far above what any report uses).
pub const MAX_FREQUENCY_COUNT: usize = 200;

/// Number of frequencies `flexarm exact` reports by default.
pub const DEFAULT_FREQUENCY_COUNT: usize = 6;

/// Why the exact frequencies could not be computed.
#[derive(Debug, thiserror::Error)]
pub enum ExactError {
    /// The spec breaks a rule (the message names the field).
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// A structure parameter is out of range.
    #[error("{field}: {rule}, got {value}")]
    Invalid {
        /// What is wrong (`theta2`, `count`, `member[1].rho`, …).
        field: String,
        /// The rule it breaks.
        rule: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The eigenvalue count of the dynamic stiffness could not be formed.
    #[error("eigenvalues of the dynamic stiffness at ω = {omega} rad/s did not converge")]
    Eigen {
        /// The frequency, rad/s.
        omega: f64,
    },
    /// The root search did not find the requested frequencies (not expected for valid
    /// inputs; reported instead of a panic).
    #[error("exact frequency search: {detail}")]
    RootSearch {
        /// What went wrong.
        detail: String,
    },
}

fn invalid(field: impl Into<String>, rule: &'static str, value: f64) -> ExactError {
    ExactError::Invalid {
        field: field.into(),
        rule,
        value,
    }
}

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
const KRYLOV_BELOW: f64 = 1.0;

/// Which basis a member's exact solutions are written in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum SolutionBasis {
    /// `cos σξ, sin σξ, e^{−σξ}, e^{−σ(1−ξ)}`, for `σ ≥ 1`.
    SplitExponential,
    /// The Krylov–Duncan functions, for `σ < 1`.
    KrylovDuncan,
}

impl SolutionBasis {
    fn at(sigma: f64) -> SolutionBasis {
        if sigma < KRYLOV_BELOW {
            SolutionBasis::KrylovDuncan
        } else {
            SolutionBasis::SplitExponential
        }
    }
}

/// `[b, b', b'', b''']` at `ξ = 0` and `ξ = 1` of the four basis functions `b_k(ξ)` of a
/// member's exact solutions `W(ξ) = w(lξ)` (`W'''' = σ⁴ W`), indexed `[end][derivative][k]`.
fn basis_end_derivatives(sigma: f64, basis: SolutionBasis) -> [[[f64; 4]; 4]; 2] {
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

fn member_boundary_matrices_in(sigma: f64, basis: SolutionBasis) -> ([[f64; 4]; 4], [[f64; 4]; 4]) {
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

/// One beam of a structure: its properties and how its ends move with the structure's
/// coordinates `u`.
#[derive(Clone, Debug, PartialEq)]
pub struct Member {
    /// The uniform beam.
    pub link: LinkSpec,
    /// `[w(0), w'(0), w(l), w'(l)] = ends · u` (m and rad per unit coordinate); each row has
    /// one entry per coordinate.
    pub ends: [Vec<f64>; 4],
}

impl Member {
    /// `σ = βl = l (ρ ω² / EI)^{1/4}` at angular frequency `ω`.
    pub fn beta_l(&self, omega: f64) -> f64 {
        self.link.length * (self.link.rho * omega * omega / self.link.ei).sqrt().sqrt()
    }
}

/// A rigid body of a structure: kinetic energy `½ inertia (motion · u̇)²`.
#[derive(Clone, Debug, PartialEq)]
pub struct RigidBody {
    /// Mass (kg) or rotary inertia (kg m²).
    pub inertia: f64,
    /// The body's displacement or rotation per unit coordinate, one entry per coordinate.
    pub motion: Vec<f64>,
}

/// Beams joined at junctions with rigid bodies attached: the structures whose exact
/// frequencies this module computes (the arm, and the single beams the tests compare with
/// textbook closed forms).
#[derive(Clone, Debug, PartialEq)]
pub struct BeamStructure {
    /// Number of coordinates `u` (junction displacements and slopes).
    coordinates: usize,
    /// The beams.
    members: Vec<Member>,
    /// The rigid bodies.
    bodies: Vec<RigidBody>,
    /// The static stiffness diagonal `Σ T_mᵀ K_m(0) T_m`, which with the bodies' mass
    /// diagonal sets the congruence scaling of `D` (see [`BeamStructure::eigenvalue_count`]).
    static_diagonal: Vec<f64>,
    /// Modes at `ω = 0`: the dimension of the static stiffness's null space.
    rigid_modes: usize,
}

/// The static (`σ → 0`) member stiffness in units `EI/l³`.
const STATIC_MEMBER_STIFFNESS: [[f64; 4]; 4] = [
    [12.0, 6.0, -12.0, 6.0],
    [6.0, 4.0, -6.0, 2.0],
    [-12.0, -6.0, 12.0, -6.0],
    [6.0, 2.0, -6.0, 4.0],
];

/// A zero eigenvalue of the (diagonally scaled) static stiffness is one below this.
const RIGID_EIGENVALUE_TOLERANCE: f64 = 1e-9;

impl BeamStructure {
    /// A structure of `members` and `bodies` on `coordinates` coordinates.
    ///
    /// # Errors
    /// [`ExactError::Invalid`] naming the member or body whose property is not finite and
    /// positive (`rho`, `ei`, `length`), whose inertia is not finite and `≥ 0`, or whose
    /// `ends`/`motion` rows do not have one finite entry per coordinate.
    pub fn new(
        coordinates: usize,
        members: Vec<Member>,
        bodies: Vec<RigidBody>,
    ) -> Result<BeamStructure, ExactError> {
        if coordinates == 0 {
            return Err(invalid("coordinates", "must be at least 1", 0.0));
        }
        let check_row = |field: String, row: &[f64]| -> Result<(), ExactError> {
            if row.len() != coordinates {
                return Err(invalid(
                    field,
                    "must have one entry per coordinate",
                    row.len() as f64,
                ));
            }
            match row.iter().find(|v| !v.is_finite()) {
                Some(&value) => Err(invalid(field, "must be finite", value)),
                None => Ok(()),
            }
        };
        for (index, member) in members.iter().enumerate() {
            let number = index + 1;
            for (name, value) in [
                ("rho", member.link.rho),
                ("ei", member.link.ei),
                ("length", member.link.length),
            ] {
                if !(value.is_finite() && value > 0.0) {
                    return Err(invalid(
                        format!("member[{number}].{name}"),
                        "must be a finite number > 0",
                        value,
                    ));
                }
            }
            for (end, row) in member.ends.iter().enumerate() {
                check_row(format!("member[{number}].ends[{}]", end + 1), row)?;
            }
        }
        for (index, body) in bodies.iter().enumerate() {
            let number = index + 1;
            if !(body.inertia.is_finite() && body.inertia >= 0.0) {
                return Err(invalid(
                    format!("body[{number}].inertia"),
                    "must be a finite number >= 0",
                    body.inertia,
                ));
            }
            check_row(format!("body[{number}].motion"), &body.motion)?;
        }
        let mut structure = BeamStructure {
            coordinates,
            members,
            bodies,
            static_diagonal: vec![0.0; coordinates],
            rigid_modes: 0,
        };
        let static_stiffness = structure.assemble(|_| (STATIC_MEMBER_STIFFNESS, 0), 0.0).0;
        structure.static_diagonal = (0..coordinates).map(|i| static_stiffness[(i, i)]).collect();
        let scale = structure.scaling(0.0);
        let scaled = Mat::from_fn(coordinates, coordinates, |i, j| {
            static_stiffness[(i, j)] * scale[i] * scale[j]
        });
        let eigenvalues = scaled
            .self_adjoint_eigenvalues(Side::Lower)
            .map_err(|_| ExactError::Eigen { omega: 0.0 })?;
        let largest = eigenvalues.iter().fold(0.0_f64, |a, &b| a.max(b.abs()));
        structure.rigid_modes = eigenvalues
            .iter()
            .filter(|&&lambda| lambda.abs() <= RIGID_EIGENVALUE_TOLERANCE * largest)
            .count();
        Ok(structure)
    }

    /// Number of coordinates.
    pub fn coordinates(&self) -> usize {
        self.coordinates
    }

    /// Number of rigid (zero-frequency) modes: the static stiffness's null-space dimension.
    pub fn rigid_modes(&self) -> usize {
        self.rigid_modes
    }

    /// `Σ T_mᵀ (EI/l³ S K̂_m S) T_m − ω² Σ m a aᵀ` with the member stiffness `K̂_m` from
    /// `member_stiffness(σ_m)` (`S = diag(1, l, 1, l)` turns `[w, l w']` into `[w, w']`), and
    /// the members' `J₀` summed.
    fn assemble(
        &self,
        member_stiffness: impl Fn(f64) -> ([[f64; 4]; 4], usize),
        omega: f64,
    ) -> (Mat<f64>, usize) {
        let n = self.coordinates;
        let mut stiffness = Mat::<f64>::zeros(n, n);
        let mut clamped = 0;
        for member in &self.members {
            let LinkSpec { ei, length, .. } = member.link;
            let (k, j0) = member_stiffness(member.beta_l(omega));
            clamped += j0;
            let units = ei / (length * length * length);
            let slope_scale = [1.0, length, 1.0, length];
            for a in 0..4 {
                for b in 0..4 {
                    let entry = units * slope_scale[a] * k[a][b] * slope_scale[b];
                    if entry == 0.0 {
                        continue;
                    }
                    for (i, &ti) in member.ends[a].iter().enumerate() {
                        if ti == 0.0 {
                            continue;
                        }
                        for (j, &tj) in member.ends[b].iter().enumerate() {
                            stiffness[(i, j)] += ti * entry * tj;
                        }
                    }
                }
            }
        }
        let omega_squared = omega * omega;
        for body in &self.bodies {
            for (i, &ai) in body.motion.iter().enumerate() {
                for (j, &aj) in body.motion.iter().enumerate() {
                    stiffness[(i, j)] -= omega_squared * body.inertia * ai * aj;
                }
            }
        }
        (stiffness, clamped)
    }

    /// The diagonal congruence `S_ii = (K_ii(0) + ω² M_ii)^{−1/2}` that makes every row of `D`
    /// of order one (a huge payload mass would otherwise swamp the eigenvalues near zero).
    /// Congruence keeps the inertia (Sylvester), so the count is unchanged.
    fn scaling(&self, omega: f64) -> Vec<f64> {
        let omega_squared = omega * omega;
        (0..self.coordinates)
            .map(|i| {
                let inertia: f64 = self
                    .bodies
                    .iter()
                    .map(|body| body.inertia * body.motion[i] * body.motion[i])
                    .sum();
                let size = self.static_diagonal[i] + omega_squared * inertia;
                if size > 0.0 {
                    1.0 / size.sqrt()
                } else {
                    1.0
                }
            })
            .collect()
    }

    /// The exact dynamic stiffness `D(ω)` (SI units: N/m, N, N m per m or rad) and `J₀(ω)`,
    /// at `ω > 0` not on a member pole.
    pub fn dynamic_stiffness(&self, omega: f64) -> (Mat<f64>, usize) {
        self.assemble(member_dynamic_stiffness, omega)
    }

    /// `J(ω)`: the number of natural frequencies strictly below `ω > 0`, rigid modes
    /// included, exactly (Wittrick–Williams, see the module doc).
    ///
    /// # Errors
    /// [`ExactError::Eigen`] if the symmetric eigensolver fails.
    pub fn eigenvalue_count(&self, omega: f64) -> Result<usize, ExactError> {
        let mut omega = omega;
        // Exactly on a member's clamped–clamped frequency `D` has a pole: count just above it
        // (the count is right-continuous there unless the pole is itself a root).
        while self
            .members
            .iter()
            .any(|m| ScaledBeamFunctions::at(m.beta_l(omega)).one_minus_cc == 0.0)
        {
            omega = omega.next_up();
        }
        let (stiffness, clamped) = self.dynamic_stiffness(omega);
        let scale = self.scaling(omega);
        let n = self.coordinates;
        let scaled = Mat::from_fn(n, n, |i, j| {
            // Symmetrise the round-off of the assembly before the self-adjoint solver.
            0.5 * (stiffness[(i, j)] + stiffness[(j, i)]) * scale[i] * scale[j]
        });
        let eigenvalues = scaled
            .self_adjoint_eigenvalues(Side::Lower)
            .map_err(|_| ExactError::Eigen { omega })?;
        let negative = eigenvalues.iter().filter(|&&lambda| lambda < 0.0).count();
        Ok(clamped + negative)
    }

    /// The `count` lowest natural angular frequencies above the rigid modes, rad/s,
    /// ascending, each to adjacent doubles (a repeated frequency appears as often as its
    /// multiplicity).
    ///
    /// 1. Upper bracket: from `ω` at `σ = 1` of the first member, doubled until
    ///    `J ≥ rigid + count`.
    /// 2. Isolation: bisection on `J` from `(0, J(0⁺) = rigid)` until each interval holds one
    ///    root (or is two adjacent doubles, a repeated root).
    /// 3. Refinement: bisection on the sign of the boundary-value determinant to adjacent
    ///    doubles (see [`BeamStructure::refine`]).
    ///
    /// # Errors
    /// [`ExactError::Invalid`] for `count` 0 or above [`MAX_FREQUENCY_COUNT`],
    /// [`ExactError::RootSearch`] if no bracket is found, [`ExactError::Eigen`].
    pub fn natural_frequencies(&self, count: usize) -> Result<Vec<f64>, ExactError> {
        if count == 0 || count > MAX_FREQUENCY_COUNT {
            return Err(invalid("count", "must be between 1 and 200", count as f64));
        }
        let rigid = self.rigid_modes;
        let target = rigid + count;
        let Some(first) = self.members.first() else {
            return Err(ExactError::RootSearch {
                detail: "a structure without members has no flexible frequency".to_string(),
            });
        };
        // 1. ω at which the first member has σ = 1, then doubled.
        let mut upper = (first.link.ei / first.link.rho).sqrt() / first.link.length.powi(2);
        let mut upper_count = self.eigenvalue_count(upper)?;
        let mut doublings = 0;
        while upper_count < target {
            doublings += 1;
            if doublings > 200 || !upper.is_finite() {
                return Err(ExactError::RootSearch {
                    detail: format!("fewer than {count} flexible frequencies below {upper} rad/s"),
                });
            }
            upper *= 2.0;
            upper_count = self.eigenvalue_count(upper)?;
        }

        // 2. Intervals (lo, hi] with J(lo), J(hi); isolated ones hold one root or are two
        //    adjacent doubles.
        let mut brackets: Vec<(f64, f64, usize, usize)> = Vec::with_capacity(count);
        let mut pending = vec![(0.0, rigid, upper, upper_count)];
        while let Some((lo, lo_count, hi, hi_count)) = pending.pop() {
            if lo_count >= target || hi_count == lo_count {
                continue;
            }
            let mid = 0.5 * (lo + hi);
            if hi_count == lo_count + 1 || mid <= lo || mid >= hi {
                brackets.push((lo, hi, lo_count, hi_count));
                continue;
            }
            let mid_count = self.eigenvalue_count(mid)?;
            pending.push((lo, lo_count, mid, mid_count));
            pending.push((mid, mid_count, hi, hi_count));
        }
        brackets.sort_by(|x, y| x.0.total_cmp(&y.0));

        // 3. Each root of a bracket to adjacent doubles; repeated roots share the value.
        let mut frequencies = Vec::with_capacity(count);
        for (lo, hi, lo_count, hi_count) in brackets {
            let root = if hi_count == lo_count + 1 {
                self.refine(lo, hi, lo_count)?
            } else {
                // A repeated root, isolated by the count to two adjacent doubles.
                0.5 * (lo + hi)
            };
            for _ in lo_count..hi_count.min(target) {
                frequencies.push(root);
            }
        }
        if frequencies.len() < count {
            return Err(ExactError::RootSearch {
                detail: format!(
                    "isolated {} of {count} flexible frequencies",
                    frequencies.len()
                ),
            });
        }
        frequencies.truncate(count);
        Ok(frequencies)
    }

    /// The determinant of the boundary-value problem at `ω`, each member's solutions in
    /// `bases` (module doc, step 4): unknowns the members' basis coefficients and the
    /// coordinates `u`; rows the members' compatibility `[W(0), W'(0), W(1), W'(1)] = S T u`
    /// and the equilibrium at each coordinate `Σ_m T_mᵀ (EI/l³) S f̂_m − ω² M u = 0`. Every
    /// row is divided by its largest entry (a positive factor, so the sign is kept). It has
    /// no poles and vanishes exactly at the natural frequencies; only its sign is used.
    fn boundary_determinant(&self, omega: f64, bases: &[SolutionBasis]) -> f64 {
        let n = self.coordinates;
        let size = 4 * self.members.len() + n;
        let mut system = Mat::<f64>::zeros(size, size);
        for (m, (member, &basis)) in self.members.iter().zip(bases).enumerate() {
            let LinkSpec { ei, length, .. } = member.link;
            let (coordinates, forces) = member_boundary_matrices_in(member.beta_l(omega), basis);
            let slope_scale = [1.0, length, 1.0, length];
            let units = ei / (length * length * length);
            for a in 0..4 {
                let row = 4 * m + a;
                for k in 0..4 {
                    system[(row, 4 * m + k)] = coordinates[a][k];
                }
                for (i, &t) in member.ends[a].iter().enumerate() {
                    system[(row, 4 * self.members.len() + i)] -= slope_scale[a] * t;
                    // The force conjugate to end coordinate a acts on coordinate i through T.
                    for k in 0..4 {
                        system[(4 * self.members.len() + i, 4 * m + k)] +=
                            t * units * slope_scale[a] * forces[a][k];
                    }
                }
            }
        }
        let omega_squared = omega * omega;
        for body in &self.bodies {
            for (i, &ai) in body.motion.iter().enumerate() {
                for (j, &aj) in body.motion.iter().enumerate() {
                    system[(4 * self.members.len() + i, 4 * self.members.len() + j)] -=
                        omega_squared * body.inertia * ai * aj;
                }
            }
        }
        for row in 0..size {
            let largest = (0..size).fold(0.0_f64, |a, col| a.max(system[(row, col)].abs()));
            if largest > 0.0 {
                for col in 0..size {
                    system[(row, col)] /= largest;
                }
            }
        }
        system.determinant()
    }

    /// The root in `(lo, hi]`, where `J` steps from `lo_count` to `lo_count + 1`, to
    /// adjacent doubles:
    /// 1. bisection on `J` until `lo > 0` (at `ω = 0` the rigid modes make the determinant
    ///    vanish);
    /// 2. bisection on the sign of [`BeamStructure::boundary_determinant`], which changes
    ///    sign exactly once in the bracket. The count is not used here because near a
    ///    member's clamped–clamped frequency `D` has entries of order `1/Δ`, which swamp its
    ///    small eigenvalue (cantilever root 6 lies within 1e-8 of such a pole).
    ///
    /// # Errors
    /// [`ExactError::RootSearch`] if the determinant does not change sign in the bracket
    /// (the count and the determinant disagree; not expected).
    fn refine(&self, lo: f64, hi: f64, lo_count: usize) -> Result<f64, ExactError> {
        let (mut lo, mut hi) = (lo, hi);
        while lo == 0.0 {
            let mid = 0.5 * hi;
            if self.eigenvalue_count(mid)? > lo_count {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        // One basis per member for the whole bracket keeps the determinant continuous.
        let bases: Vec<SolutionBasis> = self
            .members
            .iter()
            .map(|member| SolutionBasis::at(member.beta_l(0.5 * (lo + hi))))
            .collect();
        let sign = |omega: f64| self.boundary_determinant(omega, &bases).signum();
        let lo_sign = sign(lo);
        let hi_sign = sign(hi);
        if lo_sign == hi_sign || lo_sign == 0.0 || hi_sign == 0.0 {
            if self.boundary_determinant(hi, &bases) == 0.0 {
                return Ok(hi);
            }
            return Err(ExactError::RootSearch {
                detail: format!(
                    "the boundary determinant does not change sign on [{lo}, {hi}] rad/s, \
                     where the eigenvalue count steps by one"
                ),
            });
        }
        loop {
            let mid = lo + 0.5 * (hi - lo);
            if mid <= lo || mid >= hi {
                return Ok(0.5 * (lo + hi));
            }
            let mid_sign = sign(mid);
            if mid_sign == 0.0 {
                return Ok(mid);
            }
            if mid_sign == lo_sign {
                lo = mid;
            } else {
                hi = mid;
            }
        }
    }
}

/// The parameters of the continuous arm (everything of a spec that the exact solution
/// uses: no modes per link, no tip-load preset, no damping) at one joint angle.
#[derive(Clone, Debug, PartialEq)]
pub struct ContinuousArm {
    /// The two links, base to tip.
    pub links: [LinkSpec; 2],
    /// `J_h1`, `J_h2`, kg m².
    pub hub_inertia: [f64; 2],
    /// `M_h2`, kg.
    pub motor2_mass: f64,
    /// `M_p`, kg.
    pub payload_mass: f64,
    /// `J_p`, kg m².
    pub payload_inertia: f64,
    /// The fixed joint angle `θ2`, rad.
    pub theta2: f64,
}

impl ContinuousArm {
    /// The arm of `spec` at joint angle `theta2`.
    ///
    /// # Errors
    /// [`ExactError::Spec`] if the spec breaks a rule, [`ExactError::Invalid`] if `theta2`
    /// is not finite.
    pub fn new(spec: &Spec, theta2: f64) -> Result<ContinuousArm, ExactError> {
        spec.validate()?;
        if !theta2.is_finite() {
            return Err(invalid("theta2", "must be a finite angle in rad", theta2));
        }
        Ok(ContinuousArm {
            links: spec.links,
            hub_inertia: spec.hub.inertia,
            motor2_mass: spec.hub.motor2_mass,
            payload_mass: spec.payload.mass,
            payload_inertia: spec.payload.inertia,
            theta2,
        })
    }

    /// The arm as a [`BeamStructure`] for one hub condition (module doc, step 2).
    ///
    /// Coordinates, hubs free: `u = [w1'(0), w1(l1), w1'(l1), w2'(0), w2(l2), w2'(l2)]`;
    /// hubs clamped: `u = [w1(l1), w1'(l1), w2(l2), w2'(l2)]` with `w1'(0) = 0` and
    /// `w2'(0) = w1'(l1)`.
    ///
    /// # Errors
    /// [`ExactError::Invalid`] naming a parameter that is not finite or out of range.
    pub fn structure(&self, hubs: HubCondition) -> Result<BeamStructure, ExactError> {
        let (sin, cos) = self.theta2.sin_cos();
        // Where each physical quantity sits in u (None: held at zero).
        struct Layout {
            n: usize,
            hub_slope: Option<usize>,
            joint_deflection: usize,
            link1_tip_slope: usize,
            link2_base_slope: usize,
            tip_deflection: usize,
            tip_slope: usize,
        }
        let layout = match hubs {
            HubCondition::Free => Layout {
                n: 6,
                hub_slope: Some(0),
                joint_deflection: 1,
                link1_tip_slope: 2,
                link2_base_slope: 3,
                tip_deflection: 4,
                tip_slope: 5,
            },
            // θ1 held: w1'(0) = 0; θ2 held: w2'(0) = w1'(l1).
            HubCondition::Clamped => Layout {
                n: 4,
                hub_slope: None,
                joint_deflection: 0,
                link1_tip_slope: 1,
                link2_base_slope: 1,
                tip_deflection: 2,
                tip_slope: 3,
            },
        };
        let unit = |index: Option<usize>, factor: f64| -> Vec<f64> {
            let mut row = vec![0.0; layout.n];
            if let Some(i) = index {
                row[i] = factor;
            }
            row
        };
        let link1 = Member {
            link: self.links[0],
            ends: [
                unit(None, 1.0),
                unit(layout.hub_slope, 1.0),
                unit(Some(layout.joint_deflection), 1.0),
                unit(Some(layout.link1_tip_slope), 1.0),
            ],
        };
        // Link 2's base moves transversely to link 2 by cos θ2 · w1(l1).
        let link2 = Member {
            link: self.links[1],
            ends: [
                unit(Some(layout.joint_deflection), cos),
                unit(Some(layout.link2_base_slope), 1.0),
                unit(Some(layout.tip_deflection), 1.0),
                unit(Some(layout.tip_slope), 1.0),
            ],
        };
        let link2_mass = self.links[1].rho * self.links[1].length;
        let mut bodies = vec![
            // Motor 2 translates with link 1's tip.
            RigidBody {
                inertia: self.motor2_mass,
                motion: unit(Some(layout.joint_deflection), 1.0),
            },
            // Link 2 and the payload translate rigidly along link 2's axis by sin θ2 · w1(l1).
            RigidBody {
                inertia: link2_mass + self.payload_mass,
                motion: unit(Some(layout.joint_deflection), sin),
            },
            // Hub 2 turns with link 2's base (ω2).
            RigidBody {
                inertia: self.hub_inertia[1],
                motion: unit(Some(layout.link2_base_slope), 1.0),
            },
            RigidBody {
                inertia: self.payload_mass,
                motion: unit(Some(layout.tip_deflection), 1.0),
            },
            // The payload turns with link 2's tip (ω3).
            RigidBody {
                inertia: self.payload_inertia,
                motion: unit(Some(layout.tip_slope), 1.0),
            },
        ];
        if layout.hub_slope.is_some() {
            bodies.push(RigidBody {
                inertia: self.hub_inertia[0],
                motion: unit(layout.hub_slope, 1.0),
            });
        }
        BeamStructure::new(layout.n, vec![link1, link2], bodies)
    }

    /// The `count` lowest flexible natural frequencies, Hz, ascending, for one hub condition.
    ///
    /// # Errors
    /// As [`ContinuousArm::structure`] and [`BeamStructure::natural_frequencies`].
    pub fn frequencies_hz(&self, hubs: HubCondition, count: usize) -> Result<Vec<f64>, ExactError> {
        Ok(self
            .structure(hubs)?
            .natural_frequencies(count)?
            .into_iter()
            .map(|omega| omega / std::f64::consts::TAU)
            .collect())
    }
}

/// The exact flexible frequencies of one configuration, both hub conditions (the JSON of
/// `flexarm exact`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ExactFrequencies {
    /// Joint angle `θ2`, rad.
    pub theta2: f64,
    /// Payload mass `M_p`, kg.
    pub payload_kg: f64,
    /// Hubs free, flexible modes only (the two rigid zeros dropped), Hz, ascending.
    pub hubs_free_hz: Vec<f64>,
    /// Hubs clamped, Hz, ascending.
    pub hubs_clamped_hz: Vec<f64>,
}

/// The `count` lowest exact natural frequencies of `spec`'s arm at rest at joint angle
/// `theta2`, hubs free and hubs clamped.
///
/// # Errors
/// [`ExactError`] for an invalid spec, angle or count, or a failed search.
pub fn exact_frequencies(
    spec: &Spec,
    theta2: f64,
    count: usize,
) -> Result<ExactFrequencies, ExactError> {
    let arm = ContinuousArm::new(spec, theta2)?;
    Ok(ExactFrequencies {
        theta2,
        payload_kg: spec.payload.mass,
        hubs_free_hz: arm.frequencies_hz(HubCondition::Free, count)?,
        hubs_clamped_hz: arm.frequencies_hz(HubCondition::Clamped, count)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `[w, w', w'', w''']` of `w = a cos βx + b sin βx + c cosh βx + d sinh βx`.
    fn beam_solution(coefficients: [f64; 4], beta: f64, x: f64) -> [f64; 4] {
        let [a, b, c, d] = coefficients;
        let (sin, cos) = (beta * x).sin_cos();
        let (sinh, cosh) = ((beta * x).sinh(), (beta * x).cosh());
        let trig = [a * cos + b * sin, -a * sin + b * cos];
        let hyp = [c * cosh + d * sinh, c * sinh + d * cosh];
        [
            trig[0] + hyp[0],
            beta * (trig[1] + hyp[1]),
            beta * beta * (-trig[0] + hyp[0]),
            beta.powi(3) * (-trig[1] + hyp[1]),
        ]
    }

    /// Solves the 4 × 4 system `A c = r` (faer's LU with partial pivoting).
    fn solve4(a: [[f64; 4]; 4], r: [f64; 4]) -> [f64; 4] {
        use faer::prelude::Solve;
        let lu = Mat::from_fn(4, 4, |i, j| a[i][j]).partial_piv_lu();
        let x = lu.solve(Mat::from_fn(4, 1, |i, _| r[i]));
        std::array::from_fn(|i| x[(i, 0)])
    }

    #[test]
    fn member_stiffness_is_the_energy_of_the_exact_beam_solution() {
        // For the exact harmonic solution w with end values u = [w(0), l w'(0), w(l), l w'(l)],
        // ∫EI w''² − ω² ∫ρ w² = uᵀ K u (units EI/l³ with EI = ρ = l = 1, so β = σ), by an
        // independent route: the solution from its four coefficients and a quadrature of the
        // energy. σ below and above the series switch and past two poles.
        let rule = model_spec::GaussLegendre::new(12, 16);
        for sigma in [0.3, 0.99, 1.7, 4.0, 8.3, 12.5] {
            let (k, _) = member_dynamic_stiffness(sigma);
            let matrix = {
                let at0 = |j: usize| beam_solution(unit4(j), sigma, 0.0);
                let at1 = |j: usize| beam_solution(unit4(j), sigma, 1.0);
                // Row i: the end coordinate i of each unit coefficient vector (column j).
                let column: [[f64; 4]; 4] = std::array::from_fn(|j| {
                    let (start, end) = (at0(j), at1(j));
                    [start[0], start[1], end[0], end[1]]
                });
                std::array::from_fn(|i| std::array::from_fn(|j| column[j][i]))
            };
            for u in [
                [1.0, 0.0, 0.0, 0.0],
                [0.0, 1.0, 0.0, 0.0],
                [0.3, -0.7, 1.1, 0.4],
                [-0.2, 0.5, 0.9, -1.3],
            ] {
                let coefficients = solve4(matrix, u);
                let energy = rule.integrate(0.0, 1.0, |x| {
                    let w = beam_solution(coefficients, sigma, x);
                    w[2] * w[2] - sigma.powi(4) * w[0] * w[0]
                });
                let quadratic: f64 = (0..4)
                    .flat_map(|i| (0..4).map(move |j| (i, j)))
                    .map(|(i, j)| u[i] * k[i][j] * u[j])
                    .sum();
                let size = k.iter().flatten().fold(0.0_f64, |a, b| a.max(b.abs()));
                assert!(
                    (energy - quadratic).abs() <= 1e-9 * size,
                    "σ = {sigma}, u = {u:?}: energy {energy}, uᵀKu {quadratic}"
                );
            }
        }
    }

    fn unit4(j: usize) -> [f64; 4] {
        let mut e = [0.0; 4];
        e[j] = 1.0;
        e
    }

    #[test]
    fn boundary_matrices_and_dynamic_stiffness_are_the_same_member() {
        // For every solution, end forces = K(σ) · end coordinates: F = K E, in both bases
        // (each also on the other side of the switch, where it is still usable).
        for (sigma, basis) in [
            (0.02, SolutionBasis::KrylovDuncan),
            (0.7, SolutionBasis::KrylovDuncan),
            (1.3, SolutionBasis::KrylovDuncan),
            (0.8, SolutionBasis::SplitExponential),
            (2.2, SolutionBasis::SplitExponential),
            (9.6, SolutionBasis::SplitExponential),
            (16.5, SolutionBasis::SplitExponential),
        ] {
            let (k, _) = member_dynamic_stiffness(sigma);
            let (coordinates, forces) = member_boundary_matrices_in(sigma, basis);
            for a in 0..4 {
                for c in 0..4 {
                    let product: f64 = (0..4).map(|b| k[a][b] * coordinates[b][c]).sum();
                    // The product's own round-off is of order ε |K| |E|.
                    let size: f64 = (0..4).map(|b| (k[a][b] * coordinates[b][c]).abs()).sum();
                    assert!(
                        (product - forces[a][c]).abs() <= 1e-12 * size.max(1.0),
                        "σ = {sigma}, {basis:?}: (K E)[{a}][{c}] = {product}, F = {}",
                        forces[a][c]
                    );
                }
            }
        }
    }

    #[test]
    fn member_stiffness_tends_to_the_static_beam_stiffness_minus_the_consistent_mass() {
        // K(σ) = K_static − σ⁴ M_consistent + O(σ⁸), M_consistent = [[156, 22, 54, −13], …]/420.
        let consistent = [
            [156.0, 22.0, 54.0, -13.0],
            [22.0, 4.0, 13.0, -3.0],
            [54.0, 13.0, 156.0, -22.0],
            [-13.0, -3.0, -22.0, 4.0],
        ];
        let sigma: f64 = 0.05;
        let (k, j0) = member_dynamic_stiffness(sigma);
        assert_eq!(j0, 0);
        for i in 0..4 {
            for j in 0..4 {
                let expected =
                    STATIC_MEMBER_STIFFNESS[i][j] - sigma.powi(4) * consistent[i][j] / 420.0;
                assert!(
                    (k[i][j] - expected).abs() < 1e-11,
                    "K[{i}][{j}] = {}, expected {expected}",
                    k[i][j]
                );
            }
        }
    }
}
