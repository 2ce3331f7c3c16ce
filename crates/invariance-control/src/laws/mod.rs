//! The corrective laws behind one trait, [`CorrectiveLaw`], and what they share: the
//! per-sample [`Report`], the [`Workspace`] allocated once through which a law
//! fills it, and the active-set construction of SPEC 4.1 ([`run_active_set`]).
//!
//! One file per law: [`standard`] (SPEC 3), [`euler`] (SPEC 5, a reconstruction),
//! [`novel`] (SPEC 4, the chattering-reduction law), [`cbf_qp`], a control
//! barrier function QP filter as the optimisation-based baseline, and [`smooth`]
//! (SPEC 9, the project's law beyond the paper): the novel law's targets capped
//! by the barrier bound, combined by the inequality projection.
//!
//! ## Writing a law
//!
//! A law that assigns targets constraint by constraint implements [`TargetRule`]:
//! it is then a [`CorrectiveLaw`] through the blanket implementation, which runs
//! the active-set construction ([`run_active_set`]) and answers the input limits'
//! questions from the rule. A law that computes its command otherwise implements
//! [`CorrectiveLaw`] and calls, in order, [`Workspace::begin`],
//! [`Workspace::activate`] for each constraint it corrects,
//! [`Workspace::correct_active`] and [`Workspace::finish`]. A law that
//! post-processes another law's command (a decorator) runs the inner law and hands
//! its own command to [`Workspace::override_command`], which keeps the report
//! honest. `tests/user_law.rs` shows all three. To be found by name (scenario
//! files, bindings), a law adds one [`LawEntry`] to [`registry::LAWS`].
//!
//! ## Where the parameters live
//!
//! `gamma_i` belongs to the constraint, not to the law: it is the braking the plant
//! can always deliver on that output (the unit of `y_i^(r_i)`), and it defines the
//! invariant set (7) that every invariance law keeps, so the constraint model
//! carries it ([`crate::ConstraintModel::gammas`]). Parameters that only shape one
//! law's response (the Euler look-ahead's `alpha_1, alpha_2, k`, the barrier pole
//! `lambda` of the CBF-QP baseline) belong to that law's value.

pub mod active_set;
pub mod cbf_qp;
pub mod euler;
pub mod novel;
pub mod registry;
pub(crate) mod report;
pub mod smooth;
pub mod standard;

pub use active_set::{run_active_set, ActiveSetRounds, TargetRule};
pub use registry::{
    build_law, law_entry, DynLaw, LawArguments, LawEntry, LawParameter, ParameterKind,
    ParameterValue,
};
pub use report::{Case, GuaranteeLoss, Report};

use crate::corrective::{inside_invariant_set, CommandSource, CorrectiveControl, TARGET_TOLERANCE};
use crate::error::Error;
use crate::outputs::{check_sampling_interval, check_vector, ConstraintOutputs};

/// What a law answers when the input limits ask it about one constraint at a
/// pseudo input ([`CorrectiveLaw::constraint_target`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TargetQuery {
    /// The law cannot say: the filter bounds the constraint by its pseudo input
    /// under the law's command.
    Unknown,
    /// No correction is needed at that pseudo input.
    NoCorrection,
    /// A correction is needed: the case and the target `z_c,i`.
    Target(Case, f64),
}

impl From<Option<(Case, f64)>> for TargetQuery {
    fn from(target: Option<(Case, f64)>) -> Self {
        match target {
            Some((case, target)) => TargetQuery::Target(case, target),
            None => TargetQuery::NoCorrection,
        }
    }
}

/// Largest correction a single constraint may ask for, relative to the nominal
/// command: constraint `i` is corrected only if
/// `|z_c,i - z_i| / ||a_i|| <= MAX_CORRECTION_RATIO (1 + ||u_no||_inf)`, the
/// left side being the size of the command change that its row alone needs. A row
/// that fails it is zero or nearly so (a kinematic singularity, a constraint the
/// inputs barely move): Assumption 5 fails for that constraint at this state, and
/// the law reports it as unenforced ([`Report::unenforced`]) instead of emitting a
/// command no actuator can give (a row of `1e-16` with a correction of 10 would ask
/// for `1e17`).
pub const MAX_CORRECTION_RATIO: f64 = 1e8;

/// Whether constraint `i`, at pseudo input `z`, may be moved to `target` under
/// [`MAX_CORRECTION_RATIO`]; [`Workspace::activate`] applies this test.
pub(crate) fn correctable(
    outputs: &ConstraintOutputs,
    i: usize,
    target: f64,
    z: f64,
    u_no: &[f64],
) -> bool {
    let row = outputs.a(i).iter().map(|a| a * a).sum::<f64>().sqrt();
    let nominal = u_no.iter().fold(0.0_f64, |m, u| m.max(u.abs()));
    // Written so that a zero row (0 / 0 or x / 0) fails as well.
    (target - z).abs() <= MAX_CORRECTION_RATIO * (1.0 + nominal) * row
}

/// Buffers a law needs per sample, sized once for a constraint set, and the
/// sanctioned way to fill the [`Report`].
#[derive(Clone, Debug)]
pub struct Workspace {
    constraints: usize,
    input_dim: usize,
    report: Report,
    corrective: CorrectiveControl,
    /// Whether the targets of inactive constraints hold their pseudo input under
    /// the current command.
    targets_current: bool,
    /// Every constraint's pseudo input under the current command, for a round of
    /// (28).
    pseudo_inputs: Vec<f64>,
    /// The constraints a round of (28) checks, with room for all `l`.
    candidates: Vec<usize>,
    /// Per constraint, the largest pseudo input at which a round of (28) found
    /// it needs no correction at this sample (`-inf` from `begin` until its
    /// first check).
    cleared: Vec<f64>,
}

impl Workspace {
    /// A workspace for the constraint set behind `outputs`.
    pub fn new(outputs: &ConstraintOutputs) -> Self {
        Self {
            constraints: outputs.len(),
            input_dim: outputs.input_dim(),
            report: Report::new(outputs.len()),
            corrective: CorrectiveControl::new(outputs),
            targets_current: true,
            pseudo_inputs: vec![0.0; outputs.len()],
            candidates: Vec::with_capacity(outputs.len()),
            cleared: vec![f64::NEG_INFINITY; outputs.len()],
        }
    }

    /// The report of the last call.
    pub fn report(&self) -> &Report {
        &self.report
    }

    /// The report and the buffers of corrective control, for the input limits of
    /// the filter (SPEC 10).
    pub(crate) fn limit_parts(&mut self) -> (&mut Report, &mut CorrectiveControl) {
        (&mut self.report, &mut self.corrective)
    }

    /// Records, after the law and the input limits, which constraints' declared
    /// model error bound at the final command exceeds the bound the law ran on
    /// (SPEC 14.6).
    pub(crate) fn mark_model_error_exceeded(&mut self, exceeded: impl Fn(usize) -> bool) {
        for (i, flag) in self.report.model_error_exceeded.iter_mut().enumerate() {
            *flag = exceeded(i);
        }
    }

    /// Makes room for the sides of input limits in the dense QP (SPEC 10), so that
    /// a sample the box changes allocates nothing.
    pub(crate) fn reserve_input_limits(&mut self) {
        self.corrective.reserve_box();
    }

    /// Starts a sample: checks the inputs, clears the report, records the nominal
    /// pseudo inputs `z_no` and sets `u = u_no`.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] if `u_no`, `u` or this workspace do not fit
    /// `outputs`; [`Error::NonFinite`] for a non-finite `u_no`;
    /// [`Error::NonFiniteModel`] for non-finite outputs;
    /// [`Error::InvalidSamplingInterval`] unless `T_A > 0` finite.
    pub fn begin(
        &mut self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        sampling_interval: f64,
        u: &mut [f64],
    ) -> Result<(), Error> {
        let m = outputs.input_dim();
        check_vector("u_no", u_no, m)?;
        if u.len() != m {
            return Err(Error::DimensionMismatch {
                what: "u",
                expected: m,
                got: u.len(),
            });
        }
        if self.constraints != outputs.len() || self.input_dim != m {
            return Err(Error::DimensionMismatch {
                what: "workspace constraints",
                expected: outputs.len(),
                got: self.constraints,
            });
        }
        check_sampling_interval(sampling_interval)?;
        outputs.validate()?;
        self.report.clear();
        outputs.pseudo_inputs(u_no, &mut self.report.nominal)?;
        self.report.targets.copy_from_slice(&self.report.nominal);
        self.cleared.fill(f64::NEG_INFINITY);
        for (i, outside) in self.report.outside.iter_mut().enumerate() {
            *outside = !inside_invariant_set(outputs, i);
        }
        u.copy_from_slice(u_no);
        self.targets_current = true;
        Ok(())
    }

    /// Adds constraint `i` to the active set with its case and target `z_c,i`,
    /// given its pseudo input `z` under the current command; or, when the
    /// correction its row needs is beyond [`MAX_CORRECTION_RATIO`], records it as
    /// unenforced. Returns whether it was activated. A constraint already active
    /// or unenforced, or an index out of range, is left as it is.
    pub fn activate(
        &mut self,
        outputs: &ConstraintOutputs,
        i: usize,
        case: Case,
        target: f64,
        z: f64,
        u_no: &[f64],
    ) -> bool {
        let report = &mut self.report;
        if i >= report.cases.len() || report.is_active[i] || report.is_unenforced[i] {
            return false;
        }
        report.cases[i] = case;
        report.targets[i] = target;
        let correctable = correctable(outputs, i, target, z, u_no);
        if correctable {
            report.is_active[i] = true;
            report.active.push(i);
        } else {
            report.is_unenforced[i] = true;
            report.unenforced.push(i);
        }
        correctable
    }

    /// Corrective control (17) over the active set, with the QP fallback (16) where
    /// Assumption 5 or 7 fails: writes the command into `u` and records how it was
    /// obtained.
    ///
    /// # Errors
    /// [`Error::TargetNotMet`] when the command cannot meet a target within
    /// [`crate::TARGET_TOLERANCE`]; [`Error::CommandOverflow`] when it is not
    /// finite. Then `u` holds `u_no`.
    pub fn correct_active(
        &mut self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        u: &mut [f64],
    ) -> Result<(), Error> {
        self.targets_current = false;
        self.corrective.apply(outputs, u_no, &mut self.report, u)
    }

    /// Ends a sample: the targets of the constraints outside `K` become their
    /// pseudo input under the final command `u`. Outputs or a `u` that do not fit
    /// this workspace leave the targets as they are.
    pub fn finish(&mut self, outputs: &ConstraintOutputs, u: &[f64]) {
        if self.targets_current || outputs.pseudo_inputs(u, &mut self.pseudo_inputs).is_err() {
            return;
        }
        let report = &mut self.report;
        for (((target, z), active), unenforced) in report
            .targets
            .iter_mut()
            .zip(&self.pseudo_inputs)
            .zip(&report.is_active)
            .zip(&report.is_unenforced)
        {
            if !active && !unenforced {
                *target = *z;
            }
        }
        self.targets_current = true;
    }

    /// Records a command computed by the law itself (the CBF-QP baseline).
    pub(crate) fn set_command_source(&mut self, source: CommandSource) {
        self.report.source = source;
        self.targets_current = false;
    }

    /// Replaces this sample's command by `u`: the one way for a law that
    /// post-processes another law's command (a decorator) to hand out its own,
    /// after the inner law filled this workspace. The report then says so
    /// ([`CommandSource::Overridden`]) and stays honest: every constraint keeps
    /// the bound the inner law set (its target `z_c,i` in `K`, otherwise its
    /// pseudo input under the inner command, which the inner law found safe), and
    /// a constraint that `u` raises above its bound by more than
    /// [`TARGET_TOLERANCE`] (relative to the bound's scale) gets that excess as its
    /// [`Report::shortfall`]: the guarantee does not hold for it at this sample.
    /// The targets of the constraints outside `K` become their pseudo inputs
    /// under `u`.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] if `u` or the workspace do not fit `outputs`,
    /// [`Error::NonFinite`] for a non-finite `u`; the report is then unchanged.
    pub fn override_command(
        &mut self,
        outputs: &ConstraintOutputs,
        u: &[f64],
    ) -> Result<(), Error> {
        check_vector("u", u, outputs.input_dim())?;
        if self.constraints != outputs.len() || self.input_dim != outputs.input_dim() {
            return Err(Error::DimensionMismatch {
                what: "workspace constraints",
                expected: outputs.len(),
                got: self.constraints,
            });
        }
        let report = &mut self.report;
        for i in 0..outputs.len() {
            let z = outputs.pseudo_input(i, u);
            let bound = report.targets[i];
            let excess = z - bound;
            let scale = 1.0 + bound.abs().max(report.nominal[i].abs());
            if excess > TARGET_TOLERANCE * scale {
                report.shortfall[i] = report.shortfall[i].max(excess);
            }
            if !report.is_active[i] && !report.is_unenforced[i] {
                report.targets[i] = z;
            }
        }
        report.source = CommandSource::Overridden;
        self.targets_current = true;
        Ok(())
    }
}

/// A corrective law: one call per sample turns the nominal command into the
/// corrective one. The law is owned by its filter, so it may keep state between
/// calls (a reused solver, say).
pub trait CorrectiveLaw: Send {
    /// Short name used in scenario files and reports.
    fn name(&self) -> &'static str;

    /// Sizes the law's own buffers for the constraint set behind `outputs`, so that
    /// [`CorrectiveLaw::correct`] allocates nothing from the first sample on;
    /// [`crate::InvarianceFilter::new`] calls it. Laws without buffers keep the
    /// default, which does nothing; a law that is not prepared sizes its buffers at
    /// its first call.
    fn prepare(&mut self, outputs: &ConstraintOutputs) {
        let _ = outputs;
    }

    /// The case and target this law would give constraint `i` at pseudo input `z`
    /// (the state in `outputs`), asked by the filter's input limits when the
    /// bounded command raises a constraint outside `K` (SPEC 10.1). The default,
    /// [`TargetQuery::Unknown`], makes the filter keep that constraint at its
    /// pseudo input under the law's command.
    fn constraint_target(
        &self,
        outputs: &ConstraintOutputs,
        i: usize,
        z: f64,
        sampling_interval: f64,
    ) -> TargetQuery {
        let _ = (outputs, i, z, sampling_interval);
        TargetQuery::Unknown
    }

    /// The largest target of constraint `i` at this state that still keeps the
    /// law's guarantee, when that is above the target the law sets: asked by the
    /// filter's input limits when the box cannot give the law's targets (SPEC
    /// 10.2). The default, `None`, means no relaxation: the law's target is needed.
    fn guaranteeing_target(
        &self,
        outputs: &ConstraintOutputs,
        i: usize,
        sampling_interval: f64,
    ) -> Option<f64> {
        let _ = (outputs, i, sampling_interval);
        None
    }

    /// Computes the command `u` for this sample from the constraints' outputs, the
    /// nominal command `u_no` and the sampling interval `T_A`. Allocates nothing
    /// unless the QP fallback runs. Never writes a non-finite command.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] if `u_no`, `u` or the workspace do not fit
    /// `outputs`; [`Error::NonFinite`] for a non-finite `u_no`;
    /// [`Error::NonFiniteModel`] for non-finite outputs;
    /// [`Error::InvalidSamplingInterval`] unless `T_A > 0` finite;
    /// [`Error::TargetNotMet`] if the command cannot meet an active target within
    /// [`crate::TARGET_TOLERANCE`]; [`Error::CommandOverflow`] if the corrective
    /// command is not representable (then `u` holds `u_no`).
    fn correct(
        &mut self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        sampling_interval: f64,
        workspace: &mut Workspace,
        u: &mut [f64],
    ) -> Result<(), Error>;
}

/// A law chosen at run time forwards to the boxed law. (Written for the two boxed
/// types rather than for every `Box<L>`, which would overlap the implementation
/// for every [`TargetRule`].)
macro_rules! forward_law {
    ($ty:ty) => {
        impl CorrectiveLaw for Box<$ty> {
            fn name(&self) -> &'static str {
                (**self).name()
            }

            fn prepare(&mut self, outputs: &ConstraintOutputs) {
                (**self).prepare(outputs);
            }

            fn constraint_target(
                &self,
                outputs: &ConstraintOutputs,
                i: usize,
                z: f64,
                sampling_interval: f64,
            ) -> TargetQuery {
                (**self).constraint_target(outputs, i, z, sampling_interval)
            }

            fn guaranteeing_target(
                &self,
                outputs: &ConstraintOutputs,
                i: usize,
                sampling_interval: f64,
            ) -> Option<f64> {
                (**self).guaranteeing_target(outputs, i, sampling_interval)
            }

            fn correct(
                &mut self,
                outputs: &ConstraintOutputs,
                u_no: &[f64],
                sampling_interval: f64,
                workspace: &mut Workspace,
                u: &mut [f64],
            ) -> Result<(), Error> {
                (**self).correct(outputs, u_no, sampling_interval, workspace, u)
            }
        }
    };
}

forward_law!(dyn CorrectiveLaw);
forward_law!(dyn CorrectiveLaw + Sync);

/// Every [`TargetRule`] is a law: the active-set construction of SPEC 4.1 with
/// the rule's number of rounds, and the rule's answers to the input limits.
impl<R: TargetRule> CorrectiveLaw for R {
    fn name(&self) -> &'static str {
        R::NAME
    }

    fn constraint_target(
        &self,
        outputs: &ConstraintOutputs,
        i: usize,
        z: f64,
        sampling_interval: f64,
    ) -> TargetQuery {
        self.target(outputs, i, z, sampling_interval).into()
    }

    fn guaranteeing_target(
        &self,
        outputs: &ConstraintOutputs,
        i: usize,
        sampling_interval: f64,
    ) -> Option<f64> {
        TargetRule::guaranteeing_target(self, outputs, i, sampling_interval)
    }

    fn correct(
        &mut self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        sampling_interval: f64,
        workspace: &mut Workspace,
        u: &mut [f64],
    ) -> Result<(), Error> {
        run_active_set(
            &*self,
            R::ROUNDS,
            outputs,
            u_no,
            sampling_interval,
            workspace,
            u,
        )
    }
}
