//! The filters: [`OutputFilter`], a corrective law with its buffers and the input
//! limits, run on constraint outputs the caller fills (its own dynamics, another
//! library); and [`InvarianceFilter`], the same on a [`ConstraintModel`] that fills
//! the outputs from the plant state. Both correct the command through one path: a
//! declared model error (SPEC 14.1) and one sample of actuation delay (SPEC 14.3)
//! applied to the outputs, then the law, then the input limits (SPEC 10).

use crate::constraint_model::{check_time, ConstraintModel};
use crate::error::Error;
use crate::input_limits::InputLimits;
use crate::invariance_function::taylor_step;
use crate::laws::{CorrectiveLaw, Report, Workspace};
use crate::measurement::Measurement;
use crate::model_error::ModelErrorBound;
use crate::outputs::ConstraintOutputs;
use crate::polynomial::MAX_RELATIVE_DEGREE;

/// A safety filter on constraint outputs the caller provides: at every sample fill
/// [`OutputFilter::outputs_mut`] (`xi_i`, `a_i`, `b_i` of every constraint, SPEC 1)
/// and call [`OutputFilter::step`]. All buffers are allocated in
/// [`OutputFilter::new`].
#[derive(Debug)]
pub struct OutputFilter<L> {
    law: L,
    outputs: ConstraintOutputs,
    /// The outputs the law reads when a model error or a delay is declared:
    /// `b + eps` (14.1) and the state predicted through the delay (14.3).
    working: ConstraintOutputs,
    workspace: Workspace,
    command: Vec<f64>,
    limits: Option<InputLimits>,
    /// `eps_i`, the declared bound on the model error of constraint `i`.
    model_error: Vec<f64>,
    /// The command acting over the coming interval when the plant applies each
    /// command one sample late (SPEC 14.3).
    held: Option<Vec<f64>>,
}

impl<L: CorrectiveLaw> OutputFilter<L> {
    /// A filter running `law` on outputs of the layout of `outputs` (their
    /// relative degrees, `gamma` and input dimension); the values are the
    /// caller's to fill before every step.
    pub fn new(outputs: ConstraintOutputs, mut law: L) -> Self {
        law.prepare(&outputs);
        let workspace = Workspace::new(&outputs);
        let command = vec![0.0; outputs.input_dim()];
        Self {
            law,
            working: outputs.clone(),
            model_error: vec![0.0; outputs.len()],
            outputs,
            workspace,
            command,
            limits: None,
            held: None,
        }
    }

    /// Declares the bound `eps_i >= 0` on the model error of every constraint's
    /// pseudo input, `|z_true,i - (a_i^T u + b_i)| <= eps_i` (SPEC 14): every law
    /// then runs on `b_i + eps_i`, so its targets hold for every plant within the
    /// bound. It holds until changed; all zeros (the default) is the exact model.
    /// With a model error the report's pseudo inputs and targets are those of the
    /// upper bound `a^T u + b + eps`.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] unless one entry per constraint,
    /// [`Error::InvalidParameter`] for a negative or non-finite entry; the bound
    /// is then left as it was.
    pub fn set_model_error(&mut self, eps: &[f64]) -> Result<(), Error> {
        if eps.len() != self.model_error.len() {
            return Err(Error::DimensionMismatch {
                what: "model error bounds (one per constraint)",
                expected: self.model_error.len(),
                got: eps.len(),
            });
        }
        if let Some(&value) = eps.iter().find(|e| !(e.is_finite() && **e >= 0.0)) {
            return Err(Error::InvalidParameter {
                name: "model error bound",
                value,
                reason: "must be finite and >= 0",
            });
        }
        self.model_error.copy_from_slice(eps);
        Ok(())
    }

    /// The declared bound on the model error of every constraint.
    pub fn model_error(&self) -> &[f64] {
        &self.model_error
    }

    /// The filter for a plant that applies each command one sample late: the
    /// command computed from the outputs at `t_k` acts from `t_(k+1)` on, while
    /// the previous one acts over `[t_k, t_(k+1))` (SPEC 14.3). Before the law
    /// runs, every output state is predicted to `t_(k+1)` by the Taylor step (23)
    /// with the held command's pseudo input (`b + eps` with a model error), so
    /// the command is computed for the state it will act from. The held command
    /// starts at zero ([`OutputFilter::set_held_command`] sets it).
    pub fn with_actuation_delay(mut self) -> Self {
        self.held = Some(vec![0.0; self.command.len()]);
        self
    }

    /// Whether the filter predicts through one sample of actuation delay.
    pub fn has_actuation_delay(&self) -> bool {
        self.held.is_some()
    }

    /// Sets the command that acts over the coming interval (the one the plant
    /// received last), for a filter with actuation delay.
    ///
    /// # Errors
    /// [`Error::InvalidModel`] without a delay, [`Error::DimensionMismatch`] or
    /// [`Error::NonFinite`] for a bad command.
    pub fn set_held_command(&mut self, u: &[f64]) -> Result<(), Error> {
        crate::outputs::check_vector("held command", u, self.command.len())?;
        match &mut self.held {
            Some(held) => {
                held.copy_from_slice(u);
                Ok(())
            }
            None => Err(Error::InvalidModel {
                what: "held command",
                reason: "the filter has no actuation delay (with_actuation_delay)",
            }),
        }
    }

    /// The outputs the law read at the last sample: as filled, or with `b + eps`
    /// and the state predicted through the delay when those are declared.
    pub fn working_outputs(&self) -> &ConstraintOutputs {
        if self.is_plain() {
            &self.outputs
        } else {
            &self.working
        }
    }

    fn is_plain(&self) -> bool {
        self.held.is_none() && self.model_error.iter().all(|&e| e == 0.0)
    }

    /// The working outputs of SPEC 14: `b + eps`, then the output states
    /// predicted over one interval under the held command.
    fn prepare_working(&mut self, sampling_interval: f64) -> Result<(), Error> {
        self.outputs.validate()?;
        crate::outputs::check_sampling_interval(sampling_interval)?;
        self.working.copy_values_from(&self.outputs);
        for (i, &eps) in self.model_error.iter().enumerate() {
            *self.working.row_mut(i).2 += eps;
        }
        if let Some(held) = &self.held {
            let mut next = [0.0; MAX_RELATIVE_DEGREE];
            for i in 0..self.working.len() {
                let z = self.working.pseudo_input(i, held);
                let (xi, _, _) = self.working.row_mut(i);
                let r = xi.len();
                taylor_step(xi, z, sampling_interval, &mut next[..r]);
                xi.copy_from_slice(&next[..r]);
            }
        }
        Ok(())
    }

    /// The filter with input limits `u_min <= u <= u_max` (SPEC 10): a command of
    /// the law inside the box is left as it is, one outside becomes the QP (16)
    /// with the box, or the slack QP's when no command in the box meets the
    /// targets, and the report says which.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] unless the box has one pair per input.
    pub fn with_input_limits(mut self, limits: InputLimits) -> Result<Self, Error> {
        self.set_input_limits(Some(limits))?;
        Ok(self)
    }

    /// Sets or removes (`None`) the input limits between samples.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] unless the box has one pair per input; the
    /// limits are then left as they were.
    pub fn set_input_limits(&mut self, limits: Option<InputLimits>) -> Result<(), Error> {
        if let Some(limits) = &limits {
            if limits.len() != self.command.len() {
                return Err(Error::DimensionMismatch {
                    what: "input limits",
                    expected: self.command.len(),
                    got: limits.len(),
                });
            }
            self.workspace.reserve_input_limits();
        }
        self.limits = limits;
        Ok(())
    }

    /// The input limits, if any.
    pub fn input_limits(&self) -> Option<&InputLimits> {
        self.limits.as_ref()
    }

    /// The outputs the next step reads.
    pub fn outputs(&self) -> &ConstraintOutputs {
        &self.outputs
    }

    /// The outputs, to fill before a step.
    pub fn outputs_mut(&mut self) -> &mut ConstraintOutputs {
        &mut self.outputs
    }

    /// One sample on the outputs as filled: nominal command `u_no`, sampling
    /// interval `T_A`. Returns the command to hold over the next interval, inside
    /// the input limits if there are any. Allocates nothing unless a fallback that
    /// allocates runs; never a non-finite command.
    ///
    /// # Errors
    /// As [`CorrectiveLaw::correct`].
    pub fn step(&mut self, u_no: &[f64], sampling_interval: f64) -> Result<&[f64], Error> {
        let plain = self.is_plain();
        if !plain {
            self.prepare_working(sampling_interval)?;
        }
        let outputs = if plain { &self.outputs } else { &self.working };
        self.law.correct(
            outputs,
            u_no,
            sampling_interval,
            &mut self.workspace,
            &mut self.command,
        )?;
        crate::input_limits::enforce(
            self.limits.as_ref(),
            &self.law,
            outputs,
            u_no,
            sampling_interval,
            &mut self.workspace,
            &mut self.command,
        );
        if let Some(held) = &mut self.held {
            held.copy_from_slice(&self.command);
        }
        Ok(&self.command)
    }

    /// As [`OutputFilter::step`], writing the command into `u` (length `m`) and
    /// returning the report of the sample, so that both can be read at once.
    ///
    /// # Errors
    /// As [`OutputFilter::step`], and [`Error::DimensionMismatch`] for `u`.
    pub fn step_into(
        &mut self,
        u_no: &[f64],
        sampling_interval: f64,
        u: &mut [f64],
    ) -> Result<&Report, Error> {
        self.check_command_buffer(u)?;
        self.step(u_no, sampling_interval)?;
        u.copy_from_slice(&self.command);
        Ok(self.workspace.report())
    }

    fn check_command_buffer(&self, u: &[f64]) -> Result<(), Error> {
        if u.len() != self.command.len() {
            return Err(Error::DimensionMismatch {
                what: "u",
                expected: self.command.len(),
                got: u.len(),
            });
        }
        Ok(())
    }

    /// What the law did at the last sample.
    pub fn report(&self) -> &Report {
        self.workspace.report()
    }

    /// The last command.
    pub fn command(&self) -> &[f64] {
        &self.command
    }

    /// The law.
    pub fn law(&self) -> &L {
        &self.law
    }

    /// The law, to change its parameters between samples.
    pub fn law_mut(&mut self) -> &mut L {
        &mut self.law
    }
}

/// A safety filter between a nominal controller and the plant: at every sample it
/// evaluates the constraint model at the measured state and runs an
/// [`OutputFilter`] on the outputs. The model's data and every buffer are
/// allocated in [`InvarianceFilter::new`].
pub struct InvarianceFilter<M: ConstraintModel, L> {
    model: M,
    data: M::Data,
    filter: OutputFilter<L>,
    /// The declared model error and its buffer (SPEC 14).
    model_error: Option<(Box<dyn ModelErrorBound>, Vec<f64>)>,
}

impl<M: ConstraintModel + std::fmt::Debug, L: std::fmt::Debug> std::fmt::Debug
    for InvarianceFilter<M, L>
{
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("InvarianceFilter")
            .field("model", &self.model)
            .field("filter", &self.filter)
            .finish_non_exhaustive()
    }
}

impl<M: ConstraintModel, L: CorrectiveLaw> InvarianceFilter<M, L> {
    /// A filter for `model` running `law`.
    ///
    /// # Errors
    /// As [`ConstraintOutputs::new`] for an inconsistent model.
    pub fn new(model: M, law: L) -> Result<Self, Error> {
        let outputs = model.outputs()?;
        let data = model.new_data();
        Ok(Self {
            model,
            data,
            filter: OutputFilter::new(outputs, law),
            model_error: None,
        })
    }

    /// The filter with a declared bound on the model error (SPEC 14), evaluated
    /// at every sample before the law runs: every law then keeps its targets for
    /// every plant within the bound ([`OutputFilter::set_model_error`]).
    pub fn with_model_error(mut self, bound: impl ModelErrorBound + 'static) -> Self {
        let eps = vec![0.0; self.filter.outputs().len()];
        self.model_error = Some((Box::new(bound), eps));
        self
    }

    /// The filter for a plant that applies each command one sample late
    /// ([`OutputFilter::with_actuation_delay`], SPEC 14.3).
    pub fn with_actuation_delay(mut self) -> Self {
        self.filter = self.filter.with_actuation_delay();
        self
    }

    /// The declared model error bound of the last sample, per constraint (zeros
    /// without one).
    pub fn model_error(&self) -> &[f64] {
        self.filter.model_error()
    }

    /// Whether the filter predicts through one sample of actuation delay.
    pub fn has_actuation_delay(&self) -> bool {
        self.filter.has_actuation_delay()
    }

    /// The bound at `(t, x)` into the output filter.
    fn apply_model_error(&mut self, t: f64, x: &[f64]) -> Result<(), Error> {
        if let Some((bound, eps)) = &mut self.model_error {
            bound.bound(t, x, self.filter.outputs(), self.filter.input_limits(), eps)?;
            self.filter.set_model_error(eps)?;
        }
        Ok(())
    }

    /// The filter with input limits (see [`OutputFilter::with_input_limits`]).
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] unless the box has one pair per input.
    pub fn with_input_limits(mut self, limits: InputLimits) -> Result<Self, Error> {
        self.filter.set_input_limits(Some(limits))?;
        Ok(self)
    }

    /// Sets or removes (`None`) the input limits between samples.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] unless the box has one pair per input; the
    /// limits are then left as they were.
    pub fn set_input_limits(&mut self, limits: Option<InputLimits>) -> Result<(), Error> {
        self.filter.set_input_limits(limits)
    }

    /// The input limits, if any.
    pub fn input_limits(&self) -> Option<&InputLimits> {
        self.filter.input_limits()
    }

    /// One sample: state `x`, nominal command `u_no`, sampling interval `T_A`.
    /// Returns the command to hold over the next interval, inside the input limits
    /// if there are any. Allocates nothing unless a fallback that allocates runs;
    /// never a non-finite command.
    ///
    /// # Errors
    /// Wrong dimensions, non-finite inputs or model values, `T_A <= 0`;
    /// [`Error::TimeRequired`] for a model whose constraints move (call
    /// [`InvarianceFilter::step_at`] with the sample's time).
    pub fn step(
        &mut self,
        x: &[f64],
        u_no: &[f64],
        sampling_interval: f64,
    ) -> Result<&[f64], Error> {
        self.model
            .evaluate(x, &mut self.data, self.filter.outputs_mut())?;
        self.apply_model_error(0.0, x)?;
        self.filter.step(u_no, sampling_interval)
    }

    /// One sample at time `t` (SPEC 11): as [`InvarianceFilter::step`], with the
    /// model evaluated at `(x, t)` ([`ConstraintModel::evaluate_at`]), so that
    /// constraints that move are predicted from their state at `t`. For a
    /// time-invariant model it returns what [`InvarianceFilter::step`] returns.
    ///
    /// # Errors
    /// As [`InvarianceFilter::step`], and [`Error::NonFinite`] for a non-finite `t`.
    pub fn step_at(
        &mut self,
        t: f64,
        x: &[f64],
        u_no: &[f64],
        sampling_interval: f64,
    ) -> Result<&[f64], Error> {
        check_time(t)?;
        self.model
            .evaluate_at(t, x, &mut self.data, self.filter.outputs_mut())?;
        self.apply_model_error(t, x)?;
        self.filter.step(u_no, sampling_interval)
    }

    /// As [`InvarianceFilter::step_into`] at time `t` (see
    /// [`InvarianceFilter::step_at`]).
    ///
    /// # Errors
    /// As [`InvarianceFilter::step_at`], and [`Error::DimensionMismatch`] for `u`.
    pub fn step_into_at(
        &mut self,
        t: f64,
        x: &[f64],
        u_no: &[f64],
        sampling_interval: f64,
        u: &mut [f64],
    ) -> Result<&Report, Error> {
        self.filter.check_command_buffer(u)?;
        self.step_at(t, x, u_no, sampling_interval)?;
        u.copy_from_slice(self.filter.command());
        Ok(self.filter.report())
    }

    /// As [`InvarianceFilter::step`], writing the command into `u` (length `m`) and
    /// returning the report of the sample, so that both can be read at once.
    ///
    /// # Errors
    /// As [`InvarianceFilter::step`], and [`Error::DimensionMismatch`] for `u`.
    pub fn step_into(
        &mut self,
        x: &[f64],
        u_no: &[f64],
        sampling_interval: f64,
        u: &mut [f64],
    ) -> Result<&Report, Error> {
        self.filter.check_command_buffer(u)?;
        self.step(x, u_no, sampling_interval)?;
        u.copy_from_slice(self.filter.command());
        Ok(self.filter.report())
    }

    /// What the law did at the last sample.
    pub fn report(&self) -> &Report {
        self.filter.report()
    }

    /// The constraints' outputs at the last sample.
    pub fn outputs(&self) -> &ConstraintOutputs {
        self.filter.outputs()
    }

    /// The last command.
    pub fn command(&self) -> &[f64] {
        self.filter.command()
    }

    /// The constraint model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The constraint model, to set parameters that change between samples (a
    /// measured obstacle, say). Its layout (constraints, relative degrees, input
    /// dimension) must stay the one the filter was built for: a step checks it and
    /// fails otherwise.
    pub fn model_mut(&mut self) -> &mut M {
        &mut self.model
    }

    /// Sets what a sensor measured of constraint `row` before the next sample
    /// (SPEC 13): [`ConstraintModel::set_measurement`] on the filter's model.
    /// Allocates nothing; step with [`InvarianceFilter::step_at`] at the sample's
    /// time, since a measured constraint moves.
    ///
    /// # Errors
    /// As [`ConstraintModel::set_measurement`].
    pub fn set_measurement(&mut self, row: usize, measurement: &Measurement) -> Result<(), Error> {
        self.model.set_measurement(row, measurement)
    }

    /// The model's data at the last sample (the robot's kinematics, say).
    pub fn model_data(&self) -> &M::Data {
        &self.data
    }

    /// The law.
    pub fn law(&self) -> &L {
        self.filter.law()
    }

    /// The law, to change its parameters between samples.
    pub fn law_mut(&mut self) -> &mut L {
        self.filter.law_mut()
    }

    /// The output-level filter inside.
    pub fn output_filter(&self) -> &OutputFilter<L> {
        &self.filter
    }

    /// The output-level filter inside, to set its held command or a model error
    /// of its own.
    pub fn output_filter_mut(&mut self) -> &mut OutputFilter<L> {
        &mut self.filter
    }
}
