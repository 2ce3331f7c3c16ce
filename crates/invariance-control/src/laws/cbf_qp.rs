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
//! solved by the dense QP of the library ([`crate::dense_qp`]) in buffers sized
//! once: no call allocates after the first (or after
//! [`CorrectiveLaw::prepare`]). By default every call starts from the
//! unconstrained minimiser `u_no` (the law carries no state from sample to
//! sample); [`CbfQpLaw::reusing_solver`] starts each call from the last call's
//! active set instead (a warm start: the same command, fewer steps on a
//! trajectory). The command is held over the sampling interval; unlike the
//! chattering-reduction law (SPEC 4, Proposition 2) the condition is imposed at
//! the samples only, so the continuous output may exceed zero between them. On a
//! double integrator under zero-order hold at `T_A = 1 ms` (tests/cbf_qp.rs) no
//! crossing was measured for `lambda T_A <= 0.5`, and crossings of 4 um to 1.4 mm
//! for `lambda T_A` from 1 to 3: keep `lambda T_A` well below 1. `T_A` is
//! validated but otherwise unused.
//!
//! The [`Report`](super::Report) lists as active the constraints whose condition
//! binds at the solution (the dense QP's active rows and the rows tight there
//! within their target tolerance, duplicates of an active row among them), with case
//! [`Case::Barrier`] (the command sits on the boundary of that constraint's
//! barrier half-space) and target `beta_i`; the command source is
//! [`CommandSource::BarrierQuadraticProgram`] (the law's normal path, not a
//! fallback: [`CommandSource::is_fallback`] is false). Without an active constraint the
//! unconstrained minimiser `u_no` is feasible and is the command, exactly; the
//! source is [`CommandSource::PassThrough`], as for the other laws. A condition
//! that `u_no` violates on a row that is zero or nearly so is left out of the
//! program and reported unenforced (as the invariance laws do, SPEC 6a).
//!
//! When the program has no solution (contradictory barrier conditions, e.g. two
//! planes whose half-spaces do not meet), the command is the least-shortfall
//! command of SPEC 10.2 over all conditions: those of constraints inside their
//! invariant sets kept, the others missed by the least total missing force
//! ([`CommandSource::LeastShortfall`], [`crate::Report::shortfall`]); the missed
//! and the binding conditions are listed as active. Should the data overflow,
//! the call returns [`Error::CommandOverflow`] with `u = u_no`: the command is
//! never non-finite.

use super::registry::{per_constraint, LawEntry, LawParameter, ParameterKind};
use super::{correctable, Case, CorrectiveLaw, Workspace};
use crate::barrier::BarrierPoles;
use crate::corrective::CommandSource;
use crate::corrective::{inside_invariant_set, record_shortfall, target_not_met, worst_residual};
use crate::dense_qp::{residual_beyond, target_tolerance, DenseQp, QpOutcome, QpProblem};
use crate::error::Error;
use crate::outputs::ConstraintOutputs;

/// Buffers sized for one constraint set.
#[derive(Clone, Debug)]
struct Buffers {
    qp: DenseQp,
    bounds: Vec<f64>,
    rows: Vec<usize>,
    hard: Vec<usize>,
    soft: Vec<usize>,
}

impl Buffers {
    fn new(l: usize, m: usize) -> Self {
        Self {
            qp: DenseQp::new(m, l, false),
            bounds: vec![0.0; l],
            rows: Vec::with_capacity(l),
            hard: Vec::with_capacity(l),
            soft: Vec::with_capacity(l),
        }
    }

    fn fits(&self, l: usize, m: usize) -> bool {
        self.bounds.len() == l && self.qp.input_dim() == m
    }
}

/// The CBF-QP filter with exponential (high-order) barrier conditions (module
/// docs): `min ||u - u_no||^2` subject to `a_i^T u + b_i <= -sum_j k_ij xi_i[j]`
/// for every constraint, with `k_ij` from the pole `-lambda_i`.
#[derive(Clone, Debug)]
pub struct CbfQpLaw {
    poles: BarrierPoles,
    warm_start: bool,
    buffers: Option<Buffers>,
}

impl Default for CbfQpLaw {
    /// One pole [`crate::DEFAULT_POLE`] for all constraints, each call from `u_no`.
    fn default() -> Self {
        Self {
            poles: BarrierPoles::default_uniform(),
            warm_start: false,
            buffers: None,
        }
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
            ..Self::default()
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
            ..Self::default()
        })
    }

    /// The same filter starting every call from the last call's active set (a
    /// warm start of the dense QP, module docs). The command is the same.
    pub fn reusing_solver(mut self) -> Self {
        self.warm_start = true;
        self
    }

    /// Whether each call starts from the last call's active set.
    pub fn reuses_solver(&self) -> bool {
        self.warm_start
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

    fn prepare(&mut self, outputs: &ConstraintOutputs) {
        self.buffers = Some(Buffers::new(outputs.len(), outputs.input_dim()));
    }

    fn constraint_target(
        &self,
        outputs: &ConstraintOutputs,
        i: usize,
        z: f64,
        _sampling_interval: f64,
    ) -> super::TargetQuery {
        let bound = self.poles.bound(i, outputs.xi(i));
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
        let (l, m) = (outputs.len(), outputs.input_dim());
        let mut buffers = match self.buffers.take() {
            Some(buffers) if buffers.fits(l, m) => buffers,
            _ => Buffers::new(l, m),
        };
        let result = self.run(outputs, u_no, workspace, &mut buffers, u);
        self.buffers = Some(buffers);
        if result.is_err() {
            u.copy_from_slice(u_no);
        }
        result
    }
}

impl CbfQpLaw {
    fn run(
        &self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        workspace: &mut Workspace,
        b: &mut Buffers,
        u: &mut [f64],
    ) -> Result<(), Error> {
        let l = outputs.len();
        b.rows.clear();
        for i in 0..l {
            let bound = self.poles.bound(i, outputs.xi(i));
            b.bounds[i] = bound;
            let z = outputs.pseudo_input(i, u_no);
            if z > bound && !correctable(outputs, i, bound, z, u_no) {
                // A (nearly) zero row whose condition u_no violates: unenforced.
                workspace.activate(outputs, i, Case::Barrier, bound, z, u_no);
            } else {
                b.rows.push(i);
            }
        }
        let problem = QpProblem {
            halfspaces: outputs,
            hard: &b.rows,
            soft: &[],
            bounds: &b.bounds,
            lower: &[],
            upper: &[],
            nominal: u_no,
        };
        let overflow = |workspace: &Workspace| Error::CommandOverflow {
            active: workspace.report().active().len(),
        };
        let source = match b.qp.solve(&problem, self.warm_start, u)? {
            QpOutcome::Solved => {
                // Binding: active in the QP, or tight at its solution (a duplicate
                // of an active row is as binding as the row itself).
                for &i in &b.rows {
                    let bound = b.bounds[i];
                    let tolerance = target_tolerance(outputs, i, bound, u);
                    let tight = b.qp.is_active_row(i)
                        || residual_beyond(outputs, i, u, bound, tolerance, true)
                            .is_none_or(|r| r.abs() <= tolerance);
                    if tight {
                        let z = outputs.pseudo_input(i, u_no);
                        workspace.activate(outputs, i, Case::Barrier, bound, z, u_no);
                    }
                }
                if workspace.report().active().is_empty() {
                    u.copy_from_slice(u_no);
                    CommandSource::PassThrough
                } else {
                    CommandSource::BarrierQuadraticProgram
                }
            }
            QpOutcome::Inexact => {
                return Err(
                    match worst_residual(outputs, &b.rows, &b.bounds, u, false) {
                        Some(i) => target_not_met(outputs, i, &b.bounds, u),
                        None => overflow(workspace),
                    },
                );
            }
            QpOutcome::NotFinite => return Err(overflow(workspace)),
            outcome @ (QpOutcome::Infeasible | QpOutcome::IterationLimit) => {
                workspace.report.iteration_limit |= outcome == QpOutcome::IterationLimit;
                self.least_shortfall(outputs, u_no, workspace, b, u)?
            }
        };
        if !u.iter().all(|v| v.is_finite()) {
            u.copy_from_slice(u_no);
            return Err(overflow(workspace));
        }
        workspace.set_command_source(source);
        if !workspace.report().active().is_empty() {
            workspace.report.rounds = 1;
        }
        workspace.finish(outputs, u);
        Ok(())
    }

    /// The least-shortfall command over every condition (module docs).
    fn least_shortfall(
        &self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        workspace: &mut Workspace,
        b: &mut Buffers,
        u: &mut [f64],
    ) -> Result<CommandSource, Error> {
        b.hard.clear();
        b.soft.clear();
        for &i in &b.rows {
            if inside_invariant_set(outputs, i) {
                b.hard.push(i);
            } else {
                b.soft.push(i);
            }
        }
        let mut outcome = QpOutcome::Infeasible;
        for attempt in 0..2 {
            if attempt == 1 {
                b.soft.append(&mut b.hard);
            }
            if b.soft.is_empty() {
                continue;
            }
            let problem = QpProblem {
                halfspaces: outputs,
                hard: &b.hard,
                soft: &b.soft,
                bounds: &b.bounds,
                lower: &[],
                upper: &[],
                nominal: u_no,
            };
            outcome = b.qp.solve(&problem, false, u)?;
            if outcome != QpOutcome::Infeasible {
                break;
            }
        }
        match outcome {
            QpOutcome::NotFinite | QpOutcome::Infeasible => {
                return Err(Error::CommandOverflow {
                    active: workspace.report().active().len(),
                })
            }
            QpOutcome::IterationLimit => workspace.report.iteration_limit = true,
            QpOutcome::Solved | QpOutcome::Inexact => {}
        }
        let shortfall = &mut workspace.report.shortfall;
        let missed = record_shortfall(outputs, &b.rows, &b.bounds, u, shortfall);
        for &i in &b.rows {
            if b.qp.is_active_row(i) || workspace.report.shortfall[i] > 0.0 {
                let z = outputs.pseudo_input(i, u_no);
                workspace.activate(outputs, i, Case::Barrier, b.bounds[i], z, u_no);
            }
        }
        Ok(if missed {
            CommandSource::LeastShortfall
        } else {
            CommandSource::BarrierQuadraticProgram
        })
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
        assert_eq!(CbfQpLaw::default().pole(7), Some(crate::DEFAULT_POLE));
        assert_eq!(CbfQpLaw::with_poles(&[1.0, 2.0]).unwrap().pole(2), None);
    }
}
