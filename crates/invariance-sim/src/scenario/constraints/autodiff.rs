//! The position kinds of a variant as the library's `ConstraintFunctions`, for
//! automatic differentiation, and the model of a variant whose constraints a
//! sensor measures (SPEC 13).

use super::position::{Measurable, MeasuredGeometry, PositionKind};
use super::{Constraint, PositionShape};
use crate::error::SimError;
use invariance_control::{
    ConstraintFunctions, ConstraintModel, ConstraintOutputs, ControlAffineSystem, Error,
    Measurement, PiecewisePolynomial, Scalar, TimeVaryingConstraints,
};

/// Position constraints written once for automatic differentiation: the first
/// `axes` states are the position `q`; for constraints that move (SPEC 11) the
/// state `clock` is the time (the state the library's `TimeExtendedSystem`
/// appends), and the motions are built once here.
#[derive(Clone, Debug)]
pub(crate) struct PositionConstraints {
    axes: usize,
    kinds: Vec<PositionShape>,
    motions: Vec<Vec<PiecewisePolynomial>>,
    clock: Option<usize>,
    /// What a sensor measured of each constraint (SPEC 13); `Clear`: its own
    /// geometry and motion.
    measured: Vec<Measurement>,
}

impl PositionConstraints {
    /// The constraints on the first `axes` states; `clock`: the index of the time
    /// state, for constraints that move.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for a kind that is no function of the
    /// position (the checks refuse it first).
    pub(crate) fn new(
        axes: usize,
        constraints: &[Constraint],
        clock: Option<usize>,
    ) -> Result<Self, SimError> {
        let kinds = constraints
            .iter()
            .map(|c| {
                c.shape.to_position().ok_or(SimError::InvalidParameter {
                    name: "constraint kind",
                    value: f64::NAN,
                    reason: "a robot constraint needs a plant of kind \"robot\"",
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let motions = kinds.iter().map(PositionKind::motions).collect();
        let measured = vec![Measurement::Clear; kinds.len()];
        Ok(Self {
            axes,
            kinds,
            motions,
            clock,
            measured,
        })
    }

    /// Sets what was measured of constraint `row`: an `ObstacleState` for a ball
    /// or an obstacle (its centre), an `OffsetState` for a plane that does not
    /// turn (its whole offset), or `Clear`. It replaces the row's motion while it
    /// is set and takes effect on the time state only (SPEC 13.1).
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] for a row out of range, [`Error::NonFinite`]
    /// for a non-finite value, [`Error::InvalidModel`] for a measurement the kind
    /// does not take; the functions are then unchanged.
    pub(crate) fn set_measurement(
        &mut self,
        row: usize,
        measurement: &Measurement,
    ) -> Result<(), Error> {
        let Some(kind) = self.kinds.get(row) else {
            return Err(Error::DimensionMismatch {
                what: "constraint row of a measurement (expected below the row count)",
                expected: self.kinds.len(),
                got: row,
            });
        };
        measurement.check()?;
        let fits = matches!(
            (measurement, kind.measurable()),
            (Measurement::Clear, _)
                | (Measurement::Obstacle(_), Some(Measurable::Centre))
                | (Measurement::Offset(_), Some(Measurable::Offset))
        );
        if !fits {
            return Err(Error::InvalidModel {
                what: "measurement",
                reason: "a ball or an obstacle takes an ObstacleState, a plane that does not \
                         turn an OffsetState",
            });
        }
        self.measured[row] = *measurement;
        Ok(())
    }
}

/// The measured geometry at the time state: `c + v tau + a tau^2 / 2` with
/// `tau = t - t_m` (SPEC 13.1); `None` when nothing is measured.
fn measured_at<D: Scalar>(measurement: &Measurement, t: D) -> Option<MeasuredGeometry<D>> {
    match measurement {
        Measurement::Obstacle(state) => {
            let tau = t - state.time;
            let mut centre = [D::from(0.0); 3];
            for (k, c) in centre.iter_mut().enumerate() {
                *c = tau * tau * (0.5 * state.acceleration[k])
                    + tau * state.velocity[k]
                    + state.position[k];
            }
            Some(MeasuredGeometry::Centre(centre))
        }
        Measurement::Offset(state) => {
            let tau = t - state.time;
            Some(MeasuredGeometry::Offset(
                tau * tau * (0.5 * state.acceleration) + tau * state.rate + state.offset,
            ))
        }
        Measurement::Clear => None,
    }
}

impl ConstraintFunctions for PositionConstraints {
    fn count(&self) -> usize {
        self.kinds.len()
    }

    fn constraint<D: Scalar>(&self, i: usize, x: &[D]) -> D {
        let q = &x[..self.axes.min(x.len())];
        match self.clock.and_then(|k| x.get(k)) {
            Some(&t) => match measured_at(&self.measured[i], t) {
                Some(measured) => self.kinds[i].h_measured(q, &measured),
                None => self.kinds[i].h_at(q, &self.motions[i], t),
            },
            None => self.kinds[i].h(q),
        }
    }
}

/// The constraints of a variant that a sensor measures (SPEC 13): the
/// time-varying model of its position functions, which takes the measurements of
/// the library's generic [`ConstraintModel::set_measurement`] (the functions hold
/// them; the library's time-varying model takes none of its own). Without a
/// measurement it is the variant's model with its motions.
#[derive(Clone, Debug)]
pub(crate) struct MeasuredConstraints<S>(pub(crate) TimeVaryingConstraints<S, PositionConstraints>);

impl<S: ControlAffineSystem> ConstraintModel for MeasuredConstraints<S> {
    type Data = ();

    fn state_dim(&self) -> usize {
        self.0.state_dim()
    }

    fn input_dim(&self) -> usize {
        self.0.input_dim()
    }

    fn relative_degrees(&self) -> &[usize] {
        self.0.relative_degrees()
    }

    fn gammas(&self) -> &[f64] {
        self.0.gammas()
    }

    fn new_data(&self) {}

    fn is_time_varying(&self) -> bool {
        true
    }

    fn evaluate(&self, x: &[f64], data: &mut (), out: &mut ConstraintOutputs) -> Result<(), Error> {
        self.0.evaluate(x, data, out)
    }

    fn evaluate_at(
        &self,
        t: f64,
        x: &[f64],
        data: &mut (),
        out: &mut ConstraintOutputs,
    ) -> Result<(), Error> {
        self.0.evaluate_at(t, x, data, out)
    }

    fn set_measurement(&mut self, row: usize, measurement: &Measurement) -> Result<(), Error> {
        self.0.functions_mut().set_measurement(row, measurement)
    }
}
