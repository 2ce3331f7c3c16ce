//! `plane`: `normal^T q + offset <= 0`, on the position plants and on a robot's
//! tool point.

use super::super::check::Check;
use super::super::motion::{check_axis_motions, polynomials, Motion};
use super::super::perceived::PerceivedSpec;
use super::position::{LinearForm, Measurable, MeasuredGeometry, Outline, PositionKind};
use super::robot::{Arm, ArmConstraints, RobotKind};
use crate::error::{ScenarioError, SimError};
use crate::perception::PerceivedQuantity;
use invariance_control::{ConstraintModel, PiecewisePolynomial, Scalar};
use serde::Deserialize;

/// The plane `normal^T q + offset <= 0` in position space (relative degree 2); on
/// a robot, of the tool point (`normal` has 3 entries).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plane {
    /// Normal in position space.
    pub normal: Vec<f64>,
    /// Offset.
    pub offset: f64,
    /// The plane moves: `normal^T q + offset + m(t) <= 0` (SPEC 11).
    #[serde(default)]
    pub motion: Option<Motion>,
    /// The plane turns: its normal is `normal_j + n_j(t)` on axis `j`, one
    /// [`Motion`] per axis (SPEC 11); such a plane goes through automatic
    /// differentiation with time as a state, not the exact linear model.
    #[serde(default)]
    pub normal_motion: Option<Vec<Motion>>,
    /// The filter knows the offset only from measurements of `offset + m(t)`
    /// (SPEC 13): its value and rate at every sample, with noise. Not on a plane
    /// that turns.
    #[serde(default)]
    pub perceived: Option<PerceivedSpec>,
}

impl PositionKind for Plane {
    fn h<D: Scalar>(&self, q: &[D]) -> D {
        let mut h = D::from(self.offset);
        for (&x, &n) in q.iter().zip(&self.normal) {
            h += x * n;
        }
        h
    }

    /// `motions`: the offset's first (a constant 0 when only the normal turns),
    /// then one per axis of the normal when it turns ([`PositionKind::motions`]).
    fn h_at<D: Scalar>(&self, q: &[D], motions: &[PiecewisePolynomial], t: D) -> D {
        let Some((offset, normal)) = motions.split_first() else {
            return self.h(q);
        };
        let mut h = D::from(self.offset) + offset.at(t);
        for (j, (&x, &n)) in q.iter().zip(&self.normal).enumerate() {
            h += match normal.get(j) {
                Some(m) => x * (m.at(t) + n),
                None => x * n,
            };
        }
        h
    }

    /// `normal^T q + d` with the measured offset `d` (a plane that turns takes
    /// none).
    fn h_measured<D: Scalar>(&self, q: &[D], measured: &MeasuredGeometry<D>) -> D {
        let MeasuredGeometry::Offset(offset) = *measured else {
            return self.h(q);
        };
        let mut h = offset;
        for (&x, &n) in q.iter().zip(&self.normal) {
            h += x * n;
        }
        h
    }

    fn check(&self, axes: usize, at: &str, check: &Check<'_>) -> Result<(), ScenarioError> {
        let field = format!("{at}.normal");
        check.vector(&field, &self.normal, axes, false)?;
        if self.normal.iter().all(|&v| v == 0.0) {
            return Err(check.invalid(field, &self.normal, "must not be zero"));
        }
        if !self.offset.is_finite() {
            return Err(check.invalid(format!("{at}.offset"), self.offset, "must be finite"));
        }
        if let Some(motion) = &self.motion {
            motion.check(&format!("{at}.motion"), check)?;
        }
        if let Some(motion) = &self.normal_motion {
            check_axis_motions(
                motion,
                axes,
                &format!("{at}.normal_motion"),
                "of the normal",
                check,
            )?;
        }
        if let Some(perceived) = &self.perceived {
            perceived.check(at, check)?;
            if let Some(motion) = &self.normal_motion {
                return Err(check.invalid(
                    format!("{at}.normal_motion"),
                    motion,
                    "a perceived plane is measured through its offset and cannot turn \
                     (SPEC 13)",
                ));
            }
        }
        Ok(())
    }

    fn linear(&self) -> Option<LinearForm<'_>> {
        self.normal_motion.is_none().then_some(LinearForm {
            normal: &self.normal,
            offset: self.offset,
            motion: self.motion.as_ref(),
        })
    }

    fn outline(&self) -> Option<Outline> {
        let n = &self.normal;
        (n.len() >= 2 && n.iter().skip(2).all(|&v| v == 0.0)).then(|| Outline::Line {
            a: n[0],
            b: n[1],
            c: self.offset,
        })
    }

    /// The offset's motion, then one per axis of the normal when it turns (the
    /// offset's a constant 0 when only the normal turns).
    fn motions(&self) -> Vec<PiecewisePolynomial> {
        match (&self.motion, &self.normal_motion) {
            (offset, Some(normal)) => {
                let offset = match offset {
                    Some(m) => m.polynomial().ok(),
                    None => PiecewisePolynomial::constant(0.0).ok(),
                };
                let normal = polynomials(normal);
                match offset {
                    Some(offset) if !normal.is_empty() => {
                        std::iter::once(offset).chain(normal).collect()
                    }
                    _ => Vec::new(),
                }
            }
            (Some(m), None) => polynomials(std::slice::from_ref(m)),
            (None, None) => Vec::new(),
        }
    }

    /// The offset of a plane that does not turn.
    fn measurable(&self) -> Option<Measurable> {
        self.normal_motion.is_none().then_some(Measurable::Offset)
    }

    fn perceived(&self) -> Option<(&PerceivedSpec, PerceivedQuantity)> {
        let spec = self.perceived.as_ref()?;
        let motion = self.motion.as_ref().and_then(|m| m.polynomial().ok());
        Some((
            spec,
            PerceivedQuantity::Offset {
                offset: self.offset,
                motion,
            },
        ))
    }
}

impl RobotKind for Plane {
    /// As on a position plant with three axes (the tool point); the plane may
    /// move along its normal but not turn.
    fn check(&self, _arm: &Arm<'_>, at: &str, check: &Check<'_>) -> Result<(), ScenarioError> {
        PositionKind::check(self, 3, at, check)?;
        match &self.normal_motion {
            Some(motion) => Err(check.invalid(
                format!("{at}.normal_motion"),
                motion,
                "on a robot a plane moves with `motion` but cannot turn (`normal_motion` \
                 needs a cartesian_robot, damped_robot or integrator_chain plant, SPEC 11)",
            )),
            None => Ok(()),
        }
    }

    fn add_rows(
        &self,
        set: ArmConstraints,
        arm: &Arm<'_>,
        gamma: f64,
    ) -> Result<ArmConstraints, SimError> {
        let normal = <[f64; 3]>::try_from(self.normal.as_slice()).map_err(|_| {
            SimError::DimensionMismatch {
                what: "plane normal on a robot (the tool point)",
                expected: 3,
                got: self.normal.len(),
            }
        })?;
        let set = set.with_plane(arm.tool.index(), [0.0; 3], normal, -self.offset, gamma)?;
        // The library's plane is `normal / |normal|`: its motion is the file's
        // divided by |normal| (SPEC 11).
        let Some(along) = self.motion_on_unit_normal(1.0) else {
            return Ok(set);
        };
        let row = set.relative_degrees().len() - 1;
        Ok(set.with_plane_motion(row, along?)?)
    }

    /// Its one row, when `perceived`: the library's plane is `n^T p / |n| <= d`
    /// with `d(t) = -(offset + m(t)) / |n|` (the file's `n^T p + offset + m(t) <=
    /// 0` on the unit normal, as [`RobotKind::add_rows`] builds it), so the
    /// offset measured is that `d` and its derivatives.
    fn perceived(&self) -> Vec<(usize, PerceivedSpec, PerceivedQuantity)> {
        let Some(spec) = &self.perceived else {
            return Vec::new();
        };
        // Checked with the file: a motion that builds in `add_rows` builds here.
        let motion = self.motion_on_unit_normal(-1.0).and_then(Result::ok);
        vec![(
            0,
            spec.clone(),
            PerceivedQuantity::Offset {
                offset: -self.offset / self.normal_length(),
                motion,
            },
        )]
    }
}

impl Plane {
    /// `|normal|`.
    fn normal_length(&self) -> f64 {
        self.normal.iter().map(|v| v * v).sum::<f64>().sqrt()
    }

    /// The offset's motion on the unit normal, `sign m(t) / |normal|`, if it moves.
    fn motion_on_unit_normal(&self, sign: f64) -> Option<Result<PiecewisePolynomial, SimError>> {
        let motion = self.motion.as_ref()?;
        let length = self.normal_length();
        // `sign * v` is exact for a sign of +-1, so the division rounds as the
        // file's coefficient over |normal| does.
        let coefficients: Vec<Vec<f64>> = motion
            .coefficients
            .iter()
            .map(|c| c.iter().map(|v| sign * v / length).collect())
            .collect();
        Some(PiecewisePolynomial::new(motion.knots.clone(), &coefficients).map_err(SimError::from))
    }
}
