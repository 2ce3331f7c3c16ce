//! The crate's one error type: every unusable URDF and every bad call argument is a
//! [`RobotError`] that names the offending element; nothing in the crate panics on input.

use thiserror::Error;

/// Everything that can go wrong when loading a robot or evaluating its dynamics.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RobotError {
    /// The file could not be read.
    #[error("cannot read {path}: {message}")]
    Io {
        /// The path as given.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// The text is not a URDF document `urdf-rs` can parse.
    #[error("cannot parse the URDF: {0}")]
    Parse(String),
    /// Two links, or two joints, have the same name.
    #[error("{element} name {name:?} is used more than once")]
    DuplicateName {
        /// `"link"` or `"joint"`.
        element: &'static str,
        /// The repeated name.
        name: String,
    },
    /// A joint names a parent or child link that does not exist.
    #[error("joint {joint:?}: its {role} link {link:?} does not exist")]
    UnknownLink {
        /// The joint.
        joint: String,
        /// `"parent"` or `"child"`.
        role: &'static str,
        /// The missing link's name.
        link: String,
    },
    /// A link is the child of more than one joint.
    #[error("link {link:?} has two parents (joints {first:?} and {second:?})")]
    MultipleParents {
        /// The link.
        link: String,
        /// The first joint naming it as child.
        first: String,
        /// The second joint naming it as child.
        second: String,
    },
    /// More than one link has no parent.
    #[error("more than one root link: {first:?} and {second:?} both have no parent joint")]
    MultipleRoots {
        /// The first root link.
        first: String,
        /// The second root link.
        second: String,
    },
    /// The joints form a closed loop.
    #[error("kinematic loop through joint {joint:?}")]
    KinematicLoop {
        /// A joint on the loop.
        joint: String,
    },
    /// The robot has no link.
    #[error("the URDF has no link")]
    NoLinks,
    /// The robot has no revolute, continuous or prismatic joint.
    #[error("the URDF has no revolute, continuous or prismatic joint")]
    NoMovingJoints,
    /// A joint type this crate does not model (floating, planar, spherical).
    #[error("joint {joint:?}: type {kind} is not supported (only revolute, continuous, prismatic and fixed)")]
    UnsupportedJointType {
        /// The joint.
        joint: String,
        /// The URDF type name.
        kind: String,
    },
    /// Two moving joints hang off the same rigid body: only serial chains are supported.
    #[error("link {link:?} carries two moving joints ({first:?} and {second:?}): only serial chains are supported")]
    BranchingChain {
        /// The link (or the body it is fixed to) carrying both joints.
        link: String,
        /// The first moving joint.
        first: String,
        /// The second moving joint.
        second: String,
    },
    /// A moving joint's axis has zero length.
    #[error("joint {joint:?}: the axis has zero length")]
    ZeroAxis {
        /// The joint.
        joint: String,
    },
    /// A NaN or infinite number in the URDF.
    #[error("{element} {name:?}: {field} is not finite")]
    NonFinite {
        /// `"link"` or `"joint"`.
        element: &'static str,
        /// The element's name.
        name: String,
        /// Which number.
        field: &'static str,
    },
    /// A joint's lower position limit exceeds its upper one.
    #[error("joint {joint:?}: lower limit {lower} is above upper limit {upper}")]
    InvalidLimits {
        /// The joint.
        joint: String,
        /// The lower limit.
        lower: f64,
        /// The upper limit.
        upper: f64,
    },
    /// A link's mass is negative, or zero while its inertia tensor is not.
    #[error("link {link:?}: mass {mass} is not positive")]
    NonPositiveMass {
        /// The link.
        link: String,
        /// The mass given.
        mass: f64,
    },
    /// A link's inertia tensor is not symmetric positive definite or violates the
    /// triangle inequality of its principal moments.
    #[error("link {link:?}: {reason}")]
    InvalidInertia {
        /// The link.
        link: String,
        /// What is wrong.
        reason: String,
    },
    /// A moving joint carries no mass at all, so the mass matrix would be singular.
    #[error("joint {joint:?} moves only massless links: the mass matrix would be singular")]
    MasslessJoint {
        /// The joint.
        joint: String,
    },
    /// No link frame of that name.
    #[error("no link named {0:?}")]
    UnknownFrame(String),
    /// A vector or matrix argument has the wrong size.
    #[error("{what}: expected {expected} entries, got {got}")]
    DimensionMismatch {
        /// Which argument.
        what: &'static str,
        /// The size the model needs.
        expected: usize,
        /// The size given.
        got: usize,
    },
    /// An argument contains NaN or an infinity.
    #[error("{0} contains a NaN or an infinite entry")]
    NonFiniteInput(&'static str),
    /// A query needs a state that has not been computed yet.
    #[error("call {needed} on the workspace before this query")]
    StateNotComputed {
        /// The update call needed first.
        needed: &'static str,
    },
    /// The mass matrix is numerically not positive definite at this configuration.
    #[error("the mass matrix is not positive definite at this configuration (pivot {pivot} of joint {joint:?})")]
    MassMatrixNotPositiveDefinite {
        /// The joint whose pivot failed.
        joint: String,
        /// The pivot value.
        pivot: f64,
    },
}
