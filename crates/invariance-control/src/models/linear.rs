//! Linear output constraints on linear plants: `x' = F x + B u`,
//! `h_i(x) = c_i^T x + d_i <= 0`.
//!
//! Then `y_i^(j) = c_i^T F^j x` for `j >= 1`, the relative degree is the smallest
//! `r` with `c_i^T F^(r-1) B != 0`, `a_i^T = c_i^T F^(r-1) B` and
//! `b_i = c_i^T F^r x` (SPEC 1). The rows `c_i^T F^j` are computed once, so a sample
//! costs a few dot products.
//!
//! [`LinearConstraints::mechanical`] is the case the paper uses (section V): a
//! mechanical system `M q'' = u` with state `x = (q, q')` and planes
//! `h = n^T q + c`, for which `r = 2`, `a = M^-1 n` and `b = 0`.
//!
//! A constraint may move ([`LinearConstraints::with_motion`], SPEC 11): its offset
//! becomes `d_i + m_i(t)` with a [`PiecewisePolynomial`] `m_i`, so that
//! `y_i^(j) = c_i^T F^j x + d_i [j = 0] + m_i^(j)(t)` for `j < r_i` and `b_i` gains
//! `m_i^(r_i)(t)`; `a_i` does not change.

use super::DEFAULT_RELATIVE_DEGREE_TOLERANCE;
use crate::error::Error;
use crate::input_limits::{BrakingReachability, InputLimits, UnreachableBraking, PROPOSAL_MARGIN};
use crate::motion::PiecewisePolynomial;
use crate::outputs::MIN_GAMMA_MAGNITUDE;
use crate::outputs::{check_gamma, check_vector, ConstraintModel, ConstraintOutputs};
use crate::polynomial::MAX_RELATIVE_DEGREE;
use crate::qp::{boundaries_meet, braking_scale, halfspaces_are_disjoint};
use nalgebra::{DMatrix, DVector, DVectorView, DVectorViewMut};

/// One linear constraint `c^T x + d <= 0` with its controller parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearConstraint {
    /// Normal `c` (in the space the plant's constructor names).
    pub normal: Vec<f64>,
    /// Offset `d`.
    pub offset: f64,
    /// Controller parameter `gamma < 0`.
    pub gamma: f64,
}

impl LinearConstraint {
    /// `normal^T x + offset <= 0` with parameter `gamma`.
    pub fn new(normal: Vec<f64>, offset: f64, gamma: f64) -> Self {
        Self {
            normal,
            offset,
            gamma,
        }
    }
}

/// Linear constraints on a linear plant, with exact Lie derivatives.
#[derive(Clone, Debug)]
pub struct LinearConstraints {
    state_dim: usize,
    input_dim: usize,
    relative_degrees: Vec<usize>,
    gammas: Vec<f64>,
    offsets: Vec<f64>,
    /// Rows `c_i^T F^j`, `j < r_i`, stacked in the order of the flat output state
    /// of [`ConstraintOutputs`], so that one matrix-vector product gives every
    /// `xi_i` (column-major, so the product vectorises along the constraints).
    output_rows: DMatrix<f64>,
    /// Rows `c_i^T F^(r_i)`, so that one product gives every `b_i`.
    drift_rows: DMatrix<f64>,
    /// `F^(r_i)` annihilates every `c_i` (chains, the mechanical case): `b = 0`.
    drift_free: bool,
    /// Position of `y_i` in the flat output state.
    xi_start: Vec<usize>,
    /// Normals `c_i`, row-major, for condition (37).
    normals: Vec<f64>,
    /// Per constraint `a_i^T = c_i^T F^(r-1) B`, row-major.
    a_rows: Vec<f64>,
    /// The constraints that move: `(i, m_i)`, offset `d_i + m_i(t)` (SPEC 11).
    motions: Vec<(usize, PiecewisePolynomial)>,
}

impl LinearConstraints {
    /// Constraints `c_i^T x + d_i <= 0` on `x' = F x + B u`.
    ///
    /// # Errors
    /// [`Error::Empty`] without constraints; [`Error::DimensionMismatch`] for
    /// matrices or normals of the wrong size; [`Error::NonFinite`] for non-finite
    /// data; [`Error::InvalidGamma`]; [`Error::RelativeDegreeNotFound`] when
    /// `c^T F^j B` vanishes for all `j < min(n, MAX_RELATIVE_DEGREE)`;
    /// [`Error::EmptyAdmissibleSet`] when no state satisfies every constraint
    /// (Assumption 2, decided by a feasibility LP).
    pub fn new(
        drift: &DMatrix<f64>,
        input: &DMatrix<f64>,
        constraints: &[LinearConstraint],
    ) -> Result<Self, Error> {
        Self::with_tolerance(drift, input, constraints, DEFAULT_RELATIVE_DEGREE_TOLERANCE)
    }

    /// As [`LinearConstraints::new`], with the threshold on `max_k |a_ik|` that
    /// decides the relative degree.
    ///
    /// # Errors
    /// As [`LinearConstraints::new`].
    pub fn with_tolerance(
        drift: &DMatrix<f64>,
        input: &DMatrix<f64>,
        constraints: &[LinearConstraint],
        tolerance: f64,
    ) -> Result<Self, Error> {
        let n = drift.nrows();
        if n == 0 {
            return Err(Error::Empty { what: "state" });
        }
        if constraints.is_empty() {
            return Err(Error::Empty {
                what: "constraint set",
            });
        }
        if drift.ncols() != n {
            return Err(Error::DimensionMismatch {
                what: "drift matrix F columns",
                expected: n,
                got: drift.ncols(),
            });
        }
        if input.nrows() != n {
            return Err(Error::DimensionMismatch {
                what: "input matrix B rows",
                expected: n,
                got: input.nrows(),
            });
        }
        let m = input.ncols();
        if m == 0 {
            return Err(Error::Empty { what: "input" });
        }
        check_vector("drift matrix F", drift.as_slice(), n * n)?;
        check_vector("input matrix B", input.as_slice(), n * m)?;
        let max_order = n.min(MAX_RELATIVE_DEGREE);
        let mut out = Self {
            state_dim: n,
            input_dim: m,
            relative_degrees: Vec::with_capacity(constraints.len()),
            gammas: Vec::with_capacity(constraints.len()),
            offsets: Vec::with_capacity(constraints.len()),
            output_rows: DMatrix::zeros(0, n),
            drift_rows: DMatrix::zeros(0, n),
            drift_free: true,
            xi_start: Vec::with_capacity(constraints.len()),
            normals: Vec::with_capacity(constraints.len() * n),
            a_rows: Vec::with_capacity(constraints.len() * m),
            motions: Vec::new(),
        };
        let mut output_rows = Vec::new();
        let mut drift_rows = Vec::with_capacity(constraints.len());
        for (i, constraint) in constraints.iter().enumerate() {
            check_vector("constraint normal", &constraint.normal, n)?;
            if !constraint.offset.is_finite() {
                return Err(Error::NonFinite {
                    what: "constraint offset",
                    index: i,
                    value: constraint.offset,
                });
            }
            check_gamma(i, constraint.gamma)?;
            let mut row = DVector::from_column_slice(&constraint.normal);
            let mut rows = vec![row.clone()];
            let mut found = None;
            for r in 1..=max_order {
                let a = input.tr_mul(&row);
                if a.amax() > tolerance {
                    found = Some((r, a));
                    break;
                }
                row = drift.tr_mul(&row);
                rows.push(row.clone());
            }
            let Some((r, a)) = found else {
                return Err(Error::RelativeDegreeNotFound {
                    constraint: i,
                    max_order,
                    tolerance,
                });
            };
            // rows holds c^T F^j for j = 0..r-1; c^T F^r gives b.
            out.xi_start.push(output_rows.len());
            out.normals.extend_from_slice(&constraint.normal);
            output_rows.extend(rows);
            drift_rows.push(drift.tr_mul(&row));
            out.relative_degrees.push(r);
            out.gammas.push(constraint.gamma);
            out.offsets.push(constraint.offset);
            out.a_rows.extend_from_slice(a.as_slice());
        }
        if admissible_set_is_empty(n, constraints) {
            return Err(Error::EmptyAdmissibleSet);
        }
        out.output_rows = DMatrix::from_fn(output_rows.len(), n, |k, j| output_rows[k][j]);
        out.drift_rows = DMatrix::from_fn(drift_rows.len(), n, |k, j| drift_rows[k][j]);
        out.drift_free = out.drift_rows.iter().all(|&v| v == 0.0);
        Ok(out)
    }

    /// The paper's case: `M q'' = u`, state `x = (q, q')`, planes
    /// `n_i^T q + c_i <= 0`, so `r_i = 2`, `a_i = M^-1 n_i`, `b_i = 0`.
    ///
    /// As for [`LinearConstraints::new`], the planes must admit some position
    /// (Assumption 2).
    ///
    /// # Errors
    /// [`Error::InvalidModel`] unless `M` is symmetric positive definite;
    /// [`Error::EmptyAdmissibleSet`] when no `q` satisfies every plane; and the
    /// errors of [`LinearConstraints::new`].
    pub fn mechanical(mass: &DMatrix<f64>, planes: &[LinearConstraint]) -> Result<Self, Error> {
        let p = mass.nrows();
        if p == 0 {
            return Err(Error::Empty { what: "state" });
        }
        if mass.ncols() != p {
            return Err(Error::DimensionMismatch {
                what: "mass matrix columns",
                expected: p,
                got: mass.ncols(),
            });
        }
        let inverse = inverse_mass(mass)?;
        let mut drift = DMatrix::zeros(2 * p, 2 * p);
        drift.view_mut((0, p), (p, p)).fill_with_identity();
        let mut input = DMatrix::zeros(2 * p, p);
        input.view_mut((p, 0), (p, p)).copy_from(&inverse);
        let mut lifted = Vec::with_capacity(planes.len());
        for plane in planes {
            if plane.normal.len() != p {
                return Err(Error::DimensionMismatch {
                    what: "plane normal",
                    expected: p,
                    got: plane.normal.len(),
                });
            }
            check_vector("plane normal", &plane.normal, p)?;
            if plane.normal.iter().all(|&v| v == 0.0) {
                return Err(Error::InvalidModel {
                    what: "plane normal",
                    reason: "must not be zero",
                });
            }
            let mut normal = plane.normal.clone();
            normal.resize(2 * p, 0.0);
            lifted.push(LinearConstraint::new(normal, plane.offset, plane.gamma));
        }
        let model = Self::new(&drift, &input, &lifted)?;
        Ok(model)
    }

    /// Normal `c_i` of constraint `i` in state space (for condition (37)).
    pub fn state_normal(&self, i: usize) -> &[f64] {
        &self.normals[i * self.state_dim..(i + 1) * self.state_dim]
    }

    /// Offset `d_i` of constraint `i`.
    pub fn offset(&self, i: usize) -> f64 {
        self.offsets[i]
    }

    /// Makes constraint `i` move: its offset becomes `d_i + m(t)` (SPEC 11),
    /// replacing any motion it had. The admissible set is checked at construction
    /// with the offsets `d_i` alone, not along the motion.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] for an index out of range.
    pub fn with_motion(mut self, i: usize, motion: PiecewisePolynomial) -> Result<Self, Error> {
        if i >= self.len() {
            return Err(Error::DimensionMismatch {
                what: "constraint index of a motion",
                expected: self.len(),
                got: i,
            });
        }
        self.motions.retain(|(j, _)| *j != i);
        self.motions.push((i, motion));
        self.motions.sort_by_key(|(j, _)| *j);
        Ok(self)
    }

    /// The motion `m_i` of constraint `i`, if it moves.
    pub fn motion(&self, i: usize) -> Option<&PiecewisePolynomial> {
        self.motions
            .iter()
            .find_map(|(j, m)| (*j == i).then_some(m))
    }

    /// True when some constraint moves.
    pub fn is_time_varying(&self) -> bool {
        !self.motions.is_empty()
    }

    /// The offset `d_i + m_i(t)` of constraint `i` at time `t`.
    pub fn offset_at(&self, i: usize, t: f64) -> f64 {
        self.offsets[i] + self.motion(i).map_or(0.0, |m| m.value(t))
    }

    /// Number of constraints.
    pub fn len(&self) -> usize {
        self.relative_degrees.len()
    }

    /// Always false: construction rejects empty sets.
    pub fn is_empty(&self) -> bool {
        self.relative_degrees.is_empty()
    }

    /// The row `a_i` of constraint `i` (constant for linear constraints).
    pub fn input_row(&self, i: usize) -> &[f64] {
        &self.a_rows[i * self.input_dim..(i + 1) * self.input_dim]
    }

    /// Whether the box `limits` can brake at `gamma` (SPEC 10.3): for each
    /// constraint alone, and for every set of constraints whose boundaries meet on
    /// the admissible set (a corner, an edge: where the plant may have to brake on
    /// all of them at once), a small LP finds the largest `theta` such that some
    /// command in the box gives `z_i = a_i^T u <= theta gamma_i` for every `i` in
    /// the set. The set is reachable when `theta >= 1`; otherwise it is listed with
    /// the `gamma` that would fit. Sets are grown from those that meet (a superset
    /// of a set that does not meet cannot meet), each meeting decided by a
    /// feasibility LP in state space.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] unless the box has one pair per input;
    /// [`Error::InvalidModel`] when the drift term `b_i = c_i^T F^r x` depends on
    /// the state (the braking a box gives then depends on the state too: the
    /// filter reports the shortfall at run time instead).
    pub fn braking_reachability(&self, limits: &InputLimits) -> Result<BrakingReachability, Error> {
        if limits.len() != self.input_dim {
            return Err(Error::DimensionMismatch {
                what: "input limits",
                expected: self.input_dim,
                got: limits.len(),
            });
        }
        if !self.drift_free {
            return Err(Error::InvalidModel {
                what: "braking reachability",
                reason: "needs b = 0 in every state (M q'' = u, chains of integrators); \
                         the drift term of these constraints depends on the state",
            });
        }
        let l = self.len();
        let normals: Vec<&[f64]> = (0..l).map(|i| self.state_normal(i)).collect();
        let mut checked: Vec<Vec<usize>> = (0..l).map(|i| vec![i]).collect();
        // Faces of the admissible polyhedron, grown by one constraint at a time.
        let mut level: Vec<Vec<usize>> = (0..l)
            .filter(|&i| boundaries_meet(self.state_dim, &normals, &self.offsets, &[i]))
            .map(|i| vec![i])
            .collect();
        while !level.is_empty() {
            let mut next = Vec::new();
            for set in &level {
                let last = set.last().copied().unwrap_or(0);
                for j in last + 1..l {
                    let mut grown = set.clone();
                    grown.push(j);
                    if boundaries_meet(self.state_dim, &normals, &self.offsets, &grown) {
                        next.push(grown);
                    }
                }
            }
            checked.extend(next.iter().cloned());
            level = next;
        }
        let mut unreachable = Vec::new();
        let mut scale_of = vec![1.0_f64; l];
        for set in &checked {
            let rows: Vec<&[f64]> = set.iter().map(|&i| self.input_row(i)).collect();
            let gammas: Vec<f64> = set.iter().map(|&i| self.gammas[i]).collect();
            // A failed LP counts as unreachable with no braking known.
            let theta =
                braking_scale(&rows, &gammas, limits.lower(), limits.upper()).unwrap_or(0.0);
            if theta >= 1.0 - 1e-9 {
                continue;
            }
            for &i in set {
                scale_of[i] = scale_of[i].min(theta);
            }
            unreachable.push(UnreachableBraking {
                constraints: set.clone(),
                scale: theta,
                reachable_gammas: gammas.iter().map(|g| theta * g).collect(),
            });
        }
        let proposed_gammas = (0..l)
            .map(|i| {
                let theta = scale_of[i];
                if theta >= 1.0 {
                    return Some(self.gammas[i]);
                }
                let gamma = self.gammas[i] * theta * (1.0 - PROPOSAL_MARGIN);
                (theta > 0.0 && gamma <= -MIN_GAMMA_MAGNITUDE).then_some(gamma)
            })
            .collect();
        Ok(BrakingReachability {
            checked,
            unreachable,
            proposed_gammas,
        })
    }
}

impl ConstraintModel for LinearConstraints {
    fn state_dim(&self) -> usize {
        self.state_dim
    }

    fn input_dim(&self) -> usize {
        self.input_dim
    }

    fn relative_degrees(&self) -> &[usize] {
        &self.relative_degrees
    }

    fn gammas(&self) -> &[f64] {
        &self.gammas
    }

    /// At time `0` (SPEC 11): see [`ConstraintModel::evaluate_at`].
    fn evaluate(&self, x: &[f64], out: &mut ConstraintOutputs) -> Result<(), Error> {
        self.evaluate_at(0.0, x, out)
    }

    fn evaluate_at(&self, t: f64, x: &[f64], out: &mut ConstraintOutputs) -> Result<(), Error> {
        check_vector("state", x, self.state_dim)?;
        out.check_layout(&self.relative_degrees, self.input_dim)?;
        let x = DVectorView::from_slice(x, self.state_dim);
        let (xi, a, b) = out.buffers_mut();
        let mut xi = DVectorViewMut::from_slice(xi, self.output_rows.nrows());
        xi.gemv(1.0, &self.output_rows, &x, 0.0);
        for (&start, &d) in self.xi_start.iter().zip(&self.offsets) {
            xi[start] += d;
        }
        a.copy_from_slice(&self.a_rows);
        if self.drift_free {
            b.fill(0.0);
        } else {
            let mut b = DVectorViewMut::from_slice(b, self.drift_rows.nrows());
            b.gemv(1.0, &self.drift_rows, &x, 0.0);
        }
        // SPEC 10: m^(j)(t) joins y^(j) for j < r, and m^(r)(t) joins b.
        let mut derivatives = [0.0; MAX_RELATIVE_DEGREE + 1];
        for (i, motion) in &self.motions {
            let r = self.relative_degrees[*i];
            let d = &mut derivatives[..=r];
            motion.derivatives(t, d);
            let start = self.xi_start[*i];
            for (slot, &dj) in xi.as_mut_slice()[start..start + r].iter_mut().zip(&*d) {
                *slot += dj;
            }
            b[*i] += d[r];
        }
        Ok(())
    }
}

/// `M^-1` of a square, finite, symmetric positive definite mass matrix.
pub(crate) fn inverse_mass(mass: &DMatrix<f64>) -> Result<DMatrix<f64>, Error> {
    let p = mass.nrows();
    check_vector("mass matrix", mass.as_slice(), p * p)?;
    // The largest entry once, not per pair (it made the check O(p^4)).
    let largest = mass.amax();
    let symmetric =
        (0..p).all(|i| (0..i).all(|j| (mass[(i, j)] - mass[(j, i)]).abs() <= 1e-12 * largest));
    match mass.clone().cholesky().filter(|_| symmetric) {
        Some(factor) => Ok(factor.inverse()),
        None => Err(Error::InvalidModel {
            what: "mass matrix",
            reason: "must be symmetric positive definite",
        }),
    }
}

/// Whether no `x` satisfies `c_i^T x + d_i <= 0` for all constraints (Assumption 2
/// fails), decided by a feasibility LP.
fn admissible_set_is_empty(dim: usize, planes: &[LinearConstraint]) -> bool {
    let normals: Vec<&[f64]> = planes.iter().map(|p| p.normal.as_slice()).collect();
    let offsets: Vec<f64> = planes.iter().map(|p| p.offset).collect();
    halfspaces_are_disjoint(dim, &normals, &offsets)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_model() -> LinearConstraints {
        let mass = DMatrix::from_diagonal_element(3, 3, 15.0);
        let planes = [
            LinearConstraint::new(vec![-1.0, 0.0, 0.0], 0.57, -18.0),
            LinearConstraint::new(vec![0.86, 1.0, 0.0], -1.0, -18.0),
        ];
        LinearConstraints::mechanical(&mass, &planes).unwrap()
    }

    #[test]
    fn mechanical_planes_have_relative_degree_two_and_a_equal_minv_n() {
        let model = paper_model();
        assert_eq!(model.relative_degrees(), &[2, 2]);
        let mut out = model.outputs().unwrap();
        let x = [0.6, 0.2, 0.0, 0.1, -0.3, 0.0];
        model.evaluate(&x, &mut out).unwrap();
        assert!((out.xi(1)[0] - (0.86 * 0.6 + 0.2 - 1.0)).abs() < 1e-15);
        assert!((out.xi(1)[1] - (0.86 * 0.1 - 0.3)).abs() < 1e-15);
        assert!((out.a(1)[0] - 0.86 / 15.0).abs() < 1e-15);
        assert_eq!(out.b(1), 0.0);
        assert!((out.xi(0)[0] - (-0.6 + 0.57)).abs() < 1e-15);
    }

    #[test]
    fn a_moving_plane_gains_the_time_derivatives_of_its_offset() {
        // Wall x1 <= 0.70 - m(t), m(t) = 0.1 (t - 1)^2 on [1, 2): y = x1 - 0.70 + m,
        // y' = x1' + m', b = m''.
        let mass = DMatrix::from_diagonal_element(3, 3, 15.0);
        let wall = LinearConstraint::new(vec![1.0, 0.0, 0.0], -0.70, -18.0);
        let fixed = LinearConstraints::mechanical(&mass, std::slice::from_ref(&wall)).unwrap();
        let motion = PiecewisePolynomial::new(vec![1.0, 2.0], &[vec![0.0, 0.0, 0.1]]).unwrap();
        let model = fixed.clone().with_motion(0, motion).unwrap();
        assert!(model.is_time_varying() && !fixed.is_time_varying());
        let x = [0.6, 0.2, 0.0, 0.3, -0.3, 0.0];
        let (mut moving, mut still) = (model.outputs().unwrap(), fixed.outputs().unwrap());
        model.evaluate_at(1.5, &x, &mut moving).unwrap();
        fixed.evaluate(&x, &mut still).unwrap();
        assert_eq!(moving.xi(0)[0], 0.6 - 0.70 + 0.1 * 0.25);
        assert_eq!(moving.xi(0)[1], 0.3 + 0.2 * 0.5);
        assert_eq!(moving.b(0), 0.2);
        assert_eq!(moving.a(0), still.a(0));
        assert_eq!(model.offset_at(0, 1.5), -0.70 + 0.025);
        // Before the first knot the offset holds and the model is the fixed one.
        model.evaluate(&x, &mut moving).unwrap();
        assert_eq!(moving.xi(0), still.xi(0));
        assert_eq!(moving.b(0), 0.0);
        assert!(fixed
            .clone()
            .with_motion(1, PiecewisePolynomial::constant(0.0).unwrap())
            .is_err());
    }

    #[test]
    fn contradictory_planes_are_rejected() {
        let mass = DMatrix::identity(2, 2);
        let planes = [
            LinearConstraint::new(vec![1.0, 0.0], -1.0, -1.0), // q1 <= 1
            LinearConstraint::new(vec![-1.0, 0.0], 2.0, -1.0), // q1 >= 2
        ];
        assert_eq!(
            LinearConstraints::mechanical(&mass, &planes).unwrap_err(),
            Error::EmptyAdmissibleSet
        );
    }

    #[test]
    fn contradictory_state_constraints_are_rejected() {
        // x1' = u; x1 <= -1 and x1 >= 1.
        let f = DMatrix::zeros(1, 1);
        let b = DMatrix::identity(1, 1);
        let constraints = [
            LinearConstraint::new(vec![1.0], 1.0, -1.0),
            LinearConstraint::new(vec![-1.0], 1.0, -1.0),
        ];
        assert_eq!(
            LinearConstraints::new(&f, &b, &constraints).unwrap_err(),
            Error::EmptyAdmissibleSet
        );
        let touching = [
            LinearConstraint::new(vec![1.0], -1.0, -1.0),
            LinearConstraint::new(vec![-1.0], 1.0, -1.0),
        ];
        assert!(
            LinearConstraints::new(&f, &b, &touching).is_ok(),
            "x1 = 1 is admissible"
        );
    }

    #[test]
    fn relative_degree_of_a_chain_of_integrators() {
        // x1' = x2, x2' = x3, x3' = u; h = x1 has r = 3.
        let mut f = DMatrix::zeros(3, 3);
        f[(0, 1)] = 1.0;
        f[(1, 2)] = 1.0;
        let mut b = DMatrix::zeros(3, 1);
        b[(2, 0)] = 1.0;
        let model = LinearConstraints::new(
            &f,
            &b,
            &[LinearConstraint::new(vec![1.0, 0.0, 0.0], -1.0, -2.0)],
        )
        .unwrap();
        assert_eq!(model.relative_degrees(), &[3]);
        let unreachable = LinearConstraints::new(
            &DMatrix::zeros(3, 3),
            &b,
            &[LinearConstraint::new(vec![1.0, 0.0, 0.0], -1.0, -2.0)],
        );
        assert!(matches!(
            unreachable,
            Err(Error::RelativeDegreeNotFound { constraint: 0, .. })
        ));
    }

    fn paper_h1() -> LinearConstraints {
        let mass = DMatrix::from_diagonal_element(3, 3, 15.0);
        let planes = [
            LinearConstraint::new(vec![-1.0, 0.0, 0.0], 0.57, -18.0),
            LinearConstraint::new(vec![0.0, -1.0, 0.0], 0.13, -18.0),
            LinearConstraint::new(vec![1.0, 0.0, 0.0], -0.70, -18.0),
            LinearConstraint::new(vec![0.86, 1.0, 0.0], -1.0, -18.0),
        ];
        LinearConstraints::mechanical(&mass, &planes).unwrap()
    }

    #[test]
    fn braking_reachability_of_a_wall_alone_is_the_box_over_the_mass() {
        // q'' = u against q <= 0 with gamma = -18: |u| <= 18 is exactly enough.
        let wall = LinearConstraint::new(vec![1.0], 0.0, -18.0);
        let model = LinearConstraints::mechanical(&DMatrix::identity(1, 1), &[wall]).unwrap();
        let exact = model
            .braking_reachability(&InputLimits::symmetric(&[18.0]).unwrap())
            .unwrap();
        assert!(exact.is_reachable(), "{exact:?}");
        assert_eq!(exact.checked, vec![vec![0]]);
        assert_eq!(exact.proposed_gammas, vec![Some(-18.0)]);
        let short = model
            .braking_reachability(&InputLimits::symmetric(&[10.0]).unwrap())
            .unwrap();
        assert_eq!(short.unreachable.len(), 1);
        let miss = &short.unreachable[0];
        assert_eq!(miss.constraints, vec![0]);
        assert!((miss.scale - 10.0 / 18.0).abs() < 1e-7, "{}", miss.scale);
        assert!((miss.reachable_gammas[0] + 10.0).abs() < 1e-6);
        let proposed = short.proposed_gammas[0].unwrap();
        assert!(proposed > -10.0 && proposed < -10.0 + 1e-4, "{proposed}");
        // A box that cannot brake at all (u >= 1) proposes nothing.
        let none = model
            .braking_reachability(&InputLimits::new(vec![1.0], vec![2.0]).unwrap())
            .unwrap();
        assert_eq!(none.proposed_gammas, vec![None]);
        // An open box brakes as hard as wanted.
        let open = model
            .braking_reachability(&InputLimits::new(vec![f64::NEG_INFINITY], vec![0.0]).unwrap())
            .unwrap();
        assert!(open.is_reachable());
    }

    #[test]
    fn braking_reachability_checks_the_corners_of_the_paper_example() {
        // x1 >= 0.57, x2 >= 0.13, x1 <= 0.70, h1: four corners, the parallel
        // walls and the floor with h1 do not meet.
        let model = paper_h1();
        let at_200 = model
            .braking_reachability(&InputLimits::symmetric(&[200.0; 3]).unwrap())
            .unwrap();
        let mut corners: Vec<Vec<usize>> = at_200
            .checked
            .iter()
            .filter(|s| s.len() > 1)
            .cloned()
            .collect();
        corners.sort();
        assert_eq!(
            corners,
            vec![vec![0, 1], vec![0, 3], vec![1, 2], vec![2, 3]]
        );
        let scale = |set: &[usize]| {
            at_200
                .unreachable
                .iter()
                .find(|u| u.constraints == set)
                .map(|u| u.scale)
        };
        // One wall alone: 15 kg x 18 m/s^2 = 270 N > 200 N.
        for i in 0..3 {
            assert!((scale(&[i]).unwrap() - 200.0 / 270.0).abs() < 1e-7);
        }
        // h1 alone: 15 * 18 / (1 + 0.86) N per axis would do.
        assert_eq!(scale(&[3]), None);
        // The corner of x1 >= 0.57 and h1: u1 >= 270 theta and
        // 0.86 u1 + u2 <= -270 theta with u2 = -200: theta = 200 / (270 * 1.86).
        assert!((scale(&[0, 3]).unwrap() - 200.0 / (270.0 * 1.86)).abs() < 1e-7);
        let proposed = at_200.proposed_gammas[3].unwrap();
        assert!((proposed + 18.0 * 200.0 / (270.0 * 1.86)).abs() < 1e-4);
        // 270 * 1.86 = 502.2 N per axis is the smallest uniform box that works.
        let enough = model
            .braking_reachability(&InputLimits::symmetric(&[502.3; 3]).unwrap())
            .unwrap();
        assert!(enough.is_reachable(), "{:?}", enough.unreachable);
        let not_quite = model
            .braking_reachability(&InputLimits::symmetric(&[502.1; 3]).unwrap())
            .unwrap();
        assert_eq!(not_quite.unreachable.len(), 1);
    }

    #[test]
    fn braking_reachability_needs_a_drift_free_model_and_a_fitting_box() {
        let model = paper_h1();
        assert!(matches!(
            model.braking_reachability(&InputLimits::symmetric(&[1.0]).unwrap()),
            Err(Error::DimensionMismatch {
                expected: 3,
                got: 1,
                ..
            })
        ));
        // x' = -x + u: b = -c^T x depends on the state.
        let drifting = LinearConstraints::new(
            &DMatrix::from_element(1, 1, -1.0),
            &DMatrix::identity(1, 1),
            &[LinearConstraint::new(vec![1.0], -1.0, -1.0)],
        )
        .unwrap();
        assert!(matches!(
            drifting.braking_reachability(&InputLimits::symmetric(&[1.0]).unwrap()),
            Err(Error::InvalidModel { .. })
        ));
    }
}
