//! The crate's one error type: every unusable robot file and every bad call argument is
//! a [`RobotError`] that names the offending element (with its line in the file);
//! nothing in the crate panics on input.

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
    /// The text is not well-formed XML (the message has the line and column).
    #[error("cannot parse the XML: {0}")]
    Parse(String),
    /// The file exceeds one of the loader's [`crate::LoadLimits`].
    #[error("the file exceeds the loader's limit of {limit} {what} (LoadLimits)")]
    LimitExceeded {
        /// What was counted.
        what: &'static str,
        /// The limit.
        limit: usize,
    },
    /// An element that cannot be used as it is.
    #[error("{element}: {reason}")]
    InvalidElement {
        /// The element and its line.
        element: String,
        /// What is wrong.
        reason: String,
    },
    /// An attribute that is needed is missing.
    #[error("{element}: the attribute {attribute:?} is missing")]
    MissingAttribute {
        /// The element and its line.
        element: String,
        /// The attribute.
        attribute: String,
    },
    /// An attribute's value is not a usable number or word, or lies outside the
    /// physical range ([`crate::load`]).
    #[error("{element}: {attribute} = {value:?}: {reason}")]
    InvalidAttribute {
        /// The element and its line.
        element: String,
        /// The attribute.
        attribute: String,
        /// The value as written.
        value: String,
        /// What is wrong.
        reason: String,
    },
    /// The robot has a floating base (a URDF `floating` or `planar` joint, an MJCF free
    /// joint): only fixed-base robots are modelled.
    #[error(
        "{element}: the robot has a floating base ({reason}); only fixed-base robots are supported"
    )]
    FloatingBase {
        /// The element and its line.
        element: String,
        /// What makes it floating.
        reason: String,
    },
    /// A joint to lock does not exist, is locked twice, or its position is outside its
    /// limits or not finite.
    #[error("cannot lock joint {joint:?}: {reason}")]
    InvalidLock {
        /// The joint name as given.
        joint: String,
        /// What is wrong.
        reason: String,
    },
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
    #[error("the robot file has no link")]
    NoLinks,
    /// The robot has no revolute, continuous or prismatic joint.
    #[error("the robot has no moving joint (revolute, continuous, prismatic; MJCF hinge, slide), or every one is locked")]
    NoMovingJoints,
    /// A joint type this crate does not model (a URDF spherical joint, an MJCF ball joint).
    #[error("joint {joint:?}: type {kind} is not supported (only revolute, continuous, prismatic and fixed; MJCF hinge and slide)")]
    UnsupportedJointType {
        /// The joint.
        joint: String,
        /// The URDF type name.
        kind: String,
    },
    /// A moving joint's axis has zero length.
    #[error("joint {joint:?}: the axis has zero length")]
    ZeroAxis {
        /// The joint.
        joint: String,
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
    #[error("{link}: mass {mass} is not positive")]
    NonPositiveMass {
        /// The link (or MJCF body) and its line.
        link: String,
        /// The mass given.
        mass: f64,
    },
    /// A link's inertia tensor has a negative principal moment or violates the
    /// triangle inequality of its principal moments.
    #[error("{link}: {reason}")]
    InvalidInertia {
        /// The link (or MJCF body, geom) and its line.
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
