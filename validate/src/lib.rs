//! Validation, simulation and analysis of the two-link flexible arm model.
pub mod analysis;
pub mod backend;
pub mod dynamics;
pub mod linear;
pub mod modal;
pub mod numeric;
pub mod plots;
pub mod reproduce;
pub mod simulate;
pub mod torque;
