//! Position kinds: constraints that are functions `h(q)` (or `h(q, t)`, SPEC 11)
//! of the Cartesian position `q` of the position plants (`cartesian_robot`,
//! `damped_robot`, `integrator_chain`), written once for `f64` and for the dual
//! numbers of the library's automatic differentiation.

use super::super::check::Check;
use super::super::motion::Motion;
use super::super::perceived::PerceivedSpec;
use crate::error::ScenarioError;
use crate::perception::PerceivedQuantity;
use invariance_control::{PiecewisePolynomial, Scalar};

/// What a position kind provides. `h` and `h_at` are generic over the scalar, so
/// they are called on the kind itself (the registry's owned enum of the position
/// kinds); the rest also through `&dyn PositionKind` (`Shape::position`).
pub trait PositionKind {
    /// `h(q)` on the position `q`.
    fn h<D: Scalar>(&self, q: &[D]) -> D
    where
        Self: Sized;
    /// `h(q, t)` of a kind that moves, with its motions built once
    /// ([`PositionKind::motions`]); a kind that does not move ignores them and `t`.
    fn h_at<D: Scalar>(&self, q: &[D], motions: &[PiecewisePolynomial], t: D) -> D
    where
        Self: Sized,
    {
        let _ = (motions, t);
        self.h(q)
    }
    /// Checks the fields for a plant of `axes` axes; `at` is the table's path,
    /// e.g. `variant[1].constraint[0]`.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the field.
    fn check(&self, axes: usize, at: &str, check: &Check<'_>) -> Result<(), ScenarioError>;
    /// Its linear form, when `h = normal^T q + offset (+ m(t))`.
    fn linear(&self) -> Option<LinearForm<'_>> {
        None
    }
    /// Its boundary in the `x1`-`x2` plane, for the figures.
    fn outline(&self) -> Option<Outline> {
        None
    }
    /// Every motion of the kind, built, in the order `h_at` reads them and
    /// [`Outline::moved`] moves its outline; empty for a kind at rest (and for a
    /// motion the checks would reject).
    fn motions(&self) -> Vec<PiecewisePolynomial> {
        Vec::new()
    }
    /// What of the kind a sensor can measure at run time (SPEC 13); `None` for a
    /// kind that takes no measurement.
    fn measurable(&self) -> Option<Measurable> {
        None
    }
    /// `h(q, t)` with the geometry as measured (SPEC 13.1): a sphere kind's centre
    /// or a plane's whole offset, functions of the time state. A kind that takes
    /// no measurement is never given one (the model refuses it) and ignores it.
    fn h_measured<D: Scalar>(&self, q: &[D], measured: &MeasuredGeometry<D>) -> D
    where
        Self: Sized,
    {
        let _ = measured;
        self.h(q)
    }
    /// The kind's `perceived` field (SPEC 13 in scenario files) with the true
    /// quantity the simulation measures: its centre or offset and their motion;
    /// `None` for a kind the filter knows in advance.
    fn perceived(&self) -> Option<(&PerceivedSpec, PerceivedQuantity)> {
        None
    }
}

/// What of a position kind a sensor measures (SPEC 13).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Measurable {
    /// A sphere's or a ball's centre (an `ObstacleState`).
    Centre,
    /// A plane's offset (an `OffsetState`).
    Offset,
}

/// A measured geometry as a function of the time state (SPEC 13.1), on the
/// scalar of automatic differentiation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MeasuredGeometry<D> {
    /// The centre, one entry per axis (the unused axes zero).
    Centre([D; 3]),
    /// The whole offset of a plane, `normal^T q + offset <= 0`.
    Offset(D),
}

/// `h = normal^T q + offset + m(t)`: the exact linear model's plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearForm<'a> {
    /// Normal in position space.
    pub normal: &'a [f64],
    /// Offset.
    pub offset: f64,
    /// The motion `m(t)` of the offset, if it moves (SPEC 11).
    pub motion: Option<&'a Motion>,
}

/// A boundary drawn in the `x1`-`x2` plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Outline {
    /// The line `a x1 + b x2 + c = 0`.
    Line {
        /// Coefficient of `x1`.
        a: f64,
        /// Coefficient of `x2`.
        b: f64,
        /// Offset.
        c: f64,
    },
    /// A circle.
    Circle {
        /// Centre `(x1, x2)`.
        centre: (f64, f64),
        /// Radius.
        radius: f64,
    },
}

impl Outline {
    /// How many of a kind's motions ([`PositionKind::motions`]) move this outline:
    /// a line's offset and the first two entries of its normal, a circle's centre
    /// on the first two axes.
    pub fn motions_read(&self) -> usize {
        match self {
            Outline::Line { .. } => 3,
            Outline::Circle { .. } => 2,
        }
    }

    /// The outline at time `t` under `motions`: a line's offset plus `m_0(t)` and
    /// its normal plus `n_1(t)`, `n_2(t)`; a circle's centre plus `m_1(t)`,
    /// `m_2(t)`; missing motions hold still.
    pub fn moved(self, motions: &[PiecewisePolynomial], t: f64) -> Outline {
        let value = |j: usize| motions.get(j).map_or(0.0, |m| m.value(t));
        match self {
            Outline::Line { a, b, c } => Outline::Line {
                a: a + value(1),
                b: b + value(2),
                c: c + value(0),
            },
            Outline::Circle { centre, radius } => Outline::Circle {
                centre: (centre.0 + value(0), centre.1 + value(1)),
                radius,
            },
        }
    }
}
