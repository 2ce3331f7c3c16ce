//! Invariance control with chattering reduction, the paper's novel law (SPEC 4,
//! equations (23)-(28)).
//!
//! The pseudo input is held over the sampling interval (Assumption 6), so the
//! output follows `p(s; xi_k, z)` exactly until the next sample. For a candidate
//! pseudo input `z` the law distinguishes
//!
//! 1. `Phi_k(gamma) > 0`: outside the invariant set: `z_c = min(gamma, z)`;
//! 2. `Phi_{k+1}(gamma, z) > 0`: `z` leaves the invariant set within one step;
//! 3. `p(s; xi_k, z) > 0` for some `s` in `(0, T_A)`: the output crosses zero
//!    between the samples;
//!
//! and splits 2 and 3 into `a` (`Phi_k(0) <= 0`: `z_c = min(0, z)`) and `b`
//! (`Phi_k(0) > 0`: `z_c = min(z_c1, z_c2, z)`, conditions C1 (24) and C2 (25)).
//! Constraints are added to the active set by the iteration (28).

use super::registry::LawEntry;
use super::{ActiveSetRounds, Case, TargetRule};
use crate::invariance_function::{
    invariance_function, max_over_interval, max_over_interval_r2, phi_r2, taylor_step,
    taylor_step_r2, z_c1, z_c1_r2, z_c2, z_c2_r2,
};
use crate::outputs::ConstraintOutputs;
use crate::polynomial::MAX_RELATIVE_DEGREE;

/// The chattering-reduction law (SPEC 4) with the iterative active set (4.1).
#[derive(Clone, Copy, Debug, Default)]
pub struct ChatteringReductionLaw;

impl ChatteringReductionLaw {
    /// The law; it has no parameters beyond each constraint's `gamma` and `T_A`.
    pub fn new() -> Self {
        Self
    }
}

/// The case of (26) and the corrective pseudo input `z_c` for one constraint with
/// output state `xi`, parameter `gamma < 0`, candidate pseudo input `z` and
/// sampling interval `t > 0`.
///
/// `z_c1` is raised to at least `gamma`: outside case 1, `Phi_k(gamma) <= 0`, so
/// `gamma` itself satisfies C1 and the exact bound is never below it; the cap only
/// absorbs rounding.
pub fn corrective_pseudo_input(xi: &[f64], gamma: f64, z: f64, t: f64) -> (Case, f64) {
    if let [y, dy] = *xi {
        return corrective_pseudo_input_r2(y, dy, gamma, z, t);
    }
    if invariance_function(xi, gamma) > 0.0 {
        return (Case::Case1, gamma.min(z));
    }
    let r = xi.len();
    let mut next = [0.0; MAX_RELATIVE_DEGREE];
    taylor_step(xi, z, t, &mut next[..r]);
    let leaves = invariance_function(&next[..r], gamma) > 0.0;
    if !leaves && max_over_interval(xi, z, t) <= 0.0 {
        return (Case::None, z);
    }
    let zero_suffices = invariance_function(xi, 0.0) <= 0.0;
    let case = match (leaves, zero_suffices) {
        (true, true) => Case::Case2a,
        (true, false) => Case::Case2b,
        (false, true) => Case::Case3a,
        (false, false) => Case::Case3b,
    };
    let target = if zero_suffices {
        z.min(0.0)
    } else {
        z_c1(xi).max(gamma).min(z_c2(xi, t)).min(z)
    };
    (case, target)
}

/// [`corrective_pseudo_input`] for `r = 2` in scalars, through the same closed
/// forms as the slice functions.
#[inline]
fn corrective_pseudo_input_r2(y: f64, dy: f64, gamma: f64, z: f64, t: f64) -> (Case, f64) {
    if phi_r2(y, dy, gamma) > 0.0 {
        return (Case::Case1, gamma.min(z));
    }
    let (next_y, next_dy) = taylor_step_r2(y, dy, z, t);
    let leaves = phi_r2(next_y, next_dy, gamma) > 0.0;
    if !leaves && max_over_interval_r2(y, dy, z, t) <= 0.0 {
        return (Case::None, z);
    }
    let zero_suffices = phi_r2(y, dy, 0.0) <= 0.0;
    let case = match (leaves, zero_suffices) {
        (true, true) => Case::Case2a,
        (true, false) => Case::Case2b,
        (false, true) => Case::Case3a,
        (false, false) => Case::Case3b,
    };
    let target = if zero_suffices {
        z.min(0.0)
    } else {
        z_c1_r2(y, dy).max(gamma).min(z_c2_r2(y, dy, t)).min(z)
    };
    (case, target)
}

/// The largest pseudo input that keeps Proposition 2 for one constraint at output
/// state `xi` (SPEC 10.2): `gamma` outside the invariant set (case 1), `0` where
/// zero suffices (`Phi_k(0) <= 0`), else `z_c1` (C1 alone: `p(s; xi_k, z_c1) <= 0`
/// for all `s >= 0`, and the next state stays in the invariant set of `gamma`
/// since `gamma <= z_c1`). The law's own target `min(z_c1, z_c2)` in cases 2b/3b
/// brakes harder, to be done within one step.
pub fn guaranteeing_pseudo_input(xi: &[f64], gamma: f64) -> f64 {
    if invariance_function(xi, gamma) > 0.0 {
        gamma
    } else if invariance_function(xi, 0.0) <= 0.0 {
        0.0
    } else {
        z_c1(xi).max(gamma)
    }
}

impl TargetRule for ChatteringReductionLaw {
    const NAME: &'static str = "novel";
    const ROUNDS: ActiveSetRounds = ActiveSetRounds::UntilSettled;

    fn target(
        &self,
        outputs: &ConstraintOutputs,
        i: usize,
        z: f64,
        sampling_interval: f64,
    ) -> Option<(Case, f64)> {
        let (case, target) =
            corrective_pseudo_input(outputs.xi(i), outputs.gamma(i), z, sampling_interval);
        case.is_corrective().then_some((case, target))
    }

    fn guaranteeing_target(
        &self,
        outputs: &ConstraintOutputs,
        i: usize,
        _sampling_interval: f64,
    ) -> Option<f64> {
        Some(guaranteeing_pseudo_input(outputs.xi(i), outputs.gamma(i)))
    }
}

/// The registry's entry ([`super::registry::LAWS`]).
pub(crate) const ENTRY: LawEntry = LawEntry::new(
    "novel",
    "the paper's chattering reduction: cases 1-3 of (26), active set by (28) (SPEC 4)",
    &[],
    |_| Ok(Box::new(ChatteringReductionLaw::new())),
);
