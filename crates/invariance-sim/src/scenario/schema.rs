//! The file as written: the `serde` schema of a scenario's top level and of its
//! variants; each section's own schema is in its module.

use super::constraints::ConstraintSpec;
use super::input_limits::InputLimitsSpec;
use super::laws::{read_law, LawSpec};
use super::nominal::NominalSpec;
use super::plants::PlantSpec;
use super::reference::ReferenceSpec;
use super::tagged::{tagged, tagged_items};
use super::true_plant::TruePlantSpec;
use serde::{Deserialize, Deserializer};

/// The file as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Scenario name, reported in `metrics.json`.
    pub name: String,
    /// Free text.
    pub description: Option<String>,
    /// Sampling interval `T_A`, seconds.
    pub sampling_interval: f64,
    /// End time `T_end`, seconds: a whole number of sampling intervals.
    pub end_time: f64,
    /// `gamma` for every constraint that does not set its own.
    pub gamma: Option<f64>,
    /// Inter-sample points per interval (default and minimum 10, SPEC 7).
    pub inter_sample_points: Option<usize>,
    /// State at `t = 0`, `(q, q')` (or `(q, ..., q^(r-1))` for integrator chains);
    /// default: at rest at `y_des(0)`.
    pub initial_state: Option<Vec<f64>>,
    /// The plant.
    #[serde(deserialize_with = "tagged")]
    pub plant: PlantSpec,
    /// The nominal controller.
    #[serde(deserialize_with = "tagged")]
    pub nominal: NominalSpec,
    /// The reference trajectory.
    #[serde(deserialize_with = "tagged")]
    pub reference: ReferenceSpec,
    /// Constraints shared by every variant.
    #[serde(
        default,
        rename = "constraint",
        deserialize_with = "tagged_constraints"
    )]
    pub constraints: Vec<ConstraintSpec>,
    /// Variants, each run with every law.
    #[serde(default, rename = "variant")]
    pub variants: Vec<VariantSpec>,
    /// The laws to compare.
    #[serde(default, rename = "law", deserialize_with = "tagged_laws")]
    pub laws: Vec<LawSpec>,
    /// The axes of `invctl sweep` (`KEY = [V1, V2, ...]`, see [`crate::sweep`]);
    /// a single run ignores them.
    pub sweep: Option<toml::Table>,
    /// Input limits for every variant that does not set its own (SPEC 10).
    pub input_limits: Option<InputLimitsSpec>,
    /// A margin `delta >= 0` the filter adds to every constraint, enforcing
    /// `h + delta <= 0` while the metrics judge `h <= 0` (SPEC 12); default 0.
    pub constraint_margin: Option<f64>,
    /// The true plant where it differs from the filter's model (SPEC 14), for
    /// every variant that does not set its own.
    pub true_plant: Option<TruePlantSpec>,
}

/// A variant: a name and the constraints it adds to the shared ones.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VariantSpec {
    /// Name, used in file names (letters, digits, `-`, `_`, `.`).
    pub name: String,
    /// The variant's own constraints, after the shared ones.
    #[serde(
        default,
        rename = "constraint",
        deserialize_with = "tagged_constraints"
    )]
    pub constraints: Vec<ConstraintSpec>,
    /// The variant's input limits, instead of the file's.
    pub input_limits: Option<InputLimitsSpec>,
    /// The variant's true plant (SPEC 14), instead of the file's.
    pub true_plant: Option<TruePlantSpec>,
}

fn tagged_laws<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<LawSpec>, D::Error> {
    tagged_items(d, "law", read_law)
}

fn tagged_constraints<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<ConstraintSpec>, D::Error> {
    tagged_items(d, "constraint", ConstraintSpec::from_table)
}
