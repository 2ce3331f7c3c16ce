//! A constraint the filter knows only from measurements (SPEC 13): the simulation
//! measures the true geometry at every sample `t_k` (an obstacle's centre and its
//! velocity, a plane's offset and its rate) with seeded white noise
//! ([`MeasurementNoise`], the generator of the plant's measured state) and gives
//! it to the filter's model ([`invariance_control::ConstraintModel::set_measurement`]),
//! which predicts it with constant acceleration until the next sample (SPEC 13.1).
//! The acceleration given is zero unless the true one is asked for. The monitor
//! and the metrics keep the true geometry.

use crate::error::SimError;
use crate::perturbation::MeasurementNoise;
use invariance_control::{Measurement, ObstacleState, OffsetState, PiecewisePolynomial};

/// The most axes of a measured centre (the library's `ObstacleState`).
pub const MAX_PERCEIVED_AXES: usize = 3;

/// The true quantity that is measured, as the scenario describes it (SPEC 11).
#[derive(Clone, Debug, PartialEq)]
pub enum PerceivedQuantity {
    /// A centre `centre_j + m_j(t)` on every axis `j` (an obstacle's, a ball's);
    /// no motions: at rest.
    Centre {
        /// The centre, one entry per axis (1 to [`MAX_PERCEIVED_AXES`]).
        centre: Vec<f64>,
        /// One motion per axis, or none.
        motions: Vec<PiecewisePolynomial>,
    },
    /// A plane's whole offset `offset + m(t)` (`normal^T q + offset + m(t) <= 0`).
    Offset {
        /// The offset.
        offset: f64,
        /// Its motion, if it moves.
        motion: Option<PiecewisePolynomial>,
    },
}

impl PerceivedQuantity {
    /// The value, rate and acceleration of every axis at `t` (one axis for an
    /// offset), into the first entries of the three arrays; returns the axes.
    fn derivatives(&self, t: f64, out: &mut [[f64; MAX_PERCEIVED_AXES]; 3]) -> usize {
        let mut d = [0.0; 3];
        let mut write = |j: usize, base: f64, motion: Option<&PiecewisePolynomial>| {
            match motion {
                Some(m) => m.derivatives(t, &mut d),
                None => d = [0.0; 3],
            }
            out[0][j] = base + d[0];
            out[1][j] = d[1];
            out[2][j] = d[2];
        };
        match self {
            PerceivedQuantity::Centre { centre, motions } => {
                for (j, &c) in centre.iter().enumerate() {
                    write(j, c, motions.get(j));
                }
                centre.len()
            }
            PerceivedQuantity::Offset { offset, motion } => {
                write(0, *offset, motion.as_ref());
                1
            }
        }
    }
}

/// One constraint of the filter's model that is given measurements (module docs).
#[derive(Clone, Debug)]
pub struct PerceivedConstraint {
    row: usize,
    quantity: PerceivedQuantity,
    noise: MeasurementNoise,
    true_acceleration: bool,
}

impl PerceivedConstraint {
    /// Row `row` of the filter's model measures `quantity` with `noise` on its
    /// value and rate; the acceleration given is the true one if
    /// `true_acceleration`, else zero.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for a centre of no or more than
    /// [`MAX_PERCEIVED_AXES`] axes, a non-finite centre or offset;
    /// [`SimError::DimensionMismatch`] for motions that are not one per axis.
    pub fn new(
        row: usize,
        quantity: PerceivedQuantity,
        noise: MeasurementNoise,
        true_acceleration: bool,
    ) -> Result<Self, SimError> {
        let values: &[f64] = match &quantity {
            PerceivedQuantity::Centre { centre, motions } => {
                if centre.is_empty() || centre.len() > MAX_PERCEIVED_AXES {
                    return Err(SimError::InvalidParameter {
                        name: "axes of a perceived centre",
                        value: centre.len() as f64,
                        reason: "must be 1 to 3",
                    });
                }
                if !motions.is_empty() && motions.len() != centre.len() {
                    return Err(SimError::DimensionMismatch {
                        what: "motions of a perceived centre (one per axis)",
                        expected: centre.len(),
                        got: motions.len(),
                    });
                }
                centre
            }
            PerceivedQuantity::Offset { offset, .. } => std::slice::from_ref(offset),
        };
        if let Some(&value) = values.iter().find(|v| !v.is_finite()) {
            return Err(SimError::InvalidParameter {
                name: "perceived centre or offset",
                value,
                reason: "must be finite",
            });
        }
        Ok(Self {
            row,
            quantity,
            noise,
            true_acceleration,
        })
    }

    /// The row of the filter's model it measures.
    pub fn row(&self) -> usize {
        self.row
    }

    /// The true quantity.
    pub fn quantity(&self) -> &PerceivedQuantity {
        &self.quantity
    }

    /// The exact value, rate and acceleration at `t`, measured at `t`.
    pub fn truth(&self, t: f64) -> Measurement {
        let mut d = [[0.0; MAX_PERCEIVED_AXES]; 3];
        self.quantity.derivatives(t, &mut d);
        self.measurement(t, &d)
    }

    /// What the sensor gives at `t`: the truth with the next draws of the noise
    /// on the value and on the rate (the noise's position and velocity
    /// deviations), and the true acceleration or zero. No allocation.
    pub fn measure(&mut self, t: f64) -> Measurement {
        let mut d = [[0.0; MAX_PERCEIVED_AXES]; 3];
        let axes = self.quantity.derivatives(t, &mut d);
        let mut truth = [0.0; 2 * MAX_PERCEIVED_AXES];
        truth[..axes].copy_from_slice(&d[0][..axes]);
        truth[axes..2 * axes].copy_from_slice(&d[1][..axes]);
        let mut seen = [0.0; 2 * MAX_PERCEIVED_AXES];
        self.noise
            .measure(&truth[..2 * axes], axes, &mut seen[..2 * axes]);
        d[0][..axes].copy_from_slice(&seen[..axes]);
        d[1][..axes].copy_from_slice(&seen[axes..2 * axes]);
        if !self.true_acceleration {
            d[2] = [0.0; MAX_PERCEIVED_AXES];
        }
        self.measurement(t, &d)
    }

    /// Back to the first draw of the noise, for the next run.
    pub fn restart(&mut self) {
        self.noise.restart();
    }

    fn measurement(&self, t: f64, d: &[[f64; MAX_PERCEIVED_AXES]; 3]) -> Measurement {
        match self.quantity {
            PerceivedQuantity::Centre { .. } => Measurement::Obstacle(ObstacleState {
                time: t,
                position: d[0],
                velocity: d[1],
                acceleration: d[2],
            }),
            PerceivedQuantity::Offset { .. } => Measurement::Offset(OffsetState {
                time: t,
                offset: d[0][0],
                rate: d[1][0],
                acceleration: d[2][0],
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn crossing(noise: MeasurementNoise, true_acceleration: bool) -> PerceivedConstraint {
        // x1: 1 - 0.05 (t - 1) + 0.1 (t - 1)^2 from t = 1; x2 at rest.
        let x1 = PiecewisePolynomial::new(vec![1.0, 3.0], &[vec![0.0, -0.05, 0.1]]).unwrap();
        let x2 = PiecewisePolynomial::constant(0.0).unwrap();
        let quantity = PerceivedQuantity::Centre {
            centre: vec![1.0, 0.3],
            motions: vec![x1, x2],
        };
        PerceivedConstraint::new(0, quantity, noise, true_acceleration).unwrap()
    }

    #[test]
    fn the_truth_is_the_motion_and_its_derivatives_at_the_sample() {
        let perceived = crossing(MeasurementNoise::new(0.0, 0.0, 1).unwrap(), true);
        let Measurement::Obstacle(state) = perceived.truth(2.0) else {
            panic!("a centre is measured as an obstacle");
        };
        assert_eq!(state.time, 2.0);
        assert_eq!(state.position, [1.0 + (0.1 - 0.05), 0.3, 0.0]);
        assert_eq!(state.velocity, [-0.05 + 0.2, 0.0, 0.0]);
        assert_eq!(state.acceleration, [0.2, 0.0, 0.0]);
        // Without the true acceleration the filter is told zero.
        let mut told_zero = crossing(MeasurementNoise::new(0.0, 0.0, 1).unwrap(), false);
        let Measurement::Obstacle(seen) = told_zero.measure(2.0) else {
            panic!("a centre is measured as an obstacle");
        };
        assert_eq!(
            (seen.position, seen.velocity),
            (state.position, state.velocity)
        );
        assert_eq!(seen.acceleration, [0.0; 3]);
    }

    #[test]
    fn the_noise_is_the_measured_states_generator_drawn_on_the_value_then_the_rate() {
        let mut perceived = crossing(MeasurementNoise::new(1e-4, 1e-3, 7).unwrap(), true);
        let mut reference = MeasurementNoise::new(1e-4, 1e-3, 7).unwrap();
        for k in 0..5 {
            let t = 0.5 * k as f64;
            let Measurement::Obstacle(truth) = perceived.truth(t) else {
                panic!("a centre is measured as an obstacle");
            };
            let Measurement::Obstacle(seen) = perceived.measure(t) else {
                panic!("a centre is measured as an obstacle");
            };
            let mut draws = [0.0; 4];
            reference.measure(&[0.0; 4], 2, &mut draws);
            for j in 0..2 {
                assert_eq!(seen.position[j], truth.position[j] + draws[j]);
                assert_eq!(seen.velocity[j], truth.velocity[j] + draws[2 + j]);
            }
            assert_eq!(seen.position[2], 0.0);
            assert_eq!(seen.acceleration, truth.acceleration);
        }
        perceived.restart();
        let first = perceived.measure(0.0);
        let again = crossing(MeasurementNoise::new(1e-4, 1e-3, 7).unwrap(), true).measure(0.0);
        assert_eq!(first, again);
    }

    #[test]
    fn an_offset_is_measured_with_its_rate() {
        let motion = PiecewisePolynomial::new(vec![0.0, 2.0], &[vec![0.0, 0.5, -0.25]]).unwrap();
        let quantity = PerceivedQuantity::Offset {
            offset: -0.7,
            motion: Some(motion),
        };
        let noise = MeasurementNoise::new(0.0, 0.0, 1).unwrap();
        let mut perceived = PerceivedConstraint::new(2, quantity, noise, true).unwrap();
        assert_eq!(perceived.row(), 2);
        assert_eq!(
            perceived.measure(1.0),
            Measurement::Offset(OffsetState {
                time: 1.0,
                offset: -0.7 + 0.25,
                rate: 0.5 - 0.5,
                acceleration: -0.5,
            })
        );
    }

    #[test]
    fn centres_of_no_axes_or_a_motion_missing_are_refused() {
        let noise = MeasurementNoise::new(0.0, 0.0, 1).unwrap();
        let empty = PerceivedQuantity::Centre {
            centre: vec![],
            motions: vec![],
        };
        assert!(matches!(
            PerceivedConstraint::new(0, empty, noise.clone(), false),
            Err(SimError::InvalidParameter {
                name: "axes of a perceived centre",
                ..
            })
        ));
        let short = PerceivedQuantity::Centre {
            centre: vec![0.0, 0.0],
            motions: vec![PiecewisePolynomial::constant(0.0).unwrap()],
        };
        assert!(matches!(
            PerceivedConstraint::new(0, short, noise.clone(), false),
            Err(SimError::DimensionMismatch { .. })
        ));
        let nan = PerceivedQuantity::Offset {
            offset: f64::NAN,
            motion: None,
        };
        assert!(PerceivedConstraint::new(0, nan, noise, false).is_err());
    }
}
