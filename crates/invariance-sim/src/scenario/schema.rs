//! The file as written: the `serde` schema of a scenario and the reading of
//! tables with a `kind`.

use super::constraints::ConstraintSpec;
use super::laws::LawSpec;
use super::plants::PlantSpec;
use serde::de::{DeserializeOwned, Error as _};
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
}

/// `input_limits = { lower = [...], upper = [...] }`: the box
/// `lower <= u <= upper` on the command, one entry per input (`inf`, `-inf` for
/// no limit on a side).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputLimitsSpec {
    /// Lower bounds, one per input.
    pub lower: Vec<f64>,
    /// Upper bounds, one per input.
    pub upper: Vec<f64>,
}

/// The nominal controller.
#[derive(Clone, Debug, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum NominalSpec {
    /// The impedance law (45).
    Impedance {
        /// Diagonal of `K_p`, N/m.
        stiffness: Vec<f64>,
        /// Diagonal of `D_p`, Ns/m.
        damping: Vec<f64>,
        /// `f_ext(t)`; default zero (section V).
        #[serde(default, deserialize_with = "tagged_option")]
        external_force: Option<ForceSpec>,
    },
    /// `u_no = K_p (y_des - q) - K_d q'`.
    Pd {
        /// Diagonal of `K_p`.
        proportional: Vec<f64>,
        /// Diagonal of `K_d`.
        derivative: Vec<f64>,
    },
    /// `u_no = -k_0 (q - y_des) - k_1 q' - ... - k_(r-1) q^(r-1)` on every axis,
    /// for `integrator_chain` plants of order `r`.
    StateFeedback {
        /// `k_0 .. k_(r-1)`, one per entry of the state of an axis.
        gains: Vec<f64>,
    },
    /// Cartesian impedance control of a robot's tool point (plant kind `robot`),
    /// see [`super::robot::CartesianImpedanceSpec`].
    CartesianImpedance(super::robot::CartesianImpedanceSpec),
}

impl NominalSpec {
    /// The kinds, as written in `kind = "..."`.
    pub const KINDS: &'static [&'static str] =
        &["impedance", "pd", "state_feedback", "cartesian_impedance"];
}

/// The external force of the impedance law.
#[derive(Clone, Debug, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ForceSpec {
    /// `f_ext = 0`.
    Zero {},
    /// A constant force, N.
    Constant {
        /// The force.
        force: Vec<f64>,
    },
    /// Linear interpolation between `(times[j], forces[j])`, held outside.
    PiecewiseLinear {
        /// Strictly increasing times, s.
        times: Vec<f64>,
        /// One force per time, N.
        forces: Vec<Vec<f64>>,
    },
}

impl ForceSpec {
    /// The kinds, as written in `kind = "..."`.
    pub const KINDS: &'static [&'static str] = &["zero", "constant", "piecewise_linear"];
}

/// The reference trajectory.
#[derive(Clone, Debug, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ReferenceSpec {
    /// SPEC 8: one circle in the `x1`-`x2` plane with quintic timing.
    Circle {
        /// Centre `c`.
        centre: Vec<f64>,
        /// Radius `R`, m.
        radius: f64,
        /// Time for the full circle, s.
        duration: f64,
    },
    /// A fixed point.
    Constant {
        /// The point.
        position: Vec<f64>,
    },
    /// Straight segments between way points.
    PiecewiseLinear {
        /// Strictly increasing times, s.
        times: Vec<f64>,
        /// One point per time.
        positions: Vec<Vec<f64>>,
    },
}

impl ReferenceSpec {
    /// The kinds, as written in `kind = "..."`.
    pub const KINDS: &'static [&'static str] = &["circle", "constant", "piecewise_linear"];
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
}

/// Reads a table `{ kind = "name", fields... }` as the variant `name` of `T`.
///
/// Serde's internally tagged enums buffer the table and lose the field names in
/// type errors; re-reading the table as the externally tagged `{ name = {...} }`
/// keeps them ("invalid type: ..., expected f64 in `radius`").
pub(crate) fn tagged_value<T: DeserializeOwned>(mut table: toml::Table) -> Result<T, String> {
    let kind = match table.remove("kind") {
        Some(toml::Value::String(kind)) => kind,
        Some(other) => return Err(format!("`kind` must be a string, got {other}")),
        None => return Err("missing field `kind`".to_string()),
    };
    let mut wrapper = toml::Table::new();
    wrapper.insert(kind, toml::Value::Table(table));
    toml::Value::Table(wrapper)
        .try_into()
        .map_err(|e: toml::de::Error| one_line(&e))
}

pub(crate) fn one_line(e: &toml::de::Error) -> String {
    e.to_string().trim_end().replace('\n', " ")
}

fn tagged<'de, D: Deserializer<'de>, T: DeserializeOwned>(d: D) -> Result<T, D::Error> {
    tagged_value(toml::Table::deserialize(d)?).map_err(D::Error::custom)
}

fn tagged_option<'de, D: Deserializer<'de>, T: DeserializeOwned>(
    d: D,
) -> Result<Option<T>, D::Error> {
    tagged(d).map(Some)
}

fn tagged_items<'de, D: Deserializer<'de>, T>(
    d: D,
    what: &str,
    read: fn(toml::Table) -> Result<T, String>,
) -> Result<Vec<T>, D::Error> {
    Vec::<toml::Table>::deserialize(d)?
        .into_iter()
        .enumerate()
        .map(|(i, table)| read(table).map_err(|e| D::Error::custom(format!("{what}[{i}]: {e}"))))
        .collect()
}

fn tagged_laws<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<LawSpec>, D::Error> {
    tagged_items(d, "law", tagged_value)
}

fn tagged_constraints<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<ConstraintSpec>, D::Error> {
    tagged_items(d, "constraint", ConstraintSpec::from_table)
}
