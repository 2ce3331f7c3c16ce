//! The kinematic tree: joints, rigid bodies (links merged across fixed joints) and named
//! link frames.
//!
//! # Bodies, frames and coordinates
//!
//! The tree has `n` moving joints (revolute, continuous or prismatic) and `n + 1`
//! bodies. Body 0 is the fixed **base**: the root link and every link attached to it by
//! fixed joints. Body `i` (`1..=n`) is moved by joint `i − 1` (joints are indexed from
//! zero, depth first from the root in file order; `q[i − 1]` is its coordinate) and is
//! the child link of that joint together with every link fixed to it. Its parent body
//! [`Joint::parent_body`] `λ(i) < i` (Featherstone's parent array, §4.1.2): a serial
//! chain has `λ(i) = i − 1`, a tree branches where two joints share a parent body. A
//! body's coordinate frame is the frame of that joint's child link, as in URDF: it
//! coincides with the joint frame, and the joint axis is constant in it. The **base
//! frame** (world) is the root link's frame; every pose and Jacobian the crate returns
//! to a caller is in base coordinates.
//!
//! Every URDF link stays available as a [`Frame`]: the body it belongs to and its fixed
//! pose in that body's frame. Body inertias are the sums of the spatial inertias of the
//! merged links, each transformed into the body frame
//! ([`crate::spatial::Transform::inertia_to_parent`]).

use crate::error::RobotError;
use crate::spatial::{MotionVector, SpatialInertia, Transform};
use nalgebra::{Unit, Vector3};

/// The default gravity vector, in base coordinates (m/s²).
pub const DEFAULT_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// The type of a moving joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis, within position limits.
    Revolute,
    /// Rotation about the axis without position limits.
    Continuous,
    /// Translation along the axis.
    Prismatic,
}

impl JointKind {
    /// The URDF type name.
    pub fn urdf_name(&self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
        }
    }

    /// Whether the joint rotates (revolute or continuous).
    pub fn is_rotational(&self) -> bool {
        !matches!(self, JointKind::Prismatic)
    }
}

/// A joint's limits as the URDF `<limit>` gives them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lower position limit (rad or m); `−∞` for a continuous joint.
    pub lower: f64,
    /// Upper position limit (rad or m); `+∞` for a continuous joint.
    pub upper: f64,
    /// Velocity limit (rad/s or m/s); 0 where the URDF gives none (URDF 1.0 default).
    pub velocity: f64,
    /// Effort limit (N m or N); 0 where the URDF gives none (URDF 1.0 default).
    pub effort: f64,
}

/// A moving joint of the tree.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// The URDF joint name.
    pub name: String,
    /// Revolute, continuous or prismatic.
    pub kind: JointKind,
    /// The URDF parent link (possibly merged into the parent body).
    pub parent_link: String,
    /// The URDF child link, whose frame is the moved body's frame.
    pub child_link: String,
    /// The body the joint hangs from, `λ(i)` of its body `i` (0 is the base); always
    /// below the joint's own body index.
    pub parent_body: usize,
    /// The joint frame's pose in the parent body's frame at `q = 0`: the URDF `<origin>`
    /// composed with the fixed placements of merged links on the way.
    pub placement: Transform,
    /// The unit joint axis in the joint (child body) frame.
    pub axis: Unit<Vector3<f64>>,
    /// Position, velocity and effort limits.
    pub limits: JointLimits,
    /// Viscous damping `d` (N m s/rad or N s/m; URDF `<dynamics damping>`, MJCF joint
    /// `damping`): the joint torque `−d q'`. Not part of the bias `c + g`; the plant and
    /// the filter's model add `D q'` ([`crate::Workspace::damping_torques`]).
    pub damping: f64,
    /// Coulomb friction (N m or N; URDF `<dynamics friction>`, MJCF `frictionloss`).
    /// Read and exposed only: no algorithm of the crate uses it.
    pub friction: f64,
    /// Armature (rotor inertia reflected through the gear, kg m² or kg; MJCF joint
    /// `armature`, 0 from URDF): added to the joint's diagonal entry of `M(q)`.
    pub armature: f64,
}

impl Joint {
    /// The motion subspace `S` in the child body frame: `[a; 0]` for a rotation about the
    /// axis `a`, `[0; a]` for a translation along it.
    pub fn motion_subspace(&self) -> MotionVector {
        let a = self.axis.into_inner();
        if self.kind.is_rotational() {
            MotionVector::new(a, Vector3::zeros())
        } else {
            MotionVector::new(Vector3::zeros(), a)
        }
    }

    /// The pose of the child body's frame in the parent body's frame at coordinate `q`:
    /// the placement followed by the joint motion.
    pub fn child_pose(&self, q: f64) -> Transform {
        if self.kind.is_rotational() {
            self.placement.compose(&Transform::rotation(&self.axis, q))
        } else {
            self.placement
                .compose(&Transform::translation(self.axis.into_inner() * q))
        }
    }
}

/// A rigid body: one or more URDF links merged across fixed joints.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// The link whose frame is the body frame (the root link for the base, the child
    /// link of the moving joint otherwise).
    pub link: String,
    /// The merged spatial inertia in the body frame.
    pub inertia: SpatialInertia,
}

/// A named frame: one URDF link's frame, rigidly attached to a body.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// The URDF link name.
    pub name: String,
    /// The body it belongs to (0 is the base).
    pub body: usize,
    /// The frame's pose in the body frame.
    pub placement: Transform,
    /// The link's own mass (before merging), for display.
    pub mass: f64,
}

/// The index of a named frame in [`Model::frames`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct FrameId(pub(crate) usize);

impl FrameId {
    /// The index into [`Model::frames`].
    pub fn index(&self) -> usize {
        self.0
    }
}

/// A kinematic tree with a fixed base and its inertias, loaded from URDF
/// ([`Model::from_urdf_file`]) or MJCF ([`Model::from_mjcf_file`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    pub(crate) name: String,
    pub(crate) joints: Vec<Joint>,
    pub(crate) bodies: Vec<Body>,
    pub(crate) frames: Vec<Frame>,
    pub(crate) gravity: Vector3<f64>,
    pub(crate) default_tool: FrameId,
    pub(crate) locked: Vec<(String, f64)>,
}

/// The torque (or force) box of the URDF effort limits, `lower ≤ τ ≤ upper` per joint:
/// `±effort` where the file gives an effort above 0, `∓∞` where it gives none (effort 0,
/// the URDF default). The control library's input limits are built from the two
/// vectors by the caller.
#[derive(Debug, Clone, PartialEq)]
pub struct EffortBox {
    /// `−effort`, or `−∞` for a joint without an effort limit.
    pub lower: Vec<f64>,
    /// `effort`, or `+∞` for a joint without an effort limit.
    pub upper: Vec<f64>,
}

impl EffortBox {
    /// Whether no joint has an effort limit (every bound infinite).
    pub fn is_unbounded(&self) -> bool {
        self.upper.iter().all(|u| u.is_infinite())
    }
}

impl Model {
    /// The URDF robot name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The number of moving joints `n` (the length of `q`).
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The moving joints, depth first from the base in file order (a joint's parent
    /// body always comes before its own).
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// The `n + 1` bodies: the base, then the body moved by each joint.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// Every URDF link as a frame, in file order.
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }

    /// The frame of a link by name.
    pub fn frame_id(&self, link: &str) -> Result<FrameId, RobotError> {
        self.frames
            .iter()
            .position(|f| f.name == link)
            .map(FrameId)
            .ok_or_else(|| RobotError::UnknownFrame(link.to_string()))
    }

    /// The frame behind an id.
    pub fn frame(&self, id: FrameId) -> Result<&Frame, RobotError> {
        self.frames
            .get(id.0)
            .ok_or_else(|| RobotError::UnknownFrame(format!("#{}", id.0)))
    }

    /// The default tool frame: an MJCF file's last site on the last body if it has one,
    /// otherwise the last link, in file order, attached to the last body (for a serial
    /// chain, the tip).
    pub fn default_tool(&self) -> FrameId {
        self.default_tool
    }

    /// Gravity in base coordinates (default [`DEFAULT_GRAVITY`]).
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// Sets gravity (base coordinates); it must be finite.
    pub fn set_gravity(&mut self, gravity: Vector3<f64>) -> Result<(), RobotError> {
        if !gravity.iter().all(|g| g.is_finite()) {
            return Err(RobotError::NonFiniteInput("gravity"));
        }
        self.gravity = gravity;
        Ok(())
    }

    /// The joints held fixed by [`Model::locked`] (or [`crate::LoadOptions::locked`]),
    /// with their positions, in the order they were locked.
    pub fn locked_joints(&self) -> &[(String, f64)] {
        &self.locked
    }

    /// The body each body hangs from: `λ(i)` for body `i ≥ 1` (0 for the base itself).
    pub fn parent_body(&self, body: usize) -> usize {
        match body.checked_sub(1).and_then(|j| self.joints.get(j)) {
            Some(joint) => joint.parent_body,
            None => 0,
        }
    }

    /// The effort limits as a torque box ([`EffortBox`]).
    pub fn effort_box(&self) -> EffortBox {
        let upper: Vec<f64> = self
            .joints
            .iter()
            .map(|j| {
                if j.limits.effort > 0.0 {
                    j.limits.effort
                } else {
                    f64::INFINITY
                }
            })
            .collect();
        EffortBox {
            lower: upper.iter().map(|u| -u).collect(),
            upper,
        }
    }

    /// The mass of the moving bodies (the base excluded).
    pub fn moving_mass(&self) -> f64 {
        self.bodies.iter().skip(1).map(|b| b.inertia.mass).sum()
    }

    /// The mass of every link, the base included.
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.inertia.mass).sum()
    }

    /// Checks that `v` has `n` finite entries.
    pub(crate) fn check_joint_vector(
        &self,
        what: &'static str,
        v: &[f64],
    ) -> Result<(), RobotError> {
        if v.len() != self.dof() {
            return Err(RobotError::DimensionMismatch {
                what,
                expected: self.dof(),
                got: v.len(),
            });
        }
        if !v.iter().all(|x| x.is_finite()) {
            return Err(RobotError::NonFiniteInput(what));
        }
        Ok(())
    }
}
