//! Conversions at the Python boundary: numpy array-likes to checked batches of vectors and
//! back to arrays, spec dicts to TOML and back, and JSON reports to Python objects.
//!
//! Every bad input becomes a `ValueError` naming the argument, in the `flexarm` command's
//! words where the command has the same check (`--q: value 3 is not finite (NaN)` there is
//! `q: value 3 is not finite (NaN)` here).

use numpy::ndarray::IxDyn;
use numpy::{AllowTypeChange, PyArray1, PyArrayLikeDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

/// A `ValueError` with `message`.
pub fn value_error(message: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(message.to_string())
}

/// Vectors of `width` entries read from one argument: shape `(width,)` is a single vector,
/// `(n, width)` a batch of `n`.
pub struct Batch {
    /// Row-major values, `rows × width`.
    values: Vec<f64>,
    /// Number of vectors.
    rows: usize,
    /// Whether the argument was one vector (shape `(width,)`).
    single: bool,
    /// Entries per vector.
    width: usize,
}

/// What an argument's vectors hold, for the messages.
pub struct Layout<'a> {
    /// The argument's name, `q`, `qd` or `tau`.
    pub name: &'a str,
    /// The entries' names, e.g. `θ1, θ2, q11, …`.
    pub entries: &'a [String],
    /// The model's modes per link, if the width depends on it.
    pub modes_per_link: Option<usize>,
}

impl Batch {
    /// Reads `argument` (anything numpy converts to float64) as vectors of `layout.entries`.
    ///
    /// # Errors
    /// `ValueError` naming the argument if it is not numeric, has another shape, or holds a
    /// NaN or infinity.
    pub fn read(argument: &Bound<'_, PyAny>, layout: &Layout<'_>) -> PyResult<Batch> {
        let name = layout.name;
        let array: PyArrayLikeDyn<'_, f64, AllowTypeChange> = argument
            .extract()
            .map_err(|error| value_error(format!("{name}: not an array of numbers ({error})")))?;
        let width = layout.entries.len();
        let shape = array.shape().to_vec();
        let (rows, single) = match shape.as_slice() {
            [w] if *w == width => (1, true),
            [n, w] if *w == width => (*n, false),
            _ => {
                let modes = layout
                    .modes_per_link
                    .map(|n| format!(" for {n} mode(s) per link"))
                    .unwrap_or_default();
                return Err(value_error(format!(
                    "{name}: expected shape ({width},) or (n, {width}) ({}){modes}, got shape {}",
                    layout.entries.join(", "),
                    shape_text(&shape)
                )));
            }
        };
        let values: Vec<f64> = array.as_array().iter().copied().collect();
        if let Some(position) = values.iter().position(|v| !v.is_finite()) {
            let (row, index) = (position / width.max(1), position % width.max(1));
            let row = if single {
                String::new()
            } else {
                format!(" row {},", row + 1)
            };
            return Err(value_error(format!(
                "{name}:{row} value {} is not finite ({})",
                index + 1,
                values[position]
            )));
        }
        Ok(Batch {
            values,
            rows,
            single,
            width,
        })
    }

    /// Vector `k` of the batch; a single vector serves every `k` (it broadcasts).
    pub fn row(&self, k: usize) -> &[f64] {
        let k = if self.single { 0 } else { k };
        &self.values[k * self.width..(k + 1) * self.width]
    }
}

/// `(3,)` or `(4, 6)`, as numpy prints a shape.
fn shape_text(shape: &[usize]) -> String {
    match shape {
        [only] => format!("({only},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The common batch of several arguments: `None` if all are single vectors, else the number
/// of vectors that every batched argument has.
///
/// # Errors
/// `ValueError` if two batched arguments differ in length.
pub fn common_rows(batches: &[(&str, &Batch)]) -> PyResult<Option<usize>> {
    let mut common: Option<(&str, usize)> = None;
    for &(name, batch) in batches {
        if batch.single {
            continue;
        }
        match common {
            None => common = Some((name, batch.rows)),
            Some((first, rows)) if rows != batch.rows => {
                return Err(value_error(format!(
                    "{name}: {} rows, but {first} has {rows}",
                    batch.rows
                )))
            }
            Some(_) => {}
        }
    }
    Ok(common.map(|(_, rows)| rows))
}

/// A float64 array of `shape` holding `values` (row-major); with `rows = Some(n)` the shape
/// is prefixed by `n`.
pub fn array<'py>(
    py: Python<'py>,
    values: Vec<f64>,
    rows: Option<usize>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let full: Vec<usize> = rows.into_iter().chain(shape.iter().copied()).collect();
    Ok(PyArray1::from_vec(py, values)
        .reshape(IxDyn(&full))?
        .into_any())
}

/// A spec given as a dict with the spec file's keys, as the TOML text of that file.
///
/// # Errors
/// `TypeError` naming the key whose value is no TOML value (a table, an array, a string, a
/// number or a boolean).
pub fn dict_to_toml(spec: &Bound<'_, PyDict>) -> PyResult<String> {
    let table = toml_table(spec, "spec")?;
    toml::to_string(&table).map_err(|error| value_error(format!("spec: {error}")))
}

fn toml_table(dict: &Bound<'_, PyDict>, path: &str) -> PyResult<toml::Table> {
    let mut table = toml::Table::new();
    for (key, value) in dict.iter() {
        let key: String = key
            .extract()
            .map_err(|_| PyTypeError::new_err(format!("{path}: keys must be strings")))?;
        let value = toml_value(&value, &format!("{path}[{key:?}]"))?;
        table.insert(key, value);
    }
    Ok(table)
}

fn toml_value(value: &Bound<'_, PyAny>, path: &str) -> PyResult<toml::Value> {
    // bool before int: Python's bool is an int.
    if value.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(value.extract()?));
    }
    if value.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(value.extract()?));
    }
    if value.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(value.extract()?));
    }
    if value.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(value.extract()?));
    }
    if let Ok(dict) = value.cast::<PyDict>() {
        return Ok(toml::Value::Table(toml_table(dict, path)?));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let items = value
            .try_iter()?
            .enumerate()
            .map(|(index, item)| toml_value(&item?, &format!("{path}[{index}]")))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(toml::Value::Array(items));
    }
    // numpy scalars and arrays: through their Python equivalents.
    if value.hasattr("tolist")? {
        return toml_value(&value.call_method0("tolist")?, path);
    }
    Err(PyTypeError::new_err(format!(
        "{path}: {} is not a spec value (a dict, list, str, int, float or bool)",
        value.get_type().name()?
    )))
}

/// A TOML value as the Python value a spec dict holds (tables as dicts, arrays as lists).
pub fn toml_to_py<'py>(py: Python<'py>, value: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        toml::Value::String(text) => PyString::new(py, text).into_any(),
        toml::Value::Integer(number) => number.into_pyobject(py)?.into_any(),
        toml::Value::Float(number) => PyFloat::new(py, *number).into_any(),
        toml::Value::Boolean(flag) => PyBool::new(py, *flag).to_owned().into_any(),
        toml::Value::Datetime(datetime) => PyString::new(py, &datetime.to_string()).into_any(),
        toml::Value::Array(items) => PyList::new(
            py,
            items
                .iter()
                .map(|item| toml_to_py(py, item))
                .collect::<PyResult<Vec<_>>>()?,
        )?
        .into_any(),
        toml::Value::Table(table) => {
            let dict = PyDict::new(py);
            for (key, item) in table {
                dict.set_item(key, toml_to_py(py, item)?)?;
            }
            dict.into_any()
        }
    })
}

/// A JSON report as Python objects: objects as dicts, arrays of numbers as numpy arrays
/// (int64 if every entry is an integer, else float64), `null` as `None`.
pub fn json_to_py<'py>(py: Python<'py>, value: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value;
    Ok(match value {
        Value::Null => py.None().into_bound(py),
        Value::Bool(flag) => PyBool::new(py, *flag).to_owned().into_any(),
        Value::Number(number) => match number.as_i64() {
            Some(integer) => integer.into_pyobject(py)?.into_any(),
            None => PyFloat::new(py, number.as_f64().unwrap_or(f64::NAN)).into_any(),
        },
        Value::String(text) => PyString::new(py, text).into_any(),
        Value::Array(items) if items.iter().all(Value::is_number) => {
            let integers: Option<Vec<i64>> = items.iter().map(Value::as_i64).collect();
            match integers {
                Some(integers) if !integers.is_empty() => {
                    PyArray1::from_vec(py, integers).into_any()
                }
                _ => PyArray1::from_vec(
                    py,
                    items
                        .iter()
                        .map(|item| item.as_f64().unwrap_or(f64::NAN))
                        .collect::<Vec<f64>>(),
                )
                .into_any(),
            }
        }
        Value::Array(items) => PyList::new(
            py,
            items
                .iter()
                .map(|item| json_to_py(py, item))
                .collect::<PyResult<Vec<_>>>()?,
        )?
        .into_any(),
        Value::Object(entries) => {
            let dict = PyDict::new(py);
            for (key, item) in entries {
                dict.set_item(key, json_to_py(py, item)?)?;
            }
            dict.into_any()
        }
    })
}
