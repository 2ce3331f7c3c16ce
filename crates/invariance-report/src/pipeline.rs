//! The one run pipeline of a scenario file, for `invctl run` and `check` and for
//! Python's `run_scenario` and `check_scenario`: [`run_scenario`] runs every
//! variant with every law and writes the records, `metrics.json`, `summary.md`,
//! one CSV per run and the figures (the arm figures of a robot included);
//! [`check_scenario`] parses, validates, builds and dry-runs a file.

use crate::arm_figures::{draw_arm_figures, ArmFigureRun, JointBounds};
use crate::figures::{draw_fig3, draw_variant_figures, FigureRun};
use crate::tables::{write_metrics_json, write_run_csv, write_summary, RunRecord};
use crate::ReportError;
use invariance_sim::{Scenario, ScenarioError, SimError};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use thiserror::Error;

/// What can stop a scenario run.
#[derive(Debug, Error)]
pub enum RunError {
    /// The simulation shared by every run could not be built.
    #[error("scenario {scenario}: {error}")]
    Simulation {
        /// The scenario's name.
        scenario: String,
        /// Why.
        error: SimError,
    },
    /// One run failed.
    #[error("variant {variant}, law {law}")]
    Run {
        /// The variant.
        variant: String,
        /// The law.
        law: String,
        /// Why.
        #[source]
        error: SimError,
    },
    /// The output directory could not be created.
    #[error("cannot create the output directory {path}: {error}")]
    Directory {
        /// The directory.
        path: PathBuf,
        /// The I/O error (in the message, so not also a `source`).
        error: std::io::Error,
    },
    /// A file of the report could not be written.
    #[error(transparent)]
    Report(#[from] ReportError),
}

/// Where a run writes its files, and which.
#[derive(Clone, Debug)]
pub struct Outputs {
    /// The directory, created if missing; existing files are overwritten.
    pub dir: PathBuf,
    /// One `VARIANT-LAW.csv` per run.
    pub csv: bool,
    /// The figures, PNG and SVG.
    pub figures: bool,
}

/// What a caller sees of a run while it goes: which run starts, how many samples
/// are done.
pub trait RunProgress {
    /// The run of `law` on `variant` starts.
    fn run_started(&mut self, variant: &str, law: &str) {
        let _ = (variant, law);
    }
    /// `samples` more samples are done.
    fn samples_done(&mut self, samples: usize) {
        let _ = samples;
    }
}

/// No progress shown.
impl RunProgress for () {}

/// What a scenario run produced.
#[derive(Clone, Debug)]
pub struct RunSummary {
    /// One record per run, variants in file order, laws in file order within.
    pub records: Vec<RunRecord>,
    /// Every file written, in the order written.
    pub written: Vec<PathBuf>,
    /// Samples of each run.
    pub samples: usize,
    /// Wall clock of the simulations (not of writing the files).
    pub simulation_time: Duration,
    /// The controller's time summed over every sample of every run, s.
    pub controller_time: f64,
}

/// Runs every variant of `scenario` with every law; with `outputs`, writes
/// `metrics.json`, `summary.md`, `VARIANT-LAW.csv` per run and the figures
/// (`VARIANT-trajectory`, `-corner`, `-force`, `-braking`, `fig3`, and for a robot
/// arm `VARIANT-tool`, `-joints`, `-torques`) into its directory.
///
/// # Errors
/// [`RunError`] for the run that failed or the file that could not be written.
pub fn run_scenario(
    scenario: &Scenario,
    outputs: Option<&Outputs>,
    progress: &mut dyn RunProgress,
) -> Result<RunSummary, RunError> {
    let samples = scenario
        .simulation()
        .map_err(|error| RunError::Simulation {
            scenario: scenario.name().to_string(),
            error,
        })?
        .samples();
    if let Some(out) = outputs {
        std::fs::create_dir_all(&out.dir).map_err(|error| RunError::Directory {
            path: out.dir.clone(),
            error,
        })?;
    }
    let figures = outputs.filter(|o| o.figures);
    let robot = scenario.file().plant.robot();
    let mut summary = RunSummary {
        records: Vec::new(),
        written: Vec::new(),
        samples,
        simulation_time: Duration::ZERO,
        controller_time: 0.0,
    };
    let variants = scenario.variants();
    let mut figure_runs = Vec::new();
    for variant in &variants {
        let mut runs = Vec::new();
        let mut arm_runs = Vec::new();
        for law in scenario.laws() {
            let failed = |error| RunError::Run {
                variant: variant.name.clone(),
                law: law.name().to_string(),
                error,
            };
            progress.run_started(&variant.name, law.name());
            let start = Instant::now();
            let trace = scenario
                .run(variant, law, &mut |done| progress.samples_done(done))
                .map_err(failed)?;
            summary.simulation_time += start.elapsed();
            summary.controller_time += trace.step_time.iter().sum::<f64>();
            let arm = scenario.arm_metrics(variant, &trace).map_err(failed)?;
            summary.records.push(RunRecord {
                arm,
                scenario: scenario.name().to_string(),
                variant: variant.name.clone(),
                law: law.name().to_string(),
                metrics: trace.metrics(),
            });
            if let Some(out) = outputs.filter(|o| o.csv) {
                let file = out.dir.join(format!("{}-{}.csv", variant.name, law.name()));
                write_run_csv(&file, &trace)?;
                summary.written.push(file);
            }
            if figures.is_some() {
                let run = FigureRun::from_trace(law.name(), &trace);
                if robot.is_some() {
                    runs.push(run.with_joint_torques());
                    arm_runs.push(ArmFigureRun::from_trace(law.name(), &trace));
                } else {
                    runs.push(run);
                }
            }
        }
        if let Some(out) = figures {
            summary.written.extend(draw_variant_figures(
                &out.dir,
                &variant.name,
                &variant.constraints,
                &runs,
            )?);
            if let Some(robot) = robot {
                let joints = robot
                    .model()
                    .map_err(|error| RunError::Simulation {
                        scenario: scenario.name().to_string(),
                        error,
                    })?
                    .joints();
                let bounds = JointBounds {
                    lower: joints.iter().map(|j| j.limits.lower).collect(),
                    upper: joints.iter().map(|j| j.limits.upper).collect(),
                    effort: joints.iter().map(|j| j.limits.effort).collect(),
                };
                summary.written.extend(draw_arm_figures(
                    &out.dir,
                    &variant.name,
                    &variant.constraints,
                    &bounds,
                    &arm_runs,
                )?);
            }
            figure_runs.push((variant, runs));
        }
    }
    if let Some(out) = figures {
        let combined: Vec<_> = figure_runs
            .iter()
            .map(|(v, runs)| (v.name.as_str(), v.constraints.as_slice(), runs.as_slice()))
            .collect();
        summary.written.extend(draw_fig3(&out.dir, &combined)?);
    }
    if let Some(out) = outputs {
        let json = out.dir.join("metrics.json");
        write_metrics_json(&json, &summary.records)?;
        let markdown = out.dir.join("summary.md");
        write_summary(
            &markdown,
            &format!("Scenario {}", scenario.name()),
            &summary.records,
        )?;
        summary.written.push(json);
        summary.written.push(markdown);
    }
    Ok(summary)
}

/// Checks the scenario file at `path` as a run would meet it: parsed, validated
/// and built ([`Scenario::from_path`]), then its first samples run with every law
/// ([`Scenario::dry_run`]). The scenario returned carries the warnings
/// ([`Scenario::warnings`]).
///
/// # Errors
/// [`ScenarioError`] naming the file, the field and the value, or the variant and
/// the law whose first samples do not run.
pub fn check_scenario(path: &Path) -> Result<Scenario, ScenarioError> {
    let scenario = Scenario::from_path(path)?;
    scenario.dry_run()?;
    Ok(scenario)
}
