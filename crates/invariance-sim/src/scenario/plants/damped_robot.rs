//! `damped_robot`: a Cartesian robot with viscous and cubic friction.

use super::super::check::Check;
use super::super::model::VariantModel;
use super::super::variant::Variant;
use super::kind::PlantKind;
use super::models::{autodiff_model, check_masses};
use crate::error::{ScenarioError, SimError};
use crate::plant::{ControlAffinePlant, DampedRobot, Plant};
use serde::Deserialize;

/// `m_j q_j'' = u_j - d_j q_j' - c_j q_j'^3`, integrated by RK4 on sub-steps;
/// constraints through the library's automatic differentiation.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampedRobotSpec {
    /// Masses, kg.
    pub mass: Vec<f64>,
    /// Viscous coefficients `d_j`, Ns/m.
    pub viscous: Vec<f64>,
    /// Cubic drag coefficients `c_j`, Ns^3/m^3.
    pub cubic: Vec<f64>,
    /// RK4 steps between consecutive inter-sample points.
    pub substeps: usize,
}

impl DampedRobotSpec {
    fn robot(&self) -> Result<DampedRobot, SimError> {
        DampedRobot::new(self.mass.clone(), self.viscous.clone(), self.cubic.clone())
    }
}

impl PlantKind for DampedRobotSpec {
    fn axes(&self) -> usize {
        self.mass.len()
    }

    fn check(&self, check: &Check<'_>) -> Result<(), ScenarioError> {
        check_masses(check, &self.mass)?;
        let p = self.axes();
        check.vector("plant.viscous", &self.viscous, p, true)?;
        check.vector("plant.cubic", &self.cubic, p, true)?;
        if self.substeps == 0 {
            return Err(check.invalid("plant.substeps", self.substeps, "must be at least 1"));
        }
        Ok(())
    }

    fn plant(&self) -> Result<Box<dyn Plant>, SimError> {
        Ok(Box::new(ControlAffinePlant::new(
            self.robot()?,
            self.axes(),
            self.substeps,
        )?))
    }

    fn constraint_model(&self, variant: &Variant, probe: &[f64]) -> Result<VariantModel, SimError> {
        autodiff_model(self.robot()?, self.axes(), variant, probe)
    }
}
