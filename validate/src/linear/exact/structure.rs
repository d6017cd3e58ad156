//! A general planar structure of uniform beams and rigid bodies on junction coordinates: its
//! dynamic stiffness `D(ω) = Σ T_mᵀ K_m T_m − ω² Σ m a aᵀ`, the Wittrick–Williams count of its
//! natural frequencies below `ω`, and the bisection and refinement that find every root (see
//! the parent module's "Method").

use faer::{Mat, Side};
use model_spec::frequency::ScaledBeamFunctions;
use model_spec::LinkSpec;

use super::member::*;
use super::{invalid, ExactError, MAX_FREQUENCY_COUNT};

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
pub(super) const STATIC_MEMBER_STIFFNESS: [[f64; 4]; 4] = [
    [12.0, 6.0, -12.0, 6.0],
    [6.0, 4.0, -6.0, 2.0],
    [-12.0, -6.0, 12.0, -6.0],
    [6.0, 2.0, -6.0, 4.0],
];

/// A zero eigenvalue of the (diagonally scaled) static stiffness is one below this.
pub(super) const RIGID_EIGENVALUE_TOLERANCE: f64 = 1e-9;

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
