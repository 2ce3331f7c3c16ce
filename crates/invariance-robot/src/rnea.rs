//! Inverse dynamics by the recursive Newton-Euler algorithm (Featherstone §5.3, table 5.1)
//! on the kinematic tree.
//!
//! Gravity enters as a fictitious base acceleration `a₀ = [0; −g]` (base coordinates).
//! Forward pass over `i = 1..n` (parents first), body coordinates, `vᵢ` from
//! [`crate::kinematics`], `λ(i)` the parent body:
//!
//! ```text
//! aᵢ = ⁱX_λ(i) a_λ(i) + Sᵢ q''ᵢ + vᵢ ×m Sᵢ q'ᵢ
//! fᵢ = Iᵢ aᵢ + vᵢ ×* Iᵢ vᵢ
//! ```
//!
//! backward pass over `i = n..1` (children first) `τᵢ = Sᵢ · fᵢ`,
//! `f_λ(i) += ^λ(i)Xᵢ* fᵢ`. With `q'' = 0` this is the bias `c(q, q') + g(q)`; with also
//! `q' = 0`, the gravity torques `g(q)`; in general `τ = M(q) q'' + c(q, q') + g(q)`
//! with `M` the mass matrix of [`crate::crba`]: the armature's `armatureᵢ q''ᵢ`, which
//! the rigid bodies do not see, is added to each joint's torque.

use crate::error::RobotError;
use crate::model::Model;
use crate::spatial::MotionVector;
use crate::workspace::{Stage, Workspace};
use nalgebra::Vector3;

impl Workspace {
    /// `τ = M(q) q'' + c(q, q') + g(q)` at the state of the last update, into `tau`.
    /// Needs [`Workspace::update_kinematics`].
    pub fn inverse_dynamics(
        &mut self,
        model: &Model,
        qdd: &[f64],
        tau: &mut [f64],
    ) -> Result<(), RobotError> {
        self.require(Stage::Kinematics)?;
        self.check_model(model)?;
        model.check_joint_vector("qdd", qdd)?;
        self.check_output(tau)?;
        self.rnea(model, Some(qdd), true, tau);
        Ok(())
    }

    /// The gravity torques `g(q)` at the configuration of the last update, into `tau`.
    /// Needs [`Workspace::update_kinematics`].
    pub fn gravity_torques(&mut self, model: &Model, tau: &mut [f64]) -> Result<(), RobotError> {
        self.require(Stage::Kinematics)?;
        self.check_model(model)?;
        self.check_output(tau)?;
        self.rnea(model, None, false, tau);
        Ok(())
    }

    pub(crate) fn compute_bias(&mut self, model: &Model) {
        let mut bias = std::mem::take(&mut self.bias);
        self.rnea(model, None, true, bias.as_mut_slice());
        self.bias = bias;
    }

    pub(crate) fn check_output(&self, out: &[f64]) -> Result<(), RobotError> {
        if out.len() == self.dof {
            Ok(())
        } else {
            Err(RobotError::DimensionMismatch {
                what: "output joint vector",
                expected: self.dof,
                got: out.len(),
            })
        }
    }

    /// RNEA with the cached poses; `with_velocity = false` treats `q'` as zero.
    fn rnea(&mut self, model: &Model, qdd: Option<&[f64]>, with_velocity: bool, tau: &mut [f64]) {
        let n = self.dof;
        let joints = model.joints();
        self.acceleration[0] = MotionVector::new(Vector3::zeros(), -model.gravity());
        for b in 1..=n {
            let pose = &self.parent_pose[b];
            let s = &self.subspace[b];
            let mut a = pose.motion_to_child(&self.acceleration[joints[b - 1].parent_body]);
            if let Some(qdd) = qdd {
                a = a.add(&s.scale(qdd[b - 1]));
            }
            let inertia = &model.bodies()[b].inertia;
            let f = if with_velocity {
                let v = &self.velocity[b];
                a = a.add(&v.cross_motion(&s.scale(self.qd[b - 1])));
                inertia
                    .mul_motion(&a)
                    .add(&v.cross_force(&inertia.mul_motion(v)))
            } else {
                inertia.mul_motion(&a)
            };
            self.acceleration[b] = a;
            self.force[b] = f;
        }
        for b in (1..=n).rev() {
            tau[b - 1] = self.subspace[b].dot(&self.force[b]);
            if let Some(qdd) = qdd {
                tau[b - 1] += joints[b - 1].armature * qdd[b - 1];
            }
            let p = joints[b - 1].parent_body;
            if p > 0 {
                let moved = self.parent_pose[b].force_to_parent(&self.force[b]);
                self.force[p] = self.force[p].add(&moved);
            }
        }
    }
}
