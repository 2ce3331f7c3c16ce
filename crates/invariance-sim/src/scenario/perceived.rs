//! A constraint the filter knows only from measurements (SPEC 13) in scenario
//! files: `perceived = { ... }` on an `obstacle`, a `ball` or a `plane` of a
//! position plant, and on a robot's `keep_out_sphere` or `keep_out_spheres`. The constraint's own geometry and `motion` are the truth: the
//! monitor and the metrics use them. Before every sample the simulation measures
//! that truth at `t_k` (an obstacle's or a ball's centre and its velocity, a
//! plane's offset and its rate) with seeded white noise and gives it to the
//! filter's model ([`invariance_control::ConstraintModel::set_measurement`]),
//! which predicts it with constant acceleration until the next sample (SPEC 13.1).
//!
//! ```toml
//! [[variant.constraint]]
//! kind = "obstacle"
//! centre = [1.0283, 0.30, 0.0]
//! radius = 0.05
//! motion = [ ... ]                 # the true motion, what is measured
//! perceived = { position_noise = 1e-4, velocity_noise = 0.0, seed = 1, true_acceleration = false }
//! ```

use super::check::Check;
use crate::error::{ScenarioError, SimError};
use crate::perturbation::MeasurementNoise;
use serde::Deserialize;

/// The default seed of a perceived constraint's noise (as `measurement_noise`'s).
pub const DEFAULT_PERCEIVED_SEED: u64 = 1;

/// How a constraint is measured (module docs).
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PerceivedSpec {
    /// Standard deviation of the white noise on the measured position (a centre's
    /// every axis, or a plane's offset), in the units of the position; default 0.
    #[serde(default)]
    pub position_noise: f64,
    /// Standard deviation of the white noise on the measured velocity (or the
    /// offset's rate); default 0.
    #[serde(default)]
    pub velocity_noise: f64,
    /// Seed of the noise generator; default [`DEFAULT_PERCEIVED_SEED`].
    pub seed: Option<u64>,
    /// Give the filter the true acceleration of the motion at `t_k` (measured
    /// without noise); default false: the filter is told zero, and predicts with
    /// constant velocity between samples.
    #[serde(default)]
    pub true_acceleration: bool,
}

impl PerceivedSpec {
    /// Both deviations finite and `>= 0`, named at `at` (the constraint's path).
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming `AT.perceived.position_noise` or
    /// `AT.perceived.velocity_noise`.
    pub fn check(&self, at: &str, check: &Check<'_>) -> Result<(), ScenarioError> {
        check.positive(
            format!("{at}.perceived.position_noise"),
            self.position_noise,
            true,
        )?;
        check.positive(
            format!("{at}.perceived.velocity_noise"),
            self.velocity_noise,
            true,
        )
    }

    /// The noise generator: the one of the plant's measured state
    /// ([`MeasurementNoise`]), with these deviations and seed.
    ///
    /// # Errors
    /// As [`MeasurementNoise::new`].
    pub fn noise(&self) -> Result<MeasurementNoise, SimError> {
        MeasurementNoise::new(
            self.position_noise,
            self.velocity_noise,
            self.seed.unwrap_or(DEFAULT_PERCEIVED_SEED),
        )
    }
}
