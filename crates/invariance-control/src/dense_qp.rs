//! The allocation-free dense solver for the small strictly convex QP of a control
//! sample (SPEC 6a, 10.1, 10.2):
//!
//! ```text
//! min ||u - u_0||^2   s.t.   n_k^T u + b_k <= c_k   (k in the hard rows),
//!                            lower <= u <= upper,
//! ```
//!
//! the QP (16) in inequality form, with the input limits as a box, and its
//! least-shortfall variant (soft rows, below). A few to tens of variables, up to
//! hundreds of rows: the fallback of corrective control (SPEC 4.1), the bounded
//! QP and the least-shortfall command of the input limits (SPEC 10), the CBF-QP
//! baseline and the inequality projection of smooth braking (SPEC 9.4) all call
//! it.
//!
//! ## The method: Goldfarb and Idnani's dual active set, Hessian identity
//!
//! The iterate is always the minimiser of `||u - u_0||^2` on the hyperplanes of an
//! active set `A` of linearly independent rows, with non-negative multipliers
//! (`u = u_0 - N_A lambda`, `lambda >= 0`): dual feasible, starting from `u_0` and
//! `A` empty. A violated row `p` enters: its multiplier grows by `t` while the
//! command moves by `-t z`, `z = (I - Q Q^T) n_p` the part of `n_p` orthogonal to
//! the active rows (`Q R` the QR factorisation of `N_A`), and the active
//! multipliers change by `-t R^-1 Q^T n_p`, which keeps the active rows tight. The
//! step is the smaller of the full step (`p` becomes tight and joins `A`) and the
//! partial step at which an active multiplier reaches zero (that row leaves `A`
//! and `p` is tried again). Each full step strictly raises the dual objective, and
//! the dual objective is fixed by the active set, so no active set recurs: the
//! method stops after finitely many steps, at the unique minimiser (every row
//! holds, `lambda >= 0`: the KKT conditions). The active set only ever holds
//! linearly independent rows, at most `m`.
//!
//! * **Dependent rows.** A row whose `z` vanishes (`||z|| <= sqrt(RANK_TOLERANCE)
//!   ||n_p||`, the rank test of (17)) moves no command: only multipliers move,
//!   until an active row leaves and makes room, or until none can.
//! * **An empty feasible set.** When `z` vanishes and no active multiplier
//!   decreases, `n_p = N_A r` with `r <= 0` is a Farkas certificate that no command
//!   meets `p` together with `A` ([`QpOutcome::Infeasible`]); the command is then
//!   the last iterate and the caller decides (SPEC 10.2: relaxed bounds, then the
//!   least shortfall).
//! * **Warm start.** [`DenseQp::solve`] with `warm_start` starts from the rows of
//!   the last solve's active set that are in the new problem: their equality
//!   projection, with any row whose multiplier comes out negative dropped, is a
//!   dual-feasible start, and on a sample like the last one the method stops
//!   after a step or two.
//! * **The iteration cap.** Every addition, removal and saturation counts; after
//!   [`iteration_limit`] of them the solve stops with
//!   [`QpOutcome::IterationLimit`] (degenerate data on which rounding makes the
//!   method cycle). The report of a sample says so
//!   ([`crate::Report::iteration_limit_reached`]).
//! * **Exact commands.** The steps accumulate rounding, and with a nominal command
//!   much larger than the correction the subtraction `u_0 - t z` cancels (SPEC 6a).
//!   At the end the command is recomputed as the equality projection of `u_0` onto
//!   the active rows, with one step of iterative refinement on the compensated
//!   residuals (as corrective control (17)), inputs at an active box side set to
//!   it exactly; every row is checked against its target tolerance, and a row
//!   that fails restarts the method from there (at most [`REFINEMENT_ROUNDS`]
//!   times, then [`QpOutcome::Inexact`]).
//!
//! All tolerances are relative to the rows' own values: a row is violated when its
//! residual exceeds `VIOLATION_SHARE` of its [`target_tolerance`],
//! `TARGET_TOLERANCE (scale_k + |c_k| + |b_k|)` plus the rounding of its pseudo
//! input at the command, `scale_k` being the unit of the row's values
//! ([`Halfspaces::scale`], `|gamma|` for a constraint), so that a problem scaled by
//! any power of ten takes the same decisions.
//!
//! ## The least shortfall (soft rows, SPEC 10.2)
//!
//! With soft rows the solver finds the command that misses them least: among the
//! commands in the box meeting every hard row, those with the least total missing
//! force `S(u) = sum_k max(0, n_k^T u + b_k - c_k) / ||n_k||`, and among those the
//! closest to `u_0`. It minimises the exact penalty
//! `1/2 ||u - u_0||^2 + W S(u)`: the multiplier of a soft row is capped at
//! `W / ||n_k||`, and a row whose multiplier reaches the cap is *saturated* (it is
//! missed: its force `W n_k / ||n_k||` moves into `u_0`, and the row stays in the
//! problem reversed, `-n_k^T u <= -c_k` with the multiplier `W / ||n_k|| - lambda`,
//! so that it can come back). For a polyhedral penalty the minimiser of the
//! penalty is the least-shortfall command as soon as `W` exceeds the multiplier
//! of the constraint `S(u) <= S*` in the second problem; the solver checks that
//! the result is a minimiser of `S` (the missed rows' unit normals are a
//! combination of the active rows with the signs of an optimality certificate)
//! and raises `W` by [`WEIGHT_STEP`] until it is, at most [`WEIGHT_ROUNDS`]
//! times (where no weight is certified, the last one's minimiser stands). The
//! command is then the equality projection of `u_0` onto its active rows, exact
//! as above.
//!
//! Memory: `m * q + q^2` for the factorisation with `q = min(m, rows)` active rows
//! at most (`q = m` with a box), and a few vectors of length `m` and of the row
//! count; nothing is allocated after [`DenseQp::new`].

use crate::error::Error;
use crate::outputs::{dot, ConstraintOutputs};

/// Smallest admissible `sin^2` of the angle between an active row and the span of
/// the rows before it (the squared diagonal entry of `R` relative to the row's
/// squared norm). Below it the rows count as linearly dependent (Assumption 7
/// fails).
pub const RANK_TOLERANCE: f64 = 1e-10;

/// Relative tolerance on the pseudo input an active constraint gets: the command of
/// a step must give `|a_i^T u + b_i - z_c,i| <= TARGET_TOLERANCE (|gamma_i| +
/// |z_c,i| + |b_i|)`, plus the rounding of the pseudo input at the command up to
/// [`crate::dense_qp::ROUNDING_ALLOWANCE`] of those values
/// ([`crate::dense_qp::target_tolerance`]), for every `i` in `K`, or the step fails
/// with [`Error::TargetNotMet`]. Corrective control (17) meets it by about seven
/// orders on ordinary data.
pub const TARGET_TOLERANCE: f64 = 1e-9;

/// Share of a row's target tolerance beyond which the solver counts it as
/// violated (SPEC 6a): the solution then meets every row with three orders of
/// margin on the check that follows.
pub const VIOLATION_SHARE: f64 = 1e-3;

/// How many times the exact command may restart the method (module docs).
pub const REFINEMENT_ROUNDS: usize = 4;

/// Initial weight of the missing force in the least-shortfall penalty, relative
/// to the size of the problem's commands (module docs, SPEC 10.2).
pub const SLACK_WEIGHT: f64 = 1e3;

/// Factor by which the weight grows when the penalty's minimiser is not yet the
/// least shortfall.
pub const WEIGHT_STEP: f64 = 1e4;

/// How many weights the least-shortfall solve tries.
pub const WEIGHT_ROUNDS: usize = 4;

/// The iteration cap of a solve with `constraints` rows and box sides: every
/// constraint may enter and leave the active set a few times (module docs).
pub fn iteration_limit(constraints: usize) -> usize {
    8 * constraints + 16
}

/// Rows `n_k^T u + b_k` the solver reads, with the unit of their values.
pub trait Halfspaces {
    /// The number of inputs `m`.
    fn input_dim(&self) -> usize;
    /// The number of rows.
    fn row_count(&self) -> usize;
    /// The normal `n_k` (length `m`).
    fn normal(&self, k: usize) -> &[f64];
    /// The offset `b_k`.
    fn offset(&self, k: usize) -> f64;
    /// The unit of row `k`'s values, `> 0`: its tolerances are relative to
    /// `scale_k + |c_k| + |b_k|` (for a constraint `|gamma_k|`, the braking the
    /// plant can always give on it, in units of `y^(r)`).
    fn scale(&self, k: usize) -> f64;
}

impl Halfspaces for ConstraintOutputs {
    fn input_dim(&self) -> usize {
        ConstraintOutputs::input_dim(self)
    }
    fn row_count(&self) -> usize {
        self.len()
    }
    fn normal(&self, k: usize) -> &[f64] {
        self.a(k)
    }
    fn offset(&self, k: usize) -> f64 {
        self.b(k)
    }
    fn scale(&self, k: usize) -> f64 {
        self.gamma(k).abs()
    }
}

/// Rows given as plain data: normals row-major, offsets and units.
#[derive(Clone, Debug, PartialEq)]
pub struct DenseHalfspaces {
    m: usize,
    normals: Vec<f64>,
    offsets: Vec<f64>,
    scales: Vec<f64>,
}

impl DenseHalfspaces {
    /// `normals` row-major (`offsets.len()` rows of `m`), each row's unit in
    /// `scales`.
    ///
    /// # Errors
    /// [`Error::Empty`] for `m = 0`; [`Error::DimensionMismatch`] when the lengths
    /// do not fit; [`Error::NonFinite`] for non-finite data;
    /// [`Error::InvalidParameter`] for a unit that is not `> 0`.
    pub fn new(
        m: usize,
        normals: Vec<f64>,
        offsets: Vec<f64>,
        scales: Vec<f64>,
    ) -> Result<Self, Error> {
        if m == 0 {
            return Err(Error::Empty { what: "input" });
        }
        let rows = offsets.len();
        crate::outputs::check_vector("normals", &normals, rows * m)?;
        crate::outputs::check_vector("offsets", &offsets, rows)?;
        crate::outputs::check_vector("scales", &scales, rows)?;
        if let Some(&bad) = scales.iter().find(|s| **s <= 0.0) {
            return Err(Error::InvalidParameter {
                name: "scale",
                value: bad,
                reason: "the unit of a row must be > 0",
            });
        }
        Ok(Self {
            m,
            normals,
            offsets,
            scales,
        })
    }
}

impl Halfspaces for DenseHalfspaces {
    fn input_dim(&self) -> usize {
        self.m
    }
    fn row_count(&self) -> usize {
        self.offsets.len()
    }
    fn normal(&self, k: usize) -> &[f64] {
        &self.normals[k * self.m..(k + 1) * self.m]
    }
    fn offset(&self, k: usize) -> f64 {
        self.offsets[k]
    }
    fn scale(&self, k: usize) -> f64 {
        self.scales[k]
    }
}

/// One QP: the rows `hard` (and `soft`) of `halfspaces` with their bounds
/// `n_k^T u + b_k <= bounds[k]` (indexed by row), the box `lower <= u <= upper`
/// (empty slices for none; an infinite side is no limit) and the point `nominal`
/// whose closest feasible command is sought.
#[derive(Clone, Copy, Debug)]
pub struct QpProblem<'a, H: ?Sized> {
    /// The rows.
    pub halfspaces: &'a H,
    /// Rows every command must meet.
    pub hard: &'a [usize],
    /// Rows whose total missing force is minimised first (module docs); empty
    /// for the plain QP.
    pub soft: &'a [usize],
    /// `c_k`, indexed by row (length `halfspaces.row_count()`).
    pub bounds: &'a [f64],
    /// Lower sides of the box, one per input, or empty.
    pub lower: &'a [f64],
    /// Upper sides of the box, one per input, or empty.
    pub upper: &'a [f64],
    /// `u_0`.
    pub nominal: &'a [f64],
}

/// How a solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QpOutcome {
    /// The command is the solution: every hard row and the box hold within their
    /// target tolerance (and the soft rows are missed least).
    Solved,
    /// No command in the box meets every hard row (a Farkas certificate, module
    /// docs). The command holds the last iterate, inside the box.
    Infeasible,
    /// The iteration cap bound first ([`iteration_limit`]); the command holds the
    /// last iterate, inside the box.
    IterationLimit,
    /// Solved, but a row still misses its bound beyond its target tolerance after
    /// the refinement rounds: the correction is below the rounding of the
    /// command's other components (SPEC 6a). The command holds that point.
    Inexact,
    /// The data overflowed; the command holds `u_0`.
    NotFinite,
}

/// A constraint of the solver: a row or a side of the box, in the order rows,
/// then per input its upper and its lower side.
type Id = usize;

/// Buffers of the dense QP for `m` inputs and up to `rows` rows, allocated once.
#[derive(Clone, Debug)]
pub struct DenseQp {
    m: usize,
    rows: usize,
    /// Largest active set: `min(m, rows)`, or `m` with a box.
    capacity: usize,
    active: Vec<Id>,
    duals: Vec<f64>,
    /// `Q`, `m x capacity`, column-major.
    basis: Vec<f64>,
    /// `R`, `capacity x capacity`, column-major, upper triangular.
    r: Vec<f64>,
    /// Per constraint: in this problem, soft, reversed (saturated), active.
    member: Vec<bool>,
    /// The constraints of this problem in increasing id order: the scans visit
    /// these alone, in the order of a scan over every id, so a problem of a few
    /// rows out of hundreds costs a few rows' work per iteration.
    members: Vec<Id>,
    soft: Vec<bool>,
    reversed: Vec<bool>,
    is_active: Vec<bool>,
    /// Per row: `||n_k||` for the rows of the problem.
    norm: Vec<f64>,
    x: Vec<f64>,
    /// The effective `u_0`: the nominal command minus the forces of saturated rows.
    center: Vec<f64>,
    z: Vec<f64>,
    work: Vec<f64>,
    d: Vec<f64>,
    direction: Vec<f64>,
    /// The active set of the last solve, for a warm start.
    previous: Vec<Id>,
    iterations: usize,
    limit: usize,
    /// A cap set by [`DenseQp::set_iteration_limit`] instead of [`iteration_limit`].
    limit_override: Option<usize>,
    /// The weight `W` of the missing force (least shortfall).
    weight: f64,
}

/// `sqrt(RANK_TOLERANCE)`: the smallest sine between a row and the span of the
/// active rows (the rank test of (17)).
fn rank_sine() -> f64 {
    RANK_TOLERANCE.sqrt()
}

impl DenseQp {
    /// Buffers for `m` inputs and up to `rows` rows, with room for the box's
    /// `2 m` sides when `with_box`.
    pub fn new(m: usize, rows: usize, with_box: bool) -> Self {
        let capacity = if with_box { m } else { m.min(rows) };
        let ids = rows + 2 * m;
        Self {
            m,
            rows,
            capacity,
            active: Vec::with_capacity(capacity),
            duals: Vec::with_capacity(capacity),
            basis: vec![0.0; m * capacity],
            r: vec![0.0; capacity * capacity],
            member: vec![false; ids],
            members: Vec::with_capacity(ids),
            soft: vec![false; ids],
            reversed: vec![false; ids],
            is_active: vec![false; ids],
            norm: vec![0.0; rows],
            x: vec![0.0; m],
            center: vec![0.0; m],
            z: vec![0.0; m],
            work: vec![0.0; m],
            d: vec![0.0; capacity],
            direction: vec![0.0; capacity],
            previous: Vec::with_capacity(capacity),
            iterations: 0,
            limit: 0,
            limit_override: None,
            weight: 0.0,
        }
    }

    /// The input dimension the buffers are for.
    pub fn input_dim(&self) -> usize {
        self.m
    }

    /// The number of rows the buffers are for.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Whether the buffers have room for a box.
    pub fn has_box_room(&self) -> bool {
        self.capacity == self.m
    }

    /// The rows active at the last solution (tight, non-negative multipliers),
    /// in the order they entered; box sides are not listed.
    pub fn active_rows(&self) -> impl Iterator<Item = usize> + '_ {
        self.active.iter().copied().filter(|&id| id < self.rows)
    }

    /// Whether row `k` is active at the last solution.
    pub fn is_active_row(&self, k: usize) -> bool {
        k < self.rows && self.is_active[k]
    }

    /// Whether soft row `k` was missed (saturated) at the last solution.
    pub fn is_missed_row(&self, k: usize) -> bool {
        k < self.rows && self.soft[k] && self.reversed[k] && !self.is_active[k]
    }

    /// Additions, removals and saturations of the last solve.
    pub fn iterations(&self) -> usize {
        self.iterations
    }

    /// Replaces the iteration cap of every solve by `limit` (`None`: back to
    /// [`iteration_limit`] of the problem's size), for a tighter bound on the time
    /// of a sample.
    pub fn set_iteration_limit(&mut self, limit: Option<usize>) {
        self.limit_override = limit;
    }

    /// Forgets the active set kept for a warm start.
    pub fn forget(&mut self) {
        self.previous.clear();
    }

    /// Solves `problem` into `u` (module docs), from the last active set when
    /// `warm_start`.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] when the problem does not fit the buffers or
    /// `u`; [`Error::NonFinite`] for a non-finite nominal command or bound of a
    /// row in the problem; [`Error::InvalidInputLimits`] for a box with NaN or
    /// `lower > upper`.
    pub fn solve<H: Halfspaces + ?Sized>(
        &mut self,
        problem: &QpProblem<'_, H>,
        warm_start: bool,
        u: &mut [f64],
    ) -> Result<QpOutcome, Error> {
        self.validate(problem, u)?;
        let outcome = if problem.soft.is_empty() {
            self.solve_once(problem, warm_start)
        } else {
            self.least_shortfall(problem)
        };
        match outcome {
            QpOutcome::NotFinite => {
                u.copy_from_slice(problem.nominal);
                self.clear_active();
                self.previous.clear();
            }
            _ => {
                u.copy_from_slice(&self.x);
                self.previous.clear();
                self.previous.extend_from_slice(&self.active);
            }
        }
        Ok(outcome)
    }

    fn validate<H: Halfspaces + ?Sized>(
        &self,
        problem: &QpProblem<'_, H>,
        u: &[f64],
    ) -> Result<(), Error> {
        let h = problem.halfspaces;
        let mismatch = |what, expected, got| {
            if expected == got {
                Ok(())
            } else {
                Err(Error::DimensionMismatch {
                    what,
                    expected,
                    got,
                })
            }
        };
        if self.m == 0 {
            return Err(Error::Empty { what: "input" });
        }
        mismatch("qp inputs", self.m, h.input_dim())?;
        mismatch("u", self.m, u.len())?;
        crate::outputs::check_vector("nominal", problem.nominal, self.m)?;
        if h.row_count() > self.rows {
            return Err(Error::DimensionMismatch {
                what: "qp rows (at most the rows the solver was built for)",
                expected: self.rows,
                got: h.row_count(),
            });
        }
        mismatch("qp bounds", h.row_count(), problem.bounds.len())?;
        for &k in problem.hard.iter().chain(problem.soft) {
            if k >= h.row_count() {
                return Err(Error::DimensionMismatch {
                    what: "qp row index",
                    expected: h.row_count(),
                    got: k,
                });
            }
            if !problem.bounds[k].is_finite() {
                return Err(Error::NonFinite {
                    what: "qp bounds",
                    index: k,
                    value: problem.bounds[k],
                });
            }
        }
        if !(problem.lower.is_empty() && problem.upper.is_empty()) {
            if self.capacity < self.m {
                return Err(Error::DimensionMismatch {
                    what: "qp box (the solver was built without room for one)",
                    expected: 0,
                    got: problem.lower.len(),
                });
            }
            mismatch("qp box lower", self.m, problem.lower.len())?;
            mismatch("qp box upper", self.m, problem.upper.len())?;
            for (input, (&lower, &upper)) in problem.lower.iter().zip(problem.upper).enumerate() {
                if !(lower <= upper && lower < f64::INFINITY && upper > f64::NEG_INFINITY) {
                    return Err(Error::InvalidInputLimits {
                        input,
                        lower,
                        upper,
                    });
                }
            }
        }
        Ok(())
    }

    fn clear_active(&mut self) {
        for &id in &self.active {
            self.is_active[id] = false;
        }
        self.active.clear();
        self.duals.clear();
    }

    /// Marks the constraints of `problem` and resets the iterate to `u_0`.
    fn begin<H: Halfspaces + ?Sized>(&mut self, problem: &QpProblem<'_, H>) {
        self.clear_active();
        self.member.fill(false);
        self.soft.fill(false);
        self.reversed.fill(false);
        let h = problem.halfspaces;
        for (&k, soft) in problem
            .hard
            .iter()
            .map(|k| (k, false))
            .chain(problem.soft.iter().map(|k| (k, true)))
        {
            self.member[k] = true;
            self.soft[k] = soft;
            self.norm[k] = dot(h.normal(k), h.normal(k)).sqrt();
        }
        self.members.clear();
        self.members.extend(problem.hard.iter().chain(problem.soft));
        // In place, within the capacity: no allocation.
        self.members.sort_unstable();
        self.members.dedup();
        for j in 0..problem.lower.len() {
            let (upper, lower) = (self.upper_id(j), self.lower_id(j));
            self.member[upper] = problem.upper[j].is_finite();
            self.member[lower] = problem.lower[j].is_finite();
            // Box ids follow every row id, upper before lower.
            for id in [upper, lower] {
                if self.member[id] {
                    self.members.push(id);
                }
            }
        }
        let constraints = self.members.len();
        self.limit = self
            .limit_override
            .unwrap_or_else(|| iteration_limit(constraints));
        self.iterations = 0;
        self.center.copy_from_slice(problem.nominal);
        self.x.copy_from_slice(problem.nominal);
    }

    fn upper_id(&self, j: usize) -> Id {
        self.rows + 2 * j
    }

    fn lower_id(&self, j: usize) -> Id {
        self.rows + 2 * j + 1
    }

    /// `(input, upper side)` of a box id.
    fn side(&self, id: Id) -> (usize, bool) {
        let s = id - self.rows;
        (s / 2, s.is_multiple_of(2))
    }

    /// The sign of a constraint's normal as the solver uses it (a saturated soft
    /// row is reversed).
    fn orientation(&self, id: Id) -> f64 {
        if self.reversed[id] {
            -1.0
        } else {
            1.0
        }
    }

    /// `||n||` of a constraint.
    fn normal_norm(&self, id: Id) -> f64 {
        if id < self.rows {
            self.norm[id]
        } else {
            1.0
        }
    }

    /// The oriented normal of `id` into `out`.
    fn load_normal<H: Halfspaces + ?Sized>(&self, h: &H, id: Id, out: &mut [f64]) {
        if id < self.rows {
            let sign = self.orientation(id);
            for (o, n) in out.iter_mut().zip(h.normal(id)) {
                *o = sign * n;
            }
        } else {
            out.fill(0.0);
            let (j, upper) = self.side(id);
            out[j] = if upper { 1.0 } else { -1.0 };
        }
    }

    /// `v += alpha n_id` (oriented).
    fn add_normal<H: Halfspaces + ?Sized>(&self, h: &H, id: Id, alpha: f64, v: &mut [f64]) {
        if id < self.rows {
            let scaled = alpha * self.orientation(id);
            for (vj, n) in v.iter_mut().zip(h.normal(id)) {
                *vj += scaled * n;
            }
        } else {
            let (j, upper) = self.side(id);
            v[j] += if upper { alpha } else { -alpha };
        }
    }

    /// The oriented residual `n^T u + b - c` of `id` and its tolerance, in one pass
    /// over the row: the plain residual where it is farther than its rounding
    /// from `share` of the tolerance (then it decides as the exact one would),
    /// the compensated one otherwise.
    fn residual_and_tolerance<H: Halfspaces + ?Sized>(
        &self,
        problem: &QpProblem<'_, H>,
        id: Id,
        u: &[f64],
        share: f64,
    ) -> (f64, f64) {
        if id < self.rows {
            let h = problem.halfspaces;
            let bound = problem.bounds[id];
            let pass = RowPass::new(h, id, u, bound);
            let tolerance = pass.tolerance(h, id, bound);
            let residual = if pass.decides(share * tolerance) {
                pass.plain
            } else {
                residual(h, id, u, bound)
            };
            (self.orientation(id) * residual, tolerance)
        } else {
            let (j, upper) = self.side(id);
            let (residual, bound) = if upper {
                (u[j] - problem.upper[j], problem.upper[j])
            } else {
                (problem.lower[j] - u[j], problem.lower[j])
            };
            (residual, BOX_TOLERANCE * (bound.abs() + u[j].abs()))
        }
    }

    /// The constraint of the problem outside `A` farthest beyond its half-space,
    /// among those violated beyond their share of the tolerance.
    fn most_violated<H: Halfspaces + ?Sized>(&self, problem: &QpProblem<'_, H>) -> Option<Id> {
        let mut worst = None;
        let mut worst_distance = 0.0;
        for &id in &self.members {
            if self.is_active[id] {
                continue;
            }
            let share = if id < self.rows { VIOLATION_SHARE } else { 1.0 };
            let (residual, tolerance) = self.residual_and_tolerance(problem, id, &self.x, share);
            let threshold = share * tolerance;
            if residual.is_nan() {
                return Some(id);
            }
            if residual > threshold {
                let distance = residual / self.normal_norm(id);
                if distance > worst_distance {
                    worst = Some(id);
                    worst_distance = distance;
                }
            }
        }
        worst
    }

    /// `d = Q^T n` and `z = n - Q d` for the normal `n` of `id`, in place in `z`
    /// (classical Gram-Schmidt, repeated once where the first pass cancelled
    /// more than a factor `sqrt(2)` of the normal: "twice is enough", Giraud et
    /// al.); returns `||z||`.
    fn orthogonalize<H: Halfspaces + ?Sized>(&mut self, h: &H, id: Id) -> f64 {
        let q = self.active.len();
        let m = self.m;
        let mut z = std::mem::take(&mut self.z);
        self.load_normal(h, id, &mut z);
        let before = dot(&z, &z);
        self.d[..q].fill(0.0);
        let mut norm2 = before;
        for pass in 0..2 {
            if q == 0 || (pass == 1 && norm2 > 0.5 * before) {
                break;
            }
            for (k, column) in self.basis.chunks_exact(m).take(q).enumerate() {
                let c = dot(column, &z);
                self.d[k] += c;
                for (zj, qj) in z.iter_mut().zip(column) {
                    *zj -= c * qj;
                }
            }
            norm2 = dot(&z, &z);
        }
        self.z = z;
        norm2.sqrt()
    }

    /// Appends `id` to `A` with multiplier `dual`, from `d` and `z` of
    /// [`Self::orthogonalize`] (`||z|| = norm > 0`).
    fn append(&mut self, id: Id, dual: f64, norm: f64) {
        let q = self.active.len();
        let (m, c) = (self.m, self.capacity);
        for (b, zj) in self.basis[q * m..(q + 1) * m].iter_mut().zip(&self.z) {
            *b = zj / norm;
        }
        self.r[q * c..q * c + q].copy_from_slice(&self.d[..q]);
        self.r[q * c + q] = norm;
        self.active.push(id);
        self.duals.push(dual);
        self.is_active[id] = true;
    }

    /// Removes the active constraint at `position`: its column leaves `R`, and
    /// Givens rotations restore the triangle (applied to `Q` as well).
    fn remove(&mut self, position: usize) {
        let q = self.active.len();
        let (m, c) = (self.m, self.capacity);
        let id = self.active.remove(position);
        self.duals.remove(position);
        self.is_active[id] = false;
        for col in position..q - 1 {
            for row in 0..=col + 1 {
                self.r[col * c + row] = self.r[(col + 1) * c + row];
            }
        }
        for k in position..q - 1 {
            let (a, b) = (self.r[k * c + k], self.r[k * c + k + 1]);
            let rho = a.hypot(b);
            if rho == 0.0 {
                continue;
            }
            let (cos, sin) = (a / rho, b / rho);
            for col in k..q - 1 {
                let (x, y) = (self.r[col * c + k], self.r[col * c + k + 1]);
                self.r[col * c + k] = cos * x + sin * y;
                self.r[col * c + k + 1] = -sin * x + cos * y;
            }
            self.r[k * c + k + 1] = 0.0;
            for j in 0..m {
                let (x, y) = (self.basis[k * m + j], self.basis[(k + 1) * m + j]);
                self.basis[k * m + j] = cos * x + sin * y;
                self.basis[(k + 1) * m + j] = -sin * x + cos * y;
            }
        }
        for col in 0..q - 1 {
            self.r[col * c + q - 1] = 0.0;
        }
    }

    /// `R y = v` in place, over the first `q` entries.
    fn solve_r(&self, v: &mut [f64]) {
        let q = self.active.len();
        let c = self.capacity;
        for row in (0..q).rev() {
            let mut s = v[row];
            for (col, vc) in v.iter().enumerate().take(q).skip(row + 1) {
                s -= self.r[col * c + row] * vc;
            }
            v[row] = s / self.r[row * c + row];
        }
    }

    /// `R^T y = v` in place, over the first `q` entries.
    fn solve_rt(&self, v: &mut [f64]) {
        let q = self.active.len();
        let c = self.capacity;
        for row in 0..q {
            let column = &self.r[row * c..row * c + row];
            let s = v[row] - dot(column, &v[..row]);
            v[row] = s / self.r[row * c + row];
        }
    }

    /// Adds the constraints of the last active set that are in this problem to
    /// the factorisation (a warm start), skipping any that fail the rank test.
    fn warm_start<H: Halfspaces + ?Sized>(&mut self, h: &H) {
        let previous = std::mem::take(&mut self.previous);
        for &id in &previous {
            if !self.member[id] || self.is_active[id] || self.active.len() == self.capacity {
                continue;
            }
            let norm = self.orthogonalize(h, id);
            if norm > rank_sine() * self.normal_norm(id) && norm.is_finite() {
                self.append(id, 0.0, norm);
            }
        }
        self.previous = previous;
    }

    /// The exact minimiser on the active rows' hyperplanes,
    /// `x = center + Q R^-T (c_A - N_A^T center)` with one refinement step on the
    /// compensated residuals, and its multipliers; a row whose multiplier is
    /// negative (or, soft, above its cap) leaves until none is. False on
    /// overflow.
    fn settle<H: Halfspaces + ?Sized>(&mut self, problem: &QpProblem<'_, H>) -> Option<bool> {
        loop {
            let clean = self.project(problem)?;
            // Multipliers lambda = R^-1 Q^T (center - x).
            let q = self.active.len();
            let m = self.m;
            for j in 0..m {
                self.work[j] = self.center[j] - self.x[j];
            }
            let force = dot(&self.work, &self.work).sqrt();
            for k in 0..q {
                self.direction[k] = dot(&self.basis[k * m..(k + 1) * m], &self.work);
            }
            let mut direction = std::mem::take(&mut self.direction);
            self.solve_r(&mut direction);
            self.direction = direction;
            let mut worst = None;
            let mut worst_excess = 0.0;
            for k in 0..q {
                let id = self.active[k];
                let dual = self.direction[k];
                self.duals[k] = dual;
                let norm = self.normal_norm(id);
                let tolerance = DUAL_TOLERANCE * force;
                let (excess, at_cap) = if -dual * norm > tolerance {
                    (-dual * norm, false)
                } else if self.soft[id] && (dual - self.weight / norm) * norm > tolerance {
                    ((dual - self.weight / norm) * norm, true)
                } else {
                    continue;
                };
                if excess > worst_excess {
                    worst = Some((k, at_cap));
                    worst_excess = excess;
                }
            }
            let Some((k, at_cap)) = worst else {
                return Some(clean);
            };
            if at_cap {
                self.saturate(problem.halfspaces, self.active[k]);
            }
            self.remove(k);
        }
    }

    /// `x` = the equality projection of `center` onto the active rows,
    /// `x = center + Q R^-T (c_A - N_A^T center)`, then one step of iterative
    /// refinement on the compensated residuals where a row misses its bound
    /// beyond its share of the tolerance (SPEC 6a); box sides exact. `None` on
    /// overflow, else whether every active row met its bound within that share
    /// without the refinement (then no check of the point needs a residual).
    fn project<H: Halfspaces + ?Sized>(&mut self, problem: &QpProblem<'_, H>) -> Option<bool> {
        let q = self.active.len();
        self.x.copy_from_slice(&self.center);
        if q == 0 {
            return self.x.iter().all(|v| v.is_finite()).then_some(true);
        }
        for k in 0..q {
            let id = self.active[k];
            self.direction[k] = -self.plain_oriented_residual(problem, id, &self.center);
        }
        self.step_along_basis();
        let mut clean = true;
        for k in 0..q {
            let id = self.active[k];
            let residual = if id < self.rows {
                let h = problem.halfspaces;
                let bound = problem.bounds[id];
                let pass = RowPass::new(h, id, &self.x, bound);
                let share = VIOLATION_SHARE * pass.tolerance(h, id, bound);
                if pass.decides(share) && pass.plain.abs() <= share {
                    pass.plain
                } else {
                    clean = false;
                    residual(h, id, &self.x, bound)
                }
            } else {
                let (j, upper) = self.side(id);
                if upper {
                    self.x[j] - problem.upper[j]
                } else {
                    problem.lower[j] - self.x[j]
                }
            };
            self.direction[k] = -self.orientation(id) * residual;
        }
        if !clean {
            self.step_along_basis();
        }
        for &id in &self.active {
            if id >= self.rows {
                let (j, upper) = self.side(id);
                self.x[j] = if upper {
                    problem.upper[j]
                } else {
                    problem.lower[j]
                };
            }
        }
        self.x.iter().all(|v| v.is_finite()).then_some(clean)
    }

    /// `x += Q R^-T v` for `v` in the first `q` entries of `direction`.
    fn step_along_basis(&mut self) {
        let q = self.active.len();
        let mut direction = std::mem::take(&mut self.direction);
        self.solve_rt(&mut direction);
        for (column, step) in self.basis.chunks_exact(self.m).zip(&direction[..q]) {
            for (xj, qj) in self.x.iter_mut().zip(column) {
                *xj += step * qj;
            }
        }
        self.direction = direction;
    }

    /// Corrective control (17) on `rows` as equalities: `u = u_no + N^+ (c -
    /// N^T u_no - b)` with `N^+ = Q R^-T` from the QR factorisation of the rows
    /// (its conditioning is that of the rows, not of their Gram matrix), refined
    /// once on the compensated residuals where needed. `None`, with `u`
    /// untouched, when there are more rows than inputs (Assumption 5) or a row
    /// fails the rank test of [`RANK_TOLERANCE`] against those before it
    /// (Assumption 7); else whether every row met its bound within a thousandth
    /// of its tolerance without refinement (the point then needs no check).
    pub(crate) fn equality_projection<H: Halfspaces + ?Sized>(
        &mut self,
        h: &H,
        rows: &[usize],
        bounds: &[f64],
        nominal: &[f64],
        u: &mut [f64],
    ) -> Option<bool> {
        if rows.len() > self.capacity || nominal.len() != self.m || u.len() != self.m {
            return None;
        }
        let problem = QpProblem {
            halfspaces: h,
            hard: rows,
            soft: &[],
            bounds,
            lower: &[],
            upper: &[],
            nominal,
        };
        self.clear_active();
        for &k in rows {
            if k >= self.rows {
                return None;
            }
            self.reversed[k] = false;
            self.norm[k] = dot(h.normal(k), h.normal(k)).sqrt();
            let norm = self.orthogonalize(h, k);
            if !(norm > rank_sine() * self.norm[k] && norm.is_finite()) {
                self.clear_active();
                return None;
            }
            self.append(k, 0.0, norm);
        }
        self.center.copy_from_slice(nominal);
        let clean = self.project(&problem);
        u.copy_from_slice(&self.x);
        Some(clean.unwrap_or(false))
    }

    fn plain_oriented_residual<H: Halfspaces + ?Sized>(
        &self,
        problem: &QpProblem<'_, H>,
        id: Id,
        u: &[f64],
    ) -> f64 {
        if id < self.rows {
            let h = problem.halfspaces;
            self.orientation(id) * plain_residual(h, id, u, problem.bounds[id])
        } else {
            let (j, upper) = self.side(id);
            if upper {
                u[j] - problem.upper[j]
            } else {
                problem.lower[j] - u[j]
            }
        }
    }

    fn compensated_oriented_residual<H: Halfspaces + ?Sized>(
        &self,
        problem: &QpProblem<'_, H>,
        id: Id,
        u: &[f64],
    ) -> f64 {
        if id < self.rows {
            let h = problem.halfspaces;
            self.orientation(id) * residual(h, id, u, problem.bounds[id])
        } else {
            self.plain_oriented_residual(problem, id, u)
        }
    }

    /// Moves the force of soft row `id` at its cap into the center and reverses
    /// it (module docs); the iterate does not move.
    fn saturate<H: Halfspaces + ?Sized>(&mut self, h: &H, id: Id) {
        let cap = self.weight / self.normal_norm(id);
        let mut center = std::mem::take(&mut self.center);
        self.add_normal(h, id, -cap, &mut center);
        self.center = center;
        self.reversed[id] = !self.reversed[id];
    }

    /// The method from the current dual-feasible iterate (module docs).
    fn iterate<H: Halfspaces + ?Sized>(&mut self, problem: &QpProblem<'_, H>) -> QpOutcome {
        let h = problem.halfspaces;
        loop {
            let Some(p) = self.most_violated(problem) else {
                return QpOutcome::Solved;
            };
            let mut dual_p = 0.0;
            loop {
                if self.iterations >= self.limit {
                    return QpOutcome::IterationLimit;
                }
                self.iterations += 1;
                let norm_p = self.normal_norm(p);
                let z_norm = self.orthogonalize(h, p);
                let q = self.active.len();
                self.direction[..q].copy_from_slice(&self.d[..q]);
                let mut direction = std::mem::take(&mut self.direction);
                self.solve_r(&mut direction);
                self.direction = direction;
                let dependent = z_norm.is_nan() || z_norm <= rank_sine() * norm_p;
                let violation = self.plain_oriented_residual(problem, p, &self.x);
                let full = if dependent {
                    f64::INFINITY
                } else {
                    violation.max(0.0) / (z_norm * z_norm)
                };
                let largest = self.direction[..q]
                    .iter()
                    .fold(0.0_f64, |s, v| s.max(v.abs()));
                let mut partial = f64::INFINITY;
                // The active constraint that blocks first, and whether it does so
                // at its cap (a soft row that saturates) or at zero (it leaves).
                let mut blocking = None;
                for k in 0..q {
                    let r = self.direction[k];
                    let id = self.active[k];
                    let (t, at_cap) = if r > DIRECTION_TOLERANCE * largest {
                        (self.duals[k].max(0.0) / r, false)
                    } else if self.soft[id] && r < -DIRECTION_TOLERANCE * largest {
                        let cap = self.weight / self.normal_norm(id);
                        ((cap - self.duals[k]).max(0.0) / -r, true)
                    } else {
                        continue;
                    };
                    if t < partial {
                        partial = t;
                        blocking = Some((k, at_cap));
                    }
                }
                let entering_cap = if self.soft[p] {
                    (self.weight / norm_p - dual_p).max(0.0)
                } else {
                    f64::INFINITY
                };
                let t = full.min(partial).min(entering_cap);
                if t == f64::INFINITY {
                    return QpOutcome::Infeasible;
                }
                if !t.is_finite() {
                    return QpOutcome::NotFinite;
                }
                if !dependent {
                    for (xj, zj) in self.x.iter_mut().zip(&self.z) {
                        *xj -= t * zj;
                    }
                }
                for k in 0..q {
                    self.duals[k] -= t * self.direction[k];
                }
                dual_p += t;
                if !self.x.iter().all(|v| v.is_finite()) {
                    return QpOutcome::NotFinite;
                }
                if t == full {
                    // The factorisation of A is unchanged since d and z were
                    // computed for p.
                    self.append(p, dual_p, z_norm);
                    break;
                }
                if t == entering_cap {
                    self.saturate(h, p);
                    break;
                }
                if let Some((k, at_cap)) = blocking {
                    if at_cap {
                        self.saturate(h, self.active[k]);
                    }
                    self.remove(k);
                }
            }
        }
    }

    /// Whether every hard row, every soft row that is not saturated, and the box
    /// hold at `x` within their target tolerance (saturated rows are missed by
    /// design and checked for the reverse side only within the same tolerance).
    fn holds<H: Halfspaces + ?Sized>(&self, problem: &QpProblem<'_, H>) -> bool {
        self.members.iter().all(|&id| {
            let (residual, tolerance) = self.residual_and_tolerance(problem, id, &self.x, 1.0);
            !(residual.is_nan() || residual > tolerance)
        })
    }

    /// The plain QP or one weight of the penalty: the method, then the exact
    /// command, restarting where rounding left a row violated.
    fn solve_once<H: Halfspaces + ?Sized>(
        &mut self,
        problem: &QpProblem<'_, H>,
        warm_start: bool,
    ) -> QpOutcome {
        self.begin(problem);
        if warm_start {
            self.warm_start(problem.halfspaces);
        }
        self.run(problem)
    }

    fn run<H: Halfspaces + ?Sized>(&mut self, problem: &QpProblem<'_, H>) -> QpOutcome {
        let Some(mut clean) = self.settle(problem) else {
            return QpOutcome::NotFinite;
        };
        for _ in 0..REFINEMENT_ROUNDS {
            let steps = self.iterations;
            let outcome = self.iterate(problem);
            if outcome == QpOutcome::NotFinite {
                return outcome;
            }
            if outcome == QpOutcome::Solved && self.iterations == steps && clean {
                // The settled point met its active rows within a thousandth of
                // their tolerance and violates no other row beyond that: it is
                // the solution, and it holds.
                self.clip(problem);
                return QpOutcome::Solved;
            }
            let Some(settled) = self.settle(problem) else {
                return QpOutcome::NotFinite;
            };
            clean = settled;
            // Clipping only ends a solve: in between it would move the iterate
            // off the hyperplanes of its active rows, which the method no longer
            // checks (a violated box side enters as a row instead).
            if outcome != QpOutcome::Solved {
                self.clip(problem);
                return outcome;
            }
            if self.holds(problem) {
                self.clip(problem);
                return QpOutcome::Solved;
            }
        }
        self.clip(problem);
        QpOutcome::Inexact
    }

    /// Clips the iterate to the box.
    fn clip<H: Halfspaces + ?Sized>(&mut self, problem: &QpProblem<'_, H>) {
        for (j, x) in self.x.iter_mut().enumerate() {
            if let (Some(&lo), Some(&hi)) = (problem.lower.get(j), problem.upper.get(j)) {
                *x = x.clamp(lo, hi);
            }
        }
    }

    /// The least-shortfall command (module docs): the penalty at growing weights
    /// until its minimiser minimises the total missing force, then the exact
    /// projection of the nominal command onto the active rows.
    fn least_shortfall<H: Halfspaces + ?Sized>(&mut self, problem: &QpProblem<'_, H>) -> QpOutcome {
        let h = problem.halfspaces;
        // The size of the problem's commands: the nominal one, the box, and the
        // force each soft row needs from rest.
        let mut size = problem.nominal.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
        for (&lo, &hi) in problem.lower.iter().zip(problem.upper) {
            for side in [lo, hi] {
                if side.is_finite() {
                    size = size.max(side.abs());
                }
            }
        }
        for &k in problem.soft {
            let norm = dot(h.normal(k), h.normal(k)).sqrt();
            if norm > 0.0 {
                size = size.max((problem.bounds[k] - h.offset(k)).abs() / norm);
            }
        }
        let mut weight = SLACK_WEIGHT * size;
        if weight.is_nan() || weight <= 0.0 {
            weight = f64::MIN_POSITIVE;
        }
        let mut outcome = QpOutcome::NotFinite;
        for round in 0..WEIGHT_ROUNDS {
            if !weight.is_finite() {
                break;
            }
            self.weight = weight;
            outcome = self.solve_once(problem, false);
            match outcome {
                QpOutcome::Solved | QpOutcome::Inexact => {}
                other => return other,
            }
            if self.least_missing_force(problem) || round + 1 == WEIGHT_ROUNDS {
                break;
            }
            weight *= WEIGHT_STEP;
        }
        if !matches!(outcome, QpOutcome::Solved | QpOutcome::Inexact) {
            return outcome;
        }
        // The least-shortfall command is the projection of the nominal command
        // onto the active rows (module docs): the saturated forces are absorbed
        // by the active multipliers.
        self.center.copy_from_slice(problem.nominal);
        if self.project(problem).is_none() {
            return QpOutcome::NotFinite;
        }
        self.clip(problem);
        let hard_hold = self.members.iter().all(|&id| {
            if self.soft.get(id).copied().unwrap_or(false) {
                return true;
            }
            let residual = self.compensated_oriented_residual(problem, id, &self.x);
            let tolerance = if id < self.rows {
                target_tolerance(h, id, problem.bounds[id], &self.x)
            } else {
                let (j, upper) = self.side(id);
                let bound = if upper {
                    problem.upper[j]
                } else {
                    problem.lower[j]
                };
                BOX_TOLERANCE * (bound.abs() + self.x[j].abs())
            };
            residual <= tolerance
        });
        if hard_hold {
            outcome
        } else {
            QpOutcome::Inexact
        }
    }

    /// Whether the iterate minimises the total missing force: the unit normals of
    /// the saturated rows are `-sum_A beta_k n_k` with `beta_k >= 0` for the hard
    /// rows and box sides and `beta_k ||n_k|| in [0, 1]` (in the row's
    /// orientation) for the active soft rows, an optimality certificate of the
    /// first problem (module docs).
    fn least_missing_force<H: Halfspaces + ?Sized>(&mut self, problem: &QpProblem<'_, H>) -> bool {
        let h = problem.halfspaces;
        let m = self.m;
        // g = sum of the unit normals of the missed rows.
        self.work.fill(0.0);
        let mut missed = 0usize;
        for &k in self.members.iter().take_while(|&&k| k < self.rows) {
            if self.soft[k] && self.reversed[k] && !self.is_active[k] {
                let norm = self.norm[k];
                for (w, n) in self.work.iter_mut().zip(h.normal(k)) {
                    *w += n / norm;
                }
                missed += 1;
            }
        }
        if missed == 0 {
            return true;
        }
        let q = self.active.len();
        // The part of g outside the span of the active rows, twice orthogonalised.
        self.z.copy_from_slice(&self.work);
        self.direction[..q].fill(0.0);
        for _ in 0..2 {
            for k in 0..q {
                let column = &self.basis[k * m..(k + 1) * m];
                let c = dot(column, &self.z);
                self.direction[k] -= c;
                for (o, qj) in self.z.iter_mut().zip(column) {
                    *o -= c * qj;
                }
            }
        }
        let outside = dot(&self.z, &self.z).sqrt();
        if outside.is_nan() || outside > CERTIFICATE_TOLERANCE * missed as f64 {
            return false;
        }
        let mut direction = std::mem::take(&mut self.direction);
        self.solve_r(&mut direction);
        self.direction = direction;
        (0..q).all(|k| {
            let id = self.active[k];
            let beta = self.direction[k];
            if id < self.rows && self.soft[id] {
                let theta = beta * self.orientation(id) * self.norm[id];
                (-CERTIFICATE_TOLERANCE..=1.0 + CERTIFICATE_TOLERANCE).contains(&theta)
            } else {
                beta * self.normal_norm(id) >= -CERTIFICATE_TOLERANCE
            }
        })
    }
}

/// Relative tolerance of a box side: a few roundings of its values.
const BOX_TOLERANCE: f64 = 4.0 * f64::EPSILON;

/// Relative size below which an entry of the dual direction counts as zero.
const DIRECTION_TOLERANCE: f64 = 1e-13;

/// A multiplier is negative when its force is below `-DUAL_TOLERANCE` times the
/// total force `||center - x||`.
const DUAL_TOLERANCE: f64 = 1e-12;

/// Tolerance of the least-shortfall certificate, on unit normals.
const CERTIFICATE_TOLERANCE: f64 = 1e-9;

/// One pass over row `k` at a command: the plain residual `n_k^T u + b_k - bound`
/// and the size of the dot product's terms `sum_j |n_kj u_j|`, from which both the
/// target tolerance and the rounding of the plain residual follow.
pub(crate) struct RowPass {
    /// The plain residual.
    pub(crate) plain: f64,
    terms: f64,
    /// `|b_k| + |bound|`.
    rest: f64,
    /// `m + 2`, the number of terms summed.
    count: f64,
}

impl RowPass {
    pub(crate) fn new<H: Halfspaces + ?Sized>(h: &H, k: usize, u: &[f64], bound: f64) -> Self {
        let b = h.offset(k);
        let (mut sum, mut terms) = (b - bound, 0.0);
        for (&a, &x) in h.normal(k).iter().zip(u) {
            let product = a * x;
            sum += product;
            terms += product.abs();
        }
        Self {
            plain: sum,
            terms,
            rest: b.abs() + bound.abs(),
            count: (u.len() + 2) as f64,
        }
    }

    /// [`target_tolerance`] from this pass.
    pub(crate) fn tolerance<H: Halfspaces + ?Sized>(&self, h: &H, k: usize, bound: f64) -> f64 {
        let values = h.scale(k) + bound.abs() + h.offset(k).abs();
        let rounding = self.count * f64::EPSILON * self.terms;
        TARGET_TOLERANCE * values + rounding.min(ROUNDING_ALLOWANCE * values)
    }

    /// Whether the plain residual is farther from `threshold` (in absolute value)
    /// than its rounding, taken twice over (`residual_beyond`): then it is on the
    /// same side of it as the exact residual. A NaN or an overflow does not decide.
    pub(crate) fn decides(&self, threshold: f64) -> bool {
        let error = 2.0 * self.count * f64::EPSILON * (self.terms + self.rest);
        (self.plain.abs() - threshold).abs() > error && error.is_finite()
    }
}

/// The target tolerance of row `k` with bound `bound` at the command `u` (SPEC
/// 6a): `TARGET_TOLERANCE (scale_k + |bound| + |b_k|)`, relative to the row's
/// own values, plus the rounding of its pseudo input at `u`, `(m + 2) eps
/// sum_j |n_kj u_j|` (the a-priori bound of the dot product): no floating-point
/// command resolves the pseudo input more finely than that. The rounding counts
/// up to [`ROUNDING_ALLOWANCE`] times the row's values; beyond, the command
/// cannot represent a correction precisely enough and the row misses its target.
pub fn target_tolerance<H: Halfspaces + ?Sized>(h: &H, k: usize, bound: f64, u: &[f64]) -> f64 {
    RowPass::new(h, k, u, bound).tolerance(h, k, bound)
}

/// The rounding of a pseudo input that the target check allows, relative to the
/// constraint's values ([`target_tolerance`]): a command that resolves a pseudo
/// input to a millionth of its values meets its target where rounding allows
/// (the 200-link chain's rows `e_j^T M^-1`, whose commands' terms exceed the
/// pseudo input by seven orders), one that resolves it more coarsely (a nominal
/// command of `1e18` beside a correction of 10) does not.
pub const ROUNDING_ALLOWANCE: f64 = 1e-6;

/// `n_k^T u + b_k - bound` by a compensated dot product (Ogita, Rump and Oishi's
/// Dot2): the products' rounding errors are recovered with a fused multiply-add
/// and summed separately, so the residual is exact to about one rounding of its
/// own size even when the terms cancel by many orders of magnitude.
pub fn residual<H: Halfspaces + ?Sized>(h: &H, k: usize, u: &[f64], bound: f64) -> f64 {
    let (mut sum, mut error) = two_sum(h.offset(k), -bound);
    for (&a, &x) in h.normal(k).iter().zip(u) {
        let product = a * x;
        let product_error = a.mul_add(x, -product);
        let (s, e) = two_sum(sum, product);
        sum = s;
        error += e + product_error;
    }
    sum + error
}

/// The compensated [`residual`] of row `k` where it may exceed `tolerance` (in
/// absolute value if `two_sided`), `None` where it cannot. The plain dot product
/// `r~` is screened first with the a-priori bound of recursive summation over the
/// `n = m + 2` terms, `|r~ - r| <= gamma_n sum |terms|` with `gamma_n ~ n u`
/// (Higham, Accuracy and Stability, 3.1), taken twice over for the rounding of
/// the bound itself: far from the tolerance the screen decides as the exact
/// residual would, and only rows near it pay for Dot2. A NaN or an overflow fails
/// the screen and is passed on to the compensated residual.
pub fn residual_beyond<H: Halfspaces + ?Sized>(
    h: &H,
    k: usize,
    u: &[f64],
    bound: f64,
    tolerance: f64,
    two_sided: bool,
) -> Option<f64> {
    let a = h.normal(k);
    let b = h.offset(k);
    let mut sum = b - bound;
    let mut magnitude = b.abs() + bound.abs();
    for (&aj, &uj) in a.iter().zip(u) {
        let product = aj * uj;
        sum += product;
        magnitude += product.abs();
    }
    let error = 2.0 * (a.len() + 2) as f64 * f64::EPSILON * magnitude;
    let plain = if two_sided { sum.abs() } else { sum };
    if plain + error < tolerance {
        None
    } else {
        Some(residual(h, k, u, bound))
    }
}

/// `n_k^T u + b_k - bound` in plain arithmetic.
fn plain_residual<H: Halfspaces + ?Sized>(h: &H, k: usize, u: &[f64], bound: f64) -> f64 {
    dot(h.normal(k), u) + h.offset(k) - bound
}

/// `s = fl(a + b)` and the exact rounding error `e` with `a + b = s + e` (Knuth).
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let a_part = s - b;
    let b_part = s - a_part;
    (s, (a - a_part) + (b - b_part))
}
