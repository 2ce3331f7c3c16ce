//! # The C API of invariance-control
//!
//! The safety filter for a C or C++ control loop: opaque handles made and freed
//! by `ic_*_new` / `ic_*_free` functions, status codes, and a thread-local last
//! error. The header `include/invariance_control.h` is generated from this crate
//! (cbindgen; `tests/header.rs` fails when the committed header is stale), and
//! `include/invariance_control.hpp` wraps it for C++17.
//!
//! ## The handles
//!
//! * `IcRobot`: a robot arm from a URDF file, with the data of one state, for a
//!   simulation: frame poses, point Jacobians, `M(q)`, the bias `c + g`, forward
//!   dynamics.
//! * `IcMotion`: a piecewise polynomial of time, the motion of a plane or an
//!   obstacle (SPEC 11).
//! * `IcConstraints`: a constraint model: the paper's planes on `M q'' = u`, linear
//!   constraints on `x' = F x + B u`, or constraints on an `IcRobot` (planes, boxes,
//!   keep-out spheres, joint position and velocity limits, orientation cones, moving
//!   planes and obstacles).
//! * `IcLaw`: a corrective law by its registry name with its parameters
//!   (`invariance_control::build_law`): a law the library adds needs no change here.
//! * `IcFilter`: a constraint model in front of a law, with input limits and the
//!   margin of SPEC 12; `ic_filter_step` and `ic_filter_step_at` write the command
//!   into the caller's buffer. `IcOutputFilter` is the same on outputs the caller
//!   computes.
//! * `IcReport`: what the law did at a filter's last sample, a view into the filter.
//!
//! A filter copies the model and the law it is built from: the constraint set, the
//! law and the robot may be freed right after, or changed for another filter.
//!
//! ## Errors
//!
//! Every function that can fail returns an `IcStatus`; `IC_STATUS_OK` is 0. On any
//! other status, `ic_last_error_message()` gives the reason, starting with the
//! function's name and naming the argument (`"ic_filter_step: x: expected length 6,
//! got 5"`), and the call's outputs are not to be read; the step functions leave the
//! command buffer as it was. Nothing crosses the boundary as undefined behaviour
//! that the library can detect: null and misaligned pointers, handles of another
//! type (each handle carries a type tag; a freed handle is recognised on a best
//! effort basis, since its memory is released), wrong lengths (every buffer comes
//! with its length) and panics inside the library (caught on every entry,
//! `IC_STATUS_PANIC`) become statuses. What a pointer cannot tell (that it points to
//! as many values as its length says) is the caller's part.
//!
//! ## Threads
//!
//! A handle must not be used from two threads at the same time (the functions that
//! take a `const` handle only read it, and may run concurrently with each other on
//! one handle; nothing may run concurrently with a function taking the handle
//! non-`const`). Different handles are independent: filters on different threads
//! need no lock, including filters built from one constraint set or one robot (they
//! share the immutable robot model, never its data). The last error is per thread.
//! A report view is read from the thread that steps its filter.
//!
//! ## Real time
//!
//! The step functions (`ic_filter_step`, `ic_filter_step_at`,
//! `ic_output_filter_step`), the report accessors and the robot queries
//! (`ic_robot_update`, poses, Jacobians, `M`, bias, forward dynamics) allocate
//! nothing and take no lock on the library's regular path (`tests/allocations.rs`
//! counts); an error allocates its message. Everything else (construction, input
//! limits) allocates and belongs before the loop.

#![deny(missing_docs)]

pub mod args;
pub mod constraints;
pub mod filter;
pub mod law;
pub mod motion;
pub mod report;
pub mod robot;
pub mod status;

pub use args::IcVec3;
pub use constraints::IcConstraints;
pub use filter::{IcFilter, IcOutputFilter, IC_MAX_CONSTRAINTS, IC_MAX_INPUTS};
pub use law::{
    IcLaw, IcLawParameter, IC_PARAMETER_FLAG, IC_PARAMETER_NUMBER, IC_PARAMETER_NUMBERS,
};
pub use motion::IcMotion;
pub use report::{IcCase, IcCommandSource, IcReport};
pub use robot::IcRobot;
pub use status::IcStatus;

use std::ffi::c_char;

/// The major version of the library this header belongs to.
pub const IC_VERSION_MAJOR: u32 = 0;
/// The minor version of the library this header belongs to.
pub const IC_VERSION_MINOR: u32 = 1;
/// The patch version of the library this header belongs to.
pub const IC_VERSION_PATCH: u32 = 0;

/// The library's version, `"MAJOR.MINOR.PATCH"`, a static string: compare it with
/// the header's `IC_VERSION_*` to detect a header of another release.
#[no_mangle]
pub extern "C" fn ic_version() -> *const c_char {
    static VERSION: &str = concat!(env!("CARGO_PKG_VERSION"), "\0");
    VERSION.as_ptr().cast()
}

/// The message of the last failed call on this thread, a NUL-terminated string
/// (empty when no call failed yet). It stays valid until the next failed call on
/// this thread; a successful call leaves it as it was.
#[no_mangle]
pub extern "C" fn ic_last_error_message() -> *const c_char {
    status::last_error_pointer()
}

/// A short description of a status (`"ok"`, `"null pointer"`, ...), a static
/// string. An unknown value gives `"unknown status"`.
#[no_mangle]
pub extern "C" fn ic_status_name(status: i32) -> *const c_char {
    let text: &'static std::ffi::CStr = match status {
        0 => c"ok",
        1 => c"null pointer",
        2 => c"misaligned pointer",
        3 => c"wrong handle",
        4 => c"dimension mismatch",
        5 => c"invalid argument",
        6 => c"time required",
        7 => c"correction failed",
        8 => c"input/output error",
        9 => c"invalid robot",
        10 => c"panic",
        _ => c"unknown status",
    };
    text.as_ptr()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::CStr;

    #[test]
    fn the_version_is_the_crates_and_the_headers_constants_agree() {
        // SAFETY: a static NUL-terminated string.
        let text = unsafe { CStr::from_ptr(ic_version()) }.to_str().unwrap();
        assert_eq!(text, env!("CARGO_PKG_VERSION"));
        let parts = format!("{IC_VERSION_MAJOR}.{IC_VERSION_MINOR}.{IC_VERSION_PATCH}");
        assert_eq!(parts, text);
    }

    #[test]
    fn every_status_has_its_name() {
        let statuses = [
            (IcStatus::Ok, "ok"),
            (IcStatus::NullPointer, "null pointer"),
            (IcStatus::MisalignedPointer, "misaligned pointer"),
            (IcStatus::WrongHandle, "wrong handle"),
            (IcStatus::DimensionMismatch, "dimension mismatch"),
            (IcStatus::InvalidArgument, "invalid argument"),
            (IcStatus::TimeRequired, "time required"),
            (IcStatus::CorrectionFailed, "correction failed"),
            (IcStatus::Io, "input/output error"),
            (IcStatus::InvalidRobot, "invalid robot"),
            (IcStatus::Panic, "panic"),
        ];
        for (status, name) in statuses {
            // SAFETY: static strings.
            let got = unsafe { CStr::from_ptr(ic_status_name(status as i32)) };
            assert_eq!(got.to_str().unwrap(), name);
        }
        // SAFETY: as above.
        let unknown = unsafe { CStr::from_ptr(ic_status_name(99)) };
        assert_eq!(unknown.to_str().unwrap(), "unknown status");
    }
}
