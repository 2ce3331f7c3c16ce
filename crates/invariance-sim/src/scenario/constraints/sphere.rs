//! What the sphere kinds `ball` and `obstacle` share: the squared distance to a
//! centre that may move (SPEC 11), the checks of centre, radius and motion, the
//! circle they draw.

use super::super::check::Check;
use super::super::motion::{check_axis_motions, polynomials, Motion};
use super::super::perceived::PerceivedSpec;
use super::position::{MeasuredGeometry, Outline};
use crate::error::ScenarioError;
use crate::perception::PerceivedQuantity;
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

/// `||q - c||^2` to a centre on the scalar of `q`: a measured centre, a function
/// of the time state (SPEC 13.1).
pub(super) fn squared_distance_to<D: Scalar>(q: &[D], centre: &[D; 3]) -> D {
    let mut d2 = D::from(0.0);
    for (&x, &c) in q.iter().zip(centre) {
        let e = x - c;
        d2 += e * e;
    }
    d2
}

/// The measured centre of a sphere kind, else its centre at rest.
pub(super) fn measured_squared_distance<D: Scalar>(
    q: &[D],
    centre: &[f64],
    measured: &MeasuredGeometry<D>,
) -> D {
    match measured {
        MeasuredGeometry::Centre(c) => squared_distance_to(q, c),
        MeasuredGeometry::Offset(_) => squared_distance(q, centre),
    }
}

/// A sphere kind's `perceived` field with the true centre and its motion.
pub(super) fn perceived_centre<'a>(
    perceived: Option<&'a PerceivedSpec>,
    centre: &[f64],
    motion: Option<&[Motion]>,
) -> Option<(&'a PerceivedSpec, PerceivedQuantity)> {
    let quantity = PerceivedQuantity::Centre {
        centre: centre.to_vec(),
        motions: motion.map_or_else(Vec::new, polynomials),
    };
    perceived.map(|spec| (spec, quantity))
}

/// A centre of one entry per axis, a finite radius `> 0`, one valid motion of the
/// centre per axis, a valid `perceived` field.
pub(super) fn check_sphere(
    centre: &[f64],
    radius: f64,
    motion: Option<&[Motion]>,
    perceived: Option<&PerceivedSpec>,
    axes: usize,
    at: &str,
    check: &Check<'_>,
) -> Result<(), ScenarioError> {
    if let Some(perceived) = perceived {
        perceived.check(at, check)?;
    }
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
