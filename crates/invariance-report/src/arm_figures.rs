//! The figures of a robot arm run, as PNG and SVG, for every variant:
//!
//! * `VARIANT-tool`: the tool path of every law in two projections, `x`-`y` and
//!   `x`-`z`, with the sections of the tool-point planes, box faces and keep-out
//!   spheres through the reference's mean height (resp. mean `y`);
//! * `VARIANT-joints`: every joint position over time with its URDF limits;
//! * `VARIANT-torques`: every joint torque over time with its URDF effort limit.

use crate::figures::{law_colour, FONT};
use crate::ReportError;
use invariance_sim::scenario::{moving_knots, Constraint, Shape, BOX_FACES};
use invariance_sim::Trace;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// What the arm figures need from one run.
#[derive(Clone, Debug)]
pub struct ArmFigureRun {
    /// Law name.
    pub law: String,
    /// Sample times.
    pub time: Vec<f64>,
    /// Tool position at every sample.
    pub tool: Vec<[f64; 3]>,
    /// Reference at every sample.
    pub reference: Vec<[f64; 3]>,
    /// Joint positions, `dof` per sample.
    pub q: Vec<f64>,
    /// Torques, `dof` per interval.
    pub u: Vec<f64>,
    /// Number of joints.
    pub dof: usize,
}

impl ArmFigureRun {
    /// The plotted series of `trace` (output: the tool position, state `(q, q')`).
    pub fn from_trace(law: &str, trace: &Trace) -> Self {
        let (n, p) = (trace.input_dim, trace.output_dim);
        let triple = |v: &[f64]| {
            [
                v[0],
                v.get(1).copied().unwrap_or(0.0),
                v.get(2).copied().unwrap_or(0.0),
            ]
        };
        Self {
            law: law.to_string(),
            time: trace.time.clone(),
            tool: trace.output.chunks_exact(p.max(1)).map(triple).collect(),
            reference: trace.reference.chunks_exact(p.max(1)).map(triple).collect(),
            q: trace
                .state
                .chunks_exact(trace.state_dim.max(1))
                .flat_map(|x| x[..n.min(x.len())].to_vec())
                .collect(),
            u: trace.u.clone(),
            dof: n,
        }
    }
}

/// The joint data drawn with the runs: URDF limits per joint.
#[derive(Clone, Debug)]
pub struct JointBounds {
    /// Lower position limits.
    pub lower: Vec<f64>,
    /// Upper position limits.
    pub upper: Vec<f64>,
    /// Effort limits (0: none).
    pub effort: Vec<f64>,
}

/// `a u + b v + c = 0` in the projection onto axes `(i, j)`, the third axis at `at`.
type Line = (f64, f64, f64);

/// A circle of a tool panel: centre `(u, v)`, radius and, for an obstacle that
/// moves (SPEC 11), the instant it is drawn at.
type SectionCircle = (f64, f64, f64, Option<f64>);

/// The tool-point planes (and box faces) cut at `at` on the dropped axis `k`, a
/// moving plane at the knots of its motion; a tool sphere's obstacle that moves at
/// the instants of
/// [`crate::figures::moving_circle_instants`], where its section is not empty.
fn sections(
    constraints: &[Constraint],
    (i, j, k): (usize, usize, usize),
    at: f64,
) -> (Vec<Line>, Vec<SectionCircle>) {
    let mut lines = Vec::new();
    let mut circles = Vec::new();
    for c in constraints {
        match &c.shape {
            Shape::Plane(p) if p.normal.len() == 3 => {
                // A plane that moves (SPEC 11) at the knots of its motion.
                let n = &p.normal;
                let motion = c.motion();
                for t in c.motion_instants() {
                    let m = motion.as_ref().map_or(0.0, |m| m.value(t));
                    let line = (n[i], n[j], n[k] * at + p.offset + m);
                    if !lines.contains(&line) {
                        lines.push(line);
                    }
                }
            }
            Shape::BoxFaces(b) if b.link.is_none() => {
                for (face, name) in BOX_FACES.iter().enumerate() {
                    let kept = b.keeps(name);
                    let axis = face / 2;
                    if !kept || axis == k {
                        continue;
                    }
                    let (bound, sign) = if face % 2 == 0 {
                        (b.upper[axis], 1.0)
                    } else {
                        (b.lower[axis], -1.0)
                    };
                    let (a, bb) = if axis == i { (sign, 0.0) } else { (0.0, sign) };
                    lines.push((a, bb, -sign * bound));
                }
            }
            Shape::KeepOutSphere(s) if s.link.is_none() => {
                let r = s.radius + s.obstacle_radius;
                // Checked when the file was read; a motion that fails to build
                // is drawn at rest.
                let motion: Option<Vec<_>> = s
                    .obstacle_motion
                    .as_ref()
                    .and_then(|m| m.iter().map(|a| a.polynomial().ok()).collect());
                // Motions of constant pieces only hold the obstacle still: drawn
                // once, at rest where they hold it.
                let knots = motion
                    .as_ref()
                    .map_or_else(Vec::new, |m| moving_knots(m.iter()));
                let moves = !knots.is_empty();
                let instants = if moves {
                    crate::figures::moving_circle_instants(knots)
                } else {
                    vec![0.0]
                };
                for t in instants {
                    let centre: [f64; 3] = std::array::from_fn(|a| {
                        s.obstacle_centre[a] + motion.as_ref().map_or(0.0, |m| m[a].value(t))
                    });
                    let d = centre[k] - at;
                    if r > d.abs() {
                        let when = moves.then_some(t);
                        circles.push((centre[i], centre[j], (r * r - d * d).sqrt(), when));
                    }
                }
            }
            _ => {}
        }
    }
    (lines, circles)
}

fn clip(window: ((f64, f64), (f64, f64)), (a, b, c): Line) -> Option<[(f64, f64); 2]> {
    let ((x0, x1), (y0, y1)) = window;
    let mut points = Vec::new();
    if b.abs() > 1e-12 {
        for x in [x0, x1] {
            let y = -(a * x + c) / b;
            if (y0..=y1).contains(&y) {
                points.push((x, y));
            }
        }
    }
    if a.abs() > 1e-12 {
        for y in [y0, y1] {
            let x = -(b * y + c) / a;
            if (x0..=x1).contains(&x) {
                points.push((x, y));
            }
        }
    }
    (points.len() >= 2).then(|| [points[0], points[points.len() - 1]])
}

fn to_string<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v), h.max(v))
        });
    if lo < hi {
        let pad = 0.08 * (hi - lo);
        (lo - pad, hi + pad)
    } else if lo.is_finite() {
        (lo - 1.0, lo + 1.0)
    } else {
        (-1.0, 1.0)
    }
}

fn tool_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    constraints: &[Constraint],
    runs: &[ArmFigureRun],
    axes: (usize, usize, usize),
) -> Result<(), String> {
    let names = ["x [m]", "y [m]", "z [m]"];
    let (i, j, k) = axes;
    let points = || runs.iter().flat_map(|r| r.tool.iter().chain(&r.reference));
    let (x0, x1) = range(points().map(|p| p[i]));
    let (y0, y1) = range(points().map(|p| p[j]));
    // Equal scales: widen the narrower axis.
    let half = 0.5 * (x1 - x0).max(y1 - y0);
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let window = ((cx - half, cx + half), (cy - half, cy + half));
    let reference = runs.first().map(|r| r.reference.as_slice()).unwrap_or(&[]);
    let at = reference.iter().map(|p| p[k]).sum::<f64>() / reference.len().max(1) as f64;
    let (lines, circles) = sections(constraints, axes, at);
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!(
                "tool path, {}-{} (boundaries at {} = {at:.3} m)",
                &names[i][..1],
                &names[j][..1],
                &names[k][..1]
            ),
            (FONT, 18),
        )
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(window.0 .0..window.0 .1, window.1 .0..window.1 .1)
        .map_err(to_string)?;
    chart
        .configure_mesh()
        .x_desc(names[i])
        .y_desc(names[j])
        .label_style((FONT, 14))
        .draw()
        .map_err(to_string)?;
    for line in lines {
        if let Some(segment) = clip(window, line) {
            chart
                .draw_series(LineSeries::new(segment, BLACK.stroke_width(2)))
                .map_err(to_string)?;
        }
    }
    let inside = |(u, v): (f64, f64)| {
        (window.0 .0..=window.0 .1).contains(&u) && (window.1 .0..=window.1 .1).contains(&v)
    };
    for (a, b, r, when) in circles {
        // An obstacle on its way in or out is drawn only where the panel shows it.
        if when.is_some() && !inside((a, b)) {
            continue;
        }
        let outline = (0..=100).map(|s| {
            let t = s as f64 / 100.0 * std::f64::consts::TAU;
            (a + r * t.cos(), b + r * t.sin())
        });
        // A moving obstacle (SPEC 11) in grey at each instant, its time above it.
        let style = match when {
            Some(_) => RGBColor(110, 110, 110).stroke_width(1),
            None => BLACK.stroke_width(2),
        };
        chart
            .draw_series(LineSeries::new(outline, style))
            .map_err(to_string)?;
        if let Some(t) = when {
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("{t:.1} s"),
                    (a, b + r),
                    (FONT, 12).into_font().color(&RGBColor(110, 110, 110)),
                )))
                .map_err(to_string)?;
        }
    }
    chart
        .draw_series(LineSeries::new(
            reference.iter().step_by(10).map(|p| (p[i], p[j])),
            BLACK.mix(0.5),
        ))
        .map_err(to_string)?
        .label("reference")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK.mix(0.5)));
    for (index, run) in runs.iter().enumerate() {
        let c = law_colour(&run.law, index);
        chart
            .draw_series(LineSeries::new(
                run.tool.iter().step_by(5).map(|p| (p[i], p[j])),
                c.stroke_width(2),
            ))
            .map_err(to_string)?
            .label(run.law.clone())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font((FONT, 14))
        .draw()
        .map_err(to_string)
}

/// One panel per joint of `series(run)` (`dof` values per sample) with the bounds
/// `(lower, upper)` of each joint drawn as dashed lines.
fn joint_panels<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    runs: &[ArmFigureRun],
    series: fn(&ArmFigureRun) -> &[f64],
    bounds: &[(f64, f64)],
    unit: &str,
) -> Result<(), String> {
    let Some(dof) = runs.first().map(|r| r.dof) else {
        return Ok(());
    };
    let rows = dof.div_ceil(2);
    let panels = area.split_evenly((rows, 2));
    for (joint, panel) in panels.iter().enumerate().take(dof) {
        let values = || {
            runs.iter()
                .flat_map(|r| series(r).iter().skip(joint).step_by(r.dof.max(1)).copied())
        };
        let (lo, hi) = bounds.get(joint).copied().unwrap_or((f64::NAN, f64::NAN));
        let (y0, y1) = range(values().chain([lo, hi].into_iter().filter(|v| v.is_finite())));
        let t1 = runs
            .iter()
            .filter_map(|r| r.time.last())
            .fold(0.0, |a: f64, b| a.max(*b));
        let mut chart = ChartBuilder::on(panel)
            .caption(format!("joint {}", joint + 1), (FONT, 14))
            .margin(5)
            .x_label_area_size(25)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..t1.max(1e-9), y0..y1)
            .map_err(to_string)?;
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc(unit)
            .label_style((FONT, 11))
            .draw()
            .map_err(to_string)?;
        for bound in [lo, hi].into_iter().filter(|v| v.is_finite()) {
            chart
                .draw_series(DashedLineSeries::new(
                    [(0.0, bound), (t1, bound)],
                    6,
                    4,
                    BLACK.stroke_width(1),
                ))
                .map_err(to_string)?;
        }
        for (index, run) in runs.iter().enumerate() {
            let c = law_colour(&run.law, index);
            let step = (run.time.len() / 2000).max(1);
            let points = series(run)
                .chunks_exact(run.dof.max(1))
                .zip(&run.time)
                .step_by(step)
                .map(|(v, t)| (*t, v[joint]));
            chart
                .draw_series(LineSeries::new(points, c.stroke_width(1)))
                .map_err(to_string)?;
        }
    }
    Ok(())
}

/// Draws the three arm figures of one variant into `dir` and returns their paths.
///
/// # Errors
/// [`ReportError::Plot`] when a file cannot be drawn or written.
pub fn draw_arm_figures(
    dir: &Path,
    variant: &str,
    constraints: &[Constraint],
    joints: &JointBounds,
    runs: &[ArmFigureRun],
) -> Result<Vec<PathBuf>, ReportError> {
    crate::figures::register_font();
    let mut written = Vec::new();
    macro_rules! both {
        ($stem:expr, $size:expr, $root:ident => $body:expr) => {
            written.extend(crate::figures::write_png_and_svg(
                &dir.join(format!("{variant}-{}", $stem)),
                $size,
                &|$root| $body,
                &|$root| $body,
            )?)
        };
    }
    both!("tool", (1400, 700), root => {
        let halves = root.split_evenly((1, 2));
        tool_panel(&halves[0], constraints, runs, (0, 1, 2))?;
        tool_panel(&halves[1], constraints, runs, (0, 2, 1))
    });
    let positions: Vec<(f64, f64)> = joints
        .lower
        .iter()
        .copied()
        .zip(joints.upper.iter().copied())
        .collect();
    both!("joints", (1000, 1100), root => joint_panels(root, runs, |r| &r.q, &positions, "q [rad]"));
    let efforts: Vec<(f64, f64)> = joints
        .effort
        .iter()
        .map(|&e| {
            if e > 0.0 {
                (-e, e)
            } else {
                (f64::NAN, f64::NAN)
            }
        })
        .collect();
    both!("torques", (1000, 1100), root => joint_panels(root, runs, |r| &r.u, &efforts, "tau [N m]"));
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;
    use invariance_sim::scenario::{KeepOutSphere, Motion};

    fn sphere(obstacle_motion: Option<[Motion; 3]>) -> Constraint {
        Constraint {
            shape: Shape::KeepOutSphere(KeepOutSphere {
                link: None,
                point: None,
                radius: 0.03,
                obstacle_centre: [0.6, 0.15, 0.4],
                obstacle_radius: 0.05,
                obstacle_motion,
                perceived: None,
            }),
            gamma: -10.0,
        }
    }

    #[test]
    fn a_moving_obstacle_is_cut_at_its_instants_and_one_at_rest_once() {
        // x moves at -0.1 m/s from 0 to 4 s; y and z stay.
        let still = || Motion {
            knots: vec![0.0, 1.0],
            coefficients: vec![vec![0.0]],
        };
        let along_x = Motion {
            knots: vec![0.0, 4.0],
            coefficients: vec![vec![0.0, -0.1]],
        };
        let moving = sphere(Some([along_x, still(), still()]));
        // The x-y panel cut at z = 0.4 through the centre: radius 0.08 at every
        // instant, centres along x.
        let (_, circles) = sections(std::slice::from_ref(&moving), (0, 1, 2), 0.4);
        let instants = crate::figures::moving_circle_instants(vec![0.0, 4.0]);
        assert_eq!(instants.len(), 2 + 7);
        assert_eq!(circles.len(), instants.len());
        for (&(u, v, r, when), t) in circles.iter().zip(&instants) {
            assert_eq!(when, Some(*t));
            assert!((u - (0.6 - 0.1 * t)).abs() < 1e-15, "{u} at {t}");
            assert_eq!(v, 0.15);
            assert!((r - 0.08).abs() < 1e-15);
        }
        // Cut 0.06 m off the centre on the dropped axis: sqrt(0.08^2 - 0.06^2).
        let (_, off) = sections(&[moving], (0, 2, 1), 0.21);
        assert!(off
            .iter()
            .all(|c| (c.2 - (0.0064f64 - 0.0036).sqrt()).abs() < 1e-12));
        // A tool plane moving by m(t) = -0.2 t on [0, 1]: drawn at both knots.
        let plane = Constraint {
            shape: Shape::Plane(invariance_sim::scenario::Plane {
                normal: vec![1.0, 0.0, 0.0],
                offset: -0.7,
                motion: Some(Motion {
                    knots: vec![0.0, 1.0],
                    coefficients: vec![vec![0.0, -0.2]],
                }),
                normal_motion: None,
                perceived: None,
            }),
            gamma: -10.0,
        };
        let (lines, _) = sections(&[plane], (0, 1, 2), 0.4);
        assert_eq!(lines.len(), 2);
        assert_eq!(lines[0], (1.0, 0.0, -0.7));
        assert!((lines[1].2 + 0.9).abs() < 1e-15 && (lines[1].0, lines[1].1) == (1.0, 0.0));
        // Motions that hold it still draw it once, at rest where they hold it.
        let held = Motion {
            knots: vec![0.0, 1.0],
            coefficients: vec![vec![0.02]],
        };
        let (_, once) = sections(&[sphere(Some([held, still(), still()]))], (0, 1, 2), 0.4);
        assert_eq!(once.len(), 1);
        assert!((once[0].0 - 0.62).abs() < 1e-15 && once[0].3.is_none());
        // At rest: one circle, no instant; missed by a cut beyond its radius.
        let (_, rest) = sections(&[sphere(None)], (0, 1, 2), 0.4);
        assert_eq!(rest, vec![(0.6, 0.15, 0.08, None)]);
        assert!(sections(&[sphere(None)], (0, 1, 2), 0.5).1.is_empty());
    }
}
