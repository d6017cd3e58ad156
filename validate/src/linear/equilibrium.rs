//! Static equilibria under gravity (MODEL.md "Gravity"): at fixed joint angles `θ`, the modal
//! coordinates `q` at which the links' elastic forces balance gravity,
//! `r(q) = K_ff q + G_f(θ, q) = 0` (the modal rows of eq. 27 at rest; with foreshortening
//! `G_f` also holds the curvature force `∂U_κ/∂q`: the bias of eq. 27 at `Q̇ = 0`), solved by
//! Newton's method with the exact Jacobian `K_ff + ∂G_f/∂q` (the generated gravity stiffness,
//! read from [`Linearisable::acceleration_jacobian_terms`] at `Q̇ = 0`, `w = 0`). The joint rows then
//! give the motor torques that hold the arm there, `G_i τ_i = G_θi(Q*)` (the joint rows of
//! `K` are zero).
//!
//! About the equilibrium, with the holding torque held constant, the arm obeys
//! `M(Q*) δQ̈ + D δQ̇ + (K + K_g) δQ = 0` with the gravity stiffness `K_g = ∂G/∂Q` at `Q*`
//! ([`gravity_stiffness`], [`ModalSystem::about_equilibrium`]).

use nalgebra::{DMatrix, DVector};

use crate::linear::modal::ModalSystem;
use crate::model::{Arm, Linearisable};

/// Newton iterations before [`EquilibriumError::NoConvergence`]. The residual is nearly
/// affine in `q` (gravity is linear in the deflections but for the tip rotation `E_1`), so a
/// converging solve takes 3 to 5 steps.
pub const MAX_NEWTON_ITERATIONS: usize = 50;

/// Newton stops when a step changes no modal coordinate by more than this times
/// `1 m + |q|∞`.
pub const STEP_TOLERANCE: f64 = 1e-14;

/// Why no equilibrium was found.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EquilibriumError {
    /// The Newton matrix `K_ff + ∂G_f/∂q` is singular (or not finite) at an iterate.
    #[error(
        "the stiffness K + ∂G/∂q of the modal coordinates is singular at iteration {iteration} \
         (gravity overcomes the links' bending stiffness)"
    )]
    SingularStiffness {
        /// 1-based iteration.
        iteration: usize,
    },
    /// Newton did not settle.
    #[error(
        "Newton's method did not converge in {iterations} iterations (last step {step:e} m, \
         residual {residual:e} N)"
    )]
    NoConvergence {
        /// Iterations taken.
        iterations: usize,
        /// Largest change of a modal coordinate in the last step, m.
        step: f64,
        /// Largest modal force `|K q + G|` at the last iterate, N.
        residual: f64,
    },
}

/// A static equilibrium at fixed joint angles.
#[derive(Clone, Debug, PartialEq)]
pub struct StaticEquilibrium<const DOF: usize, const LINKS: usize = 2> {
    /// `Q* = [θ1, …, θn, q*]`.
    pub q: [f64; DOF],
    /// The motor torques `τ_i = G_θi(Q*) / G_i` that hold the joints at `θ` (gear ratio
    /// `G_i`), N m.
    pub holding_torque: [f64; LINKS],
    /// Largest modal force `|K_ff q + G_f|` left at `Q*`, N.
    pub residual: f64,
    /// Newton iterations taken.
    pub iterations: usize,
}

/// The gravity stiffness `K_g = ∂G/∂Q` at `q` (symmetrised: it is the Hessian of `U_g`):
/// the generated `∂(M w + h + G)/∂Q` at `Q̇ = 0`, `w = 0`, where `∂h/∂Q` vanishes (`h` is
/// quadratic in the rates).
pub fn gravity_stiffness<const DOF: usize, const LINKS: usize, B: Linearisable<DOF, LINKS>>(
    backend: &B,
    q: &[f64; DOF],
) -> [[f64; DOF]; DOF] {
    let rest = [0.0; DOF];
    let (by_q, _) = backend.acceleration_jacobian_terms(q, &rest, &rest);
    std::array::from_fn(|i| std::array::from_fn(|j| 0.5 * (by_q[i][j] + by_q[j][i])))
}

/// The forces of eq. 27 at rest besides `K Q`: the bias at `Q̇ = 0`, that is `G(Q)`, plus
/// the curvature force `∂U_κ/∂Q` with foreshortening (`h` vanishes with the rates).
fn static_forces<const DOF: usize, const LINKS: usize, B: Linearisable<DOF, LINKS>>(
    arm: &Arm<B, DOF, LINKS>,
    q: &[f64; DOF],
) -> [f64; DOF] {
    arm.dynamics.mass_matrix_and_bias(q, &[0.0; DOF]).1
}

/// The modal forces `K_ff q + G_f(Q)` and the Newton matrix `K_ff + K_g,ff` at `Q`.
fn residual_and_jacobian<const DOF: usize, const LINKS: usize, B: Linearisable<DOF, LINKS>>(
    arm: &Arm<B, DOF, LINKS>,
    q: &[f64; DOF],
) -> (DVector<f64>, DMatrix<f64>) {
    let n = DOF - LINKS;
    let gravity = static_forces(arm, q);
    let stiffness = gravity_stiffness(&arm.dynamics, q);
    let residual = DVector::from_fn(n, |i, _| {
        let row = LINKS + i;
        let elastic: f64 = (0..DOF)
            .map(|k| arm.matrices.stiffness()[row][k] * q[k])
            .sum();
        elastic + gravity[row]
    });
    let jacobian = DMatrix::from_fn(n, n, |i, j| {
        let (row, col) = (LINKS + i, LINKS + j);
        arm.matrices.stiffness()[row][col] + stiffness[row][col]
    });
    (residual, jacobian)
}

/// The static equilibrium at joint angles `theta` under the backend's gravity, by Newton's
/// method from the undeflected arm (`q = 0`, where it starts on the exact solution for
/// `g⃗ = 0`).
///
/// # Errors
/// [`EquilibriumError::SingularStiffness`] or [`EquilibriumError::NoConvergence`].
pub fn static_equilibrium<const DOF: usize, const LINKS: usize, B: Linearisable<DOF, LINKS>>(
    arm: &Arm<B, DOF, LINKS>,
    theta: [f64; LINKS],
) -> Result<StaticEquilibrium<DOF, LINKS>, EquilibriumError> {
    let mut q = [0.0; DOF];
    q[..LINKS].copy_from_slice(&theta);
    let largest = |v: &DVector<f64>| v.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
    let mut step_size = f64::INFINITY;
    for iteration in 1..=MAX_NEWTON_ITERATIONS {
        let (residual, jacobian) = residual_and_jacobian(arm, &q);
        let step = jacobian
            .lu()
            .solve(&residual)
            .filter(|step| step.iter().all(|v| v.is_finite()))
            .ok_or(EquilibriumError::SingularStiffness { iteration })?;
        for (i, delta) in step.iter().enumerate() {
            q[LINKS + i] -= delta;
        }
        step_size = largest(&step);
        let scale = 1.0 + q[LINKS..].iter().fold(0.0_f64, |a, b| a.max(b.abs()));
        if step_size <= STEP_TOLERANCE * scale {
            let (residual, _) = residual_and_jacobian(arm, &q);
            let gravity = static_forces(arm, &q);
            return Ok(StaticEquilibrium {
                q,
                holding_torque: std::array::from_fn(|i| gravity[i] / arm.matrices.gear_ratio[i]),
                residual: largest(&residual),
                iterations: iteration,
            });
        }
    }
    let (residual, _) = residual_and_jacobian(arm, &q);
    Err(EquilibriumError::NoConvergence {
        iterations: MAX_NEWTON_ITERATIONS,
        step: step_size,
        residual: largest(&residual),
    })
}

impl<const DOF: usize> ModalSystem<DOF> {
    /// The arm linearised about a static configuration `q` under gravity, the holding torque
    /// held constant: `M(q) δQ̈ + D δQ̇ + (K + K_g) δQ = 0` with the gravity stiffness
    /// `K_g = ∂G/∂Q` at `q`. Under gravity the hub angles have a stiffness of their own (the
    /// pendulum), so no coordinate is rigid (`rigid_coordinates = 0`: "hubs free" analyses
    /// every coordinate together, and its lowest modes are the pendulum's); set
    /// `rigid_coordinates` to the link count (the joint angles) for the hubs clamped. Without
    /// gravity `K_g = 0` and this is [`ModalSystem::of_arm`].
    pub fn about_equilibrium<const LINKS: usize, B: Linearisable<DOF, LINKS>>(
        arm: &Arm<B, DOF, LINKS>,
        q: &[f64; DOF],
    ) -> ModalSystem<DOF> {
        let mut model = ModalSystem::of_arm(arm, q);
        let gravity = gravity_stiffness(&arm.dynamics, q);
        for (row, gravity_row) in model.stiffness.iter_mut().zip(gravity) {
            for (k, g) in row.iter_mut().zip(gravity_row) {
                *k += g;
            }
        }
        let hubs_loaded = (0..LINKS).any(|r| {
            (0..DOF).any(|k| model.stiffness[r][k] != 0.0 || model.stiffness[k][r] != 0.0)
        });
        if hubs_loaded {
            model.rigid_coordinates = 0;
        }
        model
    }
}
