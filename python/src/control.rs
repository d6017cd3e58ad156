//! `flexarm.shaper` and `flexarm.run_experiment`: input shapers designed from the arm's
//! hubs-free modes, as `flexarm shape --json` prints them, and an experiment file run with
//! its `[shaper]`, `[controller]` and `[residual]` tables, as `flexarm simulate --json`
//! measures it (`validate::control`).

use std::path::PathBuf;

use model_spec::{
    CancelledModes, Experiment, ModalModel, ShaperKind, ShaperSpec, TipLoadPreset,
    DEFAULT_EI_TOLERANCE,
};
use numpy::PyArray1;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use validate::control::{design_shaper, ControlPlan};
use validate::simulate::SimulationOptions;

use crate::arm::Run;
use crate::convert::{array, json_to_py, value_error};
use crate::spec_of;

/// The spec of `spec` with the overrides, as `Model` applies them.
fn overridden_spec(
    spec: Option<&Bound<'_, PyAny>>,
    payload_kg: Option<f64>,
    modes_per_link: Option<usize>,
    tip_loads: Option<&str>,
) -> PyResult<model_spec::Spec> {
    let mut spec = spec_of(spec)?;
    if let Some(kg) = payload_kg {
        spec = spec.with_payload_mass(kg).map_err(value_error)?;
    }
    if let Some(n) = modes_per_link {
        spec = spec.with_modes_per_link(n).map_err(value_error)?;
    }
    if let Some(name) = tip_loads {
        spec = spec.with_tip_loads(TipLoadPreset::from_name(name).map_err(value_error)?);
    }
    Ok(spec)
}

/// An input shaper designed from the hubs-free modes of the arm at rest at ``θ2 = theta2``,
/// as ``flexarm shape --json`` prints it.
///
/// ``shaper(kind, spec=None, payload_kg=None, modes_per_link=None, tip_loads=None, cancel=2,
/// tolerance=None, theta2=0.0)``
///
/// - ``kind``: ``"zv"``, ``"zvd"`` or ``"ei"``;
/// - ``spec``, ``payload_kg``, ``modes_per_link``, ``tip_loads``: as for ``Model``;
/// - ``cancel``: the number of lowest hubs-free modes (an int), or a list of mode numbers
///   from 1 (``[1, 3]``); a multi-mode shaper is the convolution of one per mode;
/// - ``tolerance``: EI's residual vibration at the design frequency (default 0.05).
///
/// Returns a dict: ``shaper``, ``impulses`` (a list of dicts ``time_s``, ``amplitude``;
/// amplitudes sum to 1, times ascending from 0), ``modes`` (``frequency_hz``, the damped
/// frequency, and ``damping_ratio``), ``duration_s``.
#[pyfunction]
#[pyo3(signature = (kind, spec=None, payload_kg=None, modes_per_link=None, tip_loads=None, cancel=None, tolerance=None, theta2=0.0))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn shaper<'py>(
    py: Python<'py>,
    kind: &str,
    spec: Option<&Bound<'py, PyAny>>,
    payload_kg: Option<f64>,
    modes_per_link: Option<usize>,
    tip_loads: Option<&str>,
    cancel: Option<&Bound<'py, PyAny>>,
    tolerance: Option<f64>,
    theta2: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let kind = ShaperKind::from_name("kind", kind).map_err(value_error)?;
    if tolerance.is_some() && kind != ShaperKind::Ei {
        return Err(value_error(format!(
            "tolerance is used by kind \"ei\" only, not \"{kind}\""
        )));
    }
    let tolerance = tolerance.unwrap_or(DEFAULT_EI_TOLERANCE);
    model_spec::control::check_tolerance("tolerance", tolerance).map_err(value_error)?;
    if !theta2.is_finite() {
        return Err(value_error(format!(
            "theta2 must be a finite angle in rad, got {theta2}"
        )));
    }
    let cancel = match cancel {
        None => CancelledModes::Lowest(2),
        Some(value) => {
            if let Ok(count) = value.extract::<usize>() {
                CancelledModes::Lowest(count)
            } else if let Ok(numbers) = value.extract::<Vec<usize>>() {
                CancelledModes::Numbers(numbers)
            } else {
                return Err(PyTypeError::new_err(
                    "cancel: expected a number of lowest modes or a list of mode numbers from 1",
                ));
            }
        }
    };
    let spec = overridden_spec(spec, payload_kg, modes_per_link, tip_loads)?;
    let model = ModalModel::new(&spec).map_err(value_error)?;
    let shaper_spec = ShaperSpec {
        kind,
        cancel,
        design_payload_kg: None,
        tolerance,
    };
    let shaper = py
        .detach(|| design_shaper(&model, theta2, &shaper_spec, "cancel"))
        .map_err(value_error)?;
    json_to_py(py, &serde_json::to_value(&shaper).map_err(value_error)?)
}

/// An experiment file run from rest with its ``[shaper]``, ``[controller]`` and
/// ``[residual]`` tables, as ``flexarm simulate --experiment FILE --json`` runs and measures
/// it.
///
/// ``run_experiment(experiment, spec=None, payload_kg=None, modes_per_link=None,
/// tip_loads=None)``
///
/// - ``experiment``: the path of an experiment file (TOML);
/// - ``payload_kg``: the run's payload (default: the experiment's first);
/// - ``spec``, ``modes_per_link``, ``tip_loads``: as for ``Model``.
///
/// Returns a dict: ``run`` (the columns of ``Model.simulate``: ``t``, ``q``, ``qd``,
/// ``tau``, ``a``, ``energy``), and ``payload_kg``, ``metrics``, ``shaper``, ``lqr`` as
/// ``flexarm simulate --json`` prints them.
#[pyfunction]
#[pyo3(signature = (experiment, spec=None, payload_kg=None, modes_per_link=None, tip_loads=None))]
pub(crate) fn run_experiment<'py>(
    py: Python<'py>,
    experiment: PathBuf,
    spec: Option<&Bound<'py, PyAny>>,
    payload_kg: Option<f64>,
    modes_per_link: Option<usize>,
    tip_loads: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let experiment = Experiment::from_path(&experiment).map_err(value_error)?;
    let payload = payload_kg.unwrap_or(experiment.payloads_kg[0]);
    let spec = overridden_spec(spec, Some(payload), modes_per_link, tip_loads)?;
    let outcome = py.detach(|| -> Result<(Run, usize, serde_json::Value), String> {
        let model = ModalModel::new(&spec).map_err(|e| e.to_string())?;
        let options = SimulationOptions::of_experiment(&experiment);
        let plan =
            ControlPlan::new(&spec, &experiment, payload, options).map_err(|e| e.to_string())?;
        let (run, dof, metrics) = validate::with_arm!(&model, DOF, |arm| {
            plan.run(&arm, &model)
                .map(|run| (Run::from(run.trajectory), DOF, run.metrics))
        })
        .map_err(|e| e.to_string())?
        .map_err(|e| e.to_string())?;
        let report =
            serde_json::to_value(plan.report(payload, metrics)).map_err(|e| e.to_string())?;
        Ok((run, dof, report))
    });
    let (run, dof, report) = outcome.map_err(value_error)?;
    let samples = run.time.len();
    let columns = PyDict::new(py);
    columns.set_item("t", PyArray1::from_vec(py, run.time))?;
    columns.set_item("q", array(py, run.q, Some(samples), &[dof])?)?;
    columns.set_item("qd", array(py, run.qd, Some(samples), &[dof])?)?;
    columns.set_item("tau", array(py, run.torque, Some(samples), &[2])?)?;
    columns.set_item("a", array(py, run.tip_acceleration, Some(samples), &[2])?)?;
    columns.set_item("energy", PyArray1::from_vec(py, run.energy))?;
    let result = PyDict::new(py);
    result.set_item("run", columns)?;
    let report = json_to_py(py, &report)?;
    for key in ["payload_kg", "metrics", "shaper", "lqr"] {
        result.set_item(key, report.get_item(key)?)?;
    }
    Ok(result)
}
