//! The exponential (high-order) barrier condition on the pseudo input, shared by
//! the CBF-QP baseline ([`crate::CbfQpLaw`]) and any law that shapes the approach
//! to a boundary like a barrier.
//!
//! For constraint `i` of relative degree `r` with output state
//! `xi = (y, y', ..., y^(r-1))` define `psi_0 = y`, `psi_(j+1) = psi_j' + lambda psi_j`.
//! With the same pole `-lambda` at every level
//!
//! ```text
//! psi_r = (d/dt + lambda)^r y = y^(r) + sum_{j<r} k_j y^(j),
//! (s + lambda)^r = s^r + k_(r-1) s^(r-1) + ... + k_0,   k_j = C(r, j) lambda^(r-j),
//! ```
//!
//! and `psi_r <= 0` bounds the pseudo input `z = a^T u + b` by
//! `z <= -sum_{j<r} k_j xi[j] =: beta(xi)`. In continuous time, started with every
//! `psi_j <= 0`, the comparison lemma applied down the chain keeps `y <= 0` for
//! ever (Nguyen and Sreenath, ACC 2016; Xiao and Belta, CDC 2019, with linear
//! class-K functions), written in this crate's sign convention (`h <= 0` holds).

use crate::error::Error;
use crate::outputs::ConstraintOutputs;
use crate::polynomial::MAX_RELATIVE_DEGREE;

/// Default pole `lambda = 20 rad/s`: a time constant of 50 ms, 50 samples at the
/// paper's `T_A = 1 ms`, and three times the natural frequency
/// `sqrt(600 / 15) = 6.3 rad/s` of the paper's impedance loop (SPEC 8), so the
/// barrier is faster than the nominal motion but far from the sampling rate.
pub const DEFAULT_POLE: f64 = 20.0;

/// Writes into `gains` (length `r`, the relative degree) the coefficients `k_j` of
/// `(s + lambda)^r = s^r + k_(r-1) s^(r-1) + ... + k_0`, that is
/// `k_j = C(r, j) lambda^(r-j)`.
pub fn barrier_gains(lambda: f64, gains: &mut [f64]) {
    let r = gains.len();
    // Walk j downwards from r - 1: C(r, j) = C(r, j + 1) (j + 1) / (r - j), and
    // one more power of lambda per step.
    let mut binomial = 1.0;
    let mut power = 1.0;
    for j in (0..r).rev() {
        binomial = binomial * (j + 1) as f64 / (r - j) as f64;
        power *= lambda;
        gains[j] = binomial * power;
    }
}

/// The bound `beta = -sum_{j<r} k_j xi[j]` on the pseudo input that the
/// exponential barrier condition imposes, for output state `xi` (length `r`) and
/// pole `-lambda`.
pub fn barrier_bound(xi: &[f64], lambda: f64) -> f64 {
    let r = xi.len().min(MAX_RELATIVE_DEGREE);
    let mut gains = [0.0; MAX_RELATIVE_DEGREE];
    barrier_gains(lambda, &mut gains[..r]);
    bound_from_gains(&gains[..r], xi)
}

/// `-sum_j k_j xi[j]` for gains `k` of [`barrier_gains`]: the one expression of
/// the bound, so that gains computed once give the bound bit for bit.
fn bound_from_gains(gains: &[f64], xi: &[f64]) -> f64 {
    -gains.iter().zip(xi).map(|(k, y)| k * y).sum::<f64>()
}

/// [`barrier_gains`] of one pole for every relative degree `1..=MAX_RELATIVE_DEGREE`:
/// row `r - 1` holds the `r` gains of `(s + lambda)^r`.
type GainTable = [[f64; MAX_RELATIVE_DEGREE]; MAX_RELATIVE_DEGREE];

fn gain_table(lambda: f64) -> GainTable {
    let mut table = [[0.0; MAX_RELATIVE_DEGREE]; MAX_RELATIVE_DEGREE];
    for (r, row) in table.iter_mut().enumerate() {
        barrier_gains(lambda, &mut row[..=r]);
    }
    table
}

/// Checks a pole location: `lambda > 0` and finite (the pole is at `-lambda`).
///
/// # Errors
/// [`Error::InvalidParameter`] naming `name`.
pub(crate) fn check_pole(name: &'static str, lambda: f64) -> Result<(), Error> {
    if lambda > 0.0 && lambda.is_finite() {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name,
            value: lambda,
            reason: "the pole location must be finite and > 0 (pole at -lambda)",
        })
    }
}

/// The poles of a law's barrier conditions: one for every constraint, or one per
/// constraint (whose number must then match the constraint set at every call).
///
/// A uniform pole keeps its gains for every relative degree, computed once: a
/// law asks for the bound of every constraint at every sample, and the gains
/// cost divisions.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum BarrierPoles {
    /// The pole and its gains (boxed: the table is as large as a law).
    Uniform(f64, Box<GainTable>),
    PerConstraint(Vec<f64>),
}

impl BarrierPoles {
    /// One pole [`DEFAULT_POLE`] for every constraint.
    pub(crate) fn default_uniform() -> Self {
        Self::Uniform(DEFAULT_POLE, Box::new(gain_table(DEFAULT_POLE)))
    }

    /// One pole `-lambda` for every constraint.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless `lambda > 0` and finite.
    pub(crate) fn uniform(lambda: f64) -> Result<Self, Error> {
        check_pole("lambda", lambda)?;
        Ok(Self::Uniform(lambda, Box::new(gain_table(lambda))))
    }

    /// The pole `-lambdas[i]` for constraint `i`.
    ///
    /// # Errors
    /// [`Error::Empty`] without poles, [`Error::InvalidParameter`] unless every
    /// `lambda_i > 0` and finite.
    pub(crate) fn per_constraint(lambdas: &[f64]) -> Result<Self, Error> {
        if lambdas.is_empty() {
            return Err(Error::Empty { what: "poles" });
        }
        for &lambda in lambdas {
            check_pole("lambdas[i]", lambda)?;
        }
        Ok(Self::PerConstraint(lambdas.to_vec()))
    }

    /// The pole location `lambda_i` of constraint `i`; `None` when the poles were
    /// given per constraint and `i` is out of range.
    pub(crate) fn pole(&self, i: usize) -> Option<f64> {
        match self {
            Self::Uniform(lambda, _) => Some(*lambda),
            Self::PerConstraint(lambdas) => lambdas.get(i).copied(),
        }
    }

    /// [`barrier_bound`] of constraint `i` at output state `xi` with its pole
    /// ([`DEFAULT_POLE`] for an index out of range), bit for bit.
    pub(crate) fn bound(&self, i: usize, xi: &[f64]) -> f64 {
        let r = xi.len().min(MAX_RELATIVE_DEGREE);
        match self {
            Self::Uniform(_, table) if r > 0 => bound_from_gains(&table[r - 1][..r], xi),
            _ => barrier_bound(xi, self.pole(i).unwrap_or(DEFAULT_POLE)),
        }
    }

    /// Checks that per-constraint poles match the constraint set.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`].
    pub(crate) fn check(&self, outputs: &ConstraintOutputs) -> Result<(), Error> {
        match self {
            Self::PerConstraint(lambdas) if lambdas.len() != outputs.len() => {
                Err(Error::DimensionMismatch {
                    what: "poles",
                    expected: outputs.len(),
                    got: lambdas.len(),
                })
            }
            _ => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gains_are_the_binomial_coefficients_of_the_repeated_pole() {
        let mut k = [0.0; 3];
        barrier_gains(2.0, &mut k);
        // (s + 2)^3 = s^3 + 6 s^2 + 12 s + 8
        assert_eq!(k, [8.0, 12.0, 6.0]);
        let mut k = [0.0; 1];
        barrier_gains(5.0, &mut k);
        assert_eq!(k, [5.0]);
        let mut k = [0.0; 2];
        barrier_gains(3.0, &mut k);
        // (s + 3)^2 = s^2 + 6 s + 9
        assert_eq!(k, [9.0, 6.0]);
    }

    #[test]
    fn stored_gains_give_the_bound_bit_for_bit() {
        // The uniform poles' table must give what barrier_bound computes, at every
        // relative degree, for poles whose gains round (0.3, 17.7) and not (20).
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for lambda in [0.3, 17.7, DEFAULT_POLE, 1234.5] {
            let poles = BarrierPoles::uniform(lambda).unwrap();
            for r in 1..=MAX_RELATIVE_DEGREE {
                for _ in 0..50 {
                    let xi: Vec<f64> = (0..r).map(|_| next() * 10.0).collect();
                    let want = barrier_bound(&xi, lambda);
                    assert_eq!(
                        poles.bound(3, &xi).to_bits(),
                        want.to_bits(),
                        "{lambda} {xi:?}"
                    );
                }
            }
        }
        let xi = [-0.2, 0.7];
        let per = BarrierPoles::per_constraint(&[5.0, 17.7]).unwrap();
        assert_eq!(per.bound(1, &xi), barrier_bound(&xi, 17.7));
        assert_eq!(per.bound(9, &xi), barrier_bound(&xi, DEFAULT_POLE));
        assert_eq!(
            BarrierPoles::default_uniform(),
            BarrierPoles::uniform(DEFAULT_POLE).unwrap()
        );
    }

    #[test]
    fn bound_of_a_second_order_output() {
        // y = -0.1, y' = 0.5, lambda = 10: beta = -(100 (-0.1) + 20 (0.5)) = 0.
        assert!((barrier_bound(&[-0.1, 0.5], 10.0)).abs() < 1e-14);
        assert!((barrier_bound(&[-0.1, 0.0], 10.0) - 10.0).abs() < 1e-14);
    }

    #[test]
    fn poles_are_checked() {
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                check_pole("lambda", bad),
                Err(Error::InvalidParameter { name: "lambda", .. })
            ));
        }
        assert!(check_pole("lambda", 1e-3).is_ok());
    }
}
