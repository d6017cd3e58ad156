//! `Model.simulate`'s torque argument: an open-loop torque by name or as samples, or a Python
//! controller called at every step start.

use model_spec::{Experiment, Torque};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyString;
use validate::simulate::{SimulationError, SimulationOptions};

use crate::arm::Run;
use crate::convert::{common_rows, value_error, Batch, Layout};
use crate::{Model, TORQUE_NAMES};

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
        let names = TORQUE_NAMES.map(String::from);
        let layout = Layout {
            name: "the torque callable's result",
            entries: &names,
            modes_per_link: None,
        };
        // The controller's own exception, re-raised as it is once the run has stopped.
        let mut raised: Option<PyErr> = None;
        let mut feedback = |t: f64, q: &[f64], qd: &[f64]| -> Result<[f64; 2], String> {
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
                return Err(format!("{}: expected shape (2,), got a batch", layout.name));
            }
            Ok([torque.row(0)[0], torque.row(0)[1]])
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

/// The open-loop torque named by `simulate`'s `torque` argument (`None` is `"paper"`).
pub(crate) fn open_loop_torque(torque: Option<&Bound<'_, PyAny>>, step: f64) -> PyResult<Torque> {
    let paper = || Ok(Experiment::paper().torque);
    let Some(torque) = torque else {
        return paper();
    };
    if let Ok(name) = torque.cast::<PyString>() {
        return match name.to_cow()?.as_ref() {
            "paper" => paper(),
            other => Err(value_error(format!(
                "torque: expected \"paper\", an array of shape (n, 2) or a callable \
                 (t, q, qd) -> (2,), got {other:?}"
            ))),
        };
    }
    let names = TORQUE_NAMES.map(String::from);
    let samples = Batch::read(
        torque,
        &Layout {
            name: "torque",
            entries: &names,
            modes_per_link: None,
        },
    )?;
    let Some(count) = common_rows(&[("torque", &samples)])? else {
        return Err(value_error(
            "torque: expected samples of shape (n, 2), got one pair of shape (2,)",
        ));
    };
    let times = (0..count).map(|k| k as f64 * step).collect();
    let values = (0..count).map(|k| samples.row(k)[..2].to_vec()).collect();
    Torque::from_samples(times, values).map_err(value_error)
}
