//! A control barrier function quadratic program (CBF-QP) filter: the optimisation
//! based baseline that users would pick instead of invariance control, on the same
//! problem description ([`ConstraintOutputs`], SPEC 1).
//!
//! ## The barrier condition
//!
//! For constraint `i` of relative degree `r` the exponential barrier condition
//! bounds the pseudo input `z_i = a_i^T u + b_i` (8) by
//! `beta_i(x) = -sum_{j<r} k_ij xi_i[j]`, the gains being those of
//! `(s + lambda_i)^r` (module [`crate::barrier`], with the derivation and sources).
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
//! solver in the law and only updates `q`, `A` and `b` between calls (presolve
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
//! target `beta_i`; the command source is [`CommandSource::QuadraticProgram`]. Without an
//! active constraint the unconstrained minimiser `u_no` is feasible, so the command
//! is set to `u_no` exactly (not to the solver's approximation of it) and the
//! source is [`CommandSource::PassThrough`], as for the other laws.
//!
//! When the program has no solution (contradictory barrier conditions, e.g. two
//! planes whose half-spaces do not meet), the command is the minimum-norm
//! least-squares correction `u_no + pinv(A_K) (beta_K - z_no,K)` over the
//! conditions `K` that `u_no` violates, through an SVD (shared with the fallback of
//! the invariance laws); the report then says [`CommandSource::LeastSquares`] and lists
//! `K` as active. Should that overflow, the call returns
//! [`Error::CommandOverflow`] with `u = u_no`: the command is never non-finite.
//! Every call allocates (the
//! solver or its problem data, and the solution).

use super::registry::{per_constraint, LawEntry, LawParameter, ParameterKind};
use super::{Case, CorrectiveLaw, Workspace};
use crate::barrier::{barrier_bound, BarrierPoles, DEFAULT_POLE};
use crate::corrective::{least_squares, CommandSource};
use crate::error::Error;
use crate::outputs::ConstraintOutputs;
use crate::qp::{project_onto_halfspaces, ReusedProjection};

/// Relative tolerance under which a barrier condition counts as tight at the QP
/// solution (the one tolerance of the projection QP, shared with corrective
/// control's fallback).
pub use crate::corrective::ACTIVE_TOLERANCE;

/// The CBF-QP filter with exponential (high-order) barrier conditions (module
/// docs): `min ||u - u_no||^2` subject to `a_i^T u + b_i <= -sum_j k_ij xi_i[j]`
/// for every constraint, with `k_ij` from the pole `-lambda_i`.
pub struct CbfQpLaw {
    poles: BarrierPoles,
    /// `Some` when one solver is reused between calls.
    reused: Option<ReusedProjection>,
}

impl Default for CbfQpLaw {
    /// One pole [`DEFAULT_POLE`] for all constraints, a new solver per call.
    fn default() -> Self {
        Self {
            poles: BarrierPoles::Uniform(DEFAULT_POLE),
            reused: None,
        }
    }
}

impl Clone for CbfQpLaw {
    /// The same parameters; a reused solver is not shared but built anew.
    fn clone(&self) -> Self {
        Self {
            poles: self.poles.clone(),
            reused: self.reused.as_ref().map(|_| ReusedProjection::default()),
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
        Ok(Self {
            poles: BarrierPoles::uniform(lambda)?,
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
        Ok(Self {
            poles: BarrierPoles::per_constraint(lambdas)?,
            reused: None,
        })
    }

    /// The same filter keeping one Clarabel solver between calls (module docs):
    /// only `q`, `A` and `b` are updated, presolve is off. The command is the same
    /// to solver tolerance.
    pub fn reusing_solver(mut self) -> Self {
        self.reused = Some(ReusedProjection::default());
        self
    }

    /// Whether one solver is kept between calls.
    pub fn reuses_solver(&self) -> bool {
        self.reused.is_some()
    }

    /// The pole location `lambda_i` of constraint `i` (the pole is at `-lambda_i`).
    /// `None` when the poles were given per constraint and `i` is out of range.
    pub fn pole(&self, i: usize) -> Option<f64> {
        self.poles.pole(i)
    }
}

impl CorrectiveLaw for CbfQpLaw {
    fn name(&self) -> &'static str {
        "cbf_qp"
    }

    fn constraint_target(
        &self,
        outputs: &ConstraintOutputs,
        i: usize,
        z: f64,
        _sampling_interval: f64,
    ) -> super::TargetQuery {
        let bound = barrier_bound(outputs.xi(i), self.pole(i).unwrap_or(DEFAULT_POLE));
        if z > bound {
            super::TargetQuery::Target(Case::Barrier, bound)
        } else {
            super::TargetQuery::NoCorrection
        }
    }

    /// # Errors
    /// As [`CorrectiveLaw::correct`], and [`Error::DimensionMismatch`] when poles
    /// were given per constraint and their number differs from `outputs.len()`.
    fn correct(
        &mut self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        sampling_interval: f64,
        workspace: &mut Workspace,
        u: &mut [f64],
    ) -> Result<(), Error> {
        workspace.begin(outputs, u_no, sampling_interval, u)?;
        self.poles.check(outputs)?;
        let l = outputs.len();
        let bounds: Vec<f64> = (0..l)
            .map(|i| barrier_bound(outputs.xi(i), self.pole(i).unwrap_or(DEFAULT_POLE)))
            .collect();
        let every_row: Vec<usize> = (0..l).collect();
        let qp = match self.reused.as_mut() {
            None => project_onto_halfspaces(outputs, u_no, &every_row, &bounds),
            Some(reused) => reused.solve(outputs, u_no, &bounds),
        };
        let source = match qp {
            Some(qp) => {
                let mut binding = false;
                for (i, &bound) in bounds.iter().enumerate() {
                    let rhs = bound - outputs.b(i);
                    let residual = outputs.pseudo_input(i, &qp.x) - bound;
                    let tight = residual >= -ACTIVE_TOLERANCE * (1.0 + rhs.abs());
                    if qp.z[i] > qp.s[i] || tight {
                        let z = outputs.pseudo_input(i, u_no);
                        binding |= workspace.activate(outputs, i, Case::Barrier, bound, z, u_no);
                    }
                }
                if binding {
                    workspace.polish(outputs, u_no, &every_row, &bounds, &qp, u)?;
                    CommandSource::QuadraticProgram
                } else {
                    CommandSource::PassThrough
                }
            }
            None => {
                for (i, &bound) in bounds.iter().enumerate() {
                    let z = outputs.pseudo_input(i, u_no);
                    if z > bound {
                        workspace.activate(outputs, i, Case::Barrier, bound, z, u_no);
                    }
                }
                let report = workspace.report();
                if !report.active().is_empty() {
                    least_squares(outputs, u_no, report.active(), report.targets(), u);
                }
                CommandSource::LeastSquares
            }
        };
        if !u.iter().all(|v| v.is_finite()) {
            u.copy_from_slice(u_no);
            return Err(Error::CommandOverflow {
                active: workspace.report().active().len(),
            });
        }
        workspace.set_command_source(source);
        if !workspace.report().active().is_empty() {
            workspace.report.rounds = 1;
        }
        workspace.finish(outputs, u);
        Ok(())
    }
}

/// The registry's entry ([`super::registry::LAWS`]).
pub(crate) const ENTRY: LawEntry = LawEntry::new(
    "cbf_qp",
    "control barrier function QP baseline: a_i u + b_i <= -sum_j k_j y_i^(j), gains of (s + lambda)^r",
    &[
        LawParameter {
            name: "lambda",
            kind: ParameterKind::PerConstraint,
            required: false,
            doc: "pole -lambda of every barrier condition, rad/s, > 0, default 20 (DEFAULT_POLE); keep lambda T_A well below 1",
        },
        LawParameter {
            name: "reuse_solver",
            kind: ParameterKind::Flag,
            required: false,
            doc: "keep one QP solver between samples, default false",
        },
    ],
    |arguments| {
        let law = match arguments.numbers("lambda") {
            None => CbfQpLaw::default(),
            Some(poles) => per_constraint(poles, CbfQpLaw::new, CbfQpLaw::with_poles)?,
        };
        Ok(Box::new(if arguments.flag("reuse_solver") {
            law.reusing_solver()
        } else {
            law
        }))
    },
);

#[cfg(test)]
mod tests {
    use super::*;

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
