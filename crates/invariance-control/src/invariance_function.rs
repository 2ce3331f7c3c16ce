//! The prediction polynomial, the invariance function and the bounds of the novel
//! law: SPEC sections 2 and 4, the paper's equations (9), (10), (23), (24), (25).
//!
//! Every function takes the output state `xi = (y, y', ..., y^(r-1))` of one
//! constraint as a slice; its length is the relative degree `r`
//! (`1 <= r <= MAX_RELATIVE_DEGREE`, checked where problems are built, so these
//! functions only debug-assert it). Closed forms serve `r = 1, 2`; higher degrees
//! use the exact root-based maximisation of the `polynomial` module (real roots by
//! the derivative cascade).

use crate::polynomial::{Poly, CAPACITY, INV_FACTORIAL, MAX_RELATIVE_DEGREE};

fn check_degree(xi: &[f64]) {
    debug_assert!(!xi.is_empty() && xi.len() <= MAX_RELATIVE_DEGREE);
}

/// Coefficients of `p(s; xi, z) = sum_j xi_j s^j / j! + z s^r / r!` (10).
fn prediction_coefficients(xi: &[f64], z: f64) -> Poly {
    let r = xi.len();
    let mut p = Poly::zero(r + 1);
    for (j, &x) in xi.iter().enumerate() {
        p.c[j] = x * INV_FACTORIAL[j];
    }
    p.c[r] = z * INV_FACTORIAL[r];
    p
}

/// The prediction polynomial `p(s; xi, z)` of (10): the output `s` seconds ahead
/// when the pseudo input is held at `z`.
pub fn prediction_polynomial(xi: &[f64], z: f64, s: f64) -> f64 {
    check_degree(xi);
    prediction_coefficients(xi, z).eval(s)
}

/// The Taylor step (23): the output state after holding the pseudo input `z` for
/// `t` seconds, written into `next` (same length as `xi`).
///
/// `next_j = sum_{m=j}^{r-1} xi_m t^(m-j)/(m-j)! + z t^(r-j)/(r-j)!`.
pub fn taylor_step(xi: &[f64], z: f64, t: f64, next: &mut [f64]) {
    check_degree(xi);
    let r = xi.len();
    debug_assert_eq!(next.len(), r);
    for j in 0..r {
        // Horner in t over the tail xi_j .. xi_{r-1}, z.
        let mut acc = z * INV_FACTORIAL[r - j];
        for m in (j..r).rev() {
            acc = acc * t + xi[m] * INV_FACTORIAL[m - j];
        }
        next[j] = acc;
    }
}

/// The invariance function (9): `Phi(xi, z) = max_{s >= 0} p(s; xi, z)`.
///
/// With `z = gamma < 0` this is the highest future output when braking with
/// `gamma`; with `z = 0` it is `+inf` when the highest nonzero coefficient is
/// positive. It is nondecreasing in `z` and in every `xi_j`.
pub fn invariance_function(xi: &[f64], z: f64) -> f64 {
    check_degree(xi);
    match xi.len() {
        1 => {
            if z > 0.0 {
                f64::INFINITY
            } else {
                xi[0]
            }
        }
        2 => phi_r2(xi[0], xi[1], z),
        _ => polynomial_max_on_half_line(&prediction_coefficients(xi, z)),
    }
}

/// `max_{s >= 0} p(s)` for a polynomial: `+inf` when the leading coefficient is
/// positive, otherwise the largest of `p(0)` and `p` at the positive critical points.
fn polynomial_max_on_half_line(p: &Poly) -> f64 {
    let Some(degree) = p.degree() else {
        return 0.0;
    };
    if degree == 0 {
        return p.c[0];
    }
    if p.c[degree] > 0.0 {
        return f64::INFINITY;
    }
    let dp = p.derivative();
    let critical = dp.roots_in(0.0, dp.root_bound());
    critical
        .as_slice()
        .iter()
        .fold(p.c[0], |best, &s| best.max(p.eval(s)))
}

/// `max_{0 <= s <= t} p(s; xi, z)`: the highest output over one sampling interval,
/// the test of case 3 of (26).
pub fn max_over_interval(xi: &[f64], z: f64, t: f64) -> f64 {
    check_degree(xi);
    match xi.len() {
        1 => xi[0].max(xi[0] + z * t),
        2 => max_over_interval_r2(xi[0], xi[1], z, t),
        _ => {
            let p = prediction_coefficients(xi, z);
            let critical = p.derivative().roots_in(0.0, t);
            critical
                .as_slice()
                .iter()
                .fold(p.c[0].max(p.eval(t)), |best, &s| best.max(p.eval(s)))
        }
    }
}

/// `z_c1` of condition C1 (24): the largest `zeta` with `Phi(xi, zeta) <= 0`.
///
/// Equals `inf_{s>0} -r! q(s) / s^r` with `q = p(.; xi, 0)`, capped at `0` (every
/// positive `zeta` gives `Phi = +inf`). The ratio's critical points are the roots of
/// `s q'(s) - r q(s)`, of degree `r - 1`. Returns `-inf` when no `zeta` works
/// (`y > 0`, or `y = 0` with the first nonzero derivative positive).
/// Closed form for `r = 2`, `y < 0 < y'`: `y'^2 / (2 y)` (27).
pub fn z_c1(xi: &[f64]) -> f64 {
    check_degree(xi);
    let r = xi.len();
    if r == 2 {
        return z_c1_r2(xi[0], xi[1]);
    }
    let q = prediction_coefficients(xi, 0.0);
    if let Some(first) = (0..r).find(|&j| q.c[j] != 0.0) {
        if q.c[first] > 0.0 {
            return f64::NEG_INFINITY;
        }
    }
    let mut w = Poly::zero(r);
    for j in 0..r {
        w.c[j] = (j as f64 - r as f64) * q.c[j];
    }
    let ratio = |s: f64| -q.eval(s) / (s.powi(r as i32) * INV_FACTORIAL[r]);
    w.roots_in(0.0, w.root_bound())
        .as_slice()
        .iter()
        .fold(0.0_f64, |best, &s| best.min(ratio(s)))
}

/// `z_c2` of condition C2 (25): the largest `zeta` with
/// `Phi(taylor_step(xi, zeta, t), 0) <= 0`: one step of `zeta`, then zero pseudo
/// input keeps the output non-positive forever.
///
/// Equals `inf_{s>=0} -q(t+s) / D(s)` with `D(s) = ((t+s)^r - s^r) / r!`: the
/// minimum of the value at `s = 0`, the limit `-y^(r-1)/t` as `s -> inf`, and the
/// values at the roots of `q'(t+s) D(s) - q(t+s) D'(s)` (degree `2r - 3`).
/// Closed form for `r = 2` (27): `min(-y'/t, -2 (y + t y') / t^2)`.
pub fn z_c2(xi: &[f64], t: f64) -> f64 {
    check_degree(xi);
    let r = xi.len();
    match r {
        1 => return -xi[0] / t,
        2 => return z_c2_r2(xi[0], xi[1], t),
        _ => {}
    }
    // q(t + s) as a polynomial in s: the zero-input output state after t.
    let mut shifted = [0.0; MAX_RELATIVE_DEGREE];
    taylor_step(xi, 0.0, t, &mut shifted[..r]);
    let mut q = Poly::zero(r);
    for j in 0..r {
        q.c[j] = shifted[j] * INV_FACTORIAL[j];
    }
    let mut d = Poly::zero(r);
    for j in 0..r {
        d.c[j] = t.powi((r - j) as i32) * INV_FACTORIAL[r - j] * INV_FACTORIAL[j];
    }
    let (dq, dd) = (q.derivative(), d.derivative());
    let mut numerator = Poly::zero((2 * r - 1).min(CAPACITY));
    for i in 0..dq.len {
        for j in 0..d.len {
            numerator.c[i + j] += dq.c[i] * d.c[j];
        }
    }
    for i in 0..q.len {
        for j in 0..dd.len {
            numerator.c[i + j] -= q.c[i] * dd.c[j];
        }
    }
    let ratio = |s: f64| -q.eval(s) / d.eval(s);
    let at_zero = ratio(0.0);
    let at_infinity = -xi[r - 1] / t;
    let bound = numerator
        .roots_in(0.0, numerator.root_bound())
        .as_slice()
        .iter()
        .fold(at_zero.min(at_infinity), |best, &s| best.min(ratio(s)));
    settle_last_derivative(xi[r - 1], t, bound)
}

// Relative degree 2, the paper's case (SPEC 2, (27)), in scalars: the slice
// functions above call these, and the novel law calls them directly so that a
// large set of far-away constraints costs a few flops each.

/// `Phi((y, y'), z)` (9) for `r = 2`.
#[inline]
pub(crate) fn phi_r2(y: f64, dy: f64, z: f64) -> f64 {
    if z > 0.0 || (z == 0.0 && dy > 0.0) {
        f64::INFINITY
    } else if dy > 0.0 {
        y - dy * dy / (2.0 * z)
    } else {
        y
    }
}

/// The Taylor step (23) for `r = 2`, with the operations of [`taylor_step`].
#[inline]
pub(crate) fn taylor_step_r2(y: f64, dy: f64, z: f64, t: f64) -> (f64, f64) {
    ((z * 0.5 * t + dy) * t + y, z * t + dy)
}

/// [`max_over_interval`] for `r = 2`.
#[inline]
pub(crate) fn max_over_interval_r2(y: f64, dy: f64, z: f64, t: f64) -> f64 {
    let end = y + dy * t + 0.5 * z * t * t;
    let mut best = y.max(end);
    if z < 0.0 && dy > 0.0 && -dy / z < t {
        best = best.max(y - dy * dy / (2.0 * z));
    }
    best
}

/// [`z_c1`] for `r = 2`: `y'^2 / (2 y)` when `y < 0 < y'` (27).
#[inline]
pub(crate) fn z_c1_r2(y: f64, dy: f64) -> f64 {
    if dy <= 0.0 {
        if y <= 0.0 {
            0.0
        } else {
            f64::NEG_INFINITY
        }
    } else if y < 0.0 {
        dy * dy / (2.0 * y)
    } else {
        f64::NEG_INFINITY
    }
}

/// [`z_c2`] for `r = 2`: `min(-y'/t, -2 (y + t y') / t^2)` (27).
#[inline]
pub(crate) fn z_c2_r2(y: f64, dy: f64, t: f64) -> f64 {
    settle_last_derivative(dy, t, (-dy / t).min(-2.0 * (y + t * dy) / (t * t)))
}

/// Where the limit `-y^(r-1)/t` is the binding part of `z_c2`, the last derivative
/// after the step is zero in exact arithmetic; rounding may leave it at `+1e-17`,
/// which makes `Phi(., 0) = +inf`. Step `zeta` down until the last derivative of
/// the Taylor step (computed with the same operations as [`taylor_step`]) is
/// non-positive.
fn settle_last_derivative(last: f64, t: f64, mut zeta: f64) -> f64 {
    for _ in 0..8 {
        let after = zeta * t + last;
        if after <= 0.0 || !after.is_finite() {
            break;
        }
        zeta = (zeta - after / t).next_down();
    }
    zeta
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form_r2_matches_formula() {
        let xi = [-0.02, 0.4];
        let gamma = -18.0;
        assert!((invariance_function(&xi, gamma) - (-0.02 + 0.16 / 36.0)).abs() < 1e-15);
        assert_eq!(invariance_function(&[-0.02, -0.4], gamma), -0.02);
        assert_eq!(invariance_function(&[-0.02, 0.4], 0.0), f64::INFINITY);
    }

    #[test]
    fn taylor_step_of_double_integrator() {
        let mut next = [0.0; 2];
        taylor_step(&[1.0, 2.0], -3.0, 0.5, &mut next);
        assert!((next[0] - (1.0 + 1.0 - 3.0 * 0.125)).abs() < 1e-15);
        assert!((next[1] - (2.0 - 1.5)).abs() < 1e-15);
    }

    #[test]
    fn r2_bounds_match_closed_forms() {
        let (y, dy, t) = (-0.01, 0.3, 1e-3);
        assert!((z_c1(&[y, dy]) - dy * dy / (2.0 * y)).abs() < 1e-12);
        let want = (-dy / t).min(-2.0 * (y + t * dy) / (t * t));
        assert!((z_c2(&[y, dy], t) - want).abs() < 1e-9);
    }
}
