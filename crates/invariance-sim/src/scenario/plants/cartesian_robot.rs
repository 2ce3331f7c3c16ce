//! `cartesian_robot`: the paper's `M q'' = u` (44) with diagonal `M`.
//!
//! When the plant is not the model (SPEC 14): a `[true_plant]` may give the
//! plant's own masses (`mass = [...]`) and axis friction (`viscous`, `coulomb`,
//! `friction_velocity`) the model lacks.

use super::super::check::Check;
use super::super::model::VariantModel;
use super::super::true_plant::TruePlantSpec;
use super::super::variant::Variant;
use super::kind::PlantKind;
use super::models::{check_masses, linear_or_autodiff};
use crate::error::{ScenarioError, SimError};
use crate::perturbation::{AxisFriction, TrueConstraintModel};
use crate::plant::{CartesianRobot, ControlAffinePlant, Plant};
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

    /// The true plant's masses: its own where given, else the model's.
    fn true_masses(&self, truth: &TruePlantSpec) -> Self {
        Self {
            mass: truth.mass.clone().unwrap_or_else(|| self.mass.clone()),
        }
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

    fn check_true_plant(
        &self,
        truth: &TruePlantSpec,
        at: &str,
        check: &Check<'_>,
    ) -> Result<(), ScenarioError> {
        let takes = ["mass", "viscous", "coulomb", "friction_velocity"];
        truth.check_common(check, at, self.axes(), "cartesian_robot", &takes)?;
        if let Some(mass) = &truth.mass {
            check.vector(&format!("{at}.mass"), mass, self.axes(), true)?;
            for &m in mass {
                check.positive(format!("{at}.mass"), m, false)?;
            }
        }
        Ok(())
    }

    fn true_plant(&self, truth: &TruePlantSpec) -> Result<Box<dyn Plant>, SimError> {
        let mass = self.true_masses(truth).mass;
        if !truth.has_friction() {
            return Ok(Box::new(CartesianRobot::diagonal(&mass)?));
        }
        let (viscous, coulomb, velocity) = truth.friction(mass.len());
        let cubic = vec![0.0; mass.len()];
        let axes = AxisFriction::new(mass, viscous, cubic, coulomb, velocity)?;
        let output = self.axes();
        Ok(Box::new(ControlAffinePlant::new(axes, output, 1)?))
    }

    fn true_constraint_model(
        &self,
        variant: &Variant,
        probe: &[f64],
        truth: &TruePlantSpec,
    ) -> Result<Option<TrueConstraintModel>, SimError> {
        if !truth.changes_dynamics() {
            return Ok(None);
        }
        let (viscous, coulomb, velocity) = truth.friction(self.axes());
        let model = self
            .true_masses(truth)
            .constraint_model(variant, probe)?
            .instance();
        Ok(Some(
            TrueConstraintModel::new(model).with_friction(viscous, coulomb, velocity)?,
        ))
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
