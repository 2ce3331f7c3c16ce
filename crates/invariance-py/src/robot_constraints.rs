//! [`PyRobotConstraints`]: the library's `RobotConstraints` on a URDF robot
//! (`invariance_robot::RobotDynamics`), built constraint by constraint from Python.

use crate::arrays::vector;
use crate::errors;
use crate::models::{evaluate_model, Outputs};
use crate::robot::PyRobot;
use invariance_control::{ConstraintModel, Error, MechanicalConstraint, RobotConstraints};
use invariance_robot::{with_joint_limits, Model, RobotDynamics};
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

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
///              .joint_limits(position_gamma=-50.0, velocity_gamma=-200.0)
///              .plane("panda_hand", [0, 0, -1], -0.1, gamma=-20.0))
///     f = Filter(model, "novel")
///     tau = f.step(np.concatenate([q, qd]), tau_nominal, 1e-3)
#[pyclass(name = "RobotConstraints", module = "invariance_control")]
pub struct PyRobotConstraints {
    inner: RobotConstraints<RobotDynamics>,
    /// The robot's model, for names and limits (the dynamics sit inside `inner`).
    robot: Model,
    joint_names: Vec<String>,
}

impl PyRobotConstraints {
    /// The model a filter copies.
    pub(crate) fn model(&self) -> PyResult<&RobotConstraints<RobotDynamics>> {
        Ok(&self.inner)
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
        add: impl FnOnce(
            RobotConstraints<RobotDynamics>,
        ) -> Result<RobotConstraints<RobotDynamics>, Error>,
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

fn kind(constraint: &MechanicalConstraint) -> &'static str {
    match constraint {
        MechanicalConstraint::Plane { .. } => "plane",
        MechanicalConstraint::KeepOutSphere { .. } => "keep_out_sphere",
        MechanicalConstraint::JointPosition { .. } => "joint_position",
        MechanicalConstraint::JointVelocity { .. } => "joint_velocity",
        MechanicalConstraint::OrientationCone { .. } => "orientation_cone",
    }
}

#[pymethods]
impl PyRobotConstraints {
    /// An empty constraint set on a copy of `robot`'s model.
    #[new]
    fn new(robot: PyRef<'_, PyRobot>) -> PyResult<Self> {
        let model = robot.model.clone();
        let joint_names = model.joints().iter().map(|j| j.name.clone()).collect();
        let inner =
            RobotConstraints::new(RobotDynamics::new(model.clone())).map_err(errors::control)?;
        Ok(Self {
            inner,
            robot: model,
            joint_names,
        })
    }

    /// The URDF's joint limits: every finite position limit (relative degree 2,
    /// `position_gamma`) and, where the URDF gives a velocity limit,
    /// |q'_j| <= limit (relative degree 1, `velocity_gamma`).
    fn joint_limits(
        mut slf: PyRefMut<'_, Self>,
        position_gamma: f64,
        velocity_gamma: f64,
    ) -> PyResult<PyRefMut<'_, Self>> {
        let limits: Vec<_> = slf.robot.joints().iter().map(|j| j.limits).collect();
        slf.add(|model| with_joint_limits(model, &limits, position_gamma, velocity_gamma))?;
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
    #[pyo3(signature = (link, normal, offset, gamma, point = None))]
    fn plane<'py>(
        mut slf: PyRefMut<'py, Self>,
        link: &str,
        normal: &Bound<'py, PyAny>,
        offset: f64,
        gamma: f64,
        point: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<PyRefMut<'py, Self>> {
        let link = slf.link(link)?;
        let normal = three(normal, "normal")?;
        let point = optional_three(point, "point")?;
        slf.add(|m| m.with_plane(link, point, normal, offset, gamma))?;
        Ok(slf)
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

    /// A sphere of `radius` centred at `center` (link coordinates, default the
    /// origin) on `link`, kept outside the obstacle sphere (`obstacle_center`,
    /// `obstacle_radius`).
    #[pyo3(signature = (link, radius, obstacle_center, obstacle_radius, gamma, center = None))]
    fn keep_out_sphere<'py>(
        mut slf: PyRefMut<'py, Self>,
        link: &str,
        radius: f64,
        obstacle_center: &Bound<'py, PyAny>,
        obstacle_radius: f64,
        gamma: f64,
        center: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<PyRefMut<'py, Self>> {
        let link = slf.link(link)?;
        let obstacle = three(obstacle_center, "obstacle_center")?;
        let center = optional_three(center, "center")?;
        slf.add(|m| {
            m.with_keep_out_sphere(link, center, radius, obstacle, obstacle_radius, gamma)
        })?;
        Ok(slf)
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

    /// The constraints' outputs at state x = (q, q'): (xi, a, b) as for
    /// `LinearConstraints.evaluate`, the layout `OutputFilter.step_outputs` takes.
    fn evaluate<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Outputs<'py>> {
        evaluate_model(py, &self.inner, x)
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
