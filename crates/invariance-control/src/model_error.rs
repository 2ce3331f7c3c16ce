//! A declared bound on the model error in the pseudo input (SPEC 14): the plant's
//! true `y^(r)` is `a^T u + b + e` with `|e_i| <= eps_i`, and the filter runs every
//! law on `b + eps` (14.2), so that the targets it sets hold for every plant within
//! the bound.
//!
//! A [`ModelErrorBound`] gives `eps` per constraint at every sample; it may depend
//! on the state, and on the command's size through a box of input limits. The
//! library provides [`ConstantModelError`] (a bound per constraint) and
//! [`InputGainError`] (a relative error of the input gain `a`, such as a mass known
//! to some per cent); the robot crate provides bounds for a payload and for errors
//! of the inertial parameters.

use crate::error::Error;
use crate::input_limits::InputLimits;
use crate::outputs::ConstraintOutputs;

/// A bound `eps_i >= 0` on the model error of every constraint's pseudo input
/// (module docs).
pub trait ModelErrorBound: Send + Sync {
    /// Writes into `eps` (one entry per constraint) a bound on
    /// `|z_true,i - (a_i^T u + b_i)|` at the time `t` and state `x` whose outputs
    /// `outputs` holds, for every command the filter may give: inside `limits`
    /// when the filter has input limits. Must not allocate.
    ///
    /// # Errors
    /// [`Error::InvalidModel`] for a bound that cannot be given (a bound that grows
    /// with the command, without limits); the errors of the bound's own checks.
    fn bound(
        &mut self,
        t: f64,
        x: &[f64],
        outputs: &ConstraintOutputs,
        limits: Option<&InputLimits>,
        eps: &mut [f64],
    ) -> Result<(), Error>;

    /// Whether the bound depends on the command: then the filter evaluates it at
    /// the law's own command and iterates it with the law (SPEC 14.6) through
    /// [`ModelErrorBound::bound_at_command`]; otherwise it calls
    /// [`ModelErrorBound::bound`] once a sample. False unless overridden.
    fn depends_on_command(&self) -> bool {
        false
    }

    /// Writes into `eps` a bound on `|z_true,i - (a_i^T u + b_i)|` for the one
    /// command `u` (SPEC 14.6). The default is [`ModelErrorBound::bound`] through
    /// `limits`, which holds for every command inside them and so for `u` there.
    /// Must not allocate.
    ///
    /// # Errors
    /// As [`ModelErrorBound::bound`]; [`Error::DimensionMismatch`] for a command
    /// of the wrong length.
    fn bound_at_command(
        &mut self,
        t: f64,
        x: &[f64],
        outputs: &ConstraintOutputs,
        u: &[f64],
        limits: Option<&InputLimits>,
        eps: &mut [f64],
    ) -> Result<(), Error> {
        let _ = u;
        self.bound(t, x, outputs, limits, eps)
    }
}

impl<B: ModelErrorBound + ?Sized> ModelErrorBound for Box<B> {
    fn bound(
        &mut self,
        t: f64,
        x: &[f64],
        outputs: &ConstraintOutputs,
        limits: Option<&InputLimits>,
        eps: &mut [f64],
    ) -> Result<(), Error> {
        (**self).bound(t, x, outputs, limits, eps)
    }

    fn depends_on_command(&self) -> bool {
        (**self).depends_on_command()
    }

    fn bound_at_command(
        &mut self,
        t: f64,
        x: &[f64],
        outputs: &ConstraintOutputs,
        u: &[f64],
        limits: Option<&InputLimits>,
        eps: &mut [f64],
    ) -> Result<(), Error> {
        (**self).bound_at_command(t, x, outputs, u, limits, eps)
    }
}

/// A bound per constraint that holds in every state: `|e_i| <= eps_i`.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstantModelError {
    eps: Vec<f64>,
}

impl ConstantModelError {
    /// `eps[i]` for constraint `i`, finite and `>= 0`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a negative or non-finite entry,
    /// [`Error::Empty`] without entries.
    pub fn new(eps: Vec<f64>) -> Result<Self, Error> {
        if eps.is_empty() {
            return Err(Error::Empty {
                what: "model error bound",
            });
        }
        check_non_negative("model error bound", &eps)?;
        Ok(Self { eps })
    }

    /// The same bound for `constraints` constraints.
    ///
    /// # Errors
    /// As [`ConstantModelError::new`].
    pub fn uniform(eps: f64, constraints: usize) -> Result<Self, Error> {
        Self::new(vec![eps; constraints])
    }

    /// The bound of every constraint.
    pub fn bounds(&self) -> &[f64] {
        &self.eps
    }
}

impl ModelErrorBound for ConstantModelError {
    fn bound(
        &mut self,
        _t: f64,
        _x: &[f64],
        outputs: &ConstraintOutputs,
        _limits: Option<&InputLimits>,
        eps: &mut [f64],
    ) -> Result<(), Error> {
        check_count(self.eps.len(), outputs.len())?;
        eps.copy_from_slice(&self.eps);
        Ok(())
    }
}

/// A relative error of the input gain: the true row is `a_i (1 + delta)` with
/// `|delta| <= relative` in every entry, so `|e_i| <= relative sum_j |a_ij| |u_j|`,
/// bounded through the box: `relative sum_j |a_ij| max(|lower_j|, |upper_j|)`. A
/// mass `m` known to within `m_true in [m / (1 + rho), m / (1 - rho)]` gives
/// `a_true = a m / m_true`, a relative error of `rho` (the paper's plant with 15 kg in
/// the model and 18 kg in the plant: `a_true = a 15 / 18`, `rho = 1/6`). A drift term
/// `b` the model gets exactly (`b = 0` on `M q'' = u`) adds nothing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InputGainError {
    relative: f64,
}

impl InputGainError {
    /// The bound for a relative error `relative >= 0` of every entry of `a`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a negative or non-finite `relative`.
    pub fn new(relative: f64) -> Result<Self, Error> {
        check_non_negative("relative input gain error", &[relative])?;
        Ok(Self { relative })
    }
}

impl ModelErrorBound for InputGainError {
    fn bound(
        &mut self,
        _t: f64,
        _x: &[f64],
        outputs: &ConstraintOutputs,
        limits: Option<&InputLimits>,
        eps: &mut [f64],
    ) -> Result<(), Error> {
        check_count(eps.len(), outputs.len())?;
        let Some(limits) = limits else {
            return Err(Error::InvalidModel {
                what: "input gain error",
                reason: "grows with the command: it is bounded only inside input limits",
            });
        };
        for (i, e) in eps.iter_mut().enumerate() {
            let reach: f64 = outputs
                .a(i)
                .iter()
                .zip(limits.lower().iter().zip(limits.upper()))
                .map(|(a, (lo, hi))| a.abs() * lo.abs().max(hi.abs()))
                .sum();
            *e = self.relative * reach;
            if !e.is_finite() {
                return Err(Error::InvalidModel {
                    what: "input gain error",
                    reason: "is not finite: the box has an infinite side on an input the constraint depends on",
                });
            }
        }
        Ok(())
    }

    fn depends_on_command(&self) -> bool {
        true
    }

    /// `relative sum_j |a_ij| |u_j|` at the command itself.
    fn bound_at_command(
        &mut self,
        _t: f64,
        _x: &[f64],
        outputs: &ConstraintOutputs,
        u: &[f64],
        _limits: Option<&InputLimits>,
        eps: &mut [f64],
    ) -> Result<(), Error> {
        check_count(eps.len(), outputs.len())?;
        crate::outputs::check_vector("command of the model error bound", u, outputs.input_dim())?;
        for (i, e) in eps.iter_mut().enumerate() {
            let size: f64 = outputs.a(i).iter().zip(u).map(|(a, u)| (a * u).abs()).sum();
            *e = self.relative * size;
        }
        Ok(())
    }
}

/// The sum of two bounds, for errors of two sources (a gain error and a
/// disturbance, say): `|e_1 + e_2| <= eps_1 + eps_2`.
pub struct ModelErrorSum<A, B> {
    first: A,
    second: B,
    scratch: Vec<f64>,
}

impl<A: ModelErrorBound, B: ModelErrorBound> ModelErrorSum<A, B> {
    /// `first + second` for a set of `constraints` constraints.
    pub fn new(first: A, second: B, constraints: usize) -> Self {
        Self {
            first,
            second,
            scratch: vec![0.0; constraints],
        }
    }
}

impl ModelErrorSum<Box<dyn ModelErrorBound>, Box<dyn ModelErrorBound>> {
    /// The sum of every bound of `bounds` for a set of `constraints`
    /// constraints, or `None` for no bound: the errors of several sources add.
    pub fn of(
        bounds: Vec<Box<dyn ModelErrorBound>>,
        constraints: usize,
    ) -> Option<Box<dyn ModelErrorBound>> {
        let mut bounds = bounds.into_iter();
        let first = bounds.next()?;
        Some(bounds.fold(first, |sum, next| {
            Box::new(ModelErrorSum::new(sum, next, constraints))
        }))
    }
}

impl<A: ModelErrorBound, B: ModelErrorBound> ModelErrorBound for ModelErrorSum<A, B> {
    fn bound(
        &mut self,
        t: f64,
        x: &[f64],
        outputs: &ConstraintOutputs,
        limits: Option<&InputLimits>,
        eps: &mut [f64],
    ) -> Result<(), Error> {
        check_count(self.scratch.len(), eps.len())?;
        self.first.bound(t, x, outputs, limits, eps)?;
        self.second
            .bound(t, x, outputs, limits, &mut self.scratch)?;
        for (e, s) in eps.iter_mut().zip(&self.scratch) {
            *e += s;
        }
        Ok(())
    }

    fn depends_on_command(&self) -> bool {
        self.first.depends_on_command() || self.second.depends_on_command()
    }

    fn bound_at_command(
        &mut self,
        t: f64,
        x: &[f64],
        outputs: &ConstraintOutputs,
        u: &[f64],
        limits: Option<&InputLimits>,
        eps: &mut [f64],
    ) -> Result<(), Error> {
        check_count(self.scratch.len(), eps.len())?;
        self.first.bound_at_command(t, x, outputs, u, limits, eps)?;
        self.second
            .bound_at_command(t, x, outputs, u, limits, &mut self.scratch)?;
        for (e, s) in eps.iter_mut().zip(&self.scratch) {
            *e += s;
        }
        Ok(())
    }
}

fn check_count(expected: usize, got: usize) -> Result<(), Error> {
    if expected == got {
        Ok(())
    } else {
        Err(Error::DimensionMismatch {
            what: "model error bounds (one per constraint)",
            expected,
            got,
        })
    }
}

fn check_non_negative(name: &'static str, values: &[f64]) -> Result<(), Error> {
    match values.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
        Some(&value) => Err(Error::InvalidParameter {
            name,
            value,
            reason: "must be finite and >= 0",
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn outputs() -> ConstraintOutputs {
        let mut out = ConstraintOutputs::new(2, &[2, 1], &[-1.0, -2.0]).unwrap();
        out.row_mut(0).1.copy_from_slice(&[0.5, -0.25]);
        out.row_mut(1).1.copy_from_slice(&[0.0, 2.0]);
        out
    }

    #[test]
    fn the_input_gain_error_is_bounded_through_the_box() {
        let limits = InputLimits::new(vec![-10.0, -1.0], vec![4.0, 3.0]).unwrap();
        let mut eps = [0.0; 2];
        InputGainError::new(0.1)
            .unwrap()
            .bound(0.0, &[], &outputs(), Some(&limits), &mut eps)
            .unwrap();
        // 0.1 (0.5 * 10 + 0.25 * 3), 0.1 (2 * 3).
        assert!((eps[0] - 0.575).abs() < 1e-15 && (eps[1] - 0.6).abs() < 1e-15);
        assert!(InputGainError::new(0.1)
            .unwrap()
            .bound(0.0, &[], &outputs(), None, &mut eps)
            .is_err());
        let open = InputLimits::new(vec![f64::NEG_INFINITY, -1.0], vec![4.0, 3.0]).unwrap();
        assert!(InputGainError::new(0.1)
            .unwrap()
            .bound(0.0, &[], &outputs(), Some(&open), &mut eps)
            .is_err());
    }

    #[test]
    fn bounds_are_checked() {
        assert!(ConstantModelError::new(vec![0.1, -0.1]).is_err());
        assert!(ConstantModelError::new(vec![]).is_err());
        assert!(InputGainError::new(f64::NAN).is_err());
        let mut eps = [0.0; 2];
        let mut three = ConstantModelError::uniform(0.1, 3).unwrap();
        assert!(three.bound(0.0, &[], &outputs(), None, &mut eps).is_err());
        let mut two = ConstantModelError::new(vec![0.1, 0.2]).unwrap();
        two.bound(0.0, &[], &outputs(), None, &mut eps).unwrap();
        assert_eq!(eps, [0.1, 0.2]);
    }
}
