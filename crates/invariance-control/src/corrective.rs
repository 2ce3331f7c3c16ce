//! Corrective control (17) and its fallbacks: the QP (16) in inequality form, and
//! where its targets contradict each other the least-shortfall command.
//!
//! Given an active set `K` and target pseudo inputs `z_c,K`,
//! `u = u_no + A_K^+ (z_c,K - z_no,K)` gives every active constraint exactly its
//! target when `A_K` has full row rank (Assumptions 5 and 7). `A_K^+ = Q R^-T` comes
//! from the QR factorisation of the active rows in the dense solver's buffers
//! ([`crate::dense_qp`]), so its accuracy is governed by the conditioning of the
//! rows and not of their Gram matrix `A_K A_K^T` (whose condition number is the
//! square: the normal equations lost the targets of long chains, whose rows
//! `e_j^T M^-1` are as ill-conditioned as `M`). A row whose component orthogonal
//! to the rows before it is below `sqrt(RANK_TOLERANCE)` of its norm is (nearly) a
//! combination of them (Assumption 7 fails). Then, or with more active
//! constraints than inputs, the command solves `min ||u - u_no||^2 s.t.
//! A_K u + b_K <= z_c,K` with the dense QP (SPEC 4.1). Where no command meets every
//! target, it is the least-shortfall command of SPEC 10.2 without a box: the
//! active constraints still inside their invariant sets (`Phi_i(gamma_i) <= 0`)
//! keep their targets as constraints, and the others, outside, miss theirs by the
//! least total missing force (all of them when even those inside contradict each
//! other); [`crate::Report::shortfall`] says by how much. Nothing allocates after
//! construction.
//!
//! ## The targets are checked, every sample
//!
//! With a nominal command much larger than the correction, `z_c - z_no` rounds to
//! `-z_no` and `u_no + A^+ (z_c - z_no)` loses the correction to cancellation (a
//! nominal `1e18` on a unit row with target `-10` gives `u = 0`). So after (17)
//! the residuals `r_i = a_i^T u + b_i - z_c,i` of the active rows are evaluated with
//! a compensated dot product (exact to about one rounding of the result); where
//! one exceeds its share of the tolerance, one step of iterative refinement
//! `u += A_K^+ (-r_K)` follows, and a residual still beyond [`TARGET_TOLERANCE`]
//! `(|gamma_i| + |z_c,i| + |b_i|)` is an [`Error::TargetNotMet`] that names the
//! cause. The tolerance is relative to the constraint's own values: `|gamma_i|` is
//! the unit of its pseudo input, so the same problem in other units takes the same
//! decisions. The QP's command is checked the same way on the safe side only
//! (`r_i <= tolerance`), since its rows are inequalities.

pub use crate::dense_qp::{RANK_TOLERANCE, TARGET_TOLERANCE};
pub use crate::laws::report::CommandSource;

use crate::dense_qp::{residual, residual_beyond, target_tolerance, DenseQp, QpOutcome, QpProblem};
use crate::error::Error;
use crate::invariance_function::invariance_function;
use crate::laws::report::Report;
use crate::outputs::ConstraintOutputs;

/// Whether constraint `i` is inside its invariant set at this sample,
/// `Phi_i(xi_i, gamma_i) <= 0` (7): a fallback that cannot meet every target keeps
/// these (SPEC 6a).
pub(crate) fn inside_invariant_set(outputs: &ConstraintOutputs, i: usize) -> bool {
    invariance_function(outputs.xi(i), outputs.gamma(i)) <= 0.0
}

/// Buffers for (17) and its fallbacks: the dense QP and the partition of a
/// contradictory active set, sized once for a constraint set.
#[derive(Clone, Debug)]
pub(crate) struct CorrectiveControl {
    qp: DenseQp,
    hard: Vec<usize>,
    soft: Vec<usize>,
    limits: LimitBuffers,
}

impl CorrectiveControl {
    /// Buffers for the constraint set behind `outputs`; room for a box only after
    /// [`Self::reserve_box`].
    pub(crate) fn new(outputs: &ConstraintOutputs) -> Self {
        let l = outputs.len();
        Self {
            qp: DenseQp::new(outputs.input_dim(), l, false),
            hard: Vec::with_capacity(l),
            soft: Vec::with_capacity(l),
            limits: LimitBuffers::new(l, outputs.input_dim()),
        }
    }

    /// Makes room in the dense QP for the `2 m` sides of input limits (SPEC 10):
    /// `m` active rows at most instead of `min(m, l)`.
    pub(crate) fn reserve_box(&mut self) {
        if !self.qp.has_box_room() {
            self.qp = DenseQp::new(self.qp.input_dim(), self.qp.rows(), true);
        }
    }

    /// The dense QP, for the input limits.
    pub(crate) fn qp(&mut self) -> &mut DenseQp {
        &mut self.qp
    }

    /// The buffers of the input limits.
    pub(crate) fn limit_buffers(&mut self) -> &mut LimitBuffers {
        &mut self.limits
    }

    /// Writes into `u` the command that gives each `i` in `report.active` its
    /// target `report.targets[i]`, closest to `u_no` (module docs), and records
    /// how it was obtained (and any shortfall) in `report`.
    ///
    /// # Errors
    /// [`Error::TargetNotMet`] when the command misses a target beyond
    /// [`TARGET_TOLERANCE`]; [`Error::CommandOverflow`] when no finite command was
    /// found. Either way `u` holds `u_no`.
    pub(crate) fn apply(
        &mut self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        report: &mut Report,
        u: &mut [f64],
    ) -> Result<(), Error> {
        let result = self.solve(outputs, u_no, report, u);
        if result.is_err() {
            u.copy_from_slice(u_no);
        }
        result
    }

    fn solve(
        &mut self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        report: &mut Report,
        u: &mut [f64],
    ) -> Result<(), Error> {
        u.copy_from_slice(u_no);
        let k = report.active.len();
        report.source = CommandSource::PassThrough;
        if k == 0 {
            return Ok(());
        }
        let targets = &report.targets;
        if let Some(clean) = self
            .qp
            .equality_projection(outputs, &report.active, targets, u_no, u)
        {
            if u.iter().all(|x| x.is_finite()) {
                // A point met within a thousandth of every tolerance needs no check.
                if !clean {
                    if let Some(worst) = worst_residual(outputs, &report.active, targets, u, true) {
                        return Err(target_not_met(outputs, worst, targets, u));
                    }
                }
                report.source = CommandSource::PseudoInverse;
                return Ok(());
            }
            // Overflow in (17): the QP below reports what it can.
            u.copy_from_slice(u_no);
        }
        let problem = QpProblem {
            halfspaces: outputs,
            hard: &report.active,
            soft: &[],
            bounds: targets,
            lower: &[],
            upper: &[],
            nominal: u_no,
        };
        match self.qp.solve(&problem, true, u)? {
            QpOutcome::Solved => {
                report.source = CommandSource::QuadraticProgram;
                Ok(())
            }
            QpOutcome::Inexact => {
                let worst = worst_residual(outputs, &report.active, targets, u, false);
                Err(match worst {
                    Some(i) => target_not_met(outputs, i, targets, u),
                    None => Error::CommandOverflow { active: k },
                })
            }
            QpOutcome::NotFinite => Err(Error::CommandOverflow { active: k }),
            outcome @ (QpOutcome::Infeasible | QpOutcome::IterationLimit) => {
                report.iteration_limit |= outcome == QpOutcome::IterationLimit;
                self.least_shortfall(outputs, u_no, report, u)
            }
        }
    }

    /// The least-shortfall command over the active set (module docs): the
    /// constraints inside their invariant sets as hard rows, the others soft;
    /// all soft when the hard ones contradict each other.
    fn least_shortfall(
        &mut self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        report: &mut Report,
        u: &mut [f64],
    ) -> Result<(), Error> {
        self.hard.clear();
        self.soft.clear();
        for &i in &report.active {
            if inside_invariant_set(outputs, i) {
                self.hard.push(i);
            } else {
                self.soft.push(i);
            }
        }
        let k = report.active.len();
        let mut outcome = QpOutcome::Infeasible;
        for attempt in 0..2 {
            if attempt == 1 {
                // The constraints inside their invariant sets contradict each
                // other: none of them can be kept, all are missed least.
                self.soft.append(&mut self.hard);
            }
            if self.soft.is_empty() {
                continue;
            }
            let problem = QpProblem {
                halfspaces: outputs,
                hard: &self.hard,
                soft: &self.soft,
                bounds: &report.targets,
                lower: &[],
                upper: &[],
                nominal: u_no,
            };
            outcome = self.qp.solve(&problem, false, u)?;
            if outcome != QpOutcome::Infeasible {
                break;
            }
        }
        match outcome {
            QpOutcome::NotFinite => return Err(Error::CommandOverflow { active: k }),
            QpOutcome::IterationLimit => report.iteration_limit = true,
            QpOutcome::Infeasible => {
                // Soft rows alone are never infeasible but for a zero row, which
                // (17) would not have accepted: the nominal command stands.
                u.copy_from_slice(u_no);
            }
            QpOutcome::Solved | QpOutcome::Inexact => {}
        }
        if !u.iter().all(|x| x.is_finite()) {
            return Err(Error::CommandOverflow { active: k });
        }
        let missed = record_shortfall(
            outputs,
            &report.active,
            &report.targets,
            u,
            &mut report.shortfall,
        );
        report.source = if missed {
            CommandSource::LeastShortfall
        } else {
            CommandSource::QuadraticProgram
        };
        Ok(())
    }
}

/// Writes `shortfall[i] = a_i^T u + b_i - bound_i` for every row of `rows` that
/// misses its bound beyond its tolerance (zero otherwise); true when one does.
pub(crate) fn record_shortfall(
    outputs: &ConstraintOutputs,
    rows: &[usize],
    bounds: &[f64],
    u: &[f64],
    shortfall: &mut [f64],
) -> bool {
    let mut missed = false;
    for &i in rows {
        let r = residual(outputs, i, u, bounds[i]);
        let miss = r > target_tolerance(outputs, i, bounds[i], u);
        shortfall[i] = if miss { r } else { 0.0 };
        missed |= miss;
    }
    missed
}

/// The active constraint whose residual is largest relative to its tolerance, if
/// it exceeds it: in absolute value (`two_sided`, equality targets) or on the
/// unsafe side only (inequality targets). A non-finite residual counts as
/// exceeding.
pub(crate) fn worst_residual(
    outputs: &ConstraintOutputs,
    active: &[usize],
    targets: &[f64],
    u: &[f64],
    two_sided: bool,
) -> Option<usize> {
    let mut worst = None;
    let mut worst_ratio = 1.0;
    for &i in active {
        let tolerance = target_tolerance(outputs, i, targets[i], u);
        // A row the screen clears has ratio < 1 and cannot be the worst.
        let Some(r) = residual_beyond(outputs, i, u, targets[i], tolerance, two_sided) else {
            continue;
        };
        let excess = if two_sided { r.abs() } else { r };
        let ratio = excess / tolerance;
        if ratio > worst_ratio || ratio.is_nan() {
            worst = Some(i);
            worst_ratio = if ratio.is_nan() { f64::INFINITY } else { ratio };
        }
    }
    worst
}

/// Cause of a target that cannot be met: the command does not resolve the pseudo
/// input finely enough.
const BELOW_ROUNDING: &str = "the command resolves this pseudo input no finer than a \
     millionth of its values (ROUNDING_ALLOWANCE): its components, the nominal command's \
     among them, are too large beside the correction for it to be represented";

/// Cause of a target that cannot be met: the active rows are too close to
/// dependent for the command to be computed to the tolerance.
const ILL_CONDITIONED: &str = "the active rows passed the rank test but are too close to \
     dependent for the correction to be computed to this tolerance";

/// [`Error::TargetNotMet`] for constraint `i`, with the cause: a pseudo input whose
/// rounding at this command (the a-priori bound `(m + 2) eps sum_j |a_ij u_j|`)
/// exceeds [`crate::dense_qp::ROUNDING_ALLOWANCE`] of its values is not resolved
/// by the command; otherwise the rows' conditioning kept the correction from it.
pub(crate) fn target_not_met(
    outputs: &ConstraintOutputs,
    i: usize,
    targets: &[f64],
    u: &[f64],
) -> Error {
    let r = residual(outputs, i, u, targets[i]);
    let terms: f64 = outputs.a(i).iter().zip(u).map(|(a, x)| (a * x).abs()).sum();
    let rounding = (u.len() + 2) as f64 * f64::EPSILON * terms;
    let values = outputs.gamma(i).abs() + targets[i].abs() + outputs.b(i).abs();
    let cause = if rounding > crate::dense_qp::ROUNDING_ALLOWANCE * values {
        BELOW_ROUNDING
    } else {
        ILL_CONDITIONED
    };
    Error::TargetNotMet {
        constraint: i,
        target: targets[i],
        residual: r,
        tolerance: target_tolerance(outputs, i, targets[i], u),
        cause,
    }
}

/// Buffers of the input limits (SPEC 10), sized once for a constraint set: the
/// bounds of `R`, its rows, the law's command and the candidate command, and the
/// partition of a least-shortfall problem.
#[derive(Clone, Debug, Default)]
pub(crate) struct LimitBuffers {
    pub(crate) bounds: Vec<f64>,
    pub(crate) rows: Vec<usize>,
    pub(crate) in_rows: Vec<bool>,
    pub(crate) law_command: Vec<f64>,
    pub(crate) candidate: Vec<f64>,
    pub(crate) hard: Vec<usize>,
    pub(crate) soft: Vec<usize>,
}

impl LimitBuffers {
    pub(crate) fn new(constraints: usize, inputs: usize) -> Self {
        Self {
            bounds: vec![0.0; constraints],
            rows: Vec::with_capacity(constraints),
            in_rows: vec![false; constraints],
            law_command: vec![0.0; inputs],
            candidate: vec![0.0; inputs],
            hard: Vec::with_capacity(constraints),
            soft: Vec::with_capacity(constraints),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compensated_residual_survives_cancellation() {
        // a = (1, 1, 1), u = (1e18, 1, -1e18), b = 0.5, target 3: summed in order,
        // 1e18 + 1 rounds to 1e18 and the naive residual is -2.5; exactly it is
        // 1e18 + 1 - 1e18 + 0.5 - 3 = -1.5.
        let mut outputs = ConstraintOutputs::new(3, &[1], &[-1.0]).unwrap();
        let (_, a, b) = outputs.row_mut(0);
        a.copy_from_slice(&[1.0, 1.0, 1.0]);
        *b = 0.5;
        let u = [1e18, 1.0, -1e18];
        assert_eq!(outputs.pseudo_input(0, &u) - 3.0, -2.5);
        assert_eq!(residual(&outputs, 0, &u, 3.0), -1.5);
    }
}
