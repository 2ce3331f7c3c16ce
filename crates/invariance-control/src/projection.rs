//! The projection of the nominal command onto a few half-spaces,
//!
//! ```text
//! u = argmin ||u - u_no||^2   s.t.   a_i^T u + b_i <= c_i   (i in rows),
//! ```
//!
//! for the smooth-braking law (SPEC 9.4), by the dense QP of the library
//! ([`crate::dense_qp`]): a dual active-set method that ends at the KKT point, with
//! the rows of positive multiplier as its active set (the binding rows), and
//! that certifies an empty feasible set ([`ProjectionOutcome::Infeasible`], a
//! Farkas certificate): the smooth-braking law then relaxes its barrier bounds
//! (SPEC 9.3). It gives up ([`ProjectionOutcome::GaveUp`]) only where the solve
//! did not settle (its iteration cap, a correction below the rounding of the
//! command, an overflow); the law then hands the rows to corrective control's
//! fallback. All buffers are sized at construction; nothing allocates afterwards.

use crate::dense_qp::{residual_beyond, target_tolerance, DenseQp, QpOutcome, QpProblem};
use crate::outputs::ConstraintOutputs;

/// How [`HalfspaceProjection::solve`] ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ProjectionOutcome {
    /// The command is the projection; [`HalfspaceProjection::binding`] its rows.
    Solved,
    /// The bounds contradict: no command meets every bound (module docs).
    Infeasible,
    /// The solve did not settle (module docs).
    GaveUp,
}

/// Buffers of the projection for an input dimension `m` and `l` constraints.
#[derive(Clone, Debug)]
pub(crate) struct HalfspaceProjection {
    qp: DenseQp,
    /// The binding rows of the last solution.
    binding: Vec<usize>,
}

impl HalfspaceProjection {
    /// Buffers for `m` inputs and `l` constraints.
    pub(crate) fn new(m: usize, l: usize) -> Self {
        Self {
            qp: DenseQp::new(m, l, false),
            binding: Vec::with_capacity(m.min(l)),
        }
    }

    /// The input dimension and the constraint count the buffers are sized for.
    pub(crate) fn size(&self) -> (usize, usize) {
        (self.qp.input_dim(), self.qp.rows())
    }

    /// The rows with a positive multiplier at the last solution (the binding
    /// rows), in the order they entered.
    pub(crate) fn binding(&self) -> &[usize] {
        &self.binding
    }

    /// Whether `u` gives every row of the binding set its bound within the
    /// two-sided target check of corrective control (17), `|a_i^T u + b_i - c_i|
    /// <= TARGET_TOLERANCE (|gamma_i| + |c_i| + |b_i|)`
    /// ([`crate::TARGET_TOLERANCE`]) with the compensated
    /// residual: then `u` is the command (17) on the binding rows would give, and
    /// it need not be recomputed (SPEC 9.4).
    pub(crate) fn meets_targets(
        &self,
        outputs: &ConstraintOutputs,
        bounds: &[f64],
        u: &[f64],
    ) -> bool {
        self.binding.iter().all(|&i| {
            let tolerance = target_tolerance(outputs, i, bounds[i], u);
            residual_beyond(outputs, i, u, bounds[i], tolerance, true)
                .is_none_or(|r| r.abs() <= tolerance)
        })
    }

    /// Writes the projection of `u_no` onto the half-spaces `rows` (bounds
    /// `bounds`, indexed by constraint) into `u`; anything but
    /// [`ProjectionOutcome::Solved`] leaves `u = u_no` (module docs).
    pub(crate) fn solve(
        &mut self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        rows: &[usize],
        bounds: &[f64],
        u: &mut [f64],
    ) -> ProjectionOutcome {
        self.binding.clear();
        let problem = QpProblem {
            halfspaces: outputs,
            hard: rows,
            soft: &[],
            bounds,
            lower: &[],
            upper: &[],
            nominal: u_no,
        };
        let outcome = match self.qp.solve(&problem, true, u) {
            Ok(QpOutcome::Solved) => {
                self.binding.extend(self.qp.active_rows());
                ProjectionOutcome::Solved
            }
            Ok(QpOutcome::Infeasible) => ProjectionOutcome::Infeasible,
            _ => ProjectionOutcome::GaveUp,
        };
        if outcome != ProjectionOutcome::Solved {
            u.copy_from_slice(u_no);
        }
        outcome
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(u: &[f64], want: &[f64]) -> bool {
        u.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-14)
    }

    fn planes<const M: usize>(rows: &[([f64; M], f64)]) -> ConstraintOutputs {
        let mut outputs = ConstraintOutputs::new(M, &vec![1; rows.len()], &vec![-1.0; rows.len()])
            .expect("valid layout");
        for (i, (a, b)) in rows.iter().enumerate() {
            let (_, row, offset) = outputs.row_mut(i);
            row.copy_from_slice(a);
            *offset = *b;
        }
        outputs
    }

    #[test]
    fn one_row_is_the_closed_form_projection() {
        // a = (1, 1), b = 0, bound 1, u_no = (2, 2): u = u_no - (4 - 1)/2 (1, 1).
        let outputs = planes(&[([1.0, 1.0], 0.0)]);
        let mut p = HalfspaceProjection::new(2, 3);
        let mut u = [0.0; 2];
        let outcome = p.solve(&outputs, &[2.0, 2.0], &[0], &[1.0], &mut u);
        assert_eq!(outcome, ProjectionOutcome::Solved);
        assert!(close(&u, &[0.5, 0.5]), "{u:?}");
        assert_eq!(p.binding(), &[0]);
    }

    #[test]
    fn a_row_with_a_negative_multiplier_is_dropped() {
        // u_1 <= 0 and u_1 + u_2 <= -3 from u_no = (2, 0). Row 0 is the more
        // violated (2 against 5 / 4 relative to the tolerances) and enters first:
        // u = (0, 0), which violates row 1. Both as equalities: u = (0, -3), and
        // u_no - u = (2, 3) = mu_0 (1, 0) + mu_1 (1, 1) gives mu_0 = -1 < 0: row 0 is
        // dropped. The projection onto row 1 alone, u_no - 2.5 (1, 1) = (-0.5, -2.5),
        // satisfies row 0.
        let outputs = planes(&[([1.0, 0.0], 0.0), ([1.0, 1.0], 0.0)]);
        let mut p = HalfspaceProjection::new(2, 3);
        let mut u = [0.0; 2];
        let outcome = p.solve(&outputs, &[2.0, 0.0], &[0, 1], &[0.0, -3.0], &mut u);
        assert_eq!(outcome, ProjectionOutcome::Solved);
        assert!(close(&u, &[-0.5, -2.5]), "{u:?}");
        assert_eq!(p.binding(), &[1]);
    }

    #[test]
    fn opposite_rows_that_leave_no_command_are_infeasible() {
        // One input, u <= 0 and -u <= -1: no command meets both.
        let outputs = planes(&[([1.0], 0.0), ([-1.0], 0.0)]);
        let mut p = HalfspaceProjection::new(1, 2);
        let mut u = [7.0];
        let outcome = p.solve(&outputs, &[0.5], &[0, 1], &[0.0, -1.0], &mut u);
        assert_eq!(outcome, ProjectionOutcome::Infeasible);
        assert_eq!(u, [0.5]);
        assert!(p.binding().is_empty());
        // u <= 0 and -u <= 0 leave exactly u = 0: feasible, and the dense method
        // hands the degenerate pair to Clarabel rather than calling it infeasible.
        let outcome = p.solve(&outputs, &[0.5], &[0, 1], &[0.0, 0.0], &mut u);
        assert_eq!(outcome, ProjectionOutcome::Solved);
        assert_eq!(u, [0.0]);
    }

    #[test]
    fn a_non_positive_combination_in_the_plane_is_a_certificate() {
        // u1 <= 0, u2 <= 0 and -u1 - u2 <= -1 (u1 + u2 >= 1): row 2 = -(row 0 +
        // row 1), and d_2 = -1 < -(0 + 0): infeasible. With bound +1 on row 2
        // instead (u1 + u2 >= -1), the projection of (1, 1) is (0, 0).
        let outputs = planes(&[([1.0, 0.0], 0.0), ([0.0, 1.0], 0.0), ([-1.0, -1.0], 0.0)]);
        let mut p = HalfspaceProjection::new(2, 3);
        let mut u = [0.0; 2];
        let outcome = p.solve(&outputs, &[1.0, 1.0], &[0, 1, 2], &[0.0, 0.0, -1.0], &mut u);
        assert_eq!(outcome, ProjectionOutcome::Infeasible);
        let outcome = p.solve(&outputs, &[1.0, 1.0], &[0, 1, 2], &[0.0, 0.0, 1.0], &mut u);
        assert_eq!(outcome, ProjectionOutcome::Solved);
        assert!(close(&u, &[0.0, 0.0]), "{u:?}");
    }

    #[test]
    fn a_positive_combination_is_no_certificate() {
        // One input, u <= 0 then 2u <= -1 (u <= -0.5): row 1 = 2 row 0, feasible;
        // the full set leaves the decision to Clarabel.
        let outputs = planes(&[([1.0], 0.0), ([2.0], 0.0)]);
        let mut p = HalfspaceProjection::new(1, 2);
        let mut u = [0.0];
        let outcome = p.solve(&outputs, &[3.0], &[0, 1], &[0.0, -1.0], &mut u);
        assert_ne!(outcome, ProjectionOutcome::Infeasible);
    }
}
