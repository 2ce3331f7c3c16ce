//! [`PyPositionConstraints`]: the library's `PositionConstraints` (planes,
//! keep-out spheres and keep-in balls on the position of a point-mass or linear
//! plant, derivatives by automatic differentiation in Rust), built constraint by
//! constraint from Python.

use crate::arrays::{matrix, vector};
use crate::errors;
use crate::models::{evaluate_model, Outputs};
use invariance_control::{
    CartesianRobotSystem, ConstraintModel, DynConstraintModel, Geometry, LinearSystem,
    PositionConstraints,
};
use nalgebra::DMatrix;
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// The plant the geometries sit on.
#[derive(Clone)]
enum Plant {
    /// `M q'' = u`, position `q`.
    CartesianRobot(DMatrix<f64>),
    /// `x' = F x + B u`, position `C x`.
    Linear(DMatrix<f64>, DMatrix<f64>, DMatrix<f64>),
}

/// The built model, of the plant's type.
#[derive(Clone)]
enum Built {
    CartesianRobot(PositionConstraints<CartesianRobotSystem>),
    Linear(PositionConstraints<LinearSystem>),
}

/// Planes, keep-out spheres and keep-in balls on the position of a plant, with
/// y', a and b computed in Rust by automatic differentiation: nothing to derive
/// by hand.
///
///     model = (PositionConstraints.cartesian_robot(mass=[1.0, 1.0, 1.0])
///              .plane([0, 0, -1], 0.0, gamma=-10.0)             # z >= 0
///              .keep_out_sphere([0.5, 0, 0.3], 0.1, gamma=-5.0)
///              .keep_in_ball([0, 0, 0.5], 1.0, gamma=-5.0))
///     f = Filter(model, "smooth")
///     f.set_obstacle(1, position, velocity)     # measured this sample
///     u = f.step_at(t, x, u_nominal, dt)
///
/// h = n . p + d for a plane, R - |p - c| for a keep-out sphere (radius 0: a
/// point obstacle), |p - c| - R for a keep-in ball: distances, so gamma is the
/// braking acceleration of the point along the gradient (m/s^2), as for a plane
/// with a unit normal. Positions have 1 to 3 axes; vectors are given with as
/// many entries as the position has axes. Every method returns the object, so
/// calls chain; a bad argument raises ValueError and leaves it as it was.
#[pyclass(name = "PositionConstraints", module = "invariance_control")]
#[derive(Clone)]
pub struct PyPositionConstraints {
    plant: Plant,
    axes: usize,
    shapes: Vec<(Geometry, f64)>,
    built: Option<Built>,
}

impl PyPositionConstraints {
    /// The model a filter copies.
    pub(crate) fn model(&self) -> PyResult<DynConstraintModel> {
        match &self.built {
            Some(Built::CartesianRobot(m)) => Ok(DynConstraintModel::new(m.clone())),
            Some(Built::Linear(m)) => Ok(DynConstraintModel::new(m.clone())),
            None => Err(PyValueError::new_err(
                "the PositionConstraints have no constraint yet: add a plane, a \
                 keep_out_sphere or a keep_in_ball",
            )),
        }
    }

    /// The sizes a filter checks.
    pub(crate) fn sizes(&self) -> (usize, usize) {
        match &self.built {
            Some(Built::CartesianRobot(m)) => (m.input_dim(), m.relative_degrees().len()),
            Some(Built::Linear(m)) => (m.input_dim(), m.relative_degrees().len()),
            None => (0, 0),
        }
    }

    fn build(&self, shapes: &[(Geometry, f64)]) -> PyResult<Built> {
        match &self.plant {
            Plant::CartesianRobot(mass) => {
                PositionConstraints::cartesian_robot(mass, shapes).map(Built::CartesianRobot)
            }
            Plant::Linear(drift, input, output) => LinearSystem::new(drift, input)
                .and_then(|system| PositionConstraints::new(system, output, shapes))
                .map(Built::Linear),
        }
        .map_err(errors::control)
    }

    /// Adds one geometry, rebuilding the model (the relative degrees are found
    /// anew); the object is unchanged if that fails.
    fn add(&mut self, shape: Geometry, gamma: f64) -> PyResult<()> {
        let mut shapes = self.shapes.clone();
        shapes.push((shape, gamma));
        let built = self.build(&shapes)?;
        self.shapes = shapes;
        self.built = Some(built);
        Ok(())
    }

    /// A point or a direction of the position, `axes` entries, padded to three.
    fn point(&self, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; 3]> {
        let values = vector(obj, name)?;
        let values = values.as_slice();
        if values.len() != self.axes {
            return Err(PyValueError::new_err(format!(
                "{name}: expected {} entries (the position's axes), got {}",
                self.axes,
                values.len()
            )));
        }
        let mut out = [0.0; 3];
        out[..values.len()].copy_from_slice(values);
        Ok(out)
    }
}

fn mass_matrix(mass: &Bound<'_, PyAny>) -> PyResult<DMatrix<f64>> {
    let mass = crate::arrays::convert(mass, "mass")?;
    match mass.shape() {
        [p] => Ok(DMatrix::from_diagonal(
            &nalgebra::DVector::from_column_slice(&mass.as_slice()[..*p]),
        )),
        [p, q] => Ok(DMatrix::from_row_slice(*p, *q, mass.as_slice())),
        shape => Err(PyValueError::new_err(format!(
            "mass must be a (p, p) matrix or its diagonal, got an array of shape {shape:?}"
        ))),
    }
}

fn dmatrix(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<DMatrix<f64>> {
    let real = matrix(obj, name)?;
    let shape = real.shape();
    Ok(DMatrix::from_row_slice(shape[0], shape[1], real.as_slice()))
}

#[pymethods]
impl PyPositionConstraints {
    /// Geometries on the Cartesian robot M q'' = u (the paper's plant), state
    /// x = (q, q'), position q (1 to 3 axes). mass: the (p, p) matrix or its
    /// diagonal.
    #[staticmethod]
    fn cartesian_robot(mass: &Bound<'_, PyAny>) -> PyResult<Self> {
        let mass = mass_matrix(mass)?;
        let axes = mass.nrows();
        if !(1..=3).contains(&axes) {
            return Err(PyValueError::new_err(format!(
                "mass: the position has 1 to 3 axes, got {axes}"
            )));
        }
        Ok(Self {
            plant: Plant::CartesianRobot(mass),
            axes,
            shapes: Vec::new(),
            built: None,
        })
    }

    /// Geometries on the linear plant x' = drift @ x + input @ u with position
    /// p = output @ x (output: (p, n), 1 to 3 rows).
    #[staticmethod]
    fn linear(
        drift: &Bound<'_, PyAny>,
        input: &Bound<'_, PyAny>,
        output: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let (drift, input, output) = (
            dmatrix(drift, "drift")?,
            dmatrix(input, "input")?,
            dmatrix(output, "output")?,
        );
        let axes = output.nrows();
        if !(1..=3).contains(&axes) {
            return Err(PyValueError::new_err(format!(
                "output: the position has 1 to 3 axes (rows), got {axes}"
            )));
        }
        Ok(Self {
            plant: Plant::Linear(drift, input, output),
            axes,
            shapes: Vec::new(),
            built: None,
        })
    }

    /// The plane normal . p + offset <= 0. A Filter can measure its offset at
    /// run time (`Filter.set_offset`).
    fn plane<'py>(
        mut slf: PyRefMut<'py, Self>,
        normal: &Bound<'py, PyAny>,
        offset: f64,
        gamma: f64,
    ) -> PyResult<PyRefMut<'py, Self>> {
        let normal = slf.point(normal, "normal")?;
        slf.add(Geometry::Plane { normal, offset }, gamma)?;
        Ok(slf)
    }

    /// The point stays outside the sphere (center, radius >= 0): h = R - |p - c|.
    /// A Filter can measure the obstacle at run time (`Filter.set_obstacle`).
    fn keep_out_sphere<'py>(
        mut slf: PyRefMut<'py, Self>,
        center: &Bound<'py, PyAny>,
        radius: f64,
        gamma: f64,
    ) -> PyResult<PyRefMut<'py, Self>> {
        let center = slf.point(center, "center")?;
        slf.add(Geometry::KeepOutSphere { center, radius }, gamma)?;
        Ok(slf)
    }

    /// The point stays inside the ball (center, radius > 0): h = |p - c| - R.
    fn keep_in_ball<'py>(
        mut slf: PyRefMut<'py, Self>,
        center: &Bound<'py, PyAny>,
        radius: f64,
        gamma: f64,
    ) -> PyResult<PyRefMut<'py, Self>> {
        let center = slf.point(center, "center")?;
        slf.add(Geometry::KeepInBall { center, radius }, gamma)?;
        Ok(slf)
    }

    /// The kind of every constraint: "plane", "keep_out_sphere", "keep_in_ball".
    #[getter]
    fn kinds(&self) -> Vec<&'static str> {
        self.shapes
            .iter()
            .map(|(shape, _)| match shape {
                Geometry::Plane { .. } => "plane",
                Geometry::KeepOutSphere { .. } => "keep_out_sphere",
                Geometry::KeepInBall { .. } => "keep_in_ball",
            })
            .collect()
    }

    /// Dimension n of the plant state.
    #[getter]
    fn state_dim(&self) -> usize {
        match (&self.plant, &self.built) {
            (_, Some(Built::CartesianRobot(m))) => m.state_dim(),
            (_, Some(Built::Linear(m))) => m.state_dim(),
            (Plant::CartesianRobot(mass), None) => 2 * mass.nrows(),
            (Plant::Linear(drift, ..), None) => drift.nrows(),
        }
    }

    /// Number m of plant inputs.
    #[getter]
    fn input_dim(&self) -> usize {
        match (&self.plant, &self.built) {
            (_, Some(Built::CartesianRobot(m))) => m.input_dim(),
            (_, Some(Built::Linear(m))) => m.input_dim(),
            (Plant::CartesianRobot(mass), None) => mass.nrows(),
            (Plant::Linear(_, input, _), None) => input.ncols(),
        }
    }

    /// Relative degree r_i of every constraint.
    #[getter]
    fn relative_degrees(&self) -> Vec<usize> {
        match &self.built {
            Some(Built::CartesianRobot(m)) => m.relative_degrees().to_vec(),
            Some(Built::Linear(m)) => m.relative_degrees().to_vec(),
            None => Vec::new(),
        }
    }

    /// gamma_i < 0 of every constraint.
    #[getter]
    fn gammas<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let gammas: Vec<f64> = self.shapes.iter().map(|(_, g)| *g).collect();
        PyArray1::from_vec(py, gammas)
    }

    fn __len__(&self) -> usize {
        self.shapes.len()
    }

    /// The constraints' outputs at state x and time t: (xi, a, b), the layout
    /// `OutputFilter.step_outputs` takes.
    #[pyo3(signature = (x, t = 0.0))]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        t: f64,
    ) -> PyResult<Outputs<'py>> {
        match &self.built {
            Some(Built::CartesianRobot(m)) => evaluate_model(py, m, x, t),
            Some(Built::Linear(m)) => evaluate_model(py, m, x, t),
            None => Err(PyValueError::new_err("no constraint to evaluate")),
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "PositionConstraints(kinds={:?}, state_dim={}, input_dim={})",
            self.kinds(),
            self.state_dim(),
            self.input_dim()
        )
    }
}
