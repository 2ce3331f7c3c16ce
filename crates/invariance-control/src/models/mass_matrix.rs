//! The constant mass matrix of the Cartesian robot `M q'' = u` (44), shared by
//! the exact linear model and the automatic-differentiation plant: a leaf module.

use crate::error::Error;
use crate::outputs::check_vector;
use nalgebra::DMatrix;

/// `M^-1` of a square, finite, symmetric positive definite mass matrix.
pub(crate) fn inverse_mass(mass: &DMatrix<f64>) -> Result<DMatrix<f64>, Error> {
    let p = mass.nrows();
    check_vector("mass matrix", mass.as_slice(), p * p)?;
    // The largest entry once, not per pair (it made the check O(p^4)).
    let largest = mass.amax();
    let symmetric =
        (0..p).all(|i| (0..i).all(|j| (mass[(i, j)] - mass[(j, i)]).abs() <= 1e-12 * largest));
    match mass.clone().cholesky().filter(|_| symmetric) {
        Some(factor) => Ok(factor.inverse()),
        None => Err(Error::InvalidModel {
            what: "mass matrix",
            reason: "must be symmetric positive definite",
        }),
    }
}
