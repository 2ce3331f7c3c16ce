//! The plant kind `robot`: an arm (a serial chain or a tree with a fixed base) from a
//! URDF or MJCF file ([`crate::arm`]) whose constraints are the robot kinds' rows of
//! the library's `RobotConstraints`.
//!
//! ```toml
//! [plant]
//! kind = "robot"
//! urdf = "../robots/panda/panda.urdf"   # relative to the scenario file; or
//! # mjcf = "../robots/panda/panda.xml"  # exactly one of urdf and mjcf
//! tool = "panda_tcp"                    # default: the model's default tool
//! configuration = [0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785]   # q(0) and posture
//! damping = [0.5, 0.5, 0.5, 0.5, 0.2, 0.2, 0.2]   # default: the file's, Nms/rad
//! substeps = 1                          # RK4 steps between inter-sample points
//! effort_limits = true                  # default: the file's efforts bound the torques
//! lock = { finger_joint = 0.02 }        # joints held at positions (rad or m)
//! accept_nonphysical_inertia = true     # default false
//! ```
//!
//! The file is read with the robot crate's loader (`Model::load_urdf_file`,
//! `Model::load_mjcf_file`) and its `LoadOptions`: `lock` holds the named joints at
//! the given positions (the model then has the remaining joints, in file order, and
//! `configuration` and `damping` have one entry per remaining joint);
//! `accept_nonphysical_inertia = true` loads a file whose inertia tensors have a
//! negative principal moment or break the triangle inequality, and every link so
//! accepted is one line of [`crate::Scenario::warnings`].
//!
//! The plant and the filter's model both carry the file's joint armature (in
//! `M(q)`) and its viscous damping `D q'` (URDF `<dynamics damping>`, MJCF joint
//! `damping`); a `damping = [...]` of the scenario replaces the file's damping in
//! both.
//!
//! The file's effort limits (URDF `<limit effort>`; MJCF motor `ctrlrange` times
//! `gear`, `forcerange` or the joint's `actuatorfrcrange`) are the input box
//! `|tau_j| <= effort_j` of every variant whose file sets no `input_limits` (a joint
//! without one has none); write `effort_limits = false` for an unbounded arm
//! (SPEC 10.4).
//!
//! On a robot, `plane` constrains the tool point (`normal` has 3 entries), and
//! `box`, `keep_out_sphere`, `keep_out_spheres`, `joint_limits`,
//! `joint_velocity_limits` and `orientation_cone` are available; `ball` and
//! `obstacle` (functions of a Cartesian position state) are not. A keep-out
//! sphere's obstacle may move, `obstacle_motion = [{ knots, coefficients }, x3]`
//! (per base axis, added to `obstacle_centre`; SPEC 11), and `keep_out_spheres`
//! takes one such entry per obstacle in `obstacle_motions`.
//! Either may be known to the filter only from measurements, `perceived = { ... }`
//! (SPEC 13, [`super::super::perceived`]): the centre and motion are the truth the
//! monitor keeps, and the measured centre and velocity are set at the obstacle's
//! rows ([`PlantKind::first_rows`] counts them: a box adds 6, joint limits two
//! per joint).
//!
//! When the plant is not the model (SPEC 14): a `[true_plant]` may carry a payload,
//! scaled link inertias and joint friction the model lacks, and a law may declare
//! a `payload` or `relative_inertia` model error ([`super::super::true_plant`]).

use super::super::check::Check;
use super::super::constraints::{Arm, ArmConstraints, Shape};
use super::super::model::VariantModel;
use super::super::true_plant::{sum_of_bounds, ModelErrorSpec, OneOrMany, TruePlantSpec};
use super::super::variant::Variant;
use super::kind::PlantKind;
use crate::arm::{ArmDynamics, RobotArm};
use crate::error::{ScenarioError, SimError};
use crate::perturbation::{JointFriction, RigidBodyPlant, TrueConstraintModel};
use crate::plant::Plant;
use invariance_control::{InputLimits, ModelErrorBound, RobotConstraints};
use invariance_robot::{
    FrameId, InertialParameterError, LoadOptions, Model, PayloadError, RobotError,
};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A robot arm from URDF or MJCF; see the module docs.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// The URDF file, relative to the scenario file (or `mjcf`).
    pub urdf: Option<PathBuf>,
    /// The MJCF file, relative to the scenario file (or `urdf`).
    pub mjcf: Option<PathBuf>,
    /// Tool frame (a link name: URDF link, MJCF body or site); default: the
    /// model's default tool.
    pub tool: Option<String>,
    /// Joint configuration at `t = 0` and posture of the null-space control, rad.
    pub configuration: Vec<f64>,
    /// Viscous joint damping per joint, Nms/rad; default: the robot file's.
    pub damping: Option<Vec<f64>>,
    /// RK4 steps between consecutive inter-sample points; default 1.
    pub substeps: Option<usize>,
    /// The file's effort limits as the input box when the file sets no
    /// `input_limits`; default true.
    pub effort_limits: Option<bool>,
    /// Joints held at positions (rad or m), by name: `LoadOptions::locked`.
    pub lock: Option<BTreeMap<String, f64>>,
    /// Accept non-physical inertia tensors with a warning; default false.
    pub accept_nonphysical_inertia: Option<bool>,
    /// The model, loaded by [`PlantKind::load`] when the file is read.
    #[serde(skip)]
    pub model: Option<Arc<Model>>,
    /// The loader's warnings, one line each, for [`crate::Scenario::warnings`].
    #[serde(skip)]
    pub load_warnings: Vec<String>,
}

/// The model of a spec whose `load` failed: never built, `check` says why.
fn unloaded() -> SimError {
    SimError::InvalidParameter {
        name: "plant.urdf",
        value: f64::NAN,
        reason: "the robot model is not loaded",
    }
}

/// The format of a robot file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Format {
    Urdf,
    Mjcf,
}

impl Format {
    /// The scenario field that names a file of this format.
    fn field(self) -> &'static str {
        match self {
            Format::Urdf => "plant.urdf",
            Format::Mjcf => "plant.mjcf",
        }
    }

    /// The format's name in messages.
    fn name(self) -> &'static str {
        match self {
            Format::Urdf => "URDF",
            Format::Mjcf => "MJCF",
        }
    }
}

impl RobotSpec {
    /// The robot file with its format: exactly one of `urdf` and `mjcf`.
    fn file(&self) -> Option<(Format, &Path)> {
        match (&self.urdf, &self.mjcf) {
            (Some(path), None) => Some((Format::Urdf, path)),
            (None, Some(path)) => Some((Format::Mjcf, path)),
            _ => None,
        }
    }

    /// The field naming the robot file (`plant.urdf` when the file names none or
    /// both) and the path as written.
    fn file_field(&self) -> (&'static str, Option<&Path>) {
        match self.file() {
            Some((format, path)) => (format.field(), Some(path)),
            None => ("plant.urdf", self.urdf.as_deref()),
        }
    }

    /// The error of a field that needs the model, when the model is missing.
    fn no_model(&self, check: &Check<'_>, error: &SimError) -> ScenarioError {
        let (field, path) = self.file_field();
        check.invalid(field, path, error.to_string())
    }

    /// The loader's options of the file's `lock` and `accept_nonphysical_inertia`.
    fn load_options(&self) -> LoadOptions {
        let options = LoadOptions::default().with_locked(
            self.lock
                .iter()
                .flatten()
                .map(|(joint, value)| (joint.clone(), *value)),
        );
        if self.accept_nonphysical_inertia == Some(true) {
            options.accepting_nonphysical_inertia()
        } else {
            options
        }
    }

    /// The loaded model.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] before [`PlantKind::load`].
    pub fn model(&self) -> Result<&Arc<Model>, SimError> {
        self.model.as_ref().ok_or_else(unloaded)
    }

    /// The tool frame.
    ///
    /// # Errors
    /// An unknown tool name, or no model.
    pub fn tool(&self) -> Result<FrameId, SimError> {
        let model = self.model()?;
        Ok(match &self.tool {
            Some(name) => model.frame_id(name)?,
            None => model.default_tool(),
        })
    }

    /// The arm the robot kinds constrain.
    ///
    /// # Errors
    /// As [`RobotSpec::model`] and [`RobotSpec::tool`].
    pub fn arm(&self) -> Result<Arm<'_>, SimError> {
        Ok(Arm {
            model: self.model()?,
            tool: self.tool()?,
        })
    }

    /// The filter's model of the arm: the file's armature and damping, the
    /// scenario's `damping` instead of the file's when it gives one.
    ///
    /// # Errors
    /// No model; a `damping` list that does not fit it.
    pub fn dynamics(&self) -> Result<ArmDynamics, SimError> {
        let dynamics = ArmDynamics::new(self.model()?.clone());
        match &self.damping {
            Some(d) => dynamics.with_damping(d.clone()),
            None => Ok(dynamics),
        }
    }

    /// The constraint set of `variant`, each constraint's rows in file order,
    /// with the kind of each row.
    ///
    /// # Errors
    /// The library's checks of each row, unknown links, a kind of the position
    /// plants only.
    pub fn constraint_set(
        &self,
        variant: &Variant,
    ) -> Result<(ArmConstraints, Vec<&'static str>), SimError> {
        self.constraint_set_on(self.dynamics()?, variant)
    }

    /// The constraint set of `variant` on `dynamics` (the model's, or the true
    /// plant's for the model error metrics).
    fn constraint_set_on(
        &self,
        dynamics: ArmDynamics,
        variant: &Variant,
    ) -> Result<(ArmConstraints, Vec<&'static str>), SimError> {
        self.constraint_rows_on(dynamics, variant, &mut Vec::new())
    }

    /// [`RobotSpec::constraint_set_on`], with the first row of every constraint
    /// pushed on `first_rows`.
    fn constraint_rows_on(
        &self,
        dynamics: ArmDynamics,
        variant: &Variant,
        first_rows: &mut Vec<usize>,
    ) -> Result<(ArmConstraints, Vec<&'static str>), SimError> {
        let arm = self.arm()?;
        let mut set = RobotConstraints::new(dynamics)?;
        let mut kinds = Vec::new();
        for c in &variant.constraints {
            first_rows.push(set.constraints().len());
            let kind = c.shape.robot().ok_or(SimError::InvalidParameter {
                name: "constraint kind",
                value: f64::NAN,
                reason: "ball and obstacle need a Cartesian plant; use keep_out_sphere",
            })?;
            set = kind.add_rows(set, &arm, c.gamma)?;
            kinds.resize(set.constraints().len(), c.shape.kind_name());
        }
        Ok((set, kinds))
    }
}

impl PlantKind for RobotSpec {
    fn axes(&self) -> usize {
        3
    }

    fn is_robot(&self) -> bool {
        true
    }

    fn input_dim(&self) -> usize {
        self.model.as_ref().map_or(0, |m| m.dof())
    }

    fn default_input_limits(&self) -> Result<Option<InputLimits>, SimError> {
        if self.effort_limits == Some(false) {
            return Ok(None);
        }
        // An effort of 0 means "not given": no limit on that joint.
        let efforts = self.model()?.effort_box();
        if efforts.is_unbounded() {
            return Ok(None);
        }
        Ok(Some(InputLimits::new(efforts.lower, efforts.upper)?))
    }

    fn state_dim(&self) -> usize {
        2 * self.model.as_ref().map_or(0, |m| m.dof())
    }

    /// Loads the URDF or MJCF file, resolved against the directory of `scenario`,
    /// with the joints of `lock` held and, if asked, non-physical inertias accepted;
    /// keeps the loader's warnings.
    fn load(&mut self, check: &Check<'_>, scenario: &Path) -> Result<(), ScenarioError> {
        let (format, file) = match (&self.urdf, &self.mjcf) {
            (Some(_), Some(mjcf)) => {
                return Err(check.invalid(
                    "plant.mjcf",
                    mjcf,
                    "give exactly one robot file: urdf or mjcf, not both",
                ))
            }
            (None, None) => {
                return Err(check.invalid(
                    "plant.urdf",
                    "missing",
                    "give the robot file: urdf = \"...\" or mjcf = \"...\"",
                ))
            }
            (Some(urdf), None) => (Format::Urdf, urdf),
            (None, Some(mjcf)) => (Format::Mjcf, mjcf),
        };
        let path = scenario
            .parent()
            .unwrap_or_else(|| Path::new(""))
            .join(file);
        let options = self.load_options();
        let loaded = match format {
            Format::Urdf => Model::load_urdf_file(&path, &options),
            Format::Mjcf => Model::load_mjcf_file(&path, &options),
        };
        let loaded = loaded.map_err(|e| match e {
            RobotError::InvalidLock { ref joint, .. } => {
                let field = format!("plant.lock.{joint}");
                match self.lock.as_ref().and_then(|l| l.get(joint)) {
                    Some(value) => check.invalid(field, value, e.to_string()),
                    None => check.invalid(field, joint, e.to_string()),
                }
            }
            RobotError::NoMovingJoints => match &self.lock {
                Some(lock) if !lock.is_empty() => check.invalid("plant.lock", lock, e.to_string()),
                _ => check.invalid(format.field(), file, e.to_string()),
            },
            e => check.invalid(format.field(), file, e.to_string()),
        })?;
        self.load_warnings = loaded
            .warnings
            .iter()
            .map(|w| format!("{} {}: {w}", format.field(), file.display()))
            .collect();
        self.model = Some(Arc::new(loaded.model));
        Ok(())
    }

    fn load_warnings(&self) -> Vec<String> {
        self.load_warnings.clone()
    }

    fn check(&self, check: &Check<'_>) -> Result<(), ScenarioError> {
        let model = self.model().map_err(|e| self.no_model(check, &e))?;
        let format = self.file().map_or(Format::Urdf, |(format, _)| format);
        let n = model.dof();
        if let Err(e) = self.tool() {
            return Err(check.invalid("plant.tool", &self.tool, e.to_string()));
        }
        check.vector("plant.configuration", &self.configuration, n, false)?;
        for (j, (q, joint)) in self.configuration.iter().zip(model.joints()).enumerate() {
            if *q < joint.limits.lower || *q > joint.limits.upper {
                return Err(check.invalid(
                    format!("plant.configuration[{j}]"),
                    q,
                    format!(
                        "must lie within the {} limits [{}, {}] of joint {}",
                        format.name(),
                        joint.limits.lower,
                        joint.limits.upper,
                        joint.name
                    ),
                ));
            }
        }
        if let Some(d) = &self.damping {
            check.vector("plant.damping", d, n, true)?;
        }
        if self.substeps == Some(0) {
            return Err(check.invalid("plant.substeps", 0, "must be at least 1"));
        }
        Ok(())
    }

    fn check_constraint(
        &self,
        shape: &Shape,
        at: &str,
        check: &Check<'_>,
    ) -> Result<(), ScenarioError> {
        let arm = self.arm().map_err(|e| self.no_model(check, &e))?;
        shape.check_on_arm(&arm, at, check)
    }

    fn plant(&self) -> Result<Box<dyn Plant>, SimError> {
        let arm = RobotArm::new(
            self.model()?.clone(),
            self.tool()?,
            self.substeps.unwrap_or(1),
        )?;
        Ok(Box::new(match &self.damping {
            Some(d) => arm.with_damping(d.clone())?,
            None => arm,
        }))
    }

    fn constraint_model(
        &self,
        variant: &Variant,
        _probe: &[f64],
    ) -> Result<VariantModel, SimError> {
        let (set, kinds) = self.constraint_set(variant)?;
        Ok(VariantModel::new(set, kinds))
    }

    /// Counted as the constraint set is built: a box adds 6 rows, joint limits
    /// two per joint, `keep_out_spheres` one per link and obstacle.
    fn first_rows(&self, variant: &Variant) -> Result<Vec<usize>, SimError> {
        let mut first_rows = Vec::new();
        self.constraint_rows_on(self.dynamics()?, variant, &mut first_rows)?;
        Ok(first_rows)
    }

    fn initial_state(&self) -> Option<Vec<f64>> {
        let mut x = self.configuration.clone();
        x.extend(std::iter::repeat_n(0.0, self.configuration.len()));
        Some(x)
    }

    // The plant that is not the model (SPEC 14): payload, inertias, friction.

    fn check_true_plant(
        &self,
        truth: &TruePlantSpec,
        at: &str,
        check: &Check<'_>,
    ) -> Result<(), ScenarioError> {
        let takes = [
            "payload",
            "inertia_scale",
            "viscous",
            "coulomb",
            "friction_velocity",
        ];
        truth.check_common(check, at, self.input_dim(), "robot", &takes)?;
        self.true_model(truth)
            .map(|_| ())
            .map_err(|e| check.invalid(at.to_string(), format_args!("{truth}"), e.to_string()))
    }

    fn true_plant(&self, truth: &TruePlantSpec) -> Result<Box<dyn Plant>, SimError> {
        if !truth.changes_dynamics() {
            return self.plant();
        }
        let (viscous, coulomb, velocity) = truth.friction(self.input_dim());
        let dynamics = JointFriction::new(self.true_dynamics(truth)?, viscous, coulomb, velocity)?;
        Ok(Box::new(RigidBodyPlant::new(
            dynamics,
            self.tool()?.index(),
            self.substeps.unwrap_or(1),
        )?))
    }

    fn true_constraint_model(
        &self,
        variant: &Variant,
        _probe: &[f64],
        truth: &TruePlantSpec,
    ) -> Result<Option<TrueConstraintModel>, SimError> {
        if !truth.changes_dynamics() {
            return Ok(None);
        }
        let (viscous, coulomb, velocity) = truth.friction(self.input_dim());
        let (set, kinds) = self.constraint_set_on(self.true_dynamics(truth)?, variant)?;
        let model = VariantModel::new(set, kinds).instance();
        Ok(Some(
            TrueConstraintModel::new(model).with_friction(viscous, coulomb, velocity)?,
        ))
    }

    fn model_error_bound(
        &self,
        spec: &ModelErrorSpec,
        rows: usize,
    ) -> Result<Box<dyn ModelErrorBound>, SimError> {
        robot_model_error(self.model()?, self.damping()?, spec, rows)
    }
}

impl RobotSpec {
    /// The true plant's rigid bodies: the model's links scaled by
    /// `inertia_scale`, then the payload added.
    ///
    /// # Errors
    /// An unknown link, values out of range.
    fn true_model(&self, truth: &TruePlantSpec) -> Result<Model, SimError> {
        let model = self.model()?;
        let mut truth_model = (**model).clone();
        if let Some(scale) = &truth.inertia_scale {
            let scale = scale
                .values(model.dof())
                .map_err(|_| SimError::DimensionMismatch {
                    what: "true_plant.inertia_scale (one factor, or one per joint)",
                    expected: model.dof(),
                    got: match scale {
                        OneOrMany::Many(v) => v.len(),
                        OneOrMany::One(_) => 1,
                    },
                })?;
            truth_model = truth_model.with_scaled_inertias(&scale)?;
        }
        if let Some(payload) = &truth.payload {
            let frame = model.frame_id(&payload.link)?;
            truth_model = truth_model.with_payload(frame, payload.mass, payload.point)?;
        }
        Ok(truth_model)
    }

    /// The true plant's dynamics without the friction it adds: its own rigid
    /// bodies with the model's armature and damping.
    fn true_dynamics(&self, truth: &TruePlantSpec) -> Result<ArmDynamics, SimError> {
        ArmDynamics::new(Arc::new(self.true_model(truth)?)).with_damping(self.damping()?)
    }

    /// The damping of the filter's model: the scenario's, or the file's.
    fn damping(&self) -> Result<Vec<f64>, SimError> {
        Ok(self.dynamics()?.damping().to_vec())
    }
}

/// The bound a law's `model_error` declares for a robot `model` whose filter
/// model has the joint damping `damping` in its drift (SPEC 14.4, 14.6): the
/// payload range and the relative inertia error on the robot, plus the sources
/// every plant takes, summed. Scenario files and the Python `Filter` build it
/// here.
///
/// # Errors
/// An unknown link, values out of range, a payload without `point` or both
/// corners, or no source.
pub fn robot_model_error(
    model: &Arc<Model>,
    damping: Vec<f64>,
    spec: &ModelErrorSpec,
    rows: usize,
) -> Result<Box<dyn ModelErrorBound>, SimError> {
    let mut bounds = spec.common_bounds(rows)?;
    if let Some(payload) = &spec.payload {
        let (lower, upper) = payload.corners().map_err(|_| SimError::InvalidParameter {
            name: "model_error.payload",
            value: f64::NAN,
            reason: "give either `point` or both `lower` and `upper`",
        })?;
        let frame = model.frame_id(&payload.link)?;
        let bound = PayloadError::new(model.clone(), frame, payload.mass, lower, upper)?
            .with_damping(damping.clone())?;
        bounds.push(Box::new(bound));
    }
    if let Some(rho) = spec.relative_inertia {
        let bound = InertialParameterError::new(model.clone(), rho)?.with_damping(damping)?;
        bounds.push(Box::new(bound));
    }
    sum_of_bounds(bounds, rows)
}
