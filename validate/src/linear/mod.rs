//! The arm linearised about rest: the exact natural frequencies of the continuous arm
//! ([`exact`]) and the mode-count convergence study of the assumed-modes model against them
//! ([`convergence`]).

pub mod convergence;
pub mod exact;
