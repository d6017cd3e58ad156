//! `flexarm.reproduce`: the paper's experiment and its files, as `flexarm reproduce` writes
//! them.

use std::path::PathBuf;
use std::time::Instant;

use model_spec::{Experiment, TipLoadPreset};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use validate::model::lti::ModelKind;
use validate::paper::files::write_reproduction_files;
use validate::paper::{self, ReproductionOptions};

use crate::convert::{json_to_py, value_error};
use crate::spec_of;

/// The paper's experiment (Section IV): the payload sweep under the bang-bang torque for
/// every tip-load preset (``"physical"``, ``"as_printed"``, ``"hinged"``), as ``flexarm reproduce
/// --out out_dir`` runs it, and its files in ``out_dir`` (created if missing):
/// ``table2.md/.csv``, ``table3.md/.csv``, unless ``figures=False`` ``fig2``–``fig5`` and
/// ``arm_snapshots`` (``.svg``, ``.png``; the other presets' with a ``_<preset>`` suffix), and
/// ``results.json``.
///
/// ``reproduce(out_dir, spec=None, modes_per_link=None, figures=True, model="full")``
///
/// - ``spec``: as for ``Model`` (``None`` is Table I); each run replaces its payload and tip
///   loads. The experiment is ``model_spec/experiments/paper_payload_sweep.toml``.
/// - ``modes_per_link``: 1, 2 or 3 instead of the spec's.
/// - ``model``: ``"full"`` (the full equations of motion) or ``"linearised"`` (the LTI model
///   about rest), as ``flexarm reproduce --model``.
///
/// Returns a dict: ``files``, the paths written (``str``, in the order written), and
/// ``results``, the content of ``results.json`` (number lists as numpy arrays).
#[pyfunction]
#[pyo3(signature = (out_dir, spec=None, modes_per_link=None, figures=true, model="full"))]
pub(crate) fn reproduce<'py>(
    py: Python<'py>,
    out_dir: PathBuf,
    spec: Option<&Bound<'py, PyAny>>,
    modes_per_link: Option<usize>,
    figures: bool,
    model: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let start = Instant::now();
    let spec = spec_of(spec)?;
    let model = ModelKind::ALL
        .into_iter()
        .find(|kind| kind.name() == model)
        .ok_or_else(|| {
            value_error(format!(
                "model: expected \"full\" or \"linearised\", got {model:?}"
            ))
        })?;
    let options = ReproductionOptions {
        presets: TipLoadPreset::ALL.to_vec(),
        modes_per_link,
        model,
        ..ReproductionOptions::default()
    };
    let files = py.detach(|| -> Result<Vec<PathBuf>, String> {
        let reproduction =
            paper::reproduce(&Experiment::paper(), &spec, &options).map_err(|e| e.to_string())?;
        let compute_time_s = start.elapsed().as_secs_f64();
        write_reproduction_files(&reproduction, &out_dir, figures, start, compute_time_s)
            .map_err(|e| e.to_string())
    });
    let files = files.map_err(value_error)?;
    let results_path = out_dir.join("results.json");
    let results: serde_json::Value = std::fs::read_to_string(&results_path)
        .map_err(|error| error.to_string())
        .and_then(|text| serde_json::from_str(&text).map_err(|error| error.to_string()))
        .map_err(|error| value_error(format!("{}: {error}", results_path.display())))?;
    let result = PyDict::new(py);
    let files: Vec<String> = files
        .iter()
        .map(|path| path.display().to_string())
        .collect();
    result.set_item("files", files)?;
    result.set_item("results", json_to_py(py, &results)?)?;
    Ok(result)
}
