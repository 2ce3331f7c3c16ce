//! Standard invariance control, the paper's baseline \[8\] (SPEC 3, equations (13),
//! (17), (18)): constraint `i` is active when `Phi_i(x, gamma_i) >= 0` and
//! `z_no,i > gamma_i`; active constraints get `z_c,i = gamma_i`; one pass.
//!
//! In discrete time this law chatters at the boundary: the switch to corrective
//! control happens only at the sample after the invariant set was left.

use super::registry::LawEntry;
use super::{ActiveSetRounds, Case, TargetRule};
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
    const NAME: &'static str = "standard";
    const ROUNDS: ActiveSetRounds = ActiveSetRounds::Single;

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

/// The registry's entry ([`super::registry::LAWS`]).
pub(crate) const ENTRY: LawEntry = LawEntry::new(
    "standard",
    "standard invariance control [8]: z_c = gamma once Phi(x, gamma) >= 0 (SPEC 3)",
    &[],
    |_| Ok(Box::new(StandardLaw::new())),
);
