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

use anyhow::Result;
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use invariance_report::{check_scenario, run_scenario, summary_markdown, Outputs, RunProgress};
use invariance_sim::Scenario;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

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
        match check_scenario(path) {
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

/// The progress bar of `invctl run`: the run's name and the samples done.
struct Bar(ProgressBar);

impl RunProgress for Bar {
    fn run_started(&mut self, variant: &str, law: &str) {
        self.0.set_message(format!("{variant}-{law}"));
    }

    fn samples_done(&mut self, samples: usize) {
        self.0.inc(samples as u64);
    }
}

fn run(path: &Path, out: &Path, csv: bool, figures: bool, quiet: bool) -> Result<()> {
    let wall = Instant::now();
    let scenario = Scenario::from_path(path)?;
    for warning in scenario.warnings() {
        eprintln!("warning: {}: {warning}", path.display());
    }
    let samples = scenario.simulation()?.samples();
    let total = (scenario.variants().len() * scenario.laws().len() * samples) as u64;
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
    let outputs = Outputs {
        dir: out.to_path_buf(),
        csv,
        figures,
    };
    let mut progress = Bar(bar);
    let summary = run_scenario(&scenario, Some(&outputs), &mut progress)?;
    progress.0.finish_and_clear();

    // A closed pipe (`invctl run ... | head`) is no error worth a panic: the files
    // are written already.
    let mut stdout = std::io::stdout().lock();
    let _ = writeln!(stdout, "{}", summary_markdown(&summary.records));
    let _ = writeln!(
        stdout,
        "{} runs of {} samples: simulation {:.3} s (controller {:.3} s), total wall clock {:.3} s",
        summary.records.len(),
        summary.samples,
        summary.simulation_time.as_secs_f64(),
        summary.controller_time,
        wall.elapsed().as_secs_f64()
    );
    let _ = writeln!(
        stdout,
        "wrote {} files into {}",
        summary.written.len(),
        out.display()
    );
    Ok(())
}
