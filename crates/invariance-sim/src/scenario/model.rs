//! A variant's constraint model on its plant, built once when the scenario is
//! built; every run (its filter, its monitor) gets its own copy.

use invariance_control::{ConstraintModel, DynConstraintModel};
use std::fmt::Debug;

/// A constraint model that copies itself, type erased, for one run.
trait SharedModel: Debug + Send + Sync {
    fn copy(&self) -> DynConstraintModel;
    fn boxed(&self) -> Box<dyn SharedModel>;
}

impl<M> SharedModel for M
where
    M: ConstraintModel + Clone + Debug + Send + Sync + 'static,
    M::Data: Sync + 'static,
{
    fn copy(&self) -> DynConstraintModel {
        DynConstraintModel::new(self.clone())
    }

    fn boxed(&self) -> Box<dyn SharedModel> {
        Box::new(self.clone())
    }
}

/// The constraint model of one variant on the scenario's plant and the kind of
/// each of its rows (a robot kind may add several rows).
#[derive(Debug)]
pub struct VariantModel {
    model: Box<dyn SharedModel>,
    row_kinds: Vec<&'static str>,
}

impl Clone for VariantModel {
    fn clone(&self) -> Self {
        Self {
            model: self.model.boxed(),
            row_kinds: self.row_kinds.clone(),
        }
    }
}

impl VariantModel {
    /// `model` with the kind (as in `kind = "..."`) of each of its rows: the one
    /// place a scenario's constraint model is boxed.
    pub(crate) fn new<M>(model: M, row_kinds: Vec<&'static str>) -> Self
    where
        M: ConstraintModel + Clone + Debug + Send + Sync + 'static,
        M::Data: Sync + 'static,
    {
        Self {
            model: Box::new(model),
            row_kinds,
        }
    }

    /// A copy of the model for one run.
    pub fn instance(&self) -> DynConstraintModel {
        self.model.copy()
    }

    /// The kind of every row, in row order.
    pub fn row_kinds(&self) -> &[&'static str] {
        &self.row_kinds
    }
}
