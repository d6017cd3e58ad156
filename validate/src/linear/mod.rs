//! Linear analysis of the arm about a fixed configuration: the linearised equations
//! `M(Q₀) Q̈ + D Q̇ + K Q = 0` and their modes ([`modal`]).

pub mod modal;
