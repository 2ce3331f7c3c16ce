//! Sweeps: one scenario file run over the cross product of values of its numeric
//! fields, every variant with every law, in parallel (`rayon`).
//!
//! An axis is `KEY=V1,V2,...` (`invctl sweep --set`) or `KEY = [V1, V2, ...]` in a
//! `[sweep]` table of the file. `KEY` is a path into the file as written:
//!
//! * `name` selects a field of a table: `sampling_interval`, `gamma`,
//!   `plant.mass`, `reference.radius`;
//! * `name[i]` selects entry `i` (from 0) of an array: `constraint[2].offset`,
//!   `plant.mass[0]`, `variant[1].constraint[0].offset`;
//! * on an array of tables, `.word` selects the one entry whose `kind` or `name`
//!   is `word`: `law.cbf_qp.lambda`, `variant.h1.constraint[0].offset`;
//! * `*` (or `[*]`) selects every entry of an array that has the rest of the
//!   path: `law.*.lambda` sets `lambda` of every law that writes one (the same
//!   pole for `cbf_qp` and `smooth`), `plant.mass[*]` every axis' mass.
//!
//! The path must end at a number. An array of numbers takes one entry
//! (`plant.mass[0]=10,20`) or every entry (`plant.mass[*]=10,20`); a value for the
//! array itself (`plant.mass=10,20`) is refused, since it would set every entry
//! without saying so. A missing last field is added, so that optional fields
//! (`law.smooth.lambda`, `inter_sample_points`) can be swept, and a misspelt one is
//! rejected by the file's schema; a whole value is added as an integer, which an
//! integer field needs and a float field reads. A field written as an integer
//! takes only whole values.
//!
//! Every point of the cross product is the file with its values written in, and
//! goes through [`Scenario::from_toml`]: it is parsed, validated and built like a
//! file, and a point the checks reject gives rows with its error instead of
//! stopping the sweep. Each run keeps only its [`Metrics`](crate::Metrics) (the trace is dropped
//! when the run ends), so memory is bounded by the runs in flight.
//!
//! The runs share a pool of [`Sweep::threads`] threads: as many as asked for (one
//! per core by default), but never more than runs, nor more than
//! [`MAX_THREADS_PER_CORE`] per core (more threads only share the cores).
//!
//! Rows come in a fixed order whatever the number of threads: points in the order
//! of the cross product (the last axis changes fastest), then variants, then laws,
//! in file order.
//!
//! The module is split by what each part does: [`axis`] (reading the axes),
//! [`key`] (writing a value at a key path of the file), [`row`] (a run's row and
//! its serialisation), [`run`] (one run at a point), [`error`].

pub mod axis;
pub mod error;
pub mod key;
pub mod row;
pub mod run;

pub use axis::Axis;
pub use error::SweepError;
pub use key::set_key;
pub use row::SweepRow;
pub use run::run_point;

use crate::error::ScenarioError;
use crate::scenario::Scenario;
use axis::table_axes;
use rayon::prelude::*;
use run::{row, scenario_at};
use std::path::{Path, PathBuf};

/// The table of a scenario file that holds its sweep axes.
pub const SWEEP_TABLE: &str = "sweep";

/// The most worker threads a sweep starts per core: the runs are computations,
/// so threads beyond the cores only share them; twice the cores still leaves a
/// thread ready when one waits (for memory, for the progress bar).
pub const MAX_THREADS_PER_CORE: usize = 2;

/// Most runs of one sweep: a bound that keeps the list of runs and rows small
/// (shard larger sweeps, or map them over a cluster from Python).
pub const MAX_RUNS: usize = 10_000_000;

/// One run of a sweep: a point of the cross product, a variant and a law.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepRun {
    /// Index of the point in the cross product.
    pub point: usize,
    /// `(key, value)` of every axis at this point.
    pub values: Vec<(String, f64)>,
    /// The variant's name.
    pub variant: String,
    /// The law's name.
    pub law: String,
}

/// A scenario file and the axes to sweep it over.
#[derive(Clone, Debug)]
pub struct Sweep {
    path: PathBuf,
    base: toml::Value,
    axes: Vec<Axis>,
    name: String,
    variants: Vec<String>,
    laws: Vec<String>,
}

impl Sweep {
    /// Reads `path` and sweeps it over its `[sweep]` table and `axes` (an axis of
    /// `axes` replaces the table's axis of the same key).
    ///
    /// # Errors
    /// As [`Sweep::from_toml`], and [`ScenarioError::Read`].
    pub fn from_path(path: impl AsRef<Path>, axes: &[Axis]) -> Result<Self, SweepError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|error| ScenarioError::Read {
            file: path.to_path_buf(),
            error,
        })?;
        Self::from_toml(&text, path, axes)
    }

    /// Sweeps the scenario `text` (`path` names it in errors). Every value of every
    /// axis is written into the file once here, so that a wrong key fails now,
    /// and the first point is built as a scenario, so that a file that cannot run
    /// fails now too.
    ///
    /// # Errors
    /// [`SweepError::Key`] for a key path that does not lead to a number,
    /// [`SweepError::Syntax`] for a bad `[sweep]` table, [`SweepError::Scenario`]
    /// when the file or its first point is not a valid scenario,
    /// [`SweepError::TooLarge`].
    pub fn from_toml(
        text: &str,
        path: impl AsRef<Path>,
        axes: &[Axis],
    ) -> Result<Self, SweepError> {
        let path = path.as_ref().to_path_buf();
        let mut base: toml::Value = toml::from_str::<toml::Table>(text)
            .map(toml::Value::Table)
            .map_err(|e| ScenarioError::Parse {
                file: path.clone(),
                message: e.to_string().trim_end().to_string(),
            })?;
        let mut all = Vec::new();
        if let Some(table) = base.as_table_mut().and_then(|t| t.remove(SWEEP_TABLE)) {
            let table = match table {
                toml::Value::Table(t) => t,
                other => {
                    return Err(SweepError::Syntax {
                        text: format!("[{SWEEP_TABLE}]"),
                        reason: format!("must be a table, got {other}"),
                    })
                }
            };
            table_axes(&table, "", &mut all).map_err(|reason| SweepError::Syntax {
                text: format!("[{SWEEP_TABLE}]"),
                reason,
            })?;
        }
        for axis in axes {
            all.retain(|a: &Axis| a.key != axis.key);
            all.push(axis.clone());
        }
        let runs_per_variant_law = all
            .iter()
            .fold(1u128, |n, a| n.saturating_mul(a.values.len() as u128));
        for axis in &all {
            if axis.values.is_empty() {
                return Err(SweepError::Syntax {
                    text: axis.key.clone(),
                    reason: "no values".into(),
                });
            }
            for &x in &axis.values {
                let mut probe = base.clone();
                set_key(&mut probe, &axis.key, x).map_err(|reason| SweepError::Key {
                    file: path.clone(),
                    key: axis.key.clone(),
                    reason,
                })?;
            }
        }
        let mut sweep = Self {
            path,
            base,
            axes: all,
            name: String::new(),
            variants: Vec::new(),
            laws: Vec::new(),
        };
        let first: Vec<(String, f64)> = sweep
            .axes
            .iter()
            .map(|a| (a.key.clone(), a.values.first().copied().unwrap_or(0.0)))
            .collect();
        let scenario = sweep.scenario_at(&first)?;
        sweep.name = scenario.name().to_string();
        sweep.variants = scenario.variants().into_iter().map(|v| v.name).collect();
        sweep.laws = scenario
            .laws()
            .iter()
            .map(|l| l.name().to_string())
            .collect();
        let runs = runs_per_variant_law
            .saturating_mul(sweep.variants.len() as u128)
            .saturating_mul(sweep.laws.len() as u128);
        if runs > MAX_RUNS as u128 {
            return Err(SweepError::TooLarge { runs });
        }
        Ok(sweep)
    }

    /// Runs only the laws named in `laws` (all when empty).
    ///
    /// # Errors
    /// [`SweepError::UnknownLaw`] for a name that is not a law of the file.
    pub fn with_laws(mut self, laws: &[String]) -> Result<Self, SweepError> {
        if laws.is_empty() {
            return Ok(self);
        }
        if let Some(law) = laws.iter().find(|l| !self.laws.contains(l)) {
            return Err(SweepError::UnknownLaw {
                file: self.path.clone(),
                law: law.clone(),
                laws: self.laws.join(", "),
            });
        }
        self.laws.retain(|l| laws.contains(l));
        Ok(self)
    }

    /// The axes, file's first, in the order of the cross product.
    pub fn axes(&self) -> &[Axis] {
        &self.axes
    }

    /// The file swept.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The file as text without its `[sweep]` table: what a run at a point starts
    /// from (for [`run_point`] on another machine).
    pub fn base_text(&self) -> String {
        toml::to_string(&self.base).unwrap_or_default()
    }

    /// The points of the cross product, the last axis fastest.
    pub fn points(&self) -> Vec<Vec<(String, f64)>> {
        let mut points = vec![Vec::new()];
        for axis in &self.axes {
            points = points
                .into_iter()
                .flat_map(|p| {
                    axis.values.iter().map(move |&x| {
                        let mut q = p.clone();
                        q.push((axis.key.clone(), x));
                        q
                    })
                })
                .collect();
        }
        points
    }

    /// Every run, in the order of the rows.
    pub fn runs(&self) -> Vec<SweepRun> {
        self.points()
            .into_iter()
            .enumerate()
            .flat_map(|(point, values)| {
                self.variants.iter().flat_map(move |variant| {
                    let values = values.clone();
                    self.laws.iter().map(move |law| SweepRun {
                        point,
                        values: values.clone(),
                        variant: variant.clone(),
                        law: law.clone(),
                    })
                })
            })
            .collect()
    }

    /// The scenario at one point: the file with `values` written in, parsed,
    /// validated and built.
    ///
    /// # Errors
    /// [`SweepError::Key`] or the scenario's [`ScenarioError`].
    pub fn scenario_at(&self, values: &[(String, f64)]) -> Result<Scenario, SweepError> {
        scenario_at(&self.base, &self.path, values)
    }

    /// The number of runs: points times variants times laws.
    pub fn run_count(&self) -> usize {
        let points = self.axes.iter().map(|a| a.values.len()).product::<usize>();
        points * self.variants.len() * self.laws.len()
    }

    /// The worker threads [`Sweep::run`] starts for `jobs`: `jobs` (default: one
    /// per core), at most one per run and at most [`MAX_THREADS_PER_CORE`] per
    /// core, at least one.
    pub fn threads(&self, jobs: Option<usize>) -> usize {
        let cores = std::thread::available_parallelism().map_or(1, usize::from);
        jobs.unwrap_or(cores)
            .min(MAX_THREADS_PER_CORE * cores)
            .min(self.run_count())
            .max(1)
    }

    /// Runs every run on [`Sweep::threads`]`(jobs)` threads; `progress` is called
    /// with the samples done since its last call, from any thread.
    ///
    /// # Errors
    /// [`SweepError::Threads`] when the pool cannot start; a failing run is a row
    /// with its error, not an error of the sweep.
    pub fn run(
        &self,
        jobs: Option<usize>,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Vec<SweepRow>, SweepError> {
        let threads = self.threads(jobs);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| SweepError::Threads {
                jobs: threads,
                message: e.to_string(),
            })?;
        pool.install(|| {
            let scenarios: Vec<Result<Scenario, String>> = self
                .points()
                .par_iter()
                .map(|values| self.scenario_at(values).map_err(|e| e.to_string()))
                .collect();
            let runs = self.runs();
            Ok(runs
                .par_iter()
                .map(|run| {
                    let scenario = scenarios
                        .get(run.point)
                        .ok_or_else(|| "no scenario at this point".to_string())
                        .and_then(|s| s.as_ref().map_err(Clone::clone));
                    row(&self.name, scenario, run, progress)
                })
                .collect())
        })
    }

    /// Samples of every run together, for a progress bar (a point that does not
    /// build counts none).
    pub fn total_samples(&self) -> u64 {
        let per_point: u64 = self
            .points()
            .par_iter()
            .map(|values| {
                self.scenario_at(values)
                    .ok()
                    .and_then(|s| s.simulation().ok())
                    .map_or(0, |sim| sim.samples() as u64)
            })
            .sum();
        per_point * (self.variants.len() * self.laws.len()) as u64
    }
}
