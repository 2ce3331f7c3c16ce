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
//!
//! The module is split by what each part draws: `plane` (the `x1`-`x2`
//! panels, their windows and boundaries), `force` (the command over a window of
//! samples), `style` (the font and the one colour table of the laws) and
//! `files` (PNG and SVG from one drawing).

mod files;
mod force;
mod plane;
mod style;

pub(crate) use files::write_png_and_svg;
pub use force::FORCE_WINDOW;
pub(crate) use plane::moving_circle_instants;
pub use plane::CORNER_HALF_WIDTH;
pub(crate) use style::{law_colour, register_font, FONT};

use crate::ReportError;
use force::{braking_window, chattering_window, force_panel, BRAKING_LAWS};
use invariance_sim::{Constraint, Trace};
use plane::{
    boundary_circles, corner_window, plane_lines, trajectory_window, xy_panel, BoundaryCircle,
    Window,
};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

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
}
