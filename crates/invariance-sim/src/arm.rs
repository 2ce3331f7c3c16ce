//! A robot arm loaded from URDF or MJCF (`invariance-robot`) as a plant of the
//! sampled-data loop, with its nominal controller:
//!
//! * [`ArmDynamics`]: the robot's rigid-body dynamics with viscous joint damping
//!   `tau_d = -D q'` folded into the bias, the one model the plant integrates and the
//!   library's `RobotConstraints` filter on, so that the filter knows the plant;
//! * [`RobotArm`]: `M(q) q'' + c(q, q') + g(q) + D q' = tau` under zero-order hold,
//!   state `x = (q, q')`, output `y_out` the tool point's base-frame position,
//!   integrated by classical Runge-Kutta (RK4) on fixed sub-steps whose boundaries
//!   include the inter-sample points (as [`crate::plant::ControlAffinePlant`]);
//!   `M(q)` includes each joint's armature (the robot crate adds it to the diagonal,
//!   as MuJoCo's `mj_fullM` does);
//! * [`CartesianImpedance`]: Cartesian impedance control of the tool point with
//!   gravity compensation, an alignment of a tool axis with a direction and
//!   null-space posture damping.
//!
//! All three share one immutable robot [`Model`] through an `Arc` (the plant, the
//! nominal controller and every filter of a run, and the runs of a scenario); each
//! holds the per-state buffers it needs itself, so nothing locks.
//!
//! The damping `D` of [`ArmDynamics`] and [`RobotArm`] is the robot file's by
//! default ([`invariance_robot::Joint::damping`]: URDF `<dynamics damping>`, MJCF
//! joint `damping`); `with_damping` replaces it, for the plant and the filter's model
//! alike when both are given the same values (a scenario's `damping = [...]`).

use crate::error::SimError;
use crate::nominal::NominalController;
use crate::plant::{integrate_interval, rk4_step, Plant, Rk4Scratch};
use invariance_control::{Error, RigidBodyDynamics};
use invariance_robot::{FrameId, Model, Workspace};
use nalgebra::{DMatrix, DVector, Matrix6xX, Vector3};
use std::sync::Arc;

/// Viscous damping coefficients: one finite value `>= 0` per joint.
fn check_damping(model: &Model, damping: &[f64]) -> Result<(), SimError> {
    if damping.len() != model.dof() {
        return Err(SimError::DimensionMismatch {
            what: "joint damping (one per joint)",
            expected: model.dof(),
            got: damping.len(),
        });
    }
    match damping.iter().find(|d| !(d.is_finite() && **d >= 0.0)) {
        Some(&value) => Err(SimError::InvalidParameter {
            name: "joint damping",
            value,
            reason: "must be finite and >= 0",
        }),
        None => Ok(()),
    }
}

/// The robot file's viscous damping, one value per joint (checked by the loader).
fn model_damping(model: &Model) -> Vec<f64> {
    model.joints().iter().map(|j| j.damping).collect()
}

/// The robot's dynamics with viscous joint damping: the library's
/// [`RigidBodyDynamics`] with the bias `c(q, q') + g(q) + D q'`, so that the
/// pseudo input `b(x)` of every constraint includes the damping (SPEC 1, (8)).
#[derive(Debug, Clone)]
pub struct ArmDynamics {
    robot: Arc<Model>,
    damping: Vec<f64>,
}

/// The data of [`ArmDynamics`] at one state: the robot's and the damped bias.
#[derive(Debug, Clone)]
pub struct ArmData {
    robot: Workspace,
    bias: Vec<f64>,
}

impl ArmDynamics {
    /// `model` with the robot file's damping, `D = diag(d_j)` from its joints.
    pub fn new(model: Arc<Model>) -> Self {
        Self {
            damping: model_damping(&model),
            robot: model,
        }
    }

    /// The same model with damping `D = diag(damping)` instead of the file's.
    ///
    /// # Errors
    /// [`SimError`] for a damping list of the wrong length or with a negative or
    /// non-finite entry.
    pub fn with_damping(mut self, damping: Vec<f64>) -> Result<Self, SimError> {
        check_damping(&self.robot, &damping)?;
        self.damping = damping;
        Ok(self)
    }

    /// The robot (its bias without the damping).
    pub fn robot(&self) -> &Model {
        &self.robot
    }

    /// The damping `d_j` per joint, N m s/rad (or N s/m).
    pub fn damping(&self) -> &[f64] {
        &self.damping
    }
}

impl RigidBodyDynamics for ArmDynamics {
    type Data = ArmData;

    fn new_data(&self) -> ArmData {
        ArmData {
            robot: self.robot.new_data(),
            bias: vec![0.0; self.robot.dof()],
        }
    }
    fn dof(&self) -> usize {
        self.robot.dof()
    }
    fn link_count(&self) -> usize {
        RigidBodyDynamics::link_count(&*self.robot)
    }
    fn update(&self, data: &mut ArmData, q: &[f64], qd: &[f64]) -> Result<(), Error> {
        let robot = &*self.robot;
        robot.update(&mut data.robot, q, qd)?;
        for ((b, c), (d, v)) in data
            .bias
            .iter_mut()
            .zip(robot.bias(&data.robot)?)
            .zip(self.damping.iter().zip(qd))
        {
            *b = c + d * v;
        }
        Ok(())
    }
    fn solve_mass(&self, data: &ArmData, rhs: &mut [f64]) -> Result<(), Error> {
        self.robot.solve_mass(&data.robot, rhs)
    }
    fn bias<'d>(&self, data: &'d ArmData) -> Result<&'d [f64], Error> {
        // The robot's own check that a state was computed.
        self.robot.bias(&data.robot)?;
        Ok(&data.bias)
    }
    fn point_position(
        &self,
        data: &ArmData,
        link: usize,
        point: &[f64; 3],
    ) -> Result<[f64; 3], Error> {
        self.robot.point_position(&data.robot, link, point)
    }
    fn point_jacobian(
        &self,
        data: &ArmData,
        link: usize,
        point: &[f64; 3],
        out: &mut [f64],
    ) -> Result<(), Error> {
        self.robot.point_jacobian(&data.robot, link, point, out)
    }
    fn point_bias_acceleration(
        &self,
        data: &ArmData,
        link: usize,
        point: &[f64; 3],
    ) -> Result<[f64; 6], Error> {
        self.robot.point_bias_acceleration(&data.robot, link, point)
    }
    fn frame_axis(&self, data: &ArmData, link: usize, axis: &[f64; 3]) -> Result<[f64; 3], Error> {
        self.robot.frame_axis(&data.robot, link, axis)
    }
}

/// The sub-step buffers of one [`RobotArm::step`].
#[derive(Debug)]
struct Scratch {
    workspace: Workspace,
    rk4: Rk4Scratch,
    torque: Vec<f64>,
}

/// The arm as a plant: `M(q) q'' + c + g + D q' = tau` (`M` with the armature),
/// `tau` held over each interval, RK4 with `substeps` steps between consecutive
/// inter-sample points.
#[derive(Debug)]
pub struct RobotArm {
    model: Arc<Model>,
    tool: FrameId,
    damping: Vec<f64>,
    substeps: usize,
    scratch: Scratch,
}

impl RobotArm {
    /// The arm `model` with tool frame `tool` (the output), the robot file's damping
    /// and `substeps >= 1`.
    ///
    /// # Errors
    /// [`SimError`] for an unknown tool frame or `substeps == 0`.
    pub fn new(model: Arc<Model>, tool: FrameId, substeps: usize) -> Result<Self, SimError> {
        model.frame(tool)?;
        if substeps == 0 {
            return Err(SimError::InvalidParameter {
                name: "substeps",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        let n = model.dof();
        let scratch = Scratch {
            workspace: Workspace::new(&model),
            rk4: Rk4Scratch::new(2 * n),
            torque: vec![0.0; n],
        };
        Ok(Self {
            damping: model_damping(&model),
            model,
            tool,
            substeps,
            scratch,
        })
    }

    /// The same arm with damping `D = diag(damping)` instead of the file's.
    ///
    /// # Errors
    /// [`SimError`] for a damping list of the wrong length or with a negative or
    /// non-finite entry.
    pub fn with_damping(mut self, damping: Vec<f64>) -> Result<Self, SimError> {
        check_damping(&self.model, &damping)?;
        self.damping = damping;
        Ok(self)
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The damping `d_j` per joint, N m s/rad (or N s/m).
    pub fn damping(&self) -> &[f64] {
        &self.damping
    }
}

/// `x' = (q', M^-1 (tau - c - g - D q'))` into `dx`.
fn arm_rate(
    model: &Model,
    damping: &[f64],
    workspace: &mut Workspace,
    torque: &mut [f64],
    x: &[f64],
    u: &[f64],
    dx: &mut [f64],
) -> Result<(), SimError> {
    let n = model.dof();
    let (q, qd) = x.split_at(n);
    workspace.update(model, q, qd)?;
    for ((t, ui), (d, v)) in torque.iter_mut().zip(u).zip(damping.iter().zip(qd)) {
        *t = ui - d * v;
    }
    let (velocity, acceleration) = dx.split_at_mut(n);
    velocity.copy_from_slice(qd);
    workspace.forward_dynamics(torque, acceleration)?;
    Ok(())
}

impl Plant for RobotArm {
    fn state_dim(&self) -> usize {
        2 * self.model.dof()
    }

    fn input_dim(&self) -> usize {
        self.model.dof()
    }

    fn output_dim(&self) -> usize {
        3
    }

    fn output(&mut self, x: &[f64], y: &mut [f64]) {
        let n = self.model.dof();
        let s = &mut self.scratch;
        let position = (x.len() == 2 * n)
            .then(|| {
                let (q, qd) = x.split_at(n);
                s.workspace.update_kinematics(&self.model, q, qd).ok()?;
                s.workspace
                    .point_position(&self.model, self.tool, &Vector3::zeros())
                    .ok()
            })
            .flatten();
        match position {
            Some(p) => {
                for (yi, pi) in y.iter_mut().zip(p.iter()) {
                    *yi = *pi;
                }
            }
            None => y.fill(f64::NAN),
        }
    }

    fn step(
        &mut self,
        x: &[f64],
        u: &[f64],
        dt: f64,
        next: &mut [f64],
        interior: &mut [f64],
    ) -> Result<(), SimError> {
        let n = self.state_dim();
        crate::plant::check_buffers(n, self.input_dim(), x, u, next, interior)?;
        let Scratch {
            workspace,
            rk4,
            torque,
        } = &mut self.scratch;
        let (model, damping) = (&*self.model, &self.damping[..]);
        integrate_interval(x, dt, self.substeps, next, interior, |state, h| {
            rk4_step(state, h, rk4, |at, dx| {
                arm_rate(model, damping, workspace, torque, at, u, dx)
            })
        })
    }
}

/// Gains of [`CartesianImpedance`].
#[derive(Clone, Debug, PartialEq)]
pub struct ImpedanceGains {
    /// Diagonal translational stiffness `K_p`, N/m.
    pub stiffness: [f64; 3],
    /// Diagonal translational damping `D_p`, Ns/m.
    pub damping: [f64; 3],
    /// Rotational stiffness `K_r` of the axis alignment, Nm/rad.
    pub rotational_stiffness: f64,
    /// Rotational damping `D_r`, Nms/rad.
    pub rotational_damping: f64,
    /// Null-space posture stiffness `K_n`, Nm/rad.
    pub null_space_stiffness: f64,
    /// Null-space damping `D_n`, Nms/rad.
    pub null_space_damping: f64,
}

impl ImpedanceGains {
    fn check(&self) -> Result<(), SimError> {
        let all = self
            .stiffness
            .iter()
            .chain(&self.damping)
            .chain(&[
                self.rotational_stiffness,
                self.rotational_damping,
                self.null_space_stiffness,
                self.null_space_damping,
            ])
            .copied()
            .find(|g| !(g.is_finite() && *g >= 0.0));
        match all {
            Some(value) => Err(SimError::InvalidParameter {
                name: "Cartesian impedance gain",
                value,
                reason: "must be finite and >= 0",
            }),
            None => Ok(()),
        }
    }
}

/// Buffers of one [`CartesianImpedance::command`].
#[derive(Debug)]
struct ImpedanceScratch {
    workspace: Workspace,
    jacobian: Matrix6xX<f64>,
    gravity: Vec<f64>,
}

/// Cartesian impedance control of the tool point with gravity compensation:
///
/// ```text
/// F   = [K_p (p_des - p) + D_p (p_des' - p'); K_r (w x d) - D_r omega],
/// tau = J^T F + g(q) + N (K_n (q_0 - q) - D_n q'),  N = I - J^T (J J^T + eps I)^-1 J,
/// ```
///
/// with `J` the tool point's `6 x n` geometric Jacobian, `w` the tool axis in base
/// coordinates (turned towards the direction `d`, which leaves the rotation about
/// `d` free) and `N` the projection onto the null space of `J` (posture damping
/// and a pull to the posture `q_0` that do not move the tool).
#[derive(Debug)]
pub struct CartesianImpedance {
    model: Arc<Model>,
    tool: FrameId,
    tool_axis: Vector3<f64>,
    direction: Vector3<f64>,
    posture: Vec<f64>,
    gains: ImpedanceGains,
    scratch: ImpedanceScratch,
}

/// Regularisation of `J J^T` in the null-space projection (near singular poses).
const PROJECTION_REGULARISATION: f64 = 1e-6;

impl CartesianImpedance {
    /// The controller for `model` with tool frame `tool`, the tool axis `tool_axis`
    /// (tool coordinates) held along `direction` (base coordinates), the posture
    /// `q_0` and `gains`.
    ///
    /// # Errors
    /// [`SimError`] for negative or non-finite gains, zero or non-finite axes, or a
    /// posture of the wrong length.
    pub fn new(
        model: Arc<Model>,
        tool: FrameId,
        tool_axis: [f64; 3],
        direction: [f64; 3],
        posture: Vec<f64>,
        gains: ImpedanceGains,
    ) -> Result<Self, SimError> {
        gains.check()?;
        model.frame(tool)?;
        if posture.len() != model.dof() || posture.iter().any(|q| !q.is_finite()) {
            return Err(SimError::DimensionMismatch {
                what: "posture (finite, one per joint)",
                expected: model.dof(),
                got: posture.len(),
            });
        }
        let unit = |v: [f64; 3]| {
            let v = Vector3::from(v);
            let norm = v.norm();
            if norm > 0.0 && norm.is_finite() {
                Ok(v / norm)
            } else {
                Err(SimError::InvalidParameter {
                    name: "tool axis or direction norm",
                    value: norm,
                    reason: "must be finite and > 0",
                })
            }
        };
        let n = model.dof();
        Ok(Self {
            tool_axis: unit(tool_axis)?,
            direction: unit(direction)?,
            scratch: ImpedanceScratch {
                workspace: Workspace::new(&model),
                jacobian: Matrix6xX::zeros(n),
                gravity: vec![0.0; n],
            },
            model,
            tool,
            posture,
            gains,
        })
    }

    fn torque(
        &mut self,
        x: &[f64],
        position: &[f64],
        velocity: &[f64],
        u: &mut [f64],
    ) -> Option<()> {
        let n = self.model.dof();
        let (q, qd) = x.split_at(n);
        let s = &mut self.scratch;
        s.workspace.update_kinematics(&self.model, q, qd).ok()?;
        s.workspace
            .point_jacobian(&self.model, self.tool, &Vector3::zeros(), &mut s.jacobian)
            .ok()?;
        s.workspace
            .gravity_torques(&self.model, &mut s.gravity)
            .ok()?;
        let p = s
            .workspace
            .point_position(&self.model, self.tool, &Vector3::zeros())
            .ok()?;
        let w = s.workspace.frame_pose(&self.model, self.tool).ok()?.rot * self.tool_axis;
        let j = &s.jacobian;
        let twist = j * DVector::from_column_slice(qd);
        let g = &self.gains;
        let mut wrench = nalgebra::Vector6::zeros();
        for i in 0..3 {
            wrench[i] =
                g.stiffness[i] * (position[i] - p[i]) + g.damping[i] * (velocity[i] - twist[i]);
        }
        let turn = w.cross(&self.direction);
        for i in 0..3 {
            wrench[3 + i] = g.rotational_stiffness * turn[i] - g.rotational_damping * twist[3 + i];
        }
        let task = j.transpose() * wrench;
        let posture = DVector::from_fn(n, |i, _| {
            g.null_space_stiffness * (self.posture[i] - q[i]) - g.null_space_damping * qd[i]
        });
        let jjt = j * j.transpose() + DMatrix::identity(6, 6) * PROJECTION_REGULARISATION;
        let solved = jjt.cholesky()?.solve(&(j * &posture));
        let null = &posture - j.transpose() * solved;
        for i in 0..n {
            u[i] = task[i] + s.gravity[i] + null[i];
        }
        Some(())
    }
}

impl NominalController for CartesianImpedance {
    fn dim(&self) -> usize {
        3
    }

    fn state_dim(&self) -> usize {
        2 * self.model.dof()
    }

    fn command(&mut self, _t: f64, x: &[f64], position: &[f64], velocity: &[f64], u: &mut [f64]) {
        let n = self.model.dof();
        let fits = x.len() == 2 * n && u.len() == n && position.len() >= 3 && velocity.len() >= 3;
        if !fits || self.torque(x, position, velocity, u).is_none() {
            // A state the kinematics reject (not finite) gives a command the filter
            // and the loop reject in turn, with their errors.
            u.fill(f64::NAN);
        }
    }
}

/// The metrics a robot arm adds to SPEC 8's: the torques against the URDF effort
/// limits and the worst violation of every constraint kind.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ArmMetrics {
    /// `max_k |tau_j(t_k)|` per joint, N m (or N).
    pub max_torque: Vec<f64>,
    /// The URDF effort limit per joint (0: none given).
    pub effort_limit: Vec<f64>,
    /// `max_j max_k |tau_j| / effort_j` over the joints with a limit: above 1 the
    /// command exceeds what the motors give.
    pub max_torque_ratio: f64,
    /// Per constraint kind (as in `kind = "..."`), `max(0, h_i)` over its rows, the
    /// samples and the inter-sample points.
    pub max_violation_by_kind: std::collections::BTreeMap<String, f64>,
}

impl ArmMetrics {
    /// The metrics of `trace` for a robot with `effort_limit` per joint, the kind
    /// of each constraint row in `row_kinds`.
    ///
    /// # Errors
    /// [`SimError::DimensionMismatch`] when the limits or kinds do not fit the trace.
    pub fn new(
        trace: &crate::Trace,
        effort_limit: Vec<f64>,
        row_kinds: &[&str],
    ) -> Result<Self, SimError> {
        let (m, l) = (trace.input_dim, trace.constraints);
        for (what, expected, got) in [
            ("effort limits (one per joint)", m, effort_limit.len()),
            ("constraint kinds (one per row)", l, row_kinds.len()),
        ] {
            if expected != got {
                return Err(SimError::DimensionMismatch {
                    what,
                    expected,
                    got,
                });
            }
        }
        let mut max_torque = vec![0.0_f64; m];
        for u in trace.u.chunks_exact(m) {
            for (t, ui) in max_torque.iter_mut().zip(u) {
                *t = t.max(ui.abs());
            }
        }
        let max_torque_ratio = max_torque
            .iter()
            .zip(&effort_limit)
            .filter(|(_, e)| **e > 0.0)
            .map(|(t, e)| t / e)
            .fold(0.0, f64::max);
        let mut by_kind = std::collections::BTreeMap::new();
        for kind in row_kinds {
            by_kind.entry((*kind).to_string()).or_insert(0.0_f64);
        }
        for values in [&trace.constraint_values, &trace.inter_sample_max] {
            for row in values.chunks_exact(l.max(1)) {
                for (h, kind) in row.iter().zip(row_kinds) {
                    if let Some(worst) = by_kind.get_mut(*kind) {
                        *worst = if h.is_nan() {
                            f64::INFINITY
                        } else {
                            worst.max(*h)
                        };
                    }
                }
            }
        }
        Ok(Self {
            max_torque,
            effort_limit,
            max_torque_ratio,
            max_violation_by_kind: by_kind,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One hinge about the vertical axis (gravity along it does no work), the body's
    /// centre of mass `R = 0.1 m` off the axis: joint inertia `J = I_zz + m R^2 =
    /// 0.02 + 0.5 * 0.01 = 0.025 kg m^2`, plus armature `0.125`, damping `0.3`.
    const HINGE: &str = r#"
<mujoco model="hinge">
  <worldbody>
    <body name="link" pos="0 0 0.5">
      <joint name="hinge" type="hinge" axis="0 0 1" armature="0.125" damping="0.3"/>
      <inertial pos="0.1 0 0" mass="0.5" diaginertia="0.01 0.01 0.02"/>
      <site name="tip" pos="0.2 0 0"/>
    </body>
  </worldbody>
</mujoco>"#;

    const INERTIA: f64 = 0.025;
    const ARMATURE: f64 = 0.125;

    fn hinge() -> Arc<Model> {
        Arc::new(Model::from_mjcf_str(HINGE).unwrap())
    }

    /// `(J + a) q'' + d q' = tau` from rest, `tau` constant: with `T = (J + a) / d`,
    /// `q'(t) = tau / d (1 - e^(-t/T))`, `q(t) = tau / d (t - T (1 - e^(-t/T)))`.
    fn closed_form(t: f64, tau: f64, damping: f64) -> [f64; 2] {
        let time_constant = (INERTIA + ARMATURE) / damping;
        let decay = 1.0 - (-t / time_constant).exp();
        [
            tau / damping * (t - time_constant * decay),
            tau / damping * decay,
        ]
    }

    /// The state after `samples` intervals of 10 ms under the torque `tau`.
    fn run(arm: &mut RobotArm, tau: f64, samples: usize) -> Vec<f64> {
        let (mut x, mut next, mut interior) = (vec![0.0, 0.0], vec![0.0; 2], vec![0.0; 20]);
        for _ in 0..samples {
            arm.step(&x, &[tau], 1e-2, &mut next, &mut interior)
                .unwrap();
            x.copy_from_slice(&next);
        }
        x
    }

    #[test]
    fn the_plant_integrates_armature_and_the_files_damping_as_the_closed_form() {
        let model = hinge();
        assert_eq!(model.joints()[0].armature, ARMATURE);
        let tool = model.frame_id("tip").unwrap();
        let mut arm = RobotArm::new(model, tool, 1).unwrap();
        assert_eq!(arm.damping(), [0.3]);
        // 2 s, four time constants of 0.5 s.
        let x = run(&mut arm, 0.6, 200);
        let want = closed_form(2.0, 0.6, 0.3);
        for (got, want) in x.iter().zip(want) {
            assert!((got - want).abs() <= 1e-9 * want.abs(), "{x:?} vs {want}");
        }
        // Without the armature the time constant would be 6 times shorter.
        let light = 0.6 / 0.3 * (2.0 - INERTIA / 0.3 * (1.0 - (-2.0 * 0.3 / INERTIA).exp()));
        assert!((x[0] - light).abs() > 0.5, "{} vs {light}", x[0]);
    }

    #[test]
    fn a_damping_of_the_scenario_replaces_the_files_in_plant_and_model() {
        let model = hinge();
        let tool = model.default_tool();
        let mut arm = RobotArm::new(model.clone(), tool, 2)
            .unwrap()
            .with_damping(vec![0.9])
            .unwrap();
        let x = run(&mut arm, -0.45, 100);
        let want = closed_form(1.0, -0.45, 0.9);
        for (got, want) in x.iter().zip(want) {
            assert!((got - want).abs() <= 1e-9 * want.abs(), "{x:?} vs {want}");
        }
        // The filter's model: q'' = M^-1 (tau - c - g - D q') with the same M and D.
        for damping in [None, Some(0.9)] {
            let dynamics = match damping {
                None => ArmDynamics::new(model.clone()),
                Some(d) => ArmDynamics::new(model.clone())
                    .with_damping(vec![d])
                    .unwrap(),
            };
            let d = damping.unwrap_or(0.3);
            assert_eq!(dynamics.damping(), [d]);
            let mut data = dynamics.new_data();
            let (q, qd, tau) = (0.4, -1.5, 0.2);
            dynamics.update(&mut data, &[q], &[qd]).unwrap();
            let bias = dynamics.bias(&data).unwrap()[0];
            assert!((bias - d * qd).abs() < 1e-15, "{bias}");
            let mut qdd = [tau - bias];
            dynamics.solve_mass(&data, &mut qdd).unwrap();
            let want = (tau - d * qd) / (INERTIA + ARMATURE);
            assert!(
                (qdd[0] - want).abs() < 1e-12 * want.abs(),
                "{qdd:?} vs {want}"
            );
        }
        // Bad damping is refused with its reason, in both.
        for bad in [vec![-0.1], vec![f64::NAN], vec![0.1, 0.1]] {
            assert!(ArmDynamics::new(model.clone())
                .with_damping(bad.clone())
                .is_err());
            let arm = RobotArm::new(model.clone(), tool, 1).unwrap();
            assert!(arm.with_damping(bad).is_err());
        }
    }
}
