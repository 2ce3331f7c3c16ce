//! The outputs of `invctl sweep`: `sweep.csv` and `sweep.json` (one row per run:
//! the axes' values, the run's names, `error`, `run_time_s` and every field of
//! [`invariance_sim::Metrics`]), `sweep.md`, and figures of a metric against an
//! axis, one panel per variant and one line per law (and per value of the other
//! axes), as PNG and SVG.
//!
//! Metric columns come from serialising the metrics, not from a list here, so a
//! metric added to the struct appears in every output without a change.

use crate::figures::{law_colour, register_font, write_png_and_svg, FONT};
use crate::ReportError;
use invariance_sim::scenario::check::short as short_number;
use invariance_sim::sweep::SweepRow;
use invariance_sim::Metrics;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The key of the sampling interval, the x axis of the main figures.
pub const SAMPLING_INTERVAL: &str = "sampling_interval";

/// Columns of a row that are not metrics, after the axes' values.
pub const ROW_COLUMNS: [&str; 5] = ["scenario", "variant", "law", "error", "run_time_s"];

/// The fields of `metrics` in the struct's order, every number in its shortest
/// round-trip form, a per-constraint list as one cell with `;` between entries.
///
/// # Errors
/// [`ReportError::Json`] if the metrics cannot be serialised (`path` names the
/// file being written).
pub fn metric_fields(metrics: &Metrics, path: &Path) -> Result<Vec<(String, String)>, ReportError> {
    let value = serde_json::to_value(metrics).map_err(|error| ReportError::Json {
        path: path.to_path_buf(),
        error,
    })?;
    let serde_json::Value::Object(fields) = value else {
        return Ok(Vec::new());
    };
    // A per-constraint metric (a list) is one cell, its entries joined by `;`.
    let cell = |v: &serde_json::Value| match v {
        serde_json::Value::String(s) => s.clone(),
        serde_json::Value::Array(items) => items
            .iter()
            .map(|item| item.to_string())
            .collect::<Vec<_>>()
            .join(";"),
        other => other.to_string(),
    };
    Ok(fields.iter().map(|(k, v)| (k.clone(), cell(v))).collect())
}

/// The header and the cells of every row, as in `sweep.csv`.
///
/// # Errors
/// As [`metric_fields`].
pub fn sweep_table(
    rows: &[SweepRow],
    path: &Path,
) -> Result<(Vec<String>, Vec<Vec<String>>), ReportError> {
    let keys: Vec<String> = rows
        .first()
        .map(|r| r.values.iter().map(|(k, _)| k.clone()).collect())
        .unwrap_or_default();
    let names: Vec<String> = match rows.iter().find_map(|r| r.outcome.as_ref().ok()) {
        Some(m) => metric_fields(m, path)?
            .into_iter()
            .map(|(k, _)| k)
            .collect(),
        None => Vec::new(),
    };
    let mut header = keys.clone();
    header.extend(ROW_COLUMNS.iter().map(|s| s.to_string()));
    header.extend(names.iter().cloned());
    let mut cells = Vec::with_capacity(rows.len());
    for r in rows {
        let mut line: Vec<String> = r.values.iter().map(|(_, v)| format!("{v:?}")).collect();
        line.extend([
            r.scenario.clone(),
            r.variant.clone(),
            r.law.clone(),
            r.outcome.as_ref().err().cloned().unwrap_or_default(),
            format!("{:.6}", r.run_time_s),
        ]);
        match &r.outcome {
            Ok(m) => line.extend(metric_fields(m, path)?.into_iter().map(|(_, v)| v)),
            Err(_) => line.extend(names.iter().map(|_| String::new())),
        }
        cells.push(line);
    }
    Ok((header, cells))
}

/// Writes `rows` to `path` as CSV, one line per run.
///
/// # Errors
/// [`ReportError::Csv`].
pub fn write_sweep_csv(path: &Path, rows: &[SweepRow]) -> Result<(), ReportError> {
    let (header, cells) = sweep_table(rows, path)?;
    let csv_error = |error| ReportError::Csv {
        path: path.to_path_buf(),
        error,
    };
    let mut writer = csv::Writer::from_path(path).map_err(csv_error)?;
    writer.write_record(&header).map_err(csv_error)?;
    for line in &cells {
        writer.write_record(line).map_err(csv_error)?;
    }
    writer
        .flush()
        .map_err(|error| csv_error(csv::Error::from(error)))
}

/// Writes `rows` to `path` as a JSON array of flat objects.
///
/// # Errors
/// [`ReportError::Io`] or [`ReportError::Json`].
pub fn write_sweep_json(path: &Path, rows: &[SweepRow]) -> Result<(), ReportError> {
    let mut text = serde_json::to_string_pretty(rows).map_err(|error| ReportError::Json {
        path: path.to_path_buf(),
        error,
    })?;
    text.push('\n');
    std::fs::write(path, text).map_err(|error| ReportError::Io {
        path: path.to_path_buf(),
        error,
    })
}

fn short(cell: &str) -> String {
    match cell.parse::<f64>() {
        Ok(v) if cell.contains(['.', 'e', 'E']) && v != 0.0 => format!("{v:.4e}"),
        _ => cell.to_string(),
    }
}

/// The rows as a Markdown table (numbers to 5 significant digits), under `title`.
///
/// # Errors
/// As [`metric_fields`].
pub fn sweep_markdown(title: &str, rows: &[SweepRow]) -> Result<String, ReportError> {
    let (header, cells) = sweep_table(rows, Path::new("sweep.md"))?;
    let failed = rows.iter().filter(|r| r.outcome.is_err()).count();
    let mut out = format!(
        "# {title}\n\n{} runs, {failed} failed.\n\n| {} |\n|{}\n",
        rows.len(),
        header.join(" | "),
        "---|".repeat(header.len())
    );
    for line in &cells {
        let line: Vec<String> = line.iter().map(|c| short(c).replace('|', "/")).collect();
        out.push_str(&format!("| {} |\n", line.join(" | ")));
    }
    Ok(out)
}

/// Writes [`sweep_markdown`] to `path`.
///
/// # Errors
/// [`ReportError::Io`].
pub fn write_sweep_markdown(
    path: &Path,
    title: &str,
    rows: &[SweepRow],
) -> Result<(), ReportError> {
    let text = sweep_markdown(title, rows)?;
    std::fs::write(path, text).map_err(|error| ReportError::Io {
        path: path.to_path_buf(),
        error,
    })
}

/// What a figure puts on its x axis.
#[derive(Clone, Debug, PartialEq)]
pub enum XAxis {
    /// One axis of the sweep.
    Key(String),
    /// The product of two axes (e.g. `lambda T_A`).
    Product(String, String),
}

/// One figure: a metric against an axis, for some laws.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepFigure {
    /// File name without extension.
    pub stem: String,
    /// The metric (a field of the metrics).
    pub metric: String,
    /// The x axis.
    pub x: XAxis,
    /// The laws drawn (all when empty).
    pub laws: Vec<String>,
}

fn last_segment(key: &str) -> &str {
    key.rsplit('.').next().unwrap_or(key)
}

fn file_word(key: &str) -> String {
    key.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '-'
            }
        })
        .collect()
}

/// The figures of a sweep over `keys`: `max_violation`, `switches` and
/// `total_variation_u` against every axis with more than one value; with a
/// sampling-interval axis and a pole axis (`law.NAME.lambda`, or `law.*.lambda`
/// for `cbf_qp` and `smooth`), `max_violation` against `lambda T_A` for the laws
/// with that pole.
pub fn sweep_figures(rows: &[SweepRow]) -> Vec<SweepFigure> {
    let Some(first) = rows.first() else {
        return Vec::new();
    };
    let keys: Vec<&str> = first.values.iter().map(|(k, _)| k.as_str()).collect();
    let distinct = |key: &str| {
        let mut v: Vec<f64> = rows.iter().filter_map(|r| r.value(key)).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v.len()
    };
    let mut out = Vec::new();
    for key in keys.iter().filter(|k| distinct(k) > 1) {
        for (metric, word) in [
            ("max_violation", "violation"),
            ("switches", "switches"),
            ("total_variation_u", "total-variation"),
        ] {
            out.push(SweepFigure {
                stem: format!("{word}-vs-{}", file_word(key)),
                metric: metric.into(),
                x: XAxis::Key(key.to_string()),
                laws: Vec::new(),
            });
        }
    }
    if keys.contains(&SAMPLING_INTERVAL) {
        for key in keys.iter().filter(|k| last_segment(k) == "lambda") {
            let parts: Vec<&str> = key.split('.').collect();
            let laws = match parts.as_slice() {
                ["law", "*", "lambda"] => vec!["cbf_qp".to_string(), "smooth".to_string()],
                ["law", name, "lambda"] if !name.contains('[') => vec![name.to_string()],
                _ => Vec::new(),
            };
            out.push(SweepFigure {
                stem: "violation-vs-lambda-ta".into(),
                metric: "max_violation".into(),
                x: XAxis::Product(key.to_string(), SAMPLING_INTERVAL.into()),
                laws,
            });
        }
    }
    out
}

/// One line of a panel: its label, colour index and points.
struct Line {
    label: String,
    law: String,
    points: Vec<(f64, f64)>,
}

/// A plotted axis: log10 of |values| when they share a sign and span a decade.
#[derive(Clone, Copy)]
struct Scale {
    log: bool,
    negate: bool,
}

impl Scale {
    fn of(values: &[f64], decades: f64) -> Self {
        let negate = !values.is_empty() && values.iter().all(|&v| v < 0.0);
        let abs: Vec<f64> = values
            .iter()
            .map(|v| v.abs())
            .filter(|v| *v > 0.0)
            .collect();
        let (lo, hi) = abs
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
        let log = !abs.is_empty() && hi / lo >= 10f64.powf(decades);
        Self { log, negate }
    }

    fn map(&self, v: f64, floor: f64) -> f64 {
        let v = if self.negate { -v } else { v };
        if self.log {
            v.max(floor).log10()
        } else {
            v
        }
    }

    fn label(&self, v: f64) -> String {
        if self.log {
            // Ticks fall anywhere on the log10 axis: whole decades as 1eN, others
            // with their mantissa.
            if (v - v.round()).abs() < 1e-6 {
                format!("1e{:.0}", v.round())
                    .replace("1e-0", "1")
                    .replace("1e0", "1")
            } else {
                format!("{:.1e}", 10f64.powf(v))
            }
        } else {
            let a = v.abs();
            if a != 0.0 && !(1e-2..1e4).contains(&a) {
                format!("{v:.1e}")
            } else {
                format!("{v:.3}")
            }
        }
    }
}

fn x_of(row: &SweepRow, x: &XAxis) -> Option<f64> {
    match x {
        XAxis::Key(k) => row.value(k),
        XAxis::Product(a, b) => Some(row.value(a)? * row.value(b)?),
    }
}

fn x_desc(x: &XAxis) -> String {
    let name = |k: &str| match k {
        SAMPLING_INTERVAL => "T_A [s]".to_string(),
        other => other.to_string(),
    };
    match x {
        XAxis::Key(k) => name(k),
        XAxis::Product(a, b) => format!("{} * {}", last_segment(a), name(b).replace(" [s]", "")),
    }
}

fn metric_of(row: &SweepRow, metric: &str) -> Option<f64> {
    let m = row.outcome.as_ref().ok()?;
    serde_json::to_value(m).ok()?.get(metric)?.as_f64()
}

/// Draws `figure` of `rows` into `dir` (PNG and SVG) and returns the paths.
///
/// # Errors
/// [`ReportError::Plot`].
pub fn draw_sweep_figure(
    dir: &Path,
    figure: &SweepFigure,
    rows: &[SweepRow],
) -> Result<Vec<PathBuf>, ReportError> {
    register_font();
    let mut variants: Vec<&str> = Vec::new();
    for r in rows {
        if !variants.contains(&r.variant.as_str()) {
            variants.push(&r.variant);
        }
    }
    let selected: Vec<&SweepRow> = rows
        .iter()
        .filter(|r| figure.laws.is_empty() || figure.laws.contains(&r.law))
        .collect();
    let xs: Vec<f64> = selected.iter().filter_map(|r| x_of(r, &figure.x)).collect();
    let ys: Vec<f64> = selected
        .iter()
        .filter_map(|r| metric_of(r, &figure.metric))
        .filter(|v| v.is_finite())
        .collect();
    let x_scale = Scale::of(&xs, 1.0);
    let y_scale = if figure.metric == "max_violation" {
        Scale {
            log: true,
            negate: false,
        }
    } else {
        Scale::of(&ys, 2.0)
    };
    // Zeros on a log axis are drawn at a floor one decade below the smallest
    // positive value (and at most 1e-16 for violations, rounding level).
    let smallest = ys
        .iter()
        .copied()
        .filter(|v| *v > 0.0)
        .fold(f64::INFINITY, f64::min);
    let floor = if smallest.is_finite() {
        let f = 10f64.powf(smallest.log10().floor() - 1.0);
        if figure.metric == "max_violation" {
            f.min(1e-16)
        } else {
            f
        }
    } else {
        1e-16
    };
    let panels: Vec<(String, Vec<Line>)> = variants
        .iter()
        .map(|variant| {
            let mut lines: BTreeMap<(usize, String), Line> = BTreeMap::new();
            let mut law_order: Vec<&str> = Vec::new();
            for r in selected.iter().filter(|r| r.variant == *variant) {
                if !law_order.contains(&r.law.as_str()) {
                    law_order.push(&r.law);
                }
                let (Some(x), Some(y)) = (x_of(r, &figure.x), metric_of(r, &figure.metric)) else {
                    continue;
                };
                let others: Vec<String> = r
                    .values
                    .iter()
                    .filter(|(k, _)| match &figure.x {
                        XAxis::Key(key) => k != key,
                        XAxis::Product(..) => false,
                    })
                    .filter(|(k, _)| rows.iter().any(|q| q.value(k) != r.value(k)))
                    .map(|(k, v)| format!("{} = {}", last_segment(k), short_number(*v)))
                    .collect();
                let label = if others.is_empty() {
                    r.law.clone()
                } else {
                    format!("{} ({})", r.law, others.join(", "))
                };
                let index = law_order.iter().position(|l| *l == r.law).unwrap_or(0);
                lines
                    .entry((index, label.clone()))
                    .or_insert_with(|| Line {
                        label,
                        law: r.law.clone(),
                        points: Vec::new(),
                    })
                    .points
                    .push((x_scale.map(x, 0.0), y_scale.map(y, floor)));
            }
            let mut lines: Vec<Line> = lines.into_values().collect();
            for line in &mut lines {
                line.points.sort_by(|a, b| a.0.total_cmp(&b.0));
            }
            (variant.to_string(), lines)
        })
        .collect();
    let range = |values: Vec<f64>| {
        let (lo, hi) = values
            .iter()
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        if !lo.is_finite() {
            (0.0, 1.0)
        } else if hi - lo < 1e-12 {
            (lo - 0.5, hi + 0.5)
        } else {
            let pad = 0.05 * (hi - lo);
            (lo - pad, hi + pad)
        }
    };
    let all = |f: fn(&(f64, f64)) -> f64| {
        panels
            .iter()
            .flat_map(|(_, lines)| lines.iter().flat_map(|l| l.points.iter().map(f)))
            .collect::<Vec<f64>>()
    };
    let x_range = range(all(|p| p.0));
    let y_range = range(all(|p| p.1));
    let mut y_desc = figure.metric.clone();
    if y_scale.log && ys.contains(&0.0) {
        y_desc.push_str(&format!(" (0 drawn at {floor:.0e})"));
    }
    let mut x_label = x_desc(&figure.x);
    if x_scale.negate {
        x_label = format!("-{x_label}");
    }
    let title = format!("{} against {}", figure.metric, x_desc(&figure.x));
    let size = (520 * panels.len().max(1) as u32, 460);
    write_png_and_svg(
        &dir.join(&figure.stem),
        size,
        &|root| {
            draw_panels(
                root,
                &title,
                &panels,
                (x_range, y_range),
                (x_scale, y_scale),
                (&x_label, &y_desc),
            )
        },
        &|root| {
            draw_panels(
                root,
                &title,
                &panels,
                (x_range, y_range),
                (x_scale, y_scale),
                (&x_label, &y_desc),
            )
        },
    )
}

type Range = (f64, f64);

fn draw_panels<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    panels: &[(String, Vec<Line>)],
    (x_range, y_range): (Range, Range),
    (x_scale, y_scale): (Scale, Scale),
    (x_desc, y_desc): (&str, &str),
) -> Result<(), String> {
    let e = |err: DrawingAreaErrorKind<DB::ErrorType>| err.to_string();
    let areas = area.split_evenly((1, panels.len().max(1)));
    for ((variant, lines), panel) in panels.iter().zip(areas.iter()) {
        let mut chart = ChartBuilder::on(panel)
            .caption(format!("{variant}: {title}"), (FONT, 17))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc(y_desc)
            .x_labels(if x_scale.log { 4 } else { 6 })
            .y_labels(if y_scale.log { 8 } else { 6 })
            .x_label_formatter(&|v| x_scale.label(*v))
            .y_label_formatter(&|v| y_scale.label(*v))
            .label_style((FONT, 14))
            .axis_desc_style((FONT, 15))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(e)?;
        for (index, line) in lines.iter().enumerate() {
            let colour = law_colour(&line.law, index);
            // Lines of one law with other values of the other axes: lighter.
            let shade = lines[..index].iter().filter(|l| l.law == line.law).count();
            let style = colour.mix(1.0 / (1.0 + shade as f64)).stroke_width(2);
            chart
                .draw_series(LineSeries::new(line.points.iter().copied(), style))
                .map_err(e)?
                .label(line.label.clone())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style));
            chart
                .draw_series(
                    line.points.iter().map(|&p| {
                        Circle::new(p, 3, colour.mix(1.0 / (1.0 + shade as f64)).filled())
                    }),
                )
                .map_err(e)?;
        }
        chart
            .configure_series_labels()
            .position(legend_position(lines, x_range, y_range))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 13))
            .draw()
            .map_err(e)?;
    }
    Ok(())
}

/// The corner or side of a panel that the fewest points of its lines (and of
/// the segments between them) fall into, for the legend.
fn legend_position(lines: &[Line], x: Range, y: Range) -> SeriesLabelPosition {
    use SeriesLabelPosition::*;
    let mut samples = Vec::new();
    for line in lines {
        for w in line.points.windows(2) {
            for j in 0..=20 {
                let s = j as f64 / 20.0;
                samples.push((
                    w[0].0 + s * (w[1].0 - w[0].0),
                    w[0].1 + s * (w[1].1 - w[0].1),
                ));
            }
        }
        samples.extend(line.points.iter().copied());
    }
    let unit = |(a, b): (f64, f64)| ((a - x.0) / (x.1 - x.0), (b - y.0) / (y.1 - y.0));
    let candidates = [
        (UpperLeft, (0.0, 0.4), (0.6, 1.0)),
        (UpperRight, (0.6, 1.0), (0.6, 1.0)),
        (LowerRight, (0.6, 1.0), (0.0, 0.4)),
        (LowerLeft, (0.0, 0.4), (0.0, 0.4)),
        (MiddleRight, (0.6, 1.0), (0.3, 0.7)),
        (MiddleLeft, (0.0, 0.4), (0.3, 0.7)),
    ];
    let count = |(xs, ys): ((f64, f64), (f64, f64))| {
        samples
            .iter()
            .map(|&p| unit(p))
            .filter(|&(a, b)| a >= xs.0 && a <= xs.1 && b >= ys.0 && b <= ys.1)
            .count()
    };
    candidates
        .into_iter()
        .min_by_key(|(_, xs, ys)| count((*xs, *ys)))
        .map_or(UpperLeft, |(p, _, _)| p)
}

/// Draws every figure of [`sweep_figures`] into `dir`.
///
/// # Errors
/// [`ReportError::Plot`].
pub fn draw_sweep_figures(dir: &Path, rows: &[SweepRow]) -> Result<Vec<PathBuf>, ReportError> {
    let mut written = Vec::new();
    for figure in sweep_figures(rows) {
        written.extend(draw_sweep_figure(dir, &figure, rows)?);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(t_a: f64, law: &str, violation: f64) -> SweepRow {
        SweepRow {
            values: vec![
                ("sampling_interval".into(), t_a),
                ("law.*.lambda".into(), 20.0),
            ],
            scenario: "s".into(),
            variant: "h1".into(),
            law: law.into(),
            run_time_s: 0.5,
            outcome: Ok(Metrics {
                max_violation: violation,
                ..some_metrics()
            }),
        }
    }

    /// The metrics of a one-sample run (so that the test needs no list of fields).
    fn some_metrics() -> Metrics {
        let text = r#"
            name = "wall"
            sampling_interval = 0.001
            end_time = 0.002
            gamma = -18.0
            initial_state = [0.6, 0.0]
            [plant]
            kind = "cartesian_robot"
            mass = [15.0]
            [nominal]
            kind = "impedance"
            stiffness = [600.0]
            damping = [80.0]
            [reference]
            kind = "constant"
            position = [0.8]
            [[constraint]]
            kind = "plane"
            normal = [1.0]
            offset = -0.70
            [[variant]]
            name = "base"
            [[law]]
            kind = "novel"
        "#;
        let scenario = invariance_sim::Scenario::from_toml(text, "wall.toml").unwrap();
        let variant = &scenario.variants()[0];
        let trace = scenario
            .run(variant, &scenario.laws()[0], &mut |_| {})
            .unwrap();
        trace.metrics()
    }

    #[test]
    fn the_table_has_the_axes_the_names_and_every_metric_in_struct_order() {
        let mut rows = vec![row(1e-3, "novel", 0.0), row(2e-3, "standard", 6.3e-5)];
        rows[1].outcome = Err("it broke".into());
        let (header, cells) = sweep_table(&rows, Path::new("x.csv")).unwrap();
        assert_eq!(
            &header[..9],
            &[
                "sampling_interval",
                "law.*.lambda",
                "scenario",
                "variant",
                "law",
                "error",
                "run_time_s",
                "max_violation",
                "corrective_steps"
            ]
        );
        let metrics = serde_json::to_value(rows[0].outcome.as_ref().unwrap()).unwrap();
        assert_eq!(header.len(), 7 + metrics.as_object().unwrap().len());
        assert_eq!(cells[0][0], "0.001");
        assert_eq!(cells[0][7], "0.0");
        assert_eq!(cells[1][5], "it broke");
        assert!(cells[1][7..].iter().all(String::is_empty));
    }

    #[test]
    fn figures_follow_the_axes_and_the_pole_figure_takes_the_laws_with_a_pole() {
        let rows = vec![
            row(1e-3, "novel", 0.0),
            row(2e-3, "novel", 0.0),
            row(1e-3, "cbf_qp", 1e-6),
            row(2e-3, "cbf_qp", 3e-6),
        ];
        let figures = sweep_figures(&rows);
        let stems: Vec<&str> = figures.iter().map(|f| f.stem.as_str()).collect();
        assert_eq!(
            stems,
            [
                "violation-vs-sampling_interval",
                "switches-vs-sampling_interval",
                "total-variation-vs-sampling_interval",
                "violation-vs-lambda-ta"
            ]
        );
        assert_eq!(figures[3].laws, ["cbf_qp", "smooth"]);
        let dir = std::env::temp_dir().join(format!("sweep-figures-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let written = draw_sweep_figures(&dir, &rows).unwrap();
        assert_eq!(written.len(), 8);
        assert!(written
            .iter()
            .all(|p| std::fs::metadata(p).unwrap().len() > 1000));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn log_scales_take_the_magnitude_of_negative_values() {
        let s = Scale::of(&[-5.0, -72.0], 1.0);
        assert!(s.log && s.negate);
        assert!((s.map(-100.0, 0.0) - 2.0).abs() < 1e-15);
        assert!(!Scale::of(&[1.0, 5.0], 1.0).log);
    }
}
