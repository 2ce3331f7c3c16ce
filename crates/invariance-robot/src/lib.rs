//! Kinematics and dynamics of fixed-base robots (serial arms and kinematic trees) loaded
//! from URDF or MJCF, in the spatial-vector formulation of Featherstone, "Rigid Body
//! Dynamics Algorithms" (2008).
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
//! * [`urdf`] and [`mjcf`] read and validate a file (on one XML layer with the size
//!   limits and physical ranges of [`load`]); [`model`] is the tree they produce
//!   (bodies are links merged across fixed joints; every link stays a named frame);
//!   [`locked`] holds joints at given positions.
//! * [`workspace`] is the per-state cache; [`kinematics`], [`jacobian`], [`crba`], [`rnea`]
//!   and [`forward_dynamics`] are the algorithms, one per module.
//!
//! [`dynamics`] makes the [`Model`] (with the [`Workspace`] as its data) the control
//! library's `RigidBodyDynamics`, for its `RobotConstraints`.
//!
//! [`uncertainty`] turns a payload the model lacks and errors of the inertial
//! parameters into the library's model error bound (SPEC 14.4).
//!
//! Nothing allocates after [`Workspace::new`]. Joint armature is part of `M(q)`; viscous
//! damping is exposed as `D q'` ([`Workspace::damping_torques`]) for the plant and the
//! filter's model to add; Coulomb friction is read and exposed only.

#![deny(missing_docs)]

pub mod crba;
mod description;
pub mod dynamics;
pub mod error;
pub mod forward_dynamics;
pub mod jacobian;
pub mod kinematics;
pub mod load;
pub mod locked;
pub mod mjcf;
pub mod model;
pub mod rnea;
pub mod spatial;
pub mod uncertainty;
pub mod urdf;
pub mod workspace;
mod xml;

pub use dynamics::{link_index, with_joint_position_limits, with_joint_velocity_limits};
pub use error::RobotError;
pub use load::{LoadLimits, LoadOptions, LoadWarning, Loaded};
pub use model::{
    Body, EffortBox, Frame, FrameId, Joint, JointKind, JointLimits, Model, DEFAULT_GRAVITY,
};
pub use spatial::{ForceVector, MotionVector, SpatialInertia, Transform};
pub use uncertainty::{InertialParameterError, PayloadError};
pub use workspace::Workspace;
