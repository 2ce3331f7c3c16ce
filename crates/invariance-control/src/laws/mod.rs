//! The corrective laws behind one trait, [`CorrectiveLaw`], and what they share: the
//! per-sample [`Report`], the [`Workspace`] allocated once, and the active-set
//! construction of SPEC 4.1 (equation (28)), which the single-pass laws run for
//! one round only (SPEC 3 and 5).
//!
//! One file per law: [`standard`] (SPEC 3), [`euler`] (SPEC 5, a reconstruction),
//! [`novel`] (SPEC 4, the chattering-reduction law), and [`cbf_qp`], a control
//! barrier function QP filter as the optimisation-based baseline.

pub mod cbf_qp;
pub mod euler;
pub mod novel;
pub mod standard;

use crate::corrective::{CorrectiveControl, Solution};
use crate::error::Error;
use crate::outputs::{check_sampling_interval, check_vector, ConstraintOutputs};

/// Which branch of a law a constraint fell in at this sample.
///
/// `Case1` .. `Case3b` are the cases of (26) (SPEC 4); `Boundary` is the activation
/// of standard invariance control (13)(18); `LookAhead` the Euler look-ahead of
/// SPEC 5; `Barrier` a binding condition of the CBF-QP baseline.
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
    /// CBF-QP baseline: the barrier condition binds at the QP solution.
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

/// What a law did at one sample, for logging.
#[derive(Clone, Debug, Default)]
pub struct Report {
    cases: Vec<Case>,
    targets: Vec<f64>,
    active: Vec<usize>,
    is_active: Vec<bool>,
    solution: Solution,
    rounds: usize,
}

impl Report {
    fn new(constraints: usize) -> Self {
        Self {
            cases: vec![Case::None; constraints],
            targets: vec![0.0; constraints],
            active: Vec::with_capacity(constraints),
            is_active: vec![false; constraints],
            solution: Solution::Nominal,
            rounds: 0,
        }
    }

    fn clear(&mut self) {
        self.cases.fill(Case::None);
        self.targets.fill(0.0);
        self.active.clear();
        self.is_active.fill(false);
        self.solution = Solution::Nominal;
        self.rounds = 0;
    }

    /// The case of every constraint.
    pub fn cases(&self) -> &[Case] {
        &self.cases
    }

    /// The target pseudo input `z_c,i` of every constraint: the corrective value
    /// for active constraints, the pseudo input under the final command otherwise
    /// ("no correction" gives `z_c = z`).
    pub fn targets(&self) -> &[f64] {
        &self.targets
    }

    /// The active set `K`, in the order constraints were added.
    pub fn active(&self) -> &[usize] {
        &self.active
    }

    /// Whether constraint `i` is in `K`.
    pub fn is_active(&self, i: usize) -> bool {
        self.is_active[i]
    }

    /// How the command was computed, and whether the fallback was used.
    pub fn solution(&self) -> Solution {
        self.solution
    }

    /// Rounds of the active-set iteration (28) that added constraints.
    pub fn rounds(&self) -> usize {
        self.rounds
    }
}

/// Buffers a law needs per sample, sized once for a constraint set.
#[derive(Clone, Debug)]
pub struct Workspace {
    constraints: usize,
    input_dim: usize,
    report: Report,
    corrective: CorrectiveControl,
}

impl Workspace {
    /// A workspace for the constraint set behind `outputs`.
    pub fn new(outputs: &ConstraintOutputs) -> Self {
        Self {
            constraints: outputs.len(),
            input_dim: outputs.input_dim(),
            report: Report::new(outputs.len()),
            corrective: CorrectiveControl::new(outputs.input_dim()),
        }
    }

    /// The report of the last call.
    pub fn report(&self) -> &Report {
        &self.report
    }
}

/// A corrective law: one call per sample turns the nominal command into the
/// corrective one.
pub trait CorrectiveLaw: Send + Sync {
    /// Short name used in scenario files and reports.
    fn name(&self) -> &'static str;

    /// Computes the command `u` for this sample from the constraints' outputs, the
    /// nominal command `u_no` and the sampling interval `T_A`. Allocates nothing
    /// unless the QP fallback runs. Never writes a non-finite command.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] if `u_no`, `u` or the workspace do not fit
    /// `outputs`; [`Error::NonFinite`] for a non-finite `u_no`;
    /// [`Error::NonFiniteModel`] for non-finite outputs;
    /// [`Error::InvalidSamplingInterval`] unless `T_A > 0` finite;
    /// [`Error::CommandOverflow`] if the corrective command is not representable
    /// (then `u` holds `u_no`).
    fn correct(
        &self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        sampling_interval: f64,
        workspace: &mut Workspace,
        u: &mut [f64],
    ) -> Result<(), Error>;
}

impl<L: CorrectiveLaw + ?Sized> CorrectiveLaw for Box<L> {
    fn name(&self) -> &'static str {
        (**self).name()
    }

    fn correct(
        &self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        sampling_interval: f64,
        workspace: &mut Workspace,
        u: &mut [f64],
    ) -> Result<(), Error> {
        (**self).correct(outputs, u_no, sampling_interval, workspace, u)
    }
}

/// How a law assigns a target to one constraint given its candidate pseudo input.
pub(crate) trait TargetRule {
    /// `Some((case, z_c))` if constraint `i` needs a correction at candidate `z`.
    fn target(&self, outputs: &ConstraintOutputs, i: usize, z: f64) -> Option<(Case, f64)>;
}

/// The active set construction shared by all laws. With `iterate`, the loop (28):
/// re-check every inactive constraint under the corrected command until none is
/// added; without, one round on `z_no` (13)(18).
pub(crate) fn active_set_step(
    rule: &impl TargetRule,
    iterate: bool,
    outputs: &ConstraintOutputs,
    u_no: &[f64],
    sampling_interval: f64,
    workspace: &mut Workspace,
    u: &mut [f64],
) -> Result<(), Error> {
    validate_step(outputs, u_no, sampling_interval, workspace, u)?;
    let Workspace {
        report, corrective, ..
    } = workspace;
    report.clear();
    u.copy_from_slice(u_no);
    let mut first_round = true;
    loop {
        let before = report.active.len();
        for i in 0..outputs.len() {
            if report.is_active[i] {
                continue;
            }
            let z = outputs.pseudo_input(i, u);
            // Every test of (26) (and of (13), SPEC 5) is monotone in z: a constraint
            // found inactive at a larger pseudo input in an earlier round stays
            // inactive, so only those whose pseudo input grew are checked again.
            let settled = !first_round && z <= report.targets[i];
            report.targets[i] = z;
            if settled {
                continue;
            }
            if let Some((case, target)) = rule.target(outputs, i, z) {
                report.cases[i] = case;
                report.targets[i] = target;
                report.is_active[i] = true;
                report.active.push(i);
            }
        }
        if report.active.len() == before {
            break;
        }
        report.rounds += 1;
        report.solution = corrective.apply(outputs, u_no, &report.active, &report.targets, u);
        if !u.iter().all(|v| v.is_finite()) {
            u.copy_from_slice(u_no);
            return Err(Error::CommandOverflow {
                active: report.active.len(),
            });
        }
        if !iterate {
            for i in 0..outputs.len() {
                if !report.is_active[i] {
                    report.targets[i] = outputs.pseudo_input(i, u);
                }
            }
            break;
        }
        first_round = false;
    }
    // With `iterate`, the last round saw every inactive constraint under the final
    // command and left its pseudo input in `targets`.
    Ok(())
}

fn validate_step(
    outputs: &ConstraintOutputs,
    u_no: &[f64],
    sampling_interval: f64,
    workspace: &Workspace,
    u: &[f64],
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
    if workspace.constraints != outputs.len() || workspace.input_dim != m {
        return Err(Error::DimensionMismatch {
            what: "workspace constraints",
            expected: outputs.len(),
            got: workspace.constraints,
        });
    }
    check_sampling_interval(sampling_interval)?;
    outputs.validate()
}
