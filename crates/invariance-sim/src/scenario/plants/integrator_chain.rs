//! `integrator_chain`: chains of integrators `q_j^(r) = u_j`.

use super::super::check::Check;
use super::super::model::VariantModel;
use super::super::variant::Variant;
use super::kind::PlantKind;
use super::models::linear_or_autodiff;
use crate::error::{ScenarioError, SimError};
use crate::plant::{IntegratorChain, Plant};
use invariance_control::{LinearConstraint, LinearConstraints};
use serde::Deserialize;

/// Chains of integrators `q_j^(r) = u_j` on `axes` axes, exact zero-order-hold
/// step; planes through the exact linear model, other constraints through
/// automatic differentiation.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntegratorChainSpec {
    /// Number of axes `p`.
    pub axes: usize,
    /// Order `r` of every chain, 1 to 4: the state is `(q, q', ..., q^(r-1))`.
    pub order: usize,
}

impl IntegratorChainSpec {
    fn chain(&self) -> Result<IntegratorChain, SimError> {
        IntegratorChain::new(self.axes, self.order)
    }
}

impl PlantKind for IntegratorChainSpec {
    fn axes(&self) -> usize {
        self.axes
    }

    fn state_dim(&self) -> usize {
        self.axes * self.order
    }

    fn check(&self, check: &Check<'_>) -> Result<(), ScenarioError> {
        // The constructor is the validator; its parameter names are the fields.
        self.chain().map(|_| ()).map_err(|e| match &e {
            SimError::InvalidParameter { name: "axes", .. } => {
                check.constructor("plant.axes", self.axes, &e)
            }
            _ => check.constructor("plant.order", self.order, &e),
        })
    }

    fn plant(&self) -> Result<Box<dyn Plant>, SimError> {
        Ok(Box::new(self.chain()?))
    }

    fn constraint_model(&self, variant: &Variant, probe: &[f64]) -> Result<VariantModel, SimError> {
        linear_or_autodiff(self, || self.chain(), variant, probe)
    }

    fn linear_model(&self, variant: &Variant) -> Option<Result<LinearConstraints, SimError>> {
        if !variant.is_linear() {
            return None;
        }
        let build = || {
            let chain = self.chain()?;
            // Position planes lifted to the state: zeros on the derivatives.
            let n = self.state_dim();
            let lifted: Vec<_> = variant
                .planes
                .iter()
                .map(|plane| {
                    let mut normal = plane.normal.clone();
                    normal.resize(n, 0.0);
                    LinearConstraint::new(normal, plane.offset, plane.gamma)
                })
                .collect();
            Ok(LinearConstraints::new(
                &chain.drift_matrix(),
                &chain.input_matrix(),
                &lifted,
            )?)
        };
        Some(build())
    }
}
