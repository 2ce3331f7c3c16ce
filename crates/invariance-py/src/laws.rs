//! The corrective laws as Python classes, each holding the library's law with its
//! parameters; a filter takes one of them or a law's name.

use crate::errors;
use invariance_control::{
    fitted_pole as library_fitted_pole, CbfQpLaw, ChatteringReductionLaw, CorrectiveLaw,
    EulerLookAheadLaw, SmoothBrakingLaw, StandardLaw,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

/// The law type every filter runs.
pub type DynLaw = Box<dyn CorrectiveLaw + Send + Sync>;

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

/// The law of a filter from a law object or a name with default parameters.
///
/// # Errors
/// `ValueError` for an unknown name, `TypeError` for anything else.
pub fn law_from_python(law: &Bound<'_, PyAny>) -> PyResult<DynLaw> {
    if let Ok(name) = law.extract::<String>() {
        return match name.as_str() {
            "standard" => Ok(Box::new(StandardLaw::new())),
            "euler" => Ok(Box::new(EulerLookAheadLaw::new())),
            "novel" => Ok(Box::new(ChatteringReductionLaw::new())),
            "cbf_qp" => Ok(Box::new(CbfQpLaw::default())),
            "smooth" => Ok(Box::new(SmoothBrakingLaw::default())),
            other => Err(PyValueError::new_err(format!(
                "unknown law {other:?}: expected \"standard\", \"euler\", \"novel\", \"cbf_qp\" \
                 or \"smooth\""
            ))),
        };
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
        "law must be a law name or one of StandardLaw, EulerLookAheadLaw, \
         ChatteringReductionLaw, CbfQpLaw, SmoothBrakingLaw; got {}",
        law.get_type().name()?
    )))
}
