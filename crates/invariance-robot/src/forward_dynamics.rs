//! Forward dynamics `q'' = M⁻¹ (τ − c − g)` through one Cholesky factorisation
//! `M = L Lᵀ`, kept in the workspace for further solves at the same state.
//!
//! The factor is computed once per [`Workspace::update`]. A constraint layer needing
//! `M⁻¹ Jᵀ` for many rows writes `Jᵀ` (n x rows) into its own buffer and calls
//! [`Workspace::solve_mass_in_place`]; for `J M⁻¹ Jᵀ = (L⁻¹ Jᵀ)ᵀ (L⁻¹ Jᵀ)` it can call
//! [`Workspace::solve_factor_in_place`] once and form the Gram matrix. Both solve in place
//! by forward/back substitution, `O(n²)` per column, without allocating.

use crate::error::RobotError;
use crate::model::Model;
use crate::workspace::{Stage, Workspace};
use nalgebra::{Dim, Dyn, Matrix, StorageMut};

impl Workspace {
    /// The Cholesky factor of the mass matrix (lower `L`, strictly upper part zero).
    pub(crate) fn factorize_mass_matrix(&mut self, model: &Model) -> Result<(), RobotError> {
        let n = self.dof;
        let l = &mut self.factor;
        for j in 0..n {
            let mut d = self.mass[(j, j)];
            for k in 0..j {
                d -= l[(j, k)] * l[(j, k)];
            }
            if !(d > 0.0 && d.is_finite()) {
                return Err(RobotError::MassMatrixNotPositiveDefinite {
                    joint: model.joints()[j].name.clone(),
                    pivot: d,
                });
            }
            let d = d.sqrt();
            l[(j, j)] = d;
            for i in (j + 1)..n {
                let mut s = self.mass[(i, j)];
                for k in 0..j {
                    s -= l[(i, k)] * l[(j, k)];
                }
                l[(i, j)] = s / d;
                l[(j, i)] = 0.0;
            }
        }
        Ok(())
    }

    /// `q'' = M⁻¹ (τ − c − g)` at the state of the last [`Workspace::update`], into `qdd`.
    pub fn forward_dynamics(&self, tau: &[f64], qdd: &mut [f64]) -> Result<(), RobotError> {
        self.require(Stage::Dynamics)?;
        if tau.len() != self.dof {
            return Err(RobotError::DimensionMismatch {
                what: "tau",
                expected: self.dof,
                got: tau.len(),
            });
        }
        if !tau.iter().all(|t| t.is_finite()) {
            return Err(RobotError::NonFiniteInput("tau"));
        }
        self.check_output(qdd)?;
        for ((out, t), b) in qdd.iter_mut().zip(tau).zip(self.bias.iter()) {
            *out = t - b;
        }
        let mut view = nalgebra::DVectorViewMut::from_slice(qdd, self.dof);
        self.solve_mass_in_place(&mut view)
    }

    /// Overwrites `rhs` (n x k) with `M⁻¹ rhs`, using the cached factor.
    pub fn solve_mass_in_place<C: Dim, S: StorageMut<f64, Dyn, C>>(
        &self,
        rhs: &mut Matrix<f64, Dyn, C, S>,
    ) -> Result<(), RobotError> {
        self.solve_factor_in_place(rhs)?;
        self.factor.tr_solve_lower_triangular_mut(rhs);
        Ok(())
    }

    /// Overwrites `rhs`, `k` right-hand sides of length `n` one after another
    /// (column-major `n x k`), with `M⁻¹ rhs`: the substitutions of
    /// [`Workspace::solve_mass_in_place`] operation for operation, so bit for bit its
    /// results, on plain slices. A constraint layer solving tens of short columns per
    /// sample spends most of the generic path's time in its per-call set-up.
    pub fn solve_mass_columns(&self, rhs: &mut [f64]) -> Result<(), RobotError> {
        self.require(Stage::Dynamics)?;
        let n = self.dof;
        // `is_multiple_of(0)` holds only for zero: no joints, no right-hand side.
        if !rhs.len().is_multiple_of(n) {
            return Err(RobotError::DimensionMismatch {
                what: "right-hand sides (a multiple of the joint count)",
                expected: n,
                got: rhs.len(),
            });
        }
        if n == 0 {
            return Ok(());
        }
        // Column-major factor: column `i` of `L` is `l[i n..(i + 1) n]`.
        let l = self.factor.as_slice();
        for b in rhs.chunks_exact_mut(n) {
            // L y = b, by columns of L (the order of the generic forward substitution).
            for i in 0..n {
                let coeff = b[i] / l[i * n + i];
                b[i] = coeff;
                for (bj, lji) in b[i + 1..].iter_mut().zip(&l[i * n + i + 1..(i + 1) * n]) {
                    *bj += -coeff * lji;
                }
            }
            // L^T x = y, by dot products with the columns of L below the diagonal.
            for i in (0..n).rev() {
                let below = dot_like_nalgebra(&l[i * n + i + 1..(i + 1) * n], &b[i + 1..]);
                b[i] = (b[i] - below) / l[i * n + i];
            }
        }
        Ok(())
    }

    /// Overwrites `rhs` (n x k) with `L⁻¹ rhs`, `M = L Lᵀ`, using the cached factor.
    pub fn solve_factor_in_place<C: Dim, S: StorageMut<f64, Dyn, C>>(
        &self,
        rhs: &mut Matrix<f64, Dyn, C, S>,
    ) -> Result<(), RobotError> {
        self.require(Stage::Dynamics)?;
        if rhs.nrows() != self.dof {
            return Err(RobotError::DimensionMismatch {
                what: "rows of the right-hand side",
                expected: self.dof,
                got: rhs.nrows(),
            });
        }
        // The pivots are positive (checked in the factorisation), so this cannot fail.
        self.factor.solve_lower_triangular_mut(rhs);
        Ok(())
    }
}

/// The dot product of two equal-length slices with the summation order of
/// nalgebra's dot on dynamically sized vectors (eight partial sums over blocks of
/// eight, combined pairwise, then the remainder in order), so that
/// [`Workspace::solve_mass_columns`] rounds as the generic solve does.
fn dot_like_nalgebra(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 8];
    let blocks = a.len() / 8 * 8;
    for (x, y) in a[..blocks].chunks_exact(8).zip(b[..blocks].chunks_exact(8)) {
        for k in 0..8 {
            acc[k] += x[k] * y[k];
        }
    }
    let mut res = 0.0;
    res += acc[0] + acc[4];
    res += acc[1] + acc[5];
    res += acc[2] + acc[6];
    res += acc[3] + acc[7];
    for (x, y) in a[blocks..].iter().zip(&b[blocks..]) {
        res += x * y;
    }
    res
}
