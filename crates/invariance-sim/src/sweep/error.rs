//! What can go wrong while setting up a sweep.

use super::MAX_RUNS;
use crate::error::ScenarioError;
use std::path::PathBuf;
use thiserror::Error;

/// What can go wrong while setting up a sweep. A run that fails is not an error of
/// the sweep: its row carries the message.
#[derive(Debug, Error)]
pub enum SweepError {
    /// An axis is not written `KEY=V1,V2,...` with finite numbers.
    #[error("sweep axis `{text}`: {reason}")]
    Syntax {
        /// The text of the axis.
        text: String,
        /// What is wrong.
        reason: String,
    },
    /// A key path does not lead to a numeric field of the file.
    #[error("{file}: sweep key `{key}`: {reason}")]
    Key {
        /// The file.
        file: PathBuf,
        /// The key path.
        key: String,
        /// What is wrong.
        reason: String,
    },
    /// A law to run is not in the file.
    #[error("{file}: law `{law}` is not in the scenario (it has: {laws})")]
    UnknownLaw {
        /// The file.
        file: PathBuf,
        /// The law asked for.
        law: String,
        /// The laws of the file.
        laws: String,
    },
    /// The file itself, or the sweep's first point, is not a valid scenario.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A point of the sweep is not a valid scenario (the file with the point's
    /// values written in: a line number in the message counts in that text).
    #[error("at {values}: {error}")]
    Point {
        /// The point, `key = value, ...`.
        values: String,
        /// Why.
        error: Box<ScenarioError>,
    },
    /// The sweep has more runs than [`MAX_RUNS`].
    #[error("the sweep has {runs} runs; at most {MAX_RUNS}")]
    TooLarge {
        /// The number of runs.
        runs: u128,
    },
    /// The thread pool could not be started.
    #[error("cannot start {jobs} worker threads: {message}")]
    Threads {
        /// Threads asked for.
        jobs: usize,
        /// Why.
        message: String,
    },
}
