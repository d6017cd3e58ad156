//! Validation, simulation and analysis of the two-link flexible arm model. The modules follow
//! the data flow, each using only those before it:
//!
//! 1. [`model`]: the backends of eq. 27 (generated closed form, numeric reference, the LTI
//!    model about rest) and [`model::Arm`], a backend with its constant matrices;
//! 2. [`dynamics`]: eq. 27 solved for `Q̈` (forward dynamics, the `L D Lᵀ` solve);
//! 3. [`linear`]: the arm linearised about a configuration or an operating point: modes, the
//!    exact continuous arm, the state space, equilibria, RK4's stability region;
//! 4. [`simulate`]: runs in time (RK4) under a torque input;
//! 5. [`analysis`]: signal analysis of the runs (step metrics, spectra, peaks);
//! 6. [`control`]: input shaping and joint feedback (PD, LQR) designed from the linear layer
//!    and run by the simulation, the residual vibration they leave, and their robustness to
//!    the payload;
//! 7. [`paper`]: the paper's experiment, its tables, report and figures;
//! 8. [`studies`]: the mode-count convergence study and the paper-variant study, which combine
//!    the layers above;
//! 9. [`sweep`]: what a sweep keeps of each run (final state, step metrics, residual
//!    vibration).
//!
//! [`fmi`] describes the arm as an FMI 2.0 FMU (variables, `modelDescription.xml`, the archive)
//! for the `flexarm fmu` command and the `fmu` crate's shared library.
//!
//! [`figures`] is the plot style and the drawings (charts, the deflected arm, animations) that
//! `paper`, `studies`, `control` and the `flexarm` command use.
pub mod analysis;
pub mod control;
pub mod dynamics;
pub mod figures;
pub mod fmi;
pub mod linear;
pub mod model;
pub mod paper;
pub mod simulate;
pub mod studies;
pub mod sweep;
