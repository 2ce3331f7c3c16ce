//! Constraint data that arrives at run time (SPEC 13): the state of an obstacle
//! or of a plane's offset as a sensor measured it, set on a model before a sample
//! ([`crate::ConstraintModel::set_measurement`]) without allocating.
//!
//! Between two measurements the model predicts the measured quantity with
//! constant acceleration: measured at time `t_m` with value `p`, rate `v` and
//! acceleration `a`, at a sample time `t` it is
//!
//! ```text
//! p(t) = p + v tau + a tau^2 / 2,   p'(t) = v + a tau,   p''(t) = a,   tau = t - t_m,
//! ```
//!
//! and every higher derivative is zero. A measurement replaces any planned motion
//! of the same constraint (a [`crate::PiecewisePolynomial`]) until it is cleared.

use crate::error::Error;
use crate::outputs::check_vector;

/// An obstacle's centre as measured: time, position, velocity and acceleration in
/// the model's coordinates (a robot's base frame; a point-mass plant's position
/// space, unused axes ignored).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObstacleState {
    /// When it was measured, s (the time of the samples).
    pub time: f64,
    /// Centre.
    pub position: [f64; 3],
    /// Velocity of the centre.
    pub velocity: [f64; 3],
    /// Acceleration of the centre, held until the next measurement.
    pub acceleration: [f64; 3],
}

impl ObstacleState {
    /// An obstacle at rest at `position`, measured at `time`.
    pub fn at_rest(time: f64, position: [f64; 3]) -> Self {
        Self {
            time,
            position,
            velocity: [0.0; 3],
            acceleration: [0.0; 3],
        }
    }

    /// The centre, its velocity and its acceleration at time `t` (module docs).
    pub fn predict(&self, t: f64) -> ([f64; 3], [f64; 3], [f64; 3]) {
        let tau = t - self.time;
        let mut c = [0.0; 3];
        let mut v = [0.0; 3];
        for k in 0..3 {
            v[k] = self.velocity[k] + self.acceleration[k] * tau;
            c[k] =
                self.position[k] + self.velocity[k] * tau + 0.5 * self.acceleration[k] * tau * tau;
        }
        (c, v, self.acceleration)
    }

    fn check(&self) -> Result<(), Error> {
        check_vector("measurement time", &[self.time], 1)?;
        check_vector("measured obstacle position", &self.position, 3)?;
        check_vector("measured obstacle velocity", &self.velocity, 3)?;
        check_vector("measured obstacle acceleration", &self.acceleration, 3)
    }
}

/// A plane's offset as measured: the offset (the whole of it, in the units of the
/// constraint), its rate and its acceleration at a time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OffsetState {
    /// When it was measured, s.
    pub time: f64,
    /// The offset `d` of the plane (`n^T p + d <= 0` for linear constraints,
    /// `n^T p <= d` along the unit normal on a robot).
    pub offset: f64,
    /// Its rate `d'`.
    pub rate: f64,
    /// Its acceleration `d''`, held until the next measurement.
    pub acceleration: f64,
}

impl OffsetState {
    /// The offset and its derivatives `d, d', d'', 0, ...` at time `t`, into
    /// `out` (as many as it holds).
    pub fn derivatives(&self, t: f64, out: &mut [f64]) {
        let tau = t - self.time;
        let values = [
            self.offset + self.rate * tau + 0.5 * self.acceleration * tau * tau,
            self.rate + self.acceleration * tau,
            self.acceleration,
        ];
        for (j, slot) in out.iter_mut().enumerate() {
            *slot = values.get(j).copied().unwrap_or(0.0);
        }
    }

    fn check(&self) -> Result<(), Error> {
        check_vector(
            "measured offset",
            &[self.time, self.offset, self.rate, self.acceleration],
            4,
        )
    }
}

/// What a sensor measured of one constraint's geometry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Measurement {
    /// An obstacle's centre (keep-out spheres, balls).
    Obstacle(ObstacleState),
    /// A plane's offset.
    Offset(OffsetState),
    /// Back to the model's own geometry (at rest, or its planned motion).
    Clear,
}

impl Measurement {
    /// Checks every number is finite.
    ///
    /// # Errors
    /// [`Error::NonFinite`] naming the quantity.
    pub fn check(&self) -> Result<(), Error> {
        match self {
            Measurement::Obstacle(state) => state.check(),
            Measurement::Offset(state) => state.check(),
            Measurement::Clear => Ok(()),
        }
    }
}

/// The error of a model that takes no run-time data, or of a row that cannot take
/// this kind of measurement.
pub(crate) fn not_measurable(reason: &'static str) -> Error {
    Error::InvalidModel {
        what: "measurement",
        reason,
    }
}

/// A measurement's row out of range.
pub(crate) fn row_out_of_range(rows: usize, row: usize) -> Error {
    Error::DimensionMismatch {
        what: "constraint row of a measurement (expected below the row count)",
        expected: rows,
        got: row,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_prediction_is_constant_acceleration_from_the_measurement() {
        let state = ObstacleState {
            time: 2.0,
            position: [1.0, 0.0, -1.0],
            velocity: [0.5, -0.2, 0.0],
            acceleration: [0.1, 0.0, 2.0],
        };
        let (c, v, a) = state.predict(2.5);
        assert_eq!(c, [1.0 + 0.25 + 0.0125, -0.1, -1.0 + 0.25]);
        assert_eq!(v, [0.55, -0.2, 1.0]);
        assert_eq!(a, [0.1, 0.0, 2.0]);
        assert_eq!(state.predict(2.0).0, state.position);
        let offset = OffsetState {
            time: 1.0,
            offset: -0.7,
            rate: 0.1,
            acceleration: -0.4,
        };
        let mut d = [9.0; 4];
        offset.derivatives(1.5, &mut d);
        assert_eq!(d, [-0.7 + 0.05 - 0.05, 0.1 - 0.2, -0.4, 0.0]);
    }

    #[test]
    fn non_finite_measurements_are_refused() {
        let mut state = ObstacleState::at_rest(0.0, [0.0; 3]);
        state.velocity[1] = f64::NAN;
        assert!(matches!(
            Measurement::Obstacle(state).check(),
            Err(Error::NonFinite {
                what: "measured obstacle velocity",
                index: 1,
                ..
            })
        ));
        let offset = OffsetState {
            time: f64::INFINITY,
            offset: 0.0,
            rate: 0.0,
            acceleration: 0.0,
        };
        assert!(Measurement::Offset(offset).check().is_err());
        assert!(Measurement::Clear.check().is_ok());
    }
}
