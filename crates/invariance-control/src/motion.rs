//! Constraints that move: an offset that is a piecewise polynomial of time
//! (SPEC 11).
//!
//! A moving linear constraint is `h(x, t) = c^T x + d + m(t) <= 0`. With relative
//! degree `r` its output derivatives gain the time derivatives of the motion,
//! `y^(j) = c^T F^j x + m^(j)(t)` for `j < r`, and the pseudo input gains
//! `m^(r)(t)` in `b`. The prediction (10) over `[t_k, t_k + T_A]` stays exact when
//! `m^(r)` is constant there: a motion of degree at most `r` whose knots lie on
//! sample times. Otherwise the output leaves the prediction by at most
//! `T_A^r / r! * max |m^(r)(t) - m^(r)(t_k)|` over the interval (SPEC 11).

use crate::error::Error;
use crate::scalar::Scalar;

/// Highest degree of a piece: enough for a jerk-limited (degree 3) or a smooth
/// quintic profile with room to spare, and small enough that a piece is a few
/// multiply-adds per derivative.
pub const MAX_MOTION_DEGREE: usize = 7;

/// A piecewise polynomial of time: knots `t_0 < t_1 < ... < t_K` and on each piece
/// `[t_j, t_(j+1))` the polynomial `sum_p c_jp (t - t_j)^p` (coefficients in
/// ascending powers of the time since the piece's knot). Before `t_0` it holds the
/// value at `t_0`, from `t_K` on the value of the last piece at `t_K`; there every
/// derivative is zero. At a knot the piece on the right applies, so the derivatives
/// at a sample are those of the interval that starts there.
#[derive(Clone, Debug, PartialEq)]
pub struct PiecewisePolynomial {
    knots: Vec<f64>,
    /// `width` coefficients per piece, padded with zeros.
    coefficients: Vec<f64>,
    width: usize,
    /// The values held before `t_0` and from `t_K` on.
    start_value: f64,
    end_value: f64,
}

impl PiecewisePolynomial {
    /// The motion with `knots` (`K + 1` strictly increasing finite times) and one
    /// coefficient list per piece (`K` lists, each of 1 to `MAX_MOTION_DEGREE + 1`
    /// finite entries, ascending powers of `t - t_j`).
    ///
    /// # Errors
    /// [`Error::InvalidMotion`] naming what is wrong; [`Error::NonFinite`] for a
    /// non-finite knot or coefficient.
    pub fn new(knots: Vec<f64>, coefficients: &[Vec<f64>]) -> Result<Self, Error> {
        if knots.len() < 2 {
            return Err(Error::InvalidMotion {
                reason: "needs at least two knots (one piece)",
            });
        }
        if coefficients.len() != knots.len() - 1 {
            return Err(Error::DimensionMismatch {
                what: "motion pieces (one coefficient list per pair of knots)",
                expected: knots.len() - 1,
                got: coefficients.len(),
            });
        }
        if let Some(index) = knots.iter().position(|t| !t.is_finite()) {
            return Err(Error::NonFinite {
                what: "motion knots",
                index,
                value: knots[index],
            });
        }
        if knots.windows(2).any(|w| w[1] <= w[0]) {
            return Err(Error::InvalidMotion {
                reason: "knots must be strictly increasing",
            });
        }
        let mut width = 1;
        for (piece, c) in coefficients.iter().enumerate() {
            if c.is_empty() || c.len() > MAX_MOTION_DEGREE + 1 {
                return Err(Error::InvalidMotion {
                    reason: "every piece needs 1 to MAX_MOTION_DEGREE + 1 = 8 coefficients",
                });
            }
            if let Some(p) = c.iter().position(|v| !v.is_finite()) {
                return Err(Error::NonFinite {
                    what: "motion coefficients of the piece",
                    index: piece,
                    value: c[p],
                });
            }
            width = width.max(c.len());
        }
        let mut flat = vec![0.0; coefficients.len() * width];
        for (slot, c) in flat.chunks_exact_mut(width).zip(coefficients) {
            slot[..c.len()].copy_from_slice(c);
        }
        let mut out = Self {
            knots,
            coefficients: flat,
            width,
            start_value: 0.0,
            end_value: 0.0,
        };
        let pieces = coefficients.len();
        out.start_value = out.piece_value(0, 0.0);
        out.end_value = out.piece_value(pieces - 1, out.knots[pieces] - out.knots[pieces - 1]);
        if !(out.start_value.is_finite() && out.end_value.is_finite()) {
            return Err(Error::InvalidMotion {
                reason: "the motion overflows at the end of a piece",
            });
        }
        Ok(out)
    }

    /// A constant motion `m(t) = value` (no time dependence).
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a non-finite value.
    pub fn constant(value: f64) -> Result<Self, Error> {
        Self::new(vec![0.0, 1.0], &[vec![value]])
    }

    /// The knots `t_0 < ... < t_K`.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// Highest degree over the pieces (after padding, so trailing zeros count).
    pub fn degree(&self) -> usize {
        self.width - 1
    }

    /// `m(t)`.
    pub fn value(&self, t: f64) -> f64 {
        let mut d = [0.0];
        self.derivatives(t, &mut d);
        d[0]
    }

    /// Writes `m^(q)(t)` into `out[q]` for `q = 0..out.len()`. No allocation.
    pub fn derivatives(&self, t: f64, out: &mut [f64]) {
        out.fill(0.0);
        let Some(first) = out.first_mut() else {
            return;
        };
        let pieces = self.knots.len() - 1;
        if t.is_nan() {
            *first = f64::NAN;
            return;
        }
        if t < self.knots[0] {
            *first = self.start_value;
            return;
        }
        if t >= self.knots[pieces] {
            *first = self.end_value;
            return;
        }
        // The last knot <= t among t_0..t_(K-1).
        let piece = self.knots[..pieces].partition_point(|&k| k <= t) - 1;
        let s = t - self.knots[piece];
        let c = &self.coefficients[piece * self.width..(piece + 1) * self.width];
        for (q, slot) in out.iter_mut().enumerate().take(self.width) {
            // Horner on sum_{p >= q} c_p p! / (p - q)! s^(p - q).
            let mut acc = 0.0;
            for p in (q..self.width).rev() {
                acc = acc * s + c[p] * falling_factorial(p, q);
            }
            *slot = acc;
        }
    }

    /// `m(t)` for a time `t` that is a [`Scalar`] (a dual number of automatic
    /// differentiation, or `f64`), so that a constraint `h(x, tau)` on the
    /// time-extended state (SPEC 11) can use the motion of its time state: the
    /// piece is chosen by the real part of `t` and evaluated by Horner's rule in
    /// `D`, so the dual parts carry `m'(t)`, `m''(t)`, ... as [`Self::derivatives`]
    /// gives them (zero before the first knot and from the last one on). No
    /// allocation.
    pub fn at<D: Scalar>(&self, t: D) -> D {
        let real = t.re();
        let pieces = self.knots.len() - 1;
        if real.is_nan() {
            return D::from(f64::NAN);
        }
        if real < self.knots[0] {
            return D::from(self.start_value);
        }
        if real >= self.knots[pieces] {
            return D::from(self.end_value);
        }
        let piece = self.knots[..pieces].partition_point(|&k| k <= real) - 1;
        let s = t - self.knots[piece];
        let c = &self.coefficients[piece * self.width..(piece + 1) * self.width];
        c.iter().rev().fold(D::from(0.0), |acc, &v| acc * s + v)
    }

    fn piece_value(&self, piece: usize, s: f64) -> f64 {
        let c = &self.coefficients[piece * self.width..(piece + 1) * self.width];
        c.iter().rev().fold(0.0, |acc, &v| acc * s + v)
    }
}

/// `p! / (p - q)!` for `q <= p`.
fn falling_factorial(p: usize, q: usize) -> f64 {
    ((p - q + 1)..=p).fold(1.0, |acc, k| acc * k as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_of_a_cubic_piece_and_the_held_ends() {
        // Piece 0 on [1, 3): 2 + 3 s - s^2 + 0.5 s^3; piece 1 on [3, 4): 7 - s.
        let m = PiecewisePolynomial::new(
            vec![1.0, 3.0, 4.0],
            &[vec![2.0, 3.0, -1.0, 0.5], vec![7.0, -1.0]],
        )
        .unwrap();
        let mut d = [0.0; 5];
        m.derivatives(1.5, &mut d);
        let s: f64 = 0.5;
        assert_eq!(d[0], 2.0 + 3.0 * s - s * s + 0.5 * s.powi(3));
        assert_eq!(d[1], 3.0 - 2.0 * s + 1.5 * s * s);
        assert_eq!(d[2], -2.0 + 3.0 * s);
        assert_eq!(d[3], 3.0);
        assert_eq!(d[4], 0.0);
        // At a knot the right piece applies.
        m.derivatives(3.0, &mut d);
        assert_eq!(&d[..3], &[7.0, -1.0, 0.0]);
        // Held before the first knot and from the last one on.
        m.derivatives(0.0, &mut d);
        assert_eq!(&d[..2], &[2.0, 0.0]);
        m.derivatives(4.0, &mut d);
        assert_eq!(&d[..2], &[6.0, 0.0]);
        m.derivatives(1e9, &mut d);
        assert_eq!(d[0], 6.0);
        assert_eq!(m.degree(), 3);
        assert_eq!(m.value(3.5), 6.5);
    }

    #[test]
    fn the_value_on_dual_numbers_carries_the_derivatives() {
        use num_dual::{Dual2_64, Dual3_64};
        let m = PiecewisePolynomial::new(
            vec![1.0, 3.0, 4.0],
            &[vec![2.0, 3.0, -1.0, 0.5], vec![7.0, -1.0, 0.25, 0.0, 2.0]],
        )
        .unwrap();
        let mut d = [0.0; 4];
        // Inside both pieces, on a knot (right piece), and on the held ends.
        for t in [1.0, 1.5, 2.999, 3.0, 3.7, 0.2, 4.0, 9.0] {
            m.derivatives(t, &mut d);
            let third = m.at(Dual3_64::new(t, 1.0, 0.0, 0.0));
            let second = m.at(Dual2_64::new(t, 1.0, 0.0));
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-13 * b.abs().max(1.0);
            assert!(close(m.at(t), d[0]), "{t}");
            assert!(close(third.re, d[0]), "{t}");
            assert!(close(third.v1, d[1]), "{t}: {} {}", third.v1, d[1]);
            assert!(close(third.v2, d[2]), "{t}: {} {}", third.v2, d[2]);
            assert!(close(third.v3, d[3]), "{t}: {} {}", third.v3, d[3]);
            assert!(close(second.v2, d[2]), "{t}");
        }
        assert!(m.at(f64::NAN).is_nan());
    }

    #[test]
    fn bad_motions_are_rejected() {
        let piece = || vec![vec![0.0, 1.0]];
        assert!(matches!(
            PiecewisePolynomial::new(vec![0.0], &[]),
            Err(Error::InvalidMotion { .. })
        ));
        assert!(matches!(
            PiecewisePolynomial::new(vec![1.0, 1.0], &piece()),
            Err(Error::InvalidMotion { .. })
        ));
        assert!(matches!(
            PiecewisePolynomial::new(vec![0.0, f64::NAN], &piece()),
            Err(Error::NonFinite { .. })
        ));
        assert!(matches!(
            PiecewisePolynomial::new(vec![0.0, 1.0, 2.0], &piece()),
            Err(Error::DimensionMismatch { .. })
        ));
        assert!(matches!(
            PiecewisePolynomial::new(vec![0.0, 1.0], &[vec![0.0; MAX_MOTION_DEGREE + 2]]),
            Err(Error::InvalidMotion { .. })
        ));
        assert!(matches!(
            PiecewisePolynomial::new(vec![0.0, 1.0], &[vec![]]),
            Err(Error::InvalidMotion { .. })
        ));
        assert!(matches!(
            PiecewisePolynomial::new(vec![0.0, 1.0], &[vec![0.0, f64::INFINITY]]),
            Err(Error::NonFinite { .. })
        ));
        assert!(matches!(
            PiecewisePolynomial::new(vec![0.0, 1e300], &[vec![0.0, 0.0, 1e10]]),
            Err(Error::InvalidMotion { .. })
        ));
    }
}
