//! The robot as the control library's [`RigidBodyDynamics`]: a [`Model`] and its
//! [`Workspace`], so that `invariance_control::RobotConstraints` can put planes, boxes,
//! keep-out spheres, joint limits and orientation cones on a URDF robot.
//!
//! A link of the library's trait is a frame index ([`FrameId::index`], one per URDF
//! link); [`RobotDynamics::link`] finds it by name.

use crate::error::RobotError;
use crate::model::{FrameId, JointLimits, Model};
use crate::workspace::Workspace;
use invariance_control::{Error, RigidBodyDynamics, RobotConstraints};
use nalgebra::{DVectorViewMut, MatrixViewMut, Vector3, U6};

/// A robot model with its per-state workspace.
#[derive(Debug, Clone)]
pub struct RobotDynamics {
    model: Model,
    workspace: Workspace,
}

/// The library error for a robot error: the library's errors carry static text, so a
/// joint name in the robot error is dropped.
fn to_control(error: RobotError) -> Error {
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

impl RobotDynamics {
    /// The model with a fresh workspace (every buffer allocated here, once).
    pub fn new(model: Model) -> RobotDynamics {
        let workspace = Workspace::new(&model);
        RobotDynamics { model, workspace }
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The workspace at the last update.
    pub fn workspace(&self) -> &Workspace {
        &self.workspace
    }

    /// The link index of the named URDF link.
    ///
    /// # Errors
    /// [`RobotError`] for an unknown name.
    pub fn link(&self, name: &str) -> Result<usize, RobotError> {
        Ok(self.model.frame_id(name)?.index())
    }

    /// A constraint set on this robot holding its URDF joint limits
    /// ([`with_joint_limits`]).
    ///
    /// # Errors
    /// As [`with_joint_limits`].
    pub fn constraints_with_joint_limits(
        self,
        position_gamma: f64,
        velocity_gamma: f64,
    ) -> Result<RobotConstraints<RobotDynamics>, Error> {
        let limits: Vec<_> = self.model.joints().iter().map(|j| j.limits).collect();
        with_joint_limits(
            RobotConstraints::new(self)?,
            &limits,
            position_gamma,
            velocity_gamma,
        )
    }

    fn frame(&self, link: usize) -> Result<FrameId, Error> {
        if link < self.model.frames().len() {
            Ok(FrameId(link))
        } else {
            Err(Error::DimensionMismatch {
                what: "link index (expected below the link count)",
                expected: self.model.frames().len(),
                got: link,
            })
        }
    }
}

/// `constraints` with the joint limits `limits` (one per joint, in chain order, as
/// the URDF gives them) added: for every joint its finite position limits
/// (relative degree 2, parameter `position_gamma`), then, for every joint with a
/// velocity limit (`velocity > 0`), `|q'_j| <= velocity` (relative degree 1,
/// `velocity_gamma`).
///
/// # Errors
/// As the library's `with_joint_position_limits` and `with_joint_velocity_limit`.
pub fn with_joint_limits<D: RigidBodyDynamics>(
    mut constraints: RobotConstraints<D>,
    limits: &[JointLimits],
    position_gamma: f64,
    velocity_gamma: f64,
) -> Result<RobotConstraints<D>, Error> {
    for (joint, l) in limits.iter().enumerate() {
        if l.lower.is_finite() || l.upper.is_finite() {
            constraints =
                constraints.with_joint_position_limits(joint, l.lower, l.upper, position_gamma)?;
        }
    }
    for (joint, l) in limits.iter().enumerate() {
        if l.velocity > 0.0 {
            constraints =
                constraints.with_joint_velocity_limit(joint, l.velocity, velocity_gamma)?;
        }
    }
    Ok(constraints)
}

impl RigidBodyDynamics for RobotDynamics {
    fn dof(&self) -> usize {
        self.model.dof()
    }

    fn link_count(&self) -> usize {
        self.model.frames().len()
    }

    fn update(&mut self, q: &[f64], qd: &[f64]) -> Result<(), Error> {
        self.workspace
            .update(&self.model, q, qd)
            .map_err(to_control)
    }

    fn solve_mass(&self, rhs: &mut [f64]) -> Result<(), Error> {
        let n = rhs.len();
        let mut view = DVectorViewMut::from_slice(rhs, n);
        self.workspace
            .solve_mass_in_place(&mut view)
            .map_err(to_control)
    }

    fn bias(&self) -> Result<&[f64], Error> {
        Ok(self.workspace.bias().map_err(to_control)?.as_slice())
    }

    fn point_position(&self, link: usize, point: &[f64; 3]) -> Result<[f64; 3], Error> {
        let p = self
            .workspace
            .point_position(&self.model, self.frame(link)?, &Vector3::from(*point))
            .map_err(to_control)?;
        Ok([p.x, p.y, p.z])
    }

    fn point_jacobian(&self, link: usize, point: &[f64; 3], out: &mut [f64]) -> Result<(), Error> {
        let n = self.model.dof();
        if out.len() != 6 * n {
            return Err(Error::DimensionMismatch {
                what: "point Jacobian buffer",
                expected: 6 * n,
                got: out.len(),
            });
        }
        // nalgebra views are column-major: entry (r, j) at 6 j + r, the trait's layout.
        let mut view = MatrixViewMut::<f64, U6, nalgebra::Dyn>::from_slice(out, n);
        self.workspace
            .point_jacobian(
                &self.model,
                self.frame(link)?,
                &Vector3::from(*point),
                &mut view,
            )
            .map_err(to_control)
    }

    fn point_bias_acceleration(&self, link: usize, point: &[f64; 3]) -> Result<[f64; 6], Error> {
        let a = self
            .workspace
            .point_jdot_qdot(&self.model, self.frame(link)?, &Vector3::from(*point))
            .map_err(to_control)?;
        Ok([a[0], a[1], a[2], a[3], a[4], a[5]])
    }

    fn frame_axis(&self, link: usize, axis: &[f64; 3]) -> Result<[f64; 3], Error> {
        let pose = self
            .workspace
            .frame_pose(&self.model, self.frame(link)?)
            .map_err(to_control)?;
        let w = pose.rot * Vector3::from(*axis);
        Ok([w.x, w.y, w.z])
    }
}
