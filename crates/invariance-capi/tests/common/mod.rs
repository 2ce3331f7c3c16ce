//! Calls of the C entry points as a C caller makes them, for the tests: every
//! helper asserts `IC_STATUS_OK` and panics with the library's last error
//! otherwise.

#![allow(dead_code)]

use std::ffi::{CStr, CString};
use std::path::PathBuf;
use std::ptr;

use invariance_capi::constraints::*;
use invariance_capi::filter::*;
use invariance_capi::law::*;
use invariance_capi::robot::*;
use invariance_capi::*;

/// The shipped Panda.
pub fn panda_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots/panda/panda.urdf")
}

/// The last error of this thread.
pub fn last_error() -> String {
    // SAFETY: the library's thread-local string.
    unsafe { CStr::from_ptr(ic_last_error_message()) }
        .to_string_lossy()
        .into_owned()
}

/// Asserts success, with the library's message otherwise.
pub fn ok(status: IcStatus) {
    assert_eq!(status, IcStatus::Ok, "{}", last_error());
}

pub fn vec3(x: f64, y: f64, z: f64) -> IcVec3 {
    IcVec3 { x, y, z }
}

/// The robot in `path`.
pub fn robot(path: &std::path::Path) -> *mut IcRobot {
    let path = CString::new(path.to_str().unwrap()).unwrap();
    let mut robot = ptr::null_mut();
    // SAFETY: valid arguments.
    ok(unsafe { ic_robot_from_urdf_file(path.as_ptr(), &mut robot) });
    robot
}

pub fn link(robot: *const IcRobot, name: &str) -> usize {
    let name = CString::new(name).unwrap();
    let mut index = 0;
    // SAFETY: valid arguments.
    ok(unsafe { ic_robot_link_index(robot, name.as_ptr(), &mut index) });
    index
}

/// The law `name` with no parameters.
pub fn law(name: &str) -> *mut IcLaw {
    let name = CString::new(name).unwrap();
    let mut law = ptr::null_mut();
    // SAFETY: valid arguments.
    ok(unsafe { ic_law_new(name.as_ptr(), ptr::null(), 0, &mut law) });
    law
}

/// The paper's planes of variant h1 on `M q'' = u` through the C API.
pub fn paper_constraints() -> *mut IcConstraints {
    use invariance_fixtures::paper::{Variant, GAMMA, MASS};
    let mass = [MASS, 0.0, 0.0, 0.0, MASS, 0.0, 0.0, 0.0, MASS];
    let planes = Variant::H1.planes();
    let normals: Vec<f64> = planes.iter().flat_map(|(n, _)| *n).collect();
    let offsets: Vec<f64> = planes.iter().map(|(_, c)| *c).collect();
    let mut set = ptr::null_mut();
    // SAFETY: valid arguments.
    ok(unsafe {
        ic_constraints_cartesian_robot(
            3,
            mass.as_ptr(),
            9,
            normals.as_ptr(),
            normals.len(),
            offsets.as_ptr(),
            offsets.len(),
            &GAMMA,
            1,
            &mut set,
        )
    });
    set
}

/// A filter on `set` with `law` and margins.
pub fn filter(set: *const IcConstraints, law: *const IcLaw, margins: &[f64]) -> *mut IcFilter {
    let mut filter = ptr::null_mut();
    // SAFETY: valid arguments.
    ok(unsafe { ic_filter_new(set, law, margins.as_ptr(), margins.len(), &mut filter) });
    filter
}

/// One step through the C API (time `t` when given).
pub fn step(
    filter: *mut IcFilter,
    t: Option<f64>,
    x: &[f64],
    u_nominal: &[f64],
    dt: f64,
) -> Result<Vec<f64>, (IcStatus, String)> {
    let mut u = vec![f64::NAN; u_nominal.len()];
    // SAFETY: valid arguments.
    let status = unsafe {
        match t {
            Some(t) => ic_filter_step_at(
                filter,
                t,
                x.as_ptr(),
                x.len(),
                u_nominal.as_ptr(),
                u_nominal.len(),
                dt,
                u.as_mut_ptr(),
                u.len(),
            ),
            None => ic_filter_step(
                filter,
                x.as_ptr(),
                x.len(),
                u_nominal.as_ptr(),
                u_nominal.len(),
                dt,
                u.as_mut_ptr(),
                u.len(),
            ),
        }
    };
    if status == IcStatus::Ok {
        Ok(u)
    } else {
        Err((status, last_error()))
    }
}

/// The report of a filter's last sample.
pub fn report(filter: *mut IcFilter) -> *const IcReport {
    let mut report = ptr::null();
    // SAFETY: valid arguments.
    ok(unsafe { ic_filter_report(filter, &mut report) });
    report
}

/// The bit patterns of a command, to compare exactly.
pub fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}
