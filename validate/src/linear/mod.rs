//! Linear analysis of the arm about a fixed configuration: the linearised equations
//! `M(Q₀) Q̈ + D Q̇ + K Q = 0` and their modes ([`modal`]), the exact natural frequencies of
//! the continuous arm that they approximate ([`exact`]), and the mode-count convergence
//! study of the one against the other ([`convergence`]).

pub mod convergence;
pub mod exact;
pub mod modal;
