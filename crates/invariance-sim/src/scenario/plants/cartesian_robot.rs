//! `cartesian_robot`: the paper's `M q'' = u` (44) with diagonal `M`.

use super::super::check::Check;
use super::super::model::VariantModel;
use super::super::variant::Variant;
use super::kind::PlantKind;
use super::models::{check_masses, linear_or_autodiff};
use crate::error::{ScenarioError, SimError};
use crate::plant::{CartesianRobot, Plant};
use invariance_control::{CartesianRobotSystem, LinearConstraints};
use nalgebra::{DMatrix, DVector};
use serde::Deserialize;

/// `M q'' = u` with diagonal `M` (44), exact zero-order-hold step; planes through
/// the exact linear model, other constraints through automatic differentiation.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CartesianRobotSpec {
    /// Diagonal of `M`, kg; its length is the number of axes.
    pub mass: Vec<f64>,
}

impl CartesianRobotSpec {
    fn mass_matrix(&self) -> DMatrix<f64> {
        DMatrix::from_diagonal(&DVector::from_column_slice(&self.mass))
    }
}

impl PlantKind for CartesianRobotSpec {
    fn axes(&self) -> usize {
        self.mass.len()
    }

    fn check(&self, check: &Check<'_>) -> Result<(), ScenarioError> {
        check_masses(check, &self.mass)
    }

    fn plant(&self) -> Result<Box<dyn Plant>, SimError> {
        Ok(Box::new(CartesianRobot::diagonal(&self.mass)?))
    }

    fn constraint_model(&self, variant: &Variant, probe: &[f64]) -> Result<VariantModel, SimError> {
        let system = || Ok(CartesianRobotSystem::new(&self.mass_matrix())?);
        linear_or_autodiff(self, system, variant, probe)
    }

    fn linear_model(&self, variant: &Variant) -> Option<Result<LinearConstraints, SimError>> {
        variant.is_linear().then(|| {
            Ok(LinearConstraints::cartesian_robot(
                &self.mass_matrix(),
                &variant.planes,
            )?)
        })
    }
}
