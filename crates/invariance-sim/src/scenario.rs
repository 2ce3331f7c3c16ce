//! Scenario files: TOML read with `serde`, checked, and turned into simulations.
//!
//! A scenario names a plant, a nominal controller, a reference, constraints common
//! to every variant, variants (each adding its own constraints) and the laws to
//! compare; `invctl run` runs every variant with every law. Unknown fields are
//! rejected; every error names the file, the field and the value. Defaults exist
//! only where the paper gives them: the \[9\] parameters `alpha_1 = 0.25`,
//! `alpha_2 = 0.75`, `k = 50` (Table I), `f_ext = 0` (section V), the start at
//! rest at `y_des(0)` (section V, SPEC 8), and 10 inter-sample points (SPEC 7).
//!
//! Tables with a `kind` ([`PlantSpec`], [`NominalSpec`], [`ForceSpec`],
//! [`ReferenceSpec`], [`ConstraintSpec`], [`LawSpec`]; the kinds are the variant
//! names in snake case):
//!
//! * `[plant]`: `cartesian_robot` (exact step) or `damped_robot` (RK4);
//! * `[nominal]`: `impedance` (with `external_force` = `zero`, `constant`,
//!   `piecewise_linear`) or `pd`;
//! * `[reference]`: `circle`, `constant` or `piecewise_linear`;
//! * `[[constraint]]` and `[[variant.constraint]]`: `plane`, `ball`, `obstacle`;
//! * `[[law]]`: `nominal`, `standard`, `euler`, `novel`, `cbf_qp`.
//!
//! Planes on the Cartesian robot use the exact linear model; every other
//! combination goes through the library's automatic differentiation.
//!
//! ```toml
//! name = "wall"
//! sampling_interval = 0.001   # T_A, s
//! end_time = 2.0              # T_end, s
//! gamma = -18.0               # for every constraint without its own
//!
//! [plant]
//! kind = "cartesian_robot"
//! mass = [15.0, 15.0, 15.0]   # diagonal of M, kg
//!
//! [nominal]
//! kind = "impedance"
//! stiffness = [600.0, 600.0, 600.0]
//! damping = [80.0, 80.0, 80.0]
//!
//! [reference]
//! kind = "constant"
//! position = [0.8, 0.3, 0.0]
//!
//! [[constraint]]              # normal^T q + offset <= 0: here x1 <= 0.70
//! kind = "plane"
//! normal = [1.0, 0.0, 0.0]
//! offset = -0.70
//!
//! [[variant]]
//! name = "base"
//!
//! [[law]]
//! kind = "novel"
//! ```

use crate::error::{ScenarioError, SimError};
use crate::monitor::{ConstraintMonitor, ModelMonitor, PlaneMonitor};
use crate::nominal::{ExternalForce, Impedance, NominalController, Pd};
use crate::plant::{CartesianRobot, ControlAffinePlant, DampedRobot, Plant};
use crate::reference::{Circle, Constant, PiecewiseLinear, Reference};
use crate::simulation::{
    Controller, Simulation, MAX_INTER_SAMPLE_POINTS, MAX_SAMPLES, MIN_INTER_SAMPLE_POINTS,
};
use invariance_control::{
    AutoDiffConstraints, CbfQpLaw, ChatteringReductionLaw, ConstraintFunctions, ConstraintModel,
    CorrectiveLaw, EulerLookAheadLaw, InvarianceFilter, LinearConstraint, LinearConstraints,
    MechanicalSystem, RelativeDegreeSearch, Scalar, StandardLaw,
};
use nalgebra::DMatrix;
use serde::de::{DeserializeOwned, Error as _};
use serde::{Deserialize, Deserializer};
use std::fmt::Debug;
use std::path::{Path, PathBuf};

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
    /// State at `t = 0`, `(q, q')`; default: at rest at `y_des(0)`.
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
}

/// The plant (SPEC 7).
#[derive(Clone, Debug, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum PlantSpec {
    /// `M q'' = u` with diagonal `M` (44), exact zero-order-hold step.
    CartesianRobot {
        /// Diagonal of `M`, kg; its length is the number of axes.
        mass: Vec<f64>,
    },
    /// `m_j q_j'' = u_j - d_j q_j' - c_j q_j'^3`, integrated by RK4 on sub-steps;
    /// constraints through the library's automatic differentiation.
    DampedRobot {
        /// Masses, kg.
        mass: Vec<f64>,
        /// Viscous coefficients `d_j`, Ns/m.
        viscous: Vec<f64>,
        /// Cubic drag coefficients `c_j`, Ns^3/m^3.
        cubic: Vec<f64>,
        /// RK4 steps between consecutive inter-sample points.
        substeps: usize,
    },
}

impl PlantSpec {
    /// Number of axes `p` (output dimension and input dimension).
    pub fn axes(&self) -> usize {
        match self {
            PlantSpec::CartesianRobot { mass } | PlantSpec::DampedRobot { mass, .. } => mass.len(),
        }
    }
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

/// A constraint `h(x) <= 0`.
#[derive(Clone, Debug, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ConstraintSpec {
    /// The plane `normal^T q + offset <= 0` in position space (relative degree 2).
    Plane {
        /// Normal in position space.
        normal: Vec<f64>,
        /// Offset.
        offset: f64,
        /// Controller parameter `gamma < 0`; default: the scenario's `gamma`.
        gamma: Option<f64>,
    },
    /// Stay inside the ball `||q - centre|| <= radius`:
    /// `h = ||q - centre||^2 - radius^2` (relative degree 2 away from the centre).
    Ball {
        /// Centre, one entry per axis.
        centre: Vec<f64>,
        /// Radius > 0, m.
        radius: f64,
        /// Controller parameter `gamma < 0`; default: the scenario's `gamma`.
        gamma: Option<f64>,
    },
    /// Stay outside the ball `||q - centre|| >= radius` (an obstacle):
    /// `h = radius^2 - ||q - centre||^2`.
    Obstacle {
        /// Centre, one entry per axis.
        centre: Vec<f64>,
        /// Radius > 0, m.
        radius: f64,
        /// Controller parameter `gamma < 0`; default: the scenario's `gamma`.
        gamma: Option<f64>,
    },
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
}

/// A law to compare. Adding a law means adding a variant here and its
/// constructor in [`LawSpec::build`].
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum LawSpec {
    /// No filter: `u = u_no`.
    Nominal {},
    /// Standard invariance control (SPEC 3).
    Standard {},
    /// The reconstruction of \[9\] (SPEC 5).
    Euler {
        /// `alpha_1`, default 0.25 (Table I).
        #[serde(default = "default_alpha_1")]
        alpha_1: f64,
        /// `alpha_2`, default 0.75 (Table I).
        #[serde(default = "default_alpha_2")]
        alpha_2: f64,
        /// `k`, default 50 (Table I).
        #[serde(default = "default_k")]
        k: f64,
    },
    /// The chattering-reduction law (SPEC 4).
    Novel {},
    /// A control-barrier-function QP baseline with exponential barrier conditions
    /// (the library's `CbfQpLaw`): the pole `-lambda` of every barrier condition.
    CbfQp {
        /// Pole location `lambda > 0`, rad/s; keep `lambda T_A` well below 1.
        lambda: f64,
        /// Keep one QP solver between samples (the library's `reusing_solver`);
        /// default false, a new solver per sample.
        #[serde(default)]
        reuse_solver: bool,
    },
}

fn default_alpha_1() -> f64 {
    0.25
}
fn default_alpha_2() -> f64 {
    0.75
}
fn default_k() -> f64 {
    50.0
}

impl LawSpec {
    /// The law's name in reports and file names.
    pub fn name(&self) -> &'static str {
        match self {
            LawSpec::Nominal {} => "nominal",
            LawSpec::Standard {} => "standard",
            LawSpec::Euler { .. } => "euler",
            LawSpec::Novel {} => "novel",
            LawSpec::CbfQp { .. } => "cbf_qp",
        }
    }

    /// The corrective law, or `None` for `nominal`.
    ///
    /// # Errors
    /// The library's parameter checks.
    pub fn build(&self) -> Result<Option<Box<dyn CorrectiveLaw>>, SimError> {
        Ok(match *self {
            LawSpec::Nominal {} => None,
            LawSpec::Standard {} => Some(Box::new(StandardLaw::new())),
            LawSpec::Euler {
                alpha_1,
                alpha_2,
                k,
            } => Some(Box::new(EulerLookAheadLaw::with_parameters(
                alpha_1, alpha_2, k,
            )?)),
            LawSpec::Novel {} => Some(Box::new(ChatteringReductionLaw::new())),
            LawSpec::CbfQp {
                lambda,
                reuse_solver,
            } => {
                let law = CbfQpLaw::new(lambda)?;
                Some(Box::new(if reuse_solver {
                    law.reusing_solver()
                } else {
                    law
                }))
            }
        })
    }
}

/// Reads a table `{ kind = "name", fields... }` as the variant `name` of `T`.
///
/// Serde's internally tagged enums buffer the table and lose the field names in
/// type errors; re-reading the table as the externally tagged `{ name = {...} }`
/// keeps them ("invalid type: ..., expected f64 in `radius`").
fn tagged_value<T: DeserializeOwned>(mut table: toml::Table) -> Result<T, String> {
    let kind = match table.remove("kind") {
        Some(toml::Value::String(kind)) => kind,
        Some(other) => return Err(format!("`kind` must be a string, got {other}")),
        None => return Err("missing field `kind`".to_string()),
    };
    let mut wrapper = toml::Table::new();
    wrapper.insert(kind, toml::Value::Table(table));
    toml::Value::Table(wrapper)
        .try_into()
        .map_err(|e: toml::de::Error| e.to_string().trim_end().replace('\n', " "))
}

fn tagged<'de, D: Deserializer<'de>, T: DeserializeOwned>(d: D) -> Result<T, D::Error> {
    tagged_value(toml::Table::deserialize(d)?).map_err(D::Error::custom)
}

fn tagged_option<'de, D: Deserializer<'de>, T: DeserializeOwned>(
    d: D,
) -> Result<Option<T>, D::Error> {
    tagged(d).map(Some)
}

fn tagged_items<'de, D: Deserializer<'de>, T: DeserializeOwned>(
    d: D,
    what: &str,
) -> Result<Vec<T>, D::Error> {
    Vec::<toml::Table>::deserialize(d)?
        .into_iter()
        .enumerate()
        .map(|(i, table)| {
            tagged_value(table).map_err(|e| D::Error::custom(format!("{what}[{i}]: {e}")))
        })
        .collect()
}

fn tagged_laws<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<LawSpec>, D::Error> {
    tagged_items(d, "law")
}

fn tagged_constraints<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<ConstraintSpec>, D::Error> {
    tagged_items(d, "constraint")
}

/// Position constraints written once for automatic differentiation.
#[derive(Clone, Debug)]
struct PositionConstraints {
    constraints: Vec<Constraint>,
}

impl ConstraintFunctions for PositionConstraints {
    fn count(&self) -> usize {
        self.constraints.len()
    }

    fn constraint<D: Scalar>(&self, i: usize, x: &[D]) -> D {
        let squared_distance = |centre: &[f64]| {
            let mut d2 = D::from(0.0);
            for (j, &c) in centre.iter().enumerate() {
                let e = x[j] - c;
                d2 += e * e;
            }
            d2
        };
        match &self.constraints[i] {
            Constraint::Plane(plane) => {
                let mut h = D::from(plane.offset);
                for (j, &n) in plane.normal.iter().enumerate() {
                    h += x[j] * n;
                }
                h
            }
            Constraint::Ball { centre, radius, .. } => squared_distance(centre) - radius * radius,
            Constraint::Obstacle { centre, radius, .. } => {
                -squared_distance(centre) + radius * radius
            }
        }
    }
}

/// A checked scenario, ready to run.
#[derive(Clone, Debug)]
pub struct Scenario {
    path: PathBuf,
    file: ScenarioFile,
}

/// One constraint of a variant after checking, with its `gamma`.
#[derive(Clone, Debug, PartialEq)]
pub enum Constraint {
    /// `normal^T q + offset <= 0`.
    Plane(LinearConstraint),
    /// `||q - centre||^2 - radius^2 <= 0`.
    Ball {
        /// Centre.
        centre: Vec<f64>,
        /// Radius.
        radius: f64,
        /// Controller parameter.
        gamma: f64,
    },
    /// `radius^2 - ||q - centre||^2 <= 0`.
    Obstacle {
        /// Centre.
        centre: Vec<f64>,
        /// Radius.
        radius: f64,
        /// Controller parameter.
        gamma: f64,
    },
}

impl Constraint {
    /// The controller parameter `gamma`.
    pub fn gamma(&self) -> f64 {
        match self {
            Constraint::Plane(p) => p.gamma,
            Constraint::Ball { gamma, .. } | Constraint::Obstacle { gamma, .. } => *gamma,
        }
    }
}

/// One variant after checking: its name and all its constraints.
#[derive(Clone, Debug)]
pub struct Variant {
    /// Name.
    pub name: String,
    /// Shared and own constraints, in file order (shared first): the order of
    /// `h1, h2, ...` in every report.
    pub constraints: Vec<Constraint>,
    /// The planes among them, for the figures and the exact linear model.
    pub planes: Vec<LinearConstraint>,
}

impl Variant {
    /// True when every constraint is a plane.
    pub fn is_linear(&self) -> bool {
        self.planes.len() == self.constraints.len()
    }
}

impl Scenario {
    /// Reads and checks `path`.
    ///
    /// # Errors
    /// [`ScenarioError`] naming the file, the field and the value.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|error| ScenarioError::Read {
            file: path.to_path_buf(),
            error,
        })?;
        Self::from_toml(&text, path)
    }

    /// Parses and checks `text`; `path` only names the file in errors.
    ///
    /// # Errors
    /// [`ScenarioError`] naming the file, the field and the value.
    pub fn from_toml(text: &str, path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        let path = path.as_ref().to_path_buf();
        let file: ScenarioFile = toml::from_str(text).map_err(|e| ScenarioError::Parse {
            file: path.clone(),
            message: e.to_string().trim_end().to_string(),
        })?;
        let scenario = Self { path, file };
        scenario.validate()?;
        // Build every model and law once, so that `check` finds what running would.
        for variant in scenario.variants() {
            scenario
                .constraint_model(&variant)
                .map_err(|error| scenario.build_error(&variant, error))?;
        }
        scenario
            .simulation()
            .map_err(|error| ScenarioError::Build {
                file: scenario.path.clone(),
                variant: "(all)".into(),
                error,
            })?;
        Ok(scenario)
    }

    fn build_error(&self, variant: &Variant, error: SimError) -> ScenarioError {
        ScenarioError::Build {
            file: self.path.clone(),
            variant: variant.name.clone(),
            error,
        }
    }

    /// The file the scenario came from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The file as parsed.
    pub fn file(&self) -> &ScenarioFile {
        &self.file
    }

    /// The scenario's name.
    pub fn name(&self) -> &str {
        &self.file.name
    }

    /// The laws, in file order.
    pub fn laws(&self) -> &[LawSpec] {
        &self.file.laws
    }

    /// The variants with all their constraints, in file order.
    pub fn variants(&self) -> Vec<Variant> {
        let default_gamma = self.file.gamma.unwrap_or(f64::NAN);
        let convert = |c: &ConstraintSpec| match c {
            ConstraintSpec::Plane {
                normal,
                offset,
                gamma,
            } => Constraint::Plane(LinearConstraint::new(
                normal.clone(),
                *offset,
                gamma.unwrap_or(default_gamma),
            )),
            ConstraintSpec::Ball {
                centre,
                radius,
                gamma,
            } => Constraint::Ball {
                centre: centre.clone(),
                radius: *radius,
                gamma: gamma.unwrap_or(default_gamma),
            },
            ConstraintSpec::Obstacle {
                centre,
                radius,
                gamma,
            } => Constraint::Obstacle {
                centre: centre.clone(),
                radius: *radius,
                gamma: gamma.unwrap_or(default_gamma),
            },
        };
        self.file
            .variants
            .iter()
            .map(|v| {
                let constraints: Vec<Constraint> = self
                    .file
                    .constraints
                    .iter()
                    .chain(&v.constraints)
                    .map(convert)
                    .collect();
                let planes = constraints
                    .iter()
                    .filter_map(|c| match c {
                        Constraint::Plane(p) => Some(p.clone()),
                        _ => None,
                    })
                    .collect();
                Variant {
                    name: v.name.clone(),
                    constraints,
                    planes,
                }
            })
            .collect()
    }

    /// The plant, nominal controller, reference and timing shared by every run.
    ///
    /// # Errors
    /// The constructors' checks (already passed by a checked scenario).
    pub fn simulation(&self) -> Result<Simulation, SimError> {
        let f = &self.file;
        let plant: Box<dyn Plant> = match &f.plant {
            PlantSpec::CartesianRobot { mass } => Box::new(CartesianRobot::diagonal(mass)?),
            PlantSpec::DampedRobot {
                mass,
                viscous,
                cubic,
                substeps,
            } => Box::new(ControlAffinePlant::new(
                DampedRobot::new(mass.clone(), viscous.clone(), cubic.clone())?,
                mass.len(),
                *substeps,
            )?),
        };
        let nominal: Box<dyn NominalController> = match &f.nominal {
            NominalSpec::Impedance {
                stiffness,
                damping,
                external_force,
            } => {
                let force = match external_force {
                    None | Some(ForceSpec::Zero {}) => ExternalForce::Zero,
                    Some(ForceSpec::Constant { force }) => ExternalForce::Constant(force.clone()),
                    Some(ForceSpec::PiecewiseLinear { times, forces }) => {
                        ExternalForce::PiecewiseLinear(PiecewiseLinear::new(
                            times.clone(),
                            forces.clone(),
                        )?)
                    }
                };
                Box::new(Impedance::new(stiffness.clone(), damping.clone(), force)?)
            }
            NominalSpec::Pd {
                proportional,
                derivative,
            } => Box::new(Pd::new(proportional.clone(), derivative.clone())?),
        };
        let reference: Box<dyn Reference> = match &f.reference {
            ReferenceSpec::Circle {
                centre,
                radius,
                duration,
            } => Box::new(Circle::new(centre.clone(), *radius, *duration)?),
            ReferenceSpec::Constant { position } => Box::new(Constant::new(position.clone())),
            ReferenceSpec::PiecewiseLinear { times, positions } => {
                Box::new(PiecewiseLinear::new(times.clone(), positions.clone())?)
            }
        };
        let initial_state = match &f.initial_state {
            Some(x) => x.clone(),
            None => {
                let p = reference.dim();
                let mut position = vec![0.0; p];
                let mut velocity = vec![0.0; p];
                reference.sample(0.0, &mut position, &mut velocity);
                position.extend(std::iter::repeat_n(0.0, p));
                position
            }
        };
        Ok(Simulation {
            plant,
            nominal,
            reference,
            sampling_interval: f.sampling_interval,
            end_time: f.end_time,
            initial_state,
            inter_sample_points: f.inter_sample_points.unwrap_or(MIN_INTER_SAMPLE_POINTS),
        })
    }

    /// The constraint model of `variant` for the scenario's plant.
    ///
    /// # Errors
    /// The library's model checks (e.g. an empty admissible set).
    pub fn constraint_model(
        &self,
        variant: &Variant,
    ) -> Result<Box<dyn ConstraintModel>, SimError> {
        let functions = PositionConstraints {
            constraints: variant.constraints.clone(),
        };
        let gammas: Vec<f64> = variant.constraints.iter().map(Constraint::gamma).collect();
        let probe = self.probe_state()?;
        let search = RelativeDegreeSearch::default();
        match &self.file.plant {
            PlantSpec::CartesianRobot { mass } => {
                let mass = DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(mass));
                if variant.is_linear() {
                    Ok(Box::new(LinearConstraints::mechanical(
                        &mass,
                        &variant.planes,
                    )?))
                } else {
                    let system = MechanicalSystem::new(&mass)?;
                    Ok(Box::new(AutoDiffConstraints::new(
                        system, functions, &gammas, &probe, search,
                    )?))
                }
            }
            PlantSpec::DampedRobot {
                mass,
                viscous,
                cubic,
                ..
            } => {
                let robot = DampedRobot::new(mass.clone(), viscous.clone(), cubic.clone())?;
                Ok(Box::new(AutoDiffConstraints::new(
                    robot, functions, &gammas, &probe, search,
                )?))
            }
        }
    }

    /// The state at which relative degrees are found: the initial state, moved off
    /// any symmetry point (a ball's centre, where `a = 0`) by 1 mm per axis.
    fn probe_state(&self) -> Result<Vec<f64>, SimError> {
        let mut probe = self.simulation()?.initial_state;
        let p = self.file.plant.axes();
        for q in probe.iter_mut().take(p) {
            *q += 1e-3;
        }
        Ok(probe)
    }

    /// The monitor of the constraint values of `variant`, for the metrics.
    ///
    /// # Errors
    /// [`SimError::DimensionMismatch`] for planes that do not fit the plant.
    pub fn monitor(&self, variant: &Variant) -> Result<Box<dyn ConstraintMonitor>, SimError> {
        if variant.is_linear() {
            Ok(Box::new(PlaneMonitor::new(
                self.file.plant.axes(),
                &variant.planes,
            )?))
        } else {
            Ok(Box::new(ModelMonitor::new(
                self.constraint_model(variant)?,
            )?))
        }
    }

    /// The controller for `law` on `variant`: no filter for `nominal`, else an
    /// invariance filter with a fresh constraint model.
    ///
    /// # Errors
    /// As [`Scenario::constraint_model`] and [`LawSpec::build`].
    pub fn controller(&self, variant: &Variant, law: &LawSpec) -> Result<Controller, SimError> {
        Ok(match law.build()? {
            None => Controller::Nominal,
            Some(law) => Controller::Filter(Box::new(InvarianceFilter::new(
                self.constraint_model(variant)?,
                law,
            )?)),
        })
    }

    fn invalid(
        &self,
        field: impl Into<String>,
        value: impl Debug,
        reason: impl Into<String>,
    ) -> ScenarioError {
        ScenarioError::Invalid {
            file: self.path.clone(),
            field: field.into(),
            value: format!("{value:?}"),
            reason: reason.into(),
        }
    }

    fn check_vector(
        &self,
        field: &str,
        v: &[f64],
        len: usize,
        positive: bool,
    ) -> Result<(), ScenarioError> {
        if v.len() != len {
            return Err(self.invalid(
                field,
                v,
                format!("must have {len} entries (one per axis of the plant)"),
            ));
        }
        if v.iter().any(|x| !x.is_finite()) {
            return Err(self.invalid(field, v, "entries must be finite"));
        }
        if positive && v.iter().any(|&x| x < 0.0) {
            return Err(self.invalid(field, v, "entries must be >= 0"));
        }
        Ok(())
    }

    fn check_times(&self, field: &str, times: &[f64]) -> Result<(), ScenarioError> {
        if times.is_empty() {
            return Err(self.invalid(field, times, "must not be empty"));
        }
        if times.iter().any(|t| !(t.is_finite() && *t >= 0.0)) {
            return Err(self.invalid(field, times, "times must be finite and >= 0"));
        }
        if times.windows(2).any(|w| w[1] <= w[0]) {
            return Err(self.invalid(field, times, "times must be strictly increasing"));
        }
        Ok(())
    }

    fn check_points(
        &self,
        field: &str,
        times: &[f64],
        points: &[Vec<f64>],
        len: usize,
    ) -> Result<(), ScenarioError> {
        if points.len() != times.len() {
            return Err(self.invalid(
                field,
                points,
                format!("must have one entry per time ({})", times.len()),
            ));
        }
        for (j, p) in points.iter().enumerate() {
            self.check_vector(&format!("{field}[{j}]"), p, len, false)?;
        }
        Ok(())
    }

    fn check_gamma(&self, field: &str, gamma: f64) -> Result<(), ScenarioError> {
        if gamma < 0.0 && gamma.is_finite() {
            Ok(())
        } else {
            Err(self.invalid(field, gamma, "gamma must be finite and < 0"))
        }
    }

    fn check_constraint(
        &self,
        field: &str,
        c: &ConstraintSpec,
        p: usize,
    ) -> Result<(), ScenarioError> {
        match c {
            ConstraintSpec::Plane {
                normal,
                offset,
                gamma,
            } => {
                self.check_vector(&format!("{field}.normal"), normal, p, false)?;
                if normal.iter().all(|&v| v == 0.0) {
                    return Err(self.invalid(
                        format!("{field}.normal"),
                        normal,
                        "must not be zero",
                    ));
                }
                if !offset.is_finite() {
                    return Err(self.invalid(format!("{field}.offset"), offset, "must be finite"));
                }
                self.check_constraint_gamma(field, *gamma)
            }
            ConstraintSpec::Ball {
                centre,
                radius,
                gamma,
            }
            | ConstraintSpec::Obstacle {
                centre,
                radius,
                gamma,
            } => {
                self.check_vector(&format!("{field}.centre"), centre, p, false)?;
                if !(radius.is_finite() && *radius > 0.0) {
                    return Err(self.invalid(
                        format!("{field}.radius"),
                        radius,
                        "must be finite and > 0",
                    ));
                }
                self.check_constraint_gamma(field, *gamma)
            }
        }
    }

    fn check_constraint_gamma(&self, field: &str, gamma: Option<f64>) -> Result<(), ScenarioError> {
        match (gamma, self.file.gamma) {
            (Some(g), _) => self.check_gamma(&format!("{field}.gamma"), g),
            (None, Some(_)) => Ok(()),
            (None, None) => Err(self.invalid(
                format!("{field}.gamma"),
                "missing",
                "set gamma on the constraint or at the top of the file",
            )),
        }
    }

    fn validate(&self) -> Result<(), ScenarioError> {
        let f = &self.file;
        if f.name.trim().is_empty() {
            return Err(self.invalid("name", &f.name, "must not be empty"));
        }
        for (field, value) in [
            ("sampling_interval", f.sampling_interval),
            ("end_time", f.end_time),
        ] {
            if !(value > 0.0 && value.is_finite()) {
                return Err(self.invalid(field, value, "must be a finite time > 0 s"));
            }
        }
        let ratio = f.end_time / f.sampling_interval;
        if ratio < 1.0 || (ratio - ratio.round()).abs() > 1e-6 * ratio.max(1.0) {
            return Err(self.invalid(
                "end_time",
                f.end_time,
                format!(
                    "must be a whole number (>= 1) of sampling intervals of {} s",
                    f.sampling_interval
                ),
            ));
        }
        if ratio > MAX_SAMPLES as f64 {
            return Err(self.invalid(
                "end_time",
                f.end_time,
                format!(
                    "gives {ratio:.0} samples of {} s; at most {MAX_SAMPLES} per run",
                    f.sampling_interval
                ),
            ));
        }
        if let Some(g) = f.gamma {
            self.check_gamma("gamma", g)?;
        }
        if let Some(points) = f.inter_sample_points {
            if points > MAX_INTER_SAMPLE_POINTS {
                return Err(self.invalid(
                    "inter_sample_points",
                    points,
                    format!("must be at most {MAX_INTER_SAMPLE_POINTS}"),
                ));
            }
            if points < MIN_INTER_SAMPLE_POINTS {
                return Err(self.invalid(
                    "inter_sample_points",
                    points,
                    format!("must be at least {MIN_INTER_SAMPLE_POINTS} (SPEC 7)"),
                ));
            }
        }
        let p = f.plant.axes();
        let mass = match &f.plant {
            PlantSpec::CartesianRobot { mass } | PlantSpec::DampedRobot { mass, .. } => mass,
        };
        if mass.is_empty() || mass.iter().any(|m| !(m.is_finite() && *m > 0.0)) {
            return Err(self.invalid(
                "plant.mass",
                mass,
                "must list at least one finite mass > 0 kg",
            ));
        }
        if let PlantSpec::DampedRobot {
            viscous,
            cubic,
            substeps,
            ..
        } = &f.plant
        {
            self.check_vector("plant.viscous", viscous, p, true)?;
            self.check_vector("plant.cubic", cubic, p, true)?;
            if *substeps == 0 {
                return Err(self.invalid("plant.substeps", substeps, "must be at least 1"));
            }
        }
        match &f.nominal {
            NominalSpec::Impedance {
                stiffness,
                damping,
                external_force,
            } => {
                self.check_vector("nominal.stiffness", stiffness, p, true)?;
                self.check_vector("nominal.damping", damping, p, true)?;
                match external_force {
                    None | Some(ForceSpec::Zero {}) => {}
                    Some(ForceSpec::Constant { force }) => {
                        self.check_vector("nominal.external_force.force", force, p, false)?
                    }
                    Some(ForceSpec::PiecewiseLinear { times, forces }) => {
                        self.check_times("nominal.external_force.times", times)?;
                        self.check_points("nominal.external_force.forces", times, forces, p)?;
                    }
                }
            }
            NominalSpec::Pd {
                proportional,
                derivative,
            } => {
                self.check_vector("nominal.proportional", proportional, p, true)?;
                self.check_vector("nominal.derivative", derivative, p, true)?;
            }
        }
        match &f.reference {
            ReferenceSpec::Circle {
                centre,
                radius,
                duration,
            } => {
                if p < 2 {
                    return Err(self.invalid(
                        "reference.kind",
                        "circle",
                        "a circle needs a plant with at least 2 axes",
                    ));
                }
                self.check_vector("reference.centre", centre, p, false)?;
                if !(radius.is_finite() && *radius >= 0.0) {
                    return Err(self.invalid(
                        "reference.radius",
                        radius,
                        "must be finite and >= 0",
                    ));
                }
                if !(duration.is_finite() && *duration > 0.0) {
                    return Err(self.invalid(
                        "reference.duration",
                        duration,
                        "must be a finite time > 0 s",
                    ));
                }
            }
            ReferenceSpec::Constant { position } => {
                self.check_vector("reference.position", position, p, false)?
            }
            ReferenceSpec::PiecewiseLinear { times, positions } => {
                self.check_times("reference.times", times)?;
                self.check_points("reference.positions", times, positions, p)?;
            }
        }
        if let Some(x) = &f.initial_state {
            if x.len() != 2 * p {
                return Err(self.invalid(
                    "initial_state",
                    x,
                    format!("must have {} entries: positions then velocities", 2 * p),
                ));
            }
            self.check_vector("initial_state", x, 2 * p, false)?;
        }
        for (i, c) in f.constraints.iter().enumerate() {
            self.check_constraint(&format!("constraint[{i}]"), c, p)?;
        }
        if f.variants.is_empty() {
            return Err(self.invalid("variant", "[]", "add at least one [[variant]] with a name"));
        }
        for (i, v) in f.variants.iter().enumerate() {
            let field = format!("variant[{i}].name");
            if v.name.is_empty()
                || !v
                    .name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
            {
                return Err(self.invalid(
                    field,
                    &v.name,
                    "must be letters, digits, '-', '_' or '.' (it names output files)",
                ));
            }
            if f.variants[..i].iter().any(|w| w.name == v.name) {
                return Err(self.invalid(field, &v.name, "names must be unique"));
            }
            for (j, c) in v.constraints.iter().enumerate() {
                self.check_constraint(&format!("variant[{i}].constraint[{j}]"), c, p)?;
            }
            if f.constraints.len() + v.constraints.len() == 0 {
                return Err(self.invalid(
                    format!("variant[{i}].constraint"),
                    "[]",
                    "the variant has no constraint at all",
                ));
            }
        }
        if f.laws.is_empty() {
            return Err(self.invalid("law", "[]", "add at least one [[law]] with a kind"));
        }
        for (i, law) in f.laws.iter().enumerate() {
            if f.laws[..i].iter().any(|other| other.name() == law.name()) {
                return Err(self.invalid(
                    format!("law[{i}].kind"),
                    law.name(),
                    "each law may appear once",
                ));
            }
            match law.build() {
                Ok(_) => {}
                Err(SimError::Control(invariance_control::Error::InvalidParameter {
                    name,
                    value,
                    reason,
                })) => {
                    let field = match name {
                        "alpha_1 + alpha_2" => format!("law[{i}].alpha_1 + law[{i}].alpha_2"),
                        _ => format!("law[{i}].{name}"),
                    };
                    return Err(self.invalid(field, value, reason));
                }
                Err(e) => return Err(self.invalid(format!("law[{i}]"), law, e.to_string())),
            }
        }
        Ok(())
    }
}
