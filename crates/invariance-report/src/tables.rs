//! `metrics.json`, `summary.md` and the per-run CSV files.

use crate::ReportError;
use invariance_sim::{Metrics, Trace};
use serde::Serialize;
use std::io::Write;
use std::path::Path;

/// One run's identity and metrics: an object of `metrics.json`.
#[derive(Clone, Debug, Serialize)]
pub struct RunRecord {
    /// Scenario name.
    pub scenario: String,
    /// Variant name.
    pub variant: String,
    /// Law name.
    pub law: String,
    /// The SPEC 8 metrics.
    #[serde(flatten)]
    pub metrics: Metrics,
}

/// Writes `records` as a JSON array to `path`.
///
/// # Errors
/// [`ReportError::Io`] or [`ReportError::Json`].
pub fn write_metrics_json(path: &Path, records: &[RunRecord]) -> Result<(), ReportError> {
    let mut text = serde_json::to_string_pretty(records).map_err(|source| ReportError::Json {
        path: path.to_path_buf(),
        source,
    })?;
    text.push('\n');
    std::fs::write(path, text).map_err(|source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    })
}

fn scientific(v: f64) -> String {
    if v == 0.0 {
        "0".to_string()
    } else {
        format!("{v:.3e}")
    }
}

/// The table of `records` in Markdown, one row per run.
pub fn summary_markdown(records: &[RunRecord]) -> String {
    let mut out = String::from(
        "| scenario | variant | law | max_violation [m] | corrective_steps | switches | \
         total_variation_u [N] | rms_tracking [m] | step_time_median [us] | step_time_p99 [us] |\n\
         |---|---|---|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in records {
        let m = &r.metrics;
        out.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {:.1} | {:.4e} | {:.2} | {:.2} |\n",
            r.scenario,
            r.variant,
            r.law,
            scientific(m.max_violation),
            m.corrective_steps,
            m.switches,
            m.total_variation_u,
            m.rms_tracking,
            m.step_time_median_s * 1e6,
            m.step_time_p99_s * 1e6,
        ));
    }
    out
}

/// Writes [`summary_markdown`] with a title to `path`.
///
/// # Errors
/// [`ReportError::Io`].
pub fn write_summary(path: &Path, title: &str, records: &[RunRecord]) -> Result<(), ReportError> {
    let text = format!("# {title}\n\n{}", summary_markdown(records));
    std::fs::write(path, text).map_err(|source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Writes one run as CSV, one row per sample `t_k`: `t`, the state (`q1.. dq1..`),
/// the reference `y_des`, `u_no`, `u` (held over `[t_k, t_k + T_A]`), the active
/// set (constraint indices from 1, separated by `;`), the solution path, the case
/// of each constraint, `h_i(x(t_k))` and the largest `h_i` at the inter-sample
/// points of the interval that starts at `t_k`. The last row, `t_N`, has no
/// command.
///
/// # Errors
/// [`ReportError::Csv`].
pub fn write_run_csv(path: &Path, trace: &Trace) -> Result<(), ReportError> {
    let csv_error = |source| ReportError::Csv {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::create(path).map_err(|source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut writer = csv::Writer::from_writer(std::io::BufWriter::new(file));
    let (n, m, p, l) = (
        trace.state_dim,
        trace.input_dim,
        trace.output_dim,
        trace.constraints,
    );
    let mut header = vec!["t".to_string()];
    let half = n / 2;
    header.extend((1..=half).map(|i| format!("q{i}")));
    header.extend((1..=n - half).map(|i| format!("dq{i}")));
    header.extend((1..=p).map(|i| format!("y_des{i}")));
    header.extend((1..=m).map(|i| format!("u_no{i}")));
    header.extend((1..=m).map(|i| format!("u{i}")));
    header.push("active".into());
    header.push("solution".into());
    header.extend((1..=l).map(|i| format!("case{i}")));
    header.extend((1..=l).map(|i| format!("h{i}")));
    header.extend((1..=l).map(|i| format!("h{i}_inter_max")));
    writer.write_record(&header).map_err(csv_error)?;

    let mut row: Vec<String> = Vec::with_capacity(header.len());
    let samples = trace.samples();
    for k in 0..trace.time.len() {
        row.clear();
        row.push(trace.time[k].to_string());
        row.extend(trace.state[k * n..(k + 1) * n].iter().map(f64::to_string));
        row.extend(
            trace.reference[k * p..(k + 1) * p]
                .iter()
                .map(f64::to_string),
        );
        if k < samples {
            row.extend(trace.u_no[k * m..(k + 1) * m].iter().map(f64::to_string));
            row.extend(trace.u[k * m..(k + 1) * m].iter().map(f64::to_string));
            let active: Vec<String> = (0..l)
                .filter(|&i| trace.active[k * l + i])
                .map(|i| (i + 1).to_string())
                .collect();
            row.push(active.join(";"));
            row.push(trace.solution[k].label().to_string());
            row.extend(
                trace.cases[k * l..(k + 1) * l]
                    .iter()
                    .map(|c| c.label().to_string()),
            );
        } else {
            row.extend(std::iter::repeat_n(String::new(), 2 * m + 2 + l));
        }
        row.extend(
            trace.constraint_values[k * l..(k + 1) * l]
                .iter()
                .map(f64::to_string),
        );
        if k < samples {
            row.extend(
                trace.inter_sample_max[k * l..(k + 1) * l]
                    .iter()
                    .map(f64::to_string),
            );
        } else {
            row.extend(std::iter::repeat_n(String::new(), l));
        }
        writer.write_record(&row).map_err(csv_error)?;
    }
    let mut inner = writer.into_inner().map_err(|e| ReportError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    })?;
    inner.flush().map_err(|source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    })
}
