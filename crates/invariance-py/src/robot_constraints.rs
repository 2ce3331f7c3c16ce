//! [`PyRobotConstraints`]: the library's `RobotConstraints` on a URDF robot (the
//! shared `invariance_robot::Model`), built constraint by constraint from Python.

use crate::arrays::vector;
use crate::errors;
use crate::models::{evaluate_model, motion, Outputs};
use crate::robot::PyRobot;
use invariance_control::{
    ConstraintModel, Error, LinkSphere, ObstacleSphere, PiecewisePolynomial, RobotConstraint,
    RobotConstraints,
};
use invariance_robot::{with_joint_position_limits, with_joint_velocity_limits, Model};
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use std::sync::Arc;

/// Constraints on a robot arm M(q) q'' + c(q, q') + g(q) = tau, state
/// x = (q, q') (length 2 dof), input tau (length dof): planes and boxes on a
/// point of a link, keep-out spheres, joint position and velocity limits and
/// orientation cones. The dynamics are evaluated once per sample, then each
/// constraint costs a gradient, a curvature term and a few dot products.
///
/// Links are named as in the URDF (`Robot.link_names`); joints by index in
/// chain order or by name (`Robot.joint_names`). Points are in link
/// coordinates, everything else in base coordinates. Every method adds
/// constraints and returns the object, so calls chain; a bad argument raises
/// ValueError and leaves the object as it was.
///
///     robot = Robot.from_urdf("robots/panda/panda.urdf")
///     model = (RobotConstraints(robot)
///              .joint_limits(-50.0)
///              .joint_velocity_limits(-200.0)
///              .plane("panda_hand", [0, 0, -1], -0.1, gamma=-20.0))
///     f = Filter(model, "novel")
///     tau = f.step(np.concatenate([q, qd]), tau_nominal, 1e-3)
#[pyclass(name = "RobotConstraints", module = "invariance_control")]
pub struct PyRobotConstraints {
    inner: RobotConstraints<Arc<Model>>,
    /// The robot's model, for names and limits (shared with `inner`).
    robot: Arc<Model>,
    joint_names: Vec<String>,
}

impl PyRobotConstraints {
    /// The model a filter copies (the robot model itself is shared).
    pub(crate) fn model(&self) -> PyResult<&RobotConstraints<Arc<Model>>> {
        Ok(&self.inner)
    }

    /// The robot's model (shared), for the bounds of its physical uncertainty.
    pub(crate) fn robot(&self) -> Arc<Model> {
        self.robot.clone()
    }

    fn link(&self, name: &str) -> PyResult<usize> {
        let model = &self.robot;
        model.frame_id(name).map(|f| f.index()).map_err(|_| {
            let names: Vec<&str> = model.frames().iter().map(|f| f.name.as_str()).collect();
            PyValueError::new_err(format!(
                "no link named {name:?}; the links are {}",
                names.join(", ")
            ))
        })
    }

    /// A joint given by index or by name.
    fn joint(&self, joint: &Bound<'_, PyAny>) -> PyResult<usize> {
        if let Ok(index) = joint.extract::<usize>() {
            if index < self.joint_names.len() {
                return Ok(index);
            }
            return Err(PyValueError::new_err(format!(
                "joint {index}: the robot has {} joints",
                self.joint_names.len()
            )));
        }
        let name: String = joint.extract().map_err(|_| {
            PyValueError::new_err("joint must be an index (int >= 0) or a joint name (str)")
        })?;
        self.joint_names
            .iter()
            .position(|n| *n == name)
            .ok_or_else(|| {
                PyValueError::new_err(format!(
                    "no joint named {name:?}; the joints are {}",
                    self.joint_names.join(", ")
                ))
            })
    }

    /// Replaces the model by `add(copy)` where that succeeds; the builder
    /// methods of the library consume the model, so a failure must not.
    fn add(
        &mut self,
        add: impl FnOnce(RobotConstraints<Arc<Model>>) -> Result<RobotConstraints<Arc<Model>>, Error>,
    ) -> PyResult<()> {
        self.inner = add(self.inner.clone()).map_err(errors::control)?;
        Ok(())
    }
}

/// Three finite-or-not numbers (the library checks finiteness and names the
/// argument).
fn three(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; 3]> {
    let values = vector(obj, name)?;
    <[f64; 3]>::try_from(values.as_slice()).map_err(|_| {
        PyValueError::new_err(format!(
            "{name}: expected 3 entries, got {}",
            values.as_slice().len()
        ))
    })
}

fn optional_three(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<[f64; 3]> {
    obj.map_or(Ok([0.0; 3]), |obj| three(obj, name))
}

/// One motion given as a pair `(knots, coefficients)` or a dict with those keys,
/// named `what` in its errors; `shape_error` when it is neither.
fn motion_of(
    item: &Bound<'_, PyAny>,
    what: &str,
    shape_error: &dyn Fn() -> PyErr,
) -> PyResult<PiecewisePolynomial> {
    let (knots, coefficients) = if let Ok(dict) = item.cast::<PyDict>() {
        match (dict.get_item("knots")?, dict.get_item("coefficients")?) {
            (Some(k), Some(c)) if dict.len() == 2 => (k, c),
            _ => return Err(shape_error()),
        }
    } else if !item.is_instance_of::<PyString>() && item.len().ok() == Some(2) {
        (
            item.get_item(0).map_err(|_| shape_error())?,
            item.get_item(1).map_err(|_| shape_error())?,
        )
    } else {
        return Err(shape_error());
    };
    motion(&knots, &coefficients, what)?.map_err(|e| PyValueError::new_err(format!("{what}: {e}")))
}

/// The three per-axis motions of `keep_out_sphere(obstacle_motion=...)`: each a
/// pair `(knots, coefficients)` or a dict with those keys.
fn obstacle_motion_of(obj: &Bound<'_, PyAny>) -> PyResult<[PiecewisePolynomial; 3]> {
    let shape_error = || {
        PyValueError::new_err(
            "obstacle_motion must be three motions (x, y, z), each (knots, coefficients) \
             or a dict with the keys \"knots\" and \"coefficients\"",
        )
    };
    if obj.is_instance_of::<PyString>() || obj.len().ok() != Some(3) {
        return Err(shape_error());
    }
    let mut axes = Vec::with_capacity(3);
    for axis in 0..3 {
        let item = obj.get_item(axis).map_err(|_| shape_error())?;
        axes.push(motion_of(
            &item,
            &format!("obstacle_motion[{axis}]"),
            &shape_error,
        )?);
    }
    <[PiecewisePolynomial; 3]>::try_from(axes).map_err(|_| shape_error())
}

fn kind(constraint: &RobotConstraint) -> &'static str {
    match constraint {
        RobotConstraint::Plane { .. } => "plane",
        RobotConstraint::KeepOutSphere { .. } => "keep_out_sphere",
        RobotConstraint::JointPosition { .. } => "joint_position",
        RobotConstraint::JointVelocity { .. } => "joint_velocity",
        RobotConstraint::OrientationCone { .. } => "orientation_cone",
    }
}

#[pymethods]
impl PyRobotConstraints {
    /// An empty constraint set on a copy of `robot`'s model.
    #[new]
    fn new(robot: PyRef<'_, PyRobot>) -> PyResult<Self> {
        let model = Arc::new(robot.model.clone());
        let joint_names = model.joints().iter().map(|j| j.name.clone()).collect();
        let inner = RobotConstraints::new(Arc::clone(&model)).map_err(errors::control)?;
        Ok(Self {
            inner,
            robot: model,
            joint_names,
        })
    }

    /// The URDF's joint position limits, as the scenario files' `joint_limits`:
    /// every finite limit narrowed by `margin` (rad or m, default 0) on each
    /// side, lower + margin <= q_j <= upper - margin, relative degree 2.
    ///
    /// Raises ValueError for gamma >= 0 or a margin that is negative, not finite
    /// or leaves no room between the limits of some joint.
    #[pyo3(signature = (gamma, *, margin = 0.0))]
    fn joint_limits(
        mut slf: PyRefMut<'_, Self>,
        gamma: f64,
        margin: f64,
    ) -> PyResult<PyRefMut<'_, Self>> {
        let robot = Arc::clone(&slf.robot);
        slf.add(|model| with_joint_position_limits(model, &robot, gamma, margin))?;
        Ok(slf)
    }

    /// The URDF's joint velocity limits, as the scenario files'
    /// `joint_velocity_limits`: |q'_j| <= fraction * v_j for every joint whose
    /// URDF gives v_j > 0, relative degree 1 (two rows per joint).
    ///
    /// Raises ValueError for gamma >= 0 or a fraction outside (0, 1].
    #[pyo3(signature = (gamma, *, fraction = 1.0))]
    fn joint_velocity_limits(
        mut slf: PyRefMut<'_, Self>,
        gamma: f64,
        fraction: f64,
    ) -> PyResult<PyRefMut<'_, Self>> {
        let robot = Arc::clone(&slf.robot);
        slf.add(|model| with_joint_velocity_limits(model, &robot, gamma, fraction))?;
        Ok(slf)
    }

    /// lower <= q_j <= upper for one joint (an infinite bound adds nothing).
    fn joint_position_limit<'py>(
        mut slf: PyRefMut<'py, Self>,
        joint: &Bound<'py, PyAny>,
        lower: f64,
        upper: f64,
        gamma: f64,
    ) -> PyResult<PyRefMut<'py, Self>> {
        let joint = slf.joint(joint)?;
        slf.add(|m| m.with_joint_position_limits(joint, lower, upper, gamma))?;
        Ok(slf)
    }

    /// |q'_j| <= limit for one joint, relative degree 1.
    fn joint_velocity_limit<'py>(
        mut slf: PyRefMut<'py, Self>,
        joint: &Bound<'py, PyAny>,
        limit: f64,
        gamma: f64,
    ) -> PyResult<PyRefMut<'py, Self>> {
        let joint = slf.joint(joint)?;
        slf.add(|m| m.with_joint_velocity_limit(joint, limit, gamma))?;
        Ok(slf)
    }

    /// normal . p <= offset for the point `point` (default the link origin) of
    /// `link`; the normal is normalised and the offset scaled with it.
    ///
    /// The plane may move along its unit normal (SPEC 11): `motion` is a pair
    /// `(knots, coefficients)` or a dict with those keys, as for
    /// `LinearConstraints.with_motion`, in metres: h = n . p - offset / |normal|
    /// + m(t) with n the unit normal. Evaluate and filter it at the sample time.
    ///
    /// Raises ValueError for an unknown link, a zero or non-finite normal,
    /// non-finite values, gamma >= 0 or a motion the library rejects.
    #[pyo3(signature = (link, normal, offset, gamma, point = None, motion = None))]
    #[allow(clippy::too_many_arguments)]
    fn plane<'py>(
        mut slf: PyRefMut<'py, Self>,
        link: &str,
        normal: &Bound<'py, PyAny>,
        offset: f64,
        gamma: f64,
        point: Option<&Bound<'py, PyAny>>,
        motion: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<PyRefMut<'py, Self>> {
        let link = slf.link(link)?;
        let normal = three(normal, "normal")?;
        let point = optional_three(point, "point")?;
        let shape_error = || {
            PyValueError::new_err(
                "motion must be (knots, coefficients) or a dict with the keys \"knots\" \
                 and \"coefficients\"",
            )
        };
        let motion = motion
            .map(|m| motion_of(m, "motion", &shape_error))
            .transpose()?;
        slf.add(|m| {
            let m = m.with_plane(link, point, normal, offset, gamma)?;
            match motion {
                Some(motion) => {
                    let row = m.constraints().len() - 1;
                    m.with_plane_motion(row, motion)
                }
                None => Ok(m),
            }
        })?;
        Ok(slf)
    }

    /// The motion of the plane in row i along its unit normal at time t:
    /// (m, m', m'') (zeros for a plane at rest).
    ///
    /// Raises ValueError for a row that is not a plane or a non-finite t.
    #[pyo3(signature = (i, t = 0.0))]
    fn plane_motion_at(&self, i: usize, t: f64) -> PyResult<(f64, f64, f64)> {
        if !t.is_finite() {
            return Err(PyValueError::new_err(format!("t must be finite, got {t}")));
        }
        match self.inner.constraints().get(i) {
            Some(RobotConstraint::Plane { .. }) => {
                let mut d = [0.0; 3];
                if let Some(m) = self.inner.plane_motion(i) {
                    m.derivatives(t, &mut d);
                }
                Ok((d[0], d[1], d[2]))
            }
            _ => Err(PyValueError::new_err(format!(
                "row {i} is not a plane (the model has {} rows)",
                self.inner.constraints().len()
            ))),
        }
    }

    /// lower <= p <= upper componentwise for the point of `link`: six planes in
    /// the order x+, x-, y+, y-, z+, z-.
    #[pyo3(signature = (link, lower, upper, gamma, point = None))]
    fn r#box<'py>(
        mut slf: PyRefMut<'py, Self>,
        link: &str,
        lower: &Bound<'py, PyAny>,
        upper: &Bound<'py, PyAny>,
        gamma: f64,
        point: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<PyRefMut<'py, Self>> {
        let link = slf.link(link)?;
        let (lower, upper) = (three(lower, "lower")?, three(upper, "upper")?);
        let point = optional_three(point, "point")?;
        slf.add(|m| m.with_box(link, point, lower, upper, gamma))?;
        Ok(slf)
    }

    /// A sphere of `radius` (>= 0; 0 for a point such as the tool centre point)
    /// centred at `center` (link coordinates, default the origin) on `link`, kept
    /// outside the obstacle sphere (`obstacle_center`, `obstacle_radius` >= 0).
    /// Every argument after `link` is given by name, so the two radii cannot be
    /// swapped.
    ///
    /// The obstacle may move (SPEC 11): `obstacle_motion` is three motions, one
    /// per base axis x, y, z, each a pair `(knots, coefficients)` or a dict with
    /// those keys as for `LinearConstraints.with_motion`; the centre at time t
    /// is `obstacle_center + (m_x(t), m_y(t), m_z(t))`. Constant speed v along
    /// x from t0 to t1: `[([t0, t1], [[0.0, v]]), ([0, 1], [[0.0]]),
    /// ([0, 1], [[0.0]])]`. Evaluate and filter it at the sample time:
    /// `evaluate(x, t)`, `Filter.step_at(t, ...)`.
    ///
    /// Raises ValueError for an unknown link, a negative radius,
    /// non-finite values, gamma >= 0, not three motions or a motion the library
    /// rejects (the message names the axis); TypeError for non-numeric values.
    #[pyo3(signature = (link, *, radius, obstacle_center, obstacle_radius, gamma, center = None, obstacle_motion = None))]
    #[allow(clippy::too_many_arguments)]
    fn keep_out_sphere<'py>(
        mut slf: PyRefMut<'py, Self>,
        link: &str,
        radius: f64,
        obstacle_center: &Bound<'py, PyAny>,
        obstacle_radius: f64,
        gamma: f64,
        center: Option<&Bound<'py, PyAny>>,
        obstacle_motion: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<PyRefMut<'py, Self>> {
        let link = slf.link(link)?;
        let obstacle = three(obstacle_center, "obstacle_center")?;
        let center = optional_three(center, "center")?;
        let motion = obstacle_motion.map(obstacle_motion_of).transpose()?;
        slf.add(|m| {
            let m = m.with_keep_out_sphere(
                LinkSphere {
                    link,
                    center,
                    radius,
                },
                ObstacleSphere {
                    center: obstacle,
                    radius: obstacle_radius,
                },
                gamma,
            )?;
            match motion {
                Some(motion) => {
                    let row = m.constraints().len() - 1;
                    m.with_obstacle_motion(row, motion)
                }
                None => Ok(m),
            }
        })?;
        Ok(slf)
    }

    /// The obstacle centre of the keep-out sphere in row i at time t (its
    /// motion added; at rest the centre it was given).
    ///
    /// Raises ValueError for a row that is not a keep-out sphere or a
    /// non-finite t.
    #[pyo3(signature = (i, t = 0.0))]
    fn obstacle_center_at<'py>(
        &self,
        py: Python<'py>,
        i: i64,
        t: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        if !t.is_finite() {
            return Err(PyValueError::new_err(format!(
                "t = {t}: the time must be finite"
            )));
        }
        usize::try_from(i)
            .ok()
            .and_then(|i| self.inner.obstacle_center_at(i, t))
            .map(|c| PyArray1::from_slice(py, &c))
            .ok_or_else(|| PyValueError::new_err(format!("row {i} is not a keep-out sphere")))
    }

    /// True when some obstacle moves.
    #[getter]
    fn is_time_varying(&self) -> bool {
        ConstraintModel::is_time_varying(&self.inner)
    }

    /// The axis `axis` (link coordinates) of `link` within `angle` radians,
    /// 0 < angle < pi, of `direction` (base coordinates).
    fn orientation_cone<'py>(
        mut slf: PyRefMut<'py, Self>,
        link: &str,
        axis: &Bound<'py, PyAny>,
        direction: &Bound<'py, PyAny>,
        angle: f64,
        gamma: f64,
    ) -> PyResult<PyRefMut<'py, Self>> {
        let link = slf.link(link)?;
        let (axis, direction) = (three(axis, "axis")?, three(direction, "direction")?);
        slf.add(|m| m.with_orientation_cone(link, axis, direction, angle, gamma))?;
        Ok(slf)
    }

    /// Dimension 2 dof of the plant state x = (q, q').
    #[getter]
    fn state_dim(&self) -> usize {
        self.inner.state_dim()
    }

    /// Number of torques, dof.
    #[getter]
    fn input_dim(&self) -> usize {
        self.inner.input_dim()
    }

    /// Relative degree of every constraint (2, or 1 for joint velocity limits).
    #[getter]
    fn relative_degrees(&self) -> Vec<usize> {
        self.inner.relative_degrees().to_vec()
    }

    /// gamma_i < 0 of every constraint.
    #[getter]
    fn gammas<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.gammas())
    }

    /// The kind of every constraint: "plane" (boxes are six planes),
    /// "keep_out_sphere", "joint_position", "joint_velocity", "orientation_cone".
    #[getter]
    fn kinds(&self) -> Vec<&'static str> {
        self.inner.constraints().iter().map(kind).collect()
    }

    fn __len__(&self) -> usize {
        self.inner.constraints().len()
    }

    /// The constraints' outputs at state x = (q, q') and time t (default 0;
    /// only moving obstacles depend on it): (xi, a, b) as for
    /// `LinearConstraints.evaluate`, the layout `OutputFilter.step_outputs` takes.
    #[pyo3(signature = (x, t = 0.0))]
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        t: f64,
    ) -> PyResult<Outputs<'py>> {
        evaluate_model(py, &self.inner, x, t)
    }

    fn __repr__(&self) -> String {
        format!(
            "RobotConstraints(robot={:?}, constraints={}, dof={})",
            self.robot.name(),
            self.inner.constraints().len(),
            self.inner.input_dim()
        )
    }
}
