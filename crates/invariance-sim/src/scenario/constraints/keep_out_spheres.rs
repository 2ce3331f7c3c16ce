//! `keep_out_spheres`: one sphere on every link of a list against every obstacle
//! of a list (robot plants). With `perceived = { ... }` the filter knows every
//! obstacle only from measurements (SPEC 13): one sensor reading of each obstacle
//! per sample, the same on every link's row; obstacle `j`'s noise has the seed
//! `seed + j`, so the obstacles' noises are independent.

use super::super::check::Check;
use super::super::motion::Motion;
use super::super::perceived::{PerceivedSpec, DEFAULT_PERCEIVED_SEED};
use super::keep_out_sphere::{check_obstacle_motion, perceived_obstacle, with_obstacle_motion};
use super::robot::{Arm, ArmConstraints, RobotKind};
use crate::error::{ScenarioError, SimError};
use crate::perception::PerceivedQuantity;
use invariance_control::{LinkSphere, ObstacleSphere};
use serde::Deserialize;

/// One sphere on every link of `links` against every obstacle of `obstacles`
/// (`[x, y, z, r]`): `links.len() * obstacles.len()` keep-out constraints, link
/// by link (robot plants only).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KeepOutSpheres {
    /// URDF link names.
    pub links: Vec<String>,
    /// Sphere radius > 0 on every link, m.
    pub radius: f64,
    /// Obstacles `[x, y, z, radius]`, base coordinates, m.
    pub obstacles: Vec<[f64; 4]>,
    /// The obstacles move (SPEC 11): one entry per obstacle, each three motions
    /// (base axes `x, y, z`) added to its centre, as `keep_out_sphere`'s
    /// `obstacle_motion`; an obstacle at rest has three constant motions `0`.
    #[serde(default)]
    pub obstacle_motions: Option<Vec<[Motion; 3]>>,
    /// The filter knows every obstacle only from measurements of its centre and
    /// velocity (SPEC 13; module docs); the obstacles and motions above are the
    /// truth.
    #[serde(default)]
    pub perceived: Option<PerceivedSpec>,
}

impl RobotKind for KeepOutSpheres {
    fn check(&self, arm: &Arm<'_>, at: &str, check: &Check<'_>) -> Result<(), ScenarioError> {
        if self.links.is_empty() {
            return Err(check.invalid(format!("{at}.links"), &self.links, "must not be empty"));
        }
        for (i, link) in self.links.iter().enumerate() {
            arm.check_link(check, format!("{at}.links[{i}]"), &Some(link.clone()))?;
        }
        check.positive(format!("{at}.radius"), self.radius, false)?;
        if self.obstacles.is_empty() {
            return Err(check.invalid(
                format!("{at}.obstacles"),
                &self.obstacles,
                "must not be empty",
            ));
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            let field = format!("{at}.obstacles[{i}]");
            check.finite(field.clone(), o, "entries")?;
            if o[3] < 0.0 {
                return Err(check.invalid(field, o, "the radius (4th entry) must be >= 0"));
            }
        }
        if let Some(perceived) = &self.perceived {
            perceived.check(at, check)?;
        }
        if let Some(motions) = &self.obstacle_motions {
            if motions.len() != self.obstacles.len() {
                return Err(check.invalid(
                    format!("{at}.obstacle_motions"),
                    motions.len(),
                    format!(
                        "needs one entry (three motions) per obstacle: {}",
                        self.obstacles.len()
                    ),
                ));
            }
            for (i, motion) in motions.iter().enumerate() {
                check_obstacle_motion(check, &format!("{at}.obstacle_motions[{i}]"), motion)?;
            }
        }
        Ok(())
    }

    /// Row `l * obstacles + j` (link `l`, obstacle `j`, as [`RobotKind::add_rows`])
    /// measures obstacle `j`, with the seed `seed + j`.
    fn perceived(&self) -> Vec<(usize, PerceivedSpec, PerceivedQuantity)> {
        let Some(spec) = &self.perceived else {
            return Vec::new();
        };
        let seed = spec.seed.unwrap_or(DEFAULT_PERCEIVED_SEED);
        let mut rows = Vec::new();
        for l in 0..self.links.len() {
            for (j, o) in self.obstacles.iter().enumerate() {
                let own = PerceivedSpec {
                    seed: Some(seed.wrapping_add(j as u64)),
                    ..spec.clone()
                };
                let motion = self.obstacle_motions.as_ref().and_then(|m| m.get(j));
                if let Some((own, quantity)) =
                    perceived_obstacle(Some(&own), &[o[0], o[1], o[2]], motion)
                {
                    rows.push((l * self.obstacles.len() + j, own, quantity));
                }
            }
        }
        rows
    }

    /// Link by link, every obstacle on each.
    fn add_rows(
        &self,
        mut set: ArmConstraints,
        arm: &Arm<'_>,
        gamma: f64,
    ) -> Result<ArmConstraints, SimError> {
        for name in &self.links {
            let link = arm.model.frame_id(name)?.index();
            for (j, o) in self.obstacles.iter().enumerate() {
                set = set.with_keep_out_sphere(
                    LinkSphere {
                        link,
                        center: [0.0; 3],
                        radius: self.radius,
                    },
                    ObstacleSphere {
                        center: [o[0], o[1], o[2]],
                        radius: o[3],
                    },
                    gamma,
                )?;
                if let Some(motion) = self.obstacle_motions.as_ref().and_then(|m| m.get(j)) {
                    set = with_obstacle_motion(set, motion)?;
                }
            }
        }
        Ok(set)
    }
}
