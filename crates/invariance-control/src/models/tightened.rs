//! A constraint model tightened by a margin: the filter enforces
//! `h_i(x) + delta_i <= 0` where the plant must keep `h_i(x) <= 0` (SPEC 12).
//!
//! Proposition 2 holds exactly only while the pseudo input is constant over the
//! interval (Assumption 6). On a nonlinear plant `a(x)` and `b(x)` drift inside
//! the interval, and the output exceeds the prediction polynomial by at most
//! `T_A^r / r! * sup |z(t) - z(t_k)|` over the interval (SPEC 12). Enforcing the
//! tightened constraint keeps the true one non-positive wherever that excess stays
//! below `delta_i`. The margin moves only the output `y = h` itself: `a_i`, `b_i`
//! and the derivatives of the output are those of the inner model.

use crate::constraint_model::ConstraintModel;
use crate::error::Error;
use crate::outputs::ConstraintOutputs;

/// `inner` with every constraint's output raised by its margin (module docs).
#[derive(Debug, Clone)]
pub struct TightenedConstraints<M> {
    inner: M,
    margins: Vec<f64>,
}

impl<M: ConstraintModel> TightenedConstraints<M> {
    /// `inner` with the margin `margins[i] >= 0` on constraint `i`.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] unless there is one margin per constraint,
    /// [`Error::InvalidParameter`] for a negative or non-finite margin.
    pub fn new(inner: M, margins: Vec<f64>) -> Result<Self, Error> {
        let l = inner.relative_degrees().len();
        if margins.len() != l {
            return Err(Error::DimensionMismatch {
                what: "constraint margins (one per constraint)",
                expected: l,
                got: margins.len(),
            });
        }
        if let Some(&bad) = margins.iter().find(|d| !(d.is_finite() && **d >= 0.0)) {
            return Err(Error::InvalidParameter {
                name: "constraint margin",
                value: bad,
                reason: "must be finite and >= 0",
            });
        }
        Ok(Self { inner, margins })
    }

    /// `inner` with the same margin on every constraint.
    ///
    /// # Errors
    /// As [`TightenedConstraints::new`].
    pub fn uniform(inner: M, margin: f64) -> Result<Self, Error> {
        let l = inner.relative_degrees().len();
        Self::new(inner, vec![margin; l])
    }

    /// The margin of every constraint.
    pub fn margins(&self) -> &[f64] {
        &self.margins
    }

    /// The model without the margins.
    pub fn inner(&self) -> &M {
        &self.inner
    }

    fn tighten(&self, out: &mut ConstraintOutputs) {
        for (i, &delta) in self.margins.iter().enumerate() {
            let (xi, _, _) = out.row_mut(i);
            if let Some(y) = xi.first_mut() {
                *y += delta;
            }
        }
    }
}

impl<M: ConstraintModel> ConstraintModel for TightenedConstraints<M> {
    type Data = M::Data;

    fn state_dim(&self) -> usize {
        self.inner.state_dim()
    }

    fn input_dim(&self) -> usize {
        self.inner.input_dim()
    }

    fn relative_degrees(&self) -> &[usize] {
        self.inner.relative_degrees()
    }

    fn gammas(&self) -> &[f64] {
        self.inner.gammas()
    }

    fn new_data(&self) -> M::Data {
        self.inner.new_data()
    }

    fn is_time_varying(&self) -> bool {
        self.inner.is_time_varying()
    }

    fn set_measurement(
        &mut self,
        row: usize,
        measurement: &crate::Measurement,
    ) -> Result<(), Error> {
        self.inner.set_measurement(row, measurement)
    }

    fn evaluate(
        &self,
        x: &[f64],
        data: &mut M::Data,
        out: &mut ConstraintOutputs,
    ) -> Result<(), Error> {
        self.inner.evaluate(x, data, out)?;
        self.tighten(out);
        Ok(())
    }

    fn evaluate_at(
        &self,
        t: f64,
        x: &[f64],
        data: &mut M::Data,
        out: &mut ConstraintOutputs,
    ) -> Result<(), Error> {
        self.inner.evaluate_at(t, x, data, out)?;
        self.tighten(out);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{LinearConstraint, LinearConstraints};
    use nalgebra::DMatrix;

    fn wall() -> LinearConstraints {
        let mass = DMatrix::from_element(1, 1, 2.0);
        LinearConstraints::cartesian_robot(&mass, &[LinearConstraint::new(vec![1.0], -1.0, -5.0)])
            .unwrap()
    }

    #[test]
    fn the_margin_raises_the_output_and_nothing_else() {
        let tight = TightenedConstraints::uniform(wall(), 0.01).unwrap();
        let mut plain = wall().outputs().unwrap();
        let mut out = tight.outputs().unwrap();
        wall().evaluate(&[0.5, 0.2], &mut (), &mut plain).unwrap();
        tight.evaluate(&[0.5, 0.2], &mut (), &mut out).unwrap();
        assert_eq!(out.xi(0), &[-0.5 + 0.01, 0.2]);
        assert_eq!((out.a(0), out.b(0)), (plain.a(0), plain.b(0)));
        assert_eq!(tight.relative_degrees(), &[2]);
        assert_eq!(tight.gammas(), &[-5.0]);
        tight
            .evaluate_at(3.0, &[0.5, 0.2], &mut (), &mut out)
            .unwrap();
        assert_eq!(out.xi(0)[0], -0.5 + 0.01);
    }

    #[test]
    fn margins_are_validated() {
        for bad in [-1e-9, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                TightenedConstraints::uniform(wall(), bad),
                Err(Error::InvalidParameter { .. })
            ));
        }
        assert!(matches!(
            TightenedConstraints::new(wall(), vec![0.0, 0.0]),
            Err(Error::DimensionMismatch { .. })
        ));
    }
}
