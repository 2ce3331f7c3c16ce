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

use crate::outputs::{dot, ConstraintOutputs};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
};
use nalgebra::{Cholesky, DMatrix, DVector};

/// Smallest admissible squared Cholesky pivot of `A_K A_K^T`, relative to its diagonal
/// entry: `sin^2` of the angle between an active row and the span of the rows before
/// it. Below it the rows count as linearly dependent (Assumption 7 fails).
pub const RANK_TOLERANCE: f64 = 1e-10;

/// How the corrective command of a sample was obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Solution {
    /// No active constraint: the nominal command passed through.
    #[default]
    Nominal,
    /// Corrective control (17) through the pseudo-inverse of `A_K`.
    PseudoInverse,
    /// Assumption 5 or 7 failed: the QP (16) in inequality form, solved by Clarabel.
    QuadraticProgram,
    /// The QP failed too (contradictory targets): minimum-norm least-squares
    /// correction `u_no + pinv(A_K) (z_c,K - z_no,K)` through an SVD.
    LeastSquares,
}

impl Solution {
    /// True when Assumption 5 or 7 failed and the fallback computed the command.
    pub fn is_fallback(self) -> bool {
        matches!(self, Solution::QuadraticProgram | Solution::LeastSquares)
    }

    /// Short label for logs and CSV files.
    pub fn label(self) -> &'static str {
        match self {
            Solution::Nominal => "nominal",
            Solution::PseudoInverse => "pinv",
            Solution::QuadraticProgram => "qp",
            Solution::LeastSquares => "lsq",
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
    /// `targets[i]`, closest to `u_no`.
    pub(crate) fn apply(
        &mut self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        active: &[usize],
        targets: &[f64],
        u: &mut [f64],
    ) -> Solution {
        u.copy_from_slice(u_no);
        let k = active.len();
        if k == 0 {
            return Solution::Nominal;
        }
        if k <= self.gram.len() && self.pseudo_inverse(outputs, u_no, active, targets, u) {
            return Solution::PseudoInverse;
        }
        if let Some(projection) = project_onto_halfspaces(outputs, u_no, active, targets) {
            u.copy_from_slice(&projection.x);
            return Solution::QuadraticProgram;
        }
        least_squares(outputs, u_no, active, targets, u);
        Solution::LeastSquares
    }

    fn pseudo_inverse(
        &mut self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        active: &[usize],
        targets: &[f64],
        u: &mut [f64],
    ) -> bool {
        let k = active.len();
        let mut gram = std::mem::replace(&mut self.gram[k - 1], DMatrix::zeros(0, 0));
        let rhs = &mut self.rhs[k - 1];
        for (p, &i) in active.iter().enumerate() {
            for (q, &j) in active.iter().enumerate().take(p + 1) {
                let g = dot(outputs.a(i), outputs.a(j));
                gram[(p, q)] = g;
                gram[(q, p)] = g;
            }
            self.diagonal[p] = gram[(p, p)];
            rhs[p] = targets[i] - outputs.pseudo_input(i, u_no);
        }
        // A non-positive or NaN pivot cannot panic here: it only fails the rank test.
        let factor = Cholesky::new_unchecked(gram).unpack_dirty();
        let full_rank = (0..k).all(|p| {
            let pivot = factor[(p, p)];
            pivot.is_finite()
                && self.diagonal[p] > 0.0
                && pivot * pivot > RANK_TOLERANCE * self.diagonal[p]
        });
        let solved = if full_rank {
            let chol = Cholesky::pack_dirty(factor);
            chol.solve_mut(rhs);
            let gram = chol.unpack_dirty();
            self.gram[k - 1] = gram;
            for (p, &i) in active.iter().enumerate() {
                for (uj, aj) in u.iter_mut().zip(outputs.a(i)) {
                    *uj += rhs[p] * aj;
                }
            }
            u.iter().all(|x| x.is_finite())
        } else {
            self.gram[k - 1] = factor;
            false
        };
        solved
    }
}

/// Clarabel's default settings without its progress output (on by default).
pub(crate) fn quiet_settings() -> DefaultSettings<f64> {
    DefaultSettings {
        verbose: false,
        ..DefaultSettings::default()
    }
}

/// The `rows x cols` matrix with entries `entry(row, col)` in Clarabel's
/// compressed-column form, zeros left out.
pub(crate) fn sparse_rows(
    rows: usize,
    cols: usize,
    entry: impl Fn(usize, usize) -> f64,
) -> CscMatrix<f64> {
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
    let solution = &mut solver.solution;
    let solved = matches!(
        solution.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    ) && solution.x.len() == m
        && solution.z.len() == k
        && solution.s.len() == k
        && solution.x.iter().all(|x| x.is_finite());
    solved.then(|| Projection {
        x: std::mem::take(&mut solution.x),
        z: std::mem::take(&mut solution.z),
        s: std::mem::take(&mut solution.s),
    })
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
