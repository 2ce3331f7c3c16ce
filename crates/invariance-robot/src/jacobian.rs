//! The geometric Jacobian of a point on a link, and `J'(q, q') q'`.
//!
//! For a point `x` rigidly attached to body `k`, the returned `6 x n` Jacobian stacks the
//! point's **linear** velocity (rows 0-2) over the body's **angular** velocity (rows 3-5),
//! both in base-frame coordinates: `[ẋ; ω] = J(q) q'` (the point Jacobian Pinocchio calls
//! `LOCAL_WORLD_ALIGNED` for a frame at the point). Column `j` is, with `aⱼ` the joint
//! axis and `oⱼ` the joint origin in the base frame (read from body `j`'s pose),
//!
//! ```text
//! revolute:  [aⱼ × (x − oⱼ); aⱼ]        prismatic: [aⱼ; 0]
//! ```
//!
//! for the joints `j` on the path from body `k` to the base (its ancestors, found through
//! the parent array) and zero for every other joint: the spatial axis `⁰Xⱼ Sⱼ` read as
//! the velocity field at `x`.
//!
//! `J' q'` is the point's classical acceleration at `q'' = 0`. From body `k`'s velocity
//! `v = [ω; v_O]` and velocity-product acceleration `ã = [ω̇; a_O]` (body coordinates,
//! [`crate::kinematics`]) and the point's body coordinates `r` (Featherstone eq. 2.11):
//!
//! ```text
//! ẍ = a_O + ω̇ × r + ω × (v_O + ω × r),      angular part ω̇,
//! ```
//!
//! rotated into base coordinates and stacked `[linear; angular]` like `J`.

use crate::error::RobotError;
use crate::model::{FrameId, Model};
use crate::workspace::{Stage, Workspace};
use nalgebra::{Dim, Matrix, StorageMut, Vector3, Vector6, U6};

impl Workspace {
    /// Writes the `6 x n` Jacobian of `point` (in the coordinates of `frame`) into `out`,
    /// which may be a view into a larger matrix. Needs [`Workspace::update_kinematics`].
    pub fn point_jacobian<C: Dim, S: StorageMut<f64, U6, C>>(
        &self,
        model: &Model,
        frame: FrameId,
        point: &Vector3<f64>,
        out: &mut Matrix<f64, U6, C, S>,
    ) -> Result<(), RobotError> {
        self.require(Stage::Kinematics)?;
        self.check_model(model)?;
        if out.ncols() != self.dof {
            return Err(RobotError::DimensionMismatch {
                what: "Jacobian columns",
                expected: self.dof,
                got: out.ncols(),
            });
        }
        let f = model.frame(frame)?;
        let x = self.world_pose[f.body].point_to_parent(&f.placement.point_to_parent(point));
        out.fill(0.0);
        let joints = model.joints();
        let mut body = f.body;
        while body > 0 {
            let j = body - 1;
            let joint = &joints[j];
            body = joint.parent_body;
            let pose = &self.world_pose[j + 1];
            let a = pose.rot * joint.axis.into_inner();
            let mut column = out.column_mut(j);
            if joint.kind.is_rotational() {
                let lin = a.cross(&(x - pose.pos));
                column[0] = lin.x;
                column[1] = lin.y;
                column[2] = lin.z;
                column[3] = a.x;
                column[4] = a.y;
                column[5] = a.z;
            } else {
                column[0] = a.x;
                column[1] = a.y;
                column[2] = a.z;
            }
        }
        Ok(())
    }

    /// `J'(q, q') q'` of `point` (in the coordinates of `frame`): `[linear; angular]` in
    /// base coordinates. Needs [`Workspace::update_kinematics`].
    pub fn point_jdot_qdot(
        &self,
        model: &Model,
        frame: FrameId,
        point: &Vector3<f64>,
    ) -> Result<Vector6<f64>, RobotError> {
        self.require(Stage::Kinematics)?;
        self.check_model(model)?;
        let f = model.frame(frame)?;
        let r = f.placement.point_to_parent(point);
        let v = &self.velocity[f.body];
        let a = &self.velocity_product[f.body];
        let point_velocity = v.lin + v.ang.cross(&r);
        let lin = a.lin + a.ang.cross(&r) + v.ang.cross(&point_velocity);
        let rot = &self.world_pose[f.body].rot;
        Ok(stack(&(rot * lin), &(rot * a.ang)))
    }

    /// The velocity `[ẋ; ω] = J q'` of `point` (in the coordinates of `frame`), base
    /// coordinates. Needs [`Workspace::update_kinematics`].
    pub fn point_velocity(
        &self,
        model: &Model,
        frame: FrameId,
        point: &Vector3<f64>,
    ) -> Result<Vector6<f64>, RobotError> {
        self.require(Stage::Kinematics)?;
        self.check_model(model)?;
        let f = model.frame(frame)?;
        let r = f.placement.point_to_parent(point);
        let v = &self.velocity[f.body];
        let rot = &self.world_pose[f.body].rot;
        Ok(stack(&(rot * (v.lin + v.ang.cross(&r))), &(rot * v.ang)))
    }
}

fn stack(lin: &Vector3<f64>, ang: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)
}
