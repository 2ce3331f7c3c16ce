//! The row of one run of a sweep and its flat serialisation.

use crate::metrics::Metrics;
use serde::ser::SerializeMap;
use serde::{Serialize, Serializer};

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
