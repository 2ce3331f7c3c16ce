//! `invctl`: run and check invariance-control scenario files.
//!
//! ```text
//! invctl run scenarios/paper-fig3.toml --out results
//! invctl check scenarios/paper-fig3.toml
//! ```
//!
//! `run` simulates every variant with every law and writes `metrics.json`,
//! `summary.md`, one `VARIANT-LAW.csv` per run and the figures (PNG and SVG) into
//! the output directory; `check` validates files and runs the first samples of each (variant, law), so
//! that it rejects what `run` would reject at its start.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use invariance_report::{
    draw_arm_figures, draw_fig3, draw_variant_figures, summary_markdown, write_metrics_json,
    write_run_csv, write_summary, ArmFigureRun, FigureRun, JointBounds, RunRecord,
};
use invariance_sim::Scenario;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

mod robot;
mod sweep;

#[derive(Parser)]
#[command(
    name = "invctl",
    version,
    about = "Invariance control with chattering reduction: run and check scenario files"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run every variant with every law and write metrics, tables, CSV and figures.
    Run {
        /// The scenario file (TOML).
        scenario: PathBuf,
        /// Output directory, created if missing; existing files are overwritten.
        #[arg(long, short)]
        out: PathBuf,
        /// Skip the per-run CSV files.
        #[arg(long)]
        no_csv: bool,
        /// Skip the figures.
        #[arg(long)]
        no_figures: bool,
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Validate scenario files: parse, check and build them, and run the first samples
    /// of every variant with every law.
    Check {
        /// The scenario files (TOML).
        #[arg(required = true)]
        scenarios: Vec<PathBuf>,
    },
    /// Show a robot file's (URDF or MJCF) joints and, at one configuration, its frames, tool Jacobian, M, g and c + g.
    Robot(robot::RobotArgs),
    /// Run a scenario over the cross product of values of its numeric fields
    /// (`--set KEY=V1,V2,...`) and write sweep.csv, sweep.json, sweep.md and figures.
    Sweep(sweep::SweepArgs),
}

/// Prints a user error with its cause chain and no backtrace, whatever
/// `RUST_BACKTRACE` says (anyhow's `Debug` of an error from `main` would add one).
fn main() -> ExitCode {
    match dispatch(Cli::parse().command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            let mut stderr = std::io::stderr().lock();
            let _ = writeln!(stderr, "error: {error}");
            for cause in error.chain().skip(1) {
                let _ = writeln!(stderr, "  caused by: {cause}");
            }
            ExitCode::FAILURE
        }
    }
}

fn dispatch(command: Command) -> Result<()> {
    match command {
        Command::Run {
            scenario,
            out,
            no_csv,
            no_figures,
            quiet,
        } => run(&scenario, &out, !no_csv, !no_figures, quiet),
        Command::Check { scenarios } => check(&scenarios),
        Command::Robot(args) => robot::run(&args),
        Command::Sweep(args) => sweep::run(&args),
    }
}

fn check(paths: &[PathBuf]) -> Result<()> {
    let mut failed = 0;
    for path in paths {
        match Scenario::from_path(path).and_then(|s| s.dry_run().map(|()| s)) {
            Ok(s) => {
                for warning in s.warnings() {
                    println!("warning: {}: {warning}", path.display());
                }
                println!(
                    "{}: ok ({} variants x {} laws, {} samples each)",
                    path.display(),
                    s.variants().len(),
                    s.laws().len(),
                    s.simulation().map(|sim| sim.samples()).unwrap_or(0)
                )
            }
            Err(e) => {
                failed += 1;
                eprintln!("error: {e}");
            }
        }
    }
    if failed > 0 {
        anyhow::bail!("{failed} of {} scenario files are invalid", paths.len());
    }
    Ok(())
}

/// Runs with fewer samples than this show no progress bar.
const PROGRESS_THRESHOLD: u64 = 100_000;

fn run(path: &Path, out: &Path, csv: bool, figures: bool, quiet: bool) -> Result<()> {
    let wall = Instant::now();
    let scenario = Scenario::from_path(path)?;
    for warning in scenario.warnings() {
        eprintln!("warning: {}: {warning}", path.display());
    }
    let simulation = scenario.simulation()?;
    let variants = scenario.variants();
    let laws = scenario.laws();
    std::fs::create_dir_all(out)
        .with_context(|| format!("cannot create the output directory {}", out.display()))?;

    let total = (variants.len() * laws.len() * simulation.samples()) as u64;
    let bar = if quiet || total < PROGRESS_THRESHOLD {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(total)
    };
    bar.set_style(
        ProgressStyle::with_template("{msg:>14} [{bar:40}] {percent:>3}% {elapsed}/{eta}")
            .map(|s| s.progress_chars("=> "))
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );

    let mut records = Vec::new();
    let mut figure_runs = Vec::new();
    let mut simulate_time = Duration::ZERO;
    let mut controller_time = 0.0;
    let mut written = Vec::new();
    for variant in &variants {
        let mut runs = Vec::new();
        let mut arm_runs = Vec::new();
        for law in laws {
            bar.set_message(format!("{}-{}", variant.name, law.name()));
            let start = Instant::now();
            let trace = scenario
                .run(variant, law, &mut |done| bar.inc(done as u64))
                .with_context(|| format!("variant {}, law {}", variant.name, law.name()))?;
            simulate_time += start.elapsed();
            controller_time += trace.step_time.iter().sum::<f64>();
            let arm = scenario
                .arm_metrics(variant, &trace)
                .with_context(|| format!("variant {}, law {}", variant.name, law.name()))?;
            records.push(RunRecord {
                arm,
                scenario: scenario.name().to_string(),
                variant: variant.name.clone(),
                law: law.name().to_string(),
                metrics: trace.metrics(),
            });
            if csv {
                let file = out.join(format!("{}-{}.csv", variant.name, law.name()));
                write_run_csv(&file, &trace)?;
                written.push(file);
            }
            if figures {
                let run = FigureRun::from_trace(law.name(), &trace);
                if scenario.file().plant.robot().is_some() {
                    runs.push(run.with_joint_torques());
                    arm_runs.push(ArmFigureRun::from_trace(law.name(), &trace));
                } else {
                    runs.push(run);
                }
            }
        }
        if figures {
            written.extend(draw_variant_figures(
                out,
                &variant.name,
                &variant.constraints,
                &runs,
            )?);
            if let Some(robot) = scenario.file().plant.robot() {
                let joints = robot.model()?.joints();
                let bounds = JointBounds {
                    lower: joints.iter().map(|j| j.limits.lower).collect(),
                    upper: joints.iter().map(|j| j.limits.upper).collect(),
                    effort: joints.iter().map(|j| j.limits.effort).collect(),
                };
                written.extend(draw_arm_figures(
                    out,
                    &variant.name,
                    &variant.constraints,
                    &bounds,
                    &arm_runs,
                )?);
            }
            figure_runs.push((variant, runs));
        }
    }
    bar.finish_and_clear();
    if figures {
        let combined: Vec<_> = figure_runs
            .iter()
            .map(|(v, runs)| (v.name.as_str(), v.constraints.as_slice(), runs.as_slice()))
            .collect();
        written.extend(draw_fig3(out, &combined)?);
    }
    let json = out.join("metrics.json");
    write_metrics_json(&json, &records)?;
    let summary = out.join("summary.md");
    write_summary(&summary, &format!("Scenario {}", scenario.name()), &records)?;
    written.push(json);
    written.push(summary);

    // A closed pipe (`invctl run ... | head`) is no error worth a panic: the files
    // are written already.
    let mut stdout = std::io::stdout().lock();
    let _ = writeln!(stdout, "{}", summary_markdown(&records));
    let _ = writeln!(
        stdout,
        "{} runs of {} samples: simulation {:.3} s (controller {:.3} s), total wall clock {:.3} s",
        records.len(),
        simulation.samples(),
        simulate_time.as_secs_f64(),
        controller_time,
        wall.elapsed().as_secs_f64()
    );
    let _ = writeln!(
        stdout,
        "wrote {} files into {}",
        written.len(),
        out.display()
    );
    Ok(())
}
