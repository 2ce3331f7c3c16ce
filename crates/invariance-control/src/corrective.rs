//! Corrective control (17) and its fallback, the QP (16) in inequality form.
//!
//! Given an active set `K` and target pseudo inputs `z_c,K`,
//! `u = u_no + A_K^+ (z_c,K - z_no,K)` with `A_K^+ = A_K^T (A_K A_K^T)^-1` gives every
//! active constraint exactly its target when `A_K` has full row rank (Assumptions 5
//! and 7). The Gram matrix `A_K A_K^T` is factored by Cholesky in buffers allocated
//! once; a pivot below [`RANK_TOLERANCE`] relative to its diagonal entry means a row
//! is (nearly) a combination of the others. Then, or with more active constraints
//! than inputs, the command solves `min ||u - u_no||^2 s.t. A_K u + b_K <= z_c,K`
//! with Clarabel (SPEC 4.1). Should that fail (contradictory targets), the minimum
//! norm least-squares correction through an SVD pseudo-inverse is used. The fallback
//! paths allocate; the regular path does not.
//!
//! ## The targets are checked, every sample
//!
//! With a nominal command much larger than the correction, `z_c - z_no` rounds to
//! `-z_no` and `u_no + A^+ (z_c - z_no)` loses the correction to cancellation (a
//! nominal `1e18` on a unit row with target `-10` gives `u = 0`). So after (17)
//! the residuals `r_i = a_i^T u + b_i - z_c,i` of the active rows are evaluated with
//! a compensated dot product (exact to about one rounding of the result); if one
//! exceeds [`TARGET_TOLERANCE`] `(1 + |z_c,i| + |b_i|)`, one step of iterative
//! refinement `u += A_K^+ (-r_K)` on the same factor follows, and a residual still
//! too large is an [`Error::TargetNotMet`]: the command cannot be represented
//! precisely enough to meet the target. The QP's command is checked the same way on
//! the safe side only (`r_i <= tolerance`), since its rows are inequalities.

use crate::error::Error;
use crate::outputs::{dot, ConstraintOutputs};
use crate::qp::{project_onto_halfspaces, Projection};
use nalgebra::{Cholesky, DMatrix, DVector};

/// Smallest admissible squared Cholesky pivot of `A_K A_K^T`, relative to its diagonal
/// entry: `sin^2` of the angle between an active row and the span of the rows before
/// it. Below it the rows count as linearly dependent (Assumption 7 fails).
pub const RANK_TOLERANCE: f64 = 1e-10;

/// Relative tolerance on the pseudo input an active constraint gets: the command of
/// a step must give `|a_i^T u + b_i - z_c,i| <= TARGET_TOLERANCE (1 + |z_c,i| + |b_i|)`
/// for every `i` in `K`, or the step fails with [`Error::TargetNotMet`]. Corrective
/// control (17) meets it by about seven orders on ordinary data.
pub const TARGET_TOLERANCE: f64 = 1e-9;

/// The same tolerance for a command that only the interior-point QP could give
/// (its rows dependent, or more of them than inputs, and the exact projection onto
/// its binding rows not feasible): one-sided, `a_i^T u + b_i - z_c,i <=
/// QP_TARGET_TOLERANCE (1 + |z_c,i| + |b_i|)`. Clarabel's default feasibility
/// tolerance is `1e-8` relative to the norms of its data, which include the
/// command: on the property tests' corner problems it left residuals up to `7e-6`
/// on targets of order one.
pub const QP_TARGET_TOLERANCE: f64 = 1e-4;

/// Relative tolerance under which a row counts as tight at a QP solution:
/// `a_i^T u + b_i - bound_i >= -ACTIVE_TOLERANCE (1 + |bound_i - b_i|)`.
/// Clarabel's default feasibility and gap tolerances are `1e-8`.
pub const ACTIVE_TOLERANCE: f64 = 1e-7;

/// How the corrective command of a sample was obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum CommandSource {
    /// No active constraint: the nominal command passed through.
    #[default]
    PassThrough,
    /// Corrective control (17) through the pseudo-inverse of `A_K`.
    PseudoInverse,
    /// Assumption 5 or 7 failed: the QP (16) in inequality form, solved by Clarabel.
    QuadraticProgram,
    /// The QP failed too (contradictory targets): minimum-norm least-squares
    /// correction `u_no + pinv(A_K) (z_c,K - z_no,K)` through an SVD. The targets
    /// are not met: the guarantee does not hold at this sample.
    LeastSquares,
    /// Input limits ([`crate::InputLimits`]): no constraint needed a correction but
    /// the command was outside the box, and clipping it to the box changed no
    /// constraint's pseudo input for the worse (SPEC 10).
    Clipped,
    /// Input limits: the law's command was outside the box; the QP (16) with the
    /// box added gave the command, every target met (SPEC 10).
    BoundedQuadraticProgram,
    /// Input limits: no command in the box meets every target; the slack QP gave
    /// the command that misses them least, [`crate::Report::shortfall`] says by
    /// how much per constraint. The guarantee does not hold at this sample
    /// (SPEC 10).
    TargetsMissed,
    /// A law that post-processes another law's command replaced it
    /// ([`crate::Workspace::override_command`]); [`crate::Report::shortfall`] says
    /// which constraint's bound the new command breaks.
    Overridden,
}

impl CommandSource {
    /// True when Assumption 5 or 7 failed and the fallback computed the command.
    pub fn is_fallback(self) -> bool {
        matches!(
            self,
            CommandSource::QuadraticProgram | CommandSource::LeastSquares
        )
    }

    /// True when input limits changed the law's command (SPEC 10).
    pub fn is_limited(self) -> bool {
        matches!(
            self,
            CommandSource::Clipped
                | CommandSource::BoundedQuadraticProgram
                | CommandSource::TargetsMissed
        )
    }

    /// Short label for logs and CSV files: `nominal`, `pinv`, `qp`, `lsq`, `clip`,
    /// `qp_box`, `missed`, `override`.
    pub fn label(self) -> &'static str {
        match self {
            CommandSource::PassThrough => "nominal",
            CommandSource::PseudoInverse => "pinv",
            CommandSource::QuadraticProgram => "qp",
            CommandSource::LeastSquares => "lsq",
            CommandSource::Clipped => "clip",
            CommandSource::BoundedQuadraticProgram => "qp_box",
            CommandSource::TargetsMissed => "missed",
            CommandSource::Overridden => "override",
        }
    }
}

/// Buffers for (17), one Gram matrix and right-hand side per active-set size `1..=m`.
#[derive(Clone, Debug)]
pub(crate) struct CorrectiveControl {
    gram: Vec<DMatrix<f64>>,
    rhs: Vec<DVector<f64>>,
    diagonal: Vec<f64>,
}

impl CorrectiveControl {
    pub(crate) fn new(input_dim: usize) -> Self {
        Self {
            gram: (1..=input_dim).map(|k| DMatrix::zeros(k, k)).collect(),
            rhs: (1..=input_dim).map(DVector::zeros).collect(),
            diagonal: vec![0.0; input_dim],
        }
    }

    /// Writes into `u` the command that gives each `i` in `active` its target
    /// `targets[i]`, closest to `u_no` (module docs).
    ///
    /// # Errors
    /// [`Error::TargetNotMet`] when the command misses a target beyond
    /// [`TARGET_TOLERANCE`]; [`Error::CommandOverflow`] when no finite command was
    /// found. Either way `u` holds `u_no`.
    pub(crate) fn apply(
        &mut self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        active: &[usize],
        targets: &[f64],
        u: &mut [f64],
    ) -> Result<CommandSource, Error> {
        let result = self.solve(outputs, u_no, active, targets, u);
        if result.is_err() {
            u.copy_from_slice(u_no);
        }
        result
    }

    fn solve(
        &mut self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        active: &[usize],
        targets: &[f64],
        u: &mut [f64],
    ) -> Result<CommandSource, Error> {
        u.copy_from_slice(u_no);
        let k = active.len();
        if k == 0 {
            return Ok(CommandSource::PassThrough);
        }
        if k <= self.gram.len() && self.factor(outputs, active) {
            self.correct_from_nominal(outputs, u_no, active, targets, u);
            if u.iter().all(|x| x.is_finite()) {
                if worst_residual(outputs, active, targets, u, true, TARGET_TOLERANCE).is_some() {
                    // One step of iterative refinement on the same factor.
                    for (p, &i) in active.iter().enumerate() {
                        self.rhs[k - 1][p] = -residual(outputs, i, u, targets[i]);
                    }
                    self.correct_along_rows(outputs, active, u);
                    if let Some(worst) =
                        worst_residual(outputs, active, targets, u, true, TARGET_TOLERANCE)
                    {
                        return Err(target_not_met(outputs, worst, targets, u, TARGET_TOLERANCE));
                    }
                }
                check_finite(u, k)?;
                return Ok(CommandSource::PseudoInverse);
            }
            // Overflow in (17): the fallbacks below report what they can.
            u.copy_from_slice(u_no);
        }
        if let Some(projection) = project_onto_halfspaces(outputs, u_no, active, targets) {
            self.polish(outputs, u_no, active, targets, &projection, u)?;
            return Ok(CommandSource::QuadraticProgram);
        }
        least_squares(outputs, u_no, active, targets, u);
        check_finite(u, k)?;
        Ok(CommandSource::LeastSquares)
    }

    /// The command from a solution of the projection QP over `rows` (bounds
    /// `targets`, indexed by constraint), made exact where possible: the QP's point
    /// is accurate to Clarabel's tolerance relative to the size of its data, so the
    /// binding rows (dual above slack, or tight within [`ACTIVE_TOLERANCE`]) are
    /// taken, a linearly independent subset of at most `m` of them chosen greedily
    /// by the rank test, and corrective control (17) on that subset gives the
    /// projection onto their intersection. It is kept when every row then holds
    /// within [`TARGET_TOLERANCE`]; otherwise the QP's point is kept when every row
    /// holds within [`QP_TARGET_TOLERANCE`]; otherwise [`Error::TargetNotMet`], with
    /// `u = u_no`.
    pub(crate) fn polish(
        &mut self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        rows: &[usize],
        targets: &[f64],
        qp: &Projection,
        u: &mut [f64],
    ) -> Result<(), Error> {
        let mut subset: Vec<usize> = Vec::with_capacity(self.gram.len());
        for (p, &i) in rows.iter().enumerate() {
            let rhs = targets[i] - outputs.b(i);
            let tight = outputs.pseudo_input(i, &qp.x) - targets[i]
                >= -ACTIVE_TOLERANCE * (1.0 + rhs.abs());
            if !(qp.z[p] > qp.s[p] || tight) || subset.len() == self.gram.len() {
                continue;
            }
            subset.push(i);
            if !self.factor(outputs, &subset) {
                subset.pop();
            }
        }
        // The factor of every size is kept in its own buffer, so the one of the
        // final subset is still there after a larger candidate failed.
        if !subset.is_empty() {
            self.correct_from_nominal(outputs, u_no, &subset, targets, u);
            let exact = u.iter().all(|x| x.is_finite())
                && worst_residual(outputs, rows, targets, u, false, TARGET_TOLERANCE).is_none();
            if exact {
                return Ok(());
            }
        }
        u.copy_from_slice(&qp.x);
        match worst_residual(outputs, rows, targets, u, false, QP_TARGET_TOLERANCE) {
            None => Ok(()),
            Some(worst) => {
                let error = target_not_met(outputs, worst, targets, u, QP_TARGET_TOLERANCE);
                u.copy_from_slice(u_no);
                Err(error)
            }
        }
    }

    /// Builds and factors `A_K A_K^T` in the buffer of size `|K|`; false when a
    /// pivot fails the rank test (Assumption 7) or is not finite.
    fn factor(&mut self, outputs: &ConstraintOutputs, active: &[usize]) -> bool {
        let k = active.len();
        let mut gram = std::mem::replace(&mut self.gram[k - 1], DMatrix::zeros(0, 0));
        for (p, &i) in active.iter().enumerate() {
            for (q, &j) in active.iter().enumerate().take(p + 1) {
                let g = dot(outputs.a(i), outputs.a(j));
                gram[(p, q)] = g;
                gram[(q, p)] = g;
            }
            self.diagonal[p] = gram[(p, p)];
        }
        // A non-positive or NaN pivot cannot panic here: it only fails the rank test.
        let factor = Cholesky::new_unchecked(gram).unpack_dirty();
        let full_rank = (0..k).all(|p| {
            let pivot = factor[(p, p)];
            pivot.is_finite()
                && self.diagonal[p] > 0.0
                && pivot * pivot > RANK_TOLERANCE * self.diagonal[p]
        });
        self.gram[k - 1] = factor;
        full_rank
    }

    /// Corrective control (17) from the nominal command, `u = u_no + A_K^+ (z_c,K -
    /// z_no,K)` over `rows`, with the factor [`Self::factor`] left for them.
    fn correct_from_nominal(
        &mut self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        rows: &[usize],
        targets: &[f64],
        u: &mut [f64],
    ) {
        let rhs = &mut self.rhs[rows.len() - 1];
        for (p, &i) in rows.iter().enumerate() {
            rhs[p] = targets[i] - outputs.pseudo_input(i, u_no);
        }
        u.copy_from_slice(u_no);
        self.correct_along_rows(outputs, rows, u);
    }

    /// `u += A_K^T (A_K A_K^T)^-1 rhs` with the factor of [`Self::factor`]; the
    /// right-hand side buffer is solved in place.
    fn correct_along_rows(&mut self, outputs: &ConstraintOutputs, active: &[usize], u: &mut [f64]) {
        let k = active.len();
        let factor = std::mem::replace(&mut self.gram[k - 1], DMatrix::zeros(0, 0));
        let chol = Cholesky::pack_dirty(factor);
        let rhs = &mut self.rhs[k - 1];
        chol.solve_mut(rhs);
        self.gram[k - 1] = chol.unpack_dirty();
        for (p, &i) in active.iter().enumerate() {
            for (uj, aj) in u.iter_mut().zip(outputs.a(i)) {
                *uj += rhs[p] * aj;
            }
        }
    }
}

fn check_finite(u: &[f64], active: usize) -> Result<(), Error> {
    if u.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(Error::CommandOverflow { active })
    }
}

/// `a_i^T u + b_i - target` by a compensated dot product (Ogita, Rump and Oishi's
/// Dot2): the products' rounding errors are recovered with a fused multiply-add and
/// summed separately, so the residual is exact to about one rounding of its own
/// size even when the terms cancel by many orders of magnitude.
pub(crate) fn residual(outputs: &ConstraintOutputs, i: usize, u: &[f64], target: f64) -> f64 {
    let (mut sum, mut error) = two_sum(outputs.b(i), -target);
    for (&a, &x) in outputs.a(i).iter().zip(u) {
        let product = a * x;
        let product_error = a.mul_add(x, -product);
        let (s, e) = two_sum(sum, product);
        sum = s;
        error += e + product_error;
    }
    sum + error
}

/// The compensated [`residual`] of constraint `i` where it may exceed
/// `tolerance` (in absolute value if `two_sided`), `None` where it cannot. The
/// plain dot product `r~` is screened first with the a-priori bound of recursive
/// summation over the `n = m + 2` terms, `|r~ - r| <= gamma_n sum |terms|` with
/// `gamma_n ~ n u` (Higham, Accuracy and Stability, 3.1), taken twice over for
/// the rounding of the bound itself: far from the tolerance the screen decides
/// as the exact residual would, and only rows near it pay for Dot2 (whose
/// fused multiply-add is a library call on targets without FMA). A NaN or an
/// overflow fails the screen and is passed on to the compensated residual.
pub(crate) fn residual_beyond(
    outputs: &ConstraintOutputs,
    i: usize,
    u: &[f64],
    target: f64,
    tolerance: f64,
    two_sided: bool,
) -> Option<f64> {
    let a = outputs.a(i);
    let b = outputs.b(i);
    let mut sum = b - target;
    let mut magnitude = b.abs() + target.abs();
    for (&aj, &uj) in a.iter().zip(u) {
        let product = aj * uj;
        sum += product;
        magnitude += product.abs();
    }
    let bound = 2.0 * (a.len() + 2) as f64 * f64::EPSILON * magnitude;
    let plain = if two_sided { sum.abs() } else { sum };
    if plain + bound < tolerance {
        None
    } else {
        Some(residual(outputs, i, u, target))
    }
}

/// `s = fl(a + b)` and the exact rounding error `e` with `a + b = s + e` (Knuth).
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let a_part = s - b;
    let b_part = s - a_part;
    (s, (a - a_part) + (b - b_part))
}

/// The tolerance on the residual of target `target` for constraint `i`.
fn tolerance(outputs: &ConstraintOutputs, i: usize, target: f64, relative: f64) -> f64 {
    relative * (1.0 + target.abs() + outputs.b(i).abs())
}

/// The active constraint whose residual is largest relative to its tolerance, if it
/// exceeds it: in absolute value (`two_sided`, equality targets) or on the unsafe
/// side only (inequality targets). A non-finite residual counts as exceeding.
fn worst_residual(
    outputs: &ConstraintOutputs,
    active: &[usize],
    targets: &[f64],
    u: &[f64],
    two_sided: bool,
    relative: f64,
) -> Option<usize> {
    let mut worst = None;
    let mut worst_ratio = 1.0;
    for &i in active {
        let tolerance = tolerance(outputs, i, targets[i], relative);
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

fn target_not_met(
    outputs: &ConstraintOutputs,
    i: usize,
    targets: &[f64],
    u: &[f64],
    relative: f64,
) -> Error {
    Error::TargetNotMet {
        constraint: i,
        target: targets[i],
        residual: residual(outputs, i, u, targets[i]),
        tolerance: tolerance(outputs, i, targets[i], relative),
    }
}

/// `u = u_no + pinv(A_K) (targets_K - z_no,K)`: the minimum-norm least-squares
/// correction through an SVD pseudo-inverse. Writes NaN into `u` if that is not
/// finite, which the caller reports as overflow. `targets` is indexed by
/// constraint.
pub(crate) fn least_squares(
    outputs: &ConstraintOutputs,
    u_no: &[f64],
    active: &[usize],
    targets: &[f64],
    u: &mut [f64],
) {
    let m = u_no.len();
    let a_k = DMatrix::from_fn(active.len(), m, |p, j| outputs.a(active[p])[j]);
    let rhs = DVector::from_fn(active.len(), |p, _| {
        targets[active[p]] - outputs.pseudo_input(active[p], u_no)
    });
    let correction = nalgebra::SVD::try_new(a_k, true, true, f64::EPSILON, 0)
        .and_then(|svd| {
            let scale = svd.singular_values.max();
            svd.solve(&rhs, scale * 1e-9).ok()
        })
        .filter(|c| c.iter().all(|x| x.is_finite()));
    u.copy_from_slice(u_no);
    match correction {
        Some(correction) => {
            for (uj, cj) in u.iter_mut().zip(correction.iter()) {
                *uj += cj;
            }
        }
        None => u.fill(f64::NAN),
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
