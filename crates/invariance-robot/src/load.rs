//! What a loader accepts and what it reports besides the model: [`LoadOptions`] (joints
//! to lock, whether non-physical inertias are accepted, the [`LoadLimits`]) and
//! [`Loaded`] (the model with its [`LoadWarning`]s).
//!
//! # Limits
//!
//! A robot file is untrusted input, so a loader bounds what it reads before it
//! allocates for it ([`LoadLimits`], defaults in parentheses): the file size (16 MiB),
//! the number of XML nodes (200 000), their nesting depth (256), the number of links
//! (MJCF bodies and sites, 4 096), of joints of every kind (4 096) and of moving joints
//! (512), and for MJCF the number of included files (64). The largest file of
//! `example-robot-data` (`tiago_dual.urdf`: 211 kB, 101 moving joints) is far inside
//! them; the memory and time of a load against the size of the file are in
//! `BENCHMARKS.md`. Each limit exceeded is [`crate::RobotError::LimitExceeded`].
//!
//! # Physical ranges
//!
//! Numbers that enter the dynamics are bounded by ranges well beyond any robot and far
//! below where the products of the algorithms (mass times length squared, summed over
//! the bodies) would overflow `f64`: lengths (origins, centres of mass, geometry
//! sizes) at most [`MAX_LENGTH`] in magnitude, masses at most [`MAX_MASS`], rotational
//! inertias at most `MAX_MASS * MAX_LENGTH²`, angles at most [`MAX_ANGLE`], armature at
//! most `MAX_MASS * MAX_LENGTH²`, damping and friction finite and `>= 0`. A number
//! outside them is [`crate::RobotError::InvalidAttribute`] naming the element and attribute.
//! Joint limits only need to be ordered (`lower <= upper`), with velocity and effort
//! limits `>= 0` (0 is the URDF default: not given).

use crate::model::Model;
use std::fmt;

/// The largest length a robot file may give (m): origins, centres of mass, sizes.
pub const MAX_LENGTH: f64 = 1e4;
/// The largest mass a robot file may give (kg).
pub const MAX_MASS: f64 = 1e7;
/// The largest angle a robot file may give (rad; an MJCF angle in degrees is converted
/// first).
pub const MAX_ANGLE: f64 = 1e4;

/// Upper bounds on what a loader reads (see the module docs); every field is a count
/// except `max_file_bytes`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LoadLimits {
    /// The largest file (bytes), each included MJCF file counted on its own.
    pub max_file_bytes: usize,
    /// The most XML nodes (elements, text, comments) in one file.
    pub max_xml_nodes: usize,
    /// The deepest nesting of XML elements.
    pub max_depth: usize,
    /// The most links (URDF links; MJCF bodies, sites and the joint frames between).
    pub max_links: usize,
    /// The most joints of every kind, fixed ones included.
    pub max_joints: usize,
    /// The most moving joints (the length of `q`).
    pub max_moving_joints: usize,
    /// The most files an MJCF document may include, all levels together.
    pub max_includes: usize,
}

impl Default for LoadLimits {
    fn default() -> Self {
        LoadLimits {
            max_file_bytes: 16 << 20,
            max_xml_nodes: 200_000,
            max_depth: 256,
            max_links: 4096,
            max_joints: 4096,
            max_moving_joints: 512,
            max_includes: 64,
        }
    }
}

/// How to load a robot file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LoadOptions {
    /// Joints held at the given positions (rad or m): the model is
    /// [`Model::locked`] with them after loading.
    pub locked: Vec<(String, f64)>,
    /// Accept a link whose inertia tensor has a negative principal moment or breaks the
    /// triangle inequality (a slightly negative moment from a CAD export): the link is
    /// kept as written and a [`LoadWarning`] says so. Off by default, when such a link
    /// is [`crate::RobotError::InvalidInertia`].
    pub accept_nonphysical_inertia: bool,
    /// Size bounds.
    pub limits: LoadLimits,
}

impl LoadOptions {
    /// Options that lock `joints` at the given positions.
    pub fn with_locked<S: Into<String>>(
        mut self,
        joints: impl IntoIterator<Item = (S, f64)>,
    ) -> Self {
        self.locked
            .extend(joints.into_iter().map(|(name, value)| (name.into(), value)));
        self
    }

    /// Options that accept non-physical inertias with a warning.
    pub fn accepting_nonphysical_inertia(mut self) -> Self {
        self.accept_nonphysical_inertia = true;
        self
    }
}

/// Something a loader accepted but the user should know about.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LoadWarning {
    /// The element, as in error messages (`link "l1" (line 12)`).
    pub element: String,
    /// What was accepted and what it means.
    pub message: String,
}

impl fmt::Display for LoadWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.element, self.message)
    }
}

/// A loaded model and the warnings of its loading.
#[derive(Debug, Clone, PartialEq)]
pub struct Loaded {
    /// The model.
    pub model: Model,
    /// What was accepted with a warning, in file order.
    pub warnings: Vec<LoadWarning>,
}
