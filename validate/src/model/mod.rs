//! The interface every backend of the equations of motion implements (MODEL.md eq. 27):
//! `M(Q) Q̈ + f(θ, θ̇) + g(Q, Q̇) + D Q̇ + K Q = B τ`, plus energies and tip kinematics.
//!
//! `DOF` is the number of generalised coordinates, `2 + 2 n` for `n` modes per link, ordered
//! `Q = [θ1, θ2, q11, …, q1n, q21, …, q2n]`.
//!
//! Two backends implement it: [`generated`] (the closed form of the `generated` crate) and
//! [`numeric`] (the independent energy-based reference).

pub mod generated;
pub mod numeric;

/// The coordinate names `θ1, θ2, q11, …, q1n, q21, …, q2n` of `Q` for `modes_per_link`
/// modes per link, numbered from 1 as in the paper.
pub fn coordinate_names(modes_per_link: usize) -> Vec<String> {
    let mut names = vec!["θ1".to_string(), "θ2".to_string()];
    for link in 1..=2 {
        for mode in 1..=modes_per_link {
            names.push(format!("q{link}{mode}"));
        }
    }
    names
}

/// A backend of the closed-form model: the generated code or the numeric energy-based
/// reference. Constant matrices (`K`, `D`, `B`) are not here: they come from
/// [`ModelMatrices`], which both backends share.
pub trait Dynamics<const DOF: usize>: Sync {
    /// Mass matrix `M(Q)`, symmetric positive definite, SI units (kg, kg m, kg m²).
    fn mass_matrix(&self, q: &[f64; DOF]) -> [[f64; DOF]; DOF];
    /// The rigid terms and the coupling terms `(f, g)` of the bias `h = Ṁ Q̇ − ∂T/∂Q = f + g`:
    /// `f(θ, θ̇)` is `h` at `q = q̇ = 0` (rigid Coriolis and centrifugal), `g = h − f`.
    fn rigid_and_coupling_terms(&self, q: &[f64; DOF], qd: &[f64; DOF])
        -> ([f64; DOF], [f64; DOF]);
    /// `M(Q)` and the bias `h = f + g` together (backends may share work between them).
    fn mass_matrix_and_bias(
        &self,
        q: &[f64; DOF],
        qd: &[f64; DOF],
    ) -> ([[f64; DOF]; DOF], [f64; DOF]) {
        let (f, g) = self.rigid_and_coupling_terms(q, qd);
        let mut h = [0.0; DOF];
        for i in 0..DOF {
            h[i] = f[i] + g[i];
        }
        (self.mass_matrix(q), h)
    }
    /// Kinetic energy `T(Q, Q̇)`, J.
    fn kinetic_energy(&self, q: &[f64; DOF], qd: &[f64; DOF]) -> f64;
    /// Strain energy `U(q) = ½ qᵀ K q`, J.
    fn potential_energy(&self, q: &[f64; DOF]) -> f64;
    /// Inertial positions of the joint-2 origin `p_2` and of the tip `p_3`, m.
    fn tip_positions(&self, q: &[f64; DOF]) -> [[f64; 2]; 2];
    /// Inertial accelerations `p̈_2`, `p̈_3 = J Q̈ + J̇ Q̇`, m/s².
    fn tip_accelerations(&self, q: &[f64; DOF], qd: &[f64; DOF], qdd: &[f64; DOF])
        -> [[f64; 2]; 2];
    /// Unit normals `n_i = T_i e_y / |T_i e_y|` of link 1 and link 2 (MODEL.md, Table III).
    fn link_normals(&self, q: &[f64; DOF]) -> [[f64; 2]; 2];
}

/// The constant matrices of eq. 27, in the full `DOF × DOF` coordinates (rigid rows and columns
/// are zero in `stiffness` and `damping`).
#[derive(Clone, Debug, PartialEq)]
pub struct ModelMatrices<const DOF: usize> {
    /// `K`, N/m in the modal block.
    pub stiffness: [[f64; DOF]; DOF],
    /// `D`, N s/m in the modal block.
    pub damping: [[f64; DOF]; DOF],
    /// Gear ratios `G_1`, `G_2`: the generalised force is `[G_1 τ_1, G_2 τ_2, 0, …]`.
    pub gear_ratio: [f64; 2],
}

impl<const DOF: usize> ModelMatrices<DOF> {
    /// The generalised force of the motor torques `[τ_1, τ_2]` (N m),
    /// `B τ = [G_1 τ_1, G_2 τ_2, 0, …]` (eq. 27): each motor drives its own joint angle
    /// through its gear, and no torque acts on a modal coordinate directly.
    pub fn generalised_force(&self, torque: [f64; 2]) -> [f64; DOF] {
        let mut force = [0.0; DOF];
        for (joint, slot) in force.iter_mut().enumerate().take(2) {
            *slot = self.gear_ratio[joint] * torque[joint];
        }
        force
    }
}
