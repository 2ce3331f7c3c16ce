//! `orientation_cone`: a link axis within an angle of a direction (robot plants).

use super::super::check::Check;
use super::robot::{Arm, ArmConstraints, RobotKind};
use crate::error::{ScenarioError, SimError};
use serde::Deserialize;

/// A link axis within `angle` of a direction (robot plants only):
/// `h = cos(angle) - direction^T w(q)`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrientationCone {
    /// URDF link name (default: the tool).
    pub link: Option<String>,
    /// The axis in link coordinates.
    pub axis: [f64; 3],
    /// The cone's direction, base coordinates.
    pub direction: [f64; 3],
    /// Half angle in `(0, pi)`, rad.
    pub angle: f64,
}

impl RobotKind for OrientationCone {
    fn check(&self, arm: &Arm<'_>, at: &str, check: &Check<'_>) -> Result<(), ScenarioError> {
        arm.check_link(check, format!("{at}.link"), &self.link)?;
        check.non_zero(format!("{at}.axis"), &self.axis)?;
        check.non_zero(format!("{at}.direction"), &self.direction)?;
        if !(self.angle > 0.0 && self.angle < std::f64::consts::PI) {
            return Err(check.invalid(
                format!("{at}.angle"),
                self.angle,
                "must lie in (0, pi) rad",
            ));
        }
        Ok(())
    }

    fn add_rows(
        &self,
        set: ArmConstraints,
        arm: &Arm<'_>,
        gamma: f64,
    ) -> Result<ArmConstraints, SimError> {
        Ok(set.with_orientation_cone(
            arm.link(&self.link)?,
            self.axis,
            self.direction,
            self.angle,
            gamma,
        )?)
    }
}
