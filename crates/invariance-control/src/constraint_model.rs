//! The source of a sample's [`ConstraintOutputs`]: a constraint model, split into an
//! immutable **model** and its per-evaluation **data**.
//!
//! ## The model/data split
//!
//! A [`ConstraintModel`] describes the constraints (their relative degrees, their
//! `gamma`, the plant they live on) and never changes while it is evaluated: every
//! method takes `&self`. What an evaluation writes besides the outputs (the robot's
//! kinematics and mass-matrix factor, per-point Jacobians) lives in the model's
//! [`ConstraintModel::Data`], created once by [`ConstraintModel::new_data`] and lent
//! to every evaluation. So one model can be shared by several filters, a monitor and
//! several threads (`Arc<M>` is a model too), each with data of its own, and no
//! evaluation takes a lock or allocates. Models without working memory use `()`.
//!
//! Parameters that change between samples (a measured obstacle position, say) are
//! set on the model between evaluations: the one generic way is
//! [`ConstraintModel::set_measurement`] (SPEC 13), which every model with geometry
//! takes without allocating; [`crate::InvarianceFilter::set_measurement`] and
//! [`crate::InvarianceFilter::model_mut`] reach the filter's model.
//!
//! For a model chosen at run time, [`DynConstraintModel`] erases the type: its data
//! is the inner model's, boxed once.

use std::any::Any;
use std::fmt;
use std::sync::Arc;

use crate::error::Error;
use crate::measurement::{not_measurable, Measurement};
use crate::outputs::ConstraintOutputs;

/// A source of [`ConstraintOutputs`] from the plant state: analytic, automatic
/// differentiation, linear, or a rigid-body robot (see [`crate::models`]).
pub trait ConstraintModel {
    /// The working memory of one evaluation (module docs); `()` for models that
    /// need none.
    type Data: Send;

    /// Dimension `n` of the plant state.
    fn state_dim(&self) -> usize;
    /// Number `m` of plant inputs.
    fn input_dim(&self) -> usize;
    /// Relative degree `r_i` of every constraint.
    fn relative_degrees(&self) -> &[usize];
    /// Controller parameter `gamma_i` of every constraint.
    fn gammas(&self) -> &[f64];

    /// Working memory for evaluations of this model, sized once: the only
    /// allocation an evaluation needs.
    fn new_data(&self) -> Self::Data;

    /// True when some constraint depends on time, `h(x, t)` (SPEC 11): such a
    /// model must be evaluated with [`ConstraintModel::evaluate_at`].
    fn is_time_varying(&self) -> bool {
        false
    }

    /// Fills `out` at state `x`, with `data` from [`ConstraintModel::new_data`] of
    /// this model. Must not allocate.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] for a state of the wrong length or buffers of
    /// another layout; [`Error::TimeRequired`] for a model that moves; models may
    /// also report non-finite results.
    fn evaluate(
        &self,
        x: &[f64],
        data: &mut Self::Data,
        out: &mut ConstraintOutputs,
    ) -> Result<(), Error>;

    /// Fills `out` at state `x` and time `t`, for constraints `h(x, t)` that move
    /// (SPEC 11): the output derivatives then include the time derivatives.
    /// Time-invariant models keep the default, which checks `t` and calls
    /// [`ConstraintModel::evaluate`]. Must not allocate.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a non-finite `t`; as [`ConstraintModel::evaluate`].
    fn evaluate_at(
        &self,
        t: f64,
        x: &[f64],
        data: &mut Self::Data,
        out: &mut ConstraintOutputs,
    ) -> Result<(), Error> {
        check_time(t)?;
        self.evaluate(x, data, out)
    }

    /// Output buffers sized for this model.
    ///
    /// # Errors
    /// As [`ConstraintOutputs::new`].
    fn outputs(&self) -> Result<ConstraintOutputs, Error> {
        ConstraintOutputs::new(self.input_dim(), self.relative_degrees(), self.gammas())
    }

    /// Sets what a sensor measured of constraint `row` (SPEC 13): an obstacle's
    /// centre or a plane's offset with their rates, predicted with constant
    /// acceleration until the next measurement; [`Measurement::Clear`] returns to
    /// the model's own geometry. A row with a measurement makes the model time
    /// varying. Allocates nothing. Models without geometry keep the default, which
    /// refuses.
    ///
    /// # Errors
    /// [`Error::InvalidModel`] for a model or row that takes no such measurement,
    /// [`Error::DimensionMismatch`] for a row out of range, [`Error::NonFinite`]
    /// for a non-finite value; the model is then unchanged.
    fn set_measurement(&mut self, row: usize, measurement: &Measurement) -> Result<(), Error> {
        let _ = (row, measurement);
        Err(not_measurable("this model takes no run-time data"))
    }
}

/// Checks a time argument: finite.
///
/// # Errors
/// [`Error::NonFinite`] naming the time.
pub fn check_time(t: f64) -> Result<(), Error> {
    if t.is_finite() {
        Ok(())
    } else {
        Err(Error::NonFinite {
            what: "time",
            index: 0,
            value: t,
        })
    }
}

/// The error of [`ConstraintModel::evaluate`] on a model that moves.
pub(crate) fn time_required() -> Error {
    Error::TimeRequired
}

macro_rules! forward_model {
    ($wrapper:ident, $inner_mut:expr) => {
        impl<M: ConstraintModel + ?Sized> ConstraintModel for $wrapper<M> {
            type Data = M::Data;

            fn state_dim(&self) -> usize {
                (**self).state_dim()
            }

            fn input_dim(&self) -> usize {
                (**self).input_dim()
            }

            fn relative_degrees(&self) -> &[usize] {
                (**self).relative_degrees()
            }

            fn gammas(&self) -> &[f64] {
                (**self).gammas()
            }

            fn new_data(&self) -> Self::Data {
                (**self).new_data()
            }

            fn is_time_varying(&self) -> bool {
                (**self).is_time_varying()
            }

            fn evaluate(
                &self,
                x: &[f64],
                data: &mut Self::Data,
                out: &mut ConstraintOutputs,
            ) -> Result<(), Error> {
                (**self).evaluate(x, data, out)
            }

            fn evaluate_at(
                &self,
                t: f64,
                x: &[f64],
                data: &mut Self::Data,
                out: &mut ConstraintOutputs,
            ) -> Result<(), Error> {
                (**self).evaluate_at(t, x, data, out)
            }

            fn set_measurement(
                &mut self,
                row: usize,
                measurement: &Measurement,
            ) -> Result<(), Error> {
                let inner_mut: fn(&mut $wrapper<M>) -> Result<&mut M, Error> = $inner_mut;
                inner_mut(self)?.set_measurement(row, measurement)
            }
        }
    };
}

forward_model!(Box, |model: &mut Box<M>| Ok(&mut **model));
forward_model!(Arc, |model: &mut Arc<M>| Arc::get_mut(model).ok_or_else(
    || not_measurable(
        "the model is shared (an Arc with other owners): measure each filter's own copy"
    )
));

/// The object-safe face of a [`ConstraintModel`] whose data is boxed behind `Any`.
trait ErasedModel: Send + Sync {
    fn erased_state_dim(&self) -> usize;
    fn erased_input_dim(&self) -> usize;
    fn erased_relative_degrees(&self) -> &[usize];
    fn erased_gammas(&self) -> &[f64];
    fn erased_is_time_varying(&self) -> bool;
    fn erased_new_data(&self) -> Box<dyn Any + Send + Sync>;
    fn erased_evaluate_at(
        &self,
        t: Option<f64>,
        x: &[f64],
        data: &mut (dyn Any + Send + Sync),
        out: &mut ConstraintOutputs,
    ) -> Result<(), Error>;
    fn erased_set_measurement(
        &mut self,
        row: usize,
        measurement: &Measurement,
    ) -> Result<(), Error>;
    fn erased_as_any(&self) -> &dyn Any;
    fn erased_as_any_mut(&mut self) -> &mut dyn Any;
    fn erased_type_name(&self) -> &'static str;
}

impl<M> ErasedModel for M
where
    M: ConstraintModel + Send + Sync + 'static,
    M::Data: Sync + 'static,
{
    fn erased_state_dim(&self) -> usize {
        ConstraintModel::state_dim(self)
    }

    fn erased_input_dim(&self) -> usize {
        ConstraintModel::input_dim(self)
    }

    fn erased_relative_degrees(&self) -> &[usize] {
        ConstraintModel::relative_degrees(self)
    }

    fn erased_gammas(&self) -> &[f64] {
        ConstraintModel::gammas(self)
    }

    fn erased_is_time_varying(&self) -> bool {
        ConstraintModel::is_time_varying(self)
    }

    fn erased_new_data(&self) -> Box<dyn Any + Send + Sync> {
        Box::new(ConstraintModel::new_data(self))
    }

    fn erased_evaluate_at(
        &self,
        t: Option<f64>,
        x: &[f64],
        data: &mut (dyn Any + Send + Sync),
        out: &mut ConstraintOutputs,
    ) -> Result<(), Error> {
        let Some(data) = data.downcast_mut::<M::Data>() else {
            return Err(Error::InvalidModel {
                what: "model data",
                reason: "was created by another model (use the model's own new_data)",
            });
        };
        match t {
            Some(t) => ConstraintModel::evaluate_at(self, t, x, data, out),
            None => ConstraintModel::evaluate(self, x, data, out),
        }
    }

    fn erased_set_measurement(
        &mut self,
        row: usize,
        measurement: &Measurement,
    ) -> Result<(), Error> {
        ConstraintModel::set_measurement(self, row, measurement)
    }

    fn erased_as_any(&self) -> &dyn Any {
        self
    }

    fn erased_as_any_mut(&mut self) -> &mut dyn Any {
        self
    }

    fn erased_type_name(&self) -> &'static str {
        std::any::type_name::<M>()
    }
}

/// A constraint model whose type is chosen at run time (a scenario file, a binding):
/// any `ConstraintModel + Send + Sync + 'static`, with its data (`Send + Sync`) boxed once in
/// [`ConstraintModel::new_data`]. Evaluating it costs one virtual call and one type
/// check of the data; nothing allocates.
pub struct DynConstraintModel(Box<dyn ErasedModel>);

/// The data of a [`DynConstraintModel`]: the inner model's, boxed.
pub struct DynModelData(Box<dyn Any + Send + Sync>);

impl fmt::Debug for DynModelData {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("DynModelData")
    }
}

impl DynConstraintModel {
    /// Erases the type of `model`.
    pub fn new<M>(model: M) -> Self
    where
        M: ConstraintModel + Send + Sync + 'static,
        M::Data: Sync + 'static,
    {
        Self(Box::new(model))
    }

    /// The inner model, if it is an `M`.
    pub fn downcast_ref<M: 'static>(&self) -> Option<&M> {
        self.0.erased_as_any().downcast_ref()
    }

    /// The inner model, if it is an `M`, to set its parameters between samples.
    pub fn downcast_mut<M: 'static>(&mut self) -> Option<&mut M> {
        self.0.erased_as_any_mut().downcast_mut()
    }
}

impl fmt::Debug for DynConstraintModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_tuple("DynConstraintModel")
            .field(&self.0.erased_type_name())
            .finish()
    }
}

impl ConstraintModel for DynConstraintModel {
    type Data = DynModelData;

    fn state_dim(&self) -> usize {
        self.0.erased_state_dim()
    }

    fn input_dim(&self) -> usize {
        self.0.erased_input_dim()
    }

    fn relative_degrees(&self) -> &[usize] {
        self.0.erased_relative_degrees()
    }

    fn gammas(&self) -> &[f64] {
        self.0.erased_gammas()
    }

    fn new_data(&self) -> DynModelData {
        DynModelData(self.0.erased_new_data())
    }

    fn is_time_varying(&self) -> bool {
        self.0.erased_is_time_varying()
    }

    fn evaluate(
        &self,
        x: &[f64],
        data: &mut DynModelData,
        out: &mut ConstraintOutputs,
    ) -> Result<(), Error> {
        self.0.erased_evaluate_at(None, x, &mut *data.0, out)
    }

    fn evaluate_at(
        &self,
        t: f64,
        x: &[f64],
        data: &mut DynModelData,
        out: &mut ConstraintOutputs,
    ) -> Result<(), Error> {
        self.0.erased_evaluate_at(Some(t), x, &mut *data.0, out)
    }

    fn set_measurement(&mut self, row: usize, measurement: &Measurement) -> Result<(), Error> {
        self.0.erased_set_measurement(row, measurement)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{LinearConstraint, LinearConstraints, PiecewisePolynomial};
    use nalgebra::DMatrix;

    fn wall() -> LinearConstraints {
        LinearConstraints::cartesian_robot(
            &DMatrix::from_element(1, 1, 2.0),
            &[LinearConstraint::new(vec![1.0], -0.5, -3.0)],
        )
        .unwrap()
    }

    #[test]
    fn the_erased_model_gives_the_inner_models_outputs() {
        let inner = wall();
        let erased = DynConstraintModel::new(wall());
        let (mut a, mut b) = (inner.outputs().unwrap(), erased.outputs().unwrap());
        inner.evaluate(&[0.2, 0.1], &mut (), &mut a).unwrap();
        erased
            .evaluate(&[0.2, 0.1], &mut erased.new_data(), &mut b)
            .unwrap();
        assert_eq!(a.xi(0), b.xi(0));
        assert_eq!(a.a(0), b.a(0));
        assert_eq!(a.b(0), b.b(0));
        assert!(erased.downcast_ref::<LinearConstraints>().is_some());
        assert!(erased.downcast_ref::<u8>().is_none());
    }

    #[test]
    fn data_of_another_model_is_an_error_not_a_panic() {
        let erased = DynConstraintModel::new(wall());
        let mut foreign = DynModelData(Box::new(7_u32));
        let mut out = erased.outputs().unwrap();
        assert!(matches!(
            erased.evaluate(&[0.2, 0.1], &mut foreign, &mut out),
            Err(Error::InvalidModel { .. })
        ));
    }

    #[test]
    fn a_moving_model_needs_a_time_and_a_finite_one() {
        let motion = PiecewisePolynomial::new(vec![0.0, 1.0], &[vec![0.0, 0.1]]).unwrap();
        let moving = DynConstraintModel::new(wall().with_motion(0, motion).unwrap());
        assert!(moving.is_time_varying());
        let mut data = moving.new_data();
        let mut out = moving.outputs().unwrap();
        assert!(matches!(
            moving.evaluate(&[0.2, 0.1], &mut data, &mut out),
            Err(Error::TimeRequired)
        ));
        assert!(matches!(
            moving.evaluate_at(f64::NAN, &[0.2, 0.1], &mut data, &mut out),
            Err(Error::NonFinite { what: "time", .. })
        ));
        moving
            .evaluate_at(0.5, &[0.2, 0.1], &mut data, &mut out)
            .unwrap();
        // h = x - 0.5 + m(0.5) with m(t) = 0.1 t.
        assert!((out.xi(0)[0] - (0.2 - 0.5 + 0.05)).abs() < 1e-15);
    }
}
