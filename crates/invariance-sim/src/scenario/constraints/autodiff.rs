//! The position kinds of a variant as the library's `ConstraintFunctions`, for
//! automatic differentiation.

use super::position::PositionKind;
use super::{Constraint, PositionShape};
use crate::error::SimError;
use invariance_control::{ConstraintFunctions, PiecewisePolynomial, Scalar};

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
        Ok(Self {
            axes,
            kinds,
            motions,
            clock,
        })
    }
}

impl ConstraintFunctions for PositionConstraints {
    fn count(&self) -> usize {
        self.kinds.len()
    }

    fn constraint<D: Scalar>(&self, i: usize, x: &[D]) -> D {
        let q = &x[..self.axes.min(x.len())];
        match self.clock.and_then(|k| x.get(k)) {
            Some(&t) => self.kinds[i].h_at(q, &self.motions[i], t),
            None => self.kinds[i].h(q),
        }
    }
}
