//! The command of every filter over a window of samples: where the standard law
//! chatters, where the novel law brakes hardest.

use super::style::{law_colour, FONT};
use super::FigureRun;
use invariance_sim::scenario::UNFILTERED;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Length of the force window, seconds.
pub const FORCE_WINDOW: f64 = 0.3;

/// The start and end sample of the [`FORCE_WINDOW`] where the standard law (or, if
/// there is none, the law that switches most) switches most often.
pub(super) fn chattering_window(runs: &[FigureRun]) -> Option<(usize, usize)> {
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
pub(super) const BRAKING_LAWS: [&str; 3] = ["novel", "cbf_qp", "smooth"];

/// The [`FORCE_WINDOW`] around the novel law's largest command jump
/// `max_i |u_i(k) - u_i(k-1)|` (its one-step braking, case 2b/3b), two thirds of
/// it before the jump so that the other laws' earlier, gentler braking shows;
/// only for runs that hold the smooth-braking law to compare with.
pub(super) fn braking_window(runs: &[FigureRun]) -> Option<(usize, usize)> {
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

pub(super) fn force_panel<DB: DrawingBackend>(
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
                r.law != UNFILTERED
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

#[cfg(test)]
mod tests {
    use super::super::Command;
    use super::*;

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
