//! The `[reference]` section: the reference trajectory's kinds, their checks and
//! the trajectory they build.

use super::check::Check;
use crate::error::{ScenarioError, SimError};
use crate::reference::{Circle, Constant, PiecewiseLinear, Reference};
use serde::Deserialize;

/// The reference trajectory.
#[derive(Clone, Debug, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ReferenceSpec {
    /// SPEC 8: one circle in the `x1`-`x2` plane with quintic timing.
    Circle {
        /// Centre `c`.
        centre: Vec<f64>,
        /// Radius `R`, m.
        radius: f64,
        /// Time for the full circle, s.
        duration: f64,
    },
    /// A fixed point.
    Constant {
        /// The point.
        position: Vec<f64>,
    },
    /// Straight segments between way points.
    PiecewiseLinear {
        /// Strictly increasing times, s.
        times: Vec<f64>,
        /// One point per time.
        positions: Vec<Vec<f64>>,
    },
}

impl ReferenceSpec {
    /// The kinds, as written in `kind = "..."`.
    pub const KINDS: &'static [&'static str] = &["circle", "constant", "piecewise_linear"];

    /// Checks the fields for a plant of `axes` axes.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the field.
    pub fn check(&self, check: &Check<'_>, axes: usize) -> Result<(), ScenarioError> {
        match self {
            ReferenceSpec::Circle {
                centre,
                radius,
                duration,
            } => {
                if axes < 2 {
                    return Err(check.invalid(
                        "reference.kind",
                        "circle",
                        "a circle needs a plant with at least 2 axes",
                    ));
                }
                check.vector("reference.centre", centre, axes, false)?;
                if !(radius.is_finite() && *radius >= 0.0) {
                    return Err(check.invalid(
                        "reference.radius",
                        radius,
                        "must be finite and >= 0",
                    ));
                }
                if !(duration.is_finite() && *duration > 0.0) {
                    return Err(check.invalid(
                        "reference.duration",
                        duration,
                        "must be a finite time > 0 s",
                    ));
                }
            }
            ReferenceSpec::Constant { position } => {
                check.vector("reference.position", position, axes, false)?
            }
            ReferenceSpec::PiecewiseLinear { times, positions } => {
                check.times("reference.times", times)?;
                check.points("reference.positions", times, positions, axes)?;
            }
        }
        Ok(())
    }

    /// The trajectory: the one place the scenario layer boxes a reference.
    ///
    /// # Errors
    /// The trajectories' checks.
    pub fn build(&self) -> Result<Box<dyn Reference>, SimError> {
        Ok(match self {
            ReferenceSpec::Circle {
                centre,
                radius,
                duration,
            } => Box::new(Circle::new(centre.clone(), *radius, *duration)?),
            ReferenceSpec::Constant { position } => Box::new(Constant::new(position.clone())),
            ReferenceSpec::PiecewiseLinear { times, positions } => {
                Box::new(PiecewiseLinear::new(times.clone(), positions.clone())?)
            }
        })
    }
}
