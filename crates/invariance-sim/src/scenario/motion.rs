//! The motion of a constraint as a file writes it (SPEC 11) and its checks,
//! shared by the kinds that move: a plane's offset and normal, a ball's or an
//! obstacle's centre, a robot's plane and keep-out obstacles.

use super::check::Check;
use crate::error::ScenarioError;
use invariance_control::PiecewisePolynomial;
use serde::Deserialize;

/// The motion of a constraint (SPEC 11), `motion = { knots = [...], coefficients =
/// [[...], ...] }`: a piecewise polynomial of time added to the offset, one
/// coefficient list per pair of consecutive knots, in ascending powers of the time
/// since the piece's first knot. Before the first knot and after the last the
/// offset holds its end values.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Motion {
    /// Strictly increasing times, s.
    pub knots: Vec<f64>,
    /// Per piece, 1 to 8 coefficients: `sum_p c_p (t - t_j)^p`, m.
    pub coefficients: Vec<Vec<f64>>,
}

impl Motion {
    /// The library's piecewise polynomial, with its checks.
    ///
    /// # Errors
    /// As [`PiecewisePolynomial::new`].
    pub fn polynomial(&self) -> Result<PiecewisePolynomial, invariance_control::Error> {
        PiecewisePolynomial::new(self.knots.clone(), &self.coefficients)
    }

    /// The motion at `field`, checked as the library builds it.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming `field` with the library's reason.
    pub fn check(&self, field: &str, check: &Check<'_>) -> Result<(), ScenarioError> {
        self.polynomial()
            .map(|_| ())
            .map_err(|e| check.invalid(field, self, e.to_string()))
    }
}

/// The polynomials of `written`, all or none (none for a motion the checks would
/// reject).
pub fn polynomials(written: &[Motion]) -> Vec<PiecewisePolynomial> {
    written
        .iter()
        .map(Motion::polynomial)
        .collect::<Result<_, _>>()
        .unwrap_or_default()
}

/// One valid motion per axis at `field` (`what`: of a sphere's centre, of a
/// plane's normal).
///
/// # Errors
/// [`ScenarioError::Invalid`] naming `field` or the axis' entry.
pub fn check_axis_motions(
    motion: &[Motion],
    axes: usize,
    field: &str,
    what: &str,
    check: &Check<'_>,
) -> Result<(), ScenarioError> {
    if motion.len() != axes {
        return Err(check.invalid(
            field,
            motion,
            format!(
                "must have {axes} entries (one motion {what} per axis), got {}",
                motion.len()
            ),
        ));
    }
    for (j, m) in motion.iter().enumerate() {
        m.check(&format!("{field}[{j}]"), check)?;
    }
    Ok(())
}

/// The library's obstacle motion from the three per-axis motions of a file.
///
/// # Errors
/// As [`Motion::polynomial`].
pub fn obstacle_motion(
    motion: &[Motion; 3],
) -> Result<[PiecewisePolynomial; 3], invariance_control::Error> {
    let [x, y, z] = motion;
    Ok([x.polynomial()?, y.polynomial()?, z.polynomial()?])
}

/// The knots of the `motions` that move (a motion of one constant piece is at
/// rest), in increasing order, each once: where the figures draw a boundary.
pub fn moving_knots<'a>(motions: impl Iterator<Item = &'a PiecewisePolynomial>) -> Vec<f64> {
    let mut knots: Vec<f64> = motions
        .filter(|m| m.degree() > 0 || m.knots().len() > 2)
        .flat_map(|m| m.knots().to_vec())
        .collect();
    knots.sort_by(f64::total_cmp);
    knots.dedup();
    knots
}
