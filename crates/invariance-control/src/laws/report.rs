//! What a law did at one sample: the case of every constraint, the active set, the
//! targets, the nominal pseudo inputs and how the command was computed.

/// How the corrective command of a sample was obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum CommandSource {
    /// No active constraint: the nominal command passed through.
    #[default]
    PassThrough,
    /// Corrective control (17) through the pseudo-inverse of `A_K`.
    PseudoInverse,
    /// Assumption 5 or 7 failed: the QP (16) in inequality form, solved by the
    /// dense QP ([`crate::dense_qp`]); every target met.
    QuadraticProgram,
    /// The targets contradict each other (no command meets them all): the
    /// least-shortfall command of SPEC 10.2 without a box, which keeps the targets
    /// of the constraints still inside their invariant sets and misses those of
    /// the others least; [`crate::Report::shortfall`] says by how much per
    /// constraint. The guarantee does not hold at this sample for a constraint
    /// with a shortfall.
    LeastShortfall,
    /// Input limits ([`crate::InputLimits`]): no constraint needed a correction but
    /// the command was outside the box, and clipping it to the box changed no
    /// constraint's pseudo input for the worse (SPEC 10).
    Clipped,
    /// Input limits: the law's command was outside the box; the QP (16) with the
    /// box added gave the command, every target met (SPEC 10).
    BoundedQuadraticProgram,
    /// Input limits: no command in the box meets every target; the least-shortfall
    /// command (SPEC 10.2), [`crate::Report::shortfall`] says by how much per
    /// constraint. The guarantee does not hold at this sample for a constraint
    /// with a shortfall.
    TargetsMissed,
    /// A law that post-processes another law's command replaced it
    /// ([`crate::Workspace::override_command`]); [`crate::Report::shortfall`] says
    /// which constraint's bound the new command breaks.
    Overridden,
    /// The CBF-QP baseline's own QP (SPEC 9) gave the command: its normal path
    /// when a barrier condition binds, not a fallback.
    BarrierQuadraticProgram,
}

impl CommandSource {
    /// True when a fallback computed the command: Assumption 5 or 7 failed (the
    /// QP (16)), or the targets contradict each other (the least shortfall). The
    /// CBF-QP's own QP is its normal path ([`CommandSource::BarrierQuadraticProgram`]).
    pub fn is_fallback(self) -> bool {
        matches!(
            self,
            CommandSource::QuadraticProgram | CommandSource::LeastShortfall
        )
    }

    /// True when input limits changed the law's command (SPEC 10).
    pub fn is_limited(self) -> bool {
        matches!(
            self,
            CommandSource::Clipped
                | CommandSource::BoundedQuadraticProgram
                | CommandSource::TargetsMissed
        )
    }

    /// Short label for logs and CSV files: `nominal`, `pinv`, `qp`, `shortfall`,
    /// `clip`, `qp_box`, `missed`, `override`, `cbf_qp`.
    pub fn label(self) -> &'static str {
        match self {
            CommandSource::PassThrough => "nominal",
            CommandSource::PseudoInverse => "pinv",
            CommandSource::QuadraticProgram => "qp",
            CommandSource::LeastShortfall => "shortfall",
            CommandSource::Clipped => "clip",
            CommandSource::BoundedQuadraticProgram => "qp_box",
            CommandSource::TargetsMissed => "missed",
            CommandSource::Overridden => "override",
            CommandSource::BarrierQuadraticProgram => "cbf_qp",
        }
    }
}

/// Which branch of a law a constraint fell in at this sample.
///
/// `Case1` .. `Case3b` are the cases of (26) (SPEC 4); `Boundary` is the activation
/// of standard invariance control (13)(18); `LookAhead` the Euler look-ahead of
/// SPEC 5; `Barrier` a binding condition of the CBF-QP baseline, or a binding
/// barrier bound of the smooth-braking law (SPEC 9).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Hash)]
pub enum Case {
    /// No correction: the pseudo input passes through.
    #[default]
    None,
    /// `Phi_k(gamma) > 0`: outside the invariant set.
    Case1,
    /// Leaves the invariant set within one step; `Phi_k(0) <= 0`.
    Case2a,
    /// Leaves the invariant set within one step; `Phi_k(0) > 0`.
    Case2b,
    /// Crosses zero between the samples; `Phi_k(0) <= 0`.
    Case3a,
    /// Crosses zero between the samples; `Phi_k(0) > 0`.
    Case3b,
    /// Standard law: `Phi_k(gamma) >= 0` and `z > gamma`.
    Boundary,
    /// Euler look-ahead law: current or predicted invariance function non-negative.
    LookAhead,
    /// CBF-QP baseline: the barrier condition binds at the QP solution; smooth
    /// braking: the barrier bound is below the novel law's target and binds.
    Barrier,
}

impl Case {
    /// Short label: `none`, `1`, `2a`, `2b`, `3a`, `3b`, `boundary`, `lookahead`,
    /// `barrier`.
    pub fn label(self) -> &'static str {
        match self {
            Case::None => "none",
            Case::Case1 => "1",
            Case::Case2a => "2a",
            Case::Case2b => "2b",
            Case::Case3a => "3a",
            Case::Case3b => "3b",
            Case::Boundary => "boundary",
            Case::LookAhead => "lookahead",
            Case::Barrier => "barrier",
        }
    }

    /// True for every case that requires a correction.
    pub fn is_corrective(self) -> bool {
        self != Case::None
    }
}

/// What a law did at one sample, for logging. Filled through the
/// [`Workspace`](super::Workspace) of the law, which keeps it consistent.
#[derive(Clone, Debug, Default)]
pub struct Report {
    pub(crate) cases: Vec<Case>,
    pub(crate) targets: Vec<f64>,
    pub(super) nominal: Vec<f64>,
    pub(crate) active: Vec<usize>,
    pub(crate) is_active: Vec<bool>,
    pub(super) unenforced: Vec<usize>,
    pub(crate) is_unenforced: Vec<bool>,
    pub(crate) source: CommandSource,
    pub(super) rounds: usize,
    /// Per constraint, how far the command misses its bound (SPEC 10.2); zeros
    /// unless the source is [`CommandSource::TargetsMissed`] or
    /// [`CommandSource::LeastShortfall`].
    pub(crate) shortfall: Vec<f64>,
    /// The input limits changed the law's command.
    pub(crate) saturated: bool,
    /// A dense QP of this sample stopped at its iteration cap.
    pub(crate) iteration_limit: bool,
    /// Per constraint, `Phi_i(xi_i, gamma_i) > 0` at the outputs the law read.
    pub(crate) outside: Vec<bool>,
    /// Per constraint, the declared model error bound at the final command
    /// exceeds the one the law ran on (SPEC 14.6).
    pub(crate) model_error_exceeded: Vec<bool>,
}

/// Why a constraint's guarantee does not hold at a sample
/// ([`Report::guarantee_loss`]; SPEC 6a).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GuaranteeLoss {
    /// Its row is zero or nearly so: the correction it needs exceeds
    /// [`MAX_CORRECTION_RATIO`](crate::MAX_CORRECTION_RATIO) times the nominal
    /// command (Assumption 5 fails for it at this state). It is left out of `K`
    /// ([`Report::unenforced`]).
    Unenforced,
    /// No command (inside the input limits, if any) meets its bound together with
    /// the others': the command misses it by [`Report::shortfall`]. The
    /// constraints inside their invariant sets are kept first, so this is one
    /// outside its invariant set, or one of a set inside that contradict each
    /// other (or that the box cannot hold).
    Missed,
    /// The constraint is outside its invariant set, `Phi_i(xi_i, gamma_i) > 0`
    /// (case 1 of the novel law): its target drives it back, but no law promises
    /// that `h_i` stays non-positive from such a state (Proposition 2 starts
    /// inside the set; SPEC 6a).
    OutsideInvariantSet,
    /// The declared model error bound, evaluated at the command the law gave,
    /// exceeds the bound the law ran on (SPEC 14.6: the iteration of the bound
    /// with the law did not settle): the law's targets hold for the model plus
    /// the smaller bound only, not for every plant within the declared one.
    ModelErrorExceeded,
}

impl Report {
    pub(super) fn new(constraints: usize) -> Self {
        Self {
            cases: vec![Case::None; constraints],
            targets: vec![0.0; constraints],
            nominal: vec![0.0; constraints],
            active: Vec::with_capacity(constraints),
            is_active: vec![false; constraints],
            unenforced: Vec::with_capacity(constraints),
            is_unenforced: vec![false; constraints],
            source: CommandSource::PassThrough,
            rounds: 0,
            shortfall: vec![0.0; constraints],
            saturated: false,
            iteration_limit: false,
            outside: vec![false; constraints],
            model_error_exceeded: vec![false; constraints],
        }
    }

    pub(super) fn clear(&mut self) {
        self.cases.fill(Case::None);
        self.targets.fill(0.0);
        self.active.clear();
        self.is_active.fill(false);
        self.unenforced.clear();
        self.is_unenforced.fill(false);
        self.source = CommandSource::PassThrough;
        self.rounds = 0;
        self.shortfall.fill(0.0);
        self.saturated = false;
        self.iteration_limit = false;
        self.outside.fill(false);
        self.model_error_exceeded.fill(false);
    }

    /// The case of every constraint.
    pub fn cases(&self) -> &[Case] {
        &self.cases
    }

    /// The target pseudo input `z_c,i` of every constraint: the corrective value
    /// for active and unenforced constraints, the pseudo input under the final
    /// command otherwise ("no correction" gives `z_c = z`).
    pub fn targets(&self) -> &[f64] {
        &self.targets
    }

    /// The nominal pseudo inputs `z_no,i = a_i^T u_no + b_i` (8) of this sample.
    pub fn nominal_pseudo_inputs(&self) -> &[f64] {
        &self.nominal
    }

    /// The active set `K`, in the order constraints were added.
    pub fn active(&self) -> &[usize] {
        &self.active
    }

    /// Whether constraint `i` is in `K`; false for an index out of range.
    pub fn is_active(&self, i: usize) -> bool {
        self.is_active.get(i).copied().unwrap_or(false)
    }

    /// Constraints that needed a correction this sample but could not be given
    /// one: the correction their row asks for exceeds
    /// [`MAX_CORRECTION_RATIO`](crate::MAX_CORRECTION_RATIO) times the size of the
    /// nominal command (a row that is zero or nearly so: Assumption 5 fails for
    /// that constraint at this state, e.g. at a kinematic singularity). They are
    /// left out of `K`, keep their case and their wanted target, and the guarantee
    /// of the law does not hold for them at this sample.
    pub fn unenforced(&self) -> &[usize] {
        &self.unenforced
    }

    /// True when every constraint that needed a correction got it from corrective
    /// control (17) or the QP (16), with the input limits if any: nothing is
    /// unenforced, no target was missed, no bound is broken by an overriding
    /// command, and every constraint is inside its invariant set
    /// ([`Report::guarantee_loss`] is `None` for every constraint). With a
    /// declared model error (SPEC 14) the outputs the law read carry it, so the
    /// claim is for every plant within the declared bound; it says nothing about
    /// a plant outside it, and it is withheld where the bound at the final
    /// command exceeds the one the law ran on
    /// ([`GuaranteeLoss::ModelErrorExceeded`]).
    pub fn guarantee_holds(&self) -> bool {
        self.unenforced.is_empty()
            && !matches!(
                self.source,
                CommandSource::LeastShortfall | CommandSource::TargetsMissed
            )
            && self.max_shortfall() == 0.0
            && !self.outside.iter().any(|&o| o)
            && !self.model_error_exceeded.iter().any(|&o| o)
    }

    /// Why the guarantee of constraint `i` does not hold at this sample, `None`
    /// when it holds (or `i` is out of range). The guarantee is the law's: for
    /// the novel law, Proposition 2 for a constraint inside its invariant set
    /// (SPEC 6a says what each law promises). An unenforced row comes first, then
    /// a missed bound, then a state outside the invariant set, then a model error
    /// bound exceeded at the command.
    pub fn guarantee_loss(&self, i: usize) -> Option<GuaranteeLoss> {
        if self.is_unenforced.get(i).copied().unwrap_or(false) {
            Some(GuaranteeLoss::Unenforced)
        } else if self.shortfall.get(i).is_some_and(|&s| s > 0.0) {
            Some(GuaranteeLoss::Missed)
        } else if self.is_outside_invariant_set(i) {
            Some(GuaranteeLoss::OutsideInvariantSet)
        } else if self.exceeds_model_error(i) {
            Some(GuaranteeLoss::ModelErrorExceeded)
        } else {
            None
        }
    }

    /// Whether the declared model error bound of constraint `i`, evaluated at
    /// the command of this sample, exceeds the bound the law ran on (SPEC 14.6);
    /// false for an index out of range and without a declared bound.
    pub fn exceeds_model_error(&self, i: usize) -> bool {
        self.model_error_exceeded.get(i).copied().unwrap_or(false)
    }

    /// Whether constraint `i` is outside its invariant set at this sample,
    /// `Phi_i(xi_i, gamma_i) > 0` (7) at the outputs the law read (with the
    /// declared model error and the delay's prediction, if any); false for an
    /// index out of range.
    pub fn is_outside_invariant_set(&self, i: usize) -> bool {
        self.outside.get(i).copied().unwrap_or(false)
    }

    /// Per constraint, [`Report::is_outside_invariant_set`].
    pub fn outside_invariant_set(&self) -> &[bool] {
        &self.outside
    }

    /// True when a dense QP of this sample stopped at its iteration cap
    /// ([`crate::dense_qp::iteration_limit`]): its last iterate was used, and a
    /// constraint it did not settle shows a shortfall.
    pub fn iteration_limit_reached(&self) -> bool {
        self.iteration_limit
    }

    /// True when the filter's input limits changed the law's command at this
    /// sample (clipped, the QP with the box, or the slack QP; SPEC 10).
    pub fn input_saturated(&self) -> bool {
        self.saturated
    }

    /// Per constraint, `a_i^T u + b_i - z_c,i` where that exceeds the target
    /// tolerance ([`crate::TARGET_TOLERANCE`] `(|gamma_i| + |z_c,i| + |b_i|)`), else
    /// zero: how far the command misses the bound the law set (its target, or for
    /// a constraint the input limits had to bound, its pseudo input under the
    /// law's command), in units of `y_i^(r_i)`. All zero unless
    /// [`Report::command_source`] is [`CommandSource::TargetsMissed`],
    /// [`CommandSource::LeastShortfall`] (SPEC 10.2) or
    /// [`CommandSource::Overridden`].
    pub fn shortfall(&self) -> &[f64] {
        &self.shortfall
    }

    /// The largest entry of [`Report::shortfall`].
    pub fn max_shortfall(&self) -> f64 {
        self.shortfall.iter().fold(0.0, |m: f64, &s| m.max(s))
    }

    /// How the command was computed, and whether the fallback was used.
    pub fn command_source(&self) -> CommandSource {
        self.source
    }

    /// Rounds of the active-set iteration (28) that added constraints.
    pub fn rounds(&self) -> usize {
        self.rounds
    }
}
