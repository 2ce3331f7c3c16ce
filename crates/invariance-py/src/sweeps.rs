//! Sweeps from Python: the expansion of `invctl sweep` and its runs, one at a time
//! (for a task of a Dask cluster) or all at once on the local cores. Every row is
//! the Rust sweep's row, so the local and the distributed sweep give the same
//! numbers.

use crate::errors;
use crate::scenarios::to_python;
use invariance_sim::sweep::{run_point, Axis, Sweep, SweepError, SweepRow};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;

fn sweep_error(error: SweepError) -> PyErr {
    match error {
        SweepError::Scenario(e) => errors::scenario(e),
        SweepError::Threads { .. } => errors::InvarianceError::new_err(error.to_string()),
        _ => errors::ScenarioError::new_err(error.to_string()),
    }
}

fn build(path: &PathBuf, sets: &[String], laws: &[String]) -> Result<Sweep, SweepError> {
    let axes = sets
        .iter()
        .map(|s| Axis::parse(s))
        .collect::<Result<Vec<_>, _>>()?;
    Sweep::from_path(path, &axes)?.with_laws(laws)
}

fn row_to_python<'py>(py: Python<'py>, row: &SweepRow) -> PyResult<Bound<'py, PyAny>> {
    let value =
        serde_json::to_value(row).map_err(|e| errors::InvarianceError::new_err(e.to_string()))?;
    to_python(py, &value)
}

/// The runs of a sweep, expanded as `invctl sweep` expands them: returns
/// {"path", "text", "runs"}, where "text" is the scenario file without its
/// [sweep] table and every run is {"values": [(key, value), ...], "variant",
/// "law"}, in the order of the rows. `sweep_run(text, path, values, variant,
/// law)` runs one of them.
///
/// Raises FileNotFoundError, or ScenarioError (a ValueError) for an invalid
/// file, axis or key path.
#[pyfunction]
#[pyo3(signature = (path, sets, laws = None))]
pub fn sweep_plan<'py>(
    py: Python<'py>,
    path: PathBuf,
    sets: Vec<String>,
    laws: Option<Vec<String>>,
) -> PyResult<Bound<'py, PyDict>> {
    let laws = laws.unwrap_or_default();
    let (sweep, runs) = py
        .detach(|| {
            build(&path, &sets, &laws).map(|s| {
                let runs = s.runs();
                (s, runs)
            })
        })
        .map_err(sweep_error)?;
    let dict = PyDict::new(py);
    dict.set_item("path", path.to_string_lossy().to_string())?;
    dict.set_item("text", sweep.base_text())?;
    let list = PyList::empty(py);
    for run in &runs {
        let item = PyDict::new(py);
        item.set_item("values", run.values.clone())?;
        item.set_item("variant", &run.variant)?;
        item.set_item("law", &run.law)?;
        list.append(item)?;
    }
    dict.set_item("runs", list)?;
    Ok(dict)
}

/// One run of a sweep from the scenario text of `sweep_plan` (`path` only names
/// the file in messages): the row `sweep` gives for it. A run that fails is a
/// row whose "error" says why. The GIL is released while it runs.
#[pyfunction]
pub fn sweep_run<'py>(
    py: Python<'py>,
    text: String,
    path: PathBuf,
    values: Vec<(String, f64)>,
    variant: String,
    law: String,
) -> PyResult<Bound<'py, PyAny>> {
    let row = py.detach(|| run_point(&text, &path, &values, &variant, &law));
    row_to_python(py, &row)
}

/// Every run of a sweep on the local cores (`jobs` threads, default all), as
/// `invctl sweep`: one dict per run. The GIL is released while it runs.
///
/// Raises as `sweep_plan`; a run that fails is a row whose "error" says why.
#[pyfunction]
#[pyo3(signature = (path, sets, laws = None, jobs = None))]
pub fn sweep_local<'py>(
    py: Python<'py>,
    path: PathBuf,
    sets: Vec<String>,
    laws: Option<Vec<String>>,
    jobs: Option<usize>,
) -> PyResult<Bound<'py, PyList>> {
    if jobs == Some(0) {
        return Err(pyo3::exceptions::PyValueError::new_err(
            "jobs must be at least 1",
        ));
    }
    let laws = laws.unwrap_or_default();
    let rows = py
        .detach(|| build(&path, &sets, &laws).and_then(|s| s.run(jobs, &|_| {})))
        .map_err(sweep_error)?;
    let list = PyList::empty(py);
    for row in &rows {
        list.append(row_to_python(py, row)?)?;
    }
    Ok(list)
}
