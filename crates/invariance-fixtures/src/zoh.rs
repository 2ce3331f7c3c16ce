//! The exact sampled-data simulation of linear plants under zero-order hold
//! (SPEC 7): the command is held over each sampling interval and the state is the
//! exact flow of `x' = F x + B u`, so a test that finds the output above zero
//! between the samples has found a fault of the law, not of an integrator.
//!
//! Two oracles:
//! * [`ZeroOrderHold`], any linear plant: the power series of the exponential of
//!   the augmented matrix `[[F, B], [0, 0]]`, summed to rounding;
//! * [`MechanicalPlant`], `M q'' = u`: the closed-form parabola
//!   `q(s) = q + q' s + M^-1 u s^2 / 2`, `q'(s) = q' + M^-1 u s`.
//!
//! Exact answers (checked below): for `x' = -x + u`,
//! `x(s) = e^-s x(0) + (1 - e^-s) u`; for the double integrator both oracles give
//! the same parabola.

use nalgebra::{DMatrix, DVector};

/// Points strictly inside every sampling interval where the continuous output is
/// checked (the issue asks for at least 50; SPEC 7 for at least 10).
pub const INTERIOR_POINTS: usize = 50;

/// The interior points `s_j = j T / (INTERIOR_POINTS + 1)`, `j = 1..=INTERIOR_POINTS`,
/// followed by the end of the interval `T`.
pub fn check_points(sampling_interval: f64) -> impl Iterator<Item = f64> {
    (1..=INTERIOR_POINTS + 1)
        .map(move |j| sampling_interval * j as f64 / (INTERIOR_POINTS + 1) as f64)
}

/// `sum_k c_k s^k` by Horner's rule.
pub fn horner(coefficients: &[f64], s: f64) -> f64 {
    coefficients.iter().rev().fold(0.0, |acc, c| acc * s + c)
}

/// A plant whose flow under a held command is known exactly.
pub trait HeldInputPlant {
    /// The flow over one interval.
    type Flow: IntervalFlow;

    /// The flow from state `x` under the held command `u`, accurate on
    /// `[0, horizon]`.
    fn flow(&self, x: &[f64], u: &[f64], horizon: f64) -> Self::Flow;
}

/// The exact state over one sampling interval.
pub trait IntervalFlow {
    /// The state `s` seconds into the interval.
    fn state(&self, s: f64) -> Vec<f64>;
}

/// The exact zero-order-hold flow of `x' = F x + B u` over one interval with `u`
/// constant: with the augmented matrix `A = [[F, B], [0, 0]]` and `v = (x, u)`,
/// `(x(s), u) = exp(A s) v = sum_k A^k v s^k / k!`. The terms `A^k v / k!` are
/// computed once per interval; every interior point is then a polynomial
/// evaluation. The series is summed until the terms no longer change the sum at
/// the longest time asked for, so the result is exact to rounding; for nilpotent
/// `A` (chains of integrators) it terminates by itself.
pub struct ZeroOrderHold {
    augmented: DMatrix<f64>,
    n: usize,
}

/// The terms `A^k v / k!` of one interval.
pub struct Flow {
    terms: Vec<DVector<f64>>,
    n: usize,
}

impl ZeroOrderHold {
    /// For `x' = F x + B u`.
    pub fn new(drift: &DMatrix<f64>, input: &DMatrix<f64>) -> Self {
        let n = drift.nrows();
        let m = input.ncols();
        let mut augmented = DMatrix::zeros(n + m, n + m);
        augmented.view_mut((0, 0), (n, n)).copy_from(drift);
        augmented.view_mut((0, n), (n, m)).copy_from(input);
        Self { augmented, n }
    }

    /// The flow from state `x` under the held command `u`, accurate on `[0, horizon]`.
    pub fn flow(&self, x: &[f64], u: &[f64], horizon: f64) -> Flow {
        let mut v = DVector::from_iterator(self.n + u.len(), x.iter().chain(u).copied());
        let scale = v.amax().max(f64::MIN_POSITIVE);
        let mut terms = vec![v.clone()];
        for k in 1..200_i32 {
            v = &self.augmented * v / f64::from(k);
            let size = v.amax() * horizon.powi(k);
            if size == 0.0 {
                break;
            }
            terms.push(v.clone());
            if size < 1e-20 * scale {
                break;
            }
        }
        Flow { terms, n: self.n }
    }
}

impl HeldInputPlant for ZeroOrderHold {
    type Flow = Flow;

    fn flow(&self, x: &[f64], u: &[f64], horizon: f64) -> Flow {
        ZeroOrderHold::flow(self, x, u, horizon)
    }
}

impl Flow {
    /// The state `s` seconds into the interval.
    pub fn state(&self, s: f64) -> Vec<f64> {
        let mut x = vec![0.0; self.n];
        for term in self.terms.iter().rev() {
            for (xj, tj) in x.iter_mut().zip(term.iter()) {
                *xj = *xj * s + tj;
            }
        }
        x
    }

    /// Coefficients of the output `c^T x(s) + d` as a polynomial in `s`, and the
    /// scale of its terms at `horizon` (for rounding tolerances).
    pub fn output_polynomial(&self, c: &[f64], d: f64, horizon: f64) -> (Vec<f64>, f64) {
        let mut coefficients: Vec<f64> = self
            .terms
            .iter()
            .map(|t| c.iter().zip(t.iter()).map(|(a, b)| a * b).sum())
            .collect();
        let mut scale = d.abs();
        for (k, term) in self.terms.iter().enumerate() {
            let magnitude: f64 = c.iter().zip(term.iter()).map(|(a, b)| (a * b).abs()).sum();
            scale = scale.max(magnitude * horizon.powi(k as i32));
        }
        coefficients[0] += d;
        (coefficients, scale)
    }
}

impl IntervalFlow for Flow {
    fn state(&self, s: f64) -> Vec<f64> {
        Flow::state(self, s)
    }
}

/// The mechanical plant `M q'' = u` with state `x = (q, q')`, whose flow under a
/// held command is the parabola of constant acceleration `M^-1 u`.
pub struct MechanicalPlant {
    inverse_mass: DMatrix<f64>,
}

/// The parabola of one interval: start `(q, q')` and acceleration `M^-1 u`.
pub struct MechanicalFlow {
    q: Vec<f64>,
    v: Vec<f64>,
    acceleration: Vec<f64>,
}

impl MechanicalPlant {
    /// For the inverse mass matrix `M^-1` (the caller inverts `M` once).
    pub fn new(inverse_mass: DMatrix<f64>) -> Self {
        Self { inverse_mass }
    }
}

impl HeldInputPlant for MechanicalPlant {
    type Flow = MechanicalFlow;

    fn flow(&self, x: &[f64], u: &[f64], _horizon: f64) -> MechanicalFlow {
        let p = self.inverse_mass.nrows();
        let acceleration = (0..p)
            .map(|i| (0..u.len()).map(|j| self.inverse_mass[(i, j)] * u[j]).sum())
            .collect();
        MechanicalFlow {
            q: x[..p].to_vec(),
            v: x[p..2 * p].to_vec(),
            acceleration,
        }
    }
}

impl MechanicalFlow {
    /// The held acceleration `M^-1 u`.
    pub fn acceleration(&self) -> &[f64] {
        &self.acceleration
    }

    /// The positions at the start of the interval.
    pub fn positions(&self) -> &[f64] {
        &self.q
    }

    /// The velocities at the start of the interval.
    pub fn velocities(&self) -> &[f64] {
        &self.v
    }

    /// The plane `n^T q(s) + c` as the coefficients of `c0 + c1 s + c2 s^2`, and the
    /// scale of its terms at `horizon` (for rounding tolerances):
    /// `|c| + sum |n_j q_j| + horizon sum |n_j q'_j| + horizon^2 / 2 sum |n_j a_j|`.
    pub fn plane_polynomial(&self, normal: &[f64], offset: f64, horizon: f64) -> ([f64; 3], f64) {
        let dot = |w: &[f64]| -> f64 { normal.iter().zip(w).map(|(n, x)| n * x).sum() };
        let abs_dot = |w: &[f64]| -> f64 { normal.iter().zip(w).map(|(n, x)| (n * x).abs()).sum() };
        let c0 = dot(&self.q) + offset;
        let c1 = dot(&self.v);
        let c2 = 0.5 * dot(&self.acceleration);
        let scale = offset.abs()
            + abs_dot(&self.q)
            + horizon * abs_dot(&self.v)
            + 0.5 * horizon * horizon * abs_dot(&self.acceleration);
        ([c0, c1, c2], scale)
    }
}

impl IntervalFlow for MechanicalFlow {
    fn state(&self, s: f64) -> Vec<f64> {
        let q = self
            .q
            .iter()
            .zip(&self.v)
            .zip(&self.acceleration)
            .map(|((q, v), a)| q + (v * s + 0.5 * a * s * s));
        let v = self
            .v
            .iter()
            .zip(&self.acceleration)
            .map(|(v, a)| v + a * s);
        q.chain(v).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_order_lag_matches_its_closed_form() {
        // x' = -x + u: x(s) = e^-s x0 + (1 - e^-s) u.
        let zoh = ZeroOrderHold::new(
            &DMatrix::from_element(1, 1, -1.0),
            &DMatrix::from_element(1, 1, 1.0),
        );
        let (x0, u, t) = (0.7, -2.5, 0.3);
        let flow = zoh.flow(&[x0], &[u], t);
        for s in std::iter::once(0.0).chain(check_points(t)) {
            let exact = (-s).exp() * x0 + (1.0 - (-s).exp()) * u;
            let got = flow.state(s)[0];
            assert!(
                (got - exact).abs() <= 4.0 * f64::EPSILON,
                "s {s}: {got} vs {exact}"
            );
        }
        // The output polynomial is the same series: y = 2 x - 1.
        let (output, scale) = flow.output_polynomial(&[2.0], -1.0, t);
        let exact = 2.0 * ((-t).exp() * x0 + (1.0 - (-t).exp()) * u) - 1.0;
        assert!((horner(&output, t) - exact).abs() <= 8.0 * f64::EPSILON * scale);
    }

    #[test]
    fn both_oracles_give_the_parabola_of_the_double_integrator() {
        // M q'' = u with M = diag(15, 3): F = [[0, I], [0, 0]], B = [0; M^-1].
        let inverse_mass = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0 / 15.0, 1.0 / 3.0]));
        let mut drift = DMatrix::zeros(4, 4);
        drift.view_mut((0, 2), (2, 2)).fill_with_identity();
        let mut input = DMatrix::zeros(4, 2);
        input.view_mut((2, 0), (2, 2)).copy_from(&inverse_mass);
        let zoh = ZeroOrderHold::new(&drift, &input);
        let mechanical = MechanicalPlant::new(inverse_mass);
        let (x, u, t) = ([0.6, -0.2, 0.3, 1.5], [100.0, -6.0], 1e-2);
        let series = HeldInputPlant::flow(&zoh, &x, &u, t);
        let parabola = mechanical.flow(&x, &u, t);
        assert_eq!(parabola.acceleration(), &[100.0 / 15.0, -2.0]);
        for s in check_points(t) {
            let exact = [
                0.6 + 0.3 * s + 0.5 * (100.0 / 15.0) * s * s,
                -0.2 + 1.5 * s - s * s,
                0.3 + (100.0 / 15.0) * s,
                1.5 - 2.0 * s,
            ];
            for (k, e) in exact.iter().enumerate() {
                assert!((series.state(s)[k] - e).abs() <= 1e-15, "series {k} at {s}");
                assert!(
                    (IntervalFlow::state(&parabola, s)[k] - e).abs() <= 1e-15,
                    "parabola {k} at {s}"
                );
            }
        }
        // The plane 0.86 q1 + q2 - 1 through both.
        let (plane, _) = parabola.plane_polynomial(&[0.86, 1.0], -1.0, t);
        let (output, _) = series.output_polynomial(&[0.86, 1.0, 0.0, 0.0], -1.0, t);
        for s in check_points(t) {
            assert!((horner(&plane, s) - horner(&output, s)).abs() <= 1e-15);
        }
    }

    #[test]
    fn check_points_are_interior_then_the_end() {
        let points: Vec<f64> = check_points(2.0).collect();
        assert_eq!(points.len(), INTERIOR_POINTS + 1);
        assert!(points[..INTERIOR_POINTS]
            .iter()
            .all(|&s| s > 0.0 && s < 2.0));
        assert_eq!(points[INTERIOR_POINTS], 2.0);
    }
}
