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
