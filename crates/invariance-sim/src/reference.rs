//! Reference trajectories `y_des(t)` with their analytic derivative `y_des'(t)`.
//!
//! * [`Circle`]: the SPEC 8 reference, one circle in the `x1`-`x2` plane with
//!   quintic timing `s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5`, at rest at both ends;
//! * [`Constant`]: a fixed point;
//! * [`PiecewiseLinear`]: straight segments between way points, held before the
//!   first and after the last.

use crate::error::SimError;
use std::f64::consts::PI;

/// A reference trajectory for the output `y_out`.
pub trait Reference: Send + Sync {
    /// Dimension of `y_des`.
    fn dim(&self) -> usize;
    /// Writes `y_des(t)` into `position` and `y_des'(t)` into `velocity`.
    fn sample(&self, t: f64, position: &mut [f64], velocity: &mut [f64]);
}

/// SPEC 8: `y_des(t) = c + R (sin th, -cos th, 0, ...)`, `th = 2 pi s(t / T)`,
/// quintic `s`, held at the start point after `T`.
#[derive(Clone, Debug)]
pub struct Circle {
    centre: Vec<f64>,
    radius: f64,
    duration: f64,
}

impl Circle {
    /// A circle through `centre - R e2` with radius `R`, travelled once in `duration`.
    ///
    /// # Errors
    /// [`SimError::DimensionMismatch`] for a centre of fewer than 2 entries,
    /// [`SimError::InvalidParameter`] unless `R >= 0` and `duration > 0` finite.
    pub fn new(centre: Vec<f64>, radius: f64, duration: f64) -> Result<Self, SimError> {
        if centre.len() < 2 {
            return Err(SimError::DimensionMismatch {
                what: "circle centre (at least x1 and x2)",
                expected: 2,
                got: centre.len(),
            });
        }
        if !(radius >= 0.0 && radius.is_finite()) {
            return Err(SimError::InvalidParameter {
                name: "radius",
                value: radius,
                reason: "must be finite and >= 0",
            });
        }
        if !(duration > 0.0 && duration.is_finite()) {
            return Err(SimError::InvalidParameter {
                name: "duration",
                value: duration,
                reason: "must be finite and > 0",
            });
        }
        Ok(Self {
            centre,
            radius,
            duration,
        })
    }
}

/// Quintic timing `s(tau)` and `ds/dtau`, clamped to `[0, 1]`.
pub fn quintic_timing(tau: f64) -> (f64, f64) {
    if tau <= 0.0 {
        return (0.0, 0.0);
    }
    if tau >= 1.0 {
        return (1.0, 0.0);
    }
    let t2 = tau * tau;
    let t3 = t2 * tau;
    (
        t3 * (10.0 - 15.0 * tau + 6.0 * t2),
        30.0 * t2 * (1.0 - 2.0 * tau + t2),
    )
}

impl Reference for Circle {
    fn dim(&self) -> usize {
        self.centre.len()
    }

    fn sample(&self, t: f64, position: &mut [f64], velocity: &mut [f64]) {
        let (s, ds) = quintic_timing(t / self.duration);
        let theta = 2.0 * PI * s;
        let rate = 2.0 * PI * ds / self.duration;
        position.copy_from_slice(&self.centre);
        velocity.fill(0.0);
        let (sin, cos) = theta.sin_cos();
        position[0] += self.radius * sin;
        position[1] -= self.radius * cos;
        velocity[0] = self.radius * cos * rate;
        velocity[1] = self.radius * sin * rate;
    }
}

/// A fixed reference point, `y_des' = 0`.
#[derive(Clone, Debug)]
pub struct Constant {
    position: Vec<f64>,
}

impl Constant {
    /// The reference `y_des(t) = position`.
    pub fn new(position: Vec<f64>) -> Self {
        Self { position }
    }
}

impl Reference for Constant {
    fn dim(&self) -> usize {
        self.position.len()
    }

    fn sample(&self, _t: f64, position: &mut [f64], velocity: &mut [f64]) {
        position.copy_from_slice(&self.position);
        velocity.fill(0.0);
    }
}

/// Straight segments between way points `(t_j, y_j)`; the slope is the velocity
/// (the left one at a way point); held before `t_0` and after the last time.
#[derive(Clone, Debug)]
pub struct PiecewiseLinear {
    times: Vec<f64>,
    points: Vec<Vec<f64>>,
}

impl PiecewiseLinear {
    /// Way points at strictly increasing finite `times`, all of one dimension.
    ///
    /// # Errors
    /// [`SimError::DimensionMismatch`] for no points, a count that differs from
    /// the times or points of different lengths; [`SimError::InvalidParameter`]
    /// for times that are not strictly increasing.
    pub fn new(times: Vec<f64>, points: Vec<Vec<f64>>) -> Result<Self, SimError> {
        if points.is_empty() || points.len() != times.len() {
            return Err(SimError::DimensionMismatch {
                what: "way points (one per time)",
                expected: times.len().max(1),
                got: points.len(),
            });
        }
        let dim = points[0].len();
        if let Some(p) = points.iter().find(|p| p.len() != dim) {
            return Err(SimError::DimensionMismatch {
                what: "way point",
                expected: dim,
                got: p.len(),
            });
        }
        if let Some(w) = times.windows(2).find(|w| w[1] <= w[0] || w[1].is_nan()) {
            return Err(SimError::InvalidParameter {
                name: "way point time",
                value: w[1],
                reason: "times must be strictly increasing",
            });
        }
        if let Some(&t) = times.iter().find(|t| !t.is_finite()) {
            return Err(SimError::InvalidParameter {
                name: "way point time",
                value: t,
                reason: "must be finite",
            });
        }
        Ok(Self { times, points })
    }

    /// Entry `i` of the value at `t` (no allocation, for force profiles).
    pub fn component(&self, t: f64, i: usize) -> f64 {
        let last = self.times.len() - 1;
        if t <= self.times[0] {
            return self.points[0][i];
        }
        if t >= self.times[last] {
            return self.points[last][i];
        }
        let j = self.times.partition_point(|&tj| tj < t);
        let (t0, t1) = (self.times[j - 1], self.times[j]);
        let w = (t - t0) / (t1 - t0);
        self.points[j - 1][i] + w * (self.points[j][i] - self.points[j - 1][i])
    }

    /// Dimension of the way points.
    pub fn dim(&self) -> usize {
        self.points[0].len()
    }

    /// Value and slope at `t` into `value` and `slope`.
    pub fn evaluate(&self, t: f64, value: &mut [f64], slope: &mut [f64]) {
        let last = self.times.len() - 1;
        slope.fill(0.0);
        if t <= self.times[0] {
            value.copy_from_slice(&self.points[0]);
            return;
        }
        if t >= self.times[last] {
            value.copy_from_slice(&self.points[last]);
            return;
        }
        // First j with t <= t_j; the segment is [t_{j-1}, t_j].
        let j = self.times.partition_point(|&tj| tj < t);
        let (t0, t1) = (self.times[j - 1], self.times[j]);
        let w = (t - t0) / (t1 - t0);
        for (i, (v, d)) in value.iter_mut().zip(slope.iter_mut()).enumerate() {
            let (a, b) = (self.points[j - 1][i], self.points[j][i]);
            *v = a + w * (b - a);
            *d = (b - a) / (t1 - t0);
        }
    }
}

impl Reference for PiecewiseLinear {
    fn dim(&self) -> usize {
        self.points[0].len()
    }

    fn sample(&self, t: f64, position: &mut [f64], velocity: &mut [f64]) {
        self.evaluate(t, position, velocity);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_starts_and_ends_at_rest_at_the_bottom_and_passes_the_far_side_at_half_time() {
        let circle = Circle::new(vec![0.6, 0.3, 0.0], 0.15, 60.0).unwrap();
        let (mut p, mut v) = ([0.0; 3], [0.0; 3]);
        for t in [0.0, 60.0, 75.0] {
            circle.sample(t, &mut p, &mut v);
            assert!((p[0] - 0.6).abs() < 1e-14 && (p[1] - 0.15).abs() < 1e-14);
            assert_eq!(v, [0.0; 3]);
        }
        circle.sample(30.0, &mut p, &mut v);
        assert!((p[0] - 0.6).abs() < 1e-12 && (p[1] - 0.45).abs() < 1e-12);
        // Peak speed at tau = 1/2: R 2 pi (30/16) / T.
        let speed = (v[0] * v[0] + v[1] * v[1]).sqrt();
        assert!((speed - 0.15 * 2.0 * PI * 1.875 / 60.0).abs() < 1e-12);
    }

    #[test]
    fn circle_velocity_is_the_derivative_of_its_position() {
        let circle = Circle::new(vec![0.6, 0.3, 0.0], 0.15, 60.0).unwrap();
        let (mut p0, mut p1, mut v, mut dummy) = ([0.0; 3], [0.0; 3], [0.0; 3], [0.0; 3]);
        let h = 1e-5;
        for t in [3.0, 17.2, 41.9] {
            circle.sample(t - h, &mut p0, &mut dummy);
            circle.sample(t + h, &mut p1, &mut dummy);
            circle.sample(t, &mut dummy, &mut v);
            for i in 0..3 {
                assert!(((p1[i] - p0[i]) / (2.0 * h) - v[i]).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn quintic_timing_is_monotone_with_zero_end_slopes() {
        assert_eq!(quintic_timing(0.0), (0.0, 0.0));
        assert_eq!(quintic_timing(1.0), (1.0, 0.0));
        assert!((quintic_timing(0.5).0 - 0.5).abs() < 1e-15);
        assert!((quintic_timing(0.5).1 - 1.875).abs() < 1e-15);
    }

    #[test]
    fn piecewise_linear_interpolates_and_holds() {
        let r = PiecewiseLinear::new(
            vec![1.0, 3.0, 4.0],
            vec![vec![0.0, 1.0], vec![2.0, 1.0], vec![2.0, 0.0]],
        )
        .unwrap();
        let (mut p, mut v) = ([0.0; 2], [0.0; 2]);
        r.sample(2.0, &mut p, &mut v);
        assert_eq!((p, v), ([1.0, 1.0], [1.0, 0.0]));
        r.sample(3.5, &mut p, &mut v);
        assert_eq!((p, v), ([2.0, 0.5], [0.0, -1.0]));
        r.sample(0.0, &mut p, &mut v);
        assert_eq!((p, v), ([0.0, 1.0], [0.0, 0.0]));
        r.sample(9.0, &mut p, &mut v);
        assert_eq!((p, v), ([2.0, 0.0], [0.0, 0.0]));
        assert!(PiecewiseLinear::new(vec![1.0, 1.0], vec![vec![0.0], vec![1.0]]).is_err());
        assert!(PiecewiseLinear::new(vec![1.0], vec![vec![0.0], vec![1.0]]).is_err());
    }
}
