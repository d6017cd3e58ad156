//! The interface every backend of the equations of motion implements (MODEL.md eq. 27, with
//! gravity): `M(Q) Q̈ + f(θ, θ̇) + g(Q, Q̇) + G(Q) + D Q̇ + K Q = B τ`, plus energies and tip
//! kinematics. The bias that forward dynamics reads ([`Dynamics::mass_matrix_and_bias`]) is
//! `h + G`, the velocity terms plus gravity (Featherstone's "bias force"), and with
//! foreshortening also the force of the quartic curvature strain `∂U_κ/∂Q` ([`curvature`]), so
//! every user of eq. 27 (simulation, forward dynamics, linearisation) sees gravity and the
//! nonlinear strain without a term of its own.
//!
//! `DOF` is the number of generalised coordinates, `2 + 2 n` for `n` modes per link, ordered
//! `Q = [θ1, θ2, q11, …, q1n, q21, …, q2n]`.
//!
//! Two backends implement it: [`generated`] (the closed form of the `generated` crate) and
//! [`numeric`] (the independent energy-based reference). The generated backends also
//! implement [`Linearisable`]: the exact first derivatives that the state-space
//! linearisation (`crate::linear::state_space`) needs.
//!
//! Shared by every user of eq. 27: the generalised force `B τ` ([`ModelMatrices::generalised_force`]) and
//! the net applied force `B τ − h − D Q̇ − K Q` ([`ModelMatrices::net_force`]), in any scalar
//! type (`f64`, or a dual number carrying derivatives).

use std::ops::{Add, Mul, Sub};

pub mod curvature;
pub mod generated;
pub mod linear_system;
pub mod lti;
pub mod numeric;

/// The coordinate names `θ1, θ2, q11, …, q1n, q21, …, q2n` of `Q` for `modes_per_link`
/// modes per link, numbered from 1 as in the paper.
pub fn coordinate_names(modes_per_link: usize) -> Vec<String> {
    chain_coordinate_names(2, modes_per_link)
}

/// The coordinate names `θ1 … θL, q11 … q1n, …, qL1 … qLn` of `Q` for a chain of `links`
/// links with `modes_per_link` modes each (decision 0017), numbered from 1.
pub fn chain_coordinate_names(links: usize, modes_per_link: usize) -> Vec<String> {
    let mut names: Vec<String> = (1..=links).map(|joint| format!("θ{joint}")).collect();
    for link in 1..=links {
        for mode in 1..=modes_per_link {
            names.push(format!("q{link}{mode}"));
        }
    }
    names
}

/// The largest tip deflection the model is meant for, as a fraction of the link's length. The
/// assumed-modes model linearises the tip rotation `E_i` and keeps each point's axial
/// coordinate (MODEL.md, "The arm": small deflections); beyond about a tenth of the length its
/// errors are no longer small, so results past this limit are refused or flagged.
pub const SMALL_DEFLECTION_LIMIT: f64 = 0.1;

/// The transverse tip deflections `v_i(l_i) = Σ_j φ_ij(l_i) q_ij` of both links of a
/// two-link arm at `Q`, m.
pub fn tip_deflections(model: &model_spec::ModalModel, q: &[f64]) -> [f64; 2] {
    std::array::from_fn(|link| tip_deflection(model, q, link))
}

/// The transverse tip deflection `v_i(l_i) = Σ_j φ_ij(l_i) q_ij` of link `link` (from 0) of
/// the model's chain at `Q = [θ1 … θL, q11 …]`, m.
pub fn tip_deflection(model: &model_spec::ModalModel, q: &[f64], link: usize) -> f64 {
    let modes = model.modes_per_link();
    let start = model.constants.len() + link * modes;
    model.constants[link]
        .phi_tip
        .iter()
        .zip(&q[start..start + modes])
        .map(|(phi, q)| phi * q)
        .sum()
}

/// A tip deflection beyond [`SMALL_DEFLECTION_LIMIT`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error(
    "link {}'s tip deflection of {deflection:.4} m is {:.0} % of its length {length} m, beyond the \
     model's small deflections (at most {:.0} % of the length): the model does not describe \
     this state",
    .link + 1,
    100.0 * deflection.abs() / length,
    100.0 * SMALL_DEFLECTION_LIMIT
)]
pub struct LargeDeflection {
    /// Link index, from 0 (the message numbers links from 1).
    pub link: usize,
    /// `v_i(l_i)`, m.
    pub deflection: f64,
    /// `l_i`, m.
    pub length: f64,
}

/// The first link whose tip deflection at `Q` exceeds [`SMALL_DEFLECTION_LIMIT`] of its
/// length, as an error.
pub fn check_small_deflections(
    model: &model_spec::ModalModel,
    q: &[f64],
) -> Result<(), LargeDeflection> {
    for link in 0..model.constants.len() {
        let deflection = tip_deflection(model, q, link);
        let length = model.spec.links[link].length;
        if deflection.abs() > SMALL_DEFLECTION_LIMIT * length {
            return Err(LargeDeflection {
                link,
                deflection,
                length,
            });
        }
    }
    Ok(())
}

/// Writes a 0-based index as the 1-based number a reader sees (links and modes are numbered
/// from 1 in the paper and in every output).
pub(crate) fn serialize_one_based<S: serde::Serializer>(
    index: &usize,
    serializer: S,
) -> Result<S::Ok, S::Error> {
    serializer.serialize_u64(*index as u64 + 1)
}

/// The name of coordinate `index` (from 0) of `Q` with `dof` coordinates, as
/// [`coordinate_names`] writes it.
pub fn coordinate_name(index: usize, dof: usize) -> String {
    let modes_per_link = dof.saturating_sub(2) / 2;
    match index {
        0 | 1 => format!("θ{}", index + 1),
        _ if modes_per_link == 0 => format!("Q{}", index + 1),
        _ => {
            let modal = index - 2;
            format!(
                "q{}{}",
                modal / modes_per_link + 1,
                modal % modes_per_link + 1
            )
        }
    }
}

/// A model of the arm ready to run: a backend of eq. 27 ([`Dynamics`]: the generated closed
/// form, the numeric reference, the LTI model about rest, or a test system) with the
/// constant matrices `K`, `D` and the gear ratios that go with it. Everything that runs or
/// analyses the arm (forward dynamics, simulation, linearisation, modal analysis) takes one.
#[derive(Clone, Debug)]
pub struct Arm<B, const DOF: usize, const LINKS: usize = 2> {
    /// `M`, the bias, energies and tip kinematics.
    pub dynamics: B,
    /// `K`, `D`, `B`.
    pub matrices: ModelMatrices<DOF, LINKS>,
}

impl<B, const DOF: usize, const LINKS: usize> Arm<B, DOF, LINKS> {
    /// The backend `dynamics` with its constant matrices.
    pub fn new(dynamics: B, matrices: ModelMatrices<DOF, LINKS>) -> Self {
        Arm { dynamics, matrices }
    }
}

/// A backend of the closed-form model: the generated code or the numeric energy-based
/// reference. Constant matrices (`K`, `D`, `B`) are not here: they come from
/// [`ModelMatrices`], which both backends share.
///
/// `LINKS` is the number of links `n` (decision 0017): one torque, one joint origin or tip
/// and one normal per link; two, the paper's arm, unless a chain names another.
pub trait Dynamics<const DOF: usize, const LINKS: usize = 2>: Sync {
    /// Mass matrix `M(Q)`, symmetric positive definite, SI units (kg, kg m, kg m²).
    fn mass_matrix(&self, q: &[f64; DOF]) -> [[f64; DOF]; DOF];
    /// The rigid terms and the coupling terms `(f, g)` of the bias `h = Ṁ Q̇ − ∂T/∂Q = f + g`:
    /// `f(θ, θ̇)` is `h` at `q = q̇ = 0` (rigid Coriolis and centrifugal), `g = h − f`.
    fn rigid_and_coupling_terms(&self, q: &[f64; DOF], qd: &[f64; DOF])
        -> ([f64; DOF], [f64; DOF]);
    /// The generalised gravity force `G(Q) = ∂U_g/∂Q` (MODEL.md "Gravity"), N m in the joint
    /// rows, N in the modal rows. The default is a horizontal arm, `G = 0`.
    fn gravity_terms(&self, _q: &[f64; DOF]) -> [f64; DOF] {
        [0.0; DOF]
    }
    /// [`Linearisable::acceleration_jacobian_terms`] where the backend has them in closed form
    /// (the generated backends), for the Newton iteration of the implicit integrators; `None`,
    /// the default, makes those difference `Q̈` instead.
    #[allow(
        clippy::type_complexity,
        reason = "the pair of Jacobians, as Linearisable's"
    )]
    fn closed_form_jacobian_terms(
        &self,
        _q: &[f64; DOF],
        _qd: &[f64; DOF],
        _w: &[f64; DOF],
    ) -> Option<([[f64; DOF]; DOF], [[f64; DOF]; DOF])> {
        None
    }
    /// `M(Q)` and the bias `h + G = f + g + G` together, the velocity terms and gravity
    /// (backends may share work between them).
    fn mass_matrix_and_bias(
        &self,
        q: &[f64; DOF],
        qd: &[f64; DOF],
    ) -> ([[f64; DOF]; DOF], [f64; DOF]) {
        let (f, g) = self.rigid_and_coupling_terms(q, qd);
        let gravity = self.gravity_terms(q);
        let mut h = [0.0; DOF];
        for i in 0..DOF {
            h[i] = f[i] + g[i] + gravity[i];
        }
        (self.mass_matrix(q), h)
    }
    /// [`Dynamics::mass_matrix_and_bias`] written into the caller's `mass` and `bias`, every
    /// entry overwritten: what each RK4 stage evaluates, so a backend that writes in place
    /// (the generated ones) saves copying `M` and `h` out through return values.
    #[inline]
    fn mass_matrix_and_bias_into(
        &self,
        q: &[f64; DOF],
        qd: &[f64; DOF],
        mass: &mut [[f64; DOF]; DOF],
        bias: &mut [f64; DOF],
    ) {
        (*mass, *bias) = self.mass_matrix_and_bias(q, qd);
    }
    /// Kinetic energy `T(Q, Q̇)`, J.
    fn kinetic_energy(&self, q: &[f64; DOF], qd: &[f64; DOF]) -> f64;
    /// Potential energy `U = U_e + U_g`: the strain energy `½ qᵀ K q` (plus the quartic
    /// curvature strain `U_κ` with foreshortening) plus the gravity potential `U_g(Q)` (zero
    /// for a horizontal arm), J.
    fn potential_energy(&self, q: &[f64; DOF]) -> f64;
    /// Inertial positions of each link's end, m: the joint origins `p_2 … p_n` and the tip
    /// `p_{n+1}` (two links: `p_2`, `p_3`).
    fn tip_positions(&self, q: &[f64; DOF]) -> [[f64; 2]; LINKS];
    /// Inertial accelerations `p̈_{i+1} = J Q̈ + J̇ Q̇` of the points of
    /// [`Dynamics::tip_positions`], m/s².
    fn tip_accelerations(
        &self,
        q: &[f64; DOF],
        qd: &[f64; DOF],
        qdd: &[f64; DOF],
    ) -> [[f64; 2]; LINKS];
    /// Unit normals `n_i = T_i e_y / |T_i e_y|` of each link (MODEL.md, Table III).
    fn link_normals(&self, q: &[f64; DOF]) -> [[f64; 2]; LINKS];
    /// What a run records per sample besides the state, at `(Q, Q̇)` with accelerations
    /// `Q̈` solved with the mass matrix `mass = M(Q)`: the values of
    /// [`Dynamics::tip_accelerations`] and [`Dynamics::link_normals`], and `T + U` with
    /// `T = ½ Q̇ᵀ M Q̇` ([`half_quadratic_form`], which reuses the `M` the sample's
    /// accelerations were solved with instead of evaluating `T` again). A backend may share
    /// the trigonometry of the angles between the outputs.
    fn sample_outputs(
        &self,
        q: &[f64; DOF],
        qd: &[f64; DOF],
        qdd: &[f64; DOF],
        mass: &[[f64; DOF]; DOF],
    ) -> SampleOutputs<LINKS> {
        SampleOutputs {
            tip_accelerations: self.tip_accelerations(q, qd, qdd),
            link_normals: self.link_normals(q),
            energy: half_quadratic_form(mass, qd) + self.potential_energy(q),
        }
    }
}

/// `½ xᵀ A x`: the kinetic energy `T = ½ Q̇ᵀ M(Q) Q̇`, the strain energy `½ qᵀ K q`. The
/// kinetic energy of the arm (eqs. 6–13) is a quadratic form in `Q̇` with no linear or
/// constant part (the base does not move) and `M` is its Hessian (eq. 27), so with `M` this
/// is `T` up to rounding; [`Dynamics::kinetic_energy`] is the route that evaluates `T`
/// itself. Each row `x_i Σ_j A_ij x_j` is its own chain and the rows are summed pairwise,
/// so that the dependent additions stay short.
#[inline]
pub fn half_quadratic_form<const DOF: usize>(matrix: &[[f64; DOF]; DOF], x: &[f64; DOF]) -> f64 {
    let mut rows: [f64; DOF] = std::array::from_fn(|i| {
        let mut row = 0.0;
        for j in 0..DOF {
            row += matrix[i][j] * x[j];
        }
        row * x[i]
    });
    let mut width = DOF;
    while width > 1 {
        let half = width.div_ceil(2);
        for i in 0..width / 2 {
            rows[i] += rows[i + half];
        }
        width = half;
    }
    0.5 * rows.first().copied().unwrap_or(0.0)
}

/// The per-sample outputs of [`Dynamics::sample_outputs`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampleOutputs<const LINKS: usize = 2> {
    /// `p̈_2 … p̈_{n+1}`, m/s².
    pub tip_accelerations: [[f64; 2]; LINKS],
    /// `n_1 … n_n`.
    pub link_normals: [[f64; 2]; LINKS],
    /// Total energy `T + U`, J.
    pub energy: f64,
}

/// The constant matrices of eq. 27, in the full `DOF × DOF` coordinates. `K` and `D` act on
/// the modal coordinates only (their rows and columns of the joint angles are zero), and
/// `ModelMatrices` records from its construction how many leading coordinates carry neither,
/// so that [`ModelMatrices::net_force`] skips those rows and columns. `K` and `D` are
/// therefore read-only ([`ModelMatrices::stiffness`], [`ModelMatrices::damping`]): a new pair
/// is a new `ModelMatrices` ([`ModelMatrices::new`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ModelMatrices<const DOF: usize, const LINKS: usize = 2> {
    /// `K`, N/m in the modal block.
    stiffness: [[f64; DOF]; DOF],
    /// `D`, N s/m in the modal block.
    damping: [[f64; DOF]; DOF],
    /// Gear ratios `G_1 … G_n`: the generalised force is `[G_1 τ_1, …, G_n τ_n, 0, …]`.
    pub gear_ratio: [f64; LINKS],
    /// The number of leading coordinates whose rows and columns of `K` and `D` are all zero
    /// (`n` for the arm: the joint angles).
    free_coordinates: usize,
}

impl<const DOF: usize, const LINKS: usize> ModelMatrices<DOF, LINKS> {
    /// `K`, `D` and the gear ratios, with the leading coordinates that neither `K` nor `D`
    /// touches found from their entries (exact zeros).
    pub fn new(
        stiffness: [[f64; DOF]; DOF],
        damping: [[f64; DOF]; DOF],
        gear_ratio: [f64; LINKS],
    ) -> Self {
        let untouched = |k: usize| {
            (0..DOF).all(|j| {
                [
                    stiffness[k][j],
                    stiffness[j][k],
                    damping[k][j],
                    damping[j][k],
                ]
                .iter()
                .all(|&v| v == 0.0)
            })
        };
        let free_coordinates = (0..DOF).take_while(|&k| untouched(k)).count();
        ModelMatrices {
            stiffness,
            damping,
            gear_ratio,
            free_coordinates,
        }
    }

    /// `K`, indexed `[row][column]`.
    pub fn stiffness(&self) -> &[[f64; DOF]; DOF] {
        &self.stiffness
    }

    /// `D`, indexed `[row][column]`.
    pub fn damping(&self) -> &[[f64; DOF]; DOF] {
        &self.damping
    }

    /// The generalised force of the motor torques `[τ_1, …, τ_n]` (N m),
    /// `B τ = [G_1 τ_1, …, G_n τ_n, 0, …]` (eq. 27), in any scalar type `S`: each motor drives
    /// its own joint angle through its gear, and no torque acts on a modal coordinate
    /// directly. The one place where the motor torques enter the equations of motion.
    pub fn generalised_force<S>(&self, torque: [S; LINKS]) -> [S; DOF]
    where
        S: Copy + From<f64> + Mul<f64, Output = S>,
    {
        std::array::from_fn(|k| {
            if k < LINKS {
                torque[k] * self.gear_ratio[k]
            } else {
                S::from(0.0)
            }
        })
    }

    /// The net applied force `B τ − h − D Q̇ − K Q` of eq. 27 (so that `M Q̈` equals it), in
    /// any scalar type `S`, from the generalised force `force = B τ` and the bias `h` (with
    /// gravity: `h + G`, as [`Dynamics::mass_matrix_and_bias`] returns it).
    pub fn net_force<S>(
        &self,
        q: &[S; DOF],
        qd: &[S; DOF],
        force: &[S; DOF],
        bias: &[S; DOF],
    ) -> [S; DOF]
    where
        S: Copy + Add<Output = S> + Sub<Output = S> + Mul<f64, Output = S>,
    {
        // Rows and columns of the free coordinates hold exact zeros of `K` and `D`: skipping
        // them saves more than half the products for the arm (36 → 16 entries with 2 modes
        // per link). The arm's 2 is passed as a constant, so that the loops unroll.
        match self.free_coordinates {
            2 => self.net_force_after(2, (q, qd), force, bias),
            first => self.net_force_after(first, (q, qd), force, bias),
        }
    }

    /// [`ModelMatrices::net_force`] with `K`, `D` read from row and column `first` on.
    #[inline(always)]
    fn net_force_after<S>(
        &self,
        first: usize,
        (q, qd): (&[S; DOF], &[S; DOF]),
        force: &[S; DOF],
        bias: &[S; DOF],
    ) -> [S; DOF]
    where
        S: Copy + Add<Output = S> + Sub<Output = S> + Mul<f64, Output = S>,
    {
        std::array::from_fn(|i| {
            let mut value = force[i] - bias[i];
            if i >= first {
                for j in first..DOF {
                    value = value - (qd[j] * self.damping[i][j] + q[j] * self.stiffness[i][j]);
                }
            }
            value
        })
    }
}

/// The exact first derivatives of the equations of motion and of the tip kinematics, for the
/// linearisation of `crate::linear::state_space`. The generated backends supply them in closed
/// form: codegen differentiates `M w + h` symbolically; the small tip kinematics are
/// differentiated by forward-mode AD through the modules' scalar-generic functions.
pub trait Linearisable<const DOF: usize, const LINKS: usize = 2>: Dynamics<DOF, LINKS> {
    /// `(∂(M(Q) w + h + G + ∂U_κ/∂Q)/∂Q, ∂h/∂Q̇)` at `(Q, Q̇)`, indexed `[row][k]`: with
    /// `w = Q̈` the Jacobians of eq. 27 less the constant `K Q` and `D Q̇`; at `Q̇ = 0`, `w = 0`
    /// the first is the gravity stiffness `∂G/∂Q` plus the curvature stiffness (zero at
    /// `q = 0`).
    fn acceleration_jacobian_terms(
        &self,
        q: &[f64; DOF],
        qd: &[f64; DOF],
        w: &[f64; DOF],
    ) -> ([[f64; DOF]; DOF], [[f64; DOF]; DOF]);
    /// `J_i = ∂p_i/∂Q` of the points of [`Dynamics::tip_positions`] (`p_2`, `p_3` for two
    /// links): `[point][axis][k]`, m/rad or m/m.
    fn tip_jacobians(&self, q: &[f64; DOF]) -> [[[f64; DOF]; 2]; LINKS];
    /// The transverse end-point accelerations `a_i = n_iᵀ (J_i w + J̇_i Q̇)` (`n_i` the unit
    /// normal of link `i`, `p_{i+1}` its end) and their partial derivatives, with `w` (the
    /// accelerations `Q̈`) held as an independent argument.
    fn transverse_acceleration_jacobians(
        &self,
        q: &[f64; DOF],
        qd: &[f64; DOF],
        w: &[f64; DOF],
    ) -> [TransverseAccelerationJacobian<DOF>; LINKS];
}

/// A transverse end-point acceleration `a(Q, Q̇, w) = nᵀ(J w + J̇ Q̇)` and its partial
/// derivatives (see [`Linearisable::transverse_acceleration_jacobians`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TransverseAccelerationJacobian<const DOF: usize> {
    /// `a`, m/s².
    pub value: f64,
    /// `∂a/∂Q` at fixed `Q̇`, `w`.
    pub by_q: [f64; DOF],
    /// `∂a/∂Q̇` at fixed `Q`, `w`.
    pub by_qd: [f64; DOF],
    /// `∂a/∂w = nᵀ J`.
    pub by_qdd: [f64; DOF],
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `B τ − h − D Q̇ − K Q` with every product, as the definition reads.
    fn dense_net_force<const DOF: usize>(
        matrices: &ModelMatrices<DOF>,
        (q, qd): (&[f64; DOF], &[f64; DOF]),
        force: &[f64; DOF],
        bias: &[f64; DOF],
    ) -> [f64; DOF] {
        std::array::from_fn(|i| {
            let mut value = force[i] - bias[i];
            for j in 0..DOF {
                value -= qd[j] * matrices.damping()[i][j] + q[j] * matrices.stiffness()[i][j];
            }
            value
        })
    }

    #[test]
    fn net_force_skips_only_the_coordinates_that_k_and_d_leave_untouched() {
        let mut stiffness = [[0.0; 4]; 4];
        let mut damping = [[0.0; 4]; 4];
        stiffness[2][2] = 40.0;
        stiffness[2][3] = -3.0;
        stiffness[3][2] = -3.0;
        stiffness[3][3] = 90.0;
        damping[3][3] = 0.4;
        let arm = ModelMatrices::new(stiffness, damping, [1.0, 1.0]);
        assert_eq!(arm.free_coordinates, 2);
        // A hub with one mode on coordinate 2 (index 1), and a matrix touching coordinate 1.
        let hub_and_mode = ModelMatrices::new([[0.0, 0.0], [0.0, 5.0]], [[0.0; 2]; 2], [1.0; 2]);
        assert_eq!(hub_and_mode.free_coordinates, 1);
        stiffness[0][3] = 1e-300;
        let coupled = ModelMatrices::new(stiffness, damping, [1.0, 1.0]);
        assert_eq!(coupled.free_coordinates, 0);
        let (q, qd) = ([0.3, -1.2, 0.01, -0.02], [2.0, -0.5, 0.3, 0.7]);
        let (force, bias) = ([0.2, -0.1, 0.0, 0.0], [0.05, 0.01, -0.3, 0.2]);
        for matrices in [&arm, &coupled] {
            let structured = matrices.net_force(&q, &qd, &force, &bias);
            let dense = dense_net_force(matrices, (&q, &qd), &force, &bias);
            for i in 0..4 {
                assert_eq!(structured[i].to_bits(), dense[i].to_bits(), "entry {i}");
            }
        }
    }
}
