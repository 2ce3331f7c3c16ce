//! The robot as the control library's [`RigidBodyDynamics`]: the [`Model`] is the
//! immutable model and its [`Workspace`] the data of one state (the library's
//! model/data split), so that `invariance_control::RobotConstraints` can put planes,
//! boxes, keep-out spheres, joint limits and orientation cones on a URDF robot, and
//! one model (`Arc<Model>`) can serve several constraint sets and plants.
//!
//! A link of the library's trait is a frame index ([`FrameId::index`], one per URDF
//! link); [`link_index`] finds it by name.

use crate::error::RobotError;
use crate::model::{FrameId, Model};
use crate::workspace::Workspace;
use invariance_control::{Error, RigidBodyDynamics, RobotConstraints};
use nalgebra::{MatrixViewMut, Vector3, U6};

/// The library error for a robot error: the library's errors carry static text, so a
/// joint name in the robot error is dropped.
pub(crate) fn to_control(error: RobotError) -> Error {
    match error {
        RobotError::DimensionMismatch {
            what,
            expected,
            got,
        } => Error::DimensionMismatch {
            what,
            expected,
            got,
        },
        RobotError::NonFiniteInput(what) => Error::InvalidModel {
            what,
            reason: "contains a NaN or an infinite entry",
        },
        RobotError::StateNotComputed { .. } => Error::InvalidModel {
            what: "rigid-body dynamics",
            reason: "queried before update",
        },
        RobotError::MassMatrixNotPositiveDefinite { .. } => Error::InvalidModel {
            what: "rigid-body dynamics",
            reason: "the mass matrix is not positive definite at this configuration",
        },
        _ => Error::InvalidModel {
            what: "rigid-body dynamics",
            reason: "the robot model rejected the query",
        },
    }
}

/// The link index of the named URDF link, as [`RigidBodyDynamics`] counts links.
///
/// # Errors
/// [`RobotError`] for an unknown name.
pub fn link_index(model: &Model, name: &str) -> Result<usize, RobotError> {
    Ok(model.frame_id(name)?.index())
}

/// `constraints` with every finite URDF position limit of `model` added, narrowed
/// by `margin >= 0` on each side: `lower + margin <= q_j <= upper - margin`
/// (relative degree 2, parameter `gamma`). A continuous joint adds nothing.
///
/// # Errors
/// As the library's `with_joint_position_limits`, and
/// [`Error::InvalidParameter`] for a negative or non-finite margin or one that
/// leaves no room between the limits of some joint.
pub fn with_joint_position_limits<D: RigidBodyDynamics>(
    mut constraints: RobotConstraints<D>,
    model: &Model,
    gamma: f64,
    margin: f64,
) -> Result<RobotConstraints<D>, Error> {
    if !(margin >= 0.0 && margin.is_finite()) {
        return Err(Error::InvalidParameter {
            name: "joint limit margin",
            value: margin,
            reason: "must be finite and >= 0",
        });
    }
    for (joint, j) in model.joints().iter().enumerate() {
        let (lower, upper) = (j.limits.lower, j.limits.upper);
        if !(lower.is_finite() || upper.is_finite()) {
            continue;
        }
        if upper - lower <= 2.0 * margin {
            return Err(Error::InvalidParameter {
                name: "joint limit margin",
                value: margin,
                reason: "leaves no room between the URDF limits of some joint",
            });
        }
        constraints =
            constraints.with_joint_position_limits(joint, lower + margin, upper - margin, gamma)?;
    }
    Ok(constraints)
}

/// `constraints` with `|q'_j| <= fraction * v_j` added for every joint whose URDF
/// gives a velocity limit `v_j > 0` (relative degree 1, parameter `gamma`).
///
/// # Errors
/// As the library's `with_joint_velocity_limit`, and [`Error::InvalidParameter`]
/// unless `0 < fraction <= 1`.
pub fn with_joint_velocity_limits<D: RigidBodyDynamics>(
    mut constraints: RobotConstraints<D>,
    model: &Model,
    gamma: f64,
    fraction: f64,
) -> Result<RobotConstraints<D>, Error> {
    if !(fraction > 0.0 && fraction <= 1.0) {
        return Err(Error::InvalidParameter {
            name: "joint velocity limit fraction",
            value: fraction,
            reason: "must lie in (0, 1]",
        });
    }
    for (joint, j) in model.joints().iter().enumerate() {
        if j.limits.velocity > 0.0 {
            constraints = constraints.with_joint_velocity_limit(
                joint,
                fraction * j.limits.velocity,
                gamma,
            )?;
        }
    }
    Ok(constraints)
}

fn frame(model: &Model, link: usize) -> Result<FrameId, Error> {
    if link < model.frames().len() {
        Ok(FrameId(link))
    } else {
        Err(Error::DimensionMismatch {
            what: "link index (expected below the link count)",
            expected: model.frames().len(),
            got: link,
        })
    }
}

impl RigidBodyDynamics for Model {
    type Data = Workspace;

    fn new_data(&self) -> Workspace {
        Workspace::new(self)
    }

    fn dof(&self) -> usize {
        Model::dof(self)
    }

    fn link_count(&self) -> usize {
        self.frames().len()
    }

    fn update(&self, data: &mut Workspace, q: &[f64], qd: &[f64]) -> Result<(), Error> {
        data.update(self, q, qd).map_err(to_control)
    }

    fn solve_mass(&self, data: &Workspace, rhs: &mut [f64]) -> Result<(), Error> {
        if rhs.len() != Model::dof(self) {
            return Err(to_control(RobotError::DimensionMismatch {
                what: "rows of the right-hand side",
                expected: Model::dof(self),
                got: rhs.len(),
            }));
        }
        data.solve_mass_columns(rhs).map_err(to_control)
    }

    fn bias<'d>(&self, data: &'d Workspace) -> Result<&'d [f64], Error> {
        Ok(data.bias().map_err(to_control)?.as_slice())
    }

    fn point_position(
        &self,
        data: &Workspace,
        link: usize,
        point: &[f64; 3],
    ) -> Result<[f64; 3], Error> {
        let p = data
            .point_position(self, frame(self, link)?, &Vector3::from(*point))
            .map_err(to_control)?;
        Ok([p.x, p.y, p.z])
    }

    fn point_jacobian(
        &self,
        data: &Workspace,
        link: usize,
        point: &[f64; 3],
        out: &mut [f64],
    ) -> Result<(), Error> {
        let n = Model::dof(self);
        if out.len() != 6 * n {
            return Err(Error::DimensionMismatch {
                what: "point Jacobian buffer",
                expected: 6 * n,
                got: out.len(),
            });
        }
        // nalgebra views are column-major: entry (r, j) at 6 j + r, the trait's layout.
        let mut view = MatrixViewMut::<f64, U6, nalgebra::Dyn>::from_slice(out, n);
        data.point_jacobian(self, frame(self, link)?, &Vector3::from(*point), &mut view)
            .map_err(to_control)
    }

    fn point_bias_acceleration(
        &self,
        data: &Workspace,
        link: usize,
        point: &[f64; 3],
    ) -> Result<[f64; 6], Error> {
        let a = data
            .point_jdot_qdot(self, frame(self, link)?, &Vector3::from(*point))
            .map_err(to_control)?;
        Ok([a[0], a[1], a[2], a[3], a[4], a[5]])
    }

    fn frame_axis(
        &self,
        data: &Workspace,
        link: usize,
        axis: &[f64; 3],
    ) -> Result<[f64; 3], Error> {
        let pose = data
            .frame_pose(self, frame(self, link)?)
            .map_err(to_control)?;
        let w = pose.rot * Vector3::from(*axis);
        Ok([w.x, w.y, w.z])
    }
}
