//! Status codes, the thread-local last error and the guard around every entry
//! point: a panic inside becomes [`IcStatus::Panic`], never an unwind across the C
//! boundary.

use std::cell::RefCell;
use std::ffi::{c_char, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use invariance_control::Error;
use invariance_robot::RobotError;

/// What a call of the C API returned. `IC_STATUS_OK` (0) is success. On every
/// other status `ic_last_error_message()` says what went wrong, naming the
/// argument, and the call's outputs are not to be read (the step functions leave
/// the command buffer as it was).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IcStatus {
    /// Success.
    Ok = 0,
    /// A pointer argument that must not be null is null.
    NullPointer = 1,
    /// A pointer argument is not aligned for its type (it cannot point to what
    /// the function expects).
    MisalignedPointer = 2,
    /// A handle argument is not a live handle of the expected type (another
    /// type, or one already freed: checked through a tag, best effort).
    WrongHandle = 3,
    /// A buffer has the wrong length, or an index is out of range.
    DimensionMismatch = 4,
    /// A value is out of its range (non-finite, `gamma >= 0`, an unknown law or
    /// parameter, a malformed motion, a string that is not UTF-8, ...).
    InvalidArgument = 5,
    /// The constraints move: call the `_step_at` function with the sample's time.
    TimeRequired = 6,
    /// The sample's correction could not be represented (the command overflowed
    /// or misses an active target): no command was written.
    CorrectionFailed = 7,
    /// A file could not be read.
    Io = 8,
    /// A robot description (URDF) could not be parsed or describes no valid robot.
    InvalidRobot = 9,
    /// The library panicked inside the call; the panic was caught at the boundary.
    /// A bug of the library: the handles involved should be freed.
    Panic = 10,
}

/// An error at the boundary: its status and its message (without the name of the
/// function, which [`guard`] adds).
#[derive(Debug)]
pub(crate) struct CError {
    pub(crate) status: IcStatus,
    pub(crate) message: String,
}

impl CError {
    pub(crate) fn new(status: IcStatus, message: impl Into<String>) -> Self {
        Self {
            status,
            message: message.into(),
        }
    }

    pub(crate) fn invalid(message: impl Into<String>) -> Self {
        Self::new(IcStatus::InvalidArgument, message)
    }

    pub(crate) fn dimension(what: &str, expected: usize, got: usize) -> Self {
        Self::new(
            IcStatus::DimensionMismatch,
            format!("{what}: expected length {expected}, got {got}"),
        )
    }
}

/// The status of a library error: the library's own variant decides it, the
/// message is the library's.
pub(crate) fn control_status(error: &Error) -> IcStatus {
    match error {
        Error::DimensionMismatch { .. } => IcStatus::DimensionMismatch,
        Error::TimeRequired => IcStatus::TimeRequired,
        Error::CommandOverflow { .. } | Error::TargetNotMet { .. } => IcStatus::CorrectionFailed,
        Error::NonFinite { .. }
        | Error::InvalidGamma { .. }
        | Error::InvalidSamplingInterval { .. }
        | Error::InvalidRelativeDegree { .. }
        | Error::RelativeDegreeNotFound { .. }
        | Error::InvalidParameter { .. }
        | Error::Empty { .. }
        | Error::InvalidModel { .. }
        | Error::InvalidMotion { .. }
        | Error::EmptyAdmissibleSet
        | Error::InvalidInputLimits { .. }
        | Error::InvalidLaw { .. }
        | Error::NonFiniteModel { .. } => IcStatus::InvalidArgument,
    }
}

impl From<Error> for CError {
    fn from(error: Error) -> Self {
        Self::new(control_status(&error), error.to_string())
    }
}

impl From<RobotError> for CError {
    fn from(error: RobotError) -> Self {
        let status = match error {
            RobotError::Io { .. } => IcStatus::Io,
            RobotError::DimensionMismatch { .. } => IcStatus::DimensionMismatch,
            RobotError::NonFiniteInput(_) | RobotError::UnknownFrame(_) => {
                IcStatus::InvalidArgument
            }
            RobotError::StateNotComputed { .. }
            | RobotError::MassMatrixNotPositiveDefinite { .. } => IcStatus::InvalidArgument,
            _ => IcStatus::InvalidRobot,
        };
        Self::new(status, error.to_string())
    }
}

thread_local! {
    /// The message of the last failed call on this thread, NUL-terminated.
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

/// Records `message` as this thread's last error. Interior NUL bytes (a path the
/// caller gave, say) are replaced so that the message is never cut short.
pub(crate) fn set_last_error(message: &str) {
    let text = CString::new(message.replace('\0', "\\0")).unwrap_or_default();
    // try_with: the thread-local may be gone while the thread shuts down.
    let _ = LAST_ERROR.try_with(|last| *last.borrow_mut() = text);
}

/// The last error of this thread as a C string (see `ic_last_error_message`).
pub(crate) fn last_error_pointer() -> *const c_char {
    static EMPTY: &[u8] = b"\0";
    LAST_ERROR
        .try_with(|last| last.borrow().as_ptr())
        .unwrap_or(EMPTY.as_ptr().cast())
}

/// Runs the body of the entry point `function`: its error becomes the status and
/// the thread's last error (prefixed with the function's name), a panic becomes
/// [`IcStatus::Panic`]. The success path allocates nothing.
pub(crate) fn guard(function: &str, body: impl FnOnce() -> Result<(), CError>) -> IcStatus {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => IcStatus::Ok,
        Ok(Err(error)) => {
            set_last_error(&format!("{function}: {}", error.message));
            error.status
        }
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic without a message".to_string());
            set_last_error(&format!(
                "{function}: the library panicked (a bug; please report it): {what}"
            ));
            IcStatus::Panic
        }
    }
}

/// As [`guard`] for functions that return nothing (the `_free` functions): the
/// error is only recorded.
pub(crate) fn guard_void(function: &str, body: impl FnOnce() -> Result<(), CError>) {
    let _ = guard(function, body);
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::CStr;

    fn last() -> String {
        // SAFETY: the pointer is the thread-local's, valid until the next error.
        unsafe { CStr::from_ptr(last_error_pointer()) }
            .to_string_lossy()
            .into_owned()
    }

    #[test]
    fn a_panic_becomes_a_status_and_a_message() {
        let status = guard("ic_test", || panic!("deliberate {}", 7));
        assert_eq!(status, IcStatus::Panic);
        assert_eq!(
            last(),
            "ic_test: the library panicked (a bug; please report it): deliberate 7"
        );
        let status = guard("ic_test", || std::panic::panic_any(3_u8));
        assert_eq!(status, IcStatus::Panic);
        assert!(last().ends_with("a panic without a message"));
    }

    #[test]
    fn an_error_names_the_function_and_success_leaves_the_message() {
        let status = guard("ic_f", || Err(CError::dimension("x", 6, 5)));
        assert_eq!(status, IcStatus::DimensionMismatch);
        assert_eq!(last(), "ic_f: x: expected length 6, got 5");
        assert_eq!(guard("ic_g", || Ok(())), IcStatus::Ok);
        assert_eq!(last(), "ic_f: x: expected length 6, got 5");
    }

    #[test]
    fn a_nul_inside_a_message_does_not_cut_it() {
        set_last_error("path a\0b");
        assert_eq!(last(), "path a\\0b");
    }

    #[test]
    fn the_last_error_is_per_thread() {
        set_last_error("main thread");
        std::thread::spawn(|| {
            assert_eq!(last(), "");
            set_last_error("other thread");
        })
        .join()
        .unwrap();
        assert_eq!(last(), "main thread");
    }

    #[test]
    fn library_errors_keep_their_message_and_get_their_status() {
        let e = CError::from(Error::TimeRequired);
        assert_eq!(e.status, IcStatus::TimeRequired);
        assert_eq!(e.message, Error::TimeRequired.to_string());
        let e = CError::from(Error::CommandOverflow { active: 2 });
        assert_eq!(e.status, IcStatus::CorrectionFailed);
        let e = CError::from(RobotError::Io {
            path: "p".into(),
            message: "m".into(),
        });
        assert_eq!(
            (e.status, e.message.as_str()),
            (IcStatus::Io, "cannot read p: m")
        );
        let e = CError::from(RobotError::NoLinks);
        assert_eq!(e.status, IcStatus::InvalidRobot);
    }
}
