//! Every use of Clarabel in the library, in one place: the projection QP (16) in
//! inequality form that the fallback of corrective control and the CBF-QP baseline
//! solve, the same QP on a solver kept between calls, and the feasibility LP that
//! checks Assumption 2 for linear constraints.
//!
//! All three allocate (problem data and solution); the regular path of the
//! invariance laws never reaches them.

use crate::outputs::ConstraintOutputs;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolution, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
    SupportedConeT,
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
