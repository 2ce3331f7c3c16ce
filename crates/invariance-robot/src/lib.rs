//! Kinematics and dynamics of serial robot arms loaded from URDF, in the spatial-vector
//! formulation of Featherstone, "Rigid Body Dynamics Algorithms" (2008).
//!
//! ```no_run
//! use invariance_robot::{Model, Workspace};
//! # fn main() -> Result<(), invariance_robot::RobotError> {
//! let model = Model::from_urdf_file("robots/panda/panda.urdf")?;
//! let mut ws = Workspace::new(&model); // every buffer, once
//! let (q, qd) = (vec![0.1; model.dof()], vec![0.0; model.dof()]);
//! ws.update(&model, &q, &qd)?; // kinematics, M(q), its Cholesky factor, c + g
//! let tool = model.default_tool();
//! let mut jacobian = nalgebra::Matrix6xX::zeros(model.dof());
//! ws.point_jacobian(&model, tool, &nalgebra::Vector3::zeros(), &mut jacobian)?;
//! let mut qdd = vec![0.0; model.dof()];
//! ws.forward_dynamics(&vec![0.0; model.dof()], &mut qdd)?; // free fall
//! # Ok(()) }
//! ```
//!
//! * [`spatial`]: motion and force vectors, Plücker transforms, spatial inertias, and
//!   the sign and ordering conventions used everywhere.
//! * [`urdf`] loads and validates a file; [`model`] is the chain it produces (bodies are
//!   links merged across fixed joints; every link stays a named frame).
//! * [`workspace`] is the per-state cache; [`kinematics`], [`jacobian`], [`crba`], [`rnea`]
//!   and [`forward_dynamics`] are the algorithms, one per module.
//!
//! [`dynamics`] makes the [`Model`] (with the [`Workspace`] as its data) the control
//! library's `RigidBodyDynamics`, for its `RobotConstraints`.
//!
//! Nothing allocates after [`Workspace::new`]. Joint damping and friction are read from
//! the URDF and exposed, but the dynamics are those of the frictionless chain.

#![deny(missing_docs)]

pub mod crba;
pub mod dynamics;
pub mod error;
pub mod forward_dynamics;
pub mod jacobian;
pub mod kinematics;
pub mod model;
pub mod rnea;
pub mod spatial;
pub mod urdf;
pub mod workspace;

pub use dynamics::{link_index, with_joint_position_limits, with_joint_velocity_limits};
pub use error::RobotError;
pub use model::{Body, Frame, FrameId, Joint, JointKind, JointLimits, Model, DEFAULT_GRAVITY};
pub use spatial::{ForceVector, MotionVector, SpatialInertia, Transform};
pub use workspace::Workspace;
