//! The filters: [`OutputFilter`], a corrective law with its buffers and the input
//! limits, run on constraint outputs the caller fills (its own dynamics, another
//! library); and [`InvarianceFilter`], the same on a [`ConstraintModel`] that fills
//! the outputs from the plant state. Both correct the command through one path: a
//! declared model error (SPEC 14.1) and one sample of actuation delay (SPEC 14.3)
//! applied to the outputs, then the law, then the input limits (SPEC 10).

use crate::constraint_model::{check_time, ConstraintModel};
use crate::corrective::CommandSource;
use crate::error::Error;
use crate::input_limits::InputLimits;
use crate::invariance_function::taylor_step;
use crate::laws::{CorrectiveLaw, Report, Workspace};
use crate::measurement::Measurement;
use crate::model_error::ModelErrorBound;
use crate::outputs::ConstraintOutputs;
use crate::polynomial::MAX_RELATIVE_DEGREE;

/// The most times the law runs at one sample with a declared model error that
/// depends on the command (SPEC 14.6): first on the model as it is, then, where
/// the bound at the law's command exceeds the bound the law ran on, on a larger
/// bound, and once settled on the smaller bound at the command, at most this many
/// times in all.
pub const MODEL_ERROR_ROUNDS: usize = 4;

/// The factor by which a growing round's bound exceeds the largest bound seen so
/// far (SPEC 14.6), so that the rounds pass the fixed point of `eps -> eps(u(eps))`
/// in a few steps instead of approaching it from below.
pub const MODEL_ERROR_GROWTH: f64 = 1.25;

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
    /// The bound over the interval the held command acts on (SPEC 14.3), `eps`
    /// unless set apart ([`OutputFilter::set_held_model_error`]).
    held_model_error: Vec<f64>,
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
            held_model_error: vec![0.0; outputs.len()],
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
        self.check_model_error(eps)?;
        self.model_error.copy_from_slice(eps);
        self.held_model_error.copy_from_slice(eps);
        Ok(())
    }

    /// For a filter with actuation delay, the bound on the model error over the
    /// interval the held command acts on, where it differs from the bound of the
    /// command the law computes (a bound that depends on the command, SPEC 14.6):
    /// the prediction (14.3) runs on `b + eps_held`, the law on `b + eps`. Set
    /// after [`OutputFilter::set_model_error`], which sets both to its bound.
    ///
    /// # Errors
    /// As [`OutputFilter::set_model_error`].
    pub fn set_held_model_error(&mut self, eps_held: &[f64]) -> Result<(), Error> {
        self.check_model_error(eps_held)?;
        self.held_model_error.copy_from_slice(eps_held);
        Ok(())
    }

    fn check_model_error(&self, eps: &[f64]) -> Result<(), Error> {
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
                // `+ 0.0` where both bounds are the same: the bits of `b + eps`.
                let z = self.working.pseudo_input(i, held)
                    + (self.held_model_error[i] - self.model_error[i]);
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
    /// The declared model error and its buffers (SPEC 14).
    model_error: Option<DeclaredModelError>,
}

/// A declared model error bound with the buffers of its rounds (SPEC 14.6).
struct DeclaredModelError {
    bound: Box<dyn ModelErrorBound>,
    /// The bound the law runs on.
    eps: Vec<f64>,
    /// The bound at the round's command; after the rounds, with the delay, the
    /// larger of it and `at_held`.
    at_command: Vec<f64>,
    /// The bound at the held command (the delay of 14.3).
    at_held: Vec<f64>,
    /// The held command of a delayed plant, restored before every round.
    held: Vec<f64>,
    /// The bound of the last round that settled.
    settled: Vec<f64>,
}

/// Whether a robust run's command misses the model's own targets: its shortfall
/// on `b + eps` exceeds the bound it ran on for some constraint, so that
/// `a_i^T u + b_i > target_i` (SPEC 14.6).
fn misses_the_model(eps: &[f64], report: &Report) -> bool {
    report.shortfall().iter().zip(eps).any(|(s, e)| s > e)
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
        self.set_model_error_bound(Some(Box::new(bound)));
        self
    }

    /// Declares (`Some`) or removes (`None`) the model error bound between
    /// samples, as [`InvarianceFilter::with_model_error`]; allocates its buffers.
    pub fn set_model_error_bound(&mut self, bound: Option<Box<dyn ModelErrorBound>>) {
        let constraints = self.filter.outputs().len();
        self.model_error = bound.map(|bound| DeclaredModelError {
            bound,
            eps: vec![0.0; constraints],
            at_command: vec![0.0; constraints],
            at_held: vec![0.0; constraints],
            held: vec![0.0; self.filter.command.len()],
            settled: vec![0.0; constraints],
        });
        if self.model_error.is_none() {
            self.filter.model_error.fill(0.0);
        }
    }

    /// Turns the prediction through one sample of actuation delay on or off
    /// between samples ([`OutputFilter::with_actuation_delay`]; the held command
    /// starts at zero when turned on).
    pub fn set_actuation_delay(&mut self, delayed: bool) {
        match (delayed, self.filter.held.is_some()) {
            (true, false) => self.filter.held = Some(vec![0.0; self.filter.command.len()]),
            (false, true) => self.filter.held = None,
            _ => {}
        }
    }

    /// The filter for a plant that applies each command one sample late
    /// ([`OutputFilter::with_actuation_delay`], SPEC 14.3).
    pub fn with_actuation_delay(mut self) -> Self {
        self.filter = self.filter.with_actuation_delay();
        self
    }

    /// The model error bound the law ran on at the last sample, per constraint
    /// (zeros without one). For a bound that depends on the command it is the
    /// settled round's (SPEC 14.6), and zeros where the sample fell back to the
    /// plain law's command; [`InvarianceFilter::model_error_at_command`] gives
    /// the bound at the command, and the report withholds the guarantee where
    /// that exceeds this.
    pub fn model_error(&self) -> &[f64] {
        self.filter.model_error()
    }

    /// Whether the filter predicts through one sample of actuation delay.
    pub fn has_actuation_delay(&self) -> bool {
        self.filter.has_actuation_delay()
    }

    /// The declared bound evaluated at the last sample's command, per constraint
    /// (SPEC 14.6): for a bound that depends on the command, its value at the
    /// command the filter gave (with the delay, the larger of that and its value
    /// at the held command), at most [`InvarianceFilter::model_error`] where the
    /// rounds settled; otherwise the bound the law ran on (zeros without a
    /// bound).
    pub fn model_error_at_command(&self) -> &[f64] {
        match &self.model_error {
            Some(declared) if declared.bound.depends_on_command() => &declared.at_command,
            _ => self.filter.model_error(),
        }
    }

    /// The output filter's step at `(t, x)` with the declared model error, if
    /// any: a bound that does not depend on the command is evaluated once; one
    /// that does is evaluated at the law's command and iterated with the law
    /// (SPEC 14.6), at most [`MODEL_ERROR_ROUNDS`] law runs, and the report says
    /// where the last round's bound at its command exceeds the one it ran on.
    fn filtered_step(
        &mut self,
        t: f64,
        x: &[f64],
        u_no: &[f64],
        sampling_interval: f64,
    ) -> Result<&[f64], Error> {
        let Some(declared) = &mut self.model_error else {
            return self.filter.step(u_no, sampling_interval);
        };
        let filter = &mut self.filter;
        let bound = &mut declared.bound;
        if !bound.depends_on_command() {
            bound.bound(
                t,
                x,
                &filter.outputs,
                filter.limits.as_ref(),
                &mut declared.eps,
            )?;
            filter.set_model_error(&declared.eps)?;
            return filter.step(u_no, sampling_interval);
        }
        // The first run is the law on the model as it is (eps = 0): where the
        // plain law holds a constraint at its boundary with a command whose
        // bound is small, the rounds keep it, instead of braking on the bound
        // of the nominal command, which pushes into the boundary, and letting go
        // at the next sample (SPEC 14.6). The nominal command is checked here
        // so that a bad one is named as the step names it.
        crate::outputs::check_vector("u_no", u_no, filter.command.len())?;
        declared.eps.fill(0.0);
        if let Some(held) = &filter.held {
            // The prediction through the delay runs on the held command (14.3),
            // known exactly: its bound is the bound at it, in every round.
            declared.held.copy_from_slice(held);
            bound.bound_at_command(
                t,
                x,
                &filter.outputs,
                &declared.held,
                filter.limits.as_ref(),
                &mut declared.at_held,
            )?;
        }
        // Grow the bound until a round settles, then shrink it towards the bound at
        // the command while two runs are left (one to try, one to return to the
        // last settled bound if the try does not settle). Where a robust run's
        // command misses even the model's targets that the plain law met, return
        // to the plain law's command (SPEC 14.6).
        let mut have_settled = false;
        let mut plain_met = false;
        let mut returned = false;
        let mut runs = 0;
        loop {
            if let Some(held) = &mut filter.held {
                held.copy_from_slice(&declared.held);
            }
            filter.set_model_error(&declared.eps)?;
            if filter.held.is_some() {
                filter.set_held_model_error(&declared.at_held)?;
            }
            filter.step(u_no, sampling_interval)?;
            runs += 1;
            bound.bound_at_command(
                t,
                x,
                &filter.outputs,
                &filter.command,
                filter.limits.as_ref(),
                &mut declared.at_command,
            )?;
            let settled = declared
                .at_command
                .iter()
                .zip(&declared.eps)
                .all(|(at, e)| at <= e);
            if returned {
                break;
            }
            let left = MODEL_ERROR_ROUNDS - runs;
            let source = filter.workspace.report().command_source();
            let missed = matches!(
                source,
                CommandSource::LeastShortfall | CommandSource::TargetsMissed
            );
            if runs == 1 {
                plain_met = !missed;
            }
            // Where no constraint changed the command, a smaller bound cannot
            // change it either (every law's test is monotone in `b`).
            let corrected = !matches!(source, CommandSource::PassThrough | CommandSource::Clipped);
            // Where the plain law met its targets on the model and a robust
            // run's command, missing its targets on `b + eps`, misses even the
            // model's, the sample's command is the plain law's (SPEC 14.6).
            if runs > 1
                && plain_met
                && !have_settled
                && missed
                && left >= 1
                && misses_the_model(&declared.eps, filter.workspace.report())
            {
                declared.eps.fill(0.0);
                returned = true;
                continue;
            }
            if settled {
                declared.settled.copy_from_slice(&declared.eps);
                have_settled = true;
                let mut shrinks = false;
                for (e, &at) in declared.eps.iter_mut().zip(&declared.at_command) {
                    if at < *e {
                        *e = at;
                        shrinks = true;
                    }
                }
                if left < 2 || !shrinks || !corrected {
                    declared.eps.copy_from_slice(&declared.settled);
                    break;
                }
            } else if have_settled {
                // The last settled bound is run again, as its round ran (the law
                // is a function of its inputs).
                declared.eps.copy_from_slice(&declared.settled);
                returned = true;
            } else if left == 0 {
                break;
            } else {
                for (e, at) in declared.eps.iter_mut().zip(&declared.at_command) {
                    *e = MODEL_ERROR_GROWTH * e.max(*at);
                }
            }
        }
        // The complement of `settled`, so that a bound that is not a number at
        // the command withholds the guarantee too.
        let (at, eps) = (&declared.at_command, &declared.eps);
        filter
            .workspace
            .mark_model_error_exceeded(|i| at[i].partial_cmp(&eps[i]).is_none_or(|o| o.is_gt()));
        if filter.held.is_some() {
            for (at, h) in declared.at_command.iter_mut().zip(&declared.at_held) {
                *at = at.max(*h);
            }
        }
        Ok(&filter.command)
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
        self.filtered_step(0.0, x, u_no, sampling_interval)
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
        self.filtered_step(t, x, u_no, sampling_interval)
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
