//! The constraint models the position plants share: the exact linear model with
//! its motions, automatic differentiation with time as a state when a constraint
//! moves (SPEC 11), and the checks of their masses.

use super::super::check::Check;
use super::super::constraints::autodiff::{MeasuredConstraints, PositionConstraints};
use super::super::model::VariantModel;
use super::super::variant::Variant;
use super::kind::PlantKind;
use crate::error::{ScenarioError, SimError};
use invariance_control::{
    AutoDiffConstraints, ControlAffineSystem, LinearConstraints, RelativeDegreeSearch,
    TimeVaryingConstraints,
};
use std::fmt::Debug;

/// The masses shared by the robots: at least one, finite, `> 0`, with a finite
/// inverse (a denormal mass gives an infinite acceleration).
pub(super) fn check_masses(check: &Check<'_>, mass: &[f64]) -> Result<(), ScenarioError> {
    if mass.is_empty()
        || mass
            .iter()
            .any(|m| !(m.is_finite() && *m > 0.0 && (1.0 / m).is_finite()))
    {
        return Err(check.invalid(
            "plant.mass",
            mass,
            "must list at least one finite mass > 0 kg (with a finite inverse)",
        ));
    }
    Ok(())
}

/// One row per constraint: the row kinds of a position plant's model.
pub(super) fn one_row_each(variant: &Variant) -> Vec<&'static str> {
    variant
        .constraints
        .iter()
        .map(|c| c.shape.kind_name())
        .collect()
}

/// Constraints of a position-output plant through automatic differentiation; a
/// variant that moves (SPEC 11) takes time as one more state
/// ([`TimeVaryingConstraints`]), its constraints evaluated at `(x, t)`; a variant
/// with a constraint the filter knows only from measurements (SPEC 13) takes them
/// on that model ([`MeasuredConstraints`]).
pub(super) fn autodiff_model<S: ControlAffineSystem + Clone + Debug + 'static>(
    system: S,
    axes: usize,
    variant: &Variant,
    probe: &[f64],
) -> Result<VariantModel, SimError> {
    let gammas: Vec<f64> = variant.constraints.iter().map(|c| c.gamma).collect();
    let search = RelativeDegreeSearch::default();
    let kinds = one_row_each(variant);
    if variant.moves() || variant.perceives() {
        let clock = Some(system.state_dim());
        let functions = PositionConstraints::new(axes, &variant.constraints, clock)?;
        let model = TimeVaryingConstraints::new(system, functions, &gammas, probe, 0.0, search)?;
        if variant.perceives() {
            return Ok(VariantModel::new(MeasuredConstraints(model), kinds));
        }
        return Ok(VariantModel::new(model, kinds));
    }
    let functions = PositionConstraints::new(axes, &variant.constraints, None)?;
    let model = AutoDiffConstraints::new(system, functions, &gammas, probe, search)?;
    Ok(VariantModel::new(model, kinds))
}

/// The variant's motions (SPEC 11) on its exact linear model.
pub(super) fn with_motions(
    mut model: LinearConstraints,
    variant: &Variant,
) -> Result<LinearConstraints, SimError> {
    for (i, motion) in variant.motions().into_iter().enumerate() {
        if let Some(motion) = motion {
            model = model.with_motion(i, motion)?;
        }
    }
    Ok(model)
}

/// The exact linear model of `variant` with its motions, when the plant has one
/// ([`PlantKind::linear_model`]), else automatic differentiation on `system`.
pub(super) fn linear_or_autodiff<S: ControlAffineSystem + Clone + Debug + 'static>(
    plant: &dyn PlantKind,
    system: impl FnOnce() -> Result<S, SimError>,
    variant: &Variant,
    probe: &[f64],
) -> Result<VariantModel, SimError> {
    match plant.linear_model(variant) {
        Some(model) => Ok(VariantModel::new(
            with_motions(model?, variant)?,
            one_row_each(variant),
        )),
        None => autodiff_model(system()?, plant.axes(), variant, probe),
    }
}
