//! `flexarm.simulate_many`: many open-loop runs, each a dict of `Model`'s and `simulate`'s
//! arguments, on rayon's threads with the GIL released, through
//! `validate::simulate::simulate_batch_with`.
//!
//! The steps: read every run's dict under the GIL (a malformed call raises at once; a bad
//! value becomes that run's error); then, without the GIL and in the pool, build one modal
//! model per distinct spec, group the runs by structure (links, modes and kinematics: a
//! generated module, or the numeric model of a chain), run each group as one batch, each run
//! reduced to what the caller keeps on the thread that ran it (the whole record or
//! `validate::sweep::RunMetrics`); last, under the GIL again, the results as Python objects
//! in the order of the runs. Every run is computed by the code of a lone `Model.simulate`,
//! so its result has the same bits whatever the thread count.

use std::collections::{BTreeMap, HashMap};

use model_spec::{ModalModel, Spec, Torque};
use numpy::PyArray1;
use pyo3::create_exception;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rayon::prelude::*;
use validate::model::generated::MODEL_LINKS;
use validate::model::numeric::NumericModel;
use validate::model::{chain_coordinate_names, Arm, Dynamics};
use validate::paper::StepSummary;
use validate::simulate::{simulate_batch_with, BatchRun, SimulationOptions};
use validate::sweep::RunMetrics;

use crate::arm::Run;
use crate::convert::value_error;
use crate::torque_input::open_loop_torque;
use crate::{
    add_stats, integrator_options, modes_of, run_dict, single_state, spec_of, spec_with_overrides,
};

create_exception!(
    flexarm,
    RunError,
    PyValueError,
    "A run of ``simulate_many`` that failed: its message names the run (from 1) and the \
     cause, ``index`` is its position in ``runs`` (from 0)."
);

/// The keys of a run: `Model`'s arguments, then `Model.simulate`'s.
const RUN_KEYS: [&str; 13] = [
    "spec",
    "payload_kg",
    "modes_per_link",
    "tip_loads",
    "foreshortening",
    "duration",
    "step",
    "torque",
    "q0",
    "qd0",
    "integrator",
    "rtol",
    "atol",
];

/// What `simulate_many` returns of each run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Keep {
    /// The dict of `Model.simulate`.
    Full,
    /// `RunMetrics`.
    Metrics,
}

/// One run's arguments, read and checked.
struct Request {
    /// The spec with the run's overrides.
    spec: Spec,
    torque: Torque,
    q0: Vec<f64>,
    qd0: Vec<f64>,
    options: SimulationOptions,
}

/// What a finished run leaves.
enum Outcome {
    Full(Run),
    Metrics(RunMetrics),
}

/// Runs many open-loop simulations at once on the local cores, each exactly as
/// ``Model(...).simulate(...)`` runs it.
///
/// ``simulate_many(runs, outputs="full", threads=None)``
///
/// - ``runs``: an iterable of dicts, each holding any of ``Model``'s arguments (``spec``,
///   ``payload_kg``, ``modes_per_link``, ``tip_loads``, ``foreshortening``) and of
///   ``Model.simulate``'s (``duration``, ``step``, ``torque`` as ``"paper"`` or an array of
///   shape ``(n, 2)``, ``q0``, ``qd0``, ``integrator``, ``rtol``, ``atol``); a missing key or
///   ``None`` takes the default. A torque callable needs the GIL at every step: run it with
///   ``Model.simulate``. A chain of one, three or four links runs on the numeric reference
///   model, with one torque column per motor, ``(n, L)``, and one entry per joint and link in
///   the metrics below, shape ``(L,)``.
/// - ``outputs``: ``"full"`` for the dict ``Model.simulate`` returns (with ``stats`` for an
///   adaptive integrator), ``"metrics"`` for the
///   numbers a sweep keeps (the run's record is dropped as soon as they are computed):
///   ``t_final`` (s), ``q_final`` and ``qd_final`` (shape ``(dof,)``); Table II's metrics of
///   ``θ1`` and ``θ2`` as arrays of shape ``(2,)``, ``final_angle_rad``, ``rise_time_s``,
///   ``settling_time_s``, ``overshoot_percent``, ``peak_angle_rad``, ``peak_time_s`` (NaN
///   where a final angle of exactly zero leaves them undefined); the residual vibration of
///   the end-point accelerations ``a1``, ``a2`` from the first sample at which both torques
///   are zero to the end, ``residual_start_s`` and, shape ``(2,)``, ``residual_rms_m_s2`` and
///   ``residual_peak_m_s2`` (NaN if a torque is still on at the last sample).
/// - ``threads``: ``None`` for all local cores (rayon's global pool), or the size of a pool
///   of its own for this call.
///
/// Returns a list in the order of ``runs``. The GIL is released while the runs run. A run
/// that fails (an invalid spec, a state of the wrong shape, an unstable step, a divergence)
/// does not stop the others: its entry is a ``flexarm.RunError`` (a ``ValueError``) whose
/// message starts with ``run k:`` (from 1) and whose ``index`` is its position (from 0).
/// Raises ``TypeError`` for a malformed call (an entry that is not a dict, an unknown key, a
/// torque callable) and ``ValueError`` for a bad ``outputs`` or ``threads``.
#[pyfunction]
#[pyo3(signature = (runs, outputs="full", threads=None))]
pub fn simulate_many<'py>(
    py: Python<'py>,
    runs: &Bound<'py, PyAny>,
    outputs: &str,
    threads: Option<i64>,
) -> PyResult<Bound<'py, PyList>> {
    let keep = match outputs {
        "full" => Keep::Full,
        "metrics" => Keep::Metrics,
        other => {
            return Err(value_error(format!(
                "outputs: expected \"full\" or \"metrics\", got {other:?}"
            )))
        }
    };
    let pool = match threads {
        None => None,
        Some(count) if count < 1 => {
            return Err(value_error(format!(
                "threads: must be at least 1, got {count}"
            )))
        }
        Some(count) => Some(
            rayon::ThreadPoolBuilder::new()
                .num_threads(usize::try_from(count).unwrap_or(usize::MAX))
                .build()
                .map_err(|error| value_error(format!("threads: {error}")))?,
        ),
    };
    // 1. Every run's arguments, under the GIL.
    let mut requests = Vec::new();
    for (index, run) in runs
        .try_iter()
        .map_err(|_| PyTypeError::new_err("runs: expected an iterable of dicts"))?
        .enumerate()
    {
        let run = run?;
        let dict = run.cast::<PyDict>().map_err(|_| {
            PyTypeError::new_err(format!(
                "runs: run {} is a {}, expected a dict of Model's and simulate's arguments",
                index + 1,
                run.get_type()
                    .name()
                    .map(|n| n.to_string())
                    .unwrap_or_default()
            ))
        })?;
        check_keys(index, dict)?;
        requests.push(read_request(dict).map_err(|error| error.value(py).to_string()));
    }
    let adaptive: Vec<bool> = requests
        .iter()
        .map(|request| {
            request
                .as_ref()
                .is_ok_and(|request| request.options.integrator.is_adaptive())
        })
        .collect();
    // 2. The runs, without the GIL, in the pool.
    let outcomes = py.detach(|| match &pool {
        Some(pool) => pool.install(|| run_all(requests, keep)),
        None => run_all(requests, keep),
    });
    // 3. The results, in the order of the runs.
    let results = PyList::empty(py);
    for (index, outcome) in outcomes.into_iter().enumerate() {
        match outcome {
            Ok(Outcome::Full(run)) => {
                let dof = run.q.len() / run.time.len().max(1);
                let stats = adaptive[index].then_some(run.stats);
                let dict = run_dict(py, run, dof)?;
                add_stats(&dict, stats)?;
                results.append(dict)?;
            }
            Ok(Outcome::Metrics(metrics)) => results.append(metrics_dict(py, &metrics)?)?,
            Err(message) => {
                let error = RunError::new_err(format!("run {}: {message}", index + 1));
                error.value(py).setattr("index", index)?;
                results.append(error.value(py))?;
            }
        }
    }
    Ok(results)
}

/// `TypeError` for a key that is neither `Model`'s nor `simulate`'s argument, or a torque
/// callable.
fn check_keys(index: usize, run: &Bound<'_, PyDict>) -> PyResult<()> {
    for (key, value) in run.iter() {
        let key: String = key.extract().map_err(|_| {
            PyTypeError::new_err(format!("runs: run {}: keys must be strings", index + 1))
        })?;
        if !RUN_KEYS.contains(&key.as_str()) {
            return Err(PyTypeError::new_err(format!(
                "runs: run {}: unknown key {key:?}; expected {}",
                index + 1,
                RUN_KEYS.join(", ")
            )));
        }
        if key == "torque" && value.is_callable() {
            return Err(PyTypeError::new_err(format!(
                "runs: run {}: torque: a callable needs the GIL at every step; \
                 run it with Model.simulate",
                index + 1
            )));
        }
    }
    Ok(())
}

/// `run[key]` as a `T`, `None` if missing or `None`; a `ValueError` naming the key if it is
/// no `T`.
fn optional<'py, T: FromPyObjectOwned<'py>>(
    run: &Bound<'py, PyDict>,
    key: &str,
) -> PyResult<Option<T>> {
    match run.get_item(key)? {
        Some(value) if !value.is_none() => match value.extract::<T>() {
            Ok(value) => Ok(Some(value)),
            Err(error) => {
                let error: PyErr = error.into();
                Err(value_error(format!("{key}: {}", error.value(run.py()))))
            }
        },
        _ => Ok(None),
    }
}

/// The arguments of one run, checked as `Model` and `Model.simulate` check them.
fn read_request(run: &Bound<'_, PyDict>) -> PyResult<Request> {
    let given = |key: &str| -> PyResult<Option<Bound<'_, PyAny>>> {
        Ok(run.get_item(key)?.filter(|value| !value.is_none()))
    };
    let tip_loads: Option<String> = optional(run, "tip_loads")?;
    let spec = spec_with_overrides(
        spec_of(given("spec")?.as_ref())?,
        optional(run, "payload_kg")?,
        optional(run, "modes_per_link")?,
        tip_loads.as_deref(),
        optional(run, "foreshortening")?,
    )?;
    let links = spec.links.len();
    let duration = optional(run, "duration")?.unwrap_or(5.0);
    let step = optional(run, "step")?.unwrap_or(1e-3);
    let motors: Vec<String> = (1..=links).map(|motor| format!("tau{motor}")).collect();
    let torque = open_loop_torque(given("torque")?.as_ref(), step, &motors)?;
    let coordinates = chain_coordinate_names(links, modes_of(&spec));
    let rates: Vec<String> = coordinates.iter().map(|name| format!("d{name}")).collect();
    let names = (coordinates.as_slice(), rates.as_slice());
    let q0 = single_state("q0", given("q0")?.as_ref(), names, modes_of(&spec))?;
    let qd0 = single_state("qd0", given("qd0")?.as_ref(), names, modes_of(&spec))?;
    Ok(Request {
        spec,
        torque,
        q0,
        qd0,
        options: integrator_options(
            SimulationOptions::new(step, duration),
            optional::<String>(run, "integrator")?.as_deref(),
            (optional(run, "rtol")?, optional(run, "atol")?),
        )?,
    })
}

/// Every run on the current rayon pool: one modal model per distinct spec, built in
/// parallel, then one batch per generated module. Entry `k` is run `k`'s outcome or error
/// message.
fn run_all(requests: Vec<Result<Request, String>>, keep: Keep) -> Vec<Result<Outcome, String>> {
    // 1. The distinct specs (by their TOML text, which holds every field exactly), and the
    //    one each run uses: a sweep over torques or initial states builds one model.
    let mut specs: Vec<&Spec> = Vec::new();
    let mut spec_ids: HashMap<String, usize> = HashMap::new();
    let spec_of_run: Vec<Option<usize>> = requests
        .iter()
        .map(|request| {
            let spec = &request.as_ref().ok()?.spec;
            Some(*spec_ids.entry(spec.to_toml()).or_insert_with(|| {
                specs.push(spec);
                specs.len() - 1
            }))
        })
        .collect();
    let models: Vec<Result<ModalModel, String>> = specs
        .par_iter()
        .map(|spec| ModalModel::new(spec).map_err(|error| error.to_string()))
        .collect();
    // 2. The failures so far; every run with a model gets its outcome from its module's batch.
    let mut outcomes: Vec<Result<Outcome, String>> = requests
        .iter()
        .zip(&spec_of_run)
        .map(|(request, id)| match (request, id.map(|id| &models[id])) {
            (Err(message), _) | (_, Some(Err(message))) => Err(message.clone()),
            _ => Err("not run".to_string()),
        })
        .collect();
    // 3. The models and the runs of each structure (links, mode count and kinematics).
    type Structure = (usize, usize, bool);
    let structure = |model: &ModalModel| {
        (
            model.spec.links.len(),
            model.modes_per_link(),
            model.spec.foreshortening,
        )
    };
    let mut groups: BTreeMap<Structure, (Vec<usize>, Vec<usize>)> = BTreeMap::new();
    for (id, model) in models.iter().enumerate() {
        if let Ok(model) = model {
            groups.entry(structure(model)).or_default().0.push(id);
        }
    }
    for (index, id) in spec_of_run.iter().enumerate() {
        if let Some(Ok(model)) = id.map(|id| &models[id]) {
            groups.entry(structure(model)).or_default().1.push(index);
        }
    }
    // 4. One batch per structure, each run reduced on the thread that ran it.
    for (&(links, _, _), (model_ids, run_indices)) in &groups {
        let model = |id: usize| models[id].as_ref().expect("grouped models are built");
        let group = Group {
            model_ids,
            run_indices,
            requests: &requests,
            spec_of_run: &spec_of_run,
            keep,
        };
        let batch = if links == MODEL_LINKS {
            validate::with_generated!(model(model_ids[0]), |Backend, DOF| {
                let arms: Result<Vec<Arm<Backend, DOF>>, _> = model_ids
                    .iter()
                    .map(|&id| Backend::arm(model(id)))
                    .collect();
                arms.map(|arms| group.run(&arms))
            })
        } else {
            // The macro builds the first model's arm; the others of the group are built beside it.
            validate::with_numeric_chain!(model(model_ids[0]), DOF, LINKS, |first| {
                let others = model_ids[1..]
                    .iter()
                    .map(|&id| NumericModel::<DOF, LINKS>::arm(model(id)));
                let arms: Result<Vec<Arm<NumericModel<DOF, LINKS>, DOF, LINKS>>, _> =
                    std::iter::once(Ok(first)).chain(others).collect();
                arms.map(|arms| group.run(&arms))
            })
            .and_then(|batch| batch)
        };
        match batch {
            Ok(results) => {
                for (&index, result) in run_indices.iter().zip(results) {
                    outcomes[index] = result;
                }
            }
            Err(error) => {
                for &index in run_indices {
                    outcomes[index] = Err(error.to_string());
                }
            }
        }
    }
    outcomes
}

/// The runs of one structure and the models they run on.
struct Group<'a> {
    /// The models of the group (indices into the sweep's models), one arm each.
    model_ids: &'a [usize],
    /// The group's runs (indices into `requests`).
    run_indices: &'a [usize],
    requests: &'a [Result<Request, String>],
    /// Each run's model.
    spec_of_run: &'a [Option<usize>],
    keep: Keep,
}

impl Group<'_> {
    /// Every run of the group on `arms` (one per entry of `model_ids`) as one batch, each
    /// reduced on the thread that ran it.
    fn run<const DOF: usize, const LINKS: usize, B: Dynamics<DOF, LINKS>>(
        &self,
        arms: &[Arm<B, DOF, LINKS>],
    ) -> Vec<Result<Outcome, String>> {
        let arm_of_spec: HashMap<usize, &Arm<B, DOF, LINKS>> =
            self.model_ids.iter().copied().zip(arms).collect();
        let runs: Vec<BatchRun<'_, DOF, B, LINKS>> = self
            .run_indices
            .iter()
            .map(|&index| {
                let request = self.requests[index]
                    .as_ref()
                    .expect("grouped runs are read");
                let spec = self.spec_of_run[index].expect("grouped runs have specs");
                BatchRun {
                    arm: arm_of_spec[&spec],
                    torque: &request.torque,
                    q0: std::array::from_fn(|i| request.q0[i]),
                    qd0: std::array::from_fn(|i| request.qd0[i]),
                    options: request.options,
                }
            })
            .collect();
        let keep = self.keep;
        simulate_batch_with(&runs, |result| {
            let trajectory = result.map_err(|error| error.to_string())?;
            Ok(match keep {
                Keep::Full => Outcome::Full(Run::from(trajectory)),
                Keep::Metrics => Outcome::Metrics(RunMetrics::of(&trajectory)),
            })
        })
    }
}

/// A run's metrics as the dict `simulate_many(..., outputs="metrics")` returns (see there).
fn metrics_dict<'py>(py: Python<'py>, metrics: &RunMetrics) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    let pair = |value: fn(&StepSummary) -> Option<f64>| {
        PyArray1::from_vec(
            py,
            metrics
                .steps
                .iter()
                .map(|steps| value(steps).unwrap_or(f64::NAN))
                .collect(),
        )
    };
    dict.set_item("t_final", metrics.final_time)?;
    dict.set_item("q_final", PyArray1::from_slice(py, &metrics.final_q))?;
    dict.set_item("qd_final", PyArray1::from_slice(py, &metrics.final_qd))?;
    dict.set_item("final_angle_rad", pair(|s| Some(s.final_angle_rad)))?;
    dict.set_item("rise_time_s", pair(|s| s.rise_time_s))?;
    dict.set_item("settling_time_s", pair(|s| s.settling_time_s))?;
    dict.set_item("overshoot_percent", pair(|s| s.overshoot_percent))?;
    dict.set_item("peak_angle_rad", pair(|s| s.peak_angle_rad))?;
    dict.set_item("peak_time_s", pair(|s| s.peak_time_s))?;
    dict.set_item(
        "residual_start_s",
        metrics.residual_start.unwrap_or(f64::NAN),
    )?;
    let residual =
        |value: fn(&validate::analysis::residual_vibration::ResidualVibration) -> f64| {
            PyArray1::from_vec(
                py,
                metrics
                    .residual
                    .iter()
                    .map(|residual| residual.as_ref().map_or(f64::NAN, value))
                    .collect(),
            )
        };
    dict.set_item("residual_rms_m_s2", residual(|r| r.rms))?;
    dict.set_item("residual_peak_m_s2", residual(|r| r.peak))?;
    Ok(dict)
}
