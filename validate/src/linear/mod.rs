//! Linear analysis of the arm: the linearised equations `M(Q₀) Q̈ + D Q̇ + K Q = 0` about a
//! fixed configuration and their modes ([`modal`]), the modes attributed to links for Table III
//! and `flexarm modal` ([`modal_report`]), the exact natural frequencies of the continuous arm
//! that they approximate ([`exact`]), the exact state-space linearisation
//! `δẋ = A δx + B δu`, `δy = C δx + D δu` at any operating point `(Q, Q̇, τ)`, with its
//! zero-order-hold discretisation ([`state_space`]), the static equilibria under gravity with
//! the gravity stiffness about them ([`equilibrium`]), and RK4's stability region for a set of
//! eigenvalues ([`rk4_region`]). Built on [`crate::model`] and [`crate::dynamics`] only.

pub mod equilibrium;
pub mod exact;
pub mod modal;
pub mod modal_report;
pub mod rk4_region;
pub mod state_space;
