//! What the sphere kinds `ball` and `obstacle` share: the squared distance to a
//! centre that may move (SPEC 11), the checks of centre, radius and motion, the
//! circle they draw.

use super::super::check::Check;
use super::super::motion::{check_axis_motions, Motion};
use super::position::Outline;
use crate::error::ScenarioError;
use invariance_control::{PiecewisePolynomial, Scalar};

/// `||q - centre||^2`.
pub(super) fn squared_distance<D: Scalar>(q: &[D], centre: &[f64]) -> D {
    let mut d2 = D::from(0.0);
    for (&x, &c) in q.iter().zip(centre) {
        let e = x - c;
        d2 += e * e;
    }
    d2
}

/// `||q - c(t)||^2` with `c_j(t) = centre_j + m_j(t)` for the motions given (none:
/// the centre at rest).
pub(super) fn squared_distance_at<D: Scalar>(
    q: &[D],
    centre: &[f64],
    motions: &[PiecewisePolynomial],
    t: D,
) -> D {
    if motions.is_empty() {
        return squared_distance(q, centre);
    }
    let mut d2 = D::from(0.0);
    for ((&x, &c), m) in q.iter().zip(centre).zip(motions) {
        let e = x - m.at(t) - c;
        d2 += e * e;
    }
    d2
}

/// A centre of one entry per axis, a finite radius `> 0`, one valid motion of the
/// centre per axis.
pub(super) fn check_sphere(
    centre: &[f64],
    radius: f64,
    motion: Option<&[Motion]>,
    axes: usize,
    at: &str,
    check: &Check<'_>,
) -> Result<(), ScenarioError> {
    check.vector(&format!("{at}.centre"), centre, axes, false)?;
    if !(radius.is_finite() && radius > 0.0) {
        return Err(check.invalid(format!("{at}.radius"), radius, "must be finite and > 0"));
    }
    if let Some(motion) = motion {
        check_axis_motions(
            motion,
            axes,
            &format!("{at}.motion"),
            "of the centre",
            check,
        )?;
    }
    Ok(())
}

/// The circle through the centre in the `x1`-`x2` plane, for two axes or more.
pub(super) fn circle(centre: &[f64], radius: f64) -> Option<Outline> {
    (centre.len() >= 2).then(|| Outline::Circle {
        centre: (centre[0], centre[1]),
        radius,
    })
}
