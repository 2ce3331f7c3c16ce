//! `input_limits = { lower = [...], upper = [...] }`, at the top of a file or in
//! a variant: the box on the command (SPEC 10), its checks and the library's
//! `InputLimits` it builds.

use super::check::Check;
use crate::error::ScenarioError;
use invariance_control::InputLimits;
use serde::Deserialize;

/// `input_limits = { lower = [...], upper = [...] }`: the box
/// `lower <= u <= upper` on the command, one entry per input (`inf`, `-inf` for
/// no limit on a side).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputLimitsSpec {
    /// Lower bounds, one per input.
    pub lower: Vec<f64>,
    /// Upper bounds, one per input.
    pub upper: Vec<f64>,
}

impl InputLimitsSpec {
    /// The box at `field` for a plant of `inputs` inputs, checked and built.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming `field.lower`, `field.upper` or `field`.
    pub fn build(
        &self,
        check: &Check<'_>,
        field: &str,
        inputs: usize,
    ) -> Result<InputLimits, ScenarioError> {
        for (side, v) in [("lower", &self.lower), ("upper", &self.upper)] {
            if v.len() != inputs {
                return Err(check.invalid(
                    format!("{field}.{side}"),
                    v,
                    format!("must have {inputs} entries (one per input of the plant)"),
                ));
            }
        }
        InputLimits::new(self.lower.clone(), self.upper.clone()).map_err(|e| match e {
            invariance_control::Error::InvalidInputLimits { input, .. } => check.invalid(
                field,
                self,
                format!(
                    "input {input}: need lower <= upper, no nan, lower < inf and \
                     upper > -inf (an infinite side means no limit there)"
                ),
            ),
            other => check.invalid(field, self, other.to_string()),
        })
    }
}
