//! Post-processing of simulated records for the paper's tables: step-response metrics
//! (Table II), power spectral densities and resonance peaks (Table III), and the residual
//! vibration after the torques end.

pub mod peaks;
pub mod residual_vibration;
pub mod spectrum;
pub mod step_metrics;
