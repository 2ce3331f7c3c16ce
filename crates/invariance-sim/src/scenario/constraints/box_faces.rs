//! `box`: a link point inside an axis-aligned box (robot plants).

use super::super::check::Check;
use super::robot::{Arm, ArmConstraints, RobotKind};
use crate::error::{ScenarioError, SimError};
use serde::Deserialize;

/// The tool point (or `point` on `link`) inside the axis-aligned box
/// `lower <= p <= upper`: six faces, in the order `x+, x-, y+, y-, z+, z-`
/// (robot plants only).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxFaces {
    /// URDF link name (default: the tool).
    pub link: Option<String>,
    /// The point in link coordinates (default: the origin).
    pub point: Option<[f64; 3]>,
    /// Lower corner, base coordinates, m.
    pub lower: [f64; 3],
    /// Upper corner, m.
    pub upper: [f64; 3],
    /// The faces to keep, of `x+, x-, y+, y-, z+, z-` (default: all six).
    pub faces: Option<Vec<String>>,
}

/// The six face names of [`BoxFaces`], in row order.
pub const BOX_FACES: [&str; 6] = ["x+", "x-", "y+", "y-", "z+", "z-"];

impl BoxFaces {
    /// True when the face `name` (one of [`BOX_FACES`]) is kept.
    pub fn keeps(&self, name: &str) -> bool {
        self.faces
            .as_ref()
            .is_none_or(|faces| faces.iter().any(|f| f == name))
    }
}

impl RobotKind for BoxFaces {
    fn check(&self, arm: &Arm<'_>, at: &str, check: &Check<'_>) -> Result<(), ScenarioError> {
        arm.check_link(check, format!("{at}.link"), &self.link)?;
        let point = self.point.unwrap_or_default();
        check.finite(format!("{at}.point"), &point, "entries")?;
        check.finite(format!("{at}.lower"), &self.lower, "entries")?;
        check.finite(format!("{at}.upper"), &self.upper, "entries")?;
        if self.lower.iter().zip(&self.upper).any(|(l, u)| l >= u) {
            return Err(check.invalid(
                format!("{at}.upper"),
                self.upper,
                "must exceed lower in every axis",
            ));
        }
        if let Some(faces) = &self.faces {
            if let Some(bad) = faces.iter().find(|f| !BOX_FACES.contains(&f.as_str())) {
                return Err(check.invalid(
                    format!("{at}.faces"),
                    bad,
                    "faces are \"x+\", \"x-\", \"y+\", \"y-\", \"z+\", \"z-\"",
                ));
            }
            if faces.is_empty() {
                return Err(check.invalid(format!("{at}.faces"), faces, "must not be empty"));
            }
        }
        Ok(())
    }

    /// One plane per kept face, `x+` (`p_x <= upper_x`) first.
    fn add_rows(
        &self,
        mut set: ArmConstraints,
        arm: &Arm<'_>,
        gamma: f64,
    ) -> Result<ArmConstraints, SimError> {
        let (link, point) = (arm.link(&self.link)?, self.point.unwrap_or([0.0; 3]));
        for (face, name) in BOX_FACES.iter().enumerate() {
            if !self.keeps(name) {
                continue;
            }
            let axis = face / 2;
            let mut normal = [0.0; 3];
            let offset = if face % 2 == 0 {
                normal[axis] = 1.0;
                self.upper[axis]
            } else {
                normal[axis] = -1.0;
                -self.lower[axis]
            };
            set = set.with_plane(link, point, normal, offset, gamma)?;
        }
        Ok(set)
    }
}
