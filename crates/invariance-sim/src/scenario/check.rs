//! The errors of one scenario file and the field checks every section shares
//! (vectors, times, `gamma`, finite and positive numbers). A leaf: it knows the
//! error type and nothing else of the scenario layer.

use crate::error::{ScenarioError, SimError};
use std::fmt::Debug;
use std::path::Path;

/// Builds the errors of one file.
#[derive(Clone, Copy, Debug)]
pub struct Check<'a> {
    file: &'a Path,
}

impl<'a> Check<'a> {
    /// The checks of `file`.
    pub fn new(file: &'a Path) -> Self {
        Self { file }
    }

    /// `field` = `value` is invalid because of `reason`.
    pub fn invalid(
        &self,
        field: impl Into<String>,
        value: impl Debug,
        reason: impl Into<String>,
    ) -> ScenarioError {
        ScenarioError::Invalid {
            file: self.file.to_path_buf(),
            field: field.into(),
            value: format!("{value:?}"),
            reason: reason.into(),
        }
    }

    /// A vector of `len` finite entries, `>= 0` if `non_negative`.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming `field`.
    pub fn vector(
        &self,
        field: &str,
        v: &[f64],
        len: usize,
        non_negative: bool,
    ) -> Result<(), ScenarioError> {
        if v.len() != len {
            return Err(self.invalid(
                field,
                v,
                format!("must have {len} entries (one per axis of the plant)"),
            ));
        }
        if v.iter().any(|x| !x.is_finite()) {
            return Err(self.invalid(field, v, "entries must be finite"));
        }
        if non_negative && v.iter().any(|&x| x < 0.0) {
            return Err(self.invalid(field, v, "entries must be >= 0"));
        }
        Ok(())
    }

    /// Finite entries, of any number.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming `field`.
    pub fn finite(&self, field: String, v: &[f64], what: &str) -> Result<(), ScenarioError> {
        if v.iter().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(self.invalid(field, v, format!("{what} must be finite")))
        }
    }

    /// Three finite entries, not all zero (a direction).
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming `field`.
    pub fn non_zero(&self, field: String, v: &[f64; 3]) -> Result<(), ScenarioError> {
        self.finite(field.clone(), v, "entries")?;
        if v.iter().all(|x| *x == 0.0) {
            return Err(self.invalid(field, v, "must not be zero"));
        }
        Ok(())
    }

    /// A finite number `> 0`, or `>= 0` with `zero_ok`.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming `field`.
    pub fn positive(&self, field: String, value: f64, zero_ok: bool) -> Result<(), ScenarioError> {
        let ok = value.is_finite() && (value > 0.0 || (zero_ok && value == 0.0));
        if ok {
            Ok(())
        } else {
            let reason = if zero_ok {
                "must be finite and >= 0"
            } else {
                "must be finite and > 0"
            };
            Err(self.invalid(field, value, reason))
        }
    }

    /// Strictly increasing finite times `>= 0`, at least one.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming `field`.
    pub fn times(&self, field: &str, times: &[f64]) -> Result<(), ScenarioError> {
        if times.is_empty() {
            return Err(self.invalid(field, times, "must not be empty"));
        }
        if times.iter().any(|t| !(t.is_finite() && *t >= 0.0)) {
            return Err(self.invalid(field, times, "times must be finite and >= 0"));
        }
        if times.windows(2).any(|w| w[1] <= w[0]) {
            return Err(self.invalid(field, times, "times must be strictly increasing"));
        }
        Ok(())
    }

    /// One vector of `len` finite entries per time.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming `field` or the entry.
    pub fn points(
        &self,
        field: &str,
        times: &[f64],
        points: &[Vec<f64>],
        len: usize,
    ) -> Result<(), ScenarioError> {
        if points.len() != times.len() {
            return Err(self.invalid(
                field,
                points,
                format!("must have one entry per time ({})", times.len()),
            ));
        }
        for (j, p) in points.iter().enumerate() {
            self.vector(&format!("{field}[{j}]"), p, len, false)?;
        }
        Ok(())
    }

    /// The library's rule for `gamma` ([`invariance_control::check_gamma`]), its
    /// message under the field's name.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming `field`.
    pub fn gamma(&self, field: &str, gamma: f64) -> Result<(), ScenarioError> {
        invariance_control::check_gamma(0, gamma).map_err(|_| {
            self.invalid(
                field,
                gamma,
                format!(
                    "gamma must be finite and <= -{:e} (the braking the plant can always \
                     give on the output, in units of its r-th derivative)",
                    invariance_control::MIN_GAMMA_MAGNITUDE
                ),
            )
        })
    }

    /// The one adapter from a constructor's error to the field it came from: the
    /// constructor's message becomes the reason.
    pub fn constructor(
        &self,
        field: impl Into<String>,
        value: impl Debug,
        error: &SimError,
    ) -> ScenarioError {
        let reason = match error {
            SimError::InvalidParameter { reason, .. } => (*reason).to_string(),
            SimError::Control(invariance_control::Error::InvalidParameter { reason, .. }) => {
                (*reason).to_string()
            }
            other => other.to_string(),
        };
        self.invalid(field, value, reason)
    }

    /// The `gamma` of a constraint at `at`: its own or the file's.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] for a bad or missing `gamma`.
    pub fn constraint_gamma(
        &self,
        at: &str,
        own: Option<f64>,
        file: Option<f64>,
    ) -> Result<f64, ScenarioError> {
        match (own, file) {
            (Some(g), _) => self.gamma(&format!("{at}.gamma"), g).map(|()| g),
            (None, Some(g)) => Ok(g),
            (None, None) => Err(self.invalid(
                format!("{at}.gamma"),
                "missing",
                "set gamma on the constraint or at the top of the file",
            )),
        }
    }
}

/// A number for messages, in its shortest round-trip form: `0.001`, `20`, and
/// with an exponent below `1e-5` and from `1e16` on (`-1e-300`, `1e-320`, not
/// the hundreds of digits that `Display` writes for them).
pub fn short(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-5..1e16).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

#[cfg(test)]
mod tests {
    use super::short;

    #[test]
    fn numbers_in_messages_are_short_and_round_trip() {
        for (x, text) in [
            (0.001, "0.001"),
            (20.0, "20"),
            (-9.0, "-9"),
            (0.0, "0"),
            (-1e-300, "-1e-300"),
            (1e-320, "1e-320"),
            (2.5e17, "2.5e17"),
            (f64::MIN_POSITIVE, "2.2250738585072014e-308"),
        ] {
            assert_eq!(short(x), text);
            assert_eq!(short(x).parse::<f64>(), Ok(x));
        }
    }
}
