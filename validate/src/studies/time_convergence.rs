//! The time response's convergence in the number of modes: one experiment (torque, duration)
//! run from rest at 1, 2, …, `N` modes per link for one spec (its tip-load preset, kinematics
//! and damping), each run's `θ1`, `θ2` and tip deflections compared with the finest run's
//! over windows `[0, T]`, and, given a geometrically exact reference record
//! (`validate/reference/`), with that too.
//!
//! A mode count runs on its generated module where one exists for the spec's kinematics, and
//! otherwise on the numeric reference model ([`with_numeric_arm!`](crate::with_numeric_arm)),
//! which covers every count at about a thousand times the cost per step. Each run takes the
//! record's sample step divided by the smallest whole number that brings it within
//! [`STABLE_STEP_MARGIN`] of the largest stable RK4 step of its own linearisation at rest
//! ([`max_stable_step`]), and is compared at the record's sample times; the runs are
//! independent and run in parallel (rayon).

use model_spec::{ModalModel, ModelError, Spec, SpecError, Torque};
use rayon::prelude::*;

use crate::linear::modal::ModalError;
use crate::model::generated::{
    BackendError, FORESHORTENED_MODES_PER_LINK, SUPPORTED_MODES_PER_LINK,
};
use crate::model::{Arm, Dynamics};
use crate::simulate::{max_stable_step, simulate, Outputs, SimulationError, SimulationOptions};
use crate::studies::reference::{ReferenceRun, WindowDistance};

/// The fraction of the largest stable RK4 step a run's step stays within: `h |λ| ≤ 0.7` for
/// the fastest eigenvalue `λ` of the linearisation at rest, where RK4 loses under 0.1 % of
/// that mode's amplitude per step (`|R(0.7 i)| = 0.9992`), so that the step's error stays
/// below the differences between mode counts.
pub const STABLE_STEP_MARGIN: f64 = 0.25;

/// Which implementation of the equations of motion a run used.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RunBackend {
    /// The generated closed form.
    Generated,
    /// The numeric energy-based reference model (no generated module for this count).
    Numeric,
}

/// One mode count's run and its distances.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TimeConvergenceRun {
    /// Modes per link.
    pub modes_per_link: usize,
    /// The implementation the run used.
    pub backend: RunBackend,
    /// Its RK4 step, s.
    pub step_s: f64,
    /// Its distance from the run with the most modes, per window (zero for that run).
    pub from_finest: Vec<WindowDistance>,
    /// Its distance from the reference record, per window, if one was given.
    pub from_reference: Option<Vec<WindowDistance>>,
}

/// The study: the settings and one row per mode count, fewest modes first.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TimeConvergenceStudy {
    /// The spec's name.
    pub spec: String,
    /// The tip-load preset of every run.
    pub tip_loads: String,
    /// Whether the kinematics are foreshortened.
    pub foreshortening: bool,
    /// Payload mass, kg.
    pub payload_kg: f64,
    /// The record's sample step, s.
    pub sample_step_s: f64,
    /// Length of every run, s.
    pub duration_s: f64,
    /// Window ends `T` of `[0, T]`, s.
    pub windows_s: Vec<f64>,
    /// One row per mode count, 1 to the finest.
    pub runs: Vec<TimeConvergenceRun>,
}

/// Why the study could not run.
#[derive(Debug, thiserror::Error)]
pub enum TimeConvergenceError {
    /// The finest mode count is outside `1..=MAX_MODES_PER_LINK`, or the spec does not take
    /// a mode count.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// The mode shapes of a count could not be built.
    #[error("{modes_per_link} modes per link: {source}")]
    Modes {
        /// The mode count.
        modes_per_link: usize,
        /// The cause.
        source: ModelError,
    },
    /// A backend could not be built for a count.
    #[error("{modes_per_link} modes per link: {source}")]
    Backend {
        /// The mode count.
        modes_per_link: usize,
        /// The cause.
        source: BackendError,
    },
    /// The linearisation at rest that sets a run's step failed.
    #[error("{modes_per_link} modes per link: the stable step: {source}")]
    StableStep {
        /// The mode count.
        modes_per_link: usize,
        /// The cause.
        source: ModalError,
    },
    /// A run failed.
    #[error("{modes_per_link} modes per link: {source}")]
    Simulation {
        /// The mode count.
        modes_per_link: usize,
        /// The cause.
        source: SimulationError,
    },
    /// No window, or one that is not a positive finite time.
    #[error("windows: expected positive finite times (s), got {0:?}")]
    Windows(Vec<f64>),
}

/// Whether a generated module exists for `spec`'s mode count and kinematics.
pub fn has_generated_module(spec: &Spec) -> bool {
    let modules: &[usize] = if spec.foreshortening {
        &FORESHORTENED_MODES_PER_LINK
    } else {
        &SUPPORTED_MODES_PER_LINK
    };
    crate::model::generated::two_link_modes(spec).is_ok_and(|n| modules.contains(&n))
}

/// The study for `spec` (its preset, kinematics, damping and payload) under `torque`, runs
/// of `duration` s from rest recorded at `sample_step` s, at 1 to `finest_modes` modes per
/// link, with the distances over `windows_s` from the finest run and from `reference`.
///
/// # Errors
/// [`TimeConvergenceError`] naming the mode count whose model or run failed.
pub fn time_convergence(
    spec: &Spec,
    torque: &Torque,
    sample_step: f64,
    duration: f64,
    finest_modes: usize,
    windows_s: &[f64],
    reference: Option<&ReferenceRun>,
) -> Result<TimeConvergenceStudy, TimeConvergenceError> {
    // 1. The settings: the finest count is a valid spec, the windows are times.
    spec.with_modes_per_link(finest_modes)?;
    if windows_s.is_empty() || windows_s.iter().any(|w| !(w.is_finite() && *w > 0.0)) {
        return Err(TimeConvergenceError::Windows(windows_s.to_vec()));
    }
    // 2. Every count's run, sampled at the record's times (in parallel).
    let records: Vec<(RunBackend, f64, ReferenceRun)> = (1..=finest_modes)
        .into_par_iter()
        .map(|modes| run_at(spec, modes, torque, sample_step, duration))
        .collect::<Result<_, _>>()?;
    // 3. Each run's distances from the finest and from the reference.
    let finest = &records.last().expect("at least one mode count").2;
    let runs = records
        .iter()
        .enumerate()
        .map(|(index, (backend, step_s, record))| TimeConvergenceRun {
            modes_per_link: index + 1,
            backend: *backend,
            step_s: *step_s,
            from_finest: finest.distance_to(record, windows_s),
            from_reference: reference.map(|reference| reference.distance_to(record, windows_s)),
        })
        .collect();
    Ok(TimeConvergenceStudy {
        spec: spec.name.clone(),
        tip_loads: spec.tip_loads.to_string(),
        foreshortening: spec.foreshortening,
        payload_kg: spec.payload.mass,
        sample_step_s: sample_step,
        duration_s: duration,
        windows_s: windows_s.to_vec(),
        runs,
    })
}

/// One mode count's run on its generated module or the numeric model, as a record at the
/// sample times, with the backend and the step it ran at.
fn run_at(
    spec: &Spec,
    modes_per_link: usize,
    torque: &Torque,
    sample_step: f64,
    duration: f64,
) -> Result<(RunBackend, f64, ReferenceRun), TimeConvergenceError> {
    let spec = spec.with_modes_per_link(modes_per_link)?;
    let model = ModalModel::new(&spec).map_err(|source| TimeConvergenceError::Modes {
        modes_per_link,
        source,
    })?;
    let backend_error = |source| TimeConvergenceError::Backend {
        modes_per_link,
        source,
    };
    if has_generated_module(&spec) {
        let record = crate::with_arm!(&model, _DOF, |arm| {
            record_run(&arm, &model, torque, sample_step, duration)
        })
        .map_err(backend_error)??;
        Ok((RunBackend::Generated, record.0, record.1))
    } else {
        let record = crate::with_numeric_arm!(&model, DOF, |arm| {
            record_run(&arm, &model, torque, sample_step, duration)
        })
        .map_err(backend_error)??;
        Ok((RunBackend::Numeric, record.0, record.1))
    }
}

/// The run of `arm` from rest at the step that divides `sample_step` within the stable
/// margin, recorded every `sample_step`.
fn record_run<const DOF: usize, B: Dynamics<DOF>>(
    arm: &Arm<B, DOF>,
    model: &ModalModel,
    torque: &Torque,
    sample_step: f64,
    duration: f64,
) -> Result<(f64, ReferenceRun), TimeConvergenceError> {
    let modes_per_link = model.modes_per_link();
    let limit = max_stable_step(arm)
        .map_err(|source| TimeConvergenceError::StableStep {
            modes_per_link,
            source,
        })?
        .max_step;
    let substeps = substeps_within(sample_step, STABLE_STEP_MARGIN * limit);
    let step = sample_step / substeps as f64;
    let options = SimulationOptions::new(step, duration).with_outputs(Outputs::State);
    let trajectory = simulate(arm, torque, [0.0; DOF], [0.0; DOF], &options).map_err(|source| {
        TimeConvergenceError::Simulation {
            modes_per_link,
            source,
        }
    })?;
    Ok((
        step,
        ReferenceRun::from_trajectory(model, &trajectory, substeps),
    ))
}

/// The smallest whole number `k ≥ 1` with `sample_step / k ≤ step_limit` (1 for an infinite
/// or non-positive limit, which does not bound the step).
fn substeps_within(sample_step: f64, step_limit: f64) -> usize {
    if !(step_limit.is_finite() && step_limit > 0.0) || sample_step <= step_limit {
        return 1;
    }
    (sample_step / step_limit).ceil() as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_takes_the_largest_step_that_divides_the_sample_step_within_the_limit() {
        assert_eq!(substeps_within(1e-3, 2e-3), 1);
        assert_eq!(substeps_within(1e-3, 1e-3), 1);
        assert_eq!(substeps_within(1e-3, 0.4e-3), 3);
        assert_eq!(substeps_within(1e-3, f64::INFINITY), 1);
    }

    #[test]
    fn the_generated_modules_are_found_for_each_kinematics() {
        let paper = Spec::paper();
        assert!(has_generated_module(&paper.with_modes_per_link(3).unwrap()));
        let foreshortened = paper.with_foreshortening(true);
        assert!(has_generated_module(
            &foreshortened.with_modes_per_link(2).unwrap()
        ));
        assert!(!has_generated_module(
            &foreshortened.with_modes_per_link(4).unwrap()
        ));
    }

    #[test]
    fn windows_that_are_not_positive_times_are_refused() {
        let error = time_convergence(
            &Spec::paper(),
            &model_spec::Experiment::paper().torque,
            1e-3,
            0.01,
            1,
            &[0.0],
            None,
        )
        .unwrap_err();
        assert!(matches!(error, TimeConvergenceError::Windows(_)), "{error}");
    }
}
