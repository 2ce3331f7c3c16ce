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
//! * `*` selects every entry of an array that has the rest of the path:
//!   `law.*.lambda` sets `lambda` of every law that writes one (the same pole for
//!   `cbf_qp` and `smooth`).
//!
//! The path must end at a number, or at an array of numbers (every entry is set:
//! `plant.mass=10,20` sets every axis' mass); a missing last field is added, so
//! that optional fields (`law.smooth.lambda`, `inter_sample_points`) can be swept,
//! and a misspelt one is rejected by the file's schema. A field written as an
//! integer takes only whole values.
//!
//! Every point of the cross product is the file with its values written in, and
//! goes through [`Scenario::from_toml`]: it is parsed, validated and built like a
//! file, and a point the checks reject gives rows with its error instead of
//! stopping the sweep. Each run keeps only its [`Metrics`] (the trace is dropped
//! when the run ends), so memory is bounded by the runs in flight.
//!
//! Rows come in a fixed order whatever the number of threads: points in the order
//! of the cross product (the last axis changes fastest), then variants, then laws,
//! in file order.

use crate::error::ScenarioError;
use crate::metrics::Metrics;
use crate::scenario::Scenario;
use rayon::prelude::*;
use serde::ser::SerializeMap;
use serde::{Serialize, Serializer};
use std::path::{Path, PathBuf};
use std::time::Instant;
use thiserror::Error;

/// The table of a scenario file that holds its sweep axes.
pub const SWEEP_TABLE: &str = "sweep";

/// Most runs of one sweep: a bound that keeps the list of runs and rows small
/// (shard larger sweeps, or map them over a cluster from Python).
pub const MAX_RUNS: usize = 10_000_000;

/// What can go wrong while setting up a sweep. A run that fails is not an error of
/// the sweep: its row carries the message.
#[derive(Debug, Error)]
pub enum SweepError {
    /// An axis is not written `KEY=V1,V2,...` with finite numbers.
    #[error("sweep axis `{text}`: {reason}")]
    Syntax {
        /// The text of the axis.
        text: String,
        /// What is wrong.
        reason: String,
    },
    /// A key path does not lead to a numeric field of the file.
    #[error("{file}: sweep key `{key}`: {reason}")]
    Key {
        /// The file.
        file: PathBuf,
        /// The key path.
        key: String,
        /// What is wrong.
        reason: String,
    },
    /// A law to run is not in the file.
    #[error("{file}: law `{law}` is not in the scenario (it has: {laws})")]
    UnknownLaw {
        /// The file.
        file: PathBuf,
        /// The law asked for.
        law: String,
        /// The laws of the file.
        laws: String,
    },
    /// The file itself, or the sweep's first point, is not a valid scenario.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A point of the sweep is not a valid scenario (the file with the point's
    /// values written in: a line number in the message counts in that text).
    #[error("at {values}: {error}")]
    Point {
        /// The point, `key = value, ...`.
        values: String,
        /// Why.
        error: Box<ScenarioError>,
    },
    /// The sweep has more runs than [`MAX_RUNS`].
    #[error("the sweep has {runs} runs; at most {MAX_RUNS}")]
    TooLarge {
        /// The number of runs.
        runs: u128,
    },
    /// The thread pool could not be started.
    #[error("cannot start {jobs} worker threads: {message}")]
    Threads {
        /// Threads asked for.
        jobs: usize,
        /// Why.
        message: String,
    },
}

/// One axis of a sweep: a key path and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// The key path (module docs).
    pub key: String,
    /// The values, in the order given.
    pub values: Vec<f64>,
}

impl Axis {
    /// Reads `KEY=V1,V2,...`.
    ///
    /// # Errors
    /// [`SweepError::Syntax`] without `=`, with an empty key or list, or with a
    /// value that is not a finite number.
    pub fn parse(text: &str) -> Result<Self, SweepError> {
        let syntax = |reason: String| SweepError::Syntax {
            text: text.to_string(),
            reason,
        };
        let (key, values) = text
            .split_once('=')
            .ok_or_else(|| syntax("expected KEY=V1,V2,...".into()))?;
        let key = key.trim();
        if key.is_empty() {
            return Err(syntax("the key is empty".into()));
        }
        let values = values
            .split(',')
            .map(|v| {
                let v = v.trim();
                match v.parse::<f64>() {
                    Ok(x) if x.is_finite() => Ok(x),
                    Ok(_) => Err(syntax(format!("value `{v}` is not finite"))),
                    Err(_) => Err(syntax(format!("value `{v}` is not a number"))),
                }
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            key: key.to_string(),
            values,
        })
    }
}

/// One step of a key path.
#[derive(Clone, Debug, PartialEq)]
enum Segment {
    Name(String),
    Index(usize),
    Every,
}

fn segments(key: &str) -> Result<Vec<Segment>, String> {
    let mut out = Vec::new();
    for part in key.split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        match name {
            "" if rest.is_empty() || out.is_empty() => {
                return Err("empty segment (write a.b, a[0].b)".into())
            }
            "" => {}
            "*" => out.push(Segment::Every),
            _ => out.push(Segment::Name(name.to_string())),
        }
        while !rest.is_empty() {
            let close = rest
                .find(']')
                .ok_or_else(|| format!("`{part}`: `[` without `]`"))?;
            let inner = &rest[1..close];
            let index = inner
                .parse::<usize>()
                .map_err(|_| format!("`[{inner}]` is not an index (0, 1, ...)"))?;
            out.push(Segment::Index(index));
            rest = &rest[close + 1..];
            if !rest.is_empty() && !rest.starts_with('[') {
                return Err(format!("`{part}`: text after `]`"));
            }
        }
    }
    Ok(out)
}

fn type_name(v: &toml::Value) -> &'static str {
    match v {
        toml::Value::String(_) => "a string",
        toml::Value::Integer(_) => "an integer",
        toml::Value::Float(_) => "a number",
        toml::Value::Boolean(_) => "a boolean",
        toml::Value::Datetime(_) => "a date",
        toml::Value::Array(_) => "an array",
        toml::Value::Table(_) => "a table",
    }
}

/// The number `x` in place of `slot`, keeping an integer field an integer.
fn set_number(slot: &mut toml::Value, x: f64, at: &str) -> Result<(), String> {
    match slot {
        toml::Value::Float(f) => *f = x,
        toml::Value::Integer(i) => {
            if x.fract() != 0.0 || x.abs() > 9.0e15 {
                return Err(format!(
                    "`{at}` is an integer field; {x} is not a whole number"
                ));
            }
            *i = x as i64;
        }
        toml::Value::Array(items) if !items.is_empty() => {
            for (j, item) in items.iter_mut().enumerate() {
                match item {
                    toml::Value::Float(_) | toml::Value::Integer(_) => {
                        set_number(item, x, &format!("{at}[{j}]"))?
                    }
                    other => {
                        return Err(format!("`{at}[{j}]` is {}, not a number", type_name(other)))
                    }
                }
            }
        }
        other => return Err(format!("`{at}` is {}, not a number", type_name(other))),
    }
    Ok(())
}

fn label(table: &toml::Table) -> Option<&str> {
    ["kind", "name"]
        .iter()
        .find_map(|k| table.get(*k).and_then(toml::Value::as_str))
}

/// Sets `x` at `path` under `value` (`at` is the path walked so far); with
/// `strict`, a missing last field is an error instead of being added (under `*`).
/// Returns how many fields were set.
fn set_path(
    value: &mut toml::Value,
    path: &[Segment],
    x: f64,
    at: &str,
    strict: bool,
) -> Result<usize, String> {
    let Some((first, rest)) = path.split_first() else {
        set_number(value, x, at)?;
        return Ok(1);
    };
    let join = |s: &str| {
        if at.is_empty() {
            s.to_string()
        } else {
            format!("{at}.{s}")
        }
    };
    match (first, value) {
        (Segment::Name(name), toml::Value::Table(table)) => {
            let here = join(name);
            match table.get_mut(name) {
                Some(child) => set_path(child, rest, x, &here, strict),
                None if rest.is_empty() && !strict => {
                    table.insert(name.clone(), toml::Value::Float(x));
                    Ok(1)
                }
                None => {
                    let fields: Vec<&str> = table.keys().map(String::as_str).collect();
                    Err(format!(
                        "no field `{name}` in {} (it has: {})",
                        if at.is_empty() { "the file" } else { at },
                        fields.join(", ")
                    ))
                }
            }
        }
        (Segment::Name(name), toml::Value::Array(items)) => {
            let labels: Vec<&str> = items
                .iter()
                .map(|i| i.as_table().and_then(label).unwrap_or("?"))
                .collect();
            let hits: Vec<usize> = (0..items.len())
                .filter(|&j| labels.get(j) == Some(&name.as_str()))
                .collect();
            match hits.as_slice() {
                [j] => {
                    let j = *j;
                    let here = format!("{at}[{j}]");
                    match items.get_mut(j) {
                        Some(item) => set_path(item, rest, x, &here, strict),
                        None => Err(format!("`{at}` has no entry {j}")),
                    }
                }
                [] => Err(format!(
                    "no entry of `{at}` has the kind or name `{name}` (they are: {})",
                    labels.join(", ")
                )),
                several => Err(format!(
                    "{} entries of `{at}` have the kind or name `{name}`; select one by index, `{at}[{}]`",
                    several.len(),
                    several.first().copied().unwrap_or(0)
                )),
            }
        }
        (Segment::Index(j), toml::Value::Array(items)) => {
            let len = items.len();
            let here = format!("{at}[{j}]");
            match items.get_mut(*j) {
                Some(item) => set_path(item, rest, x, &here, strict),
                None => Err(format!(
                    "index {j} is out of range: `{at}` has {len} entries (0 to {})",
                    len.saturating_sub(1)
                )),
            }
        }
        (Segment::Every, toml::Value::Array(items)) => {
            let mut count = 0;
            for (j, item) in items.iter_mut().enumerate() {
                // An entry without the rest of the path is skipped, not an error.
                if let Ok(n) = set_path(item, rest, x, &format!("{at}[{j}]"), true) {
                    count += n;
                }
            }
            if count == 0 {
                Err(format!("no entry of `{at}` has the rest of the path"))
            } else {
                Ok(count)
            }
        }
        (Segment::Index(j), other) => Err(format!(
            "`{at}` is {}, not an array, so `[{j}]` selects nothing",
            type_name(other)
        )),
        (Segment::Every, other) => Err(format!(
            "`{at}` is {}, not an array, so `*` selects nothing",
            type_name(other)
        )),
        (Segment::Name(name), other) => Err(format!(
            "`{at}` is {}, so `.{name}` selects nothing",
            type_name(other)
        )),
    }
}

/// Writes `x` at the key path `key` of the parsed file `file`.
///
/// # Errors
/// The reason, for a key that does not lead to a number (module docs).
pub fn set_key(file: &mut toml::Value, key: &str, x: f64) -> Result<(), String> {
    let path = segments(key)?;
    if path.is_empty() {
        return Err("the key is empty".into());
    }
    if path.first() == Some(&Segment::Name(SWEEP_TABLE.into())) {
        return Err("the [sweep] table itself cannot be swept".into());
    }
    set_path(file, &path, x, "", false).map(|_| ())
}

/// The axes of a `[sweep]` table; nested tables (TOML's dotted keys
/// `law.cbf_qp.lambda = [...]`) join their keys with `.`.
fn table_axes(table: &toml::Table, prefix: &str, out: &mut Vec<Axis>) -> Result<(), String> {
    for (key, value) in table {
        let key = if prefix.is_empty() {
            key.clone()
        } else {
            format!("{prefix}.{key}")
        };
        match value {
            toml::Value::Table(inner) => table_axes(inner, &key, out)?,
            toml::Value::Array(items) => {
                let values = items
                    .iter()
                    .map(|v| match v {
                        toml::Value::Float(f) if f.is_finite() => Ok(*f),
                        toml::Value::Integer(i) => Ok(*i as f64),
                        other => Err(format!(
                            "[sweep] `{key}`: values must be finite numbers, got {other}"
                        )),
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                out.push(Axis { key, values });
            }
            other => {
                return Err(format!(
                    "[sweep] `{key}` must be an array of numbers, got {other}"
                ))
            }
        }
    }
    Ok(())
}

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

/// The result of one run: its point, its variant and law, and its metrics or
/// why it failed.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepRow {
    /// `(key, value)` of every axis.
    pub values: Vec<(String, f64)>,
    /// The scenario's name.
    pub scenario: String,
    /// The variant's name.
    pub variant: String,
    /// The law's name.
    pub law: String,
    /// Wall-clock time of the run (building and simulating), seconds.
    pub run_time_s: f64,
    /// The metrics of the run, or why the point or the run failed.
    pub outcome: Result<Metrics, String>,
}

impl SweepRow {
    /// The value of the axis `key`, if the sweep has it.
    pub fn value(&self, key: &str) -> Option<f64> {
        self.values.iter().find(|(k, _)| k == key).map(|&(_, v)| v)
    }
}

/// The axes' values as one map (for the flattened serialisation).
struct Values<'a>(&'a [(String, f64)]);

impl Serialize for Values<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

/// One flat object per row: the axes' values, the run's names, `error` (null when
/// it ran), `run_time_s` and every field of [`Metrics`] (absent for a failed run),
/// so that metrics added to the struct appear without a change here.
impl Serialize for SweepRow {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        #[derive(Serialize)]
        struct Flat<'a> {
            #[serde(flatten)]
            values: Values<'a>,
            scenario: &'a str,
            variant: &'a str,
            law: &'a str,
            error: Option<&'a str>,
            run_time_s: f64,
            #[serde(flatten)]
            metrics: Option<&'a Metrics>,
        }
        Flat {
            values: Values(&self.values),
            scenario: &self.scenario,
            variant: &self.variant,
            law: &self.law,
            error: self.outcome.as_ref().err().map(String::as_str),
            run_time_s: self.run_time_s,
            metrics: self.outcome.as_ref().ok(),
        }
        .serialize(s)
    }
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

    /// Runs every run on `jobs` threads (all cores when `None`); `progress` is
    /// called with the samples done since its last call, from any thread.
    ///
    /// # Errors
    /// [`SweepError::Threads`] when the pool cannot start; a failing run is a row
    /// with its error, not an error of the sweep.
    pub fn run(
        &self,
        jobs: Option<usize>,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Vec<SweepRow>, SweepError> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(jobs.unwrap_or(0))
            .build()
            .map_err(|e| SweepError::Threads {
                jobs: jobs.unwrap_or(0),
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

fn scenario_at(
    base: &toml::Value,
    path: &Path,
    values: &[(String, f64)],
) -> Result<Scenario, SweepError> {
    let mut file = base.clone();
    for (key, x) in values {
        set_key(&mut file, key, *x).map_err(|reason| SweepError::Key {
            file: path.to_path_buf(),
            key: key.clone(),
            reason,
        })?;
    }
    let text = toml::to_string(&file).map_err(|e| ScenarioError::Parse {
        file: path.to_path_buf(),
        message: e.to_string(),
    })?;
    Scenario::from_toml(&text, path).map_err(|error| SweepError::Point {
        values: values
            .iter()
            .map(|(k, x)| format!("{k} = {x}"))
            .collect::<Vec<_>>()
            .join(", "),
        error: Box::new(error),
    })
}

/// One run at its point, through [`Scenario::run`]: what `invctl run` runs for a
/// file with these values written in.
fn row(
    name: &str,
    scenario: Result<&Scenario, String>,
    run: &SweepRun,
    progress: &(dyn Fn(u64) + Sync),
) -> SweepRow {
    let start = Instant::now();
    let outcome = scenario.and_then(|scenario| {
        let variant = scenario
            .variants()
            .into_iter()
            .find(|v| v.name == run.variant)
            .ok_or_else(|| format!("no variant `{}`", run.variant))?;
        let law = scenario
            .laws()
            .iter()
            .find(|l| l.name() == run.law)
            .ok_or_else(|| format!("no law `{}`", run.law))?;
        scenario
            .run(&variant, law, &mut |done| progress(done as u64))
            .map(|trace| trace.metrics())
            .map_err(|e| format!("variant {}, law {}: {e}", run.variant, run.law))
    });
    SweepRow {
        values: run.values.clone(),
        scenario: name.to_string(),
        variant: run.variant.clone(),
        law: run.law.clone(),
        run_time_s: start.elapsed().as_secs_f64(),
        outcome,
    }
}

/// One run of a sweep on its own, from the text of [`Sweep::base_text`]: the row
/// that [`Sweep::run`] gives for `values`, `variant` and `law` (for a task on
/// another machine, which needs the text, not the file).
pub fn run_point(
    base_text: &str,
    path: impl AsRef<Path>,
    values: &[(String, f64)],
    variant: &str,
    law: &str,
) -> SweepRow {
    let path = path.as_ref();
    let run = SweepRun {
        point: 0,
        values: values.to_vec(),
        variant: variant.to_string(),
        law: law.to_string(),
    };
    let scenario = toml::from_str::<toml::Table>(base_text)
        .map_err(|e| format!("{}: {}", path.display(), e.to_string().trim_end()))
        .and_then(|t| scenario_at(&toml::Value::Table(t), path, values).map_err(|e| e.to_string()));
    let name = scenario
        .as_ref()
        .map(|s| s.name().to_string())
        .unwrap_or_default();
    row(
        &name,
        scenario.as_ref().map_err(Clone::clone),
        &run,
        &|_| {},
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file() -> toml::Value {
        toml::Value::Table(
            toml::from_str(
                r#"
                sampling_interval = 0.001
                inter_sample_points = 10
                name = "x"
                [plant]
                mass = [15.0, 15.0]
                [[constraint]]
                kind = "plane"
                offset = -0.7
                [[constraint]]
                kind = "plane"
                offset = 0.5
                [[variant]]
                name = "h1"
                [[variant.constraint]]
                kind = "plane"
                offset = -1.0
                [[law]]
                kind = "cbf_qp"
                lambda = 20.0
                [[law]]
                kind = "smooth"
                lambda = 20.0
                [[law]]
                kind = "novel"
                "#,
            )
            .unwrap(),
        )
    }

    fn get(v: &toml::Value, key: &str) -> f64 {
        let text = toml::to_string(v).unwrap();
        let t: toml::Table = toml::from_str(&text).unwrap();
        let mut cur = toml::Value::Table(t);
        for seg in segments(key).unwrap() {
            cur = match seg {
                Segment::Name(n) => cur.get(&n).unwrap().clone(),
                Segment::Index(i) => cur.get(i).unwrap().clone(),
                Segment::Every => unreachable!(),
            };
        }
        cur.as_float()
            .unwrap_or_else(|| cur.as_integer().unwrap() as f64)
    }

    #[test]
    fn axes_parse_and_reject_what_is_not_a_list_of_numbers() {
        let a = Axis::parse("law.cbf_qp.lambda = 20, 2e2 ,2000").unwrap();
        assert_eq!(a.key, "law.cbf_qp.lambda");
        assert_eq!(a.values, vec![20.0, 200.0, 2000.0]);
        for bad in [
            "gamma",
            "=1",
            "gamma=",
            "gamma=1,x",
            "gamma=inf",
            "gamma=1,,2",
        ] {
            assert!(
                matches!(Axis::parse(bad), Err(SweepError::Syntax { .. })),
                "{bad}"
            );
        }
    }

    #[test]
    fn key_paths_reach_fields_entries_and_tables_by_kind_or_name() {
        let mut f = file();
        set_key(&mut f, "sampling_interval", 0.002).unwrap();
        set_key(&mut f, "plant.mass[1]", 3.0).unwrap();
        set_key(&mut f, "constraint[1].offset", 0.25).unwrap();
        set_key(&mut f, "law.cbf_qp.lambda", 200.0).unwrap();
        set_key(&mut f, "law[1].lambda", 300.0).unwrap();
        set_key(&mut f, "variant.h1.constraint[0].offset", -0.9).unwrap();
        set_key(&mut f, "inter_sample_points", 20.0).unwrap();
        assert_eq!(get(&f, "sampling_interval"), 0.002);
        assert_eq!(get(&f, "plant.mass[0]"), 15.0);
        assert_eq!(get(&f, "plant.mass[1]"), 3.0);
        assert_eq!(get(&f, "constraint[1].offset"), 0.25);
        assert_eq!(get(&f, "law[0].lambda"), 200.0);
        assert_eq!(get(&f, "law[1].lambda"), 300.0);
        assert_eq!(get(&f, "variant[0].constraint[0].offset"), -0.9);
        assert_eq!(f.get("inter_sample_points").unwrap().as_integer(), Some(20));
        // A whole array, and every law that has the field.
        set_key(&mut f, "plant.mass", 7.0).unwrap();
        assert_eq!(
            (get(&f, "plant.mass[0]"), get(&f, "plant.mass[1]")),
            (7.0, 7.0)
        );
        set_key(&mut f, "law.*.lambda", 5.0).unwrap();
        assert_eq!(
            (get(&f, "law[0].lambda"), get(&f, "law[1].lambda")),
            (5.0, 5.0)
        );
        assert!(f
            .get("law")
            .unwrap()
            .get(2)
            .unwrap()
            .get("lambda")
            .is_none());
        // A missing last field is added (optional fields); the schema judges it.
        set_key(&mut f, "gamma", -9.0).unwrap();
        assert_eq!(get(&f, "gamma"), -9.0);
    }

    #[test]
    fn wrong_key_paths_say_what_is_there() {
        let cases = [
            ("plnt.mass", "no field `plnt` in the file"),
            (
                "plant.mass[2]",
                "index 2 is out of range: `plant.mass` has 2 entries",
            ),
            (
                "constraint[5].offset",
                "index 5 is out of range: `constraint` has 2 entries",
            ),
            ("name", "`name` is a string, not a number"),
            (
                "law.euler.k",
                "no entry of `law` has the kind or name `euler`",
            ),
            (
                "constraint.plane.offset",
                "2 entries of `constraint` have the kind or name `plane`",
            ),
            ("inter_sample_points", "integer field"),
            ("sampling_interval[0]", "not an array"),
            ("law.*.alpha", "no entry of `law` has the rest of the path"),
            ("plant..mass", "empty segment"),
            ("plant.mass[x]", "not an index"),
            ("sweep.gamma", "cannot be swept"),
        ];
        for (key, expected) in cases {
            let x = if key == "inter_sample_points" {
                10.5
            } else {
                1.0
            };
            let e = set_key(&mut file(), key, x).unwrap_err();
            assert!(e.contains(expected), "{key}: {e}");
        }
    }
}
