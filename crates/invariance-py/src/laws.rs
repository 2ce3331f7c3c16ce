//! The corrective laws as Python classes, each holding the library's law with its
//! parameters, and every law of the library's registry by name (`law(name,
//! **parameters)`, `laws()`); a filter takes a law object or a law's name.

use crate::errors;
use invariance_control::{
    build_law, fitted_pole as library_fitted_pole, laws::registry::LAWS, CbfQpLaw,
    ChatteringReductionLaw, CorrectiveLaw, EulerLookAheadLaw, ParameterKind, ParameterValue,
    SmoothBrakingLaw, StandardLaw,
};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict};

/// The law type every filter runs.
pub use invariance_control::DynLaw;

/// Standard invariance control (13)(17)(18) (SPEC 3): the baseline, which
/// chatters at the boundaries.
#[pyclass(name = "StandardLaw", module = "invariance_control", frozen)]
#[derive(Clone)]
pub struct PyStandardLaw(StandardLaw);

#[pymethods]
impl PyStandardLaw {
    #[new]
    fn new() -> Self {
        Self(StandardLaw::new())
    }

    /// The law's name in scenario files and reports: "standard".
    #[getter]
    fn name(&self) -> &'static str {
        self.0.name()
    }

    fn __repr__(&self) -> &'static str {
        "StandardLaw()"
    }
}

/// The reconstruction of the earlier chattering reduction [9] (SPEC 5): an
/// Euler look-ahead with the adapted parameter gamma * (alpha_1 + alpha_2 *
/// (1 - exp(-k d))). Defaults are the paper's (Table I).
#[pyclass(name = "EulerLookAheadLaw", module = "invariance_control", frozen)]
#[derive(Clone)]
pub struct PyEulerLookAheadLaw(EulerLookAheadLaw);

#[pymethods]
impl PyEulerLookAheadLaw {
    #[new]
    #[pyo3(signature = (alpha_1 = 0.25, alpha_2 = 0.75, k = 50.0))]
    fn new(alpha_1: f64, alpha_2: f64, k: f64) -> PyResult<Self> {
        EulerLookAheadLaw::with_parameters(alpha_1, alpha_2, k)
            .map(Self)
            .map_err(errors::control)
    }

    /// The law's name in scenario files and reports: "euler".
    #[getter]
    fn name(&self) -> &'static str {
        self.0.name()
    }

    /// (alpha_1, alpha_2, k).
    #[getter]
    fn parameters(&self) -> (f64, f64, f64) {
        self.0.parameters()
    }

    fn __repr__(&self) -> String {
        let (alpha_1, alpha_2, k) = self.0.parameters();
        format!("EulerLookAheadLaw(alpha_1={alpha_1:?}, alpha_2={alpha_2:?}, k={k:?})")
    }
}

/// The chattering-reduction law (26) with the iterative active set (28)
/// (SPEC 4): keeps the continuous output non-positive between the samples
/// (Proposition 2).
#[pyclass(name = "ChatteringReductionLaw", module = "invariance_control", frozen)]
#[derive(Clone)]
pub struct PyChatteringReductionLaw(ChatteringReductionLaw);

#[pymethods]
impl PyChatteringReductionLaw {
    #[new]
    fn new() -> Self {
        Self(ChatteringReductionLaw::new())
    }

    /// The law's name in scenario files and reports: "novel".
    #[getter]
    fn name(&self) -> &'static str {
        self.0.name()
    }

    fn __repr__(&self) -> &'static str {
        "ChatteringReductionLaw()"
    }
}

/// The control-barrier-function QP baseline: min ||u - u_no||^2 subject to the
/// exponential barrier condition of every constraint with its pole at -lam
/// (rad/s), solved by the library's dense QP at every sample. `lam` is one number
/// or one per constraint; `reuse_solver` starts each sample from the last one's
/// active set.
#[pyclass(name = "CbfQpLaw", module = "invariance_control", frozen)]
pub struct PyCbfQpLaw {
    law: CbfQpLaw,
    poles: Poles,
}

#[pymethods]
impl PyCbfQpLaw {
    #[new]
    #[pyo3(signature = (lam = None, *, reuse_solver = false))]
    fn new(lam: Option<&Bound<'_, PyAny>>, reuse_solver: bool) -> PyResult<Self> {
        let default = CbfQpLaw::default().pole(0).unwrap_or(f64::NAN);
        let poles = Poles::from_python(lam, default)?;
        let law = match &poles {
            Poles::Uniform(one) => CbfQpLaw::new(*one),
            Poles::PerConstraint(many) => CbfQpLaw::with_poles(many),
        }
        .map_err(errors::control)?;
        Ok(Self {
            law: if reuse_solver {
                law.reusing_solver()
            } else {
                law
            },
            poles,
        })
    }

    /// The law's name in scenario files and reports: "cbf_qp".
    #[getter]
    fn name(&self) -> &'static str {
        self.law.name()
    }

    /// Whether one QP solver is kept between samples.
    #[getter]
    fn reuse_solver(&self) -> bool {
        self.law.reuses_solver()
    }

    fn __repr__(&self) -> String {
        format!(
            "CbfQpLaw(lam={}, reuse_solver={})",
            self.poles.repr(),
            if self.law.reuses_solver() {
                "True"
            } else {
                "False"
            }
        )
    }
}

/// The barrier poles of a law: one number for every constraint or a sequence
/// with one per constraint (its length checked against the constraints at
/// every sample).
enum Poles {
    Uniform(f64),
    PerConstraint(Vec<f64>),
}

impl Poles {
    /// `lam` as a number or a sequence, `default` when absent.
    fn from_python(lam: Option<&Bound<'_, PyAny>>, default: f64) -> PyResult<Self> {
        match lam {
            None => Ok(Self::Uniform(default)),
            Some(lam) => match lam.extract::<f64>() {
                Ok(lambda) => Ok(Self::Uniform(lambda)),
                Err(_) => Ok(Self::PerConstraint(
                    crate::arrays::vector(lam, "lam")?.as_slice().to_vec(),
                )),
            },
        }
    }

    fn repr(&self) -> String {
        match self {
            Self::Uniform(one) => format!("{one:?}"),
            Self::PerConstraint(many) => format!("{many:?}"),
        }
    }
}

/// Smooth braking (SPEC 9, the project's law beyond the paper): per
/// constraint the smaller of the chattering-reduction target (26) and the
/// barrier bound of (s + lam)^r, the binding constraints combined by the
/// inequality projection min ||u - u_no||^2. Keeps the guarantee of (26) and
/// approaches a boundary like a barrier filter. `lam` (rad/s) is one number or
/// one per constraint; `fitted_pole` gives the one that fits gamma.
#[pyclass(name = "SmoothBrakingLaw", module = "invariance_control", frozen)]
pub struct PySmoothBrakingLaw {
    law: SmoothBrakingLaw,
    poles: Poles,
}

#[pymethods]
impl PySmoothBrakingLaw {
    #[new]
    #[pyo3(signature = (lam = None))]
    fn new(lam: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let default = SmoothBrakingLaw::default().pole(0).unwrap_or(f64::NAN);
        let poles = Poles::from_python(lam, default)?;
        let law = match &poles {
            Poles::Uniform(one) => SmoothBrakingLaw::new(*one),
            Poles::PerConstraint(many) => SmoothBrakingLaw::with_poles(many),
        }
        .map_err(errors::control)?;
        Ok(Self { law, poles })
    }

    /// The law's name in scenario files and reports: "smooth".
    #[getter]
    fn name(&self) -> &'static str {
        self.law.name()
    }

    fn __repr__(&self) -> String {
        format!("SmoothBrakingLaw(lam={})", self.poles.repr())
    }
}

/// The barrier pole that fits gamma (SPEC 9.5): the largest lam whose barrier
/// closed loop, from rest at `distance` from the boundary, never brakes harder
/// than |gamma|, and at most 0.5 / sampling_interval.
///
/// Raises ValueError unless gamma < 0, distance > 0, sampling_interval > 0 and
/// 1 <= relative_degree <= 4.
#[pyfunction]
pub fn fitted_pole(
    gamma: f64,
    relative_degree: usize,
    distance: f64,
    sampling_interval: f64,
) -> PyResult<f64> {
    library_fitted_pole(gamma, relative_degree, distance, sampling_interval)
        .map_err(errors::control)
}

/// A law of the library's registry with its parameters, as `law(name,
/// **parameters)` makes it: a filter builds its own copy of the law from it.
#[pyclass(name = "RegisteredLaw", module = "invariance_control", frozen)]
pub struct PyLaw {
    name: String,
    arguments: Vec<(String, ParameterValue)>,
}

impl PyLaw {
    fn build(&self) -> PyResult<DynLaw> {
        let arguments: Vec<(&str, ParameterValue)> = self
            .arguments
            .iter()
            .map(|(name, value)| (name.as_str(), value.clone()))
            .collect();
        build_law(&self.name, &arguments).map_err(errors::control)
    }
}

#[pymethods]
impl PyLaw {
    /// The law's name in scenario files and reports.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    fn __repr__(&self) -> String {
        let arguments: Vec<String> = self
            .arguments
            .iter()
            .map(|(name, value)| match value {
                ParameterValue::Number(v) => format!("{}={v:?}", parameter_python_name(name)),
                ParameterValue::Numbers(v) => format!("{}={v:?}", parameter_python_name(name)),
                ParameterValue::Flag(v) => format!(
                    "{}={}",
                    parameter_python_name(name),
                    if *v { "True" } else { "False" }
                ),
            })
            .collect();
        format!(
            "law({:?}{}{})",
            self.name,
            if arguments.is_empty() { "" } else { ", " },
            arguments.join(", ")
        )
    }
}

/// A Python keyword as the registry's parameter name: `lam` stands for `lambda`,
/// which is a Python keyword.
fn parameter_name(keyword: &str) -> &str {
    if keyword == "lam" {
        "lambda"
    } else {
        keyword
    }
}

/// A keyword argument's value: a bool is a flag, a number a number, anything
/// else a sequence of numbers.
fn parameter_value(value: &Bound<'_, PyAny>, name: &str) -> PyResult<ParameterValue> {
    if value.is_instance_of::<PyBool>() {
        return Ok(ParameterValue::Flag(value.extract()?));
    }
    if let Ok(number) = value.extract::<f64>() {
        return Ok(ParameterValue::Number(number));
    }
    Ok(ParameterValue::Numbers(
        crate::arrays::vector(value, name)?.as_slice().to_vec(),
    ))
}

/// The law called `name` in scenario files, with its parameters by keyword:
/// `law("euler", alpha_1=0.3)`, `law("cbf_qp", lam=20.0)`, `law("smooth",
/// lam=[3.0, 1.7])` (`lam` is the `lambda` of scenario files). Every law the
/// library registers is available by name; `laws()` lists them with their
/// parameters.
///
/// Raises ValueError for an unknown name or parameter, a value of the wrong kind
/// or out of range, with the library's message.
#[pyfunction]
#[pyo3(signature = (name, **parameters))]
pub fn law(name: &str, parameters: Option<&Bound<'_, PyDict>>) -> PyResult<PyLaw> {
    let mut arguments = Vec::new();
    if let Some(parameters) = parameters {
        for (key, value) in parameters.iter() {
            let key: String = key.extract()?;
            let name = parameter_name(&key).to_string();
            let value = parameter_value(&value, &key)?;
            arguments.push((name, value));
        }
    }
    let law = PyLaw {
        name: name.to_string(),
        arguments,
    };
    // Built once here, so that a bad argument fails where it is written.
    law.build()?;
    Ok(law)
}

/// The laws of the library's registry: a dict from each name to its one-line
/// summary and its parameters, `{name: (summary, [(parameter, kind, required,
/// doc), ...])}`, kind one of "number", "per_constraint", "flag".
#[pyfunction]
pub fn laws(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let out = PyDict::new(py);
    for entry in LAWS {
        let parameters: Vec<(&str, &str, bool, &str)> = entry
            .parameters
            .iter()
            .map(|p| {
                let kind = match p.kind {
                    ParameterKind::Number => "number",
                    ParameterKind::PerConstraint => "per_constraint",
                    ParameterKind::Flag => "flag",
                };
                (parameter_python_name(p.name), kind, p.required, p.doc)
            })
            .collect();
        out.set_item(entry.name, (entry.summary, parameters))?;
    }
    Ok(out)
}

/// The Python keyword of a registry parameter (`lambda` is written `lam`).
fn parameter_python_name(name: &str) -> &str {
    if name == "lambda" {
        "lam"
    } else {
        name
    }
}

/// The gamma a barrier pole corresponds to (SPEC 9.5), the inverse of
/// `fitted_pole`: the peak braking -c_r distance lam^r of the barrier's closed
/// loop from rest at `distance` from the boundary (relative degree 2 and up).
///
/// Raises ValueError unless lam > 0, distance > 0 and 2 <= relative_degree.
#[pyfunction]
pub fn fitted_gamma(lam: f64, relative_degree: usize, distance: f64) -> PyResult<f64> {
    invariance_control::fitted_gamma(lam, relative_degree, distance).map_err(errors::control)
}

/// The law of a filter from a law object or a name with default parameters.
///
/// # Errors
/// `ValueError` for an unknown name, `TypeError` for anything else.
pub fn law_from_python(law: &Bound<'_, PyAny>) -> PyResult<DynLaw> {
    if let Ok(name) = law.extract::<String>() {
        return build_law(&name, &[]).map_err(errors::control);
    }
    if let Ok(l) = law.cast::<PyLaw>() {
        return l.get().build();
    }
    if let Ok(l) = law.cast::<PyStandardLaw>() {
        return Ok(Box::new(l.get().0));
    }
    if let Ok(l) = law.cast::<PyEulerLookAheadLaw>() {
        return Ok(Box::new(l.get().0));
    }
    if let Ok(l) = law.cast::<PyChatteringReductionLaw>() {
        return Ok(Box::new(l.get().0));
    }
    if let Ok(l) = law.cast::<PyCbfQpLaw>() {
        return Ok(Box::new(l.get().law.clone()));
    }
    if let Ok(l) = law.cast::<PySmoothBrakingLaw>() {
        return Ok(Box::new(l.get().law.clone()));
    }
    Err(PyTypeError::new_err(format!(
        "law must be a law name, law(name, ...) or one of StandardLaw, EulerLookAheadLaw, \
         ChatteringReductionLaw, CbfQpLaw, SmoothBrakingLaw; got {}",
        law.get_type().name()?
    )))
}
