//! When the plant is not the model (SPEC 14) in scenario files: the true plant's
//! parameters where they differ from the filter's model (`[true_plant]`, or
//! `true_plant = { ... }` on a `[[variant]]`, which replaces the file's), and the
//! model error a law declares (`model_error = { ... }` on a `[[law]]`).
//!
//! ```toml
//! [true_plant]
//! payload = { link = "panda_hand", mass = 0.5, point = [0.0, 0.0, 0.05] }  # robot
//! inertia_scale = 1.1            # robot: one factor, or one per joint's link
//! mass = [18.0]                  # cartesian_robot: the plant's masses
//! viscous = [0.2, 0.2]           # robot, cartesian_robot: friction of the plant
//!                                # only, per joint or axis
//! coulomb = [0.5, 0.5]           # Coulomb friction, smoothed as F tanh(v / v_s)
//! friction_velocity = 0.01       # v_s, default 0.01
//! actuation_delay = true         # each command acts one sample late
//! measurement_noise = { position = 1e-5, velocity = 1e-3, seed = 1 }
//!
//! [[law]]
//! kind = "novel"
//! name = "novel-robust"
//! actuation_delay = true         # the filter predicts through the plant's delay
//!                                # (on the variants whose plant has one)
//! # one or more sources, summed: a robot's payload (a point or a box of points in
//! # the link's coordinates) and inertia error, a relative input gain error, or
//! # bounds per constraint row (one value for all, or one per row)
//! model_error = { payload = { link = "panda_hand", mass = 0.5, lower = [-0.02, -0.02, 0.0], upper = [0.02, 0.02, 0.1] }, relative_inertia = 0.1 }
//! ```

use super::check::Check;
use crate::error::{ScenarioError, SimError};
use crate::perturbation::MeasurementNoise;
use invariance_control::{ConstantModelError, InputGainError, ModelErrorBound, ModelErrorSum};
use serde::Deserialize;

/// The default `v_s` of the smoothed Coulomb friction, in the units of the
/// velocity (rad/s, m/s).
pub const DEFAULT_FRICTION_VELOCITY: f64 = 0.01;

/// One value for all, or one per entry.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum OneOrMany {
    /// The same value everywhere.
    One(f64),
    /// One value per entry.
    Many(Vec<f64>),
}

impl OneOrMany {
    /// `n` values.
    ///
    /// # Errors
    /// A message for a list of another length.
    pub fn values(&self, n: usize) -> Result<Vec<f64>, String> {
        match self {
            OneOrMany::One(v) => Ok(vec![*v; n]),
            OneOrMany::Many(v) if v.len() == n => Ok(v.clone()),
            OneOrMany::Many(v) => Err(format!("must have 1 or {n} entries, got {}", v.len())),
        }
    }
}

/// A payload of the true plant: a point mass on a link.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadSpec {
    /// The link (a URDF link name).
    pub link: String,
    /// Mass, kg.
    pub mass: f64,
    /// The point, in the link's coordinates, m.
    pub point: [f64; 3],
}

/// Noise on the measured state.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseSpec {
    /// Standard deviation on the positions (m or rad).
    pub position: f64,
    /// Standard deviation on the velocities (m/s or rad/s).
    pub velocity: f64,
    /// Seed of the generator; default 1.
    pub seed: Option<u64>,
}

/// The true plant where it differs from the filter's model (module docs).
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TruePlantSpec {
    /// A robot's payload the model lacks.
    pub payload: Option<PayloadSpec>,
    /// A robot's link inertias scaled: one factor, or one per joint's child link.
    pub inertia_scale: Option<OneOrMany>,
    /// A Cartesian robot's true masses, one per axis.
    pub mass: Option<Vec<f64>>,
    /// Viscous friction of the plant only, one per joint or axis.
    pub viscous: Option<Vec<f64>>,
    /// Coulomb friction of the plant only, one per joint or axis.
    pub coulomb: Option<Vec<f64>>,
    /// `v_s` of the smoothed Coulomb friction.
    pub friction_velocity: Option<f64>,
    /// Each command acts one sample late.
    pub actuation_delay: Option<bool>,
    /// Noise on the measured state.
    pub measurement_noise: Option<NoiseSpec>,
}

impl TruePlantSpec {
    /// True when the plant's dynamics differ from the model's (not only its
    /// timing or its sensors).
    pub fn changes_dynamics(&self) -> bool {
        self.payload.is_some()
            || self.inertia_scale.is_some()
            || self.mass.is_some()
            || self.viscous.is_some()
            || self.coulomb.is_some()
    }

    /// True when the plant has friction the model lacks.
    pub fn has_friction(&self) -> bool {
        self.viscous.is_some() || self.coulomb.is_some()
    }

    /// The viscous and Coulomb coefficients for `n` joints or axes (zeros where
    /// not given) and `v_s`.
    pub fn friction(&self, n: usize) -> (Vec<f64>, Vec<f64>, f64) {
        (
            self.viscous.clone().unwrap_or_else(|| vec![0.0; n]),
            self.coulomb.clone().unwrap_or_else(|| vec![0.0; n]),
            self.friction_velocity.unwrap_or(DEFAULT_FRICTION_VELOCITY),
        )
    }

    /// The measurement noise of the simulation.
    ///
    /// # Errors
    /// As [`MeasurementNoise::new`].
    pub fn noise(&self) -> Result<Option<MeasurementNoise>, SimError> {
        self.measurement_noise
            .as_ref()
            .map(|n| MeasurementNoise::new(n.position, n.velocity, n.seed.unwrap_or(1)))
            .transpose()
    }

    /// The checks every plant kind shares, at `at` (`true_plant` or
    /// `variant[i].true_plant`), for a plant with `n` joints or axes; `kind` names
    /// the plant kind for the fields it does not take.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the field.
    pub fn check_common(
        &self,
        check: &Check<'_>,
        at: &str,
        n: usize,
        kind: &str,
        takes: &[&str],
    ) -> Result<(), ScenarioError> {
        for (field, given) in [
            ("payload", self.payload.is_some()),
            ("inertia_scale", self.inertia_scale.is_some()),
            ("mass", self.mass.is_some()),
            ("viscous", self.viscous.is_some()),
            ("coulomb", self.coulomb.is_some()),
            ("friction_velocity", self.friction_velocity.is_some()),
        ] {
            if given && !takes.contains(&field) {
                return Err(check.invalid(
                    format!("{at}.{field}"),
                    kind,
                    format!("the plant kind `{kind}` takes no true-plant `{field}`"),
                ));
            }
        }
        if let Some(v) = &self.viscous {
            check.vector(&format!("{at}.viscous"), v, n, true)?;
        }
        if let Some(v) = &self.coulomb {
            check.vector(&format!("{at}.coulomb"), v, n, true)?;
        }
        if let Some(v) = self.friction_velocity {
            check.positive(format!("{at}.friction_velocity"), v, false)?;
        }
        if let Some(noise) = &self.measurement_noise {
            check.positive(
                format!("{at}.measurement_noise.position"),
                noise.position,
                true,
            )?;
            check.positive(
                format!("{at}.measurement_noise.velocity"),
                noise.velocity,
                true,
            )?;
        }
        Ok(())
    }
}

/// A robot's payload range a law declares: a point mass of at most `mass` at
/// `point`, or anywhere in the box `lower..upper` (the link's coordinates).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadRangeSpec {
    /// The link (a URDF link name).
    pub link: String,
    /// Largest mass, kg.
    pub mass: f64,
    /// A known point.
    pub point: Option<[f64; 3]>,
    /// The box's lower corner.
    pub lower: Option<[f64; 3]>,
    /// The box's upper corner.
    pub upper: Option<[f64; 3]>,
}

impl PayloadRangeSpec {
    /// The box: the point twice, or the corners.
    ///
    /// # Errors
    /// A message unless either `point` or both corners are given.
    pub fn corners(&self) -> Result<([f64; 3], [f64; 3]), String> {
        match (self.point, self.lower, self.upper) {
            (Some(p), None, None) => Ok((p, p)),
            (None, Some(l), Some(u)) => Ok((l, u)),
            _ => Err("give either `point` or both `lower` and `upper`".to_string()),
        }
    }
}

/// The model error a law declares (SPEC 14): one or more sources, summed.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelErrorSpec {
    /// A robot's payload range (`invariance_robot::PayloadError`).
    pub payload: Option<PayloadRangeSpec>,
    /// A robot's relative error of every link's inertial parameters
    /// (`invariance_robot::InertialParameterError`).
    pub relative_inertia: Option<f64>,
    /// A relative error of the input gain ([`InputGainError`]).
    pub gain: Option<f64>,
    /// Bounds per constraint row ([`ConstantModelError`]).
    pub constant: Option<OneOrMany>,
}

impl ModelErrorSpec {
    /// The bounds every plant kind takes (`gain`, `constant`) for `rows`
    /// constraint rows; `payload` and `relative_inertia` are the robot's.
    ///
    /// # Errors
    /// [`SimError`] for a robot's source on another plant or a bound's checks.
    pub fn common_bounds(&self, rows: usize) -> Result<Vec<Box<dyn ModelErrorBound>>, SimError> {
        let mut bounds: Vec<Box<dyn ModelErrorBound>> = Vec::new();
        if let Some(gain) = self.gain {
            bounds.push(Box::new(InputGainError::new(gain)?));
        }
        if let Some(constant) = &self.constant {
            let eps = constant
                .values(rows)
                .map_err(|_| SimError::DimensionMismatch {
                    what: "model_error.constant (one value, or one per constraint row)",
                    expected: rows,
                    got: match constant {
                        OneOrMany::Many(v) => v.len(),
                        OneOrMany::One(_) => 1,
                    },
                })?;
            bounds.push(Box::new(ConstantModelError::new(eps)?));
        }
        Ok(bounds)
    }
}

/// The sum of `bounds` (SPEC 14: errors of several sources add).
///
/// # Errors
/// [`SimError::InvalidParameter`] for none.
pub fn sum_of_bounds(
    bounds: Vec<Box<dyn ModelErrorBound>>,
    rows: usize,
) -> Result<Box<dyn ModelErrorBound>, SimError> {
    ModelErrorSum::of(bounds, rows).ok_or(SimError::InvalidParameter {
        name: "model_error",
        value: f64::NAN,
        reason: "names no source (payload, relative_inertia, gain or constant)",
    })
}

impl std::fmt::Display for ModelErrorSpec {
    /// As written in a file, on one line.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut parts = Vec::new();
        if let Some(p) = &self.payload {
            let mut text = format!("link = {:?}, mass = {:?}", p.link, p.mass);
            for (key, value) in [("point", p.point), ("lower", p.lower), ("upper", p.upper)] {
                if let Some(v) = value {
                    text.push_str(&format!(", {key} = {v:?}"));
                }
            }
            parts.push(format!("payload = {{ {text} }}"));
        }
        if let Some(r) = self.relative_inertia {
            parts.push(format!("relative_inertia = {r:?}"));
        }
        if let Some(g) = self.gain {
            parts.push(format!("gain = {g:?}"));
        }
        match &self.constant {
            Some(OneOrMany::One(c)) => parts.push(format!("constant = {c:?}")),
            Some(OneOrMany::Many(c)) => parts.push(format!("constant = {c:?}")),
            None => {}
        }
        write!(f, "{{ {} }}", parts.join(", "))
    }
}

impl std::fmt::Display for TruePlantSpec {
    /// The fields that change the plant's dynamics, as written in a file, on
    /// one line.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut parts = Vec::new();
        if let Some(p) = &self.payload {
            parts.push(format!(
                "payload = {{ link = {:?}, mass = {:?}, point = {:?} }}",
                p.link, p.mass, p.point
            ));
        }
        match &self.inertia_scale {
            Some(OneOrMany::One(v)) => parts.push(format!("inertia_scale = {v:?}")),
            Some(OneOrMany::Many(v)) => parts.push(format!("inertia_scale = {v:?}")),
            None => {}
        }
        for (key, value) in [
            ("mass", &self.mass),
            ("viscous", &self.viscous),
            ("coulomb", &self.coulomb),
        ] {
            if let Some(v) = value {
                parts.push(format!("{key} = {v:?}"));
            }
        }
        write!(f, "{{ {} }}", parts.join(", "))
    }
}
