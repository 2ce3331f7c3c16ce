//! Real polynomials on the stack and their real roots on an interval.
//!
//! The invariance function (SPEC 2) and the bounds `z_c1`, `z_c2` of the novel law
//! (SPEC 4) are maxima and minima of polynomials or of ratios of polynomials over a
//! half line. Their extrema sit at real roots of a derivative, so everything here
//! reduces to "all real roots of a polynomial in an interval". The roots are found by
//! the derivative cascade: the roots of `p'` split the interval into pieces on which
//! `p` is monotone, and each piece holds at most one root, found by safeguarded
//! bisection. That is exact to rounding for any degree, needs no allocation, and
//! never misses a double root at a critical point.

/// The largest relative degree the library handles (SPEC 1). Bounded only so that
/// every polynomial fits a fixed-size buffer on the stack (no allocation per sample).
pub const MAX_RELATIVE_DEGREE: usize = 10;

/// Coefficient capacity: the ratio numerators of `z_c2` have degree `2r - 3`.
pub(crate) const CAPACITY: usize = 2 * MAX_RELATIVE_DEGREE + 2;

/// `1 / j!` for `j = 0..CAPACITY`.
pub(crate) const INV_FACTORIAL: [f64; CAPACITY] = {
    let mut table = [1.0; CAPACITY];
    let mut j = 1;
    while j < CAPACITY {
        table[j] = table[j - 1] / j as f64;
        j += 1;
    }
    table
};

/// A polynomial `sum_j c[j] s^j` of degree below [`CAPACITY`], stored on the stack.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Poly {
    pub(crate) c: [f64; CAPACITY],
    /// Number of coefficients in use (degree + 1, before trimming).
    pub(crate) len: usize,
}

/// Sorted real roots, stored on the stack.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Roots {
    pub(crate) values: [f64; CAPACITY],
    pub(crate) len: usize,
}

impl Roots {
    fn new() -> Self {
        Self {
            values: [0.0; CAPACITY],
            len: 0,
        }
    }

    fn push(&mut self, root: f64) {
        if self.len < CAPACITY {
            self.values[self.len] = root;
            self.len += 1;
        }
    }

    pub(crate) fn as_slice(&self) -> &[f64] {
        &self.values[..self.len]
    }
}

impl Poly {
    pub(crate) fn zero(len: usize) -> Self {
        Self {
            c: [0.0; CAPACITY],
            len: len.min(CAPACITY),
        }
    }

    /// Degree after dropping exactly-zero leading coefficients; `None` for `p = 0`.
    pub(crate) fn degree(&self) -> Option<usize> {
        (0..self.len).rev().find(|&j| self.c[j] != 0.0)
    }

    pub(crate) fn eval(&self, s: f64) -> f64 {
        self.c[..self.len]
            .iter()
            .rev()
            .fold(0.0, |acc, &cj| acc * s + cj)
    }

    pub(crate) fn derivative(&self) -> Self {
        let mut d = Self::zero(self.len.saturating_sub(1).max(1));
        for j in 1..self.len {
            d.c[j - 1] = self.c[j] * j as f64;
        }
        d
    }

    /// Cauchy's bound: every real root has `|s| < 1 + max_j |c_j / c_d|`.
    pub(crate) fn root_bound(&self) -> f64 {
        match self.degree() {
            None | Some(0) => 0.0,
            Some(d) => {
                let lead = self.c[d].abs();
                1.0 + self.c[..d]
                    .iter()
                    .fold(0.0_f64, |m, &cj| m.max(cj.abs() / lead))
            }
        }
    }

    /// All real roots in the open interval `(lo, hi)`, sorted, each once.
    pub(crate) fn roots_in(&self, lo: f64, hi: f64) -> Roots {
        let mut out = Roots::new();
        if lo >= hi || lo.is_nan() || hi.is_nan() {
            return out;
        }
        let Some(degree) = self.degree() else {
            return out;
        };
        match degree {
            0 => {}
            1 => {
                let root = -self.c[0] / self.c[1];
                if lo < root && root < hi {
                    out.push(root);
                }
            }
            2 => {
                let (a, b, c) = (self.c[2], self.c[1], self.c[0]);
                let disc = b * b - 4.0 * a * c;
                if disc >= 0.0 {
                    // Stable form: no cancellation between -b and the square root.
                    let q = -0.5 * (b + b.signum() * disc.sqrt());
                    let (mut r1, mut r2) = if q != 0.0 { (q / a, c / q) } else { (0.0, 0.0) };
                    if r1 > r2 {
                        std::mem::swap(&mut r1, &mut r2);
                    }
                    for root in [r1, r2] {
                        let root = self.polish(root);
                        if lo < root && root < hi && (out.len == 0 || out.values[0] != root) {
                            out.push(root);
                        }
                    }
                }
            }
            _ => {
                let critical = self.derivative().roots_in(lo, hi);
                let mut left = lo;
                let mut f_left = self.eval(lo);
                for k in 0..=critical.len {
                    let right = if k < critical.len {
                        critical.values[k]
                    } else {
                        hi
                    };
                    let f_right = self.eval(right);
                    if k < critical.len && f_right == 0.0 {
                        out.push(right);
                    } else if (f_left < 0.0 && f_right > 0.0) || (f_left > 0.0 && f_right < 0.0) {
                        out.push(self.bisect(left, right, f_left));
                    }
                    left = right;
                    f_left = f_right;
                }
            }
        }
        out
    }

    /// One Newton step, kept only if it reduces the residual.
    fn polish(&self, s: f64) -> f64 {
        let f = self.eval(s);
        let df = self.derivative().eval(s);
        if df != 0.0 {
            let t = s - f / df;
            if t.is_finite() && self.eval(t).abs() < f.abs() {
                return t;
            }
        }
        s
    }

    /// The root in `(a, b)` where `p` is monotone with a sign change; bisection until
    /// the bracket cannot shrink (at most ~1100 halvings in `f64`, in practice ~60-90).
    fn bisect(&self, mut a: f64, mut b: f64, f_a: f64) -> f64 {
        let a_negative = f_a < 0.0;
        for _ in 0..1100 {
            let mid = 0.5 * (a + b);
            if mid <= a || mid >= b {
                break;
            }
            let f_mid = self.eval(mid);
            if f_mid == 0.0 {
                return mid;
            }
            if (f_mid < 0.0) == a_negative {
                a = mid;
            } else {
                b = mid;
            }
        }
        0.5 * (a + b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poly(c: &[f64]) -> Poly {
        let mut p = Poly::zero(c.len());
        p.c[..c.len()].copy_from_slice(c);
        p
    }

    #[test]
    fn finds_simple_roots_of_a_product() {
        // (s - 0.5)(s - 1.5)(s - 2.5)(s + 1) expanded.
        let roots = [0.5, 1.5, 2.5, -1.0];
        let mut c = vec![1.0];
        for r in roots {
            let mut next = vec![0.0; c.len() + 1];
            for (j, cj) in c.iter().enumerate() {
                next[j + 1] += cj;
                next[j] -= r * cj;
            }
            c = next;
        }
        let found = poly(&c).roots_in(0.0, 10.0);
        assert_eq!(found.len, 3);
        for (got, want) in found.as_slice().iter().zip([0.5, 1.5, 2.5]) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
    }

    #[test]
    fn finds_a_double_root_at_a_critical_point() {
        // (s - 1)^2 (s - 3) = s^3 - 5 s^2 + 7 s - 3
        let found = poly(&[-3.0, 7.0, -5.0, 1.0]).roots_in(0.0, 5.0);
        assert_eq!(found.as_slice().len(), 2);
        assert!((found.values[0] - 1.0).abs() < 1e-7);
        assert!((found.values[1] - 3.0).abs() < 1e-12);
    }

    #[test]
    fn quadratic_without_cancellation() {
        // roots 1e-8 and 1e8
        let p = poly(&[1.0, -(1e8 + 1e-8), 1.0]);
        let found = p.roots_in(0.0, 1e9);
        assert_eq!(found.len, 2);
        assert!((found.values[0] - 1e-8).abs() < 1e-20);
        assert!((found.values[1] - 1e8).abs() < 1e-6);
    }

    #[test]
    fn root_bound_contains_roots() {
        let p = poly(&[-6.0, 11.0, -6.0, 1.0]); // roots 1, 2, 3
        assert!(p.root_bound() > 3.0);
        assert_eq!(p.roots_in(0.0, p.root_bound()).len, 3);
    }

    #[test]
    fn inverse_factorials() {
        assert_eq!(INV_FACTORIAL[0], 1.0);
        assert!((INV_FACTORIAL[5] - 1.0 / 120.0).abs() < 1e-18);
    }
}
