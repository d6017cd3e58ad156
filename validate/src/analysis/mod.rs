//! Post-processing of simulated records for the paper's tables: step-response metrics
//! (Table II), power spectral densities and resonance peaks (Table III).

pub mod peaks;
pub mod spectrum;
pub mod step_metrics;
