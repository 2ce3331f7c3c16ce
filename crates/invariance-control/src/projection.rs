//! The projection of the nominal command onto a few half-spaces,
//!
//! ```text
//! u = argmin ||u - u_no||^2   s.t.   a_i^T u + b_i <= c_i   (i in rows),
//! ```
//!
//! by a small dense active-set method (SPEC 9.4): starting from `u_no` with no
//! row in the set `S`, the most violated row is added, the equality projection
//! onto the rows of `S` is computed by Cholesky on `A_S A_S^T`, and a row whose
//! multiplier is negative (the equality pulls the command to the wrong side of
//! it) is dropped and the projection recomputed, until no row is violated. At
//! the solution the multipliers are non-negative and every row holds: the KKT
//! conditions of the convex QP, so it is its unique minimiser. With at most `m`
//! rows in `S` this is a handful of Cholesky factorisations of size `<= m`.
//!
//! Where a violated row is a non-positive combination of the rows of `S` whose
//! bound it cannot meet, no command meets them all, and it says so
//! ([`ProjectionOutcome::Infeasible`], a Farkas certificate): the smooth-braking
//! law then relaxes its barrier bounds (SPEC 9.3) without a call to Clarabel.
//! It gives up ([`ProjectionOutcome::GaveUp`]) where Clarabel should take over: more than `m`
//! rows would be needed at once, the rows of `S` fail the rank test of
//! [`crate::RANK_TOLERANCE`] (Assumption 7), or the add/drop sequence does not
//! settle within its iteration budget (it may cycle on degenerate data). All
//! buffers are sized by the input dimension at construction; nothing allocates
//! afterwards.

use crate::corrective::{residual_beyond, RANK_TOLERANCE};
use crate::outputs::{dot, ConstraintOutputs};

/// Relative size, against the tolerance of corrective control, of a residual
/// that counts as a violated row: `a_i^T u + b_i - c_i >
/// VIOLATION_SHARE * TARGET_TOLERANCE (1 + |c_i| + |b_i|)`.
const VIOLATION_SHARE: f64 = 1e-3;

/// How [`HalfspaceProjection::solve`] ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ProjectionOutcome {
    /// The command is the projection; [`HalfspaceProjection::binding`] its rows.
    Solved,
    /// The bounds contradict: an entering row is a non-positive combination of
    /// the rows of `S` whose bound it cannot meet (a Farkas certificate, module
    /// docs). No command meets every bound.
    Infeasible,
    /// The dense method stopped without a certificate either way; Clarabel decides.
    GaveUp,
}

/// Buffers of the dense active-set projection for an input dimension `m`.
#[derive(Clone, Debug)]
pub(crate) struct HalfspaceProjection {
    m: usize,
    /// The rows of `S`, constraint indices, at most `m`.
    set: Vec<usize>,
    /// Cholesky factor of `A_S A_S^T`, row-major `m x m` (lower triangle used).
    factor: Vec<f64>,
    /// Right-hand side `c_S - z_no,S`, then the solution `w` of
    /// `A_S A_S^T w = c_S - z_no,S` (the multipliers are `-w`).
    w: Vec<f64>,
    /// Coefficients `v` of an entering row in the rows of `S`.
    v: Vec<f64>,
}

impl HalfspaceProjection {
    /// Buffers for `m` inputs.
    pub(crate) fn new(m: usize) -> Self {
        Self {
            m,
            set: Vec::with_capacity(m),
            factor: vec![0.0; m * m],
            w: vec![0.0; m],
            v: vec![0.0; m],
        }
    }

    /// The input dimension the buffers are sized for.
    pub(crate) fn input_dim(&self) -> usize {
        self.m
    }

    /// The rows of `S` at the last solution: those with a positive multiplier
    /// or exactly at their bound (the binding rows).
    pub(crate) fn binding(&self) -> &[usize] {
        &self.set
    }

    /// Whether `u` gives every row of `S` its bound within the two-sided target
    /// check of corrective control (17), `|a_i^T u + b_i - c_i| <=
    /// TARGET_TOLERANCE (1 + |c_i| + |b_i|)` with the compensated residual: then
    /// `u` is the command (17) on the binding rows would give, and it need not be
    /// recomputed (SPEC 9.4).
    pub(crate) fn meets_targets(
        &self,
        outputs: &ConstraintOutputs,
        bounds: &[f64],
        u: &[f64],
    ) -> bool {
        self.set.iter().all(|&i| {
            let tolerance =
                crate::corrective::TARGET_TOLERANCE * (1.0 + bounds[i].abs() + outputs.b(i).abs());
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
        let outcome = self.iterate(outputs, u_no, rows, bounds, u);
        if outcome != ProjectionOutcome::Solved {
            self.set.clear();
            u.copy_from_slice(u_no);
        }
        outcome
    }

    fn iterate(
        &mut self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        rows: &[usize],
        bounds: &[f64],
        u: &mut [f64],
    ) -> ProjectionOutcome {
        self.set.clear();
        u.copy_from_slice(u_no);
        if u_no.len() != self.m {
            return ProjectionOutcome::GaveUp;
        }
        let nominal = u_no.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        // Each row enters at most a few times before the method settles on
        // non-degenerate data; beyond this budget it is cycling.
        let budget = 4 * (rows.len() + self.m) + 4;
        for _ in 0..budget {
            let Some(entering) = most_violated(outputs, rows, &self.set, bounds, u) else {
                return ProjectionOutcome::Solved;
            };
            // An entering row can contradict `S` only if it depends on it: when
            // `S` is full, or when the rank test fails with it. The factor of `S`
            // is then at hand (the last `project` ran on `S`, and Cholesky's first
            // rows do not change when a row is appended).
            if self.set.len() == self.m {
                return self.dependent_outcome(outputs, bounds, entering);
            }
            self.set.push(entering);
            let mut settled = false;
            for round in 0..=self.m {
                if !self.project(outputs, u_no, bounds, u) {
                    if round == 0 {
                        self.set.pop();
                        return self.dependent_outcome(outputs, bounds, entering);
                    }
                    return ProjectionOutcome::GaveUp;
                }
                // The command is u_no + A_S^T w; the multiplier of row p is -w_p.
                // Drop the row with the most negative multiplier, if any is
                // negative beyond rounding (scaled to a change of the command).
                let mut worst = None;
                let mut worst_value = 0.0;
                for (p, &i) in self.set.iter().enumerate() {
                    let norm = dot(outputs.a(i), outputs.a(i)).sqrt();
                    let value = self.w[p] * norm;
                    if value > 1e-12 * (1.0 + nominal) && value > worst_value {
                        worst = Some(p);
                        worst_value = value;
                    }
                }
                match worst {
                    Some(p) => {
                        self.set.remove(p);
                        if self.set.is_empty() {
                            u.copy_from_slice(u_no);
                            settled = true;
                            break;
                        }
                    }
                    None => {
                        settled = true;
                        break;
                    }
                }
            }
            if !settled {
                break;
            }
        }
        ProjectionOutcome::GaveUp
    }

    /// [`ProjectionOutcome::Infeasible`] where the entering row `j` contradicts
    /// `S`, [`ProjectionOutcome::GaveUp`] otherwise.
    fn dependent_outcome(
        &mut self,
        outputs: &ConstraintOutputs,
        bounds: &[f64],
        j: usize,
    ) -> ProjectionOutcome {
        if self.contradicts(outputs, bounds, j) {
            ProjectionOutcome::Infeasible
        } else {
            ProjectionOutcome::GaveUp
        }
    }

    /// Whether row `j`, violated at the projection onto `S`, contradicts the rows
    /// of `S`: `a_j = sum_p v_p a_p` over `S` (within the rank test of (17)) with
    /// every `v_p <= 0` and `d_j < sum_p v_p d_p`, `d = c - b`. Then every command
    /// meeting the rows of `S` has `a_j^T u = sum_p v_p a_p^T u >= sum_p v_p d_p
    /// > d_j` (Farkas' lemma with the certificate `(1, -v)`), so no command
    /// meets them all. `v` is the least-squares fit, `(A_S A_S^T)^-1 A_S a_j`,
    /// through the cached factor; `|a_j|^2 - |L^-1 A_S a_j|^2` is the squared
    /// distance of `a_j` from the span of `S`.
    fn contradicts(&mut self, outputs: &ConstraintOutputs, bounds: &[f64], j: usize) -> bool {
        let k = self.set.len();
        let m = self.m;
        let f = &self.factor;
        let aj = outputs.a(j);
        let norm = dot(aj, aj);
        if !(norm > 0.0 && norm.is_finite()) {
            return false;
        }
        let mut fitted = 0.0;
        for p in 0..k {
            let mut t = dot(outputs.a(self.set[p]), aj);
            for s in 0..p {
                t -= f[p * m + s] * self.v[s];
            }
            self.v[p] = t / f[p * m + p];
            fitted += self.v[p] * self.v[p];
        }
        if norm - fitted > RANK_TOLERANCE * norm {
            return false;
        }
        for p in (0..k).rev() {
            let mut t = self.v[p];
            for s in p + 1..k {
                t -= f[s * m + p] * self.v[s];
            }
            self.v[p] = t / f[p * m + p];
        }
        let scale = norm.sqrt();
        let mut combined = 0.0;
        let mut magnitude = 0.0;
        for p in 0..k {
            let i = self.set[p];
            let coefficient = self.v[p] * dot(outputs.a(i), outputs.a(i)).sqrt() / scale;
            if coefficient > 1e-9 {
                return false;
            }
            let d = bounds[i] - outputs.b(i);
            combined += self.v[p] * d;
            magnitude += (self.v[p] * d).abs();
        }
        let dj = bounds[j] - outputs.b(j);
        // Beyond the targets' own tolerance, so that bounds meeting at one point
        // (a feasible set of a single command) are not called contradictory.
        let tolerance =
            crate::corrective::TARGET_TOLERANCE * (1.0 + dj.abs() + magnitude + bounds[j].abs());
        dj - combined < -tolerance
    }

    /// The equality projection onto the rows of `S`: `u = u_no + A_S^T w` with
    /// `A_S A_S^T w = c_S - z_no,S`; `false` when the Gram matrix fails the rank
    /// test or the command is not finite.
    fn project(
        &mut self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        bounds: &[f64],
        u: &mut [f64],
    ) -> bool {
        let k = self.set.len();
        let m = self.m;
        let f = &mut self.factor;
        for p in 0..k {
            for q in 0..=p {
                f[p * m + q] = dot(outputs.a(self.set[p]), outputs.a(self.set[q]));
            }
        }
        // In-place Cholesky of the lower triangle.
        for p in 0..k {
            let diagonal = f[p * m + p];
            for q in 0..p {
                let mut v = f[p * m + q];
                for s in 0..q {
                    v -= f[p * m + s] * f[q * m + s];
                }
                f[p * m + q] = v / f[q * m + q];
            }
            let mut pivot = diagonal;
            for s in 0..p {
                pivot -= f[p * m + s] * f[p * m + s];
            }
            // The rank test of corrective control (17): squared pivot against the
            // diagonal entry.
            if !(diagonal > 0.0 && pivot > RANK_TOLERANCE * diagonal && pivot.is_finite()) {
                return false;
            }
            f[p * m + p] = pivot.sqrt();
        }
        for p in 0..k {
            let i = self.set[p];
            self.w[p] = bounds[i] - outputs.pseudo_input(i, u_no);
        }
        // Forward then backward substitution.
        for p in 0..k {
            let mut v = self.w[p];
            for s in 0..p {
                v -= f[p * m + s] * self.w[s];
            }
            self.w[p] = v / f[p * m + p];
        }
        for p in (0..k).rev() {
            let mut v = self.w[p];
            for s in p + 1..k {
                v -= f[s * m + p] * self.w[s];
            }
            self.w[p] = v / f[p * m + p];
        }
        u.copy_from_slice(u_no);
        for p in 0..k {
            for (uj, aj) in u.iter_mut().zip(outputs.a(self.set[p])) {
                *uj += self.w[p] * aj;
            }
        }
        u.iter().all(|x| x.is_finite())
    }
}

/// The row of `rows` outside `set` whose residual exceeds its tolerance by the
/// largest ratio, if any.
fn most_violated(
    outputs: &ConstraintOutputs,
    rows: &[usize],
    set: &[usize],
    bounds: &[f64],
    u: &[f64],
) -> Option<usize> {
    let mut worst = None;
    let mut worst_ratio = 1.0;
    for &i in rows {
        if set.contains(&i) {
            continue;
        }
        let tolerance = VIOLATION_SHARE
            * crate::corrective::TARGET_TOLERANCE
            * (1.0 + bounds[i].abs() + outputs.b(i).abs());
        // A row the screen clears has ratio < 1 and cannot be the most violated.
        let Some(r) = residual_beyond(outputs, i, u, bounds[i], tolerance, false) else {
            continue;
        };
        let ratio = r / tolerance;
        if ratio > worst_ratio || ratio.is_nan() {
            worst = Some(i);
            worst_ratio = if ratio.is_nan() { f64::INFINITY } else { ratio };
        }
    }
    worst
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
        let mut p = HalfspaceProjection::new(2);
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
        let mut p = HalfspaceProjection::new(2);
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
        let mut p = HalfspaceProjection::new(1);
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
        let mut p = HalfspaceProjection::new(2);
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
        let mut p = HalfspaceProjection::new(1);
        let mut u = [0.0];
        let outcome = p.solve(&outputs, &[3.0], &[0, 1], &[0.0, -1.0], &mut u);
        assert_ne!(outcome, ProjectionOutcome::Infeasible);
    }
}
