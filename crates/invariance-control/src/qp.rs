//! Every use of Clarabel in the library, in one place: the projection QP (16) in
//! inequality form that the fallback of corrective control and the CBF-QP baseline
//! solve, the same QP on a solver kept between calls, the feasibility LP that
//! checks Assumption 2 for linear constraints, and for input limits (SPEC 10) the
//! QP (16) with the box, its slack form, the braking LP and the face LP.
//!
//! All of them allocate (problem data and solution); the regular path of the
//! invariance laws never reaches them.

use crate::outputs::ConstraintOutputs;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolution, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
    SupportedConeT, ZeroConeT,
};

/// Clarabel's default settings without its progress output (on by default).
fn quiet_settings() -> DefaultSettings<f64> {
    DefaultSettings {
        verbose: false,
        ..DefaultSettings::default()
    }
}

/// The `rows x cols` matrix with entries `entry(row, col)` in Clarabel's
/// compressed-column form, zeros left out.
fn sparse_rows(rows: usize, cols: usize, entry: impl Fn(usize, usize) -> f64) -> CscMatrix<f64> {
    let mut colptr = Vec::with_capacity(cols + 1);
    let mut rowval = Vec::with_capacity(rows * cols);
    let mut nzval = Vec::with_capacity(rows * cols);
    colptr.push(0);
    for j in 0..cols {
        for row in 0..rows {
            let v = entry(row, j);
            if v != 0.0 {
                rowval.push(row);
                nzval.push(v);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(rows, cols, colptr, rowval, nzval)
}

/// Primal solution, duals and slacks of the projection QP.
pub(crate) struct Projection {
    /// The command.
    pub(crate) x: Vec<f64>,
    /// Dual variables, one per row.
    pub(crate) z: Vec<f64>,
    /// Slacks `bound_i - (a_i^T u + b_i)`, one per row.
    pub(crate) s: Vec<f64>,
}

/// A copy of the solution if Clarabel solved to a finite point of the expected
/// sizes.
fn finite_solution(solution: &DefaultSolution<f64>, m: usize, k: usize) -> Option<Projection> {
    let solved = matches!(
        solution.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    ) && solution.x.len() == m
        && solution.z.len() == k
        && solution.s.len() == k
        && solution.x.iter().all(|x| x.is_finite());
    solved.then(|| Projection {
        x: solution.x.clone(),
        z: solution.z.clone(),
        s: solution.s.clone(),
    })
}

/// `min ||u - u_no||^2  s.t.  a_i^T u + b_i <= bounds[i]  (i in rows)` with
/// Clarabel (the QP (16) in inequality form); `None` unless it solved to a finite
/// point. `bounds` is indexed by constraint.
pub(crate) fn project_onto_halfspaces(
    outputs: &ConstraintOutputs,
    u_no: &[f64],
    rows: &[usize],
    bounds: &[f64],
) -> Option<Projection> {
    let m = u_no.len();
    let k = rows.len();
    let p = CscMatrix::identity(m);
    let q: Vec<f64> = u_no.iter().map(|x| -x).collect();
    let a = sparse_rows(k, m, |row, j| outputs.a(rows[row])[j]);
    let b: Vec<f64> = rows.iter().map(|&i| bounds[i] - outputs.b(i)).collect();
    // Clarabel's behaviour on non-finite data is unspecified; such bounds come
    // only from overflow, where the least-squares path reports what it can.
    if !b.iter().chain(&q).all(|v| v.is_finite()) {
        return None;
    }
    let cones: [SupportedConeT<f64>; 1] = [NonnegativeConeT(k)];
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, quiet_settings()).ok()?;
    solver.solve();
    finite_solution(&solver.solution, m, k)
}

/// The projection QP over every constraint, on one Clarabel solver kept between
/// calls: updated in place (`q`, `A`, `b`) when the problem has the size it was
/// built for, built anew otherwise or when an update is refused. `A` is passed
/// dense, zeros included, so its sparsity pattern never changes; presolve is off
/// because Clarabel refuses data updates of a presolved problem.
#[derive(Default)]
pub(crate) struct ReusedProjection {
    solver: Option<DefaultSolver<f64>>,
    constraints: usize,
    inputs: usize,
}

impl ReusedProjection {
    /// As [`project_onto_halfspaces`] over every row.
    pub(crate) fn solve(
        &mut self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        bounds: &[f64],
    ) -> Option<Projection> {
        let m = u_no.len();
        let l = outputs.len();
        let q: Vec<f64> = u_no.iter().map(|x| -x).collect();
        let dense: Vec<f64> = (0..m)
            .flat_map(|j| (0..l).map(move |i| (i, j)))
            .map(|(i, j)| outputs.a(i)[j])
            .collect();
        let b: Vec<f64> = (0..l).map(|i| bounds[i] - outputs.b(i)).collect();
        if !b.iter().chain(&q).all(|v| v.is_finite()) {
            return None;
        }
        let updated = match self.solver.as_mut() {
            Some(solver) if self.constraints == l && self.inputs == m => {
                solver.update_q(&q).is_ok()
                    && solver.update_A(&dense).is_ok()
                    && solver.update_b(&b).is_ok()
            }
            _ => false,
        };
        if !updated {
            self.solver = None;
            let colptr = (0..=m).map(|j| j * l).collect();
            let rowval = (0..m).flat_map(|_| 0..l).collect();
            let a = CscMatrix::new(l, m, colptr, rowval, dense);
            let cones: [SupportedConeT<f64>; 1] = [NonnegativeConeT(l)];
            let settings = DefaultSettings {
                presolve_enable: false,
                ..quiet_settings()
            };
            let p = CscMatrix::identity(m);
            self.solver = Some(DefaultSolver::new(&p, &q, &a, &b, &cones, settings).ok()?);
            self.constraints = l;
            self.inputs = m;
        }
        let solver = self.solver.as_mut()?;
        solver.solve();
        finite_solution(&solver.solution, m, l)
    }
}

/// Whether no `x` satisfies `normal_i^T x + offset_i <= 0` for every row: a
/// feasibility LP (zero objective) solved with Clarabel, primal infeasibility being
/// the certificate (Assumption 2 for linear constraints).
pub(crate) fn halfspaces_are_disjoint(dim: usize, normals: &[&[f64]], offsets: &[f64]) -> bool {
    let rows = normals.len();
    let a = sparse_rows(rows, dim, |row, j| normals[row][j]);
    let b: Vec<f64> = offsets.iter().map(|d| -d).collect();
    let p = CscMatrix::zeros((dim, dim));
    let q = vec![0.0; dim];
    let cones: [SupportedConeT<f64>; 1] = [NonnegativeConeT(rows)];
    match DefaultSolver::new(&p, &q, &a, &b, &cones, quiet_settings()) {
        Ok(mut solver) => {
            solver.solve();
            matches!(
                solver.solution.status,
                SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible
            )
        }
        Err(_) => false,
    }
}

/// A box row of [`bounded_projection`]: `u_j <= upper_j` or `-u_j <= -lower_j`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct BoxRow {
    /// The input `j`.
    pub(crate) input: usize,
    /// True for `u_j <= upper_j`, false for `u_j >= lower_j`.
    pub(crate) upper: bool,
}

/// The finite sides of the box `lower <= u <= upper`, as rows.
pub(crate) fn box_rows(lower: &[f64], upper: &[f64]) -> Vec<BoxRow> {
    let mut rows = Vec::with_capacity(2 * lower.len());
    for (input, (&lo, &hi)) in lower.iter().zip(upper).enumerate() {
        if hi.is_finite() {
            rows.push(BoxRow { input, upper: true });
        }
        if lo.is_finite() {
            rows.push(BoxRow {
                input,
                upper: false,
            });
        }
    }
    rows
}

/// The outcome of the QP (16) with the box.
pub(crate) enum BoundedProjection {
    /// Solved: the point, the duals and slacks of the constraint rows followed by
    /// those of the box rows of [`box_rows`].
    Solved(Projection),
    /// Clarabel certified that no command in the box meets every bound.
    Infeasible,
    /// Anything else (non-finite data, a numerical failure).
    Failed,
}

/// The right-hand sides and the rows of constraint set `rows` (bounds indexed by
/// constraint) and the box, with `extra` zero columns after the `m` inputs: the
/// data of [`bounded_projection`] and [`slack_projection`].
fn bounded_rows(
    outputs: &ConstraintOutputs,
    rows: &[usize],
    bounds: &[f64],
    lower: &[f64],
    upper: &[f64],
    sides: &[BoxRow],
) -> (Vec<Vec<f64>>, Vec<f64>) {
    let mut a = Vec::with_capacity(rows.len() + sides.len());
    let mut b = Vec::with_capacity(rows.len() + sides.len());
    for &i in rows {
        a.push(outputs.a(i).to_vec());
        b.push(bounds[i] - outputs.b(i));
    }
    let m = lower.len();
    for side in sides {
        let mut row = vec![0.0; m];
        if side.upper {
            row[side.input] = 1.0;
            b.push(upper[side.input]);
        } else {
            row[side.input] = -1.0;
            b.push(-lower[side.input]);
        }
        a.push(row);
    }
    (a, b)
}

/// `min ||u - u_no||^2  s.t.  a_i^T u + b_i <= bounds[i] (i in rows),
/// lower <= u <= upper`: the QP (16) with the box (SPEC 10.1).
pub(crate) fn bounded_projection(
    outputs: &ConstraintOutputs,
    u_no: &[f64],
    rows: &[usize],
    bounds: &[f64],
    lower: &[f64],
    upper: &[f64],
) -> BoundedProjection {
    let m = u_no.len();
    let sides = box_rows(lower, upper);
    let (dense, b) = bounded_rows(outputs, rows, bounds, lower, upper, &sides);
    let k = dense.len();
    let q: Vec<f64> = u_no.iter().map(|x| -x).collect();
    if !b.iter().chain(&q).all(|v| v.is_finite()) {
        return BoundedProjection::Failed;
    }
    let a = sparse_rows(k, m, |row, j| dense[row][j]);
    let p = CscMatrix::identity(m);
    let cones: [SupportedConeT<f64>; 1] = [NonnegativeConeT(k)];
    let Ok(mut solver) = DefaultSolver::new(&p, &q, &a, &b, &cones, quiet_settings()) else {
        return BoundedProjection::Failed;
    };
    solver.solve();
    match solver.solution.status {
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            BoundedProjection::Infeasible
        }
        _ => match finite_solution(&solver.solution, m, k) {
            Some(projection) => BoundedProjection::Solved(projection),
            None => BoundedProjection::Failed,
        },
    }
}

/// The slack QP of SPEC 10.2: `min ||u - u_no||^2 + weight sum_i sigma_i` over
/// `(u, sigma)` s.t. `a_i^T u + b_i - ||a_i|| sigma_i <= bounds[i]`, `sigma >= 0`,
/// `lower <= u <= upper`. `sigma_i` is the shortfall of row `i` expressed as the
/// force along `a_i` that is missing; the penalty is linear, hence exact: a row the
/// box can meet gets `sigma_i = 0` once `weight` exceeds its Lagrange multiplier.
/// Always feasible for a non-empty box; `None` only on a numerical failure.
pub(crate) fn slack_projection(
    outputs: &ConstraintOutputs,
    u_no: &[f64],
    rows: &[usize],
    bounds: &[f64],
    lower: &[f64],
    upper: &[f64],
    weight: f64,
) -> Option<Vec<f64>> {
    let m = u_no.len();
    let l = rows.len();
    let sides = box_rows(lower, upper);
    let (dense, mut b) = bounded_rows(outputs, rows, bounds, lower, upper, &sides);
    let constraint_rows = dense.len();
    let norms: Vec<f64> = rows
        .iter()
        .map(|&i| outputs.a(i).iter().map(|a| a * a).sum::<f64>().sqrt())
        .collect();
    // Rows: the constraint rows with their slack column, the box, then -sigma <= 0.
    let k = constraint_rows + l;
    let a = sparse_rows(k, m + l, |row, j| {
        if row < constraint_rows {
            if j < m {
                dense[row][j]
            } else if row < l && j - m == row {
                -norms[row]
            } else {
                0.0
            }
        } else if j >= m && j - m == row - constraint_rows {
            -1.0
        } else {
            0.0
        }
    });
    b.extend(std::iter::repeat_n(0.0, l));
    // 1/2 x^T P x + q^T x with P = diag(1, .., 1, 0, .., 0): half the objective.
    let mut q: Vec<f64> = u_no.iter().map(|x| -x).collect();
    q.extend(std::iter::repeat_n(0.5 * weight, l));
    if !b.iter().chain(&q).all(|v| v.is_finite()) {
        return None;
    }
    let p = sparse_rows(m + l, m + l, |r, c| if r == c && r < m { 1.0 } else { 0.0 });
    let cones: [SupportedConeT<f64>; 1] = [NonnegativeConeT(k)];
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, quiet_settings()).ok()?;
    solver.solve();
    let solved = matches!(
        solver.solution.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    ) && solver.solution.x.len() == m + l
        && solver.solution.x.iter().all(|x| x.is_finite());
    solved.then(|| solver.solution.x[..m].to_vec())
}

/// The braking LP of SPEC 10.3: the largest `theta` such that some `u` in the box
/// gives `rows[p]^T u <= theta gammas[p]` for every row `p`. `+inf` when `theta` is
/// unbounded (the box is open in a direction that brakes every row), `None` on a
/// numerical failure.
pub(crate) fn braking_scale(
    rows: &[&[f64]],
    gammas: &[f64],
    lower: &[f64],
    upper: &[f64],
) -> Option<f64> {
    let m = lower.len();
    let sides = box_rows(lower, upper);
    let k = rows.len() + sides.len();
    // Variables (u, theta): minimise -theta.
    let a = sparse_rows(k, m + 1, |row, j| {
        if row < rows.len() {
            if j < m {
                rows[row][j]
            } else {
                -gammas[row]
            }
        } else {
            let side = sides[row - rows.len()];
            match (j == side.input, side.upper) {
                (true, true) => 1.0,
                (true, false) => -1.0,
                _ => 0.0,
            }
        }
    });
    let mut b = vec![0.0; rows.len()];
    b.extend(sides.iter().map(|side| {
        if side.upper {
            upper[side.input]
        } else {
            -lower[side.input]
        }
    }));
    let mut q = vec![0.0; m + 1];
    q[m] = -1.0;
    let p = CscMatrix::zeros((m + 1, m + 1));
    let cones: [SupportedConeT<f64>; 1] = [NonnegativeConeT(k)];
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, quiet_settings()).ok()?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            let theta = *solver.solution.x.get(m)?;
            theta.is_finite().then_some(theta)
        }
        SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => Some(f64::INFINITY),
        _ => None,
    }
}

/// Whether some `x` has `normal_i^T x + offset_i = 0` for every `i` in `tight` and
/// `<= 0` for every row: the boundaries of `tight` meet on the admissible set (a
/// face of the polyhedron, SPEC 10.3).
pub(crate) fn boundaries_meet(
    dim: usize,
    normals: &[&[f64]],
    offsets: &[f64],
    tight: &[usize],
) -> bool {
    let k = tight.len() + normals.len();
    let a = sparse_rows(k, dim, |row, j| {
        if row < tight.len() {
            normals[tight[row]][j]
        } else {
            normals[row - tight.len()][j]
        }
    });
    let b: Vec<f64> = tight
        .iter()
        .map(|&i| -offsets[i])
        .chain(offsets.iter().map(|d| -d))
        .collect();
    let p = CscMatrix::zeros((dim, dim));
    let q = vec![0.0; dim];
    let cones: [SupportedConeT<f64>; 2] = [ZeroConeT(tight.len()), NonnegativeConeT(normals.len())];
    match DefaultSolver::new(&p, &q, &a, &b, &cones, quiet_settings()) {
        Ok(mut solver) => {
            solver.solve();
            matches!(
                solver.solution.status,
                SolverStatus::Solved | SolverStatus::AlmostSolved
            )
        }
        Err(_) => false,
    }
}
