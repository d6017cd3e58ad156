//! Validation, simulation and analysis of the two-link flexible arm model.
pub mod backend;
pub mod dynamics;
pub mod modal;
pub mod numeric;
pub mod torque;
pub mod analysis;
pub mod simulate;
