//! `IcMotion`: a piecewise polynomial of time (SPEC 11), the motion of a plane along
//! its normal or of an obstacle centre along one base axis.

use invariance_control::PiecewisePolynomial;

use crate::args::{check_out, free_handle, handle_ref, into_handle, slice, write_out, Handle};
use crate::status::{guard, guard_void, CError, IcStatus};

/// A piecewise polynomial of time `m(t)`.
pub enum IcMotion {}

impl Handle for PiecewisePolynomial {
    const TAG: u64 = 0x4943_4d4f_5449_4f01;
    const NAME: &'static str = "IcMotion";
}

/// The motion `m(t)` with `knots_len = K + 1` strictly increasing knots
/// `t_0 < ... < t_K` and, on each piece `[t_j, t_(j+1))`, the polynomial
/// `sum_p c_jp (t - t_j)^p`: `coefficients` holds the `K` pieces one after the
/// other, each with the same number `coefficients_len / K` of coefficients in
/// ascending powers (1 to 8). Before `t_0` the motion holds its value at `t_0`,
/// from `t_K` on its value at `t_K`. Free it with `ic_motion_free`; constraint
/// sets copy it.
///
/// Errors: `IC_STATUS_DIMENSION_MISMATCH` unless `coefficients_len` is a positive
/// multiple of `K`; `IC_STATUS_INVALID_ARGUMENT` for knots that do not increase,
/// non-finite values or a degree above 7.
///
/// # Safety
/// `knots` holds `knots_len` doubles, `coefficients` `coefficients_len`; `motion`
/// points to writable storage for a pointer.
#[no_mangle]
pub unsafe extern "C" fn ic_motion_new(
    knots: *const f64,
    knots_len: usize,
    coefficients: *const f64,
    coefficients_len: usize,
    motion: *mut *mut IcMotion,
) -> IcStatus {
    guard("ic_motion_new", || {
        check_out(motion, "motion")?;
        // SAFETY: the caller's contract.
        let (knots, coefficients) = unsafe {
            (
                slice(knots, knots_len, "knots")?,
                slice(coefficients, coefficients_len, "coefficients")?,
            )
        };
        let pieces = knots.len().saturating_sub(1);
        if pieces == 0 {
            return Err(CError::invalid(format!(
                "knots: a motion needs at least two knots, got {}",
                knots.len()
            )));
        }
        if coefficients.is_empty() || !coefficients.len().is_multiple_of(pieces) {
            return Err(CError::new(
                IcStatus::DimensionMismatch,
                format!(
                    "coefficients: expected a positive multiple of the {pieces} pieces \
                     (knots_len - 1), got length {}",
                    coefficients.len()
                ),
            ));
        }
        let width = coefficients.len() / pieces;
        let per_piece: Vec<Vec<f64>> = coefficients.chunks(width).map(<[f64]>::to_vec).collect();
        let value = PiecewisePolynomial::new(knots.to_vec(), &per_piece)?;
        // SAFETY: checked above.
        unsafe { write_out(motion, "motion", into_handle(value)) }
    })
}

/// Frees a motion (null: nothing happens).
///
/// # Safety
/// `motion` is null or a live `IcMotion` that is not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn ic_motion_free(motion: *mut IcMotion) {
    // SAFETY: the caller's contract.
    guard_void("ic_motion_free", || unsafe {
        free_handle::<PiecewisePolynomial, _>(motion, "motion")
    });
}

/// The value `m(t)`.
///
/// # Safety
/// `motion` is a live `IcMotion`; `value` points to a writable double.
#[no_mangle]
pub unsafe extern "C" fn ic_motion_value(
    motion: *const IcMotion,
    t: f64,
    value: *mut f64,
) -> IcStatus {
    guard("ic_motion_value", || {
        // SAFETY: the caller's contract.
        let motion = unsafe { handle_ref::<PiecewisePolynomial, _>(motion, "motion") }?;
        invariance_control::check_time(t)?;
        // SAFETY: as above.
        unsafe { write_out(value, "value", motion.value(t)) }
    })
}

/// The motion behind a handle, copied (constraint sets own their motions);
/// `None` for a null pointer where the caller allows one.
///
/// # Safety
/// `motion` is null or points to a live handle (or is refused by the checks).
pub(crate) unsafe fn motion_or_still(
    motion: *const IcMotion,
    what: &str,
) -> Result<PiecewisePolynomial, CError> {
    if motion.is_null() {
        return Ok(PiecewisePolynomial::constant(0.0)?);
    }
    // SAFETY: the caller's contract.
    Ok(unsafe { handle_ref::<PiecewisePolynomial, _>(motion, what) }?.clone())
}
