//! `IcLaw`: a corrective law by its name in the library's registry with its
//! parameters (`invariance_control::build_law`), so that a law the library adds is
//! available from C without a change here. A filter builds its own copy of the law.

use std::ffi::{c_char, CString};
use std::sync::OnceLock;

use invariance_control::laws::registry::LAWS;
use invariance_control::{build_law, DynLaw, ParameterValue};

use crate::args::{
    check_out, free_handle, handle_ref, into_handle, slice, string, write_out, Handle,
};
use crate::status::{guard, guard_void, CError, IcStatus};

/// A law with its parameters, checked.
pub enum IcLaw {}

pub(crate) struct Law {
    name: String,
    arguments: Vec<(String, ParameterValue)>,
}

impl Handle for Law {
    const TAG: u64 = 0x4943_4c41_5721_0001;
    const NAME: &'static str = "IcLaw";
}

impl Law {
    /// A new copy of the law.
    pub(crate) fn build(&self) -> Result<DynLaw, CError> {
        let arguments: Vec<(&str, ParameterValue)> = self
            .arguments
            .iter()
            .map(|(name, value)| (name.as_str(), value.clone()))
            .collect();
        Ok(build_law(&self.name, &arguments)?)
    }
}

/// `IcLawParameter.kind`: one number.
pub const IC_PARAMETER_NUMBER: u32 = 0;
/// `IcLawParameter.kind`: a list of numbers (one per constraint).
pub const IC_PARAMETER_NUMBERS: u32 = 1;
/// `IcLawParameter.kind`: a flag.
pub const IC_PARAMETER_FLAG: u32 = 2;

/// One named parameter of a law. `kind` says which field holds the value:
/// `IC_PARAMETER_NUMBER` (`number`), `IC_PARAMETER_NUMBERS` (`numbers`,
/// `numbers_len`: one per constraint) or `IC_PARAMETER_FLAG` (`flag`, nonzero for
/// true); the other fields are ignored.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct IcLawParameter {
    /// The parameter's name in scenario files (`"lambda"`, `"alpha_1"`, ...).
    pub name: *const c_char,
    /// `IC_PARAMETER_NUMBER`, `IC_PARAMETER_NUMBERS` or `IC_PARAMETER_FLAG`.
    pub kind: u32,
    /// The value of a number.
    pub number: f64,
    /// The values of a list.
    pub numbers: *const f64,
    /// The length of the list.
    pub numbers_len: usize,
    /// The value of a flag: 0 false, anything else true.
    pub flag: i32,
}

/// The value of one parameter.
///
/// # Safety
/// `parameter.name` is a NUL-terminated string and `parameter.numbers` holds
/// `numbers_len` doubles when the kind is a list.
unsafe fn parameter(
    parameter: &IcLawParameter,
    index: usize,
) -> Result<(String, ParameterValue), CError> {
    let what = format!("parameters[{index}].name");
    // SAFETY: the caller's contract.
    let name = unsafe { string(parameter.name, &what) }?.to_string();
    let value = match parameter.kind {
        IC_PARAMETER_NUMBER => ParameterValue::Number(parameter.number),
        IC_PARAMETER_NUMBERS => {
            let what = format!("parameters[{index}].numbers");
            // SAFETY: the caller's contract.
            let numbers = unsafe { slice(parameter.numbers, parameter.numbers_len, &what) }?;
            ParameterValue::Numbers(numbers.to_vec())
        }
        IC_PARAMETER_FLAG => ParameterValue::Flag(parameter.flag != 0),
        other => {
            return Err(CError::invalid(format!(
                "parameters[{index}].kind = {other}: expected IC_PARAMETER_NUMBER (0), \
                 IC_PARAMETER_NUMBERS (1) or IC_PARAMETER_FLAG (2)"
            )))
        }
    };
    Ok((name, value))
}

/// The law called `name` (`"standard"`, `"euler"`, `"novel"`, `"cbf_qp"`,
/// `"smooth"`, or any law the library registers: `ic_law_count`, `ic_law_name`)
/// with `count` parameters (`parameters` may be null when `count` is 0). The
/// parameters are checked here: an unknown law or parameter, a value of the wrong
/// kind or out of range is `IC_STATUS_INVALID_ARGUMENT` with the library's
/// message. Free it with `ic_law_free`.
///
/// # Safety
/// `name` is a NUL-terminated string; `parameters` holds `count` parameters whose
/// pointers are valid as `IcLawParameter` says; `law` points to writable storage
/// for a pointer.
#[no_mangle]
pub unsafe extern "C" fn ic_law_new(
    name: *const c_char,
    parameters: *const IcLawParameter,
    count: usize,
    law: *mut *mut IcLaw,
) -> IcStatus {
    guard("ic_law_new", || {
        check_out(law, "law")?;
        // SAFETY: the caller's contract.
        let name = unsafe { string(name, "name") }?.to_string();
        // SAFETY: as above.
        let given = unsafe { slice(parameters, count, "parameters") }?;
        let arguments = given
            .iter()
            .enumerate()
            // SAFETY: as above.
            .map(|(i, p)| unsafe { parameter(p, i) })
            .collect::<Result<Vec<_>, _>>()?;
        let value = Law { name, arguments };
        // Built once here, so that a bad argument fails where it is given.
        value.build()?;
        // SAFETY: checked above.
        unsafe { write_out(law, "law", into_handle(value)) }
    })
}

/// Frees a law (null: nothing happens). Filters built with it keep their own copy.
///
/// # Safety
/// `law` is null or a live `IcLaw` that is not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn ic_law_free(law: *mut IcLaw) {
    // SAFETY: the caller's contract.
    guard_void("ic_law_free", || unsafe {
        free_handle::<Law, _>(law, "law")
    });
}

/// The law behind a handle.
///
/// # Safety
/// `law` is a live `IcLaw` (or is refused by the checks).
pub(crate) unsafe fn law_of<'a>(law: *const IcLaw) -> Result<&'a Law, CError> {
    // SAFETY: the caller's contract.
    unsafe { handle_ref::<Law, _>(law, "law") }
}

/// The registry's names and summaries as C strings, made once.
fn registry() -> &'static [(CString, CString)] {
    static NAMES: OnceLock<Vec<(CString, CString)>> = OnceLock::new();
    NAMES.get_or_init(|| {
        LAWS.iter()
            .map(|entry| {
                (
                    CString::new(entry.name).unwrap_or_default(),
                    CString::new(entry.summary).unwrap_or_default(),
                )
            })
            .collect()
    })
}

/// The number of laws the library registers.
#[no_mangle]
pub extern "C" fn ic_law_count() -> usize {
    LAWS.len()
}

/// The name and a one-line summary of law `index` (`0..ic_law_count()`), as
/// static NUL-terminated strings. Either output may be null when not wanted.
///
/// # Safety
/// `name` and `summary` are null or point to writable storage for a pointer.
#[no_mangle]
pub unsafe extern "C" fn ic_law_name(
    index: usize,
    name: *mut *const c_char,
    summary: *mut *const c_char,
) -> IcStatus {
    guard("ic_law_name", || {
        let Some((n, s)) = registry().get(index) else {
            return Err(CError::new(
                IcStatus::DimensionMismatch,
                format!(
                    "index {index} is out of range: the library registers {} laws",
                    LAWS.len()
                ),
            ));
        };
        if !name.is_null() {
            // SAFETY: the caller's contract.
            unsafe { write_out(name, "name", n.as_ptr()) }?;
        }
        if !summary.is_null() {
            // SAFETY: as above.
            unsafe { write_out(summary, "summary", s.as_ptr()) }?;
        }
        Ok(())
    })
}
