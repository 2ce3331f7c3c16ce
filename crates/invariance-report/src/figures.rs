//! The figures of the paper's Fig. 3, as PNG and SVG, for every variant:
//!
//! * `VARIANT-trajectory`: the whole `x1`-`x2` trajectory of every law with the
//!   reference and the boundaries (Fig. 3 a-c);
//! * `VARIANT-corner`: a zoom on the upper right corner of the admissible set,
//!   where the tilted plane meets its neighbour (Fig. 3 d-f);
//! * `VARIANT-force`: the control force `u1`, `u2` of every filter over the
//!   window where the standard law switches most often (its chattering);
//! * `VARIANT-braking`: where a run of the smooth-braking law is present, `u1` and
//!   `u2` of the novel law, the CBF-QP and the smooth law around the novel law's
//!   largest command jump (its one-step braking);
//!
//! and `fig3` with all variants, trajectories above and corners below, as in the
//! paper. Text is drawn with the DejaVu Sans font embedded in the binary (the
//! `dejavu` crate through plotters' `ab_glyph` backend), so PNGs render on a
//! machine without system fonts.

use crate::ReportError;
use invariance_sim::{Constraint, Outline, Trace};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// What a figure needs from one run: light enough to keep for every run.
#[derive(Clone, Debug)]
pub struct FigureRun {
    /// Law name.
    pub law: String,
    /// Sample times.
    pub time: Vec<f64>,
    /// `(x1, x2)` at every sample.
    pub position: Vec<(f64, f64)>,
    /// `(y_des1, y_des2)` at every sample.
    pub reference: Vec<(f64, f64)>,
    /// Command `u_k` (all inputs, row after row).
    pub u: Vec<f64>,
    /// Input dimension.
    pub input_dim: usize,
    /// Corrective flag of every sample (SPEC 8).
    pub corrective: Vec<bool>,
    /// What the command is, for the force figures' axes and titles.
    pub command: Command,
}

/// What a run's command is: forces on the Cartesian plants, a robot arm's joint
/// torques.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Command {
    /// Forces `u_j` in N.
    #[default]
    Force,
    /// Joint torques `tau_j` in N m.
    JointTorque,
}

impl Command {
    /// `(name, symbol, unit)`: "control force", "u", "N" or "joint torque",
    /// "tau", "N m".
    pub fn labels(self) -> (&'static str, &'static str, &'static str) {
        match self {
            Command::Force => ("control force", "u", "N"),
            Command::JointTorque => ("joint torque", "tau", "N m"),
        }
    }
}

impl FigureRun {
    /// The command is a robot arm's joint torques: `tau_j [N m]` on the axes.
    pub fn with_joint_torques(mut self) -> Self {
        self.command = Command::JointTorque;
        self
    }

    /// Extracts the plotted series of `trace`, run with `law`.
    pub fn from_trace(law: &str, trace: &Trace) -> Self {
        let p = trace.output_dim;
        let pair = |v: &[f64], stride: usize, k: usize| {
            (
                v[k * stride],
                if stride > 1 { v[k * stride + 1] } else { 0.0 },
            )
        };
        Self {
            law: law.to_string(),
            time: trace.time.clone(),
            position: (0..trace.time.len())
                .map(|k| pair(&trace.output, p, k))
                .collect(),
            reference: (0..trace.time.len())
                .map(|k| pair(&trace.reference, p, k))
                .collect(),
            u: trace.u.clone(),
            input_dim: trace.input_dim,
            corrective: trace.corrective_flags(),
            command: Command::Force,
        }
    }
}

pub(crate) const FONT: &str = "sans-serif";

pub(crate) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType font shipped by the `dejavu` crate; should
        // registration fail anyway, text falls back to nothing rather than panics.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
    });
}

/// The colour of each law kind of scenario files ([`LawSpec::KINDS`]).
fn known_law_colour(law: &str) -> Option<RGBColor> {
    Some(match law {
        "nominal" => RGBColor(150, 150, 150),
        "standard" => RGBColor(214, 39, 40),
        "euler" => RGBColor(255, 127, 14),
        "novel" => RGBColor(31, 119, 180),
        "cbf_qp" => RGBColor(148, 103, 189),
        "smooth" => RGBColor(44, 160, 44),
        _ => return None,
    })
}

/// Colour of a law's curves; unknown laws cycle through a palette.
pub(crate) fn law_colour(law: &str, index: usize) -> RGBColor {
    known_law_colour(law).unwrap_or_else(|| {
        let (r, g, b) = Palette99::pick(index).to_rgba().rgb();
        RGBColor(r, g, b)
    })
}

/// A rectangle of the `x1`-`x2` plane.
#[derive(Clone, Copy, Debug)]
struct Window {
    x: (f64, f64),
    y: (f64, f64),
}

impl Window {
    fn contains(&self, (x, y): (f64, f64)) -> bool {
        x >= self.x.0 && x <= self.x.1 && y >= self.y.0 && y <= self.y.1
    }

    fn grown(&self, factor: f64) -> Self {
        let dx = (self.x.1 - self.x.0) * factor;
        let dy = (self.y.1 - self.y.0) * factor;
        Self {
            x: (self.x.0 - dx, self.x.1 + dx),
            y: (self.y.0 - dy, self.y.1 + dy),
        }
    }

    /// The segment of the line `a x + b y + c = 0` inside the window, if any.
    fn clip_line(&self, a: f64, b: f64, c: f64) -> Option<[(f64, f64); 2]> {
        let mut points = Vec::with_capacity(4);
        if b.abs() > 1e-12 {
            for x in [self.x.0, self.x.1] {
                let y = -(a * x + c) / b;
                if y >= self.y.0 - 1e-12 && y <= self.y.1 + 1e-12 {
                    points.push((x, y));
                }
            }
        }
        if a.abs() > 1e-12 {
            for y in [self.y.0, self.y.1] {
                let x = -(b * y + c) / a;
                if x >= self.x.0 - 1e-12 && x <= self.x.1 + 1e-12 {
                    points.push((x, y));
                }
            }
        }
        let first = *points.first()?;
        let last = points
            .iter()
            .copied()
            .max_by(|p, q| dist(*p, first).total_cmp(&dist(*q, first)))?;
        (dist(first, last) > 0.0).then_some([first, last])
    }
}

fn dist(a: (f64, f64), b: (f64, f64)) -> f64 {
    ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt()
}

/// The planes that are lines of the `x1`-`x2` plane: `(n1, n2, offset)`. A plane
/// that moves or turns (SPEC 11) is drawn at each of its knots, the instants where
/// its motion changes (at rest, farthest in, back), each distinct position once.
fn plane_lines(constraints: &[Constraint]) -> Vec<(f64, f64, f64)> {
    let mut lines = Vec::new();
    for constraint in constraints {
        for t in constraint.motion_instants() {
            if let Some(Outline::Line { a, b, c }) = constraint.outline_at(t) {
                if !lines.contains(&(a, b, c)) {
                    lines.push((a, b, c));
                }
            }
        }
    }
    lines
}

/// A circle of a panel: centre `(c1, c2)`, radius, and for a sphere that moves
/// the instant it is drawn at.
type BoundaryCircle = (f64, f64, f64, Option<f64>);

/// Instants between the first and the last knot at which a moving circle is drawn,
/// besides the knots: enough to see its path, few enough to see the trajectories.
const MOVING_CIRCLE_INSTANTS: usize = 7;

/// The instants at which a moving circle is drawn: the `knots` of its motions
/// and [`MOVING_CIRCLE_INSTANTS`] instants evenly between the first and the last,
/// in increasing order.
pub(crate) fn moving_circle_instants(mut knots: Vec<f64>) -> Vec<f64> {
    knots.sort_by(f64::total_cmp);
    knots.dedup();
    if let (Some(&first), Some(&last)) = (knots.first(), knots.last()) {
        let between = MOVING_CIRCLE_INSTANTS + 1;
        knots.extend((1..between).map(|k| first + (last - first) * k as f64 / between as f64));
        knots.sort_by(f64::total_cmp);
    }
    knots
}

/// The balls and obstacles cut by the `x1`-`x2` plane through their centres. A
/// sphere that moves (SPEC 11) is drawn at its knots and at
/// [`MOVING_CIRCLE_INSTANTS`] instants evenly between the first and the last, each
/// distinct position once, with its time.
fn boundary_circles(constraints: &[Constraint]) -> Vec<BoundaryCircle> {
    let mut circles = Vec::new();
    for constraint in constraints {
        let moves = constraint.shape.moves();
        let instants = if moves {
            moving_circle_instants(constraint.motion_instants())
        } else {
            vec![0.0]
        };
        let mut drawn: Vec<(f64, f64)> = Vec::new();
        for t in instants {
            if let Some(Outline::Circle { centre, radius }) = constraint.outline_at(t) {
                if !drawn.contains(&centre) {
                    drawn.push(centre);
                    circles.push((centre.0, centre.1, radius, moves.then_some(t)));
                }
            }
        }
    }
    circles
}

/// The upper right corner of the admissible polygon: the feasible intersection of
/// two boundary lines with the largest `x1 + x2`.
fn upper_right_corner(lines: &[(f64, f64, f64)]) -> Option<(f64, f64)> {
    let mut best: Option<(f64, f64)> = None;
    for (i, &(a1, b1, c1)) in lines.iter().enumerate() {
        for &(a2, b2, c2) in &lines[i + 1..] {
            let det = a1 * b2 - a2 * b1;
            if det.abs() < 1e-12 {
                continue;
            }
            let x = (-c1 * b2 + c2 * b1) / det;
            let y = (-a1 * c2 + a2 * c1) / det;
            let feasible = lines.iter().all(|&(a, b, c)| a * x + b * y + c <= 1e-9);
            if feasible && best.is_none_or(|(bx, by)| x + y > bx + by) {
                best = Some((x, y));
            }
        }
    }
    best
}

/// Splits `points` into runs of consecutive points inside `window`, thinned so
/// that consecutive kept points are at least `spacing` apart.
fn visible_segments(points: &[(f64, f64)], window: Window, spacing: f64) -> Vec<Vec<(f64, f64)>> {
    let mut segments = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    for (k, &p) in points.iter().enumerate() {
        if window.contains(p) {
            let last = current.last().copied();
            let is_last = k + 1 == points.len() || !window.contains(points[k + 1]);
            if last.is_none_or(|q| dist(p, q) >= spacing) || is_last {
                current.push(p);
            }
        } else if !current.is_empty() {
            segments.push(std::mem::take(&mut current));
        }
    }
    if !current.is_empty() {
        segments.push(current);
    }
    segments
}

pub(crate) fn plot_error(path: &Path) -> impl Fn(String) -> ReportError + '_ {
    move |message| ReportError::Plot {
        path: path.to_path_buf(),
        message,
    }
}

/// A figure's drawing on a PNG area.
pub(crate) type PngDraw<'a> =
    &'a dyn Fn(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), String>;
/// The same drawing on an SVG area.
pub(crate) type SvgDraw<'a> = &'a dyn Fn(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), String>;

/// Writes `stem.png` and `stem.svg` of `size`, each filled white and drawn by
/// `png` and `svg` (the same drawing, once per backend). The extensions are
/// appended, so a stem with a dot (a variant named `v1.5`) keeps its name.
pub(crate) fn write_png_and_svg(
    stem: &Path,
    size: (u32, u32),
    png: PngDraw<'_>,
    svg: SvgDraw<'_>,
) -> Result<Vec<PathBuf>, ReportError> {
    let with = |extension: &str| {
        let mut path = stem.as_os_str().to_owned();
        path.push(extension);
        PathBuf::from(path)
    };
    let (png_path, svg_path) = (with(".png"), with(".svg"));
    {
        let root = BitMapBackend::new(&png_path, size).into_drawing_area();
        root.fill(&WHITE)
            .map_err(|e| e.to_string())
            .and_then(|_| png(&root))
            .and_then(|_| root.present().map_err(|e| e.to_string()))
            .map_err(plot_error(&png_path))?;
    }
    {
        let root = SVGBackend::new(&svg_path, size).into_drawing_area();
        root.fill(&WHITE)
            .map_err(|e| e.to_string())
            .and_then(|_| svg(&root))
            .and_then(|_| root.present().map_err(|e| e.to_string()))
            .map_err(plot_error(&svg_path))?;
    }
    Ok(vec![png_path, svg_path])
}

/// Boundary lines `(n1, n2, offset)` and circles of a panel.
type Boundaries<'a> = (&'a [(f64, f64, f64)], &'a [BoundaryCircle]);

/// Draws an `x1`-`x2` panel: boundaries, reference (dashed) and every run.
fn xy_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    (lines, circles): Boundaries<'_>,
    runs: &[FigureRun],
    window: Window,
    legend: Option<SeriesLabelPosition>,
) -> Result<(), String> {
    let e = |err: DrawingAreaErrorKind<DB::ErrorType>| err.to_string();
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(window.x.0..window.x.1, window.y.0..window.y.1)
        .map_err(e)?;
    let span = (window.x.1 - window.x.0).max(window.y.1 - window.y.0);
    let decimals = (-(span / 5.0).log10()).ceil().max(0.0) as usize + 1;
    chart
        .configure_mesh()
        .x_desc("x1 [m]")
        .y_desc("x2 [m]")
        .x_labels(6)
        .y_labels(6)
        .x_label_formatter(&|v| format!("{v:.decimals$}"))
        .y_label_formatter(&|v| format!("{v:.decimals$}"))
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(e)?;
    let mut labelled = false;
    for &(a, b, c) in lines {
        if let Some(segment) = window.clip_line(a, b, c) {
            let series = chart
                .draw_series(LineSeries::new(segment, BLACK.stroke_width(2)))
                .map_err(e)?;
            if !labelled {
                labelled = true;
                series.label("boundaries").legend(|(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], BLACK.stroke_width(2))
                });
            }
        }
    }
    let spacing = span / 3000.0;
    let mut moving_labelled = false;
    for &(cx, cy, r, at) in circles {
        let points: Vec<(f64, f64)> = (0..=720)
            .map(|k| {
                let th = k as f64 * std::f64::consts::PI / 360.0;
                (cx + r * th.cos(), cy + r * th.sin())
            })
            .collect();
        // A moving circle (SPEC 11) in grey at each instant, its time above it.
        let style = match at {
            Some(_) => RGBColor(110, 110, 110).stroke_width(1),
            None => BLACK.stroke_width(2),
        };
        for segment in visible_segments(&points, window.grown(0.01), 0.0) {
            let series = chart
                .draw_series(LineSeries::new(segment, style))
                .map_err(e)?;
            if at.is_some() && !moving_labelled {
                moving_labelled = true;
                series
                    .label("moving boundary")
                    .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style));
            } else if at.is_none() && !labelled {
                labelled = true;
                series.label("boundaries").legend(|(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], BLACK.stroke_width(2))
                });
            }
        }
        if let Some(t) = at {
            if window.contains((cx, cy + r)) {
                chart
                    .draw_series(std::iter::once(Text::new(
                        format!("{t:.1} s"),
                        (cx, cy + r),
                        (FONT, 13).into_font().color(&RGBColor(80, 80, 80)),
                    )))
                    .map_err(e)?;
            }
        }
    }
    for (index, run) in runs.iter().enumerate() {
        let colour = law_colour(&run.law, index);
        // The unfiltered run leaves the admissible set: a thin line keeps it from
        // hiding the others.
        let width = if run.law == "nominal" { 1 } else { 2 };
        let mut labelled = false;
        for segment in visible_segments(&run.position, window.grown(0.01), spacing) {
            let series = chart
                .draw_series(LineSeries::new(segment, colour.stroke_width(width)))
                .map_err(e)?;
            if !labelled {
                labelled = true;
                series.label(run.law.clone()).legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(3))
                });
            }
        }
    }
    if let Some(first) = runs.first() {
        let mut labelled = false;
        for segment in visible_segments(&first.reference, window.grown(0.01), spacing) {
            let series = chart
                .draw_series(DashedLineSeries::new(segment, 8, 5, BLACK.stroke_width(1)))
                .map_err(e)?;
            if !labelled {
                labelled = true;
                series.label("reference").legend(|(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], BLACK.stroke_width(1))
                });
            }
        }
    }
    if let Some(position) = legend {
        chart
            .configure_series_labels()
            .position(position)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 15))
            .draw()
            .map_err(e)?;
    }
    Ok(())
}

/// The window of the whole trajectory: every run and the reference, 10 % margin.
fn trajectory_window(runs: &[FigureRun]) -> Window {
    let mut w = Window {
        x: (f64::INFINITY, f64::NEG_INFINITY),
        y: (f64::INFINITY, f64::NEG_INFINITY),
    };
    for run in runs {
        for &(x, y) in run.position.iter().chain(&run.reference) {
            if x.is_finite() && y.is_finite() {
                w.x = (w.x.0.min(x), w.x.1.max(x));
                w.y = (w.y.0.min(y), w.y.1.max(y));
            }
        }
    }
    if w.x.0 >= w.x.1 {
        w.x = (w.x.0.min(0.0) - 0.5, w.x.1.max(0.0) + 0.5);
    }
    if w.y.0 >= w.y.1 {
        w.y = (w.y.0.min(0.0) - 0.5, w.y.1.max(0.0) + 0.5);
    }
    // Equal scales on both axes, as a map of the plane should be.
    let half = 0.5 * (w.x.1 - w.x.0).max(w.y.1 - w.y.0);
    let cx = 0.5 * (w.x.0 + w.x.1);
    let cy = 0.5 * (w.y.0 + w.y.1);
    Window {
        x: (cx - half, cx + half),
        y: (cy - half, cy + half),
    }
    .grown(0.1)
}

/// Half-width of the corner zoom, metres.
pub const CORNER_HALF_WIDTH: f64 = 0.006;

fn corner_window(lines: &[(f64, f64, f64)]) -> Option<Window> {
    let (x, y) = upper_right_corner(lines)?;
    let h = CORNER_HALF_WIDTH;
    // The corner sits right of centre: the admissible side of the window is larger.
    Some(Window {
        x: (x - 1.6 * h, x + 0.4 * h),
        y: (y - 1.6 * h, y + 0.4 * h),
    })
}

/// Length of the force window, seconds.
pub const FORCE_WINDOW: f64 = 0.3;

/// The start and end sample of the [`FORCE_WINDOW`] where the standard law (or, if
/// there is none, the law that switches most) switches most often.
fn chattering_window(runs: &[FigureRun]) -> Option<(usize, usize)> {
    let run = runs.iter().find(|r| r.law == "standard").or_else(|| {
        runs.iter()
            .max_by_key(|r| r.corrective.windows(2).filter(|w| w[0] != w[1]).count())
    })?;
    let samples = run.corrective.len();
    if samples < 2 {
        return None;
    }
    let dt = run.time[1] - run.time[0];
    let width = ((FORCE_WINDOW / dt).round() as usize).clamp(1, samples);
    let switch: Vec<usize> = std::iter::once(0)
        .chain(run.corrective.windows(2).map(|w| usize::from(w[0] != w[1])))
        .collect();
    let mut count: usize = switch[..width].iter().sum();
    let (mut best, mut best_start) = (count, 0);
    for start in 1..=samples - width {
        count = count + switch[start + width - 1] - switch[start - 1];
        if count > best {
            best = count;
            best_start = start;
        }
    }
    // Start a little before the burst so that the switch-on is visible.
    let lead = width / 6;
    let start = best_start.saturating_sub(lead);
    Some((start, (start + width).min(samples)))
}

/// The laws of the braking figure (SPEC 9): the paper's law, which brakes in one
/// sample (C2), against the two that shape the approach.
const BRAKING_LAWS: [&str; 3] = ["novel", "cbf_qp", "smooth"];

/// The [`FORCE_WINDOW`] around the novel law's largest command jump
/// `max_i |u_i(k) - u_i(k-1)|` (its one-step braking, case 2b/3b), two thirds of
/// it before the jump so that the other laws' earlier, gentler braking shows;
/// only for runs that hold the smooth-braking law to compare with.
fn braking_window(runs: &[FigureRun]) -> Option<(usize, usize)> {
    runs.iter().find(|r| r.law == "smooth")?;
    let run = runs.iter().find(|r| r.law == "novel")?;
    let m = run.input_dim;
    let samples = run.u.len() / m.max(1);
    if samples < 2 || run.time.len() < 2 {
        return None;
    }
    let jump = |k: usize| {
        (0..m)
            .map(|i| (run.u[k * m + i] - run.u[(k - 1) * m + i]).abs())
            .filter(|v| v.is_finite())
            .fold(0.0_f64, f64::max)
    };
    // The first of equal jumps: a one-sample brake jumps up and back down.
    let (peak, _) = (1..samples).fold((1, f64::NEG_INFINITY), |(best, size), k| {
        let j = jump(k);
        if j > size {
            (k, j)
        } else {
            (best, size)
        }
    });
    let dt = run.time[1] - run.time[0];
    let width = ((FORCE_WINDOW / dt).round() as usize).clamp(1, samples);
    let start = peak.saturating_sub(2 * width / 3).min(samples - width);
    Some((start, start + width))
}

fn force_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    runs: &[FigureRun],
    laws: &[&str],
    component: usize,
    (start, end): (usize, usize),
) -> Result<(), String> {
    let e = |err: DrawingAreaErrorKind<DB::ErrorType>| err.to_string();
    let filters: Vec<(usize, &FigureRun)> = runs
        .iter()
        .enumerate()
        .filter(|(_, r)| {
            let shown = if laws.is_empty() {
                r.law != "nominal"
            } else {
                laws.contains(&r.law.as_str())
            };
            shown && component < r.input_dim
        })
        .collect();
    let Some((_, first)) = filters.first() else {
        return Ok(());
    };
    let (t0, t1) = (first.time[start], first.time[end.min(first.time.len() - 1)]);
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for (_, run) in &filters {
        for k in start..end.min(run.u.len() / run.input_dim) {
            let v = run.u[k * run.input_dim + component];
            if v.is_finite() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
    }
    if lo >= hi {
        lo -= 1.0;
        hi += 1.0;
    }
    let pad = 0.08 * (hi - lo);
    let decimals = (-((hi - lo) / 5.0).log10()).ceil().max(0.0) as usize;
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 20))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(t0..t1, (lo - pad)..(hi + pad))
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc({
            let (_, symbol, unit) = first.command.labels();
            format!("{symbol}{} [{unit}]", component + 1)
        })
        .x_labels(7)
        .y_labels(6)
        .x_label_formatter(&|v| format!("{v:.2}"))
        .y_label_formatter(&|v| format!("{v:.decimals$}"))
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(e)?;
    for (index, run) in filters {
        let colour = law_colour(&run.law, index);
        let last = end.min(run.u.len() / run.input_dim);
        // Zero-order hold: a staircase, two points per sample.
        let points = (start..last).flat_map(|k| {
            let v = run.u[k * run.input_dim + component];
            [(run.time[k], v), (run.time[k + 1], v)]
        });
        chart
            .draw_series(LineSeries::new(points, colour.stroke_width(2)))
            .map_err(e)?
            .label(run.law.clone())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(3)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, 15))
        .draw()
        .map_err(e)?;
    Ok(())
}

/// The circle leaves the upper left corner of the trajectory window empty.
const TRAJECTORY_LEGEND: SeriesLabelPosition = SeriesLabelPosition::UpperLeft;
/// The trajectories run along the upper and right edges of the corner window.
const CORNER_LEGEND: SeriesLabelPosition = SeriesLabelPosition::LowerLeft;

/// A picture that can be drawn on any backend, so PNG and SVG share the code.
enum Picture<'a> {
    /// One `x1`-`x2` panel.
    Plane {
        title: String,
        lines: &'a [(f64, f64, f64)],
        circles: &'a [BoundaryCircle],
        runs: &'a [FigureRun],
        window: Window,
        legend: SeriesLabelPosition,
    },
    /// `u1` above `u2` over a sample range, for the laws `laws` (every filter
    /// when empty).
    Force {
        variant: &'a str,
        runs: &'a [FigureRun],
        range: (usize, usize),
        laws: &'a [&'a str],
        caption: &'a str,
    },
    /// Trajectories above, corners below, one column per variant.
    Fig3 { variants: &'a [FigureVariant<'a>] },
}

impl Picture<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String> {
        match self {
            Picture::Plane {
                title,
                lines,
                circles,
                runs,
                window,
                legend,
            } => xy_panel(
                area,
                title,
                (lines, circles),
                runs,
                *window,
                Some(legend.clone()),
            ),
            Picture::Force {
                variant,
                runs,
                range,
                laws,
                caption,
            } => {
                let panels = area.split_evenly((2, 1));
                let (what, symbol, _) = runs.first().map_or(Command::Force, |r| r.command).labels();
                for (component, panel) in panels.iter().enumerate() {
                    let title = format!("{variant}: {what} {symbol}{} {caption}", component + 1);
                    force_panel(panel, &title, runs, laws, component, *range)?;
                }
                Ok(())
            }
            Picture::Fig3 { variants } => {
                let columns = variants.len();
                let letters = b"abcdefghijklmnopqrstuvwxyz";
                let panels = area.split_evenly((fig3_rows(variants), columns));
                for (j, &(name, constraints, runs)) in variants.iter().enumerate() {
                    let lines = plane_lines(constraints);
                    let circles = boundary_circles(constraints);
                    let top = format!("{}) {name}: trajectory", letters[j % 26] as char);
                    xy_panel(
                        &panels[j],
                        &top,
                        (&lines, &circles),
                        runs,
                        trajectory_window(runs),
                        (j == 0).then_some(TRAJECTORY_LEGEND),
                    )?;
                    if let Some(corner) = corner_window(&lines) {
                        let bottom = format!(
                            "{}) {name}: upper right corner",
                            letters[(j + columns) % 26] as char
                        );
                        let legend = (j == 0).then_some(CORNER_LEGEND);
                        let boundaries = (lines.as_slice(), circles.as_slice());
                        xy_panel(
                            &panels[columns + j],
                            &bottom,
                            boundaries,
                            runs,
                            corner,
                            legend,
                        )?;
                    }
                }
                Ok(())
            }
        }
    }

    /// Draws the picture into `stem.png` and `stem.svg`.
    fn write(&self, stem: &Path, size: (u32, u32)) -> Result<Vec<PathBuf>, ReportError> {
        write_png_and_svg(stem, size, &|root| self.draw(root), &|root| self.draw(root))
    }
}

/// Draws the three figures of one variant into `dir` and returns their paths.
///
/// # Errors
/// [`ReportError::Plot`] when a file cannot be drawn or written.
pub fn draw_variant_figures(
    dir: &Path,
    variant: &str,
    constraints: &[Constraint],
    runs: &[FigureRun],
) -> Result<Vec<PathBuf>, ReportError> {
    register_font();
    let lines = plane_lines(constraints);
    let circles = boundary_circles(constraints);
    let mut written = Vec::new();
    let trajectory = Picture::Plane {
        title: format!("{variant}: trajectories in the x1-x2 plane"),
        lines: &lines,
        circles: &circles,
        runs,
        window: trajectory_window(runs),
        legend: TRAJECTORY_LEGEND,
    };
    written.extend(trajectory.write(&dir.join(format!("{variant}-trajectory")), (800, 800))?);
    if let Some(window) = corner_window(&lines) {
        let corner = Picture::Plane {
            title: format!("{variant}: upper right corner"),
            lines: &lines,
            circles: &circles,
            runs,
            window,
            legend: CORNER_LEGEND,
        };
        written.extend(corner.write(&dir.join(format!("{variant}-corner")), (800, 800))?);
    }
    if let Some(range) = chattering_window(runs) {
        let force = Picture::Force {
            variant,
            runs,
            range,
            laws: &[],
            caption: "where the standard law chatters",
        };
        written.extend(force.write(&dir.join(format!("{variant}-force")), (1000, 800))?);
    }
    if let Some(range) = braking_window(runs) {
        let braking = Picture::Force {
            variant,
            runs,
            range,
            laws: &BRAKING_LAWS,
            caption: "where the novel law brakes hardest",
        };
        written.extend(braking.write(&dir.join(format!("{variant}-braking")), (1000, 800))?);
    }
    Ok(written)
}

/// One variant of the combined figure: name, constraints, runs.
pub type FigureVariant<'a> = (&'a str, &'a [Constraint], &'a [FigureRun]);

/// Two rows when some variant has a polygon corner to zoom on, else one.
fn fig3_rows(variants: &[FigureVariant<'_>]) -> usize {
    if variants
        .iter()
        .any(|(_, constraints, _)| corner_window(&plane_lines(constraints)).is_some())
    {
        2
    } else {
        1
    }
}

/// The paper's Fig. 3 in one picture, `fig3.png` / `fig3.svg` in `dir`: the whole
/// trajectories of every variant above (a-c), the upper right corners below (d-f).
///
/// # Errors
/// [`ReportError::Plot`] when a file cannot be drawn or written.
pub fn draw_fig3(dir: &Path, variants: &[FigureVariant<'_>]) -> Result<Vec<PathBuf>, ReportError> {
    register_font();
    if variants.is_empty() {
        return Ok(Vec::new());
    }
    let size = (
        600 * variants.len() as u32,
        600 * fig3_rows(variants) as u32,
    );
    Picture::Fig3 { variants }.write(&dir.join("fig3"), size)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_moving_circle_is_drawn_at_its_knots_and_between_with_its_time() {
        use invariance_sim::scenario::{Motion, Obstacle, Shape};
        let motion = |coefficients: Vec<f64>| Motion {
            knots: vec![16.0, 32.0],
            coefficients: vec![coefficients],
        };
        let moving = Constraint {
            shape: Shape::Obstacle(Obstacle {
                centre: vec![1.0, 0.3, 0.0],
                radius: 0.05,
                motion: Some(vec![
                    motion(vec![0.0, -0.05]),
                    motion(vec![0.0]),
                    motion(vec![0.0]),
                ]),
            }),
            gamma: -18.0,
        };
        let resting = Constraint {
            shape: Shape::Obstacle(Obstacle {
                centre: vec![0.6, 0.3, 0.0],
                radius: 0.1,
                motion: None,
            }),
            gamma: -18.0,
        };
        let circles = boundary_circles(&[moving, resting]);
        // Knots 16 and 32 s and 7 instants between, every 2 s; then the one at rest.
        assert_eq!(circles.len(), 2 + MOVING_CIRCLE_INSTANTS + 1);
        for (k, &(cx, cy, r, at)) in circles[..9].iter().enumerate() {
            let t = 16.0 + 2.0 * k as f64;
            assert_eq!(at, Some(t));
            assert!((cx - (1.0 - 0.05 * (t - 16.0))).abs() < 1e-15 && cy == 0.3 && r == 0.05);
        }
        assert_eq!(circles[9], (0.6, 0.3, 0.1, None));
    }

    #[test]
    fn both_files_keep_a_stem_with_a_dot() {
        // Variant names may hold dots (`v1.5`): the extension is appended.
        let dir = std::env::temp_dir().join(format!("figures-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let stem = dir.join("v1.5-trajectory");
        let written = write_png_and_svg(&stem, (20, 20), &|_| Ok(()), &|_| Ok(())).unwrap();
        let names: Vec<_> = written
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, ["v1.5-trajectory.png", "v1.5-trajectory.svg"]);
        assert!(written.iter().all(|p| p.is_file()));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn corner_of_the_paper_variants_is_where_the_tilted_plane_meets_x1_max() {
        let common = [(-1.0, 0.0, 0.57), (0.0, -1.0, 0.13), (1.0, 0.0, -0.70)];
        for (tilted, expected_y) in [
            ((0.86, 1.0, -1.0), 1.0 - 0.86 * 0.7),
            ((0.0, 1.0, -0.4), 0.4),
            ((-2.0, 1.0, 1.0), 0.4),
        ] {
            let mut lines = common.to_vec();
            lines.push(tilted);
            let (x, y) = upper_right_corner(&lines).unwrap();
            assert!((x - 0.7).abs() < 1e-12 && (y - expected_y).abs() < 1e-12);
        }
    }

    #[test]
    fn every_law_kind_has_its_own_colour() {
        use invariance_sim::LawSpec;
        let mut colours = Vec::new();
        for kind in LawSpec::KINDS {
            let colour = known_law_colour(kind);
            assert!(colour.is_some(), "law `{kind}` has no colour in law_colour");
            assert!(!colours.contains(&colour), "law `{kind}` shares a colour");
            colours.push(colour);
        }
    }

    #[test]
    fn clipped_line_ends_on_the_window_border() {
        let w = Window {
            x: (0.0, 1.0),
            y: (0.0, 1.0),
        };
        let [a, b] = w.clip_line(1.0, 1.0, -1.0).unwrap();
        assert!(dist(a, (0.0, 1.0)) < 1e-12 || dist(a, (1.0, 0.0)) < 1e-12);
        assert!((dist(a, b) - 2f64.sqrt()).abs() < 1e-12);
        assert!(w.clip_line(1.0, 0.0, -2.0).is_none());
    }

    #[test]
    fn titles_render_into_the_bitmap_with_the_embedded_font() {
        register_font();
        let (w, h) = (400u32, 300u32);
        let mut buffer = vec![255u8; (w * h * 3) as usize];
        let run = FigureRun {
            law: "novel".into(),
            time: vec![0.0, 1.0],
            position: vec![(0.0, 0.0), (1.0, 1.0)],
            reference: vec![(0.0, 1.0), (1.0, 0.0)],
            u: vec![0.0, 0.0],
            input_dim: 1,
            corrective: vec![false],
            command: Command::Force,
        };
        {
            let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
            let picture = Picture::Plane {
                title: "TITLE".into(),
                lines: &[(1.0, 0.0, -0.5)],
                circles: &[(0.5, 0.5, 0.2, None), (0.4, 0.5, 0.1, Some(1.0))],
                runs: std::slice::from_ref(&run),
                window: Window {
                    x: (0.0, 1.0),
                    y: (0.0, 1.0),
                },
                legend: SeriesLabelPosition::UpperLeft,
            };
            picture.draw(&root).unwrap();
            root.present().unwrap();
        }
        // The caption sits in the top rows above the plot: only text draws there.
        let dark = buffer[..(w * 30 * 3) as usize]
            .chunks_exact(3)
            .filter(|p| p.iter().all(|&c| c < 100))
            .count();
        assert!(dark > 20, "{dark} dark pixels in the caption band");
    }

    #[test]
    fn segments_break_where_the_path_leaves_the_window() {
        let w = Window {
            x: (0.0, 1.0),
            y: (0.0, 1.0),
        };
        let points = [(0.1, 0.1), (0.2, 0.2), (2.0, 2.0), (0.5, 0.5), (0.6, 0.6)];
        let segments = visible_segments(&points, w, 0.0);
        assert_eq!(segments.len(), 2);
        assert_eq!(segments[1], vec![(0.5, 0.5), (0.6, 0.6)]);
    }

    #[test]
    fn the_braking_window_holds_the_novel_laws_largest_jump_with_the_approach_before() {
        // 1 kHz for 2 s: the novel law jumps by 400 at sample 1500 (and by 50 at
        // sample 100); the window of 300 samples starts 200 samples before it.
        let run = |law: &str, jump_at: Option<usize>| {
            let mut u = vec![0.0; 2000];
            if let Some(k) = jump_at {
                u[100] = 50.0;
                u[k] = 400.0;
            }
            FigureRun {
                law: law.into(),
                time: (0..=2000).map(|k| k as f64 * 1e-3).collect(),
                position: vec![(0.0, 0.0); 2000],
                reference: vec![(0.0, 0.0); 2000],
                u,
                input_dim: 1,
                corrective: vec![false; 2000],
                command: Command::Force,
            }
        };
        let runs = [
            run("novel", Some(1500)),
            run("cbf_qp", None),
            run("smooth", None),
        ];
        assert_eq!(braking_window(&runs), Some((1300, 1600)));
        // Near the end the window is shifted to fit.
        let late = [run("novel", Some(1999)), run("smooth", None)];
        assert_eq!(braking_window(&late), Some((1700, 2000)));
        // Without a smooth-braking run there is nothing to compare.
        assert_eq!(braking_window(&runs[..2]), None);
    }
}
