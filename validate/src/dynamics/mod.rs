//! Forward dynamics of eq. 27 (MODEL.md), `M(Q) Q̈ = B τ − h − G − D Q̇ − K Q` solved for
//! `Q̈`, and the fixed-size `M = L D Lᵀ` solve it uses. Both the simulation (every RK4 stage)
//! and the linearisation (the columns of `A` and `B`) build on this module, so its errors are
//! its own: [`DynamicsError`] names the quantity, the entry and the time, and each caller
//! says what it was doing when the dynamics failed.

pub mod forward;
pub mod solve;

pub use forward::{
    acceleration_from_terms, forward_dynamics, forward_dynamics_into, Accelerations,
};
pub use solve::{LdlFactor, NotPositiveDefinite};

/// Why eq. 27 could not be solved for `Q̈` at a state.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DynamicsError {
    /// `M(Q)` has no `L D Lᵀ` factor with positive pivots.
    #[error("mass matrix not positive definite at t = {time} s")]
    MassNotPositiveDefinite {
        /// Time of the evaluation, s.
        time: f64,
    },
    /// A NaN or infinity appeared in a term of eq. 27 or in `Q̈`.
    #[error("{quantity} is not finite at t = {time} s (entry {})", .index + 1)]
    NotFinite {
        /// Time of the evaluation, s.
        time: f64,
        /// `mass matrix`, `bias` or `acceleration`.
        quantity: &'static str,
        /// Entry index, from 0, row-major for the mass matrix (the message numbers entries
        /// from 1).
        index: usize,
    },
}
