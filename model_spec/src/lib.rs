//! Model specification of the planar flexible arm of one to four links (`docs/MODEL.md`): spec and
//! experiment files, clamped–mass mode shapes, and the constant modal integrals of the
//! closed-form model, supplied to the generated code through [`generated::ConstantSource`].
//!
//! - [`spec`]: the TOML spec (Table I by default) and the tip-load presets;
//! - [`experiment`]: the TOML experiment (torque input, RK4 step, payload sweep);
//! - [`torque`]: the motor-torque inputs `τ(t)` and their CSV records;
//! - [`control`]: an experiment's `[shaper]`, `[controller]` and `[residual]` tables;
//! - [`frequency`]: the frequency equation and a root search that cannot skip a root;
//! - [`modes`]: the normalised mode shapes, accurate for all six modes;
//! - [`quadrature`]: Gauss–Legendre rules;
//! - [`model`]: the modal constants and [`ModalModel`];
//! - [`foreshortening`]: the modal constants of the foreshortened kinematics.

#![warn(missing_docs)]

pub mod control;
pub mod experiment;
pub mod foreshortening;
pub mod frequency;
pub mod integrator;
pub mod model;
pub mod modes;
pub mod quadrature;
pub mod spec;
pub mod torque;

pub use control::{
    CancelledModes, ControlLaw, ControllerSpec, LqrWeights, Reference, ResidualWindow, ShaperKind,
    ShaperSpec, DEFAULT_EI_TOLERANCE,
};
pub use experiment::Experiment;
pub use foreshortening::ForeshorteningConstants;
pub use integrator::Integrator;
pub use model::{LinkConstants, ModalModel, ModelError};
pub use modes::{clamped_mass_modes, LinkModes, ModeError, ModeShape};
pub use quadrature::{gauss_legendre, GaussLegendre};
pub use spec::{
    DampingSpec, GravitySpec, HubSpec, LinkSpec, ModesPerLink, PayloadSpec, Spec, SpecError,
    TipLoad, TipLoadPreset, MAX_LINKS, MAX_MODES_PER_LINK,
};
pub use torque::{MotorTorque, Torque, TorqueError};
