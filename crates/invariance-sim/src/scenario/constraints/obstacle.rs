//! `obstacle`: stay outside a ball (position plants).

use super::super::check::Check;
use super::super::motion::{polynomials, Motion};
use super::super::perceived::PerceivedSpec;
use super::position::{Measurable, MeasuredGeometry, Outline, PositionKind};
use super::sphere::{
    check_sphere, circle, measured_squared_distance, perceived_centre, squared_distance,
    squared_distance_at,
};
use crate::error::ScenarioError;
use crate::perception::PerceivedQuantity;
use invariance_control::{PiecewisePolynomial, Scalar};
use serde::Deserialize;

/// Stay outside the ball `||q - centre|| >= radius` (an obstacle):
/// `h = radius^2 - ||q - centre||^2`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    /// Centre, one entry per axis.
    pub centre: Vec<f64>,
    /// Radius > 0, m.
    pub radius: f64,
    /// The centre moves: `centre_j + m_j(t)` on axis `j`, one [`Motion`] per axis
    /// (SPEC 11); a constant speed `v` is one piece `[0, v]`.
    #[serde(default)]
    pub motion: Option<Vec<Motion>>,
    /// The filter knows the centre only from measurements of this motion
    /// (SPEC 13): its position and velocity at every sample, with noise.
    #[serde(default)]
    pub perceived: Option<PerceivedSpec>,
}

impl PositionKind for Obstacle {
    fn h<D: Scalar>(&self, q: &[D]) -> D {
        -squared_distance(q, &self.centre) + self.radius * self.radius
    }

    fn h_at<D: Scalar>(&self, q: &[D], motions: &[PiecewisePolynomial], t: D) -> D {
        -squared_distance_at(q, &self.centre, motions, t) + self.radius * self.radius
    }

    fn h_measured<D: Scalar>(&self, q: &[D], measured: &MeasuredGeometry<D>) -> D {
        -measured_squared_distance(q, &self.centre, measured) + self.radius * self.radius
    }

    fn check(&self, axes: usize, at: &str, check: &Check<'_>) -> Result<(), ScenarioError> {
        let motion = self.motion.as_deref();
        check_sphere(
            &self.centre,
            self.radius,
            motion,
            self.perceived.as_ref(),
            axes,
            at,
            check,
        )
    }

    fn outline(&self) -> Option<Outline> {
        circle(&self.centre, self.radius)
    }

    /// One per axis of the centre.
    fn motions(&self) -> Vec<PiecewisePolynomial> {
        self.motion.as_deref().map_or_else(Vec::new, polynomials)
    }

    fn measurable(&self) -> Option<Measurable> {
        Some(Measurable::Centre)
    }

    fn perceived(&self) -> Option<(&PerceivedSpec, PerceivedQuantity)> {
        perceived_centre(
            self.perceived.as_ref(),
            &self.centre,
            self.motion.as_deref(),
        )
    }
}
