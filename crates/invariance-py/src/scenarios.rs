//! Scenario files from Python: the run pipeline and the check of `invctl run` and
//! `invctl check` (`invariance_report::pipeline`), with the GIL released while
//! the simulations run.

use crate::errors;
use invariance_report::pipeline::{self, Outputs, RunError};
use invariance_report::RunRecord;
use invariance_sim::{LawSpec, Scenario};
use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::{Path, PathBuf};

/// Why a scenario run stopped; turned into a Python exception once the GIL is
/// held again.
enum Failure {
    Scenario(invariance_sim::ScenarioError),
    Run(RunError),
}

impl From<Failure> for PyErr {
    fn from(failure: Failure) -> Self {
        match failure {
            Failure::Scenario(e) => errors::scenario(e),
            Failure::Run(RunError::Simulation { scenario, error }) => {
                errors::simulation(&scenario, error)
            }
            Failure::Run(RunError::Run {
                variant,
                law,
                error,
            }) => errors::simulation(&format!("variant {variant}, law {law}"), error),
            Failure::Run(RunError::Report(e)) => errors::report(e),
            Failure::Run(directory @ RunError::Directory { .. }) => {
                PyOSError::new_err(directory.to_string())
            }
        }
    }
}

/// Every variant with every law of the file at `path`, through the pipeline of
/// `invctl run`; with `out`, its files too.
fn run(path: &Path, out: Option<Outputs>) -> Result<Vec<RunRecord>, Failure> {
    let scenario = Scenario::from_path(path).map_err(Failure::Scenario)?;
    pipeline::run_scenario(&scenario, out.as_ref(), &mut ())
        .map(|summary| summary.records)
        .map_err(Failure::Run)
}

/// A JSON value as a Python object: the records become the dictionaries that
/// `metrics.json` holds, with the same keys and numbers.
pub(crate) fn to_python<'py>(
    py: Python<'py>,
    value: &serde_json::Value,
) -> PyResult<Bound<'py, PyAny>> {
    use pyo3::IntoPyObjectExt;
    use serde_json::Value;
    match value {
        Value::Null => Ok(py.None().into_bound(py)),
        Value::Bool(b) => b.into_bound_py_any(py),
        Value::Number(n) => match (n.as_u64(), n.as_i64(), n.as_f64()) {
            (Some(u), _, _) => u.into_bound_py_any(py),
            (None, Some(i), _) => i.into_bound_py_any(py),
            (None, None, f) => f.unwrap_or(f64::NAN).into_bound_py_any(py),
        },
        Value::String(s) => s.into_bound_py_any(py),
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(to_python(py, item)?)?;
            }
            Ok(list.into_any())
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, v) in map {
                dict.set_item(k, to_python(py, v)?)?;
            }
            Ok(dict.into_any())
        }
    }
}

/// Runs every variant of the scenario file at `path` with every law, through
/// the pipeline of `invctl run`, and returns one dict per run with the keys of
/// metrics.json: scenario, variant, law and every metric.
///
/// With `out`, writes what `invctl run` writes into that directory (created if
/// missing): metrics.json, summary.md, VARIANT-LAW.csv per run (unless
/// csv=False) and the figures, a robot arm's included (unless figures=False).
/// The GIL is released while it runs.
///
/// Raises FileNotFoundError, ScenarioError (a ValueError) for an invalid file,
/// InvarianceError when a simulation fails, OSError when a file cannot be
/// written.
#[pyfunction]
#[pyo3(signature = (path, out = None, *, csv = true, figures = true))]
pub fn run_scenario<'py>(
    py: Python<'py>,
    path: PathBuf,
    out: Option<PathBuf>,
    csv: bool,
    figures: bool,
) -> PyResult<Bound<'py, PyList>> {
    let records = py.detach(|| {
        let outputs = out.map(|dir| Outputs { dir, csv, figures });
        run(&path, outputs)
    })?;
    let list = PyList::empty(py);
    for record in &records {
        let value = serde_json::to_value(record)
            .map_err(|e| errors::InvarianceError::new_err(e.to_string()))?;
        list.append(to_python(py, &value)?)?;
    }
    Ok(list)
}

/// Checks the scenario file at `path` as `invctl check` does: parsed, validated,
/// built and its first samples run with every law; returns {"name", "variants",
/// "laws", "samples", "warnings"}, the warnings those `invctl check` prints
/// (what input limits cannot brake, deprecated names).
///
/// Raises FileNotFoundError or ScenarioError (a ValueError) naming the file,
/// the field and the value, or the variant and the law whose first samples do
/// not run.
#[pyfunction]
pub fn check_scenario<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let scenario = py
        .detach(|| pipeline::check_scenario(&path))
        .map_err(errors::scenario)?;
    let samples = scenario
        .simulation()
        .map_err(|e| errors::simulation(scenario.name(), e))?
        .samples();
    let dict = PyDict::new(py);
    dict.set_item("name", scenario.name())?;
    let variants: Vec<String> = scenario.variants().into_iter().map(|v| v.name).collect();
    dict.set_item("variants", variants)?;
    let laws: Vec<&str> = scenario.laws().iter().map(LawSpec::name).collect();
    dict.set_item("laws", laws)?;
    dict.set_item("samples", samples)?;
    dict.set_item("warnings", scenario.warnings().to_vec())?;
    Ok(dict)
}
