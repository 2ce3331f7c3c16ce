//! The filters: [`PyFilter`] evaluates a constraint model at the plant state;
//! [`PyOutputFilter`] takes the output states and pseudo-input rows that the
//! caller computed with their own dynamics.

use crate::arrays::{vector, write_command, Real};
use crate::errors;
use crate::laws::{law_from_python, DynLaw};
use crate::models::{DynModel, PyLinearConstraints};
use crate::position::PyPositionConstraints;
use crate::report::PyReport;
use crate::robot_constraints::PyRobotConstraints;
use invariance_control::ModelErrorBound;
use invariance_control::{
    ConstantModelError, ConstraintModel, ConstraintOutputs, DynConstraintModel, InputLimits,
    InvarianceFilter, Measurement, ObstacleState, OffsetState, OutputFilter, TightenedConstraints,
};
use invariance_sim::scenario::plants::robot::robot_model_error;
use invariance_sim::scenario::true_plant::sum_of_bounds;
use invariance_sim::scenario::ModelErrorSpec;
use numpy::PyArray1;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Most plant inputs a filter accepts from Python. The library's workspace holds
/// one Gram matrix per active-set size `1..=m`, about `m^3 / 3` numbers, so an
/// unbounded `m` would let an argument exhaust the memory and abort the
/// interpreter; 256 inputs take 45 MB.
pub const MAX_INPUTS: usize = 256;

/// Most constraints a filter accepts from Python (the buffers hold `l * m` rows).
pub const MAX_CONSTRAINTS: usize = 100_000;

/// Checks the size of a filter before its buffers are allocated.
fn check_size(input_dim: usize, constraints: usize) -> PyResult<()> {
    if input_dim > MAX_INPUTS {
        return Err(PyValueError::new_err(format!(
            "input_dim = {input_dim}: at most {MAX_INPUTS} plant inputs are supported"
        )));
    }
    if constraints > MAX_CONSTRAINTS {
        return Err(PyValueError::new_err(format!(
            "{constraints} constraints: at most {MAX_CONSTRAINTS} are supported"
        )));
    }
    Ok(())
}

/// The model of a filter from a Python model object, checked for its size.
fn model_from_python(model: &Bound<'_, PyAny>) -> PyResult<DynModel> {
    if let Ok(linear) = model.cast::<PyLinearConstraints>() {
        let inner = &linear.get().inner;
        check_size(inner.input_dim(), inner.len())?;
        return Ok(DynConstraintModel::new(inner.clone()));
    }
    if let Ok(robot) = model.cast::<PyRobotConstraints>() {
        let robot = robot.try_borrow()?;
        let inner = robot.model()?;
        check_size(inner.input_dim(), inner.constraints().len())?;
        return Ok(DynConstraintModel::new(inner.clone()));
    }
    if let Ok(position) = model.cast::<PyPositionConstraints>() {
        let position = position.try_borrow()?;
        let (inputs, constraints) = position.sizes();
        check_size(inputs, constraints)?;
        return position.model();
    }
    Err(PyTypeError::new_err(format!(
        "model must be a constraint model (LinearConstraints from cartesian_robot() or \
         linear(), RobotConstraints or PositionConstraints), got {}",
        model.get_type().name()?
    )))
}

/// The bound of a Python `model_error` argument (SPEC 14): a number or one per
/// constraint (`ConstantModelError`), or a dict with the keys of a scenario
/// file's `model_error` (`constant`, `gain`, and on a `RobotConstraints` model
/// `payload = {"link", "mass", "point" | "lower" + "upper"}` and
/// `relative_inertia`), whose sources add; the command-dependent ones are
/// evaluated at the filter's command (SPEC 14.6).
fn model_error_from_python(
    model: &Bound<'_, PyAny>,
    value: &Bound<'_, PyAny>,
    rows: usize,
) -> PyResult<Box<dyn ModelErrorBound>> {
    if let Ok(dict) = value.cast::<PyDict>() {
        let json: String = value
            .py()
            .import("json")?
            .call_method1("dumps", (dict,))
            .map_err(|e| {
                PyValueError::new_err(format!(
                    "model_error: the dict must hold numbers, lists and dicts only ({e})"
                ))
            })?
            .extract()?;
        let spec: ModelErrorSpec = serde_json::from_str(&json)
            .map_err(|e| PyValueError::new_err(format!("model_error: {e}")))?;
        let robot = match model.cast::<PyRobotConstraints>() {
            Ok(robot) => Some(robot.try_borrow()?.robot()),
            Err(_) => None,
        };
        let bound = match robot {
            // The Python robot model's drift has no joint damping (the plant
            // adds D q'), so neither does the bound's.
            Some(robot) => robot_model_error(&robot, vec![0.0; robot.dof()], &spec, rows),
            None if spec.payload.is_some() || spec.relative_inertia.is_some() => {
                return Err(PyValueError::new_err(
                    "model_error: payload and relative_inertia are a robot's; the model must \
                     be a RobotConstraints",
                ));
            }
            None => spec
                .common_bounds(rows)
                .and_then(|bounds| sum_of_bounds(bounds, rows)),
        };
        return bound.map_err(|e| errors::simulation("model_error", e));
    }
    let eps = match value.extract::<f64>() {
        Ok(eps) => vec![eps; rows],
        Err(_) => vector(value, "model_error")?.as_slice().to_vec(),
    };
    if eps.len() != rows {
        return Err(PyValueError::new_err(format!(
            "model_error: expected one bound per constraint ({rows}), got {}",
            eps.len()
        )));
    }
    Ok(Box::new(
        ConstantModelError::new(eps).map_err(errors::control)?,
    ))
}

/// The invariance filter: a constraint model and a corrective law with their
/// buffers, one call per sample.
///
/// `law` is a law object (`ChatteringReductionLaw()`, `StandardLaw()`,
/// `EulerLookAheadLaw(...)`, `CbfQpLaw(...)`, `SmoothBrakingLaw(...)`, or
/// `law(name, **parameters)` for any law the library registers) or a name with
/// default parameters ("novel", "standard", "euler", "cbf_qp", "smooth"; `laws()`
/// lists them).
/// `input_limits=(lower, upper)` bounds the command (see `set_input_limits`).
/// `model_error` declares a bound on the model's error (SPEC 14): a number or
/// one per constraint, or a dict with the keys of a scenario file's
/// `model_error`: `constant`, `gain` (a relative error of the input gain), and
/// on a `RobotConstraints` model `payload={"link": ..., "mass": ..., "point":
/// [...]}` (or `"lower"`, `"upper"` corners of a box of points) and
/// `relative_inertia`; the sources add, and those that grow with the command
/// are evaluated at the filter's own command (SPEC 14.6). `actuation_delay`
/// predicts through one sample of delay (SPEC 14.3); `constraint_margin`
/// tightens every constraint (SPEC 12).
/// The filter keeps its own copy of the model and the law.
#[pyclass(name = "Filter", module = "invariance_control")]
pub struct PyFilter {
    inner: InvarianceFilter<DynModel, DynLaw>,
}

/// The two sides `(lower, upper)` of a box of input limits.
type Bounds<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// The box of `lower`, `upper` for a filter, checked by the library.
fn input_limits(lower: &Bound<'_, PyAny>, upper: &Bound<'_, PyAny>) -> PyResult<InputLimits> {
    let lower = vector(lower, "lower")?.as_slice().to_vec();
    let upper = vector(upper, "upper")?.as_slice().to_vec();
    InputLimits::new(lower, upper).map_err(errors::control)
}

#[pymethods]
impl PyFilter {
    #[new]
    #[pyo3(signature = (
        model, law, *, input_limits = None, model_error = None, actuation_delay = false,
        constraint_margin = None
    ))]
    fn new(
        model: &Bound<'_, PyAny>,
        law: &Bound<'_, PyAny>,
        input_limits: Option<(Bound<'_, PyAny>, Bound<'_, PyAny>)>,
        model_error: Option<&Bound<'_, PyAny>>,
        actuation_delay: bool,
        constraint_margin: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let python_model = model;
        let mut model = model_from_python(model)?;
        if let Some(margin) = constraint_margin {
            // One margin for every constraint, or one per constraint (SPEC 12).
            let margins = match margin.extract::<f64>() {
                Ok(delta) => vec![delta; model.relative_degrees().len()],
                Err(_) => vector(margin, "constraint_margin")?.as_slice().to_vec(),
            };
            model = DynConstraintModel::new(
                TightenedConstraints::new(model, margins).map_err(errors::control)?,
            );
        }
        let mut inner =
            InvarianceFilter::new(model, law_from_python(law)?).map_err(errors::control)?;
        if let Some(value) = model_error {
            let rows = inner.outputs().len();
            inner = inner.with_model_error(model_error_from_python(python_model, value, rows)?);
        }
        if actuation_delay {
            inner = inner.with_actuation_delay();
        }
        if let Some((lower, upper)) = input_limits {
            inner
                .set_input_limits(Some(self::input_limits(&lower, &upper)?))
                .map_err(errors::control)?;
        }
        Ok(Self { inner })
    }

    /// Sets the box lower <= u <= upper on the command (SPEC 10; `inf`, `-inf`
    /// for no limit on a side), or removes it when both are None. A command of
    /// the law inside the box is unchanged; one outside becomes the QP (16) with
    /// the box, and `report()` says when the box could not meet the targets.
    ///
    /// Raises ValueError for wrong lengths, NaN or lower > upper.
    #[pyo3(signature = (lower = None, upper = None))]
    fn set_input_limits(
        &mut self,
        lower: Option<&Bound<'_, PyAny>>,
        upper: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let limits = match (lower, upper) {
            (None, None) => None,
            (Some(lower), Some(upper)) => Some(input_limits(lower, upper)?),
            _ => {
                return Err(PyValueError::new_err(
                    "give both lower and upper, or neither to remove the limits",
                ))
            }
        };
        self.inner.set_input_limits(limits).map_err(errors::control)
    }

    /// The declared bound eps_i on the model error of every constraint's pseudo
    /// input, |z_true - (a u + b)| <= eps_i (SPEC 14.1; zeros without one), that
    /// the law ran on at the last sample: every law runs on b + eps, so its
    /// targets hold for every plant within the bound. For a bound that depends
    /// on the command, the settled round's, and zeros where the sample fell back
    /// to the plain law's command (SPEC 14.6; model_error_at_command is then
    /// positive and the report withholds the guarantee).
    #[getter]
    fn model_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.model_error())
    }

    /// The declared bound evaluated at the last sample's command (SPEC 14.6):
    /// at most `model_error` where the rounds of a command-dependent bound
    /// settled; where it is larger, `report().guarantee_loss` says "model_error".
    #[getter]
    fn model_error_at_command<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.model_error_at_command())
    }

    /// Whether the filter predicts through one sample of actuation delay (SPEC
    /// 14.3): the command computed at t_k acts from t_(k+1) on.
    #[getter]
    fn actuation_delay(&self) -> bool {
        self.inner.has_actuation_delay()
    }

    /// The input limits as (lower, upper) arrays, or None.
    #[getter]
    fn input_limits<'py>(&self, py: Python<'py>) -> Option<Bounds<'py>> {
        self.inner.input_limits().map(|limits| {
            (
                PyArray1::from_slice(py, limits.lower()),
                PyArray1::from_slice(py, limits.upper()),
            )
        })
    }

    /// One sample at time t (s), for constraints that move (SPEC 11); for a
    /// model that does not move, the same as `step`.
    ///
    /// Raises ValueError as `step`, and for a non-finite t.
    #[pyo3(signature = (t, x, u_nominal, dt, out = None))]
    fn step_at<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        x: &Bound<'py, PyAny>,
        u_nominal: &Bound<'py, PyAny>,
        dt: f64,
        out: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let x = vector(x, "x")?;
        let u_nominal = vector(u_nominal, "u_nominal")?;
        let command = self
            .inner
            .step_at(t, x.as_slice(), u_nominal.as_slice(), dt)
            .map_err(errors::control)?;
        drop((x, u_nominal));
        write_command(py, command, out)
    }

    /// One sample: the measured state x (length n), the nominal command
    /// u_nominal (length m) and the sampling interval dt > 0. Returns the command
    /// to hold over the next interval, written into `out` (a float64 array of
    /// length m) when given.
    ///
    /// Raises ValueError for wrong lengths, non-finite values or dt <= 0, and
    /// InvarianceError if the corrective command overflows or the constraints
    /// move (call `step_at` with the sample's time then).
    #[pyo3(signature = (x, u_nominal, dt, out = None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        u_nominal: &Bound<'py, PyAny>,
        dt: f64,
        out: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let x = vector(x, "x")?;
        let u_nominal = vector(u_nominal, "u_nominal")?;
        let command = self
            .inner
            .step(x.as_slice(), u_nominal.as_slice(), dt)
            .map_err(errors::control)?;
        // The inputs are read: `out` may now be written even if it aliases one.
        drop((x, u_nominal));
        write_command(py, command, out)
    }

    /// Sets what a sensor measured of the obstacle of constraint `row` (a
    /// keep-out sphere or a keep-in ball) at time t (SPEC 13): its centre, and
    /// its velocity and acceleration (default zero), in the model's coordinates
    /// (a robot's base frame). Until the next measurement the filter predicts the
    /// centre with constant acceleration; step with `step_at` at the sample time.
    /// Allocates nothing in the library.
    ///
    /// Raises ValueError for a row out of range or of another kind, vectors that
    /// are not 3 (or the position's axes) finite numbers, or a non-finite t.
    #[pyo3(signature = (row, position, velocity = None, acceleration = None, *, t = 0.0))]
    fn set_obstacle(
        &mut self,
        row: usize,
        position: &Bound<'_, PyAny>,
        velocity: Option<&Bound<'_, PyAny>>,
        acceleration: Option<&Bound<'_, PyAny>>,
        t: f64,
    ) -> PyResult<()> {
        let state = ObstacleState {
            time: t,
            position: padded(position, "position")?,
            velocity: velocity.map_or(Ok([0.0; 3]), |v| padded(v, "velocity"))?,
            acceleration: acceleration.map_or(Ok([0.0; 3]), |a| padded(a, "acceleration"))?,
        };
        self.inner
            .set_measurement(row, &Measurement::Obstacle(state))
            .map_err(errors::control)
    }

    /// Sets the measured offset of the plane of constraint `row` at time t, with
    /// its rate and acceleration (default zero), as `set_obstacle` (SPEC 13):
    /// `d` of `n . p + d <= 0` (a robot plane: `n . p <= d` along its unit
    /// normal).
    ///
    /// Raises ValueError as `set_obstacle`.
    #[pyo3(signature = (row, offset, rate = 0.0, acceleration = 0.0, *, t = 0.0))]
    fn set_offset(
        &mut self,
        row: usize,
        offset: f64,
        rate: f64,
        acceleration: f64,
        t: f64,
    ) -> PyResult<()> {
        let state = OffsetState {
            time: t,
            offset,
            rate,
            acceleration,
        };
        self.inner
            .set_measurement(row, &Measurement::Offset(state))
            .map_err(errors::control)
    }

    /// Back to the model's own geometry for constraint `row` (at rest, or its
    /// planned motion).
    fn clear_measurement(&mut self, row: usize) -> PyResult<()> {
        self.inner
            .set_measurement(row, &Measurement::Clear)
            .map_err(errors::control)
    }

    /// What the law did at the last sample.
    fn report(&self) -> PyReport {
        PyReport::from(self.inner.report())
    }

    /// The last command (zeros before the first step).
    #[getter]
    fn command<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.command())
    }

    /// The law's name: "standard", "euler", "novel", "cbf_qp" or "smooth".
    #[getter]
    fn law(&self) -> &'static str {
        self.inner.law().name()
    }

    /// Dimension n of the plant state.
    #[getter]
    fn state_dim(&self) -> usize {
        self.inner.model().state_dim()
    }

    /// Number m of plant inputs.
    #[getter]
    fn input_dim(&self) -> usize {
        self.inner.model().input_dim()
    }

    fn __repr__(&self) -> String {
        format!(
            "Filter(law={:?}, state_dim={}, input_dim={}, relative_degrees={:?})",
            self.inner.law().name(),
            self.inner.model().state_dim(),
            self.inner.model().input_dim(),
            self.inner.model().relative_degrees()
        )
    }
}

/// The filter for your own dynamics: constraints declared by their relative
/// degrees r_i and parameters gamma_i on a plant with `input_dim` inputs; at
/// every sample you pass the output states xi_i = (y_i, ..., y_i^(r_i - 1)) and
/// the pseudo input z_i = a_i^T u + b_i (8) by its rows a_i and drift terms b_i.
/// `input_limits=(lower, upper)` bounds the command through the same correction
/// as `Filter` (see `set_input_limits`).
///
/// The layout of `xi` for mixed relative degrees: the output states one after
/// the other in constraint order. For constraints of relative degrees
/// (1, 2, 2), xi = [y_0, y_1, y_1', y_2, y_2'] (length 5); a is (3, m), b has
/// length 3.
#[pyclass(name = "OutputFilter", module = "invariance_control")]
pub struct PyOutputFilter {
    inner: OutputFilter<DynLaw>,
    uniform_degree: Option<usize>,
}

#[pymethods]
impl PyOutputFilter {
    #[new]
    #[pyo3(signature = (relative_degrees, gammas, input_dim, law, *, input_limits = None))]
    fn new(
        relative_degrees: Vec<i64>,
        gammas: &Bound<'_, PyAny>,
        input_dim: i64,
        law: &Bound<'_, PyAny>,
        input_limits: Option<(Bound<'_, PyAny>, Bound<'_, PyAny>)>,
    ) -> PyResult<Self> {
        let degrees = relative_degrees
            .iter()
            .enumerate()
            .map(|(i, &r)| {
                usize::try_from(r).map_err(|_| {
                    PyValueError::new_err(format!(
                        "relative_degrees[{i}] must be a positive integer, got {r}"
                    ))
                })
            })
            .collect::<PyResult<Vec<usize>>>()?;
        let input_dim = usize::try_from(input_dim).map_err(|_| {
            PyValueError::new_err(format!("input_dim must be positive, got {input_dim}"))
        })?;
        check_size(input_dim, degrees.len())?;
        let gammas = crate::arrays::per_constraint(gammas, "gammas", degrees.len())?;
        let outputs =
            ConstraintOutputs::new(input_dim, &degrees, &gammas).map_err(errors::control)?;
        let mut filter = Self::with_outputs(law_from_python(law)?, outputs);
        if let Some((lower, upper)) = input_limits {
            filter
                .inner
                .set_input_limits(Some(self::input_limits(&lower, &upper)?))
                .map_err(errors::control)?;
        }
        Ok(filter)
    }

    /// Sets the box lower <= u <= upper on the command, or removes it when both
    /// are None, as `Filter.set_input_limits`.
    ///
    /// Raises ValueError for wrong lengths, NaN or lower > upper.
    #[pyo3(signature = (lower = None, upper = None))]
    fn set_input_limits(
        &mut self,
        lower: Option<&Bound<'_, PyAny>>,
        upper: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let limits = match (lower, upper) {
            (None, None) => None,
            (Some(lower), Some(upper)) => Some(input_limits(lower, upper)?),
            _ => {
                return Err(PyValueError::new_err(
                    "give both lower and upper, or neither to remove the limits",
                ))
            }
        };
        self.inner.set_input_limits(limits).map_err(errors::control)
    }

    /// The input limits as (lower, upper) arrays, or None.
    #[getter]
    fn input_limits<'py>(&self, py: Python<'py>) -> Option<Bounds<'py>> {
        self.inner.input_limits().map(|limits| {
            (
                PyArray1::from_slice(py, limits.lower()),
                PyArray1::from_slice(py, limits.upper()),
            )
        })
    }

    /// An output filter with the layout (relative degrees, gammas, inputs) of
    /// `model`: `model.evaluate(x)` gives its arguments.
    #[staticmethod]
    fn for_model(model: &Bound<'_, PyAny>, law: &Bound<'_, PyAny>) -> PyResult<Self> {
        let outputs = model_from_python(model)?
            .outputs()
            .map_err(errors::control)?;
        Ok(Self::with_outputs(law_from_python(law)?, outputs))
    }

    /// One sample from the constraints' outputs: xi, the output states
    /// concatenated in constraint order (length sum r_i, or shape (l, r) when every
    /// relative degree is r); a, the rows a_i^T, shape (l, m); b, the drift terms,
    /// length l; the nominal command u_nominal (length m) and dt > 0. Returns the
    /// command, written into `out` when given.
    ///
    /// Raises ValueError for wrong shapes, non-finite values or dt <= 0, and
    /// InvarianceError if the corrective command overflows.
    #[pyo3(signature = (xi, a, b, u_nominal, dt, out = None))]
    #[allow(clippy::too_many_arguments)]
    fn step_outputs<'py>(
        &mut self,
        py: Python<'py>,
        xi: &Bound<'py, PyAny>,
        a: &Bound<'py, PyAny>,
        b: &Bound<'py, PyAny>,
        u_nominal: &Bound<'py, PyAny>,
        dt: f64,
        out: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.fill(xi, a, b)?;
        let u_nominal = vector(u_nominal, "u_nominal")?;
        let command = self
            .inner
            .step(u_nominal.as_slice(), dt)
            .map_err(errors::control)?;
        drop(u_nominal);
        write_command(py, command, out)
    }

    /// What the law did at the last sample.
    fn report(&self) -> PyReport {
        PyReport::from(self.inner.report())
    }

    /// The last command (zeros before the first step).
    #[getter]
    fn command<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.command())
    }

    /// The law's name: "standard", "euler", "novel", "cbf_qp" or "smooth".
    #[getter]
    fn law(&self) -> &'static str {
        self.inner.law().name()
    }

    /// Relative degree r_i of every constraint.
    #[getter]
    fn relative_degrees(&self) -> Vec<usize> {
        self.inner.outputs().relative_degrees().to_vec()
    }

    /// Number m of plant inputs.
    #[getter]
    fn input_dim(&self) -> usize {
        self.inner.outputs().input_dim()
    }

    fn __len__(&self) -> usize {
        self.inner.outputs().len()
    }

    fn __repr__(&self) -> String {
        let outputs = self.inner.outputs();
        format!(
            "OutputFilter(law={:?}, relative_degrees={:?}, input_dim={})",
            self.inner.law().name(),
            outputs.relative_degrees(),
            outputs.input_dim()
        )
    }
}

impl PyOutputFilter {
    fn with_outputs(law: DynLaw, outputs: ConstraintOutputs) -> Self {
        let degrees = outputs.relative_degrees();
        let uniform_degree = degrees
            .first()
            .copied()
            .filter(|&r| degrees.iter().all(|&s| s == r));
        Self {
            inner: OutputFilter::new(outputs, law),
            uniform_degree,
        }
    }

    /// Copies the caller's xi, a, b into the output buffers after checking their
    /// shapes; finiteness is the law's check.
    fn fill(
        &mut self,
        xi: &Bound<'_, PyAny>,
        a: &Bound<'_, PyAny>,
        b: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let outputs = self.inner.outputs();
        let (l, m) = (outputs.len(), outputs.input_dim());
        let xi = crate::arrays::convert(xi, "xi")?;
        let total: usize = outputs.relative_degrees().iter().sum();
        let xi_fits = match (xi.shape(), self.uniform_degree) {
            ([len], _) => *len == total,
            ([rows, r], Some(uniform)) => *rows == l && *r == uniform,
            _ => false,
        };
        if !xi_fits {
            let uniform = match self.uniform_degree {
                Some(r) => format!(" or ({l}, {r})"),
                None => String::new(),
            };
            return Err(PyValueError::new_err(format!(
                "xi: expected shape ({total},){uniform}, got {:?}",
                xi.shape()
            )));
        }
        let a = crate::arrays::convert(a, "a")?;
        let a_fits = a.shape() == [l, m] || (l == 1 && a.shape() == [m]);
        if !a_fits {
            return Err(PyValueError::new_err(format!(
                "a: expected shape ({l}, {m}), got {:?}",
                a.shape()
            )));
        }
        let b = vector(b, "b")?;
        if b.as_slice().len() != l {
            return Err(PyValueError::new_err(format!(
                "b: expected length {l}, got {}",
                b.as_slice().len()
            )));
        }
        copy_rows(self.inner.outputs_mut(), &xi, &a, &b);
        Ok(())
    }
}

/// A measured vector: 1 to 3 finite entries (a position of fewer axes leaves the
/// rest zero).
fn padded(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; 3]> {
    let values = vector(obj, name)?;
    let values = values.as_slice();
    if values.is_empty() || values.len() > 3 {
        return Err(PyValueError::new_err(format!(
            "{name}: expected 1 to 3 entries, got {}",
            values.len()
        )));
    }
    let mut out = [0.0; 3];
    out[..values.len()].copy_from_slice(values);
    Ok(out)
}

/// The one place the caller's flat arrays go into the output buffers.
fn copy_rows(outputs: &mut ConstraintOutputs, xi: &Real<'_>, a: &Real<'_>, b: &Real<'_>) {
    let m = outputs.input_dim();
    let (xi, a, b) = (xi.as_slice(), a.as_slice(), b.as_slice());
    let mut start = 0;
    for i in 0..outputs.len() {
        let (xi_i, a_i, b_i) = outputs.row_mut(i);
        let r = xi_i.len();
        xi_i.copy_from_slice(&xi[start..start + r]);
        a_i.copy_from_slice(&a[i * m..(i + 1) * m]);
        *b_i = b[i];
        start += r;
    }
}
