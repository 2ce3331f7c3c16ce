//! A control barrier function quadratic program (CBF-QP) filter: the optimisation
//! based baseline that users would pick instead of invariance control, on the same
//! problem description ([`ConstraintOutputs`], SPEC 1).
//!
//! ## The barrier condition
//!
//! For constraint `i` of relative degree `r` with output state
//! `xi_i = (y_i, y_i', ..., y_i^(r-1))` and pseudo input `z_i = a_i^T u + b_i` (8),
//! define the chain `psi_0 = y_i`, `psi_(j+1) = psi_j' + lambda_i psi_j`. With the
//! same pole `-lambda_i` at every level,
//!
//! ```text
//! psi_r = (d/dt + lambda_i)^r y_i = y_i^(r) + sum_{j<r} k_ij y_i^(j),
//! (s + lambda)^r = s^r + k_(r-1) s^(r-1) + ... + k_0,   k_j = C(r, j) lambda^(r-j)
//! ```
//!
//! and the barrier condition on the pseudo input is `psi_r <= 0`:
//!
//! ```text
//! a_i^T u + b_i <= -sum_{j<r} k_ij xi_i[j]  =: beta_i(x)
//! ```
//!
//! This is the exponential control barrier function condition (Nguyen and Sreenath,
//! "Exponential control barrier functions for enforcing high relative-degree safety
//! critical constraints", ACC 2016), equivalently the high-order CBF of Xiao and
//! Belta (CDC 2019) with linear class-K functions `alpha_j(s) = lambda s`, written
//! in this crate's sign convention (a constraint holds when `h_i <= 0`, so the
//! barrier function in the usual convention is `-h_i`). In continuous time, started
//! with every `psi_j <= 0`, the comparison lemma applied down the chain keeps
//! `y_i <= 0` for ever.
//!
//! ## The filter
//!
//! At every sample
//!
//! ```text
//! u = argmin ||u - u_no||^2   s.t.   a_i^T u + b_i <= beta_i(x)   for all i = 1..l
//! ```
//!
//! with every constraint in the program, as a CBF-QP filter is run in practice,
//! solved by Clarabel. By default with a new solver per call: what a typical user
//! writes, and the law holds no state. [`CbfQpLaw::reusing_solver`] keeps one
//! solver behind a `Mutex` and only updates `q`, `A` and `b` between calls (presolve
//! off, `A` stored dense so its pattern never changes), which saves the set-up and
//! the symbolic factorisation but not the interior-point iterations; the
//! benchmarks measure both. The command is held
//! over the sampling interval; unlike the chattering-reduction law (SPEC 4,
//! Proposition 2) the condition is imposed at the samples only, so the continuous
//! output may exceed zero between them. On a double integrator under zero-order
//! hold at `T_A = 1 ms` (tests/cbf_qp.rs) no crossing was measured for
//! `lambda T_A <= 0.5`, and crossings of 4 um to 1.4 mm for `lambda T_A` from 1 to
//! 3: keep `lambda T_A` well below 1. `T_A` is validated but otherwise unused.
//!
//! The [`Report`](super::Report) lists as active the constraints whose condition
//! binds at the solution (Clarabel's dual variable exceeds the slack, or the
//! condition is tight within [`ACTIVE_TOLERANCE`]), with case [`Case::Barrier`]
//! (the command sits on the boundary of that constraint's barrier half-space) and
//! target `beta_i`; the solution is [`Solution::QuadraticProgram`]. Without an
//! active constraint the unconstrained minimiser `u_no` is feasible, so the command
//! is set to `u_no` exactly (not to the solver's approximation of it) and the
//! solution is [`Solution::Nominal`], as for the other laws.
//!
//! When the program has no solution (contradictory barrier conditions, e.g. two
//! planes whose half-spaces do not meet), the command is the minimum-norm
//! least-squares correction `u_no + pinv(A_K) (beta_K - z_no,K)` over the
//! conditions `K` that `u_no` violates, through an SVD (shared with the fallback of
//! the invariance laws); the report then says [`Solution::LeastSquares`] and lists
//! `K` as active. Should that overflow, the call returns
//! [`Error::CommandOverflow`] with `u = u_no`: the command is never non-finite.
//! Every call allocates (the
//! solver or its problem data, and the solution).

use super::{validate_step, Case, CorrectiveLaw, Workspace};
use crate::corrective::{
    least_squares, project_onto_halfspaces, quiet_settings, Projection, Solution,
};
use crate::error::Error;
use crate::outputs::ConstraintOutputs;
use crate::polynomial::MAX_RELATIVE_DEGREE;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
};
use std::sync::{Mutex, PoisonError};

/// Default pole `lambda = 20 rad/s` of [`CbfQpLaw::default`]: a time constant of
/// 50 ms, 50 samples at the paper's `T_A = 1 ms`, and three times the natural
/// frequency `sqrt(600 / 15) = 6.3 rad/s` of the paper's impedance loop (SPEC 8),
/// so the barrier is faster than the nominal motion but far from the sampling rate.
pub const DEFAULT_POLE: f64 = 20.0;

/// Relative tolerance under which a barrier condition counts as tight at the QP
/// solution: `a_i^T u + b_i - beta_i >= -ACTIVE_TOLERANCE (1 + |beta_i - b_i|)`.
/// Clarabel's default feasibility and gap tolerances are `1e-8`.
pub const ACTIVE_TOLERANCE: f64 = 1e-7;

/// The poles of the barrier conditions.
#[derive(Clone, Debug, PartialEq)]
enum Poles {
    Uniform(f64),
    PerConstraint(Vec<f64>),
}

/// A Clarabel solver kept between calls, for problems of one size.
struct ReusedSolver {
    solver: DefaultSolver<f64>,
    constraints: usize,
    inputs: usize,
}

/// The CBF-QP filter with exponential (high-order) barrier conditions (module
/// docs): `min ||u - u_no||^2` subject to `a_i^T u + b_i <= -sum_j k_ij xi_i[j]`
/// for every constraint, with `k_ij` from the pole `-lambda_i`.
pub struct CbfQpLaw {
    poles: Poles,
    /// `Some` when one solver is reused between calls.
    reused: Option<Mutex<Option<ReusedSolver>>>,
}

impl Default for CbfQpLaw {
    /// One pole [`DEFAULT_POLE`] for all constraints, a new solver per call.
    fn default() -> Self {
        Self {
            poles: Poles::Uniform(DEFAULT_POLE),
            reused: None,
        }
    }
}

impl Clone for CbfQpLaw {
    /// The same parameters; a reused solver is not shared but built anew.
    fn clone(&self) -> Self {
        Self {
            poles: self.poles.clone(),
            reused: self.reused.as_ref().map(|_| Mutex::new(None)),
        }
    }
}

impl std::fmt::Debug for CbfQpLaw {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CbfQpLaw")
            .field("poles", &self.poles)
            .field("reuses_solver", &self.reuses_solver())
            .finish()
    }
}

impl CbfQpLaw {
    /// The filter with the pole `-lambda` for every constraint.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless `lambda > 0` and finite.
    pub fn new(lambda: f64) -> Result<Self, Error> {
        validate_pole("lambda", lambda)?;
        Ok(Self {
            poles: Poles::Uniform(lambda),
            reused: None,
        })
    }

    /// The filter with the pole `-lambdas[i]` for constraint `i`; the number of
    /// poles must match the constraint set at every call.
    ///
    /// # Errors
    /// [`Error::Empty`] without poles, [`Error::InvalidParameter`] unless every
    /// `lambda_i > 0` and finite.
    pub fn with_poles(lambdas: &[f64]) -> Result<Self, Error> {
        if lambdas.is_empty() {
            return Err(Error::Empty { what: "poles" });
        }
        for &lambda in lambdas {
            validate_pole("lambdas[i]", lambda)?;
        }
        Ok(Self {
            poles: Poles::PerConstraint(lambdas.to_vec()),
            reused: None,
        })
    }

    /// The same filter keeping one Clarabel solver between calls (module docs):
    /// only `q`, `A` and `b` are updated, presolve is off. The command is the same
    /// to solver tolerance.
    pub fn reusing_solver(mut self) -> Self {
        self.reused = Some(Mutex::new(None));
        self
    }

    /// Whether one solver is kept between calls.
    pub fn reuses_solver(&self) -> bool {
        self.reused.is_some()
    }

    /// The pole location `lambda_i` of constraint `i` (the pole is at `-lambda_i`).
    /// `None` when the poles were given per constraint and `i` is out of range.
    pub fn pole(&self, i: usize) -> Option<f64> {
        match &self.poles {
            Poles::Uniform(lambda) => Some(*lambda),
            Poles::PerConstraint(lambdas) => lambdas.get(i).copied(),
        }
    }

    fn check_poles(&self, outputs: &ConstraintOutputs) -> Result<(), Error> {
        match &self.poles {
            Poles::PerConstraint(lambdas) if lambdas.len() != outputs.len() => {
                Err(Error::DimensionMismatch {
                    what: "poles",
                    expected: outputs.len(),
                    got: lambdas.len(),
                })
            }
            _ => Ok(()),
        }
    }
}

fn validate_pole(name: &'static str, lambda: f64) -> Result<(), Error> {
    if lambda > 0.0 && lambda.is_finite() {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name,
            value: lambda,
            reason: "the pole location must be finite and > 0 (pole at -lambda)",
        })
    }
}

/// Writes into `gains` (length `r`, the relative degree) the coefficients `k_j` of
/// `(s + lambda)^r = s^r + k_(r-1) s^(r-1) + ... + k_0`, that is
/// `k_j = C(r, j) lambda^(r-j)`.
pub fn barrier_gains(lambda: f64, gains: &mut [f64]) {
    let r = gains.len();
    // Walk j downwards from r - 1: C(r, j) = C(r, j + 1) (j + 1) / (r - j), and
    // one more power of lambda per step.
    let mut binomial = 1.0;
    let mut power = 1.0;
    for j in (0..r).rev() {
        binomial = binomial * (j + 1) as f64 / (r - j) as f64;
        power *= lambda;
        gains[j] = binomial * power;
    }
}

/// The bound `beta = -sum_{j<r} k_j xi[j]` on the pseudo input that the
/// exponential barrier condition imposes, for output state `xi` (length `r`) and
/// pole `-lambda`.
pub fn barrier_bound(xi: &[f64], lambda: f64) -> f64 {
    let r = xi.len().min(MAX_RELATIVE_DEGREE);
    let mut gains = [0.0; MAX_RELATIVE_DEGREE];
    barrier_gains(lambda, &mut gains[..r]);
    -gains[..r].iter().zip(xi).map(|(k, y)| k * y).sum::<f64>()
}

impl CorrectiveLaw for CbfQpLaw {
    fn name(&self) -> &'static str {
        "cbf_qp"
    }

    /// # Errors
    /// As [`CorrectiveLaw::correct`], and [`Error::DimensionMismatch`] when poles
    /// were given per constraint and their number differs from `outputs.len()`.
    fn correct(
        &self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        sampling_interval: f64,
        workspace: &mut Workspace,
        u: &mut [f64],
    ) -> Result<(), Error> {
        validate_step(outputs, u_no, sampling_interval, workspace, u)?;
        self.check_poles(outputs)?;
        let report = &mut workspace.report;
        report.clear();
        u.copy_from_slice(u_no);
        let l = outputs.len();
        // The bounds go into the report's targets; inactive entries are overwritten
        // with the pseudo input under the final command below.
        for i in 0..l {
            let lambda = self.pole(i).unwrap_or(DEFAULT_POLE);
            report.targets[i] = barrier_bound(outputs.xi(i), lambda);
        }
        let qp = match &self.reused {
            None => {
                let every_row: Vec<usize> = (0..l).collect();
                project_onto_halfspaces(outputs, u_no, &every_row, &report.targets)
            }
            Some(cache) => solve_reused(cache, outputs, u_no, &report.targets),
        };
        match qp {
            Some(qp) => {
                u.copy_from_slice(&qp.x);
                for i in 0..l {
                    let rhs = report.targets[i] - outputs.b(i);
                    let residual = outputs.pseudo_input(i, u) - report.targets[i];
                    let tight = residual >= -ACTIVE_TOLERANCE * (1.0 + rhs.abs());
                    if qp.z[i] > qp.s[i] || tight {
                        report.active.push(i);
                    }
                }
                if report.active.is_empty() {
                    u.copy_from_slice(u_no);
                } else {
                    report.solution = Solution::QuadraticProgram;
                }
            }
            None => {
                for i in 0..l {
                    if outputs.pseudo_input(i, u_no) > report.targets[i] {
                        report.active.push(i);
                    }
                }
                if !report.active.is_empty() {
                    least_squares(outputs, u_no, &report.active, &report.targets, u);
                }
                report.solution = Solution::LeastSquares;
            }
        }
        if !u.iter().all(|v| v.is_finite()) {
            u.copy_from_slice(u_no);
            return Err(Error::CommandOverflow {
                active: report.active.len(),
            });
        }
        if !report.active.is_empty() {
            report.rounds = 1;
        }
        let super::Report {
            cases,
            targets,
            active,
            is_active,
            ..
        } = report;
        for &i in active.iter() {
            cases[i] = Case::Barrier;
            is_active[i] = true;
        }
        for i in 0..l {
            if !is_active[i] {
                targets[i] = outputs.pseudo_input(i, u);
            }
        }
        Ok(())
    }
}

/// As [`project_onto_halfspaces`] with the solver kept in `cache`: updated in place when the
/// problem has the size it was built for, built anew otherwise or when an update
/// is refused. `A` is passed dense, zeros included, so its pattern is fixed.
fn solve_reused(
    cache: &Mutex<Option<ReusedSolver>>,
    outputs: &ConstraintOutputs,
    u_no: &[f64],
    bounds: &[f64],
) -> Option<Projection> {
    // A panic elsewhere while the lock was held leaves at worst a stale solver,
    // which the update overwrites.
    let mut cache = cache.lock().unwrap_or_else(PoisonError::into_inner);
    let m = u_no.len();
    let l = outputs.len();
    let q: Vec<f64> = u_no.iter().map(|x| -x).collect();
    let dense: Vec<f64> = (0..m)
        .flat_map(|j| (0..l).map(move |i| (i, j)))
        .map(|(i, j)| outputs.a(i)[j])
        .collect();
    let b: Vec<f64> = (0..l).map(|i| bounds[i] - outputs.b(i)).collect();
    let updated = match cache.as_mut() {
        Some(c) if c.constraints == l && c.inputs == m => {
            c.solver.update_q(&q).is_ok()
                && c.solver.update_A(&dense).is_ok()
                && c.solver.update_b(&b).is_ok()
        }
        _ => false,
    };
    if !updated {
        *cache = None;
        let colptr = (0..=m).map(|j| j * l).collect();
        let rowval = (0..m).flat_map(|_| 0..l).collect();
        let a = CscMatrix::new(l, m, colptr, rowval, dense);
        let cones: [SupportedConeT<f64>; 1] = [NonnegativeConeT(l)];
        // Presolve off: Clarabel refuses data updates of a presolved problem.
        let settings = DefaultSettings {
            presolve_enable: false,
            ..quiet_settings()
        };
        let p = CscMatrix::identity(m);
        let solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).ok()?;
        *cache = Some(ReusedSolver {
            solver,
            constraints: l,
            inputs: m,
        });
    }
    let solver = &mut cache.as_mut()?.solver;
    solver.solve();
    let solution = &solver.solution;
    let solved = matches!(
        solution.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    ) && solution.x.len() == m
        && solution.z.len() == l
        && solution.s.len() == l
        && solution.x.iter().all(|x| x.is_finite());
    solved.then(|| Projection {
        x: solution.x.clone(),
        z: solution.z.clone(),
        s: solution.s.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gains_are_the_binomial_coefficients_of_the_repeated_pole() {
        let mut k = [0.0; 3];
        barrier_gains(2.0, &mut k);
        // (s + 2)^3 = s^3 + 6 s^2 + 12 s + 8
        assert_eq!(k, [8.0, 12.0, 6.0]);
        let mut k = [0.0; 1];
        barrier_gains(5.0, &mut k);
        assert_eq!(k, [5.0]);
        let mut k = [0.0; 2];
        barrier_gains(3.0, &mut k);
        // (s + 3)^2 = s^2 + 6 s + 9
        assert_eq!(k, [9.0, 6.0]);
    }

    #[test]
    fn bound_of_a_second_order_output() {
        // y = -0.1, y' = 0.5, lambda = 10: beta = -(100 (-0.1) + 20 (0.5)) = 0.
        assert!((barrier_bound(&[-0.1, 0.5], 10.0)).abs() < 1e-14);
        assert!((barrier_bound(&[-0.1, 0.0], 10.0) - 10.0).abs() < 1e-14);
    }

    #[test]
    fn poles_are_validated() {
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                CbfQpLaw::new(bad),
                Err(Error::InvalidParameter { name: "lambda", .. })
            ));
            assert!(matches!(
                CbfQpLaw::with_poles(&[1.0, bad]),
                Err(Error::InvalidParameter { .. })
            ));
        }
        assert!(matches!(
            CbfQpLaw::with_poles(&[]),
            Err(Error::Empty { what: "poles" })
        ));
        assert_eq!(CbfQpLaw::default().pole(7), Some(DEFAULT_POLE));
        assert_eq!(CbfQpLaw::with_poles(&[1.0, 2.0]).unwrap().pole(2), None);
    }
}
