//! The invariance filter: a constraint model, a corrective law and their buffers,
//! one call per sample.

use crate::error::Error;
use crate::input_limits::InputLimits;
use crate::laws::{CorrectiveLaw, Report, Workspace};
use crate::outputs::{ConstraintModel, ConstraintOutputs};

/// A safety filter between a nominal controller and the plant: at every sample it
/// evaluates the constraints at the measured state and lets the law turn `u_no`
/// into the command. All buffers are allocated in [`InvarianceFilter::new`].
#[derive(Debug)]
pub struct InvarianceFilter<M, L> {
    model: M,
    law: L,
    outputs: ConstraintOutputs,
    workspace: Workspace,
    command: Vec<f64>,
    limits: Option<InputLimits>,
}

impl<M: ConstraintModel, L: CorrectiveLaw> InvarianceFilter<M, L> {
    /// A filter for `model` running `law`.
    ///
    /// # Errors
    /// As [`ConstraintOutputs::new`] for an inconsistent model.
    pub fn new(model: M, mut law: L) -> Result<Self, Error> {
        let outputs = model.outputs()?;
        law.prepare(&outputs);
        let workspace = Workspace::new(&outputs);
        let command = vec![0.0; model.input_dim()];
        Ok(Self {
            model,
            law,
            outputs,
            workspace,
            command,
            limits: None,
        })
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

    /// One sample: state `x`, nominal command `u_no`, sampling interval `T_A`.
    /// Returns the command to hold over the next interval, inside the input limits
    /// if there are any. No allocation unless the QP fallback runs or the limits
    /// change the command; never a non-finite command.
    ///
    /// The model is evaluated without a time ([`ConstraintModel::evaluate`]): for
    /// constraints that move, that is the time `0`; call
    /// [`InvarianceFilter::step_at`] with the sample's time instead.
    ///
    /// # Errors
    /// Wrong dimensions, non-finite inputs or model values, `T_A <= 0`.
    pub fn step(
        &mut self,
        x: &[f64],
        u_no: &[f64],
        sampling_interval: f64,
    ) -> Result<&[f64], Error> {
        self.model.evaluate(x, &mut self.outputs)?;
        self.correct(u_no, sampling_interval)
    }

    /// The law on the outputs just evaluated, then the input limits.
    fn correct(&mut self, u_no: &[f64], sampling_interval: f64) -> Result<&[f64], Error> {
        self.law.correct(
            &self.outputs,
            u_no,
            sampling_interval,
            &mut self.workspace,
            &mut self.command,
        )?;
        crate::input_limits::enforce(
            self.limits.as_ref(),
            &self.law,
            &self.outputs,
            u_no,
            sampling_interval,
            &mut self.workspace,
            &mut self.command,
        );
        Ok(&self.command)
    }

    /// `u` must have the command's length.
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
        if !t.is_finite() {
            return Err(Error::NonFinite {
                what: "time",
                index: 0,
                value: t,
            });
        }
        self.model.evaluate_at(t, x, &mut self.outputs)?;
        self.correct(u_no, sampling_interval)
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
        self.check_command_buffer(u)?;
        self.step_at(t, x, u_no, sampling_interval)?;
        u.copy_from_slice(&self.command);
        Ok(self.workspace.report())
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
        self.check_command_buffer(u)?;
        self.step(x, u_no, sampling_interval)?;
        u.copy_from_slice(&self.command);
        Ok(self.workspace.report())
    }

    /// What the law did at the last sample.
    pub fn report(&self) -> &Report {
        self.workspace.report()
    }

    /// The constraints' outputs at the last sample.
    pub fn outputs(&self) -> &ConstraintOutputs {
        &self.outputs
    }

    /// The last command.
    pub fn command(&self) -> &[f64] {
        &self.command
    }

    /// The constraint model.
    pub fn model(&self) -> &M {
        &self.model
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
