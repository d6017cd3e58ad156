//! The largest stable RK4 step for the arm linearised at rest, which a run checks its step
//! against before it starts (the region itself: `crate::linear::rk4_region`).

use crate::linear::modal::{ModalError, ModalSystem};
use crate::linear::rk4_region::{stability_limit_of, StabilityLimit};
use crate::model::{Arm, Dynamics};

/// RK4 stability limit for the arm linearised at rest at `Q = 0`: the state matrix
/// `[[0, I], [−M⁻¹K, −M⁻¹D]]` with `M = M(0)` (the bias is quadratic in `Q̇` and drops
/// out). Away from `Q = 0`, `M(Q)` and hence the eigenvalues change somewhat, so a step
/// close to the limit may still misbehave; the divergence check catches that.
pub fn max_stable_step<const DOF: usize, const LINKS: usize, B: Dynamics<DOF, LINKS>>(
    arm: &Arm<B, DOF, LINKS>,
) -> Result<StabilityLimit, ModalError> {
    let linearised = ModalSystem::of_arm(arm, &[0.0; DOF]);
    let eigenvalues = linearised.state_matrix_eigenvalues()?;
    Ok(stability_limit_of(&eigenvalues))
}
