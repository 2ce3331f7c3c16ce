//! The plant kind `robot`: a serial arm from a URDF file ([`crate::arm`]), its
//! constraint kinds on the library's `RobotConstraints` and the checks of both.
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

use super::constraints::{Motion, Shape, BOX_FACES};
use super::plants::PlantKind;
use super::validate::Check;
use super::Variant;
use crate::arm::{ArmDynamics, RobotArm};
use crate::error::{ScenarioError, SimError};
use crate::plant::Plant;
use invariance_control::{
    ConstraintModel, DynConstraintModel, InputLimits, LinkSphere, ObstacleSphere,
    PiecewisePolynomial, RobotConstraints,
};
use invariance_robot::{FrameId, Model};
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
    /// The model, loaded by [`RobotSpec::load`] when the file is read.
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
    /// Loads the URDF file, resolved against the directory of `scenario`.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming `plant.urdf` with the robot crate's message.
    pub fn load(&mut self, check: &Check<'_>, scenario: &Path) -> Result<(), ScenarioError> {
        let dir = scenario.parent().unwrap_or_else(|| Path::new(""));
        let path = dir.join(&self.urdf);
        let model = Model::from_urdf_file(&path)
            .map_err(|e| check.invalid("plant.urdf", &self.urdf, e.to_string()))?;
        self.model = Some(Arc::new(model));
        Ok(())
    }

    /// The loaded model.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] before [`RobotSpec::load`].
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

    fn damping(&self) -> Result<Vec<f64>, SimError> {
        Ok(match &self.damping {
            Some(d) => d.clone(),
            None => vec![0.0; self.model()?.dof()],
        })
    }

    fn link(&self, name: &Option<String>) -> Result<usize, SimError> {
        Ok(match name {
            Some(name) => self.model()?.frame_id(name)?.index(),
            None => self.tool()?.index(),
        })
    }

    /// The constraint set of `variant` with the kind of each of its rows.
    ///
    /// # Errors
    /// The library's checks of each constraint, unknown links.
    pub fn constraint_set(
        &self,
        variant: &Variant,
    ) -> Result<(RobotConstraints<ArmDynamics>, Vec<&'static str>), SimError> {
        let model = self.model()?;
        let mut set = RobotConstraints::new(ArmDynamics::new(model.clone(), self.damping()?)?)?;
        let mut kinds = Vec::new();
        for c in &variant.constraints {
            let g = c.gamma;
            set = match &c.shape {
                Shape::Plane(plane) => {
                    let normal = three(&plane.normal)?;
                    let set =
                        set.with_plane(self.tool()?.index(), [0.0; 3], normal, -plane.offset, g)?;
                    match &plane.motion {
                        // The library's plane is `normal / |normal|`: its motion
                        // is the file's divided by |normal| (SPEC 11).
                        Some(motion) => {
                            let scale = plane.normal.iter().map(|v| v * v).sum::<f64>().sqrt();
                            let coefficients: Vec<Vec<f64>> = motion
                                .coefficients
                                .iter()
                                .map(|c| c.iter().map(|v| v / scale).collect())
                                .collect();
                            let along =
                                PiecewisePolynomial::new(motion.knots.clone(), &coefficients)?;
                            let row = set.relative_degrees().len() - 1;
                            set.with_plane_motion(row, along)?
                        }
                        None => set,
                    }
                }
                Shape::BoxFaces(b) => {
                    let (link, point) = (self.link(&b.link)?, b.point.unwrap_or([0.0; 3]));
                    for (face, name) in BOX_FACES.iter().enumerate() {
                        let keep = b.faces.as_ref().is_none_or(|f| f.iter().any(|f| f == name));
                        if keep {
                            let axis = face / 2;
                            let mut normal = [0.0; 3];
                            let offset = if face % 2 == 0 {
                                normal[axis] = 1.0;
                                b.upper[axis]
                            } else {
                                normal[axis] = -1.0;
                                -b.lower[axis]
                            };
                            set = set.with_plane(link, point, normal, offset, g)?;
                        }
                    }
                    set
                }
                Shape::KeepOutSphere(s) => {
                    set = set.with_keep_out_sphere(
                        LinkSphere {
                            link: self.link(&s.link)?,
                            center: s.point.unwrap_or([0.0; 3]),
                            radius: s.radius,
                        },
                        ObstacleSphere {
                            center: s.obstacle_centre,
                            radius: s.obstacle_radius,
                        },
                        g,
                    )?;
                    match &s.obstacle_motion {
                        Some(motion) => {
                            let row = set.constraints().len() - 1;
                            set.with_obstacle_motion(row, obstacle_motion(motion)?)?
                        }
                        None => set,
                    }
                }
                Shape::KeepOutSpheres(s) => {
                    for name in &s.links {
                        let link = model.frame_id(name)?.index();
                        for (j, o) in s.obstacles.iter().enumerate() {
                            set = set.with_keep_out_sphere(
                                LinkSphere {
                                    link,
                                    center: [0.0; 3],
                                    radius: s.radius,
                                },
                                ObstacleSphere {
                                    center: [o[0], o[1], o[2]],
                                    radius: o[3],
                                },
                                g,
                            )?;
                            if let Some(motion) = s.obstacle_motions.as_ref().and_then(|m| m.get(j))
                            {
                                let row = set.constraints().len() - 1;
                                set = set.with_obstacle_motion(row, obstacle_motion(motion)?)?;
                            }
                        }
                    }
                    set
                }
                Shape::JointLimits(l) => {
                    let margin = l.margin.unwrap_or(0.0);
                    for (j, joint) in model.joints().iter().enumerate() {
                        let (lower, upper) = (joint.limits.lower, joint.limits.upper);
                        if lower.is_finite() || upper.is_finite() {
                            set = set.with_joint_position_limits(
                                j,
                                lower + margin,
                                upper - margin,
                                g,
                            )?;
                        }
                    }
                    set
                }
                Shape::JointVelocityLimits(l) => {
                    let fraction = l.fraction.unwrap_or(1.0);
                    for (j, joint) in model.joints().iter().enumerate() {
                        if joint.limits.velocity > 0.0 {
                            set = set.with_joint_velocity_limit(
                                j,
                                fraction * joint.limits.velocity,
                                g,
                            )?;
                        }
                    }
                    set
                }
                Shape::OrientationCone(o) => {
                    set.with_orientation_cone(self.link(&o.link)?, o.axis, o.direction, o.angle, g)?
                }
                Shape::Ball(_) | Shape::Obstacle(_) => {
                    return Err(SimError::InvalidParameter {
                        name: "constraint kind",
                        value: f64::NAN,
                        reason: "ball and obstacle need a Cartesian plant; use keep_out_sphere",
                    })
                }
            };
            kinds.resize(set.constraints().len(), c.shape.kind_name());
        }
        Ok((set, kinds))
    }

    fn check_link(
        &self,
        check: &Check<'_>,
        field: String,
        name: &Option<String>,
    ) -> Result<(), ScenarioError> {
        self.link(name)
            .map(|_| ())
            .map_err(|e| check.invalid(field, name, e.to_string()))
    }
}

/// The library's obstacle motion from the three per-axis motions of a file.
fn obstacle_motion(motion: &[Motion; 3]) -> Result<[PiecewisePolynomial; 3], SimError> {
    let [x, y, z] = motion;
    Ok([x.polynomial()?, y.polynomial()?, z.polynomial()?])
}

/// Checks the three per-axis motions of an obstacle at `field`
/// (`...obstacle_motion`), each as a plane's `motion`.
fn check_obstacle_motion(
    check: &Check<'_>,
    field: &str,
    motion: &[Motion; 3],
) -> Result<(), ScenarioError> {
    for (axis, m) in motion.iter().enumerate() {
        m.polynomial()
            .map_err(|e| check.invalid(format!("{field}[{axis}]"), m, e.to_string()))?;
    }
    Ok(())
}

fn three(v: &[f64]) -> Result<[f64; 3], SimError> {
    <[f64; 3]>::try_from(v).map_err(|_| SimError::DimensionMismatch {
        what: "plane normal on a robot (the tool point)",
        expected: 3,
        got: v.len(),
    })
}

fn finite(check: &Check<'_>, field: String, v: &[f64], what: &str) -> Result<(), ScenarioError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(check.invalid(field, v, format!("{what} must be finite")))
    }
}

fn non_zero(check: &Check<'_>, field: String, v: &[f64; 3]) -> Result<(), ScenarioError> {
    finite(check, field.clone(), v, "entries")?;
    if v.iter().all(|x| *x == 0.0) {
        return Err(check.invalid(field, v, "must not be zero"));
    }
    Ok(())
}

fn positive(
    check: &Check<'_>,
    field: String,
    value: f64,
    zero_ok: bool,
) -> Result<(), ScenarioError> {
    let ok = value.is_finite() && (value > 0.0 || (zero_ok && value == 0.0));
    if ok {
        Ok(())
    } else {
        let reason = if zero_ok {
            "must be finite and >= 0"
        } else {
            "must be finite and > 0"
        };
        Err(check.invalid(field, value, reason))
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
    ) -> Result<DynConstraintModel, SimError> {
        Ok(DynConstraintModel::new(self.constraint_set(variant)?.0))
    }

    fn initial_state(&self) -> Option<Vec<f64>> {
        let mut x = self.configuration.clone();
        x.extend(std::iter::repeat_n(0.0, self.configuration.len()));
        Some(x)
    }

    fn row_kinds(&self, variant: &Variant) -> Result<Vec<&'static str>, SimError> {
        Ok(self.constraint_set(variant)?.1)
    }

    fn check_constraint(
        &self,
        shape: &Shape,
        at: &str,
        check: &Check<'_>,
    ) -> Result<(), ScenarioError> {
        match shape {
            Shape::Plane(_) => shape.check(3, at, check),
            Shape::Ball(_) | Shape::Obstacle(_) => Err(check.invalid(
                format!("{at}.kind"),
                shape.kind_name(),
                "a function of a Cartesian position state; on a robot use keep_out_sphere",
            )),
            Shape::BoxFaces(b) => {
                self.check_link(check, format!("{at}.link"), &b.link)?;
                finite(
                    check,
                    format!("{at}.point"),
                    &b.point.unwrap_or_default(),
                    "entries",
                )?;
                finite(check, format!("{at}.lower"), &b.lower, "entries")?;
                finite(check, format!("{at}.upper"), &b.upper, "entries")?;
                if b.lower.iter().zip(&b.upper).any(|(l, u)| l >= u) {
                    return Err(check.invalid(
                        format!("{at}.upper"),
                        b.upper,
                        "must exceed lower in every axis",
                    ));
                }
                if let Some(faces) = &b.faces {
                    if let Some(bad) = faces.iter().find(|f| !BOX_FACES.contains(&f.as_str())) {
                        return Err(check.invalid(
                            format!("{at}.faces"),
                            bad,
                            "faces are \"x+\", \"x-\", \"y+\", \"y-\", \"z+\", \"z-\"",
                        ));
                    }
                    if faces.is_empty() {
                        return Err(check.invalid(
                            format!("{at}.faces"),
                            faces,
                            "must not be empty",
                        ));
                    }
                }
                Ok(())
            }
            Shape::KeepOutSphere(s) => {
                self.check_link(check, format!("{at}.link"), &s.link)?;
                finite(
                    check,
                    format!("{at}.point"),
                    &s.point.unwrap_or_default(),
                    "entries",
                )?;
                positive(check, format!("{at}.radius"), s.radius, false)?;
                finite(
                    check,
                    format!("{at}.obstacle_centre"),
                    &s.obstacle_centre,
                    "entries",
                )?;
                positive(
                    check,
                    format!("{at}.obstacle_radius"),
                    s.obstacle_radius,
                    true,
                )?;
                match &s.obstacle_motion {
                    Some(motion) => {
                        check_obstacle_motion(check, &format!("{at}.obstacle_motion"), motion)
                    }
                    None => Ok(()),
                }
            }
            Shape::KeepOutSpheres(s) => {
                if s.links.is_empty() {
                    return Err(check.invalid(
                        format!("{at}.links"),
                        &s.links,
                        "must not be empty",
                    ));
                }
                for (i, link) in s.links.iter().enumerate() {
                    self.check_link(check, format!("{at}.links[{i}]"), &Some(link.clone()))?;
                }
                positive(check, format!("{at}.radius"), s.radius, false)?;
                if s.obstacles.is_empty() {
                    return Err(check.invalid(
                        format!("{at}.obstacles"),
                        &s.obstacles,
                        "must not be empty",
                    ));
                }
                for (i, o) in s.obstacles.iter().enumerate() {
                    let field = format!("{at}.obstacles[{i}]");
                    finite(check, field.clone(), o, "entries")?;
                    if o[3] < 0.0 {
                        return Err(check.invalid(field, o, "the radius (4th entry) must be >= 0"));
                    }
                }
                if let Some(motions) = &s.obstacle_motions {
                    if motions.len() != s.obstacles.len() {
                        return Err(check.invalid(
                            format!("{at}.obstacle_motions"),
                            motions.len(),
                            format!(
                                "needs one entry (three motions) per obstacle: {}",
                                s.obstacles.len()
                            ),
                        ));
                    }
                    for (i, motion) in motions.iter().enumerate() {
                        check_obstacle_motion(
                            check,
                            &format!("{at}.obstacle_motions[{i}]"),
                            motion,
                        )?;
                    }
                }
                Ok(())
            }
            Shape::JointLimits(l) => {
                let margin = l.margin.unwrap_or(0.0);
                positive(check, format!("{at}.margin"), margin, true)?;
                let model = self
                    .model()
                    .map_err(|e| check.invalid("plant.urdf", &self.urdf, e.to_string()))?;
                if model
                    .joints()
                    .iter()
                    .any(|j| j.limits.upper - j.limits.lower <= 2.0 * margin)
                {
                    return Err(check.invalid(
                        format!("{at}.margin"),
                        margin,
                        "leaves no room between the URDF limits of some joint",
                    ));
                }
                Ok(())
            }
            Shape::JointVelocityLimits(l) => {
                let fraction = l.fraction.unwrap_or(1.0);
                if !(fraction > 0.0 && fraction <= 1.0) {
                    return Err(check.invalid(
                        format!("{at}.fraction"),
                        fraction,
                        "must lie in (0, 1]",
                    ));
                }
                Ok(())
            }
            Shape::OrientationCone(o) => {
                self.check_link(check, format!("{at}.link"), &o.link)?;
                non_zero(check, format!("{at}.axis"), &o.axis)?;
                non_zero(check, format!("{at}.direction"), &o.direction)?;
                if !(o.angle > 0.0 && o.angle < std::f64::consts::PI) {
                    return Err(check.invalid(
                        format!("{at}.angle"),
                        o.angle,
                        "must lie in (0, pi) rad",
                    ));
                }
                Ok(())
            }
        }
    }
}

/// The nominal kind `cartesian_impedance` ([`crate::arm::CartesianImpedance`]):
///
/// ```toml
/// [nominal]
/// kind = "cartesian_impedance"
/// stiffness = [800.0, 800.0, 800.0]   # K_p, N/m
/// damping = [80.0, 80.0, 80.0]        # D_p, Ns/m
/// rotational_stiffness = 20.0         # K_r, Nm/rad (default 0)
/// rotational_damping = 2.0            # D_r, Nms/rad (default 0)
/// tool_axis = [0.0, 0.0, 1.0]         # in tool coordinates (default z)
/// axis_direction = [0.0, 0.0, -1.0]   # base coordinates (default down)
/// null_space_stiffness = 5.0          # K_n, Nm/rad (default 0)
/// null_space_damping = 2.0            # D_n, Nms/rad (default 0)
/// ```
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CartesianImpedanceSpec {
    /// Diagonal of `K_p`, N/m.
    pub stiffness: Vec<f64>,
    /// Diagonal of `D_p`, Ns/m.
    pub damping: Vec<f64>,
    /// `K_r`, Nm/rad.
    pub rotational_stiffness: Option<f64>,
    /// `D_r`, Nms/rad.
    pub rotational_damping: Option<f64>,
    /// Tool axis held along `axis_direction`, tool coordinates.
    pub tool_axis: Option<[f64; 3]>,
    /// Base-frame direction of the tool axis.
    pub axis_direction: Option<[f64; 3]>,
    /// `K_n`, Nm/rad: the pull to the plant's `configuration` in the null space.
    pub null_space_stiffness: Option<f64>,
    /// `D_n`, Nms/rad.
    pub null_space_damping: Option<f64>,
}

impl CartesianImpedanceSpec {
    /// Checks the fields; `on_robot` says whether the plant is a robot.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the field.
    pub fn check(&self, check: &Check<'_>, on_robot: bool) -> Result<(), ScenarioError> {
        if !on_robot {
            return Err(check.invalid(
                "nominal.kind",
                "cartesian_impedance",
                "needs a plant of kind \"robot\"",
            ));
        }
        check.vector("nominal.stiffness", &self.stiffness, 3, true)?;
        check.vector("nominal.damping", &self.damping, 3, true)?;
        for (field, value) in [
            ("nominal.rotational_stiffness", self.rotational_stiffness),
            ("nominal.rotational_damping", self.rotational_damping),
            ("nominal.null_space_stiffness", self.null_space_stiffness),
            ("nominal.null_space_damping", self.null_space_damping),
        ] {
            positive(check, field.to_string(), value.unwrap_or(0.0), true)?;
        }
        if let Some(axis) = &self.tool_axis {
            non_zero(check, "nominal.tool_axis".into(), axis)?;
        }
        if let Some(direction) = &self.axis_direction {
            non_zero(check, "nominal.axis_direction".into(), direction)?;
        }
        Ok(())
    }

    /// The controller for `robot`.
    ///
    /// # Errors
    /// No robot plant, or the controller's checks.
    pub fn build(
        &self,
        robot: Option<&RobotSpec>,
    ) -> Result<Box<dyn crate::nominal::NominalController>, SimError> {
        let robot = robot.ok_or_else(unloaded)?;
        let gains = crate::arm::ImpedanceGains {
            stiffness: three(&self.stiffness)?,
            damping: three(&self.damping)?,
            rotational_stiffness: self.rotational_stiffness.unwrap_or(0.0),
            rotational_damping: self.rotational_damping.unwrap_or(0.0),
            null_space_stiffness: self.null_space_stiffness.unwrap_or(0.0),
            null_space_damping: self.null_space_damping.unwrap_or(0.0),
        };
        Ok(Box::new(crate::arm::CartesianImpedance::new(
            robot.model()?.clone(),
            robot.tool()?,
            self.tool_axis.unwrap_or([0.0, 0.0, 1.0]),
            self.axis_direction.unwrap_or([0.0, 0.0, -1.0]),
            robot.configuration.clone(),
            gains,
        )?))
    }
}
