//! Typed errors of the simulation layer. Each variant carries the values that
//! explain it; scenario-file errors name the file, the field and the value.

use std::path::PathBuf;
use thiserror::Error;

/// A robot error, boxed: it is large and [`SimError`] travels in every result.
impl From<invariance_robot::RobotError> for SimError {
    fn from(error: invariance_robot::RobotError) -> Self {
        SimError::Robot(Box::new(error))
    }
}

/// What can go wrong while building or running a simulation.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// The control library rejected a model, a law or a step.
    #[error(transparent)]
    Control(#[from] invariance_control::Error),
    /// The robot model rejected a query or a file.
    #[error(transparent)]
    Robot(Box<invariance_robot::RobotError>),
    /// A vector has the wrong length.
    #[error("{what}: expected length {expected}, got {got}")]
    DimensionMismatch {
        /// Which vector.
        what: &'static str,
        /// The length required.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// A parameter is out of its admissible range.
    #[error("{name} = {value} is invalid: {reason}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What it must satisfy.
        reason: &'static str,
    },
    /// The plant state became non-finite.
    #[error("the plant state is not finite at sample {sample}")]
    NonFiniteState {
        /// The sample index `k` of the first non-finite state.
        sample: usize,
    },
}

/// What can go wrong while reading a scenario file.
#[derive(Debug, Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{file}: cannot read the scenario: {error}")]
    Read {
        /// The file.
        file: PathBuf,
        /// The I/O error (in the message, so not also a `source`).
        error: std::io::Error,
    },
    /// The file is not valid TOML or does not match the scenario format (unknown
    /// or missing field, wrong type). The message carries the line, the field and
    /// the offending text.
    #[error("{file}: {message}")]
    Parse {
        /// The file.
        file: PathBuf,
        /// The parser's message, with the location in the file.
        message: String,
    },
    /// A field has a value the scenario cannot use (negative time, `gamma >= 0`,
    /// vector of the wrong length, duplicated name, ...).
    #[error("{file}: field `{field}` = {value}: {reason}")]
    Invalid {
        /// The file.
        file: PathBuf,
        /// Path of the field, e.g. `variant[1].constraint[0].gamma`.
        field: String,
        /// The value found, as written.
        value: String,
        /// What it must satisfy.
        reason: String,
    },
    /// The library rejected the model built from a variant.
    #[error("{file}: variant `{variant}`: {error}")]
    Build {
        /// The file.
        file: PathBuf,
        /// The variant.
        variant: String,
        /// Why (in the message, so not also a `source`).
        error: SimError,
    },
    /// A dry run of the first samples (`Scenario::dry_run`) failed: what the run
    /// would reject at its start.
    #[error(
        "{file}: variant `{variant}`, law `{law}`: the first {samples} samples do not run: {error}"
    )]
    DryRun {
        /// The file.
        file: PathBuf,
        /// The variant.
        variant: String,
        /// The law.
        law: String,
        /// Samples of the dry run.
        samples: usize,
        /// Why (in the message, so not also a `source`; boxed to keep the error small).
        error: Box<SimError>,
    },
}
