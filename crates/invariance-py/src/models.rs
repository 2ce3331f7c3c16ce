//! Constraint models from Python: linear constraints on the Cartesian robot
//! `M q'' = u` (the paper's planes) and on a general linear plant `x' = F x + B u`.

use crate::arrays::{matrix, per_constraint, vector, Real};
use crate::errors;
use invariance_control::{
    ConstraintModel, DynConstraintModel, LinearConstraint, LinearConstraints, PiecewisePolynomial,
};
use nalgebra::DMatrix;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

/// The model type a filter holds.
pub type DynModel = DynConstraintModel;

/// `(xi, a, b)` as NumPy arrays.
pub(crate) type Outputs<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyAny>,
    Bound<'py, PyArray1<f64>>,
);

/// Linear constraints c_i^T x + d_i <= 0 on a linear plant x' = F x + B u, with
/// exact Lie derivatives (relative degree, a_i, b_i). Build it with
/// `cartesian_robot(...)` or `linear(...)`.
#[pyclass(name = "LinearConstraints", module = "invariance_control", frozen)]
pub struct PyLinearConstraints {
    pub(crate) inner: LinearConstraints,
}

#[pymethods]
impl PyLinearConstraints {
    /// Dimension n of the plant state.
    #[getter]
    fn state_dim(&self) -> usize {
        self.inner.state_dim()
    }

    /// Number m of plant inputs.
    #[getter]
    fn input_dim(&self) -> usize {
        self.inner.input_dim()
    }

    /// Relative degree r_i of every constraint.
    #[getter]
    fn relative_degrees(&self) -> Vec<usize> {
        self.inner.relative_degrees().to_vec()
    }

    /// Controller parameter gamma_i < 0 of every constraint.
    #[getter]
    fn gammas<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.gammas())
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    /// The constraints' outputs at state x and time t (default 0; only moving
    /// constraints depend on it, see `with_motion`): (xi, a, b) with xi the
    /// output states concatenated in constraint order (length sum r_i), a the
    /// rows a_i^T of the pseudo input z_i = a_i^T u + b_i (shape (l, m)) and b
    /// the drift terms (length l): exactly what `OutputFilter.step_outputs` takes.
    ///
    /// Raises ValueError for a state of the wrong length, non-finite values or
    /// a non-finite t.
    #[pyo3(signature = (x, t = 0.0))]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        t: f64,
    ) -> PyResult<Outputs<'py>> {
        evaluate_model(py, &self.inner, x, t)
    }

    /// A copy in which constraint i moves (SPEC 11): its offset becomes
    /// d_i + m(t), with m the piecewise polynomial of `knots` (K + 1 strictly
    /// increasing finite times) and `coefficients` (K lists, one per piece, of 1
    /// to 8 numbers in ascending powers of t - t_j on [t_j, t_(j+1))). Before the
    /// first knot and from the last on, m holds its end values. For relative
    /// degree r, m^(j)(t) joins y^(j) for j < r and m^(r)(t) joins b; a wall
    /// moving at constant speed v from t0 to t1 is
    /// `with_motion(i, [t0, t1], [[0.0, v]])`. Evaluate and filter it at the
    /// sample time: `evaluate(x, t)`, `Filter.step_at(t, ...)`. Replaces any
    /// motion constraint i had.
    ///
    /// Raises ValueError for an index out of range, fewer than two knots, knots
    /// that are not strictly increasing, not one coefficient list per piece, a
    /// piece with no or more than 8 coefficients, non-finite values or a motion
    /// that overflows; TypeError for non-numeric arguments.
    fn with_motion(
        &self,
        i: i64,
        knots: &Bound<'_, PyAny>,
        coefficients: &Bound<'_, PyAny>,
    ) -> PyResult<PyLinearConstraints> {
        let index = usize::try_from(i)
            .map_err(|_| PyValueError::new_err(format!("constraint index {i} must be >= 0")))?;
        let motion = motion(knots, coefficients, "motion")?.map_err(errors::control)?;
        self.inner
            .clone()
            .with_motion(index, motion)
            .map(|inner| PyLinearConstraints { inner })
            .map_err(errors::control)
    }

    /// True when some constraint moves.
    #[getter]
    fn is_time_varying(&self) -> bool {
        ConstraintModel::is_time_varying(&self.inner)
    }

    fn __repr__(&self) -> String {
        format!(
            "LinearConstraints(state_dim={}, input_dim={}, relative_degrees={:?})",
            self.inner.state_dim(),
            self.inner.input_dim(),
            self.inner.relative_degrees()
        )
    }
}

/// A model's outputs at state `x` as `(xi, a, b)` NumPy arrays, the layout of
/// `OutputFilter.step_outputs`.
pub(crate) fn evaluate_model<'py, M: ConstraintModel>(
    py: Python<'py>,
    model: &M,
    x: &Bound<'py, PyAny>,
    t: f64,
) -> PyResult<Outputs<'py>> {
    if !t.is_finite() {
        return Err(PyValueError::new_err(format!(
            "t = {t}: the time must be finite"
        )));
    }
    let x = vector(x, "x")?;
    let mut outputs = model.outputs().map_err(errors::control)?;
    model
        .evaluate_at(t, x.as_slice(), &mut model.new_data(), &mut outputs)
        .map_err(errors::control)?;
    // A model that does not check its outputs itself must not hand NaN to Python.
    outputs.validate().map_err(errors::control)?;
    let (l, m) = (outputs.len(), outputs.input_dim());
    let xi: Vec<f64> = (0..l).flat_map(|i| outputs.xi(i).to_vec()).collect();
    let a: Vec<f64> = (0..l).flat_map(|i| outputs.a(i).to_vec()).collect();
    let b: Vec<f64> = (0..l).map(|i| outputs.b(i)).collect();
    let a = PyArray1::from_vec(py, a).reshape([l, m])?.into_any();
    Ok((PyArray1::from_vec(py, xi), a, PyArray1::from_vec(py, b)))
}

/// The library's piecewise polynomial from Python's `knots` (one-dimensional)
/// and `coefficients` (an iterable of one-dimensional lists of any lengths, one
/// per piece): the library's checks give the inner result; `what` names the
/// argument in the conversion's errors.
///
/// # Errors
/// `TypeError` for arguments that are not numbers of that shape, `ValueError`
/// for arrays of another dimension.
pub(crate) fn motion(
    knots: &Bound<'_, PyAny>,
    coefficients: &Bound<'_, PyAny>,
    what: &str,
) -> PyResult<Result<PiecewisePolynomial, invariance_control::Error>> {
    let knots = vector(knots, &format!("{what} knots"))?.as_slice().to_vec();
    let pieces = coefficients.try_iter().map_err(|_| {
        PyTypeError::new_err(format!(
            "{what} coefficients must be a sequence with one list of numbers per piece"
        ))
    })?;
    let mut rows = Vec::new();
    for (j, piece) in pieces.enumerate() {
        let piece = piece?;
        rows.push(
            vector(&piece, &format!("{what} coefficients[{j}]"))?
                .as_slice()
                .to_vec(),
        );
        // More pieces than knots is an error whatever follows: stop reading an
        // endless iterable there.
        if rows.len() > knots.len() {
            break;
        }
    }
    Ok(PiecewisePolynomial::new(knots, &rows))
}

/// A row-major `rows x cols` matrix into nalgebra's column-major one.
fn to_dmatrix(real: &Real<'_>) -> DMatrix<f64> {
    let shape = real.shape();
    DMatrix::from_row_slice(shape[0], shape[1], real.as_slice())
}

/// The constraints `normals[i] . v + offsets[i] <= 0` with their `gammas`.
fn constraints(
    normals: &Bound<'_, PyAny>,
    offsets: &Bound<'_, PyAny>,
    gammas: &Bound<'_, PyAny>,
) -> PyResult<Vec<LinearConstraint>> {
    let normals = matrix(normals, "normals")?;
    let (l, dim) = (normals.shape()[0], normals.shape()[1]);
    let offsets = per_constraint(offsets, "offsets", l)?;
    let gammas = per_constraint(gammas, "gammas", l)?;
    Ok((0..l)
        .map(|i| {
            LinearConstraint::new(
                normals.as_slice()[i * dim..(i + 1) * dim].to_vec(),
                offsets[i],
                gammas[i],
            )
        })
        .collect())
}

/// Planes normals[i] . q + offsets[i] <= 0 on the Cartesian robot M q'' = u
/// with state x = (q, q'): the paper's case (section V, (44)), relative degree
/// 2, a_i = M^-1 n_i, b_i = 0.
///
/// mass: the symmetric positive definite (p, p) matrix M, or its diagonal
/// (length p). normals: shape (l, p). offsets: length l. gammas: one number
/// or length l, every gamma_i < 0.
///
/// Raises ValueError for wrong shapes, non-finite values, gamma >= 0, a mass
/// matrix that is not symmetric positive definite, a zero normal or planes
/// that admit no position.
#[pyfunction]
#[pyo3(signature = (mass, normals, offsets, gammas))]
pub fn cartesian_robot(
    mass: &Bound<'_, PyAny>,
    normals: &Bound<'_, PyAny>,
    offsets: &Bound<'_, PyAny>,
    gammas: &Bound<'_, PyAny>,
) -> PyResult<PyLinearConstraints> {
    let mass = crate::arrays::convert(mass, "mass")?;
    let mass = match mass.shape() {
        [_] => DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(mass.as_slice())),
        [_, _] => to_dmatrix(&mass),
        shape => {
            return Err(PyValueError::new_err(format!(
                "mass must be a (p, p) matrix or its diagonal, got an array of shape {shape:?}"
            )))
        }
    };
    let planes = constraints(normals, offsets, gammas)?;
    LinearConstraints::cartesian_robot(&mass, &planes)
        .map(|inner| PyLinearConstraints { inner })
        .map_err(errors::control)
}

/// Linear constraints normals[i] . x + offsets[i] <= 0 on the linear plant
/// x' = drift @ x + input @ u. The relative degree of each is the smallest r with
/// c^T F^(r-1) B != 0.
///
/// drift: (n, n). input: (n, m). normals: (l, n). offsets: length l. gammas: one
/// number or length l.
///
/// Raises ValueError for wrong shapes, non-finite values, gamma >= 0, a
/// constraint without relative degree or constraints that admit no state.
#[pyfunction]
#[pyo3(signature = (drift, input, normals, offsets, gammas))]
pub fn linear(
    drift: &Bound<'_, PyAny>,
    input: &Bound<'_, PyAny>,
    normals: &Bound<'_, PyAny>,
    offsets: &Bound<'_, PyAny>,
    gammas: &Bound<'_, PyAny>,
) -> PyResult<PyLinearConstraints> {
    let drift = to_dmatrix(&matrix(drift, "drift")?);
    let input = to_dmatrix(&matrix(input, "input")?);
    let constraints = constraints(normals, offsets, gammas)?;
    LinearConstraints::new(&drift, &input, &constraints)
        .map(|inner| PyLinearConstraints { inner })
        .map_err(errors::control)
}
