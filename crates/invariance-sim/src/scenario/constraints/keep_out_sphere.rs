//! `keep_out_sphere`: a sphere on a link outside an obstacle sphere (robot
//! plants). With `perceived = { ... }` the filter knows the obstacle only from
//! measurements (SPEC 13): `obstacle_centre` plus `obstacle_motion` is the truth
//! the monitor keeps and the simulation measures before every sample.

use super::super::check::Check;
use super::super::motion::{check_axis_motions, obstacle_motion, Motion};
use super::super::perceived::PerceivedSpec;
use super::robot::{Arm, ArmConstraints, RobotKind};
use super::sphere::perceived_centre;
use crate::error::{ScenarioError, SimError};
use crate::perception::PerceivedQuantity;
use invariance_control::{LinkSphere, ObstacleSphere};
use serde::Deserialize;

/// A sphere on a link (`radius`, centred at `point`) outside an obstacle sphere
/// (robot plants only): `h = radius + obstacle_radius - |p - obstacle_centre|`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KeepOutSphere {
    /// URDF link name (default: the tool).
    pub link: Option<String>,
    /// Sphere centre in link coordinates (default: the origin).
    pub point: Option<[f64; 3]>,
    /// Sphere radius > 0, m.
    pub radius: f64,
    /// Obstacle centre, base coordinates, m.
    pub obstacle_centre: [f64; 3],
    /// Obstacle radius >= 0, m.
    pub obstacle_radius: f64,
    /// The obstacle moves (SPEC 11): its centre is `obstacle_centre + m(t)`, one
    /// motion per base axis `x, y, z` (the displacement in m; constant speed `v`
    /// is one piece `[0, v]`).
    #[serde(default)]
    pub obstacle_motion: Option<[Motion; 3]>,
    /// The filter knows the obstacle only from measurements of its centre and
    /// velocity (SPEC 13); the centre and motion above are the truth.
    #[serde(default)]
    pub perceived: Option<PerceivedSpec>,
}

/// The three per-axis motions of an obstacle at `field` (`...obstacle_motion`),
/// each checked as a plane's `motion`.
pub(super) fn check_obstacle_motion(
    check: &Check<'_>,
    field: &str,
    motion: &[Motion; 3],
) -> Result<(), ScenarioError> {
    check_axis_motions(motion, 3, field, "of the obstacle", check)
}

/// A keep-out obstacle's `perceived` field with its true centre (base
/// coordinates) and motion, the quantity measured.
pub(super) fn perceived_obstacle(
    perceived: Option<&PerceivedSpec>,
    centre: &[f64; 3],
    motion: Option<&[Motion; 3]>,
) -> Option<(PerceivedSpec, PerceivedQuantity)> {
    perceived_centre(perceived, centre, motion.map(|m| &m[..]))
        .map(|(spec, quantity)| (spec.clone(), quantity))
}

/// `set` with the motion of the obstacle of its last row (a keep-out sphere).
pub(super) fn with_obstacle_motion(
    set: ArmConstraints,
    motion: &[Motion; 3],
) -> Result<ArmConstraints, SimError> {
    let row = set.constraints().len() - 1;
    Ok(set.with_obstacle_motion(row, obstacle_motion(motion)?)?)
}

impl RobotKind for KeepOutSphere {
    fn check(&self, arm: &Arm<'_>, at: &str, check: &Check<'_>) -> Result<(), ScenarioError> {
        arm.check_link(check, format!("{at}.link"), &self.link)?;
        let point = self.point.unwrap_or_default();
        check.finite(format!("{at}.point"), &point, "entries")?;
        check.positive(format!("{at}.radius"), self.radius, false)?;
        check.finite(
            format!("{at}.obstacle_centre"),
            &self.obstacle_centre,
            "entries",
        )?;
        check.positive(format!("{at}.obstacle_radius"), self.obstacle_radius, true)?;
        if let Some(perceived) = &self.perceived {
            perceived.check(at, check)?;
        }
        match &self.obstacle_motion {
            Some(motion) => check_obstacle_motion(check, &format!("{at}.obstacle_motion"), motion),
            None => Ok(()),
        }
    }

    /// Its one row, when `perceived`.
    fn perceived(&self) -> Vec<(usize, PerceivedSpec, PerceivedQuantity)> {
        perceived_obstacle(
            self.perceived.as_ref(),
            &self.obstacle_centre,
            self.obstacle_motion.as_ref(),
        )
        .map(|(spec, quantity)| (0, spec, quantity))
        .into_iter()
        .collect()
    }

    fn add_rows(
        &self,
        set: ArmConstraints,
        arm: &Arm<'_>,
        gamma: f64,
    ) -> Result<ArmConstraints, SimError> {
        let set = set.with_keep_out_sphere(
            LinkSphere {
                link: arm.link(&self.link)?,
                center: self.point.unwrap_or([0.0; 3]),
                radius: self.radius,
            },
            ObstacleSphere {
                center: self.obstacle_centre,
                radius: self.obstacle_radius,
            },
            gamma,
        )?;
        match &self.obstacle_motion {
            Some(motion) => with_obstacle_motion(set, motion),
            None => Ok(set),
        }
    }
}
