//! What a plant kind provides: the trait every kind's file implements.

use super::super::check::Check;
use super::super::constraints::Shape;
use super::super::model::VariantModel;
use super::super::true_plant::{sum_of_bounds, ModelErrorSpec, TruePlantSpec};
use super::super::variant::Variant;
use crate::error::{ScenarioError, SimError};
use crate::plant::Plant;
use invariance_control::{InputLimits, LinearConstraints, ModelErrorBound};
use std::path::Path;

/// What a plant kind provides.
pub trait PlantKind {
    /// Number of axes `p` (output dimension and input dimension).
    fn axes(&self) -> usize;
    /// Number of inputs `m`, the length of `input_limits`: `p` unless the plant
    /// is actuated otherwise (a robot arm: one torque per joint).
    fn input_dim(&self) -> usize {
        self.axes()
    }
    /// The input box of a variant whose file sets no `input_limits` (SPEC 10.4):
    /// none unless the plant has its own (a robot arm: the URDF effort limits).
    ///
    /// # Errors
    /// The library's checks of the box.
    fn default_input_limits(&self) -> Result<Option<InputLimits>, SimError> {
        Ok(None)
    }
    /// State dimension `n`; `2 p` for the mechanical state `(q, q')`.
    fn state_dim(&self) -> usize {
        2 * self.axes()
    }
    /// Loads the files the kind names (a robot's URDF), resolved against the
    /// directory of the scenario file `scenario`, before anything is checked.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the field of the file.
    fn load(&mut self, check: &Check<'_>, scenario: &Path) -> Result<(), ScenarioError> {
        let _ = (check, scenario);
        Ok(())
    }
    /// What loading the kind's files accepted with a warning (a robot file's
    /// non-physical inertias), one line each, for `Scenario::warnings`.
    fn load_warnings(&self) -> Vec<String> {
        Vec::new()
    }
    /// Checks the fields of `[plant]`.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the field.
    fn check(&self, check: &Check<'_>) -> Result<(), ScenarioError>;
    /// Checks the fields of a constraint at `at` for this plant: the position
    /// plants take the position kinds.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the field.
    fn check_constraint(
        &self,
        shape: &Shape,
        at: &str,
        check: &Check<'_>,
    ) -> Result<(), ScenarioError> {
        shape.check_on_position_plant(self.axes(), at, check)
    }
    /// The plant the simulation steps.
    ///
    /// # Errors
    /// The constructors' checks.
    fn plant(&self) -> Result<Box<dyn Plant>, SimError>;
    /// The constraint model of `variant` for this plant; `probe` is the state at
    /// which automatic differentiation finds the relative degrees.
    ///
    /// # Errors
    /// The library's model checks (e.g. an empty admissible set).
    fn constraint_model(&self, variant: &Variant, probe: &[f64]) -> Result<VariantModel, SimError>;
    /// The first row of each of `variant`'s constraints in its constraint model:
    /// one row per constraint unless the kind adds several (a robot's).
    ///
    /// # Errors
    /// The library's checks of each row.
    fn first_rows(&self, variant: &Variant) -> Result<Vec<usize>, SimError> {
        Ok((0..variant.constraints.len()).collect())
    }
    /// Whether the constraints are the robot kinds' ([`crate::scenario::constraints::Shape::perceived_rows`]
    /// reads a plane as a robot's then). False unless overridden.
    fn is_robot(&self) -> bool {
        false
    }
    /// The exact linear model of `variant` when its constraints are linear on this
    /// plant (planes on the Cartesian robot or on chains of integrators), for the
    /// braking check of the input limits (SPEC 10.3); `None` otherwise.
    fn linear_model(&self, variant: &Variant) -> Option<Result<LinearConstraints, SimError>> {
        let _ = variant;
        None
    }
    /// The state at `t = 0` when the file gives none; `None`: at rest at `y_des(0)`.
    fn initial_state(&self) -> Option<Vec<f64>> {
        None
    }

    // When the plant is not the model (SPEC 14): the kinds that take true-plant
    // parameters override these; the defaults take only the delay and the noise.

    /// Checks the true plant's fields at `at` for this kind.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the field.
    fn check_true_plant(
        &self,
        truth: &TruePlantSpec,
        at: &str,
        check: &Check<'_>,
    ) -> Result<(), ScenarioError> {
        truth.check_common(check, at, self.input_dim(), "this plant", &[])
    }
    /// The plant the simulation steps when `truth` changes its dynamics; the
    /// model's plant otherwise.
    ///
    /// # Errors
    /// The constructors' checks.
    fn true_plant(&self, truth: &TruePlantSpec) -> Result<Box<dyn Plant>, SimError> {
        let _ = truth;
        self.plant()
    }
    /// The constraints of `variant` on the true plant, for the model error of
    /// every sample; `None` when the plant is the model.
    ///
    /// # Errors
    /// The library's model checks.
    fn true_constraint_model(
        &self,
        variant: &Variant,
        probe: &[f64],
        truth: &TruePlantSpec,
    ) -> Result<Option<crate::perturbation::TrueConstraintModel>, SimError> {
        let _ = (variant, probe, truth);
        Ok(None)
    }
    /// The model error bound a law declares, for `rows` constraint rows.
    ///
    /// # Errors
    /// A source this kind does not take, or the bounds' checks.
    fn model_error_bound(
        &self,
        spec: &ModelErrorSpec,
        rows: usize,
    ) -> Result<Box<dyn ModelErrorBound>, SimError> {
        if spec.payload.is_some() || spec.relative_inertia.is_some() {
            return Err(SimError::InvalidParameter {
                name: "model_error",
                value: f64::NAN,
                reason: "payload and relative_inertia are bounds of a robot plant",
            });
        }
        sum_of_bounds(spec.common_bounds(rows)?, rows)
    }
}
