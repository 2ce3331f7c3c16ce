//! Every use of Clarabel in the library, in one place: the problems that run once,
//! when a model is built or checked, never at a sample: the feasibility LP that
//! checks Assumption 2 for linear constraints, and for input limits (SPEC 10.3)
//! the braking LP and the face LP. The QPs of a sample (the fallback of
//! corrective control, the bounded QP and the least shortfall of the input
//! limits, the CBF-QP baseline) are the dense solver's ([`crate::dense_qp`]).
//!
//! All of them allocate (problem data and solution).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
    ZeroConeT,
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

/// A side of the box: `u_j <= upper_j` or `-u_j <= -lower_j`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct BoxRow {
    /// The input `j`.
    input: usize,
    /// True for `u_j <= upper_j`, false for `u_j >= lower_j`.
    upper: bool,
}

/// The finite sides of the box `lower <= u <= upper`, as rows.
fn box_rows(lower: &[f64], upper: &[f64]) -> Vec<BoxRow> {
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

/// The braking LP of SPEC 10.3 for one row alone, in closed form:
/// `theta = -min_(u in box) row^T u / |gamma|`, each input at the side of the box
/// that brakes (`+inf` when that side is open, NaN for a zero row).
fn single_braking_scale(row: &[f64], gamma: f64, lower: &[f64], upper: &[f64]) -> f64 {
    let least: f64 = row
        .iter()
        .zip(lower.iter().zip(upper))
        .map(|(&a, (&lo, &hi))| {
            if a > 0.0 {
                a * lo
            } else if a < 0.0 {
                a * hi
            } else {
                0.0
            }
        })
        .sum();
    -least / gamma.abs()
}

/// The braking LP of SPEC 10.3: the largest `theta` such that some `u` in the box
/// gives `rows[p]^T u <= theta gammas[p]` for every row `p`. `+inf` when `theta` is
/// unbounded (the box is open in a direction that brakes every row), `None` on a
/// numerical failure.
///
/// One row alone is the closed form. For several, Clarabel solves the LP in
/// units of the problem, since its tolerances are absolute (a box of `1e-9` gave
/// a `theta` the box cannot give): each input in units of its box (`u_j = s_j
/// v_j`, `s_j` the larger finite side), each row divided by `|gamma_p|` and
/// `theta` in units of the smallest single-row `theta` (an upper bound of the
/// set's), so that the data and the answer are of order one.
pub(crate) fn braking_scale(
    rows: &[&[f64]],
    gammas: &[f64],
    lower: &[f64],
    upper: &[f64],
) -> Option<f64> {
    let m = lower.len();
    if let ([row], [gamma]) = (rows, gammas) {
        let theta = single_braking_scale(row, *gamma, lower, upper);
        return (!theta.is_nan()).then_some(theta);
    }
    let input_scale: Vec<f64> = lower
        .iter()
        .zip(upper)
        .map(|(&lo, &hi)| {
            let side = [lo, hi]
                .into_iter()
                .filter(|v| v.is_finite())
                .fold(0.0_f64, |s, v| s.max(v.abs()));
            if side > 0.0 {
                side
            } else {
                1.0
            }
        })
        .collect();
    let unit = rows
        .iter()
        .zip(gammas)
        .map(|(row, &gamma)| single_braking_scale(row, gamma, lower, upper))
        .filter(|theta| theta.is_finite() && *theta > 0.0)
        .fold(f64::INFINITY, f64::min);
    let unit = if unit.is_finite() { unit } else { 1.0 };
    let sides = box_rows(lower, upper);
    let k = rows.len() + sides.len();
    // Variables (v, theta / unit): minimise -theta.
    let a = sparse_rows(k, m + 1, |row, j| {
        if row < rows.len() {
            if j < m {
                rows[row][j] * input_scale[j] / (gammas[row].abs() * unit)
            } else {
                1.0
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
        let j = side.input;
        if side.upper {
            upper[j] / input_scale[j]
        } else {
            -lower[j] / input_scale[j]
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
            let theta = *solver.solution.x.get(m)? * unit;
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
