//! Validation, simulation and analysis of the two-link flexible arm model. The modules follow
//! the data flow: [`model`] (the backends of eq. 27: generated closed form and numeric
//! reference) → [`simulate`] (RK4 forward dynamics under a torque input) and [`linear`]
//! (linearised modal analysis) → [`analysis`] (signal analysis of the runs) → [`paper`] (the
//! paper's experiment, its report and figures); [`figures`] is the plot style and the
//! drawings (charts, the deflected arm, animations) that `paper` and the `flexarm` command use.
pub mod analysis;
pub mod figures;
pub mod linear;
pub mod model;
pub mod paper;
pub mod simulate;
