//! `joint_velocity_limits`: a fraction of every joint's URDF velocity limit
//! (robot plants; a file that gives none, as MJCF, is refused).

use super::super::check::Check;
use super::robot::{Arm, ArmConstraints, RobotKind};
use crate::error::{ScenarioError, SimError};
use serde::Deserialize;

/// `|q'_j| <= fraction * v_j` for the URDF velocity limit `v_j` of every joint
/// that has one (two rows each, relative degree 1; robot plants only).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointVelocityLimits {
    /// Fraction of the URDF limit in `(0, 1]` (default 1).
    pub fraction: Option<f64>,
}

impl RobotKind for JointVelocityLimits {
    fn check(&self, arm: &Arm<'_>, at: &str, check: &Check<'_>) -> Result<(), ScenarioError> {
        let fraction = self.fraction.unwrap_or(1.0);
        if !(fraction > 0.0 && fraction <= 1.0) {
            return Err(check.invalid(format!("{at}.fraction"), fraction, "must lie in (0, 1]"));
        }
        // A constraint without rows would be listed and enforce nothing.
        if arm.model.joints().iter().all(|j| j.limits.velocity <= 0.0) {
            return Err(check.invalid(
                format!("{at}.kind"),
                "joint_velocity_limits",
                "the robot file gives no joint a velocity limit (URDF <limit velocity>; \
                 MJCF has none)",
            ));
        }
        Ok(())
    }

    fn add_rows(
        &self,
        mut set: ArmConstraints,
        arm: &Arm<'_>,
        gamma: f64,
    ) -> Result<ArmConstraints, SimError> {
        let fraction = self.fraction.unwrap_or(1.0);
        for (j, joint) in arm.model.joints().iter().enumerate() {
            if joint.limits.velocity > 0.0 {
                set = set.with_joint_velocity_limit(j, fraction * joint.limits.velocity, gamma)?;
            }
        }
        Ok(set)
    }
}
