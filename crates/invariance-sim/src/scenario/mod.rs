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
//! [`ReferenceSpec`], [`Shape`], [`LawSpec`]): `[plant]`, `[nominal]` (with its
//! `external_force`), `[reference]`, `[[constraint]]` and `[[variant.constraint]]`,
//! `[[law]]`. Each type's `KINDS` lists the names a file writes in `kind =
//! "..."`, and its rustdoc the kinds with their fields; `docs/results.md`
//! documents the format as a whole. The plant kinds and the constraint kinds
//! have one file each (under [`plants`] and [`constraints`]) and one registry
//! line that names them: a constraint kind is a function of the Cartesian
//! position of the position plants ([`PositionKind`]), rows of a robot arm's
//! constraint set ([`RobotKind`]), or both, and a plant refuses the kinds that
//! are not its own with the field and the reason. Constraints may move (SPEC 11):
//! a plane's offset (`motion`) and normal (`normal_motion`), a ball's or an
//! obstacle's centre (`motion`, one per axis), on a `robot` a plane's offset and
//! a keep-out sphere's obstacle (`obstacle_motion`).
//!
//! A ball, an obstacle or a plane of a position plant may be known to the filter
//! only from measurements (SPEC 13): `perceived = { position_noise, velocity_noise,
//! seed, true_acceleration }` ([`perceived`]); its geometry and `motion` stay the
//! truth the metrics judge, and the simulation measures it before every sample.
//! On a `robot`, a `keep_out_sphere`'s obstacle and every obstacle of a
//! `keep_out_spheres` take the same field; the measurement is set at the row the
//! kind has in the arm's constraint set ([`Scenario::perceived`]).
//!
//! An optional `[sweep]` table holds the axes of a sweep ([`crate::sweep`]); a
//! single run ignores it.
//!
//! `input_limits = { lower = [...], upper = [...] }` at the top level or in a
//! `[[variant]]` (which then replaces the file's) bounds the command of every law
//! (SPEC 10); the unfiltered run is clipped to it. For planes on the Cartesian
//! robot or on chains, building the scenario checks whether the box can brake at
//! `gamma` and [`Scenario::warnings`] says where it cannot. A `robot`'s box is its
//! URDF effort limits unless the file sets one or `effort_limits = false`.
//!
//! Planes on the Cartesian robot use the exact linear model; every other
//! combination goes through the library's automatic differentiation, with time as
//! one more state when a constraint moves.
//!
//! The module is split by concern, each part readable alone: the leaves
//! [`check`] (the errors and the field checks every section shares), [`motion`]
//! and `tagged` (reading tables with a `kind`); the sections [`constraints`],
//! [`plants`], [`nominal`], [`mod@reference`], [`laws`] and [`input_limits`], each
//! with its schema, checks and build; [`schema`] (the file's top level),
//! [`validate`] (the checks no section makes), [`variant`] and [`model`] (a
//! variant and its constraint model, built once). A file is parsed, checked and
//! built once, in [`Scenario::from_toml`].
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

pub mod check;
pub mod constraints;
pub mod input_limits;
pub mod laws;
pub mod model;
pub mod motion;
pub mod nominal;
pub mod perceived;
pub mod plants;
pub mod reference;
pub mod schema;
mod tagged;
pub mod true_plant;
pub mod validate;
pub mod variant;

pub use constraints::{
    Arm, Ball, BoxFaces, Constraint, ConstraintSpec, JointLimits, JointVelocityLimits,
    KeepOutSphere, KeepOutSpheres, LinearForm, Obstacle, OrientationCone, Outline, Plane,
    PositionKind, RobotKind, Shape, BOX_FACES,
};
pub use input_limits::InputLimitsSpec;
pub use laws::{LawSpec, UNFILTERED};
pub use model::VariantModel;
pub use motion::{moving_knots, Motion};
pub use nominal::{CartesianImpedanceSpec, ForceSpec, NominalSpec};
pub use perceived::PerceivedSpec;
pub use plants::robot::RobotSpec;
pub use plants::{CartesianRobotSpec, DampedRobotSpec, IntegratorChainSpec, PlantKind, PlantSpec};
pub use reference::ReferenceSpec;
pub use schema::{ScenarioFile, VariantSpec};
pub use true_plant::{ModelErrorSpec, TruePlantSpec};
pub use variant::Variant;

use crate::error::{ScenarioError, SimError};
use crate::monitor::{ConstraintMonitor, ModelMonitor, PlaneMonitor};
use crate::perception::PerceivedConstraint;
use crate::simulation::{Controller, Simulation, Trace, MIN_INTER_SAMPLE_POINTS};
use check::Check;
use invariance_control::{
    ConstraintModel, DynConstraintModel, InvarianceFilter, TightenedConstraints,
};
use std::path::{Path, PathBuf};

/// Samples of the dry run of [`Scenario::dry_run`].
pub const DRY_RUN_SAMPLES: usize = 100;

/// A checked scenario, ready to run: its variants, their constraint models,
/// the initial state and the probe state are built once.
#[derive(Clone, Debug)]
pub struct Scenario {
    path: PathBuf,
    file: ScenarioFile,
    variants: Vec<Variant>,
    /// The constraint model of each variant, in the order of `variants`.
    models: Vec<VariantModel>,
    initial_state: Vec<f64>,
    probe: Vec<f64>,
    warnings: Vec<String>,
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

    /// Parses, checks and builds `text` once; `path` only names the file in
    /// errors and resolves the files it names. Every model and law is built here,
    /// so that `check` finds what running would build.
    ///
    /// # Errors
    /// [`ScenarioError`] naming the file, the field and the value.
    pub fn from_toml(text: &str, path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        let path = path.as_ref().to_path_buf();
        let mut file: ScenarioFile = toml::from_str(text).map_err(|e| ScenarioError::Parse {
            file: path.clone(),
            message: e.to_string().trim_end().to_string(),
        })?;
        let check = Check::new(&path);
        file.plant.kind_mut().load(&check, &path)?;
        validate::validate(&check, &file)?;
        let variants = Self::resolve_variants(&check, &file)?;
        let all = |error| ScenarioError::Build {
            file: path.clone(),
            variant: "(all)".into(),
            error,
        };
        let plant = file
            .plant
            .kind()
            .plant()
            .map_err(|e| check.constructor("plant", &file.plant, &e))?;
        let reference = file.reference.build().map_err(all)?;
        file.nominal.build(&file.plant).map_err(all)?;
        let given = file.initial_state.clone();
        let initial_state = match given.or_else(|| file.plant.kind().initial_state()) {
            Some(x) => x,
            None => {
                let p = reference.dim();
                let mut position = vec![0.0; p];
                let mut velocity = vec![0.0; p];
                reference.sample(0.0, &mut position, &mut velocity);
                position.extend(std::iter::repeat_n(
                    0.0,
                    plant.state_dim().saturating_sub(p),
                ));
                position
            }
        };
        // The state at which relative degrees are found: the initial state, moved
        // off any symmetry point (a ball's centre, where `a = 0`) by 1 mm per axis.
        let mut probe = initial_state.clone();
        for q in probe.iter_mut().take(plant.output_dim()) {
            *q += 1e-3;
        }
        let build_error = |variant: &Variant, error| ScenarioError::Build {
            file: path.clone(),
            variant: variant.name.clone(),
            error,
        };
        let models = variants
            .iter()
            .map(|v| {
                file.plant
                    .kind()
                    .constraint_model(v, &probe)
                    .map_err(|e| build_error(v, e))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let mut scenario = Self {
            path,
            file,
            variants,
            models,
            initial_state,
            probe,
            warnings: Vec::new(),
        };
        for variant in &scenario.variants {
            let check = Check::new(&scenario.path);
            scenario.check_model_errors(&check, variant)?;
        }
        let mut warnings = scenario.file.plant.kind().load_warnings();
        warnings.extend(laws::deprecation_warnings(text));
        for variant in &scenario.variants {
            warnings.extend(
                scenario
                    .braking_warnings(variant)
                    .map_err(|error| scenario.build_error(variant, error))?,
            );
        }
        scenario.warnings = warnings;
        Ok(scenario)
    }

    /// What the input limits of `variant` cannot do (SPEC 10.3): for linear
    /// constraints without drift, each constraint alone or set meeting at a
    /// corner that cannot brake at its `gamma` inside the box, with the `gamma`
    /// that would fit; for other models, that the check happens at run time.
    /// Every law's declared model error builds on `variant` (SPEC 14): its
    /// sources fit the plant (a bound that grows with the command needs no input
    /// limits: the filter evaluates it at its command, SPEC 14.6).
    fn check_model_errors(
        &self,
        check: &Check<'_>,
        variant: &Variant,
    ) -> Result<(), ScenarioError> {
        for (i, law) in self.file.laws.iter().enumerate() {
            let Some(spec) = law.model_error() else {
                continue;
            };
            let at = format!("law[{i}].model_error");
            let rows = self
                .constraint_model(variant)
                .and_then(|m| Ok(m.outputs()?.len()))
                .map_err(|e| self.build_error(variant, e))?;
            if let Err(e) = self.file.plant.kind().model_error_bound(spec, rows) {
                return Err(check.invalid(at, format_args!("{spec}"), e.to_string()));
            }
        }
        Ok(())
    }

    fn braking_warnings(&self, variant: &Variant) -> Result<Vec<String>, SimError> {
        let Some(limits) = &variant.input_limits else {
            return Ok(Vec::new());
        };
        let name = &variant.name;
        let model = match self.file.plant.kind().linear_model(variant) {
            Some(model) => model?,
            None => {
                return Ok(vec![format!(
                    "variant `{name}`: braking at gamma inside the input limits is not checked \
                     before the run for these constraints; the filter reports a shortfall at \
                     run time (solution `missed`)"
                )])
            }
        };
        let check = match model.braking_reachability(limits) {
            Ok(check) => check,
            Err(invariance_control::Error::InvalidModel { reason, .. }) => {
                return Ok(vec![format!(
                    "variant `{name}`: braking at gamma is not checked before the run: {reason}"
                )])
            }
            Err(e) => return Err(e.into()),
        };
        let label = |set: &[usize]| {
            set.iter()
                .map(|i| format!("h{}", i + 1))
                .collect::<Vec<_>>()
                .join(" and ")
        };
        let mut warnings: Vec<String> = check
            .unreachable
            .iter()
            .map(|miss| {
                let gammas: Vec<String> = miss
                    .constraints
                    .iter()
                    .zip(&miss.reachable_gammas)
                    .map(|(i, g)| format!("h{} {g:.4}", i + 1))
                    .collect();
                let together = if miss.constraints.len() > 1 {
                    " together (their boundaries meet on the admissible set)"
                } else {
                    " alone"
                };
                format!(
                    "variant `{name}`: {}{together} cannot brake at gamma inside the input \
                     limits: at most {:.4} times gamma ({})",
                    label(&miss.constraints),
                    miss.scale,
                    gammas.join(", ")
                )
            })
            .collect();
        if !check.is_reachable() {
            let proposed: Vec<String> = check
                .proposed_gammas
                .iter()
                .enumerate()
                .map(|(i, g)| match g {
                    Some(g) => format!("h{} {g:.4}", i + 1),
                    None => format!("h{} none", i + 1),
                })
                .collect();
            warnings.push(format!(
                "variant `{name}`: gammas the box can give at every corner: {}",
                proposed.join(", ")
            ));
        }
        Ok(warnings)
    }

    /// The warnings found when the scenario was built: what the plant's files were
    /// accepted with (a robot file's non-physical inertias), law kinds written with a
    /// deprecated name, what the input limits of each variant cannot brake (SPEC
    /// 10.3). `invctl check` and `invctl run` print them.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// The constraints of every variant with their `gamma` (own, else the file's).
    fn resolve_variants(
        check: &Check<'_>,
        f: &ScenarioFile,
    ) -> Result<Vec<Variant>, ScenarioError> {
        let resolve = |at: String, c: &ConstraintSpec| {
            Ok(Constraint {
                shape: c.shape.clone(),
                gamma: check.constraint_gamma(&at, c.gamma, f.gamma)?,
            })
        };
        f.variants
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let shared = f
                    .constraints
                    .iter()
                    .enumerate()
                    .map(|(j, c)| resolve(format!("constraint[{j}]"), c));
                let own = v
                    .constraints
                    .iter()
                    .enumerate()
                    .map(|(j, c)| resolve(format!("variant[{i}].constraint[{j}]"), c));
                let constraints = shared
                    .chain(own)
                    .collect::<Result<Vec<_>, ScenarioError>>()?;
                let planes = constraints.iter().filter_map(Constraint::plane).collect();
                // Checked by `validate` already; built here once.
                let inputs = f.plant.kind().input_dim();
                let input_limits = match (&v.input_limits, &f.input_limits) {
                    (Some(own), _) => {
                        Some(own.build(check, &format!("variant[{i}].input_limits"), inputs)?)
                    }
                    (None, Some(shared)) => Some(shared.build(check, "input_limits", inputs)?),
                    (None, None) => f
                        .plant
                        .kind()
                        .default_input_limits()
                        .map_err(|e| check.invalid("plant", "effort limits", e.to_string()))?,
                };
                let true_plant = match (&v.true_plant, &f.true_plant) {
                    (Some(own), _) => {
                        let at = format!("variant[{i}].true_plant");
                        f.plant.kind().check_true_plant(own, &at, check)?;
                        Some(own.clone())
                    }
                    (None, Some(shared)) => {
                        f.plant
                            .kind()
                            .check_true_plant(shared, "true_plant", check)?;
                        Some(shared.clone())
                    }
                    (None, None) => None,
                };
                Ok(Variant {
                    name: v.name.clone(),
                    constraints,
                    planes,
                    input_limits,
                    true_plant,
                })
            })
            .collect()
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
        self.variants.clone()
    }

    /// The plant, nominal controller, reference and timing shared by every run.
    ///
    /// # Errors
    /// The constructors' checks (already passed by a checked scenario).
    pub fn simulation(&self) -> Result<Simulation, SimError> {
        let f = &self.file;
        Ok(Simulation {
            plant: f.plant.kind().plant()?,
            nominal: f.nominal.build(&f.plant)?,
            reference: f.reference.build()?,
            sampling_interval: f.sampling_interval,
            end_time: f.end_time,
            initial_state: self.initial_state.clone(),
            inter_sample_points: f.inter_sample_points.unwrap_or(MIN_INTER_SAMPLE_POINTS),
            actuation_delay: false,
            measurement_noise: None,
            truth: None,
            perceived: Vec::new(),
        })
    }

    /// The simulation of `variant`: [`Scenario::simulation`] with the variant's
    /// true plant (SPEC 14) where it differs from the model: the plant with its
    /// own parameters and the constraints on it (for the model error metrics),
    /// the actuation delay and the measurement noise; and the measurements of
    /// the constraints the filter knows only from a sensor (`perceived`, SPEC 13).
    ///
    /// # Errors
    /// As [`Scenario::simulation`], the true plant's constructors and
    /// [`Variant::perceived`].
    pub fn simulation_for(&self, variant: &Variant) -> Result<Simulation, SimError> {
        let mut simulation = self.simulation()?;
        simulation.perceived = self.perceived(variant)?;
        let Some(truth) = &variant.true_plant else {
            return Ok(simulation);
        };
        let kind = self.file.plant.kind();
        if truth.changes_dynamics() {
            simulation.plant = kind.true_plant(truth)?;
            simulation.truth = kind.true_constraint_model(variant, &self.probe, truth)?;
        }
        simulation.actuation_delay = truth.actuation_delay.unwrap_or(false);
        simulation.measurement_noise = truth.noise()?;
        Ok(simulation)
    }

    /// The measurements the simulation gives the filter's model of `variant`
    /// before every sample (SPEC 13): one per measured row, at that row of the
    /// variant's constraint model on the scenario's plant (a robot kind may add
    /// several rows; [`Variant::perceived_on`]).
    ///
    /// # Errors
    /// The library's checks of the rows; as [`Variant::perceived_on`].
    pub fn perceived(&self, variant: &Variant) -> Result<Vec<PerceivedConstraint>, SimError> {
        let plant = self.file.plant.kind();
        variant.perceived_on(&plant.first_rows(variant)?, plant.is_robot())
    }

    /// The model of `variant` built with the scenario when it is one of its
    /// variants as they are, else built now.
    fn variant_model(&self, variant: &Variant) -> Result<VariantModel, SimError> {
        let built = self
            .variants
            .iter()
            .position(|v| v.name == variant.name && v.constraints == variant.constraints);
        match built.and_then(|i| self.models.get(i)) {
            Some(model) => Ok(model.clone()),
            None => self
                .file
                .plant
                .kind()
                .constraint_model(variant, &self.probe),
        }
    }

    /// The constraint model of `variant` for the scenario's plant: a copy of the
    /// one built with the scenario.
    ///
    /// # Errors
    /// The library's model checks (e.g. an empty admissible set), for a variant
    /// that is not the scenario's.
    pub fn constraint_model(&self, variant: &Variant) -> Result<DynConstraintModel, SimError> {
        self.variant_model(variant).map(|m| m.instance())
    }

    /// The kind (as in `kind = "..."`) of every row of the constraint model of
    /// `variant`: one per constraint unless a kind adds several rows.
    ///
    /// # Errors
    /// As [`Scenario::constraint_model`].
    pub fn row_kinds(&self, variant: &Variant) -> Result<Vec<&'static str>, SimError> {
        self.variant_model(variant).map(|m| m.row_kinds().to_vec())
    }

    /// The monitor of the constraint values of `variant`, for the metrics: planes
    /// alone on a mechanical state, else the constraint model.
    ///
    /// # Errors
    /// [`SimError::DimensionMismatch`] for planes that do not fit the plant, and
    /// as [`Scenario::constraint_model`].
    pub fn monitor(&self, variant: &Variant) -> Result<Box<dyn ConstraintMonitor>, SimError> {
        let plant = self.file.plant.kind();
        if variant.is_linear() && plant.state_dim() == 2 * plant.axes() {
            Ok(Box::new(
                PlaneMonitor::new(plant.axes(), &variant.planes)?.with_motions(variant.motions()),
            ))
        } else {
            Ok(Box::new(ModelMonitor::new(
                self.constraint_model(variant)?,
            )?))
        }
    }

    /// The arm metrics of a run of `variant` ([`crate::arm::ArmMetrics`]), for a
    /// robot plant; `None` for the other plants.
    ///
    /// # Errors
    /// As [`crate::arm::ArmMetrics::new`].
    pub fn arm_metrics(
        &self,
        variant: &Variant,
        trace: &Trace,
    ) -> Result<Option<crate::arm::ArmMetrics>, SimError> {
        let Some(robot) = self.file.plant.robot() else {
            return Ok(None);
        };
        let effort = robot
            .model()?
            .joints()
            .iter()
            .map(|j| j.limits.effort)
            .collect();
        let kinds = self.row_kinds(variant)?;
        crate::arm::ArmMetrics::new(trace, effort, &kinds).map(Some)
    }

    /// The controller for `law` on `variant`: no filter for the unfiltered run
    /// (its command clipped to the variant's input limits, if any), else an
    /// invariance filter with its own copy of the constraint model (tightened by
    /// the file's `constraint_margin`, if any) and the input limits, and the law's
    /// declared model error (SPEC 14.1) and, on a variant whose plant applies
    /// every command one sample late, the prediction through that delay when the
    /// law asks for it (SPEC 14.3).
    ///
    /// # Errors
    /// As [`Scenario::constraint_model`] and [`LawSpec::build`], and the model
    /// error bound's checks.
    pub fn controller(&self, variant: &Variant, law: &LawSpec) -> Result<Controller, SimError> {
        let law_spec = law;
        let limits = variant.input_limits.clone();
        Ok(match (law.build()?, limits) {
            (None, None) => Controller::Unfiltered,
            (None, Some(limits)) => Controller::Saturating(limits),
            (Some(law), limits) => {
                let model = self.constraint_model(variant)?;
                // The margin tightens the filter's model only; the monitor judges
                // the constraints themselves (SPEC 12).
                let model: DynConstraintModel = match self.file.constraint_margin {
                    Some(margin) if margin > 0.0 => {
                        DynConstraintModel::new(TightenedConstraints::uniform(model, margin)?)
                    }
                    _ => model,
                };
                let rows = model.outputs()?.len();
                let mut filter = InvarianceFilter::new(model, law)?;
                filter.set_input_limits(limits)?;
                if let Some(spec) = law_spec.model_error() {
                    let bound = self.file.plant.kind().model_error_bound(spec, rows)?;
                    filter = filter.with_model_error(bound);
                }
                // The law's `actuation_delay = true` tells the filter the
                // plant's delay: it predicts through one sample (SPEC 14.3) on the
                // variants whose plant delays, and on the others runs as it is.
                let delayed = variant
                    .true_plant
                    .as_ref()
                    .is_some_and(|t| t.actuation_delay == Some(true));
                if law_spec.actuation_delay() && delayed {
                    filter = filter.with_actuation_delay();
                }
                Controller::Filter(Box::new(filter))
            }
        })
    }

    /// Runs `law` on `variant` end to end: simulation, controller and monitor built
    /// fresh (the models copied from the scenario's), `progress` as in
    /// [`Simulation::run`]. `invctl run` runs every (variant, law) pair through
    /// this.
    ///
    /// # Errors
    /// As [`Scenario::simulation`], [`Scenario::controller`], [`Scenario::monitor`]
    /// and [`Simulation::run`].
    pub fn run(
        &self,
        variant: &Variant,
        law: &LawSpec,
        progress: &mut dyn FnMut(usize),
    ) -> Result<Trace, SimError> {
        self.run_until(variant, law, self.file.end_time, progress)
    }

    fn run_until(
        &self,
        variant: &Variant,
        law: &LawSpec,
        end_time: f64,
        progress: &mut dyn FnMut(usize),
    ) -> Result<Trace, SimError> {
        let mut simulation = self.simulation_for(variant)?;
        simulation.end_time = end_time;
        let mut controller = self.controller(variant, law)?;
        let mut monitor = self.monitor(variant)?;
        simulation.run(&mut controller, monitor.as_mut(), progress)
    }

    /// Runs the first [`DRY_RUN_SAMPLES`] samples of every variant with every law,
    /// so that what a run would reject at its start (a command that overflows, a
    /// state that is not finite) is found without running it.
    ///
    /// # Errors
    /// [`ScenarioError::DryRun`] naming the variant, the law and the failure.
    pub fn dry_run(&self) -> Result<(), ScenarioError> {
        let samples = (self.end_time_samples()).min(DRY_RUN_SAMPLES);
        let end_time = samples as f64 * self.file.sampling_interval;
        for variant in &self.variants {
            for law in self.laws() {
                self.run_until(variant, law, end_time, &mut |_| {})
                    .map_err(|error| ScenarioError::DryRun {
                        file: self.path.clone(),
                        variant: variant.name.clone(),
                        law: law.name().to_string(),
                        samples,
                        error: Box::new(error),
                    })?;
            }
        }
        Ok(())
    }

    fn end_time_samples(&self) -> usize {
        (self.file.end_time / self.file.sampling_interval).round() as usize
    }
}
