//! A model reduced by holding joints at given positions (the fingers of a gripper, a
//! torso): [`Model::locked`].
//!
//! Locking joint `j` (body `i = j + 1`, parent body `λ(i)`) at `q̄` makes it a fixed
//! joint with the pose `T = ᵏT_i(q̄)` of its body in the parent's frame: body `i`
//! merges into `λ(i)` (its inertia transformed by `T` and added, Featherstone eq. 2.66),
//! its frames move to `λ(i)` with `T` composed in front of their placements, and the
//! joints hanging from it hang from `λ(i)` with `T` composed in front of theirs. For
//! the remaining joints, `M` of the reduced model is `M` of the full model at `q̄` with
//! the locked rows and columns removed, and the bias is the full model's with zero
//! locked velocities (tested in `tests/trees.rs`).

use crate::description::check_moved_mass;
use crate::error::RobotError;
use crate::model::Model;

impl Model {
    /// The model with the named joints held at the given positions (rad or m), each
    /// within its position limits. The remaining joints keep their order.
    ///
    /// # Errors
    /// [`RobotError::InvalidLock`] for an unknown joint, one named twice, a position
    /// that is not finite or lies outside the joint's limits;
    /// [`RobotError::NoMovingJoints`] when every joint is locked.
    pub fn locked(&self, joints: &[(&str, f64)]) -> Result<Model, RobotError> {
        let mut model = self.clone();
        for (k, &(name, value)) in joints.iter().enumerate() {
            let invalid = |reason: String| RobotError::InvalidLock {
                joint: name.to_string(),
                reason,
            };
            if joints[..k].iter().any(|(other, _)| *other == name) {
                return Err(invalid("it is named twice".to_string()));
            }
            let Some(j) = model.joints.iter().position(|joint| joint.name == name) else {
                let known: Vec<&str> = model.joints.iter().map(|j| j.name.as_str()).collect();
                return Err(invalid(format!(
                    "no moving joint of that name (the moving joints are {})",
                    known.join(", ")
                )));
            };
            let limits = model.joints[j].limits;
            if !value.is_finite() || value < limits.lower || value > limits.upper {
                return Err(invalid(format!(
                    "position {value} is outside its limits [{}, {}]",
                    limits.lower, limits.upper
                )));
            }
            model.lock_one(j, value);
            model.locked.push((name.to_string(), value));
        }
        if model.joints.is_empty() {
            return Err(RobotError::NoMovingJoints);
        }
        check_moved_mass(&model.joints, &model.bodies)?;
        Ok(model)
    }

    /// Merges the body of joint `j`, held at `value`, into its parent body.
    fn lock_one(&mut self, j: usize, value: f64) {
        let body = j + 1;
        let joint = self.joints.remove(j);
        let parent = joint.parent_body;
        let pose = joint.child_pose(value);
        let merged = self.bodies.remove(body);
        self.bodies[parent].inertia = self.bodies[parent]
            .inertia
            .add(&pose.inertia_to_parent(&merged.inertia));
        // Indices above the removed body shift down by one.
        let renumber = |b: usize| if b > body { b - 1 } else { b };
        for frame in &mut self.frames {
            if frame.body == body {
                frame.body = parent;
                frame.placement = pose.compose(&frame.placement);
            } else {
                frame.body = renumber(frame.body);
            }
        }
        for other in &mut self.joints {
            if other.parent_body == body {
                other.parent_body = parent;
                other.placement = pose.compose(&other.placement);
            } else {
                other.parent_body = renumber(other.parent_body);
            }
        }
    }
}
