//! Standard invariance control, the paper's baseline \[8\] (SPEC 3, equations (13),
//! (17), (18)): constraint `i` is active when `Phi_i(x, gamma_i) >= 0` and
//! `z_no,i > gamma_i`; active constraints get `z_c,i = gamma_i`; one pass.
//!
//! In discrete time this law chatters at the boundary: the switch to corrective
//! control happens only at the sample after the invariant set was left.

use super::{run_active_set, ActiveSetRounds, Case, CorrectiveLaw, TargetRule, Workspace};
use crate::error::Error;
use crate::invariance_function::invariance_function;
use crate::outputs::ConstraintOutputs;

/// Standard invariance control (SPEC 3). Has no parameters beyond each
/// constraint's `gamma`.
#[derive(Clone, Copy, Debug, Default)]
pub struct StandardLaw;

impl StandardLaw {
    /// The law.
    pub fn new() -> Self {
        Self
    }
}

impl TargetRule for StandardLaw {
    fn target(
        &self,
        outputs: &ConstraintOutputs,
        i: usize,
        z: f64,
        _sampling_interval: f64,
    ) -> Option<(Case, f64)> {
        let gamma = outputs.gamma(i);
        (invariance_function(outputs.xi(i), gamma) >= 0.0 && z > gamma)
            .then_some((Case::Boundary, gamma))
    }
}

impl CorrectiveLaw for StandardLaw {
    fn name(&self) -> &'static str {
        "standard"
    }

    fn constraint_target(
        &self,
        outputs: &ConstraintOutputs,
        i: usize,
        z: f64,
        sampling_interval: f64,
    ) -> super::TargetQuery {
        TargetRule::target(self, outputs, i, z, sampling_interval).into()
    }

    fn correct(
        &mut self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        sampling_interval: f64,
        workspace: &mut Workspace,
        u: &mut [f64],
    ) -> Result<(), Error> {
        let rounds = ActiveSetRounds::Single;
        run_active_set(
            &*self,
            rounds,
            outputs,
            u_no,
            sampling_interval,
            workspace,
            u,
        )
    }
}
