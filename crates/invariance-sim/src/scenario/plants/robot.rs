//! The plant kind `robot`: a serial arm from a URDF file ([`crate::arm`]) whose
//! constraints are the robot kinds' rows of the library's `RobotConstraints`.
//!
//! ```toml
//! [plant]
//! kind = "robot"
//! urdf = "../robots/panda/panda.urdf"   # relative to the scenario file
//! tool = "panda_hand_tcp"               # default: the URDF's last link
//! configuration = [0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785]   # q(0) and posture
//! damping = [0.5, 0.5, 0.5, 0.5, 0.2, 0.2, 0.2]             # default 0, Nms/rad
//! substeps = 1                          # RK4 steps between inter-sample points
//! effort_limits = true                  # default: the URDF efforts bound the torques
//! ```
//!
//! The URDF effort limits are the input box `|tau_j| <= effort_j` of every variant
//! whose file sets no `input_limits` (a joint with effort 0 has none); write
//! `effort_limits = false` for an unbounded arm (SPEC 10.4).
//!
//! On a robot, `plane` constrains the tool point (`normal` has 3 entries), and
//! `box`, `keep_out_sphere`, `keep_out_spheres`, `joint_limits`,
//! `joint_velocity_limits` and `orientation_cone` are available; `ball` and
//! `obstacle` (functions of a Cartesian position state) are not. A keep-out
//! sphere's obstacle may move, `obstacle_motion = [{ knots, coefficients }, x3]`
//! (per base axis, added to `obstacle_centre`; SPEC 11), and `keep_out_spheres`
//! takes one such entry per obstacle in `obstacle_motions`.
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
use invariance_robot::{FrameId, InertialParameterError, Model, PayloadError};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A serial robot arm from URDF; see the module docs.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// The URDF file, relative to the scenario file.
    pub urdf: PathBuf,
    /// Tool frame (a URDF link name); default: the model's default tool.
    pub tool: Option<String>,
    /// Joint configuration at `t = 0` and posture of the null-space control, rad.
    pub configuration: Vec<f64>,
    /// Viscous joint damping per joint, Nms/rad; default 0.
    pub damping: Option<Vec<f64>>,
    /// RK4 steps between consecutive inter-sample points; default 1.
    pub substeps: Option<usize>,
    /// The URDF effort limits as the input box when the file sets no
    /// `input_limits`; default true.
    pub effort_limits: Option<bool>,
    /// The model, loaded by [`PlantKind::load`] when the file is read.
    #[serde(skip)]
    pub model: Option<Arc<Model>>,
}

/// The model of a spec whose `load` failed: never built, `check` says why.
fn unloaded() -> SimError {
    SimError::InvalidParameter {
        name: "plant.urdf",
        value: f64::NAN,
        reason: "the robot model is not loaded",
    }
}

impl RobotSpec {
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

    fn damping(&self) -> Result<Vec<f64>, SimError> {
        Ok(match &self.damping {
            Some(d) => d.clone(),
            None => vec![0.0; self.model()?.dof()],
        })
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
        let arm = self.arm()?;
        let dynamics = ArmDynamics::new(arm.model.clone(), self.damping()?)?;
        self.constraint_set_on(dynamics, variant)
    }

    /// The constraint set of `variant` on `dynamics` (the model's, or the true
    /// plant's for the model error metrics).
    fn constraint_set_on(
        &self,
        dynamics: ArmDynamics,
        variant: &Variant,
    ) -> Result<(ArmConstraints, Vec<&'static str>), SimError> {
        let arm = self.arm()?;
        let mut set = RobotConstraints::new(dynamics)?;
        let mut kinds = Vec::new();
        for c in &variant.constraints {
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

    fn input_dim(&self) -> usize {
        self.model.as_ref().map_or(0, |m| m.dof())
    }

    fn default_input_limits(&self) -> Result<Option<InputLimits>, SimError> {
        if self.effort_limits == Some(false) {
            return Ok(None);
        }
        // URDF effort 0 means "not given": no limit on that joint.
        let upper: Vec<f64> = self
            .model()?
            .joints()
            .iter()
            .map(|j| {
                if j.limits.effort > 0.0 {
                    j.limits.effort
                } else {
                    f64::INFINITY
                }
            })
            .collect();
        if upper.iter().all(|e| e.is_infinite()) {
            return Ok(None);
        }
        let lower = upper.iter().map(|e| -e).collect();
        Ok(Some(InputLimits::new(lower, upper)?))
    }

    fn state_dim(&self) -> usize {
        2 * self.model.as_ref().map_or(0, |m| m.dof())
    }

    /// Loads the URDF file, resolved against the directory of `scenario`.
    fn load(&mut self, check: &Check<'_>, scenario: &Path) -> Result<(), ScenarioError> {
        let dir = scenario.parent().unwrap_or_else(|| Path::new(""));
        let path = dir.join(&self.urdf);
        let model = Model::from_urdf_file(&path)
            .map_err(|e| check.invalid("plant.urdf", &self.urdf, e.to_string()))?;
        self.model = Some(Arc::new(model));
        Ok(())
    }

    fn check(&self, check: &Check<'_>) -> Result<(), ScenarioError> {
        let model = self
            .model()
            .map_err(|e| check.invalid("plant.urdf", &self.urdf, e.to_string()))?;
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
                        "must lie within the URDF limits [{}, {}] of joint {}",
                        joint.limits.lower, joint.limits.upper, joint.name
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
        let arm = self
            .arm()
            .map_err(|e| check.invalid("plant.urdf", &self.urdf, e.to_string()))?;
        shape.check_on_arm(&arm, at, check)
    }

    fn plant(&self) -> Result<Box<dyn Plant>, SimError> {
        Ok(Box::new(RobotArm::new(
            self.model()?.clone(),
            self.tool()?,
            self.damping()?,
            self.substeps.unwrap_or(1),
        )?))
    }

    fn constraint_model(
        &self,
        variant: &Variant,
        _probe: &[f64],
    ) -> Result<VariantModel, SimError> {
        let (set, kinds) = self.constraint_set(variant)?;
        Ok(VariantModel::new(set, kinds))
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
        let model = self.model()?;
        let mut bounds = spec.common_bounds(rows)?;
        if let Some(payload) = &spec.payload {
            let (lower, upper) = payload.corners().map_err(|_| SimError::InvalidParameter {
                name: "model_error.payload",
                value: f64::NAN,
                reason: "give either `point` or both `lower` and `upper`",
            })?;
            let frame = model.frame_id(&payload.link)?;
            let bound = PayloadError::new(model.clone(), frame, payload.mass, lower, upper)?
                .with_damping(self.damping()?)?;
            bounds.push(Box::new(bound));
        }
        if let Some(rho) = spec.relative_inertia {
            let bound =
                InertialParameterError::new(model.clone(), rho)?.with_damping(self.damping()?)?;
            bounds.push(Box::new(bound));
        }
        sum_of_bounds(bounds, rows)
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

    /// The true plant's dynamics without the friction it adds.
    fn true_dynamics(&self, truth: &TruePlantSpec) -> Result<ArmDynamics, SimError> {
        ArmDynamics::new(Arc::new(self.true_model(truth)?), self.damping()?)
    }
}
