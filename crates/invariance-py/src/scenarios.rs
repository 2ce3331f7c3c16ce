//! Scenario files from Python: what `invctl run` and `invctl check` do, with the
//! GIL released while the simulations run.

use crate::errors;
use invariance_report::{
    draw_fig3, draw_variant_figures, write_metrics_json, write_run_csv, write_summary, FigureRun,
    RunRecord,
};
use invariance_sim::{LawSpec, Scenario, SimError, Trace, Variant};
use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::{Path, PathBuf};

/// Why a scenario run stopped; turned into a Python exception once the GIL is
/// held again.
enum RunError {
    Scenario(invariance_sim::ScenarioError),
    Simulation(String, SimError),
    Report(invariance_report::ReportError),
    Directory(PathBuf, std::io::Error),
}

impl From<RunError> for PyErr {
    fn from(error: RunError) -> Self {
        match error {
            RunError::Scenario(e) => errors::scenario(e),
            RunError::Simulation(context, e) => errors::simulation(&context, e),
            RunError::Report(e) => errors::report(e),
            RunError::Directory(path, e) => PyOSError::new_err(format!(
                "cannot create the output directory {}: {e}",
                path.display()
            )),
        }
    }
}

impl From<invariance_report::ReportError> for RunError {
    fn from(error: invariance_report::ReportError) -> Self {
        RunError::Report(error)
    }
}

/// One (variant, law) run end to end: the simulation layer's own function, so
/// that it runs what `invctl run` runs.
fn run_one(scenario: &Scenario, variant: &Variant, law: &LawSpec) -> Result<Trace, SimError> {
    scenario.run(variant, law, &mut |_| {})
}

/// What to write besides the metrics.
struct Outputs<'a> {
    dir: &'a Path,
    csv: bool,
    figures: bool,
}

/// Every variant with every law; with `out`, the files of `invctl run`.
fn run(path: &Path, out: Option<Outputs<'_>>) -> Result<Vec<RunRecord>, RunError> {
    let scenario = Scenario::from_path(path).map_err(RunError::Scenario)?;
    if let Some(out) = &out {
        std::fs::create_dir_all(out.dir)
            .map_err(|e| RunError::Directory(out.dir.to_path_buf(), e))?;
    }
    let figures = out.as_ref().is_some_and(|o| o.figures);
    let mut records = Vec::new();
    let mut figure_runs = Vec::new();
    let variants = scenario.variants();
    for variant in &variants {
        let context = |law: &LawSpec| format!("variant {}, law {}", variant.name, law.name());
        let mut runs = Vec::new();
        for law in scenario.laws() {
            let trace = run_one(&scenario, variant, law)
                .map_err(|e| RunError::Simulation(context(law), e))?;
            let arm = scenario
                .arm_metrics(variant, &trace)
                .map_err(|e| RunError::Simulation(context(law), e))?;
            records.push(RunRecord {
                arm,
                scenario: scenario.name().to_string(),
                variant: variant.name.clone(),
                law: law.name().to_string(),
                metrics: trace.metrics(),
            });
            if let Some(out) = out.as_ref().filter(|o| o.csv) {
                let file = out.dir.join(format!("{}-{}.csv", variant.name, law.name()));
                write_run_csv(&file, &trace)?;
            }
            if figures {
                let run = FigureRun::from_trace(law.name(), &trace);
                runs.push(match scenario.file().plant.robot() {
                    Some(_) => run.with_joint_torques(),
                    None => run,
                });
            }
        }
        if let Some(out) = out.as_ref().filter(|o| o.figures) {
            draw_variant_figures(out.dir, &variant.name, &variant.constraints, &runs)?;
            figure_runs.push((variant, runs));
        }
    }
    if let Some(out) = &out {
        if out.figures {
            let combined: Vec<_> = figure_runs
                .iter()
                .map(|(v, runs)| (v.name.as_str(), v.constraints.as_slice(), runs.as_slice()))
                .collect();
            draw_fig3(out.dir, &combined)?;
        }
        write_metrics_json(&out.dir.join("metrics.json"), &records)?;
        write_summary(
            &out.dir.join("summary.md"),
            &format!("Scenario {}", scenario.name()),
            &records,
        )?;
    }
    Ok(records)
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

/// Runs every variant of the scenario file at `path` with every law, as
/// `invctl run` does, and returns one dict per run with the keys of
/// metrics.json: scenario, variant, law, max_violation, corrective_steps,
/// switches, total_variation_u, rms_tracking, step_time_median_s,
/// step_time_p99_s, step_time_max_s.
///
/// With `out`, writes what `invctl run` writes into that directory (created if
/// missing): metrics.json, summary.md, VARIANT-LAW.csv per run (unless
/// csv=False) and the figures (unless figures=False). The GIL is released
/// while it runs.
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
        let outputs = out.as_deref().map(|dir| Outputs { dir, csv, figures });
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

/// Checks the scenario file at `path` without running it, as `invctl check`
/// does; returns {"name", "variants", "laws", "samples"}.
///
/// Raises FileNotFoundError or ScenarioError (a ValueError) naming the file,
/// the field and the value.
#[pyfunction]
pub fn check_scenario<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let scenario = py
        .detach(|| Scenario::from_path(&path))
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
    Ok(dict)
}
