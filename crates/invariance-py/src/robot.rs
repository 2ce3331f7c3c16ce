//! [`PyRobot`]: a fixed-base robot (serial arm or kinematic tree) loaded from URDF or
//! MJCF with its kinematics and dynamics, over `invariance-robot` (`Model` and one
//! `Workspace`, refilled at every call).

use crate::arrays::{vector, Real};
use crate::errors;
use invariance_robot::{FrameId, LoadOptions, Loaded, Model, Workspace};
use nalgebra::{Matrix6xX, Vector3};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::{PyFileNotFoundError, PyValueError};
use pyo3::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A fixed-base robot (a serial arm or a kinematic tree: a hand with fingers,
/// two arms on a torso) loaded from a URDF or MJCF file: forward kinematics, point
/// Jacobians, the mass matrix M(q) (joint armature included), the bias
/// c(q, q') + g(q), gravity torques, inverse dynamics (RNEA) and forward dynamics,
/// in the spatial-vector algorithms of Featherstone (2008) of the Rust crate
/// invariance-robot.
///
/// Joint vectors have length `dof`, in the model's joint order (`joint_names`,
/// depth first from the base in file order); positions and Jacobians are in the
/// base frame; Jacobians stack the point's linear velocity (rows 0-2) over the
/// link's angular velocity (rows 3-5). Every method computes from its arguments
/// alone. Gravity is (0, 0, -9.81) m/s^2 in base coordinates unless an MJCF file
/// sets it; viscous damping (`damping`) is not in the bias: the plant adds D q'.
///
///     robot = Robot.from_urdf("robots/panda/panda.urdf")
///     hand = Robot.from_urdf(path, lock={"finger_joint1": 0.02})
///     tau = robot.inverse_dynamics(q, qd, qdd)
#[pyclass(name = "Robot", module = "invariance_control")]
pub struct PyRobot {
    pub(crate) model: Model,
    workspace: Workspace,
    zeros: Vec<f64>,
    warnings: Vec<String>,
}

/// Which reader a file goes to.
#[derive(Clone, Copy)]
enum Format {
    Urdf,
    Mjcf,
}

impl PyRobot {
    fn load(
        path: &Path,
        format: Format,
        lock: Option<BTreeMap<String, f64>>,
        accept_nonphysical_inertia: bool,
    ) -> PyResult<Self> {
        let kind = match format {
            Format::Urdf => "URDF",
            Format::Mjcf => "MJCF",
        };
        if !path.is_file() {
            return Err(PyFileNotFoundError::new_err(format!(
                "no {kind} file at {}",
                path.display()
            )));
        }
        let options = LoadOptions {
            locked: lock.unwrap_or_default().into_iter().collect(),
            accept_nonphysical_inertia,
            ..LoadOptions::default()
        };
        let loaded: Loaded = match format {
            Format::Urdf => Model::load_urdf_file(path, &options),
            Format::Mjcf => Model::load_mjcf_file(path, &options),
        }
        .map_err(errors::robot)?;
        let model = loaded.model;
        let workspace = Workspace::new(&model);
        let zeros = vec![0.0; model.dof()];
        Ok(Self {
            model,
            workspace,
            zeros,
            warnings: loaded.warnings.iter().map(ToString::to_string).collect(),
        })
    }

    /// A joint vector argument: `dof` finite entries.
    fn joint_vector<'a>(&self, obj: &'a Bound<'_, PyAny>, name: &str) -> PyResult<Real<'a>> {
        let values = vector(obj, name)?;
        let n = self.model.dof();
        if values.as_slice().len() != n {
            return Err(PyValueError::new_err(format!(
                "{name}: expected {n} entries (one per joint), got {}",
                values.as_slice().len()
            )));
        }
        finite(values.as_slice(), name)?;
        Ok(values)
    }

    /// The frame of a link by name; `ValueError` listing the links otherwise.
    fn frame(&self, link: &str) -> PyResult<FrameId> {
        self.model.frame_id(link).map_err(|_| {
            let names: Vec<&str> = self
                .model
                .frames()
                .iter()
                .map(|f| f.name.as_str())
                .collect();
            PyValueError::new_err(format!(
                "no link named {link:?}; the links are {}",
                names.join(", ")
            ))
        })
    }

    /// Kinematics at `(q, q')`, both checked.
    fn kinematics(&mut self, q: &Bound<'_, PyAny>, qd: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let q = self.joint_vector(q, "q")?;
        let qd = match qd {
            Some(qd) => Some(self.joint_vector(qd, "qd")?),
            None => None,
        };
        let qd = qd.as_ref().map_or(self.zeros.as_slice(), Real::as_slice);
        self.workspace
            .update_kinematics(&self.model, q.as_slice(), qd)
            .map_err(errors::robot)
    }

    /// Kinematics and dynamics at `(q, q')`, both checked.
    fn dynamics(&mut self, q: &Bound<'_, PyAny>, qd: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let q = self.joint_vector(q, "q")?;
        let qd = match qd {
            Some(qd) => Some(self.joint_vector(qd, "qd")?),
            None => None,
        };
        let qd = qd.as_ref().map_or(self.zeros.as_slice(), Real::as_slice);
        self.workspace
            .update(&self.model, q.as_slice(), qd)
            .map_err(errors::robot)
    }

    /// The body point of `point` (link coordinates, default the link origin).
    fn point(point: Option<&Bound<'_, PyAny>>) -> PyResult<Vector3<f64>> {
        let Some(point) = point else {
            return Ok(Vector3::zeros());
        };
        let values = vector(point, "point")?;
        let values = values.as_slice();
        if values.len() != 3 {
            return Err(PyValueError::new_err(format!(
                "point: expected 3 entries (link coordinates), got {}",
                values.len()
            )));
        }
        finite(values, "point")?;
        Ok(Vector3::from_column_slice(values))
    }

    fn limits(&self, pick: impl Fn(&invariance_robot::JointLimits) -> f64) -> Vec<f64> {
        self.model
            .joints()
            .iter()
            .map(|j| pick(&j.limits))
            .collect()
    }
}

fn finite(values: &[f64], name: &str) -> PyResult<()> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(PyValueError::new_err(format!(
            "{name} contains a NaN or an infinite entry"
        )))
    }
}

/// A link's position and rotation matrix.
type Pose<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

/// A `rows x cols` NumPy array from an element function.
fn matrix<'py>(
    py: Python<'py>,
    rows: usize,
    cols: usize,
    entry: impl Fn(usize, usize) -> f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let data: Vec<f64> = (0..rows)
        .flat_map(|r| (0..cols).map(move |c| (r, c)))
        .map(|(r, c)| entry(r, c))
        .collect();
    PyArray1::from_vec(py, data).reshape([rows, cols])
}

#[pymethods]
impl PyRobot {
    /// Loads a URDF file: revolute, continuous, prismatic and fixed joints of a
    /// serial chain or a tree with a fixed root; links across fixed joints are
    /// merged into one body and stay named frames. `lock` holds the named joints
    /// at the given positions (rad or m): they become fixed. With
    /// `accept_nonphysical_inertia`, a link whose inertia tensor is not positive
    /// definite is kept as written and listed in `warnings`.
    ///
    /// Raises FileNotFoundError if there is no such file and ValueError with a
    /// message naming the element (and its line) for a file that cannot be used,
    /// a floating base among them.
    #[staticmethod]
    #[pyo3(signature = (path, lock = None, accept_nonphysical_inertia = false))]
    fn from_urdf(
        path: PathBuf,
        lock: Option<BTreeMap<String, f64>>,
        accept_nonphysical_inertia: bool,
    ) -> PyResult<Self> {
        Self::load(&path, Format::Urdf, lock, accept_nonphysical_inertia)
    }

    /// Loads an MJCF (MuJoCo XML) file: hinge and slide joints with armature
    /// and damping, inertials (or inertias derived from primitive geoms),
    /// default classes, includes; bodies and sites are the frames, the last site
    /// on the last body the default tool. `lock` and `accept_nonphysical_inertia`
    /// as for `from_urdf`.
    ///
    /// Raises FileNotFoundError or ValueError naming the element, as `from_urdf`.
    #[staticmethod]
    #[pyo3(signature = (path, lock = None, accept_nonphysical_inertia = false))]
    fn from_mjcf(
        path: PathBuf,
        lock: Option<BTreeMap<String, f64>>,
        accept_nonphysical_inertia: bool,
    ) -> PyResult<Self> {
        Self::load(&path, Format::Mjcf, lock, accept_nonphysical_inertia)
    }

    /// What the loader accepted with a warning (each names its element).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// The locked joints and their positions.
    #[getter]
    fn locked_joints(&self) -> BTreeMap<String, f64> {
        self.model.locked_joints().iter().cloned().collect()
    }

    /// For each joint, the index of the joint its body hangs from, or -1 for a
    /// joint on the base (the tree's parent array).
    #[getter]
    fn parents(&self) -> Vec<i64> {
        self.model
            .joints()
            .iter()
            .map(|j| j.parent_body as i64 - 1)
            .collect()
    }

    /// Joint armature (kg m^2 or kg), shape (n,): part of the mass matrix.
    #[getter]
    fn armature<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.model.joints().iter().map(|j| j.armature).collect())
    }

    /// Viscous joint damping D (N m s/rad or N s/m), shape (n,): not part of the
    /// bias; the damped plant is M q'' + c + g + D q' = tau.
    #[getter]
    fn damping<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.model.joints().iter().map(|j| j.damping).collect())
    }

    /// The effort limits as a torque box (lower, upper), each shape (n,):
    /// -effort and effort, infinite where the file gives no effort limit.
    #[getter]
    fn effort_box<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let b = self.model.effort_box();
        (
            PyArray1::from_vec(py, b.lower),
            PyArray1::from_vec(py, b.upper),
        )
    }

    /// The number n of moving joints (the length of q).
    #[getter]
    fn dof(&self) -> usize {
        self.model.dof()
    }

    /// The URDF robot name.
    #[getter]
    fn name(&self) -> &str {
        self.model.name()
    }

    /// The moving joints' names, depth first from the base in file order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joints().iter().map(|j| j.name.clone()).collect()
    }

    /// Every URDF link's name, in file order: the frames `frame_pose` and
    /// `jacobian` accept.
    #[getter]
    fn link_names(&self) -> Vec<String> {
        self.model.frames().iter().map(|f| f.name.clone()).collect()
    }

    /// The default tool link: the last link, in file order, on the last body.
    #[getter]
    fn tool(&self) -> PyResult<String> {
        let frame = self
            .model
            .frame(self.model.default_tool())
            .map_err(errors::robot)?;
        Ok(frame.name.clone())
    }

    /// Lower joint position limits (rad or m), shape (n,).
    #[getter]
    fn lower<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.limits(|l| l.lower))
    }

    /// Upper joint position limits (rad or m), shape (n,).
    #[getter]
    fn upper<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.limits(|l| l.upper))
    }

    /// Joint velocity limits (rad/s or m/s), shape (n,).
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.limits(|l| l.velocity))
    }

    /// Joint effort limits (N m or N), shape (n,).
    #[getter]
    fn effort_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.limits(|l| l.effort))
    }

    /// The pose of link `link` at configuration q in the base frame: its origin's
    /// position, shape (3,), and its rotation matrix, shape (3, 3), whose columns
    /// are the link's axes in base coordinates.
    ///
    /// Raises ValueError for a q of the wrong length or with non-finite entries
    /// and for an unknown link (the message lists the links).
    fn frame_pose<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        link: &str,
    ) -> PyResult<Pose<'py>> {
        let frame = self.frame(link)?;
        self.kinematics(q, None)?;
        let pose = self
            .workspace
            .frame_pose(&self.model, frame)
            .map_err(errors::robot)?;
        let position = PyArray1::from_slice(py, pose.pos.as_slice());
        let rotation = matrix(py, 3, 3, |r, c| pose.rot[(r, c)])?;
        Ok((position, rotation))
    }

    /// The geometric Jacobian, shape (6, n), of a point fixed on link `link` at
    /// configuration q: `[x'; omega] = J q'` with the point's linear velocity x'
    /// (rows 0-2) over the link's angular velocity omega (rows 3-5), both in base
    /// coordinates (Pinocchio's LOCAL_WORLD_ALIGNED). `point` is in the link's
    /// coordinates, shape (3,); default its origin.
    ///
    /// Raises ValueError for bad q or point and for an unknown link.
    #[pyo3(signature = (q, link, point = None))]
    fn jacobian<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        link: &str,
        point: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let frame = self.frame(link)?;
        let point = Self::point(point)?;
        self.kinematics(q, None)?;
        let n = self.model.dof();
        let mut jacobian = Matrix6xX::zeros(n);
        self.workspace
            .point_jacobian(&self.model, frame, &point, &mut jacobian)
            .map_err(errors::robot)?;
        matrix(py, 6, n, |r, c| jacobian[(r, c)])
    }

    /// `J'(q, q') q'`, shape (6,): the acceleration of the point (rows 0-2) and the
    /// link's angular acceleration (rows 3-5) at q'' = 0, base coordinates, for the
    /// point and link of `jacobian`. The task-space acceleration is
    /// `J q'' + J' q'`.
    ///
    /// Raises ValueError for bad q, qd or point and for an unknown link.
    #[pyo3(signature = (q, qd, link, point = None))]
    fn jacobian_dot_times_qd<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        link: &str,
        point: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let frame = self.frame(link)?;
        let point = Self::point(point)?;
        self.kinematics(q, Some(qd))?;
        let value = self
            .workspace
            .point_jdot_qdot(&self.model, frame, &point)
            .map_err(errors::robot)?;
        Ok(PyArray1::from_slice(py, value.as_slice()))
    }

    /// The joint-space mass matrix M(q), shape (n, n), symmetric positive definite
    /// (composite-rigid-body algorithm).
    ///
    /// Raises ValueError for a bad q or where M(q) is numerically not positive
    /// definite.
    fn mass_matrix<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.dynamics(q, None)?;
        let mass = self.workspace.mass_matrix().map_err(errors::robot)?;
        let n = self.model.dof();
        matrix(py, n, n, |r, c| mass[(r, c)])
    }

    /// The bias torques c(q, q') + g(q), shape (n,): Coriolis, centrifugal and
    /// gravity terms, the torques that give q'' = 0.
    ///
    /// Raises ValueError for a bad q or qd.
    fn bias<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.kinematics(q, Some(qd))?;
        let mut tau = vec![0.0; self.model.dof()];
        self.workspace
            .inverse_dynamics(&self.model, &self.zeros, &mut tau)
            .map_err(errors::robot)?;
        Ok(PyArray1::from_vec(py, tau))
    }

    /// The gravity torques g(q), shape (n,): the torques that hold the arm at rest
    /// at q.
    ///
    /// Raises ValueError for a bad q.
    fn gravity<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.kinematics(q, None)?;
        let mut tau = vec![0.0; self.model.dof()];
        self.workspace
            .gravity_torques(&self.model, &mut tau)
            .map_err(errors::robot)?;
        Ok(PyArray1::from_vec(py, tau))
    }

    /// Inverse dynamics (recursive Newton-Euler): the joint torques
    /// tau = M(q) q'' + c(q, q') + g(q), shape (n,).
    ///
    /// Raises ValueError for a bad q, qd or qdd.
    fn inverse_dynamics<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let qdd = self.joint_vector(qdd, "qdd")?.as_slice().to_vec();
        self.kinematics(q, Some(qd))?;
        let mut tau = vec![0.0; self.model.dof()];
        self.workspace
            .inverse_dynamics(&self.model, &qdd, &mut tau)
            .map_err(errors::robot)?;
        Ok(PyArray1::from_vec(py, tau))
    }

    /// Forward dynamics: the joint accelerations q'' = M(q)^-1 (tau - c - g),
    /// shape (n,), by the Cholesky factor of M(q).
    ///
    /// Raises ValueError for a bad q, qd or tau or where M(q) is numerically not
    /// positive definite.
    fn forward_dynamics<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let tau = self.joint_vector(tau, "tau")?.as_slice().to_vec();
        self.dynamics(q, Some(qd))?;
        let mut qdd = vec![0.0; self.model.dof()];
        self.workspace
            .forward_dynamics(&tau, &mut qdd)
            .map_err(errors::robot)?;
        Ok(PyArray1::from_vec(py, qdd))
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot(name={:?}, dof={}, links={})",
            self.model.name(),
            self.model.dof(),
            self.model.frames().len()
        )
    }
}
