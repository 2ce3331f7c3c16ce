//! The earlier chattering reduction \[9\], as reconstructed in SPEC 5.
//!
//! The source describes \[9\] only as approximating the invariance function of the
//! next step by Euler's method and adapting `gamma`, with parameters
//! `alpha_1 = 0.25, alpha_2 = 0.75, k = 50`. Its exact law is not public; this is
//! the project's reconstruction, documented as such:
//!
//! ```text
//! xi_hat      = xi_k + T_A (xi_1, ..., xi_{r-1}, z_no)     explicit Euler step
//! Phi_hat     = Phi(xi_hat, gamma)
//! active      if (Phi_k(gamma) >= 0 or Phi_hat > 0) and z_no > gamma_tilde
//! d           = 1 if Phi_k(gamma) >= 0, else Phi_hat / (Phi_hat - Phi_k(gamma))
//! gamma_tilde = gamma (alpha_1 + alpha_2 (1 - exp(-k d)))
//! ```
//!
//! Active constraints get `z_c = gamma_tilde`, combined by (17) in one pass.

use super::registry::{LawEntry, LawParameter, ParameterKind};
use super::{ActiveSetRounds, Case, TargetRule};
use crate::error::Error;
use crate::invariance_function::invariance_function;
use crate::outputs::ConstraintOutputs;
use crate::polynomial::MAX_RELATIVE_DEGREE;

/// The Euler look-ahead reconstruction of \[9\] (SPEC 5).
#[derive(Clone, Copy, Debug)]
pub struct EulerLookAheadLaw {
    alpha_1: f64,
    alpha_2: f64,
    k: f64,
}

impl Default for EulerLookAheadLaw {
    /// The paper's parameters (Table I): `alpha_1 = 0.25, alpha_2 = 0.75, k = 50`.
    fn default() -> Self {
        Self {
            alpha_1: 0.25,
            alpha_2: 0.75,
            k: 50.0,
        }
    }
}

impl EulerLookAheadLaw {
    /// The law with the paper's parameters.
    pub fn new() -> Self {
        Self::default()
    }

    /// The law with its three parameters.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless `alpha_1, alpha_2 >= 0`,
    /// `alpha_1 + alpha_2 > 0` and `k > 0`, all finite.
    pub fn with_parameters(alpha_1: f64, alpha_2: f64, k: f64) -> Result<Self, Error> {
        for (name, value) in [("alpha_1", alpha_1), ("alpha_2", alpha_2)] {
            if !(value >= 0.0 && value.is_finite()) {
                return Err(Error::InvalidParameter {
                    name,
                    value,
                    reason: "must be finite and >= 0",
                });
            }
        }
        if alpha_1 + alpha_2 <= 0.0 {
            return Err(Error::InvalidParameter {
                name: "alpha_1 + alpha_2",
                value: alpha_1 + alpha_2,
                reason: "must be > 0 so that the adapted gamma stays negative",
            });
        }
        if !(k > 0.0 && k.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "k",
                value: k,
                reason: "must be finite and > 0",
            });
        }
        Ok(Self {
            alpha_1,
            alpha_2,
            k,
        })
    }

    /// `(alpha_1, alpha_2, k)`.
    pub fn parameters(&self) -> (f64, f64, f64) {
        (self.alpha_1, self.alpha_2, self.k)
    }

    /// The adapted parameter `gamma_tilde` and whether the constraint is active, for
    /// output state `xi`, parameter `gamma`, nominal pseudo input `z` and interval `t`.
    pub fn adapted_gamma(&self, xi: &[f64], gamma: f64, z: f64, t: f64) -> Option<f64> {
        let r = xi.len();
        let mut predicted = [0.0; MAX_RELATIVE_DEGREE];
        for j in 0..r {
            let rate = if j + 1 < r { xi[j + 1] } else { z };
            predicted[j] = xi[j] + t * rate;
        }
        let phi = invariance_function(xi, gamma);
        // A step so large that the predicted invariance function overflows
        // (`inf`, or `inf - inf = NaN`) leaves the invariant set by far.
        let phi_hat = invariance_function(&predicted[..r], gamma);
        let phi_hat = if phi_hat.is_nan() {
            f64::INFINITY
        } else {
            phi_hat
        };
        if !(phi >= 0.0 || phi_hat > 0.0) {
            return None;
        }
        // The share of the step beyond the boundary, `Phi_hat / (Phi_hat - Phi_k)`;
        // where the difference overflows, as `1 / (1 - Phi_k / Phi_hat)`, which
        // gives 1 for an infinite `Phi_hat` (the quotient gave inf / inf = NaN,
        // and a NaN gamma_tilde let the nominal command pass, from z ~ 1e160 on).
        let gap = phi_hat - phi;
        let d = if phi >= 0.0 {
            1.0
        } else if gap.is_finite() {
            phi_hat / gap
        } else {
            1.0 / (1.0 - phi / phi_hat)
        };
        let gamma_tilde = gamma * (self.alpha_1 + self.alpha_2 * (1.0 - (-self.k * d).exp()));
        (z > gamma_tilde).then_some(gamma_tilde)
    }
}

impl TargetRule for EulerLookAheadLaw {
    const NAME: &'static str = "euler";
    const ROUNDS: ActiveSetRounds = ActiveSetRounds::Single;

    fn target(
        &self,
        outputs: &ConstraintOutputs,
        i: usize,
        z: f64,
        sampling_interval: f64,
    ) -> Option<(Case, f64)> {
        self.adapted_gamma(outputs.xi(i), outputs.gamma(i), z, sampling_interval)
            .map(|g| (Case::LookAhead, g))
    }
}

/// The registry's entry ([`super::registry::LAWS`]).
pub(crate) const ENTRY: LawEntry = LawEntry::new(
    "euler",
    "Euler look-ahead, the reconstruction of the earlier chattering reduction [9] (SPEC 5)",
    &[
        LawParameter {
            name: "alpha_1",
            kind: ParameterKind::Number,
            required: false,
            doc: "share of gamma at the first touch, default 0.25 (Table I)",
        },
        LawParameter {
            name: "alpha_2",
            kind: ParameterKind::Number,
            required: false,
            doc: "share of gamma added as the step goes deeper, default 0.75 (Table I)",
        },
        LawParameter {
            name: "k",
            kind: ParameterKind::Number,
            required: false,
            doc: "steepness of the adaptation, default 50 (Table I)",
        },
    ],
    |arguments| {
        let defaults = EulerLookAheadLaw::new().parameters();
        Ok(Box::new(EulerLookAheadLaw::with_parameters(
            arguments.number("alpha_1").unwrap_or(defaults.0),
            arguments.number("alpha_2").unwrap_or(defaults.1),
            arguments.number("k").unwrap_or(defaults.2),
        )?))
    },
);
