//! `metrics.json`, `summary.md` and the per-run CSV files.

use crate::ReportError;
use invariance_sim::arm::ArmMetrics;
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
    /// A robot arm's torques and worst violation per constraint kind.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub arm: Option<ArmMetrics>,
}

/// Writes `records` as a JSON array to `path`.
///
/// # Errors
/// [`ReportError::Io`] or [`ReportError::Json`].
pub fn write_metrics_json(path: &Path, records: &[RunRecord]) -> Result<(), ReportError> {
    let mut text = serde_json::to_string_pretty(records).map_err(|error| ReportError::Json {
        path: path.to_path_buf(),
        error,
    })?;
    text.push('\n');
    std::fs::write(path, text).map_err(|error| ReportError::Io {
        path: path.to_path_buf(),
        error,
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
    let unit = command_unit(records);
    let mut out = format!(
        "| scenario | variant | law | max_violation | corrective_steps | switches | \
         total_variation_u [{unit}] | max_command_jump [{unit}] | rms_tracking [m] | \
         step_time_median [us] | step_time_p99 [us] | saturated_steps |\n\
         |---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in records {
        let m = &r.metrics;
        out.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {:.1} | {:.1} | {:.4e} | {:.2} | {:.2} | {} |\n",
            r.scenario,
            r.variant,
            r.law,
            scientific(m.max_violation),
            m.corrective_steps,
            m.switches,
            m.total_variation_u,
            m.max_command_jump,
            m.rms_tracking,
            m.step_time_median_s * 1e6,
            m.step_time_p99_s * 1e6,
            m.saturated_steps,
        ));
    }
    out.push_str(&arm_markdown(records));
    out.push_str(&model_error_markdown(records));
    out
}

/// When some run's plant is not the filter's model, declares a bound, or had a
/// claim the plant broke (SPEC 14): per run, the largest model error, its ratio to the
/// declared bound, the samples without the guarantee and those whose claim the
/// plant broke.
fn model_error_markdown(records: &[RunRecord]) -> String {
    let shown = records.iter().any(|r| {
        let m = &r.metrics;
        m.max_model_error > 0.0
            || m.max_model_error_over_bound.is_some()
            || m.false_guarantee_steps > 0
    });
    if !shown {
        return String::new();
    }
    let mut out = String::from(
        "\n| variant | law | max_model_error | max_model_error / eps | guarantee_lost_steps | \
         false_guarantee_steps |\n|---|---|---:|---:|---:|---:|\n",
    );
    for r in records {
        let m = &r.metrics;
        let ratio = m
            .max_model_error_over_bound
            .map_or_else(|| "-".to_string(), |v| format!("{v:.3}"));
        out.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            r.variant,
            r.law,
            scientific(m.max_model_error),
            ratio,
            m.guarantee_lost_steps,
            m.false_guarantee_steps,
        ));
    }
    out
}

/// The unit of the command: forces on the Cartesian plants, joint torques on a
/// robot arm (the records that carry arm metrics).
fn command_unit(records: &[RunRecord]) -> &'static str {
    match (
        records.iter().any(|r| r.arm.is_some()),
        records.iter().all(|r| r.arm.is_some()),
    ) {
        (true, true) => "N m",
        (true, false) => "N or N m",
        _ => "N",
    }
}

/// The arm metrics of the records that have them, one row per run: the largest
/// `|tau_j| / effort_j` and the worst violation of each constraint kind.
fn arm_markdown(records: &[RunRecord]) -> String {
    let arms: Vec<(&RunRecord, &ArmMetrics)> = records
        .iter()
        .filter_map(|r| r.arm.as_ref().map(|a| (r, a)))
        .collect();
    let Some((_, first)) = arms.first() else {
        return String::new();
    };
    let kinds: Vec<&String> = first.max_violation_by_kind.keys().collect();
    let mut out =
        String::from("\n| variant | law | max abs(tau_j) / effort_j | max abs(tau_j) [N m] |");
    for kind in &kinds {
        out.push_str(&format!(" {kind} |"));
    }
    out.push_str("\n|---|---|---:|---|");
    out.push_str(&"---:|".repeat(kinds.len()));
    out.push('\n');
    for (r, a) in arms {
        let torques: Vec<String> = a.max_torque.iter().map(|t| format!("{t:.1}")).collect();
        out.push_str(&format!(
            "| {} | {} | {:.2} | {} |",
            r.variant,
            r.law,
            a.max_torque_ratio,
            torques.join(", ")
        ));
        for kind in &kinds {
            let v = a.max_violation_by_kind.get(*kind).copied().unwrap_or(0.0);
            out.push_str(&format!(" {} |", scientific(v)));
        }
        out.push('\n');
    }
    out
}

/// Writes [`summary_markdown`] with a title to `path`.
///
/// # Errors
/// [`ReportError::Io`].
pub fn write_summary(path: &Path, title: &str, records: &[RunRecord]) -> Result<(), ReportError> {
    let text = format!("# {title}\n\n{}", summary_markdown(records));
    std::fs::write(path, text).map_err(|error| ReportError::Io {
        path: path.to_path_buf(),
        error,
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
    let csv_error = |error| ReportError::Csv {
        path: path.to_path_buf(),
        error,
    };
    let file = std::fs::File::create(path).map_err(|error| ReportError::Io {
        path: path.to_path_buf(),
        error,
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
    // With the true plant's model (SPEC 14): the guarantee the report claimed,
    // the model error of every constraint and the bound the filter declared.
    let model_error = trace.model_error.len() == trace.samples() * l
        && trace.model_error_bound.len() == trace.samples() * l
        && trace.guarantee_claimed.len() == trace.samples()
        && !trace.model_error.is_empty();
    if model_error {
        header.push("guarantee".into());
        header.extend((1..=l).map(|i| format!("model_error{i}")));
        header.extend((1..=l).map(|i| format!("eps{i}")));
    }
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
        if model_error {
            if k < samples {
                row.push(u8::from(trace.guarantee_claimed[k]).to_string());
                row.extend(
                    trace.model_error[k * l..(k + 1) * l]
                        .iter()
                        .map(f64::to_string),
                );
                row.extend(
                    trace.model_error_bound[k * l..(k + 1) * l]
                        .iter()
                        .map(f64::to_string),
                );
            } else {
                row.extend(std::iter::repeat_n(String::new(), 1 + 2 * l));
            }
        }
        writer.write_record(&row).map_err(csv_error)?;
    }
    let mut inner = writer.into_inner().map_err(|e| ReportError::Io {
        path: path.to_path_buf(),
        error: std::io::Error::other(e.to_string()),
    })?;
    inner.flush().map_err(|error| ReportError::Io {
        path: path.to_path_buf(),
        error,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use invariance_control::{Case, CommandSource};

    fn record(law: &str, max_violation: f64) -> RunRecord {
        RunRecord {
            arm: None,
            scenario: "s".into(),
            variant: "v".into(),
            law: law.into(),
            metrics: Metrics {
                max_violation,
                corrective_steps: 3,
                switches: 2,
                total_variation_u: 12.25,
                max_command_jump: 4.5,
                rms_tracking: 1.5e-3,
                step_time_median_s: 2.5e-7,
                step_time_p99_s: 1e-6,
                step_time_p999_s: 3e-6,
                step_time_max_s: 3e-6,
                saturated_steps: 1,
                outside_invariant_set_steps: vec![0],
                max_model_error: 0.0,
                max_model_error_over_bound: None,
                guarantee_lost_steps: 0,
                false_guarantee_steps: 0,
            },
        }
    }

    #[test]
    fn summary_has_one_row_per_run_in_order() {
        let text = summary_markdown(&[record("standard", 6.3e-5), record("novel", 0.0)]);
        let rows: Vec<&str> = text.lines().collect();
        assert_eq!(rows.len(), 4);
        assert_eq!(
            rows[2],
            "| s | v | standard | 6.300e-5 | 3 | 2 | 12.2 | 4.5 | 1.5000e-3 | 0.25 | 1.00 | 1 |"
        );
        assert!(rows[3].starts_with("| s | v | novel | 0 | 3 |"));
        assert!(rows[0].contains("| total_variation_u [N] | max_command_jump [N] |"));
    }

    #[test]
    fn the_model_error_table_appears_only_with_a_model_error() {
        let plain = summary_markdown(&[record("novel", 0.0)]);
        assert!(!plain.contains("max_model_error"));
        let mut robust = record("novel-robust", 0.0);
        robust.metrics.max_model_error = 0.25;
        robust.metrics.max_model_error_over_bound = Some(0.5);
        robust.metrics.guarantee_lost_steps = 4;
        let text = summary_markdown(&[record("novel", 0.0), robust]);
        let rows: Vec<&str> = text.lines().collect();
        assert_eq!(rows[rows.len() - 2], "| v | novel | 0 | - | 0 | 0 |");
        assert_eq!(
            rows[rows.len() - 1],
            "| v | novel-robust | 2.500e-1 | 0.500 | 4 | 0 |"
        );
    }

    #[test]
    fn an_arms_commands_are_torques_in_the_header() {
        let mut arm = record("novel", 0.0);
        arm.arm = Some(ArmMetrics {
            max_torque: vec![3.0],
            effort_limit: vec![12.0],
            max_torque_ratio: 0.25,
            max_violation_by_kind: [("plane".to_string(), 0.0)].into_iter().collect(),
        });
        let text = summary_markdown(std::slice::from_ref(&arm));
        assert!(text.contains("| total_variation_u [N m] | max_command_jump [N m] |"));
        assert!(text.contains("| v | novel | 0.25 | 3.0 | 0 |"), "{text}");
        let mixed = summary_markdown(&[arm, record("novel", 0.0)]);
        assert!(mixed.contains("total_variation_u [N or N m]"));
    }

    #[test]
    fn metrics_json_objects_carry_the_flattened_metrics() {
        let value = serde_json::to_value([record("novel", 0.0)]).unwrap();
        assert_eq!(value[0]["law"], "novel");
        assert_eq!(value[0]["switches"], 2);
        assert_eq!(value[0]["step_time_p99_s"], 1e-6);
        assert_eq!(value[0]["saturated_steps"], 1);
    }

    #[test]
    fn csv_has_a_row_per_sample_and_an_empty_command_in_the_last() {
        // One axis, two constraints, two samples.
        let trace = Trace {
            state_dim: 2,
            input_dim: 1,
            output_dim: 1,
            constraints: 2,
            time: vec![0.0, 0.5, 1.0],
            state: vec![0.0, 1.0, 0.5, 1.0, 1.0, 1.0],
            output: vec![0.0, 0.5, 1.0],
            reference: vec![0.0, 0.5, 1.0],
            u_no: vec![1.0, 2.0],
            u: vec![1.0, -3.0],
            active: vec![false, false, false, true],
            cases: vec![Case::None, Case::None, Case::None, Case::Case2b],
            solution: vec![CommandSource::PassThrough, CommandSource::PseudoInverse],
            saturated: vec![false, false],
            constraint_values: vec![-1.0, -2.0, -0.5, -1.5, 0.0, -1.0],
            inter_sample_max: vec![-0.6, -1.6, 0.1, -1.1],
            step_time: vec![1e-7, 2e-7],
            outside_invariant_set: vec![false; 4],
            guarantee_claimed: vec![true, true],
            model_error: Vec::new(),
            model_error_bound: Vec::new(),
        };
        let path = std::env::temp_dir().join(format!("report-{}.csv", std::process::id()));
        write_run_csv(&path, &trace).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let _ = std::fs::remove_file(&path);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines[0],
            "t,q1,dq1,y_des1,u_no1,u1,active,solution,case1,case2,h1,h2,h1_inter_max,h2_inter_max"
        );
        assert_eq!(
            lines[2],
            "0.5,0.5,1,0.5,2,-3,2,pinv,none,2b,-0.5,-1.5,0.1,-1.1"
        );
        assert_eq!(lines[3], "1,1,1,1,,,,,,,0,-1,,");
    }
}
