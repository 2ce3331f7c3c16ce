//! Constraint kinds: one file per kind, each one type with its fields, checks and
//! models, and one registry (`constraint_kinds!` below) that names them all.
//!
//! A kind is what the plants make of it:
//!
//! * a **position kind** ([`PositionKind`]) is a function `h(q)` of the Cartesian
//!   position of the position plants, written once for `f64` and dual numbers,
//!   with its checks, linear form, outline and motions;
//! * a **robot kind** ([`RobotKind`]) adds rows to a robot arm's
//!   `RobotConstraints`, checked against the arm's URDF model;
//! * a kind may be both (`plane`).
//!
//! The registry generates [`Shape`] (the parser's dispatch on `kind = "..."`),
//! [`Shape::KINDS`], [`Shape::kind_name`], the accessors [`Shape::position`] and
//! [`Shape::robot`], and with them the one refusal of a kind on a plant it does
//! not apply to ([`Shape::check_on_position_plant`], [`Shape::check_on_arm`]).

use super::check::Check;
use super::motion::moving_knots;
use super::perceived::PerceivedSpec;
use super::tagged::{one_line, tagged_value};
use crate::error::ScenarioError;
use crate::perception::PerceivedQuantity;
use invariance_control::{LinearConstraint, PiecewisePolynomial, Scalar};
use serde::Deserialize;

pub(crate) mod autodiff;
mod ball;
mod box_faces;
mod joint_limits;
mod joint_velocity_limits;
mod keep_out_sphere;
mod keep_out_spheres;
mod obstacle;
mod orientation_cone;
mod plane;
pub mod position;
pub mod robot;
mod sphere;

pub use box_faces::BOX_FACES;
pub use position::{LinearForm, Measurable, MeasuredGeometry, Outline, PositionKind};
pub use robot::{Arm, ArmConstraints, RobotKind};

/// The registry of constraint kinds: `"name" => module::Type`, one line per kind,
/// grouped by the plants a kind applies to. It re-exports each type and
/// generates [`Shape`] (one variant per kind, read from `kind = "name"`), the
/// owned [`PositionShape`] of the position kinds, [`Shape::KINDS`],
/// [`Shape::kind_name`], [`Shape::position`], [`Shape::to_position`] and
/// [`Shape::robot`].
macro_rules! constraint_kinds {
    (
        position and robot: $($both_name:literal => $both_module:ident::$both:ident,)*
        position: $($position_name:literal => $position_module:ident::$position:ident,)*
        robot: $($robot_name:literal => $robot_module:ident::$robot:ident,)*
    ) => {
        $(pub use $both_module::$both;)*
        $(pub use $position_module::$position;)*
        $(pub use $robot_module::$robot;)*

        /// The constraint kinds; `kind = "..."` names one ([`Shape::KINDS`]).
        #[derive(Clone, Debug, PartialEq, Deserialize)]
        pub enum Shape {
            $(
                #[doc = concat!("`kind = \"", $both_name, "\"`, see [`", stringify!($both), "`].")]
                #[serde(rename = $both_name)]
                $both($both),
            )*
            $(
                #[doc = concat!("`kind = \"", $position_name, "\"`, see [`", stringify!($position), "`].")]
                #[serde(rename = $position_name)]
                $position($position),
            )*
            $(
                #[doc = concat!("`kind = \"", $robot_name, "\"`, see [`", stringify!($robot), "`].")]
                #[serde(rename = $robot_name)]
                $robot($robot),
            )*
        }

        /// A position kind, owned: what automatic differentiation evaluates
        /// (`autodiff::PositionConstraints`).
        #[derive(Clone, Debug, PartialEq)]
        pub(crate) enum PositionShape {
            $($both($both),)*
            $($position($position),)*
        }

        impl Shape {
            /// The kinds, as written in `kind = "..."`, in the parser's order.
            pub const KINDS: &'static [&'static str] =
                &[$($both_name,)* $($position_name,)* $($robot_name,)*];

            /// The kind, as written in `kind = "..."` (one of [`Self::KINDS`]).
            pub fn kind_name(&self) -> &'static str {
                match self {
                    $(Shape::$both(_) => $both_name,)*
                    $(Shape::$position(_) => $position_name,)*
                    $(Shape::$robot(_) => $robot_name,)*
                }
            }

            /// The kind as a function of the Cartesian position; `None` for a
            /// robot kind.
            pub fn position(&self) -> Option<&dyn PositionKind> {
                match self {
                    $(Shape::$both(kind) => Some(kind),)*
                    $(Shape::$position(kind) => Some(kind),)*
                    $(Shape::$robot(_) => None,)*
                }
            }

            /// [`Shape::position`] owned, for automatic differentiation.
            pub(crate) fn to_position(&self) -> Option<PositionShape> {
                match self {
                    $(Shape::$both(kind) => Some(PositionShape::$both(kind.clone())),)*
                    $(Shape::$position(kind) => Some(PositionShape::$position(kind.clone())),)*
                    $(Shape::$robot(_) => None,)*
                }
            }

            /// The kind as rows of a robot arm's constraint set; `None` for a
            /// kind of the position plants only.
            pub fn robot(&self) -> Option<&dyn RobotKind> {
                match self {
                    $(Shape::$both(kind) => Some(kind),)*
                    $(Shape::$position(_) => None,)*
                    $(Shape::$robot(kind) => Some(kind),)*
                }
            }
        }

        impl PositionKind for PositionShape {
            fn h<D: Scalar>(&self, q: &[D]) -> D {
                match self {
                    $(PositionShape::$both(kind) => kind.h(q),)*
                    $(PositionShape::$position(kind) => kind.h(q),)*
                }
            }

            fn h_at<D: Scalar>(&self, q: &[D], motions: &[PiecewisePolynomial], t: D) -> D {
                match self {
                    $(PositionShape::$both(kind) => kind.h_at(q, motions, t),)*
                    $(PositionShape::$position(kind) => kind.h_at(q, motions, t),)*
                }
            }

            fn h_measured<D: Scalar>(&self, q: &[D], measured: &MeasuredGeometry<D>) -> D {
                match self {
                    $(PositionShape::$both(kind) => kind.h_measured(q, measured),)*
                    $(PositionShape::$position(kind) => kind.h_measured(q, measured),)*
                }
            }

            fn check(&self, axes: usize, at: &str, check: &Check<'_>) -> Result<(), ScenarioError> {
                self.kind().check(axes, at, check)
            }

            fn measurable(&self) -> Option<Measurable> {
                self.kind().measurable()
            }

            fn perceived(&self) -> Option<(&PerceivedSpec, PerceivedQuantity)> {
                self.kind().perceived()
            }

            fn linear(&self) -> Option<LinearForm<'_>> {
                self.kind().linear()
            }

            fn outline(&self) -> Option<Outline> {
                self.kind().outline()
            }

            fn motions(&self) -> Vec<PiecewisePolynomial> {
                self.kind().motions()
            }
        }

        impl PositionShape {
            fn kind(&self) -> &dyn PositionKind {
                match self {
                    $(PositionShape::$both(kind) => kind,)*
                    $(PositionShape::$position(kind) => kind,)*
                }
            }
        }
    };
}

constraint_kinds! {
    position and robot:
    "plane" => plane::Plane,
    position:
    "ball" => ball::Ball,
    "obstacle" => obstacle::Obstacle,
    robot:
    "box" => box_faces::BoxFaces,
    "keep_out_sphere" => keep_out_sphere::KeepOutSphere,
    "keep_out_spheres" => keep_out_spheres::KeepOutSpheres,
    "joint_limits" => joint_limits::JointLimits,
    "joint_velocity_limits" => joint_velocity_limits::JointVelocityLimits,
    "orientation_cone" => orientation_cone::OrientationCone,
}

impl Shape {
    /// Checks the fields for a position plant of `axes` axes; a robot kind is
    /// refused there.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the field.
    pub fn check_on_position_plant(
        &self,
        axes: usize,
        at: &str,
        check: &Check<'_>,
    ) -> Result<(), ScenarioError> {
        match self.position() {
            Some(kind) => kind.check(axes, at, check),
            None => Err(check.invalid(
                format!("{at}.kind"),
                self.kind_name(),
                "needs a plant of kind \"robot\"",
            )),
        }
    }

    /// Checks the fields against a robot `arm`; a kind of the position plants
    /// only is refused there.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the field.
    pub fn check_on_arm(
        &self,
        arm: &Arm<'_>,
        at: &str,
        check: &Check<'_>,
    ) -> Result<(), ScenarioError> {
        match self.robot() {
            Some(kind) => kind.check(arm, at, check),
            None => Err(check.invalid(
                format!("{at}.kind"),
                self.kind_name(),
                "a function of a Cartesian position state; on a robot use keep_out_sphere",
            )),
        }
    }

    /// The linear form of a position kind whose `h` is linear.
    pub fn linear(&self) -> Option<LinearForm<'_>> {
        self.position()?.linear()
    }

    /// The boundary in the `x1`-`x2` plane of a position kind.
    pub fn outline(&self) -> Option<Outline> {
        self.position()?.outline()
    }

    /// Every motion of a position kind, built ([`PositionKind::motions`]); empty
    /// for a kind at rest and for a robot kind (whose rows carry their own).
    pub fn motions(&self) -> Vec<PiecewisePolynomial> {
        self.position().map_or_else(Vec::new, PositionKind::motions)
    }

    /// True when a position kind moves (SPEC 11): a plane's offset or normal, or
    /// a sphere's centre.
    pub fn moves(&self) -> bool {
        !self.motions().is_empty()
    }

    /// The `perceived` field of a position kind the filter knows only from
    /// measurements (SPEC 13), with the true quantity measured.
    pub fn perceived(&self) -> Option<(&PerceivedSpec, PerceivedQuantity)> {
        self.position()?.perceived()
    }

    /// Every row of the kind the filter knows only from measurements (SPEC 13),
    /// counted from the kind's first row, with its `perceived` field and the
    /// true quantity measured: a position kind's one row
    /// ([`Shape::perceived`]), a robot kind's ([`RobotKind::perceived`]). A kind
    /// of both (a plane) is read as a robot's on a robot plant (`on_robot`),
    /// whose plane is on the unit normal.
    pub fn perceived_rows(&self, on_robot: bool) -> Vec<(usize, PerceivedSpec, PerceivedQuantity)> {
        let robot = || self.robot().map_or_else(Vec::new, RobotKind::perceived);
        match self.position() {
            Some(_) if on_robot && self.robot().is_some() => robot(),
            Some(kind) => kind
                .perceived()
                .map(|(spec, quantity)| (0, spec.clone(), quantity))
                .into_iter()
                .collect(),
            None => robot(),
        }
    }
}

/// A constraint as written: its kind and an optional `gamma` (default: the
/// scenario's).
#[derive(Clone, Debug, PartialEq)]
pub struct ConstraintSpec {
    /// The kind and its fields.
    pub shape: Shape,
    /// Controller parameter `gamma < 0`; default: the scenario's `gamma`.
    pub gamma: Option<f64>,
}

impl ConstraintSpec {
    /// Reads `{ kind = "...", gamma = ..., fields... }`: `gamma` belongs to every
    /// kind, the other fields to the kind.
    pub(crate) fn from_table(mut table: toml::Table) -> Result<Self, String> {
        let gamma = match table.remove("gamma") {
            None => None,
            Some(value) => Some(
                value
                    .try_into::<f64>()
                    .map_err(|e| format!("{} in `gamma`", one_line(&e)))?,
            ),
        };
        Ok(Self {
            shape: tagged_value(table)?,
            gamma,
        })
    }
}

/// One constraint of a variant after checking, with its `gamma`.
#[derive(Clone, Debug, PartialEq)]
pub struct Constraint {
    /// The kind and its fields.
    pub shape: Shape,
    /// Controller parameter `gamma < 0`.
    pub gamma: f64,
}

impl Constraint {
    /// The controller parameter `gamma`.
    pub fn gamma(&self) -> f64 {
        self.gamma
    }

    /// The plane with its `gamma`, for a linear constraint.
    pub fn plane(&self) -> Option<LinearConstraint> {
        self.shape
            .linear()
            .map(|l| LinearConstraint::new(l.normal.to_vec(), l.offset, self.gamma))
    }

    /// The boundary in the `x1`-`x2` plane, for the figures.
    pub fn outline(&self) -> Option<Outline> {
        self.shape.outline()
    }

    /// The motion `m(t)` of a linear constraint's offset (SPEC 11); `None` for a
    /// constraint that is not linear or whose offset does not move (and for a
    /// motion the checks would reject).
    pub fn motion(&self) -> Option<PiecewisePolynomial> {
        self.shape
            .linear()
            .and_then(|l| l.motion)
            .and_then(|m| m.polynomial().ok())
    }

    /// The boundary at time `t`: a moving plane's line with the offset
    /// `offset + m(t)` (and its turned normal), a moving sphere's circle about its
    /// centre at `t` ([`Outline::moved`]).
    pub fn outline_at(&self, t: f64) -> Option<Outline> {
        Some(self.outline()?.moved(&self.shape.motions(), t))
    }

    /// The instants at which the figures draw a moving boundary: the knots of the
    /// motions that change it in the `x1`-`x2` plane (where a motion starts,
    /// changes and stops; a motion of one constant piece, and a sphere's motion
    /// beyond the second axis, count as at rest), in increasing order, each once;
    /// `[0]` for a constraint that does not move.
    pub fn motion_instants(&self) -> Vec<f64> {
        let motions = self.shape.motions();
        let shown = self.outline().map_or(motions.len(), |o| o.motions_read());
        let mut instants = moving_knots(motions.iter().take(shown));
        if instants.is_empty() {
            instants.push(0.0);
        }
        instants
    }
}
