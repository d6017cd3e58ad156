//! Linear analysis of the arm: the linearised equations `M(Q₀) Q̈ + D Q̇ + K Q = 0` about a
//! fixed configuration and their modes ([`modal`]), the exact natural frequencies of the
//! continuous arm that they approximate ([`exact`]), the mode-count convergence study of the
//! one against the other ([`convergence`]), and the exact state-space linearisation
//! `δẋ = A δx + B δu`, `δy = C δx + D δu` at any operating point `(Q, Q̇, τ)`, with its
//! zero-order-hold discretisation ([`state_space`]), and the static equilibria under gravity
//! with the gravity stiffness about them ([`equilibrium`]).

pub mod convergence;
pub mod equilibrium;
pub mod exact;
pub mod modal;
pub mod state_space;
