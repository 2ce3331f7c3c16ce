//! # Reports of invariance-control simulations
//!
//! Writes what `invctl run` produces from the traces of `invariance-sim`:
//! `metrics.json` (one object per run with the SPEC 8 metrics), `summary.md` (the
//! same table in Markdown), one CSV file per run (time, state, reference, `u_no`,
//! `u`, active set, case and value of every constraint) and the figures of the
//! paper's Fig. 3 as PNG and SVG ([`figures`]). [`pipeline`] is the one run of a
//! scenario file that `invctl` and the Python package both call.
#![deny(missing_docs)]

pub mod arm_figures;
pub mod figures;
pub mod pipeline;
pub mod sweep;
pub mod tables;

pub use arm_figures::{draw_arm_figures, ArmFigureRun, JointBounds};
pub use figures::{draw_fig3, draw_variant_figures, Command, FigureRun, FigureVariant};
pub use pipeline::{check_scenario, run_scenario, Outputs, RunError, RunProgress, RunSummary};
pub use tables::{summary_markdown, write_metrics_json, write_run_csv, write_summary, RunRecord};

use std::path::PathBuf;
use thiserror::Error;

/// What can go wrong while writing a report.
#[derive(Debug, Error)]
pub enum ReportError {
    /// A file could not be written.
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error (in the message, so not also a `source`).
        error: std::io::Error,
    },
    /// The CSV writer failed.
    #[error("{path}: {error}")]
    Csv {
        /// The file.
        path: PathBuf,
        /// The CSV error (in the message).
        error: csv::Error,
    },
    /// The JSON serialiser failed.
    #[error("{path}: {error}")]
    Json {
        /// The file.
        path: PathBuf,
        /// The JSON error (in the message).
        error: serde_json::Error,
    },
    /// A figure could not be drawn.
    #[error("{path}: cannot draw the figure: {message}")]
    Plot {
        /// The file.
        path: PathBuf,
        /// The plotting library's message.
        message: String,
    },
}
