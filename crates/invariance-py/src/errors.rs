//! The one place where the libraries' errors become Python exceptions, with the
//! libraries' messages: `ValueError` for input the caller can fix (dimensions,
//! non-finite values, parameters out of range, an invalid scenario file),
//! `FileNotFoundError`/`OSError` for files, and [`InvarianceError`] for the rest.

use invariance_control::Error;
use invariance_report::ReportError;
use invariance_robot::RobotError;
use invariance_sim::{ScenarioError as FileError, SimError};
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyFileNotFoundError, PyOSError, PyValueError};
use pyo3::PyErr;

create_exception!(
    invariance_control,
    InvarianceError,
    PyException,
    "A failure of the filter or of a simulation that is not a bad argument, for \
     example a corrective command that overflows or a plant state that becomes \
     non-finite."
);

create_exception!(
    invariance_control,
    ScenarioError,
    PyValueError,
    "A scenario file that cannot be parsed or used; the message names the file, \
     the field and the value."
);

/// A control-library error.
pub fn control(error: Error) -> PyErr {
    let message = error.to_string();
    match error {
        Error::DimensionMismatch { .. }
        | Error::NonFinite { .. }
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
        | Error::TimeRequired
        | Error::NonFiniteModel { .. } => PyValueError::new_err(message),
        Error::CommandOverflow { .. } | Error::TargetNotMet { .. } => {
            InvarianceError::new_err(message)
        }
    }
}

/// A simulation error, with what was running.
pub fn simulation(context: &str, error: SimError) -> PyErr {
    let message = format!("{context}: {error}");
    match error {
        SimError::Control(Error::CommandOverflow { .. } | Error::TargetNotMet { .. })
        | SimError::NonFiniteState { .. } => InvarianceError::new_err(message),
        SimError::Control(_)
        | SimError::DimensionMismatch { .. }
        | SimError::InvalidParameter { .. }
        | SimError::Robot(_) => ScenarioError::new_err(message),
    }
}

/// A scenario-file error.
pub fn scenario(error: FileError) -> PyErr {
    let message = error.to_string();
    match error {
        FileError::Read { error, .. } if error.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(message)
        }
        FileError::Read { .. } => PyOSError::new_err(message),
        FileError::Parse { .. }
        | FileError::Invalid { .. }
        | FileError::Build { .. }
        | FileError::DryRun { .. } => ScenarioError::new_err(message),
    }
}

/// A report-writing error.
pub fn report(error: ReportError) -> PyErr {
    let message = error.to_string();
    match error {
        ReportError::Io { .. } | ReportError::Csv { .. } => PyOSError::new_err(message),
        ReportError::Json { .. } | ReportError::Plot { .. } => InvarianceError::new_err(message),
    }
}

/// A robot-model error: `OSError` for an unreadable file, `InvarianceError` for a
/// query before its state was computed (the bindings always compute it first),
/// `ValueError` with the crate's message, which names the element, for the rest.
pub fn robot(error: RobotError) -> PyErr {
    let message = error.to_string();
    match error {
        RobotError::Io { .. } => PyOSError::new_err(message),
        RobotError::StateNotComputed { .. } => InvarianceError::new_err(message),
        _ => PyValueError::new_err(message),
    }
}
