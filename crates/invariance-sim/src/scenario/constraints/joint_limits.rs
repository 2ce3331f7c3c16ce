//! `joint_limits`: every joint's URDF position limits (robot plants).

use super::super::check::Check;
use super::robot::{Arm, ArmConstraints, RobotKind};
use crate::error::{ScenarioError, SimError};
use serde::Deserialize;

/// The position limits of every joint from the URDF (two rows per joint with
/// finite limits, upper first), shrunk by `margin` rad on each side (robot plants
/// only).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointLimits {
    /// Distance kept from each URDF limit, rad (default 0).
    pub margin: Option<f64>,
}

impl RobotKind for JointLimits {
    fn check(&self, arm: &Arm<'_>, at: &str, check: &Check<'_>) -> Result<(), ScenarioError> {
        let margin = self.margin.unwrap_or(0.0);
        check.positive(format!("{at}.margin"), margin, true)?;
        if arm
            .model
            .joints()
            .iter()
            .any(|j| j.limits.upper - j.limits.lower <= 2.0 * margin)
        {
            return Err(check.invalid(
                format!("{at}.margin"),
                margin,
                "leaves no room between the URDF limits of some joint",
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
        let margin = self.margin.unwrap_or(0.0);
        for (j, joint) in arm.model.joints().iter().enumerate() {
            let (lower, upper) = (joint.limits.lower, joint.limits.upper);
            if lower.is_finite() || upper.is_finite() {
                set = set.with_joint_position_limits(j, lower + margin, upper - margin, gamma)?;
            }
        }
        Ok(set)
    }
}
