//! The active-set construction that the invariance laws share: SPEC 4.1, the
//! iteration (28), which the single-pass laws (SPEC 3 and 5) run for one round only.
//!
//! A law describes only how it assigns a target to one constraint, as a
//! [`TargetRule`]; [`run_active_set`] does the rest through the law's
//! [`Workspace`], and every rule is a [`super::CorrectiveLaw`] through the blanket
//! implementation. Both are public so that a user can write a law of their own
//! (see `tests/user_law.rs`).

use super::{Case, Workspace};
use crate::error::Error;
use crate::outputs::ConstraintOutputs;

/// How a law assigns a target to one constraint given its candidate pseudo input:
/// all a law of the active-set kind (SPEC 3, 4, 5) has to say. Every rule is a
/// [`super::CorrectiveLaw`].
pub trait TargetRule: Send {
    /// Short name used in scenario files and reports
    /// ([`super::CorrectiveLaw::name`]).
    const NAME: &'static str;

    /// How many rounds of the active-set construction the law runs.
    const ROUNDS: ActiveSetRounds;

    /// `Some((case, z_c))` if constraint `i` needs a correction at candidate pseudo
    /// input `z`, with sampling interval `sampling_interval`; `None` otherwise.
    ///
    /// For the iteration (28) to settle, the test must be monotone in `z`: a
    /// constraint that needs no correction at some `z` needs none at any smaller
    /// one (true of (13), (26) and SPEC 5). [`run_active_set`] relies on it: it
    /// does not check a constraint again below the largest `z` found to need no
    /// correction, and checks a grown `z` further ahead first.
    fn target(
        &self,
        outputs: &ConstraintOutputs,
        i: usize,
        z: f64,
        sampling_interval: f64,
    ) -> Option<(Case, f64)>;

    /// The largest target of constraint `i` at this state that still keeps the
    /// law's guarantee, when that is above the target the rule sets
    /// ([`super::CorrectiveLaw::guaranteeing_target`], SPEC 10.2); `None`, the
    /// default, when the rule's target is needed.
    fn guaranteeing_target(
        &self,
        outputs: &ConstraintOutputs,
        i: usize,
        sampling_interval: f64,
    ) -> Option<f64> {
        let _ = (outputs, i, sampling_interval);
        None
    }
}

/// How many rounds of the active-set construction a law runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ActiveSetRounds {
    /// One round on the nominal pseudo inputs `z_no` (13)(18): standard invariance
    /// control and the Euler look-ahead.
    Single,
    /// The iteration (28): re-check every inactive constraint under the corrected
    /// command until none is added (at most `l` rounds).
    UntilSettled,
}

/// One sample of a law given by its [`TargetRule`]: validates the inputs, builds
/// the active set `K` (SPEC 4.1), computes the command by corrective control (17)
/// (or the QP fallback) into `u` and fills the workspace's report.
///
/// # Errors
/// As [`super::CorrectiveLaw::correct`].
pub fn run_active_set(
    rule: &impl TargetRule,
    rounds: ActiveSetRounds,
    outputs: &ConstraintOutputs,
    u_no: &[f64],
    sampling_interval: f64,
    workspace: &mut Workspace,
    u: &mut [f64],
) -> Result<(), Error> {
    workspace.begin(outputs, u_no, sampling_interval, u)?;
    let mut first_round = true;
    loop {
        let before = workspace.report.active.len();
        if !first_round {
            outputs.pseudo_inputs(u, &mut workspace.pseudo_inputs)?;
        }
        // Whether a constraint needs a correction depends on its own row alone,
        // so a round first finds the constraints to check, in one pass over the
        // rows, then checks them.
        let Workspace {
            report,
            pseudo_inputs,
            candidates,
            cleared,
            ..
        } = &mut *workspace;
        let pseudo_inputs: &[f64] = if first_round {
            &report.nominal
        } else {
            pseudo_inputs
        };
        candidates.clear();
        for (i, ((((z, target), cleared), active), unenforced)) in pseudo_inputs
            .iter()
            .zip(report.targets.iter_mut())
            .zip(cleared.iter())
            .zip(&report.is_active)
            .zip(&report.is_unenforced)
            .enumerate()
        {
            if *active || *unenforced {
                continue;
            }
            *target = *z;
            // Every test of (26) (and of (13), SPEC 5) is monotone in z: a
            // constraint found inactive at some pseudo input stays inactive at
            // every smaller one, so only those whose pseudo input grew past it
            // are checked again.
            if *z > *cleared {
                candidates.push(i);
            }
        }
        for k in 0..workspace.candidates.len() {
            let i = workspace.candidates[k];
            let z = workspace.report.targets[i];
            if !first_round {
                // A pseudo input that grew tends to grow again in the next
                // round: checking as far again ahead first clears the constraint
                // for that round too whenever it needs no correction there, at
                // the price of a second check where it does.
                let ahead = z + (z - workspace.cleared[i]);
                if ahead.is_finite() && rule.target(outputs, i, ahead, sampling_interval).is_none()
                {
                    workspace.cleared[i] = ahead;
                    continue;
                }
            }
            match rule.target(outputs, i, z, sampling_interval) {
                Some((case, target)) => {
                    workspace.activate(outputs, i, case, target, z, u_no);
                }
                None => workspace.cleared[i] = z,
            }
        }
        if workspace.report.active.len() == before {
            // This round saw every inactive constraint under the final command and
            // left its pseudo input in `targets`.
            workspace.targets_current = true;
            break;
        }
        workspace.report.rounds += 1;
        workspace.correct_active(outputs, u_no, u)?;
        if rounds == ActiveSetRounds::Single {
            break;
        }
        first_round = false;
    }
    workspace.finish(outputs, u);
    Ok(())
}
