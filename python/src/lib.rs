//! The Python module `flexarm`: the closed-form model of the planar two-link flexible arm
//! (docs/MODEL.md, eq. 27: `M(Q) Q̈ + f + g + D Q̇ + K Q = B τ`) from Python, numpy in and
//! numpy out, on the generated code of `generated::modes1/2/3` through `validate`, exactly as
//! the `flexarm` command evaluates it.
//!
//! - [`Model`]: the terms of eq. 27 at a state or a batch of states, energies, tip
//!   positions, forward dynamics, RK4 runs (open-loop or under a Python controller) and the
//!   linearised modal analysis.
//! - `flexarm.reproduce`: the paper's experiment into a directory.
//! - `flexarm.shaper`, `flexarm.run_experiment`: input shapers and experiments with a shaper
//!   or a controller (`control.rs`).
//! - `flexarm.simulate_many`: many open-loop runs on all cores (the GIL released), whole or
//!   reduced to the metrics of a sweep.
//!
//! Errors are `ValueError`s carrying the messages of the `flexarm` command.

mod arm;
mod control;
mod convert;
mod reproduction;
mod sweep;
mod torque_input;

use std::path::PathBuf;

use model_spec::{ModalModel, Spec, TipLoadPreset};
use numpy::{AllowTypeChange, PyArray1, PyArrayLikeDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use validate::linear::state_space::Output;
use validate::model::chain_coordinate_names;
use validate::model::generated::MODEL_LINKS;
use validate::simulate::{Integrator, IntegratorStats, SimulationOptions, Tolerances};

use arm::{arm_of, AnyArm, Run};
use convert::{
    array, common_rows, dict_to_toml, json_to_py, toml_to_py, value_error, Batch, Layout,
};
use reproduction::reproduce;
use sweep::{simulate_many, RunError};
use torque_input::open_loop_torque;

/// The arm model of a spec: Table I of the paper unless another spec is given.
///
/// ``Model(spec=None, payload_kg=None, modes_per_link=None, tip_loads=None, foreshortening=None)``
///
/// - ``spec``: ``None`` (the paper's Table I, ``model_spec/specs/paper.toml``), the path of a
///   spec file (TOML), or a dict with the spec file's keys (``name``, ``modes_per_link``,
///   ``tip_loads``, ``link`` (a list of one to four dicts ``rho``, ``ei``, ``length``, base to
///   tip), ``hub``, ``payload``, ``damping``). Two links run on the generated closed form; a
///   chain of one, three or four links on the numeric reference model (about a thousand
///   times slower per evaluation), with one torque per motor.
/// - ``payload_kg``, ``modes_per_link`` (1, 2 or 3), ``tip_loads`` (``"physical"``,
///   ``"as_printed"`` or ``"hinged"``) replace the spec's values, as ``--payload-kg``, ``--modes`` and
///   ``--tip-loads`` do for the ``flexarm`` command. ``None`` keeps the spec's: for the
///   paper's spec, 0.0 kg, 2 modes per link and ``"physical"``.
/// - ``foreshortening``: ``True`` for the foreshortened kinematics (geometric stiffening; 1 or
///   2 modes per link), ``False`` for the paper's, as ``--foreshortening``; ``None`` keeps the
///   spec's (``False`` for the paper's).
///
/// Coordinates ``Q = [θ1, θ2, q11, …, q1n, q21, …, q2n]`` (rad, rad, modal units), ``dof =
/// 2 + 2 n`` of them (a chain of ``L`` links: ``[θ1, …, θL, q11, …]``, ``dof = L (1 + n)``),
/// torques ``[τ1, τ2]`` (``[τ1, …, τL]``); SI units throughout. Every method that takes a state accepts one state,
/// shape ``(dof,)``, or a batch, shape ``(k, dof)``, and returns one result or a batch of
/// ``k`` (the loop runs in Rust); a single state broadcasts against a batch.
///
/// Raises ``ValueError`` with the ``flexarm`` command's message for an invalid spec or
/// option.
#[pyclass(frozen, module = "flexarm")]
struct Model {
    /// The generated module and constant matrices of the spec.
    arm: Box<dyn AnyArm>,
    /// The spec with the overrides applied.
    spec: Spec,
    /// `θ1, θ2, q11, …`.
    coordinates: Vec<String>,
    /// `dθ1, dθ2, dq11, …`.
    rates: Vec<String>,
    /// `tau1, tau2` (one per motor).
    torques: Vec<String>,
}

/// The spec named by the `spec` argument.
fn spec_of(spec: Option<&Bound<'_, PyAny>>) -> PyResult<Spec> {
    let Some(spec) = spec else {
        return Ok(Spec::paper());
    };
    if let Ok(dict) = spec.cast::<PyDict>() {
        return Spec::from_toml_str(&dict_to_toml(dict)?).map_err(value_error);
    }
    let path: PathBuf = spec.extract().map_err(|_| {
        PyTypeError::new_err("spec: expected None, a path of a spec file or a dict of its keys")
    })?;
    Spec::from_path(&path).map_err(value_error)
}

/// A state argument that must be a single vector (an initial state; rest if `None`) of a
/// model with `modes_per_link`: `qd0` and `qd` are read as `rates`, every other name as
/// `coordinates`.
fn single_state(
    name: &str,
    value: Option<&Bound<'_, PyAny>>,
    (coordinates, rates): (&[String], &[String]),
    modes_per_link: usize,
) -> PyResult<Vec<f64>> {
    let dof = coordinates.len();
    let Some(value) = value else {
        return Ok(vec![0.0; dof]);
    };
    let entries = if name == "qd0" || name == "qd" {
        rates
    } else {
        coordinates
    };
    let layout = Layout {
        name,
        entries,
        modes_per_link: Some(modes_per_link),
    };
    let batch = Batch::read(value, &layout)?;
    if common_rows(&[(name, &batch)])?.is_some() {
        return Err(value_error(format!(
            "{name}: expected one state of shape ({dof},), got a batch"
        )));
    }
    Ok(batch.row(0).to_vec())
}

/// `spec` with `Model`'s overrides applied (see `Model`).
fn spec_with_overrides(
    mut spec: Spec,
    payload_kg: Option<f64>,
    modes_per_link: Option<usize>,
    tip_loads: Option<&str>,
    foreshortening: Option<bool>,
) -> PyResult<Spec> {
    if let Some(kg) = payload_kg {
        spec = spec.with_payload_mass(kg).map_err(value_error)?;
    }
    if let Some(n) = modes_per_link {
        spec = spec.with_modes_per_link(n).map_err(value_error)?;
    }
    if let Some(name) = tip_loads {
        let preset = TipLoadPreset::from_name(name).map_err(value_error)?;
        spec = spec.with_tip_loads(preset);
    }
    if let Some(foreshortening) = foreshortening {
        spec = spec.with_foreshortening(foreshortening);
    }
    // The closed form covers two links with one mode count; the numeric model the chains of
    // its list.
    if spec.links.len() == MODEL_LINKS {
        validate::model::generated::two_link_modes(&spec).map_err(value_error)?;
    } else {
        validate::model::numeric::chain_dof(&spec).map_err(value_error)?;
    }
    Ok(spec)
}

/// The number of modes per link of a spec [`spec_with_overrides`] accepted (one count for
/// every link).
fn modes_of(spec: &Spec) -> usize {
    spec.modes_per_link.uniform().unwrap_or(0)
}

/// The columns of a run of `dof` coordinates as a dict of arrays.
fn run_dict(py: Python<'_>, run: Run, dof: usize) -> PyResult<Bound<'_, PyDict>> {
    let (samples, links) = (run.time.len(), run.links);
    let dict = PyDict::new(py);
    dict.set_item("t", PyArray1::from_vec(py, run.time))?;
    dict.set_item("q", array(py, run.q, Some(samples), &[dof])?)?;
    dict.set_item("qd", array(py, run.qd, Some(samples), &[dof])?)?;
    dict.set_item("tau", array(py, run.torque, Some(samples), &[links])?)?;
    dict.set_item(
        "a",
        array(py, run.tip_acceleration, Some(samples), &[links])?,
    )?;
    dict.set_item("energy", PyArray1::from_vec(py, run.energy))?;
    Ok(dict)
}

impl Model {
    fn layout<'a>(&'a self, name: &'a str, entries: &'a [String]) -> Layout<'a> {
        Layout {
            name,
            entries,
            modes_per_link: Some(modes_of(&self.spec)),
        }
    }

    fn read_q(&self, q: &Bound<'_, PyAny>) -> PyResult<Batch> {
        Batch::read(q, &self.layout("q", &self.coordinates))
    }

    fn read_qd(&self, qd: &Bound<'_, PyAny>) -> PyResult<Batch> {
        Batch::read(qd, &self.layout("qd", &self.rates))
    }

    /// A state argument that must be a single vector (an initial state).
    fn read_single(&self, name: &str, value: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<f64>> {
        single_state(
            name,
            value,
            (&self.coordinates, &self.rates),
            modes_of(&self.spec),
        )
    }

    /// Evaluates `each` on every vector of the batch, writing `width` outputs per vector
    /// into an array of `shape`, batched like the inputs.
    fn map_states<'py>(
        py: Python<'py>,
        batches: &[(&str, &Batch)],
        shape: &[usize],
        mut each: impl FnMut(usize, &mut [f64]) -> PyResult<()>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let rows = common_rows(batches)?;
        let width: usize = shape.iter().product();
        let count = rows.unwrap_or(1);
        let mut values = vec![0.0; count * width];
        for (k, out) in values
            .chunks_exact_mut(width.max(1))
            .enumerate()
            .take(count)
        {
            each(k, out)?;
        }
        array(py, values, rows, shape)
    }

    /// A vector of `dof` entries at every state `(q, qd)` (batched like the inputs) from
    /// `each(q, qd, out)`.
    fn map_rate_states<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        mut each: impl FnMut(&[f64], &[f64], &mut [f64]),
    ) -> PyResult<Bound<'py, PyAny>> {
        let (q, qd) = (self.read_q(q)?, self.read_qd(qd)?);
        Self::map_states(
            py,
            &[("q", &q), ("qd", &qd)],
            &[self.arm.dof()],
            |k, out| {
                each(q.row(k), qd.row(k), out);
                Ok(())
            },
        )
    }

    /// The columns of a run as a dict of arrays.
    fn run_dict<'py>(&self, py: Python<'py>, run: Run) -> PyResult<Bound<'py, PyDict>> {
        run_dict(py, run, self.arm.dof())
    }
}

#[pymethods]
impl Model {
    #[new]
    #[pyo3(signature = (spec=None, payload_kg=None, modes_per_link=None, tip_loads=None, foreshortening=None))]
    fn new(
        spec: Option<&Bound<'_, PyAny>>,
        payload_kg: Option<f64>,
        modes_per_link: Option<usize>,
        tip_loads: Option<&str>,
        foreshortening: Option<bool>,
    ) -> PyResult<Model> {
        let spec = spec_with_overrides(
            spec_of(spec)?,
            payload_kg,
            modes_per_link,
            tip_loads,
            foreshortening,
        )?;
        let modal_model = ModalModel::new(&spec).map_err(value_error)?;
        let arm = arm_of(&modal_model).map_err(value_error)?;
        let links = spec.links.len();
        let coordinates = chain_coordinate_names(links, modes_of(&spec));
        let rates = coordinates.iter().map(|name| format!("d{name}")).collect();
        let torques = (1..=links).map(|motor| format!("tau{motor}")).collect();
        Ok(Model {
            arm,
            spec,
            coordinates,
            rates,
            torques,
        })
    }

    /// Number of generalised coordinates, ``2 + 2 n`` for ``n`` modes per link (``L (1 + n)``
    /// for ``L`` links).
    #[getter]
    fn dof(&self) -> usize {
        self.arm.dof()
    }

    /// Number of links ``L`` (and of motors and joint angles).
    #[getter]
    fn links(&self) -> usize {
        self.arm.links()
    }

    /// Assumed modes per link ``n``.
    #[getter]
    fn modes_per_link(&self) -> usize {
        modes_of(&self.spec)
    }

    /// The coordinate names ``["θ1", "θ2", "q11", …, "q2n"]`` (``["θ1", …, "θL", "q11", …]``),
    /// in the order of ``Q``.
    #[getter]
    fn coordinates(&self) -> Vec<String> {
        self.coordinates.clone()
    }

    /// The model's spec as a dict with the spec file's keys (overrides applied);
    /// ``Model(spec=model.params)`` is the same model.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let table: toml::Table = toml::from_str(&self.spec.to_toml())
            .map_err(|error| value_error(format!("spec as TOML: {error}")))?;
        toml_to_py(py, &toml::Value::Table(table))
    }

    /// ``M(Q)``, symmetric positive definite, SI units: shape ``(dof, dof)`` for ``q`` of
    /// shape ``(dof,)``, ``(k, dof, dof)`` for ``(k, dof)``.
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let q = self.read_q(q)?;
        let dof = self.arm.dof();
        Self::map_states(py, &[("q", &q)], &[dof, dof], |k, out| {
            self.arm.mass_matrix(q.row(k), out);
            Ok(())
        })
    }

    /// The bias ``h(Q, Q̇) + G(Q) = f + g + G`` (``G = 0`` without gravity): shape ``(dof,)`` or ``(k, dof)``.
    fn bias<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.map_rate_states(py, q, qd, |q, qd, out| self.arm.bias(q, qd, out))
    }

    /// The rigid terms ``f(θ, θ̇)`` (``h`` at ``q = q̇ = 0``: rigid Coriolis and
    /// centrifugal): shape ``(dof,)`` or ``(k, dof)``.
    fn rigid_terms<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut coupling = vec![0.0; self.arm.dof()];
        self.map_rate_states(py, q, qd, |q, qd, out| {
            self.arm.rigid_and_coupling_terms(q, qd, out, &mut coupling)
        })
    }

    /// The coupling terms ``g(Q, Q̇) = h − f`` (joint–modal interaction): shape ``(dof,)``
    /// or ``(k, dof)``.
    fn coupling_terms<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut rigid = vec![0.0; self.arm.dof()];
        self.map_rate_states(py, q, qd, |q, qd, out| {
            self.arm.rigid_and_coupling_terms(q, qd, &mut rigid, out)
        })
    }

    /// The stiffness matrix ``K``, shape ``(dof, dof)`` (zero rigid rows and columns).
    #[getter]
    fn stiffness<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let dof = self.arm.dof();
        array(py, self.arm.stiffness(), None, &[dof, dof])
    }

    /// The damping matrix ``D``, shape ``(dof, dof)`` (zero rigid rows and columns).
    #[getter]
    fn damping<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let dof = self.arm.dof();
        array(py, self.arm.damping(), None, &[dof, dof])
    }

    /// Forward dynamics ``Q̈ = M⁻¹ (B τ − h − D Q̇ − K Q)`` with ``B τ = [G1 τ1, G2 τ2, 0,
    /// …]``, exactly as each RK4 stage of ``simulate`` evaluates it: ``tau`` (motor torques,
    /// N m) of shape ``(L,)`` or ``(k, L)`` for ``L`` links; returns shape ``(dof,)`` or
    /// ``(k, dof)``.
    fn acceleration<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (q, qd) = (self.read_q(q)?, self.read_qd(qd)?);
        let tau = Batch::read(
            tau,
            &Layout {
                name: "tau",
                entries: &self.torques,
                modes_per_link: None,
            },
        )?;
        let batches = [("q", &q), ("qd", &qd), ("tau", &tau)];
        Self::map_states(py, &batches, &[self.arm.dof()], |k, out| {
            self.arm
                .acceleration(q.row(k), qd.row(k), tau.row(k), out)
                .map_err(value_error)
        })
    }

    /// Kinetic energy ``T(Q, Q̇)``, J: a float, or shape ``(k,)`` for a batch.
    fn kinetic_energy<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (q, qd) = (self.read_q(q)?, self.read_qd(qd)?);
        let energies = Self::map_states(py, &[("q", &q), ("qd", &qd)], &[], |k, out| {
            out[0] = self.arm.kinetic_energy(q.row(k), qd.row(k));
            Ok(())
        })?;
        scalar_if_single(energies)
    }

    /// Potential energy ``U = U_e + U_g``, J: the strain energy ``½ qᵀ K q`` plus the gravity
    /// potential (zero for the paper's horizontal arm); a float, or shape ``(k,)`` for a batch.
    fn potential_energy<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let q = self.read_q(q)?;
        let energies = Self::map_states(py, &[("q", &q)], &[], |k, out| {
            out[0] = self.arm.potential_energy(q.row(k));
            Ok(())
        })?;
        scalar_if_single(energies)
    }

    /// Inertial positions ``[p2, p3]`` of the joint-2 origin and of the tip, m: shape
    /// ``(2, 2)`` (rows p2, p3; columns x, y) or ``(k, 2, 2)``; for ``L`` links the end of
    /// each, ``[p2, …, p(L+1)]``, shape ``(L, 2)`` or ``(k, L, 2)``.
    fn tip_positions<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let q = self.read_q(q)?;
        Self::map_states(py, &[("q", &q)], &[self.arm.links(), 2], |k, out| {
            out.copy_from_slice(self.arm.tip_positions(q.row(k)).as_flattened());
            Ok(())
        })
    }

    /// One RK4 run from ``(q0, qd0)`` (default rest at ``Q = 0``) at a fixed ``step`` (s)
    /// for ``duration`` (s), the torque sampled at the start of each step and held over it,
    /// as ``flexarm simulate`` runs it (same checks: the step against RK4's stability
    /// region, divergence).
    ///
    /// ``torque``:
    ///
    /// - ``"paper"``: the paper's bang-bang profile (the experiment
    ///   ``model_spec/experiments/paper_payload_sweep.toml``);
    /// - an array of shape ``(n, 2)`` (``(n, L)``, one column per motor): sample ``k`` is held
    ///   over ``[k step, (k+1) step)``,
    ///   the last one to the end (so ``simulate(torque=run["tau"])`` repeats a run);
    /// - a callable ``(t, q, qd) -> (2,)`` (``(L,)``): called at the start of every step with the time
    ///   and the state there (arrays of shape ``(dof,)``, copies); its result is held over
    ///   the step, so a feedback controller runs as it would at the sample rate
    ///   ``1 / step``. An exception it raises stops the run and propagates.
    ///
    /// Returns a dict of arrays, the columns of ``flexarm simulate``'s CSV, one row per
    /// sample ``t_k = k step`` including ``t = 0``: ``t`` ``(N,)``, ``q`` and ``qd``
    /// ``(N, dof)``, ``tau`` ``(N, 2)`` (the held torques), ``a`` ``(N, 2)`` (the end-point
    /// transverse accelerations ``a1``, ``a2``, m/s²), ``energy`` ``(N,)`` (``T + U``, J);
    /// ``(N, L)`` for ``tau`` and ``a`` of a chain of ``L`` links.
    ///
    /// ``integrator`` (``"rk4"``, ``"dopri5"``, ``"dop853"``, ``"sdirk4"``, ``"rodas4"`` or
    /// ``"rodas5p"``) with ``rtol``, ``atol`` integrates to a tolerance instead, as
    /// ``flexarm simulate --integrator``: the
    /// samples stay at ``k step``, and the dict also holds ``stats``, a dict of
    /// ``accepted_steps``, ``rejected_steps``, ``acceleration_evaluations`` and
    /// ``jacobian_evaluations``.
    #[pyo3(signature = (duration=5.0, step=1e-3, torque=None, q0=None, qd0=None, integrator=None, rtol=None, atol=None))]
    #[allow(
        clippy::too_many_arguments,
        reason = "the keyword arguments of the Python method"
    )]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        duration: f64,
        step: f64,
        torque: Option<&Bound<'py, PyAny>>,
        q0: Option<&Bound<'py, PyAny>>,
        qd0: Option<&Bound<'py, PyAny>>,
        integrator: Option<&str>,
        rtol: Option<f64>,
        atol: Option<f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let options = integrator_options(
            SimulationOptions::new(step, duration),
            integrator,
            (rtol, atol),
        )?;
        let q0 = self.read_single("q0", q0)?;
        let qd0 = self.read_single("qd0", qd0)?;
        let run = match torque {
            Some(callable) if callable.is_callable() => {
                self.simulate_with_callable(py, callable, &q0, &qd0, &options)?
            }
            _ => {
                let torque = open_loop_torque(torque, step, &self.torques)?;
                py.detach(|| self.arm.simulate(&torque, &q0, &qd0, &options))
                    .map_err(value_error)?
            }
        };
        let stats = options.integrator.is_adaptive().then_some(run.stats);
        let dict = self.run_dict(py, run)?;
        add_stats(&dict, stats)?;
        Ok(dict)
    }

    /// The linearised modal analysis at rest at ``θ1 = 0``, ``θ2 = theta2`` (rad),
    /// ``q = 0`` (``M(Q) Q̈ + D Q̇ + K Q = 0``), flexible modes only, as ``flexarm modal
    /// --json`` reports it, with the mode shapes:
    ///
    /// - ``hubs_free`` (the arm as simulated): ``undamped_hz``, ``damped_hz``,
    ///   ``damping_ratio``, ``overdamped_per_s``, ``link`` (1 or 2, the link that stores
    ///   most of each mode's strain energy), ``strain_energy_share_link1``, and
    ///   ``mode_shapes`` of shape ``(modes, dof)``, one row per ``undamped_hz``,
    ///   mass-normalised (``φᵀ M φ = 1``);
    /// - ``hubs_clamped``: ``undamped_hz``, ``damped_hz``, ``damping_ratio``,
    ///   ``mode_shapes`` (rigid entries zero);
    /// - ``max_stable_step_s``: the largest stable RK4 step, s (``None`` if unlimited).
    ///
    /// A chain of ``L`` links is analysed at ``θ2 = theta2`` and the later joints straight, or
    /// at ``joint_angles = [θ2, …, θL]``; its report is ``flexarm modal --json``'s for a chain
    /// (``joint_angles``, ``payload_kg``, ``hubs_free`` with ``link`` and
    /// ``strain_energy_share`` per mode, ``hubs_clamped``, ``max_stable_step_s``), with the
    /// same ``mode_shapes``.
    #[pyo3(signature = (theta2=0.0, joint_angles=None))]
    fn modal<'py>(
        &self,
        py: Python<'py>,
        theta2: f64,
        joint_angles: Option<Vec<f64>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        if !theta2.is_finite() {
            return Err(value_error(format!(
                "theta2 must be a finite angle in rad, got {theta2}"
            )));
        }
        let links = self.arm.links();
        let angles = match joint_angles {
            Some(angles) if angles.len() + 1 == links => angles,
            Some(angles) => {
                return Err(value_error(format!(
                    "joint_angles: expected {} angles θ2 … θ{links} for {links} links, got {}",
                    links.saturating_sub(1),
                    angles.len()
                )))
            }
            None if links == 1 && theta2 != 0.0 => {
                return Err(value_error("theta2: a single link has no joint 2"))
            }
            None => (0..links.saturating_sub(1))
                .map(|joint| if joint == 0 { theta2 } else { 0.0 })
                .collect(),
        };
        if let Some(angle) = angles.iter().find(|angle| !angle.is_finite()) {
            return Err(value_error(format!(
                "joint_angles must be finite angles in rad, got {angle}"
            )));
        }
        let modal = self.arm.modal(&angles).map_err(value_error)?;
        let result = json_to_py(py, &modal.report)?;
        let dof = self.arm.dof();
        for (key, shapes) in [
            ("hubs_free", modal.hubs_free_shapes),
            ("hubs_clamped", modal.hubs_clamped_shapes),
        ] {
            let count = shapes.len();
            result.get_item(key)?.set_item(
                "mode_shapes",
                array(py, shapes.concat(), Some(count), &[dof])?,
            )?;
        }
        Ok(result)
    }

    /// The exact linearisation of eq. 27 at the operating point ``(q, qd, tau)`` (defaults:
    /// rest at ``Q = 0``, ``τ = 0``), as ``flexarm linearise`` computes it: state ``x = [Q;
    /// Q̇]``, input ``u = τ``, ``δẋ = A δx + B δu``, ``δy = C δx + D δu``, with ``A``, ``B``
    /// from the generated symbolic derivatives.
    ///
    /// ``q``, ``qd``: shape ``(dof,)``; ``tau``: shape ``(2,)``, N m; ``outputs``: output
    /// names (default ``["theta1", "theta2", "a1", "a2"]``; also ``q11``…, ``v1``, ``v2``,
    /// ``p2x``, ``p2y``, ``p3x``, ``p3y``). Returns ``(A, B, C, D)`` of shapes ``(2 dof, 2
    /// dof)``, ``(2 dof, 2)``, ``(m, 2 dof)``, ``(m, 2)`` for ``m`` outputs. A chain of ``L``
    /// links (derivatives of the numeric model by automatic differentiation): ``tau`` of shape
    /// ``(L,)``, outputs ``theta1…thetaL``, ``v1…vL``, ``p2x…p(L+1)y``, ``a1…aL`` (default
    /// every joint angle and end-point acceleration), ``B`` and ``D`` with ``L`` columns.
    #[pyo3(signature = (q=None, qd=None, tau=None, outputs=None))]
    fn linearise<'py>(
        &self,
        py: Python<'py>,
        q: Option<&Bound<'py, PyAny>>,
        qd: Option<&Bound<'py, PyAny>>,
        tau: Option<&Bound<'py, PyAny>>,
        outputs: Option<Vec<String>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (q, qd) = (self.read_single("q", q)?, self.read_single("qd", qd)?);
        let links = self.arm.links();
        let torque = match tau {
            None => vec![0.0; links],
            Some(tau) => {
                let layout = Layout {
                    name: "tau",
                    entries: &self.torques,
                    modes_per_link: None,
                };
                let batch = Batch::read(tau, &layout)?;
                if common_rows(&[("tau", &batch)])?.is_some() {
                    return Err(value_error(format!(
                        "tau: expected shape ({links},), got a batch"
                    )));
                }
                batch.row(0).to_vec()
            }
        };
        let outputs = match outputs {
            Some(names) => names
                .iter()
                .map(|name| Output::parse(name, links, modes_of(&self.spec)))
                .collect::<Result<Vec<_>, _>>()
                .map_err(|error| value_error(format!("outputs: {error}")))?,
            None => Output::defaults(links),
        };
        let system = self
            .arm
            .linearise(&q, &qd, &torque, &outputs)
            .map_err(value_error)?;
        let matrix = |m: &nalgebra::DMatrix<f64>| -> PyResult<Bound<'py, PyAny>> {
            let rows: Vec<f64> = (0..m.nrows())
                .flat_map(|i| (0..m.ncols()).map(move |j| m[(i, j)]))
                .collect();
            array(py, rows, None, &[m.nrows(), m.ncols()])
        };
        let result = (
            matrix(&system.a)?,
            matrix(&system.b)?,
            matrix(&system.c)?,
            matrix(&system.d)?,
        );
        Ok(result.into_pyobject(py)?.into_any())
    }

    fn __repr__(&self) -> String {
        format!(
            "Model(spec={:?}, payload_kg={:?}, modes_per_link={}, tip_loads={:?})",
            self.spec.name,
            self.spec.payload.mass,
            modes_of(&self.spec),
            self.spec.tip_loads.as_str()
        )
    }
}

/// A Python array-like result of one value per state: a float for a single state.
fn scalar_if_single(values: Bound<'_, PyAny>) -> PyResult<Bound<'_, PyAny>> {
    let array: PyArrayLikeDyn<'_, f64, AllowTypeChange> = values.extract()?;
    if array.ndim() == 0 {
        values.call_method0("item")
    } else {
        Ok(values)
    }
}

/// The closed-form dynamics of a planar two-link flexible manipulator with payload
/// (Ahmad & Mohamed; docs/MODEL.md): the model, simulation and modal analysis from Python.
#[pymodule]
fn flexarm(module: &Bound<'_, PyModule>) -> PyResult<()> {
    module.add("__version__", env!("CARGO_PKG_VERSION"))?;
    module.add_class::<Model>()?;
    module.add_function(wrap_pyfunction!(reproduce, module)?)?;
    module.add_function(wrap_pyfunction!(control::shaper, module)?)?;
    module.add_function(wrap_pyfunction!(control::run_experiment, module)?)?;
    module.add_function(wrap_pyfunction!(simulate_many, module)?)?;
    module.add("RunError", module.py().get_type::<RunError>())?;
    Ok(())
}

/// Adds an adaptive run's counts to its dict as `stats` (`None`: a fixed-step run, none).
fn add_stats(dict: &Bound<'_, PyDict>, stats: Option<IntegratorStats>) -> PyResult<()> {
    let Some(stats) = stats else {
        return Ok(());
    };
    let counts = PyDict::new(dict.py());
    counts.set_item("accepted_steps", stats.accepted_steps)?;
    counts.set_item("rejected_steps", stats.rejected_steps)?;
    counts.set_item("acceleration_evaluations", stats.acceleration_evaluations)?;
    counts.set_item("jacobian_evaluations", stats.jacobian_evaluations)?;
    dict.set_item("stats", counts)
}

/// `options` with the integrator named `integrator` (default RK4) and the tolerances given
/// (each default [`Tolerances::DEFAULT`]'s); an unknown name is a `ValueError` naming the
/// known ones.
fn integrator_options(
    options: SimulationOptions,
    integrator: Option<&str>,
    (rtol, atol): (Option<f64>, Option<f64>),
) -> PyResult<SimulationOptions> {
    let integrator = match integrator {
        None => Integrator::Rk4,
        Some(name) => Integrator::parse(name).ok_or_else(|| {
            let names: Vec<&str> = Integrator::ALL.iter().map(|i| i.name()).collect();
            PyValueError::new_err(format!(
                "integrator: unknown integrator {name:?}; one of {}",
                names.join(", ")
            ))
        })?,
    };
    let tolerances = Tolerances {
        rtol: rtol.unwrap_or(Tolerances::DEFAULT.rtol),
        atol: atol.unwrap_or(Tolerances::DEFAULT.atol),
    };
    Ok(options.with_integrator(integrator, tolerances))
}
