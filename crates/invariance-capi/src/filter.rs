//! `IcFilter` (a constraint model in front of a corrective law: the state-level
//! filter, `InvarianceFilter`) and `IcOutputFilter` (the law on constraint outputs
//! the caller fills: `OutputFilter`). The step functions write the command into a
//! caller buffer and allocate nothing on the library's regular path.

use std::ffi::c_char;
use std::sync::Arc;

use invariance_control::{
    ConstantModelError, ConstraintOutputs, DynConstraintModel, DynLaw, InputGainError, InputLimits,
    InvarianceFilter, ModelErrorBound, ModelErrorSum, OutputFilter,
};
use invariance_robot::{InertialParameterError, Model, PayloadError};

use crate::args::{
    check_out, exact, exact_mut, free_handle, handle_mut, handle_ref, into_handle, slice, string,
    write_out, Handle, Tagged,
};
use crate::constraints::{Constraints, IcConstraints};
use crate::law::{law_of, IcLaw};
use crate::report::{IcReport, ReportView};
use crate::status::{guard, guard_void, CError, IcStatus};

/// Most plant inputs a filter accepts: the library's workspace holds one Gram
/// matrix per active-set size `1..=m`, about `m^3 / 3` numbers, so an unbounded `m`
/// would let one argument exhaust the memory (an allocation failure aborts the
/// process); 256 inputs take 45 MB. The Python bindings use the same bounds.
pub const IC_MAX_INPUTS: usize = 256;

/// Most constraints a filter accepts (its buffers hold `l m` rows).
pub const IC_MAX_CONSTRAINTS: usize = 100_000;

fn check_size(input_dim: usize, constraints: usize) -> Result<(), CError> {
    if input_dim > IC_MAX_INPUTS {
        return Err(CError::invalid(format!(
            "{input_dim} plant inputs: at most IC_MAX_INPUTS = {IC_MAX_INPUTS} are supported"
        )));
    }
    if constraints > IC_MAX_CONSTRAINTS {
        return Err(CError::invalid(format!(
            "{constraints} constraints: at most IC_MAX_CONSTRAINTS = {IC_MAX_CONSTRAINTS} are \
             supported"
        )));
    }
    Ok(())
}

/// The box `lower <= u <= upper` from two caller buffers of length `m`.
///
/// # Safety
/// `lower` and `upper` hold `lower_len`, `upper_len` doubles.
unsafe fn limits(
    m: usize,
    lower: *const f64,
    lower_len: usize,
    upper: *const f64,
    upper_len: usize,
) -> Result<InputLimits, CError> {
    // SAFETY: the caller's contract.
    let (lower, upper) = unsafe {
        (
            exact(lower, lower_len, m, "lower")?,
            exact(upper, upper_len, m, "upper")?,
        )
    };
    Ok(InputLimits::new(lower.to_vec(), upper.to_vec())?)
}

/// A filter on a constraint model (state level).
pub enum IcFilter {}

pub(crate) struct Filter {
    pub(crate) inner: InvarianceFilter<DynConstraintModel, DynLaw>,
    state_dim: usize,
    input_dim: usize,
    view: Tagged<ReportView>,
    /// The robot of a robot constraint model, for the bounds of its physical
    /// uncertainty (SPEC 14.4).
    robot: Option<Arc<Model>>,
}

impl Handle for Filter {
    const TAG: u64 = 0x4943_4649_4c54_4501;
    const NAME: &'static str = "IcFilter";
}

/// A filter for the model `constraints` (copied) running a copy of `law`, with the
/// margin of SPEC 12 when `margins_len > 0`: the filter then enforces
/// `h_i + delta_i <= 0` (one margin `delta >= 0` for every constraint when
/// `margins_len = 1`, otherwise one per constraint, in the unit of each `h_i`).
/// `margins` may be null when `margins_len` is 0. Every buffer of the filter is
/// allocated here. Free it with `ic_filter_free`.
///
/// # Safety
/// `constraints` and `law` are live handles; `margins` holds `margins_len`
/// doubles; `filter` points to writable storage for a pointer.
#[no_mangle]
pub unsafe extern "C" fn ic_filter_new(
    constraints: *const IcConstraints,
    law: *const IcLaw,
    margins: *const f64,
    margins_len: usize,
    filter: *mut *mut IcFilter,
) -> IcStatus {
    guard("ic_filter_new", || {
        check_out(filter, "filter")?;
        // SAFETY: the caller's contract.
        let (set, law, margins) = unsafe {
            (
                handle_ref::<Constraints, _>(constraints, "constraints")?,
                law_of(law)?,
                slice(margins, margins_len, "margins")?,
            )
        };
        let model = set.filter_model(margins)?;
        let (state_dim, input_dim) = {
            use invariance_control::ConstraintModel;
            (model.state_dim(), model.input_dim())
        };
        check_size(input_dim, set.len())?;
        let inner = InvarianceFilter::new(model, law.build()?)?;
        let value = Filter {
            inner,
            state_dim,
            input_dim,
            view: Tagged::new(ReportView::empty()),
            robot: set.robot_model(),
        };
        // SAFETY: checked above.
        unsafe { write_out(filter, "filter", into_handle(value)) }
    })
}

/// Frees a filter (null: nothing happens); its report views die with it.
///
/// # Safety
/// `filter` is null or a live `IcFilter` that is not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn ic_filter_free(filter: *mut IcFilter) {
    // SAFETY: the caller's contract.
    guard_void("ic_filter_free", || unsafe {
        free_handle::<Filter, _>(filter, "filter")
    });
}

/// The dimensions of the filter's plant: state `n`, inputs `m`, constraints `l`.
/// Any output may be null when not wanted.
///
/// # Safety
/// `filter` is a live `IcFilter`; each output is null or a writable `size_t`.
#[no_mangle]
pub unsafe extern "C" fn ic_filter_dimensions(
    filter: *const IcFilter,
    state_dim: *mut usize,
    input_dim: *mut usize,
    constraint_count: *mut usize,
) -> IcStatus {
    guard("ic_filter_dimensions", || {
        // SAFETY: the caller's contract.
        let f = unsafe { handle_ref::<Filter, _>(filter, "filter") }?;
        let values = [
            (state_dim, f.state_dim, "state_dim"),
            (input_dim, f.input_dim, "input_dim"),
            (
                constraint_count,
                f.inner.outputs().len(),
                "constraint_count",
            ),
        ];
        for (out, value, what) in values {
            if !out.is_null() {
                // SAFETY: as above.
                unsafe { write_out(out, what, value) }?;
            }
        }
        Ok(())
    })
}

/// Sets the input limits `lower <= u <= upper` (each of length `m`; `-INFINITY`,
/// `INFINITY` for no limit on a side, SPEC 10): a command of the law inside the box
/// is unchanged, one outside becomes the QP (16) with the box, and the report says
/// when the box could not meet the targets. Between samples; allocates.
///
/// # Safety
/// `filter` is a live `IcFilter` not used by another thread; `lower`, `upper` hold
/// `lower_len`, `upper_len` doubles.
#[no_mangle]
pub unsafe extern "C" fn ic_filter_set_input_limits(
    filter: *mut IcFilter,
    lower: *const f64,
    lower_len: usize,
    upper: *const f64,
    upper_len: usize,
) -> IcStatus {
    guard("ic_filter_set_input_limits", || {
        // SAFETY: the caller's contract.
        let f = unsafe { handle_mut::<Filter, _>(filter, "filter") }?;
        // SAFETY: as above.
        let limits = unsafe { limits(f.input_dim, lower, lower_len, upper, upper_len) }?;
        Ok(f.inner.set_input_limits(Some(limits))?)
    })
}

/// A declared bound on the model's error in every constraint's pseudo input,
/// `|z_true,i - (a_i^T u + b_i)| <= eps_i` (SPEC 14): the sources set here add.
/// Every law then runs on `b + eps`; a source that grows with the command is
/// evaluated at the filter's own command and iterated with the law (SPEC 14.6),
/// and the report's guarantee flags say where that did not settle
/// (`IC_GUARANTEE_LOSS_MODEL_ERROR_EXCEEDED`). A source is off at its zero value.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct IcModelError {
    /// Bounds `eps_i >= 0` in the units of each `y_i^(r_i)`: `constant_len` 0 for
    /// none, 1 for the same bound on every constraint, or one per constraint.
    pub constant: *const f64,
    /// The length of `constant`.
    pub constant_len: usize,
    /// A relative error `>= 0` of every entry of the input gain `a`
    /// (`InputGainError`: a mass known to within that fraction).
    pub gain: f64,
    /// A robot's payload the model lacks (`PayloadError`): the NUL-terminated
    /// name of the link (frame) it hangs on, or null for none.
    pub payload_link: *const c_char,
    /// Its largest mass, kg.
    pub payload_mass: f64,
    /// The box of points it may sit at, in the link's coordinates (equal
    /// corners: a known point).
    pub payload_lower: [f64; 3],
    /// The box's upper corner.
    pub payload_upper: [f64; 3],
    /// A robot's relative error of every link's inertial parameters, in `[0, 1)`
    /// (`InertialParameterError`).
    pub relative_inertia: f64,
}

/// Declares the model error of `spec` (see `IcModelError`), or removes it when
/// `spec` is null. `payload_link` and `relative_inertia` need a filter built on
/// robot constraints (`ic_constraints_robot`). Between samples; allocates.
///
/// # Safety
/// `filter` is a live `IcFilter` not used by another thread; `spec` is null or
/// points to an `IcModelError` whose `constant` holds `constant_len` doubles and
/// whose `payload_link` is null or a NUL-terminated string.
#[no_mangle]
pub unsafe extern "C" fn ic_filter_set_model_error(
    filter: *mut IcFilter,
    spec: *const IcModelError,
) -> IcStatus {
    guard("ic_filter_set_model_error", || {
        // SAFETY: the caller's contract.
        let f = unsafe { handle_mut::<Filter, _>(filter, "filter") }?;
        if spec.is_null() {
            f.inner.set_model_error_bound(None);
            return Ok(());
        }
        // SAFETY: non-null, and the caller's contract.
        let spec = unsafe { *spec };
        let rows = f.inner.outputs().len();
        let mut bounds: Vec<Box<dyn ModelErrorBound>> = Vec::new();
        // SAFETY: the caller's contract.
        let constant = unsafe { slice(spec.constant, spec.constant_len, "spec.constant") }?;
        match constant.len() {
            0 => {}
            1 => bounds.push(Box::new(ConstantModelError::uniform(constant[0], rows)?)),
            _ => bounds.push(Box::new(ConstantModelError::new(constant.to_vec())?)),
        }
        if spec.gain != 0.0 {
            bounds.push(Box::new(InputGainError::new(spec.gain)?));
        }
        let robot = || {
            f.robot.clone().ok_or_else(|| {
                CError::invalid(
                    "spec: payload_link and relative_inertia need a filter on robot constraints"
                        .to_string(),
                )
            })
        };
        if !spec.payload_link.is_null() {
            let model = robot()?;
            // SAFETY: the caller's contract.
            let link = unsafe { string(spec.payload_link, "spec.payload_link") }?;
            let frame = model
                .frame_id(link)
                .map_err(|e| CError::invalid(e.to_string()))?;
            bounds.push(Box::new(PayloadError::new(
                model,
                frame,
                spec.payload_mass,
                spec.payload_lower,
                spec.payload_upper,
            )?));
        }
        if spec.relative_inertia != 0.0 {
            bounds.push(Box::new(InertialParameterError::new(
                robot()?,
                spec.relative_inertia,
            )?));
        }
        let sum = ModelErrorSum::of(bounds, rows).ok_or_else(|| {
            CError::invalid(
                "spec: names no source (constant, gain, payload_link, relative_inertia); pass \
                 null to remove the bound"
                    .to_string(),
            )
        })?;
        f.inner.set_model_error_bound(Some(sum));
        Ok(())
    })
}

/// Turns on (`delayed = true`) or off the prediction through one sample of
/// actuation delay (SPEC 14.3): the command computed at `t_k` acts from
/// `t_(k+1)` on, and the filter predicts every output state to then under the
/// command it gave last (zero when turned on). Between samples; allocates.
///
/// # Safety
/// `filter` is a live `IcFilter` not used by another thread.
#[no_mangle]
pub unsafe extern "C" fn ic_filter_set_actuation_delay(
    filter: *mut IcFilter,
    delayed: bool,
) -> IcStatus {
    guard("ic_filter_set_actuation_delay", || {
        // SAFETY: the caller's contract.
        let f = unsafe { handle_mut::<Filter, _>(filter, "filter") }?;
        f.inner.set_actuation_delay(delayed);
        Ok(())
    })
}

/// The declared model error of the last sample, per constraint (`len` = the
/// number of constraints each): `eps`, the bound the law ran on (zeros where the
/// sample fell back to the plain law's command, SPEC 14.6), and `at_command`, the
/// bound at the command the filter gave (at most `eps` where the rounds
/// settled); zeros without a bound.
///
/// # Safety
/// `filter` is a live `IcFilter`; `eps` and `at_command` hold `len` writable
/// doubles each.
#[no_mangle]
pub unsafe extern "C" fn ic_filter_model_error(
    filter: *const IcFilter,
    eps: *mut f64,
    at_command: *mut f64,
    len: usize,
) -> IcStatus {
    guard("ic_filter_model_error", || {
        // SAFETY: the caller's contract.
        let f = unsafe { handle_ref::<Filter, _>(filter, "filter") }?;
        let rows = f.inner.outputs().len();
        // SAFETY: as above.
        let (eps, at_command) = unsafe {
            (
                exact_mut(eps, len, rows, "eps")?,
                exact_mut(at_command, len, rows, "at_command")?,
            )
        };
        eps.copy_from_slice(f.inner.model_error());
        at_command.copy_from_slice(f.inner.model_error_at_command());
        Ok(())
    })
}

/// Removes the input limits.
///
/// # Safety
/// `filter` is a live `IcFilter` not used by another thread.
#[no_mangle]
pub unsafe extern "C" fn ic_filter_clear_input_limits(filter: *mut IcFilter) -> IcStatus {
    guard("ic_filter_clear_input_limits", || {
        // SAFETY: the caller's contract.
        let f = unsafe { handle_mut::<Filter, _>(filter, "filter") }?;
        Ok(f.inner.set_input_limits(None)?)
    })
}

/// True when some constraint moves (`h(x, t)`, SPEC 11): step it with
/// `ic_filter_step_at`.
///
/// # Safety
/// `filter` is a live `IcFilter`; `moves` points to a writable bool.
#[no_mangle]
pub unsafe extern "C" fn ic_filter_is_time_varying(
    filter: *const IcFilter,
    moves: *mut bool,
) -> IcStatus {
    guard("ic_filter_is_time_varying", || {
        // SAFETY: the caller's contract.
        let f = unsafe { handle_ref::<Filter, _>(filter, "filter") }?;
        let value = {
            use invariance_control::ConstraintModel;
            f.inner.model().is_time_varying()
        };
        // SAFETY: as above.
        unsafe { write_out(moves, "moves", value) }
    })
}

/// One sample at time `t` (`None`: a model that does not move).
///
/// # Safety
/// As `ic_filter_step`.
#[allow(clippy::too_many_arguments)]
unsafe fn step(
    function: &str,
    filter: *mut IcFilter,
    t: Option<f64>,
    x: *const f64,
    x_len: usize,
    u_nominal: *const f64,
    u_nominal_len: usize,
    sampling_interval: f64,
    u: *mut f64,
    u_len: usize,
) -> IcStatus {
    guard(function, || {
        // SAFETY: the caller's contract.
        let f = unsafe { handle_mut::<Filter, _>(filter, "filter") }?;
        let (n, m) = (f.state_dim, f.input_dim);
        // SAFETY: as above; `u` may alias neither input by the contract.
        let (x, u_nominal, u) = unsafe {
            (
                exact(x, x_len, n, "x")?,
                exact(u_nominal, u_nominal_len, m, "u_nominal")?,
                exact_mut(u, u_len, m, "u")?,
            )
        };
        let command = match t {
            Some(t) => f.inner.step_at(t, x, u_nominal, sampling_interval)?,
            None => f.inner.step(x, u_nominal, sampling_interval)?,
        };
        u.copy_from_slice(command);
        Ok(())
    })
}

/// One sample: the measured state `x` (length `n`), the nominal command
/// `u_nominal` (length `m`) and the sampling interval `T_A > 0` (s). Writes the
/// command to hold over the next interval into `u` (length `m`; inside the input
/// limits if there are any). On any status other than `IC_STATUS_OK`, `u` is left
/// as it was: the caller keeps its own fallback. Allocates nothing on the regular
/// path; never writes a non-finite command.
///
/// Errors: wrong lengths (`IC_STATUS_DIMENSION_MISMATCH`), non-finite inputs or
/// `T_A <= 0` (`IC_STATUS_INVALID_ARGUMENT`), a model that moves
/// (`IC_STATUS_TIME_REQUIRED`: call `ic_filter_step_at`), a correction that cannot
/// be represented (`IC_STATUS_CORRECTION_FAILED`).
///
/// # Safety
/// `filter` is a live `IcFilter` not used by another thread during the call; `x`,
/// `u_nominal` hold `x_len`, `u_nominal_len` doubles; `u` holds `u_len` writable
/// doubles and overlaps neither input.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn ic_filter_step(
    filter: *mut IcFilter,
    x: *const f64,
    x_len: usize,
    u_nominal: *const f64,
    u_nominal_len: usize,
    sampling_interval: f64,
    u: *mut f64,
    u_len: usize,
) -> IcStatus {
    // SAFETY: the caller's contract.
    unsafe {
        step(
            "ic_filter_step",
            filter,
            None,
            x,
            x_len,
            u_nominal,
            u_nominal_len,
            sampling_interval,
            u,
            u_len,
        )
    }
}

/// One sample at time `t` (s, SPEC 11): as `ic_filter_step`, with the constraints
/// that move evaluated at `t`. For a model that does not move it writes what
/// `ic_filter_step` writes.
///
/// # Safety
/// As `ic_filter_step`.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn ic_filter_step_at(
    filter: *mut IcFilter,
    t: f64,
    x: *const f64,
    x_len: usize,
    u_nominal: *const f64,
    u_nominal_len: usize,
    sampling_interval: f64,
    u: *mut f64,
    u_len: usize,
) -> IcStatus {
    // SAFETY: the caller's contract.
    unsafe {
        step(
            "ic_filter_step_at",
            filter,
            Some(t),
            x,
            x_len,
            u_nominal,
            u_nominal_len,
            sampling_interval,
            u,
            u_len,
        )
    }
}

/// The constraint outputs `y_i` the last sample saw, one per constraint (`len` =
/// the constraint count): `h_i(x_k)` at the sample's state (`h_i + delta_i` with a
/// margin), zeros before the first step. The largest of them is how close the
/// state is to the boundary (positive: outside). Allocates nothing.
///
/// # Safety
/// `filter` is a live `IcFilter`; `values` holds `len` writable doubles.
#[no_mangle]
pub unsafe extern "C" fn ic_filter_constraint_values(
    filter: *const IcFilter,
    values: *mut f64,
    len: usize,
) -> IcStatus {
    guard("ic_filter_constraint_values", || {
        // SAFETY: the caller's contract.
        let f = unsafe { handle_ref::<Filter, _>(filter, "filter") }?;
        let outputs = f.inner.outputs();
        // SAFETY: as above.
        let values = unsafe { exact_mut(values, len, outputs.len(), "values") }?;
        for (i, value) in values.iter_mut().enumerate() {
            *value = outputs.xi(i)[0];
        }
        Ok(())
    })
}

/// The report of the filter's last sample, as a view into the filter: valid until
/// the filter is freed, and updated by every step (read it after the step it
/// describes, from the thread that steps).
///
/// # Safety
/// `filter` is a live `IcFilter` not used by another thread during the call;
/// `report` points to writable storage for a pointer.
#[no_mangle]
pub unsafe extern "C" fn ic_filter_report(
    filter: *mut IcFilter,
    report: *mut *const IcReport,
) -> IcStatus {
    guard("ic_filter_report", || {
        // SAFETY: the caller's contract.
        let f = unsafe { handle_mut::<Filter, _>(filter, "filter") }?;
        check_out(report, "report")?;
        let Filter { inner, view, .. } = f;
        view.value.point_at(inner.report());
        let tagged: *const Tagged<ReportView> = view;
        // SAFETY: checked above.
        unsafe { write_out(report, "report", tagged.cast()) }
    })
}

/// A filter on constraint outputs the caller computes (its own dynamics, another
/// library).
pub enum IcOutputFilter {}

pub(crate) struct Outputs {
    inner: OutputFilter<DynLaw>,
    view: Tagged<ReportView>,
}

impl Handle for Outputs {
    const TAG: u64 = 0x4943_4f55_5450_5401;
    const NAME: &'static str = "IcOutputFilter";
}

/// A filter on outputs the caller fills at every sample: `count` constraints with
/// relative degrees `relative_degrees` (1 to 4) and `gammas` (one for every
/// constraint, or one per constraint) on a plant with `input_dim` inputs, running a
/// copy of `law`. Free it with `ic_output_filter_free`.
///
/// # Safety
/// `relative_degrees` holds `count` values, `gammas` `gammas_len` doubles; `law`
/// is a live `IcLaw`; `filter` points to writable storage for a pointer.
#[no_mangle]
pub unsafe extern "C" fn ic_output_filter_new(
    input_dim: usize,
    relative_degrees: *const usize,
    count: usize,
    gammas: *const f64,
    gammas_len: usize,
    law: *const IcLaw,
    filter: *mut *mut IcOutputFilter,
) -> IcStatus {
    guard("ic_output_filter_new", || {
        check_out(filter, "filter")?;
        // SAFETY: the caller's contract.
        let (degrees, gammas, law) = unsafe {
            (
                slice(relative_degrees, count, "relative_degrees")?,
                slice(gammas, gammas_len, "gammas")?,
                law_of(law)?,
            )
        };
        check_size(input_dim, count)?;
        let gammas: Vec<f64> = match gammas {
            [one] => vec![*one; count],
            many if many.len() == count => many.to_vec(),
            other => {
                return Err(CError::new(
                    IcStatus::DimensionMismatch,
                    format!(
                        "gammas: expected length 1 or {count} (one per constraint), got {}",
                        other.len()
                    ),
                ))
            }
        };
        let outputs = ConstraintOutputs::new(input_dim, degrees, &gammas)?;
        let value = Outputs {
            inner: OutputFilter::new(outputs, law.build()?),
            view: Tagged::new(ReportView::empty()),
        };
        // SAFETY: checked above.
        unsafe { write_out(filter, "filter", into_handle(value)) }
    })
}

/// Frees an output filter (null: nothing happens).
///
/// # Safety
/// `filter` is null or a live `IcOutputFilter` that is not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn ic_output_filter_free(filter: *mut IcOutputFilter) {
    // SAFETY: the caller's contract.
    guard_void("ic_output_filter_free", || unsafe {
        free_handle::<Outputs, _>(filter, "filter")
    });
}

/// Sets the input limits of an output filter, as `ic_filter_set_input_limits`.
///
/// # Safety
/// `filter` is a live `IcOutputFilter` not used by another thread; `lower`,
/// `upper` hold `lower_len`, `upper_len` doubles.
#[no_mangle]
pub unsafe extern "C" fn ic_output_filter_set_input_limits(
    filter: *mut IcOutputFilter,
    lower: *const f64,
    lower_len: usize,
    upper: *const f64,
    upper_len: usize,
) -> IcStatus {
    guard("ic_output_filter_set_input_limits", || {
        // SAFETY: the caller's contract.
        let f = unsafe { handle_mut::<Outputs, _>(filter, "filter") }?;
        let m = f.inner.outputs().input_dim();
        // SAFETY: as above.
        let limits = unsafe { limits(m, lower, lower_len, upper, upper_len) }?;
        Ok(f.inner.set_input_limits(Some(limits))?)
    })
}

/// Removes the input limits of an output filter.
///
/// # Safety
/// `filter` is a live `IcOutputFilter` not used by another thread.
#[no_mangle]
pub unsafe extern "C" fn ic_output_filter_clear_input_limits(
    filter: *mut IcOutputFilter,
) -> IcStatus {
    guard("ic_output_filter_clear_input_limits", || {
        // SAFETY: the caller's contract.
        let f = unsafe { handle_mut::<Outputs, _>(filter, "filter") }?;
        Ok(f.inner.set_input_limits(None)?)
    })
}

/// One sample on the outputs: `xi`, the output states
/// `xi_i = (y_i, y_i', ..., y_i^(r_i - 1))` one after the other in constraint
/// order (length `sum r_i`); `a`, the rows `a_i^T` of the pseudo inputs
/// `z_i = a_i^T u + b_i` (8), `l x m` row-major; `b`, the drift terms (length `l`);
/// the nominal command `u_nominal` (length `m`) and `T_A > 0`. Writes the command
/// into `u` (length `m`); on any status other than `IC_STATUS_OK`, `u` is left as
/// it was. Allocates nothing on the regular path.
///
/// # Safety
/// `filter` is a live `IcOutputFilter` not used by another thread during the call;
/// every buffer holds its stated number of doubles; `u` overlaps no input.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn ic_output_filter_step(
    filter: *mut IcOutputFilter,
    xi: *const f64,
    xi_len: usize,
    a: *const f64,
    a_len: usize,
    b: *const f64,
    b_len: usize,
    u_nominal: *const f64,
    u_nominal_len: usize,
    sampling_interval: f64,
    u: *mut f64,
    u_len: usize,
) -> IcStatus {
    guard("ic_output_filter_step", || {
        // SAFETY: the caller's contract.
        let f = unsafe { handle_mut::<Outputs, _>(filter, "filter") }?;
        let outputs = f.inner.outputs();
        let (l, m) = (outputs.len(), outputs.input_dim());
        let total: usize = (0..l).map(|i| outputs.xi(i).len()).sum();
        // SAFETY: as above.
        let (xi, a, b, u_nominal, u) = unsafe {
            (
                exact(xi, xi_len, total, "xi (sum of the relative degrees)")?,
                exact(a, a_len, l * m, "a (constraints x inputs, row-major)")?,
                exact(b, b_len, l, "b")?,
                exact(u_nominal, u_nominal_len, m, "u_nominal")?,
                exact_mut(u, u_len, m, "u")?,
            )
        };
        let outputs = f.inner.outputs_mut();
        let mut start = 0;
        for i in 0..l {
            let (xi_i, a_i, b_i) = outputs.row_mut(i);
            let r = xi_i.len();
            xi_i.copy_from_slice(&xi[start..start + r]);
            a_i.copy_from_slice(&a[i * m..(i + 1) * m]);
            *b_i = b[i];
            start += r;
        }
        let command = f.inner.step(u_nominal, sampling_interval)?;
        u.copy_from_slice(command);
        Ok(())
    })
}

/// The report of the output filter's last sample, as `ic_filter_report`.
///
/// # Safety
/// `filter` is a live `IcOutputFilter` not used by another thread during the
/// call; `report` points to writable storage for a pointer.
#[no_mangle]
pub unsafe extern "C" fn ic_output_filter_report(
    filter: *mut IcOutputFilter,
    report: *mut *const IcReport,
) -> IcStatus {
    guard("ic_output_filter_report", || {
        // SAFETY: the caller's contract.
        let f = unsafe { handle_mut::<Outputs, _>(filter, "filter") }?;
        check_out(report, "report")?;
        let Outputs { inner, view } = f;
        view.value.point_at(inner.report());
        let tagged: *const Tagged<ReportView> = view;
        // SAFETY: checked above.
        unsafe { write_out(report, "report", tagged.cast()) }
    })
}
