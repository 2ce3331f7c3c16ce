//! Forward kinematics: body poses, spatial velocities and velocity-product accelerations
//! (Featherstone ch. 4-5, the forward pass of RNEA with `q'' = 0` and no gravity).
//!
//! With `λ(i)` the parent body ([`crate::model`]), `ⁱX_λ(i)` the Plücker transform of
//! body `i`'s pose `^λ(i)Tᵢ(qᵢ)` in its parent (joint placement, then the joint motion)
//! and `Sᵢ` the joint motion subspace, all in body-`i` coordinates, for `i = 1..n` in
//! order (parents first):
//!
//! ```text
//! vᵢ = ⁱX_λ(i) v_λ(i) + Sᵢ q'ᵢ                 (v₀ = 0)
//! ãᵢ = ⁱX_λ(i) ã_λ(i) + vᵢ ×m Sᵢ q'ᵢ            (ã₀ = 0)
//! ```
//!
//! `ãᵢ` is body `i`'s spatial acceleration at `q'' = 0`; it gives `J' q'` of any point
//! ([`crate::jacobian`]). Poses in the base frame are `⁰Tᵢ = ⁰T_λ(i) ^λ(i)Tᵢ`.

use crate::error::RobotError;
use crate::model::{FrameId, Model};
use crate::spatial::Transform;
use crate::workspace::{Stage, Workspace};
use nalgebra::Vector3;

impl Workspace {
    /// Computes the poses, velocities and velocity-product accelerations of every body at
    /// `(q, q')`. [`Workspace::update`] includes this; call it alone when only kinematics
    /// (poses, Jacobians, `J' q'`) is needed.
    pub fn update_kinematics(
        &mut self,
        model: &Model,
        q: &[f64],
        qd: &[f64],
    ) -> Result<(), RobotError> {
        self.check_model(model)?;
        model.check_joint_vector("q", q)?;
        model.check_joint_vector("qd", qd)?;
        self.stage = Stage::Empty;
        self.q.as_mut_slice().copy_from_slice(q);
        self.qd.as_mut_slice().copy_from_slice(qd);
        for (i, joint) in model.joints().iter().enumerate() {
            let b = i + 1;
            let p = joint.parent_body;
            let pose = joint.child_pose(q[i]);
            self.parent_pose[b] = pose;
            self.world_pose[b] = self.world_pose[p].compose(&pose);
            let s_qd = self.subspace[b].scale(qd[i]);
            let v = pose.motion_to_child(&self.velocity[p]).add(&s_qd);
            self.velocity[b] = v;
            self.velocity_product[b] = pose
                .motion_to_child(&self.velocity_product[p])
                .add(&v.cross_motion(&s_qd));
        }
        self.stage = Stage::Kinematics;
        Ok(())
    }

    /// The pose of body `body` (0 = base) in the base frame.
    pub fn body_pose(&self, body: usize) -> Result<Transform, RobotError> {
        self.require(Stage::Kinematics)?;
        self.world_pose
            .get(body)
            .copied()
            .ok_or(RobotError::DimensionMismatch {
                what: "body index",
                expected: self.dof + 1,
                got: body,
            })
    }

    /// The pose of a link frame in the base frame.
    pub fn frame_pose(&self, model: &Model, frame: FrameId) -> Result<Transform, RobotError> {
        let f = model.frame(frame)?;
        Ok(self.body_pose(f.body)?.compose(&f.placement))
    }

    /// The position in the base frame of `point`, given in the frame's coordinates.
    pub fn point_position(
        &self,
        model: &Model,
        frame: FrameId,
        point: &Vector3<f64>,
    ) -> Result<Vector3<f64>, RobotError> {
        Ok(self.frame_pose(model, frame)?.point_to_parent(point))
    }

    /// The centre of mass of the moving bodies in the base frame.
    pub fn center_of_mass(&self, model: &Model) -> Result<Vector3<f64>, RobotError> {
        self.require(Stage::Kinematics)?;
        self.check_model(model)?;
        let mut first_moment = Vector3::zeros();
        let mut mass = 0.0;
        for (body, pose) in model.bodies().iter().zip(&self.world_pose).skip(1) {
            let m = body.inertia.mass;
            first_moment += pose.point_to_parent(&body.inertia.com()) * m;
            mass += m;
        }
        Ok(first_moment / mass)
    }

    /// The kinetic energy `½ Σ vᵢ · Iᵢ vᵢ` of the moving bodies.
    pub fn kinetic_energy(&self, model: &Model) -> Result<f64, RobotError> {
        self.require(Stage::Kinematics)?;
        self.check_model(model)?;
        Ok(model
            .bodies()
            .iter()
            .zip(&self.velocity)
            .skip(1)
            .map(|(body, v)| 0.5 * v.dot(&body.inertia.mul_motion(v)))
            .sum())
    }

    /// The potential energy `−Σ mᵢ gᵀ cᵢ` of the moving bodies (zero at the base origin).
    pub fn potential_energy(&self, model: &Model) -> Result<f64, RobotError> {
        let com = self.center_of_mass(model)?;
        Ok(-model.moving_mass() * model.gravity().dot(&com))
    }
}
