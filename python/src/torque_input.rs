//! `Model.simulate`'s torque argument: an open-loop torque by name or as samples, or a Python
//! controller called at every step start.

use model_spec::{Experiment, Torque};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyString;
use validate::simulate::{SimulationError, SimulationOptions};

use crate::arm::Run;
use crate::convert::{common_rows, value_error, Batch, Layout};
use crate::Model;

impl Model {
    /// A run under a Python controller (see `simulate`).
    pub(crate) fn simulate_with_callable(
        &self,
        py: Python<'_>,
        callable: &Bound<'_, PyAny>,
        q0: &[f64],
        qd0: &[f64],
        options: &SimulationOptions,
    ) -> PyResult<Run> {
        let layout = Layout {
            name: "the torque callable's result",
            entries: &self.torques,
            modes_per_link: None,
        };
        // The controller's own exception, re-raised as it is once the run has stopped.
        let mut raised: Option<PyErr> = None;
        let mut feedback = |t: f64, q: &[f64], qd: &[f64]| -> Result<Vec<f64>, String> {
            let result = callable
                .call1((t, PyArray1::from_slice(py, q), PyArray1::from_slice(py, qd)))
                .map_err(|error| {
                    let message = error.to_string();
                    raised = Some(error);
                    message
                })?;
            // The message alone (not `ValueError: …`): it becomes part of the run's error.
            let message = |error: PyErr| error.value(py).to_string();
            let torque = Batch::read(&result, &layout).map_err(message)?;
            if common_rows(&[(layout.name, &torque)])
                .map_err(message)?
                .is_some()
            {
                return Err(format!(
                    "{}: expected shape ({},), got a batch",
                    layout.name,
                    self.torques.len()
                ));
            }
            Ok(torque.row(0).to_vec())
        };
        let run = self
            .arm
            .simulate_with_feedback(&mut feedback, q0, qd0, options);
        match (run, raised) {
            (Err(SimulationError::TorqueInput { .. }), Some(error)) => Err(error),
            (run, _) => run.map_err(value_error),
        }
    }
}

/// The open-loop torque named by `simulate`'s `torque` argument (`None` is `"paper"`) for the
/// motors named `torques`.
pub(crate) fn open_loop_torque(
    torque: Option<&Bound<'_, PyAny>>,
    step: f64,
    torques: &[String],
) -> PyResult<Torque> {
    let paper = || Ok(Experiment::paper().torque);
    let Some(torque) = torque else {
        return paper();
    };
    if let Ok(name) = torque.cast::<PyString>() {
        return match name.to_cow()?.as_ref() {
            "paper" => paper(),
            other => Err(value_error(format!(
                "torque: expected \"paper\", an array of shape (n, {motors}) or a callable \
                 (t, q, qd) -> ({motors},), got {other:?}",
                motors = torques.len()
            ))),
        };
    }
    let samples = Batch::read(
        torque,
        &Layout {
            name: "torque",
            entries: torques,
            modes_per_link: None,
        },
    )?;
    let Some(count) = common_rows(&[("torque", &samples)])? else {
        return Err(value_error(format!(
            "torque: expected samples of shape (n, {motors}), got one sample of shape \
             ({motors},)",
            motors = torques.len()
        )));
    };
    let times = (0..count).map(|k| k as f64 * step).collect();
    let values = (0..count).map(|k| samples.row(k).to_vec()).collect();
    Torque::from_samples(times, values).map_err(value_error)
}
