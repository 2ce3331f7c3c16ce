//! `IcRobot`: a robot arm loaded from URDF with the data of one state, so that a C
//! or C++ program can simulate the arm (frame poses, point Jacobians, `M(q)`, the
//! bias `c + g`, forward dynamics) without another library. The queries go through
//! the control library's `RigidBodyDynamics`, the interface the constraints use,
//! so the simulation and the filter see the same dynamics.

use std::ffi::c_char;
use std::sync::Arc;

use invariance_control::RigidBodyDynamics;
use invariance_robot::{Model, Workspace};

use crate::args::{
    check_out, exact, exact_mut, free_handle, handle_mut, handle_ref, into_handle, string,
    write_out, Handle, IcVec3,
};
use crate::status::{guard, guard_void, CError, IcStatus};

/// A robot arm (URDF) with the data of one state `(q, q')`.
pub enum IcRobot {}

/// The value behind an [`IcRobot`]: the model, shared with every constraint set
/// built on it, and the data its queries read.
pub(crate) struct Robot {
    pub(crate) model: Arc<Model>,
    data: Workspace,
    /// A column-major `6 x n` Jacobian, transposed into the caller's row-major one.
    jacobian: Vec<f64>,
    updated: bool,
}

impl Handle for Robot {
    const TAG: u64 = 0x4943_524f_424f_5401;
    const NAME: &'static str = "IcRobot";
}

impl Robot {
    fn new(model: Model) -> Self {
        let data = RigidBodyDynamics::new_data(&model);
        let jacobian = vec![0.0; 6 * model.dof()];
        Self {
            model: Arc::new(model),
            data,
            jacobian,
            updated: false,
        }
    }

    fn require_update(&self) -> Result<(), CError> {
        if self.updated {
            Ok(())
        } else {
            Err(CError::invalid(
                "no state yet: call ic_robot_update(robot, q, qd) first",
            ))
        }
    }

    /// A link index, checked against the frames.
    pub(crate) fn check_link(&self, link: usize) -> Result<(), CError> {
        let count = self.model.frames().len();
        if link < count {
            Ok(())
        } else {
            Err(CError::new(
                IcStatus::DimensionMismatch,
                format!("link {link} is out of range: the robot has {count} links (0..{count})"),
            ))
        }
    }
}

/// Loads the robot in the URDF file `path` (a NUL-terminated UTF-8 path) into
/// `*robot`. Free it with `ic_robot_free`.
///
/// Errors: `IC_STATUS_IO` when the file cannot be read, `IC_STATUS_INVALID_ROBOT`
/// when it is no valid robot (the message says why).
///
/// # Safety
/// `path` is a NUL-terminated string; `robot` points to writable storage for a
/// pointer.
#[no_mangle]
pub unsafe extern "C" fn ic_robot_from_urdf_file(
    path: *const c_char,
    robot: *mut *mut IcRobot,
) -> IcStatus {
    guard("ic_robot_from_urdf_file", || {
        check_out(robot, "robot")?;
        // SAFETY: the caller's contract.
        let path = unsafe { string(path, "path") }?;
        let model = Model::from_urdf_file(path)?;
        // SAFETY: checked above.
        unsafe { write_out(robot, "robot", into_handle(Robot::new(model))) }
    })
}

/// Frees a robot (null: nothing happens). Constraint sets and filters built on it
/// keep their own reference to the model and stay valid.
///
/// # Safety
/// `robot` is null or a live `IcRobot` that is not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn ic_robot_free(robot: *mut IcRobot) {
    // SAFETY: the caller's contract.
    guard_void("ic_robot_free", || unsafe {
        free_handle::<Robot, _>(robot, "robot")
    });
}

/// The number `n` of moving joints (the length of `q`, `q'` and `tau`).
///
/// # Safety
/// `robot` is a live `IcRobot`; `dof` points to a writable `size_t`.
#[no_mangle]
pub unsafe extern "C" fn ic_robot_dof(robot: *const IcRobot, dof: *mut usize) -> IcStatus {
    guard("ic_robot_dof", || {
        // SAFETY: the caller's contract.
        let robot = unsafe { handle_ref::<Robot, _>(robot, "robot") }?;
        // SAFETY: as above.
        unsafe { write_out(dof, "dof", robot.model.dof()) }
    })
}

/// The number of links (URDF links, every one a frame constraints can be attached
/// to; indices `0..count`).
///
/// # Safety
/// `robot` is a live `IcRobot`; `count` points to a writable `size_t`.
#[no_mangle]
pub unsafe extern "C" fn ic_robot_link_count(robot: *const IcRobot, count: *mut usize) -> IcStatus {
    guard("ic_robot_link_count", || {
        // SAFETY: the caller's contract.
        let robot = unsafe { handle_ref::<Robot, _>(robot, "robot") }?;
        // SAFETY: as above.
        unsafe { write_out(count, "count", robot.model.frames().len()) }
    })
}

/// The index of the link called `name` (as in the URDF).
///
/// Errors: `IC_STATUS_INVALID_ARGUMENT` for an unknown name (the message lists the
/// links).
///
/// # Safety
/// `robot` is a live `IcRobot`; `name` a NUL-terminated string; `index` points to
/// a writable `size_t`.
#[no_mangle]
pub unsafe extern "C" fn ic_robot_link_index(
    robot: *const IcRobot,
    name: *const c_char,
    index: *mut usize,
) -> IcStatus {
    guard("ic_robot_link_index", || {
        // SAFETY: the caller's contract.
        let robot = unsafe { handle_ref::<Robot, _>(robot, "robot") }?;
        // SAFETY: as above.
        let name = unsafe { string(name, "name") }?;
        check_out(index, "index")?;
        let found = invariance_robot::link_index(&robot.model, name).map_err(|_| {
            let names: Vec<&str> = robot
                .model
                .frames()
                .iter()
                .map(|f| f.name.as_str())
                .collect();
            CError::invalid(format!(
                "no link named {name:?}; the links are {}",
                names.join(", ")
            ))
        })?;
        // SAFETY: as above.
        unsafe { write_out(index, "index", found) }
    })
}

/// The URDF limits of every joint, each buffer of length `n` (`len`): position
/// `lower`, `upper` (rad or m; `-inf`, `+inf` for a continuous joint), `velocity`
/// and `effort` (0 where the URDF gives none).
///
/// # Safety
/// `robot` is a live `IcRobot`; each buffer holds `len` writable doubles.
#[no_mangle]
pub unsafe extern "C" fn ic_robot_joint_limits(
    robot: *const IcRobot,
    lower: *mut f64,
    upper: *mut f64,
    velocity: *mut f64,
    effort: *mut f64,
    len: usize,
) -> IcStatus {
    guard("ic_robot_joint_limits", || {
        // SAFETY: the caller's contract.
        let robot = unsafe { handle_ref::<Robot, _>(robot, "robot") }?;
        let n = robot.model.dof();
        // SAFETY: as above; the four buffers are distinct by the contract.
        let (lower, upper, velocity, effort) = unsafe {
            (
                exact_mut(lower, len, n, "lower")?,
                exact_mut(upper, len, n, "upper")?,
                exact_mut(velocity, len, n, "velocity")?,
                exact_mut(effort, len, n, "effort")?,
            )
        };
        for (j, joint) in robot.model.joints().iter().enumerate() {
            lower[j] = joint.limits.lower;
            upper[j] = joint.limits.upper;
            velocity[j] = joint.limits.velocity;
            effort[j] = joint.limits.effort;
        }
        Ok(())
    })
}

/// Computes everything at the state `(q, q')` (each of length `n`): kinematics,
/// `M(q)`, its factor and the bias. The queries below read this state. Allocates
/// nothing.
///
/// # Safety
/// `robot` is a live `IcRobot` not used by another thread during the call; `q`
/// and `qd` hold `q_len`, `qd_len` doubles.
#[no_mangle]
pub unsafe extern "C" fn ic_robot_update(
    robot: *mut IcRobot,
    q: *const f64,
    q_len: usize,
    qd: *const f64,
    qd_len: usize,
) -> IcStatus {
    guard("ic_robot_update", || {
        // SAFETY: the caller's contract.
        let robot = unsafe { handle_mut::<Robot, _>(robot, "robot") }?;
        let n = robot.model.dof();
        // SAFETY: as above.
        let (q, qd) = unsafe { (exact(q, q_len, n, "q")?, exact(qd, qd_len, n, "qd")?) };
        robot.updated = false;
        robot.model.update(&mut robot.data, q, qd)?;
        robot.updated = true;
        Ok(())
    })
}

/// The pose of link `link` at the last update: its origin `position` (3) and its
/// rotation (3 x 3, row-major: the link's axes are the columns) in base
/// coordinates.
///
/// # Safety
/// `robot` is a live `IcRobot`; `position` holds `position_len`, `rotation`
/// `rotation_len` writable doubles.
#[no_mangle]
pub unsafe extern "C" fn ic_robot_frame_pose(
    robot: *const IcRobot,
    link: usize,
    position: *mut f64,
    position_len: usize,
    rotation: *mut f64,
    rotation_len: usize,
) -> IcStatus {
    guard("ic_robot_frame_pose", || {
        // SAFETY: the caller's contract.
        let robot = unsafe { handle_ref::<Robot, _>(robot, "robot") }?;
        robot.require_update()?;
        robot.check_link(link)?;
        // SAFETY: as above.
        let (position, rotation) = unsafe {
            (
                exact_mut(position, position_len, 3, "position")?,
                exact_mut(rotation, rotation_len, 9, "rotation")?,
            )
        };
        let model = &*robot.model;
        let origin = model.point_position(&robot.data, link, &[0.0; 3])?;
        let mut columns = [[0.0; 3]; 3];
        for (axis, column) in columns.iter_mut().enumerate() {
            let mut unit = [0.0; 3];
            unit[axis] = 1.0;
            *column = model.frame_axis(&robot.data, link, &unit)?;
        }
        position.copy_from_slice(&origin);
        for r in 0..3 {
            for c in 0..3 {
                rotation[3 * r + c] = columns[c][r];
            }
        }
        Ok(())
    })
}

/// The base-frame position of `point` (link coordinates) on `link` at the last
/// update.
///
/// # Safety
/// `robot` is a live `IcRobot`; `position` holds `position_len` writable doubles.
#[no_mangle]
pub unsafe extern "C" fn ic_robot_point_position(
    robot: *const IcRobot,
    link: usize,
    point: IcVec3,
    position: *mut f64,
    position_len: usize,
) -> IcStatus {
    guard("ic_robot_point_position", || {
        // SAFETY: the caller's contract.
        let robot = unsafe { handle_ref::<Robot, _>(robot, "robot") }?;
        robot.require_update()?;
        robot.check_link(link)?;
        // SAFETY: as above.
        let position = unsafe { exact_mut(position, position_len, 3, "position") }?;
        let p = robot
            .model
            .point_position(&robot.data, link, &point.into())?;
        position.copy_from_slice(&p);
        Ok(())
    })
}

/// The `6 x n` geometric Jacobian `[linear; angular]` of `point` (link
/// coordinates) on `link` at the last update, row-major into `jacobian`
/// (`len = 6 n`): entry (row `r`, joint `j`) at `jacobian[r * n + j]`.
///
/// # Safety
/// `robot` is a live `IcRobot` not used by another thread during the call;
/// `jacobian` holds `len` writable doubles.
#[no_mangle]
pub unsafe extern "C" fn ic_robot_point_jacobian(
    robot: *mut IcRobot,
    link: usize,
    point: IcVec3,
    jacobian: *mut f64,
    len: usize,
) -> IcStatus {
    guard("ic_robot_point_jacobian", || {
        // SAFETY: the caller's contract.
        let robot = unsafe { handle_mut::<Robot, _>(robot, "robot") }?;
        robot.require_update()?;
        robot.check_link(link)?;
        let n = robot.model.dof();
        // SAFETY: as above.
        let jacobian = unsafe { exact_mut(jacobian, len, 6 * n, "jacobian") }?;
        let Robot {
            model,
            data,
            jacobian: column_major,
            ..
        } = robot;
        model.point_jacobian(data, link, &point.into(), column_major)?;
        for r in 0..6 {
            for j in 0..n {
                jacobian[r * n + j] = column_major[6 * j + r];
            }
        }
        Ok(())
    })
}

/// The joint-space mass matrix `M(q)` at the last update, `n x n` row-major (it is
/// symmetric) into `mass` (`len = n n`).
///
/// # Safety
/// `robot` is a live `IcRobot`; `mass` holds `len` writable doubles.
#[no_mangle]
pub unsafe extern "C" fn ic_robot_mass_matrix(
    robot: *const IcRobot,
    mass: *mut f64,
    len: usize,
) -> IcStatus {
    guard("ic_robot_mass_matrix", || {
        // SAFETY: the caller's contract.
        let robot = unsafe { handle_ref::<Robot, _>(robot, "robot") }?;
        robot.require_update()?;
        let n = robot.model.dof();
        // SAFETY: as above.
        let mass = unsafe { exact_mut(mass, len, n * n, "mass") }?;
        let matrix = robot.data.mass_matrix()?;
        for r in 0..n {
            for c in 0..n {
                mass[r * n + c] = matrix[(r, c)];
            }
        }
        Ok(())
    })
}

/// The bias `c(q, q') + g(q)` at the last update (the torques that give
/// `q'' = 0`), length `n`.
///
/// # Safety
/// `robot` is a live `IcRobot`; `bias` holds `len` writable doubles.
#[no_mangle]
pub unsafe extern "C" fn ic_robot_bias(
    robot: *const IcRobot,
    bias: *mut f64,
    len: usize,
) -> IcStatus {
    guard("ic_robot_bias", || {
        // SAFETY: the caller's contract.
        let robot = unsafe { handle_ref::<Robot, _>(robot, "robot") }?;
        robot.require_update()?;
        let n = robot.model.dof();
        // SAFETY: as above.
        let bias = unsafe { exact_mut(bias, len, n, "bias") }?;
        bias.copy_from_slice(robot.model.bias(&robot.data)?);
        Ok(())
    })
}

/// Forward dynamics at the last update: `q'' = M(q)^-1 (tau - c - g)` (each of
/// length `n`). Allocates nothing.
///
/// # Safety
/// `robot` is a live `IcRobot`; `tau` holds `tau_len` doubles, `qdd` `qdd_len`
/// writable doubles.
#[no_mangle]
pub unsafe extern "C" fn ic_robot_forward_dynamics(
    robot: *const IcRobot,
    tau: *const f64,
    tau_len: usize,
    qdd: *mut f64,
    qdd_len: usize,
) -> IcStatus {
    guard("ic_robot_forward_dynamics", || {
        // SAFETY: the caller's contract.
        let robot = unsafe { handle_ref::<Robot, _>(robot, "robot") }?;
        robot.require_update()?;
        let n = robot.model.dof();
        // SAFETY: as above.
        let (tau, qdd) = unsafe {
            (
                exact(tau, tau_len, n, "tau")?,
                exact_mut(qdd, qdd_len, n, "qdd")?,
            )
        };
        if let Some(j) = tau.iter().position(|t| !t.is_finite()) {
            return Err(CError::invalid(format!(
                "tau[{j}] is not finite: {}",
                tau[j]
            )));
        }
        let bias = robot.model.bias(&robot.data)?;
        for ((out, t), b) in qdd.iter_mut().zip(tau).zip(bias) {
            *out = t - b;
        }
        robot.model.solve_mass(&robot.data, qdd)?;
        Ok(())
    })
}
