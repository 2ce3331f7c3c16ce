//! The `x1`-`x2` panels: their windows, the boundaries of the constraints
//! (moving ones at their instants, SPEC 11) and the trajectories.

use super::style::{law_colour, FONT};
use super::FigureRun;
use invariance_sim::scenario::UNFILTERED;
use invariance_sim::{Constraint, Outline};
use plotters::coord::Shift;
use plotters::prelude::*;

/// A rectangle of the `x1`-`x2` plane.
#[derive(Clone, Copy, Debug)]
pub(super) struct Window {
    pub(super) x: (f64, f64),
    pub(super) y: (f64, f64),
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
pub(super) fn plane_lines(constraints: &[Constraint]) -> Vec<(f64, f64, f64)> {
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
pub(super) type BoundaryCircle = (f64, f64, f64, Option<f64>);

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
pub(super) fn boundary_circles(constraints: &[Constraint]) -> Vec<BoundaryCircle> {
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

/// Boundary lines `(n1, n2, offset)` and circles of a panel.
type Boundaries<'a> = (&'a [(f64, f64, f64)], &'a [BoundaryCircle]);

/// Draws an `x1`-`x2` panel: boundaries, reference (dashed) and every run.
pub(super) fn xy_panel<DB: DrawingBackend>(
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
        let width = if run.law == UNFILTERED { 1 } else { 2 };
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
pub(super) fn trajectory_window(runs: &[FigureRun]) -> Window {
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

pub(super) fn corner_window(lines: &[(f64, f64, f64)]) -> Option<Window> {
    let (x, y) = upper_right_corner(lines)?;
    let h = CORNER_HALF_WIDTH;
    // The corner sits right of centre: the admissible side of the window is larger.
    Some(Window {
        x: (x - 1.6 * h, x + 0.4 * h),
        y: (y - 1.6 * h, y + 0.4 * h),
    })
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
                perceived: None,
            }),
            gamma: -18.0,
        };
        let resting = Constraint {
            shape: Shape::Obstacle(Obstacle {
                centre: vec![0.6, 0.3, 0.0],
                radius: 0.1,
                motion: None,
                perceived: None,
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
}
