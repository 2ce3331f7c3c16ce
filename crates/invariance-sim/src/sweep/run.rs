//! One run of a sweep at its point: the file with the point's values written in,
//! built and run as `invctl run` runs it.

use super::error::SweepError;
use super::key::set_key;
use super::row::SweepRow;
use super::SweepRun;
use crate::error::ScenarioError;
use crate::scenario::check::short;
use crate::scenario::Scenario;
use std::path::Path;
use std::time::Instant;

pub(super) fn scenario_at(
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
            .map(|(k, x)| format!("{k} = {}", short(*x)))
            .collect::<Vec<_>>()
            .join(", "),
        error: Box::new(error),
    })
}

/// One run at its point, through [`Scenario::run`]: what `invctl run` runs for a
/// file with these values written in.
pub(super) fn row(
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

/// One run of a sweep on its own, from the text of [`super::Sweep::base_text`]: the row
/// that [`super::Sweep::run`] gives for `values`, `variant` and `law` (for a task on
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
