//! What [`super::RobotConstraints`] needs from a rigid-body dynamics implementation,
//! split like a constraint model into the immutable model and the data of one state
//! (see [`crate::constraint_model`]): `update` computes everything for `(q, q')` into
//! the data, the other methods read it.

use std::sync::Arc;

use crate::error::Error;

/// Rigid-body dynamics `M(q) q'' + c(q, q') + g(q) = tau` of a robot: a model that
/// never changes and, per state, its [`RigidBodyDynamics::Data`] (kinematics, the
/// factor of `M`, the bias). A link is an index `0..link_count()` of the
/// implementation's frames; points and axes are given in that link's coordinates,
/// results are in base coordinates.
pub trait RigidBodyDynamics {
    /// Everything computed at one state, sized once by
    /// [`RigidBodyDynamics::new_data`].
    type Data: Send;

    /// Working memory for this model: the only allocation.
    fn new_data(&self) -> Self::Data;
    /// Number `n` of joints.
    fn dof(&self) -> usize;
    /// Number of link frames a constraint can be attached to.
    fn link_count(&self) -> usize;
    /// Kinematics, `M(q)`, its factorisation and the bias `c(q, q') + g(q)` at the
    /// state, into `data`. Must not allocate.
    ///
    /// # Errors
    /// Any failure of the dynamics (for example a mass matrix that is not positive
    /// definite), as a library error.
    fn update(&self, data: &mut Self::Data, q: &[f64], qd: &[f64]) -> Result<(), Error>;
    /// Overwrites `rhs` (length `n`) with `M^-1 rhs`, using the cached factor.
    ///
    /// # Errors
    /// Wrong length, or no state computed.
    fn solve_mass(&self, data: &Self::Data, rhs: &mut [f64]) -> Result<(), Error>;
    /// The bias `c(q, q') + g(q)` (length `n`).
    ///
    /// # Errors
    /// No state computed.
    fn bias<'d>(&self, data: &'d Self::Data) -> Result<&'d [f64], Error>;
    /// Base-frame position of `point` on `link`.
    ///
    /// # Errors
    /// Link out of range, or no state computed.
    fn point_position(
        &self,
        data: &Self::Data,
        link: usize,
        point: &[f64; 3],
    ) -> Result<[f64; 3], Error>;
    /// The `6 x n` geometric Jacobian `[linear; angular]` of `point` on `link`, written
    /// column-major into `out` (length `6 n`): entry (row `r`, joint `j`) is
    /// `out[6 j + r]`.
    ///
    /// # Errors
    /// Link out of range, wrong length, or no state computed.
    fn point_jacobian(
        &self,
        data: &Self::Data,
        link: usize,
        point: &[f64; 3],
        out: &mut [f64],
    ) -> Result<(), Error>;
    /// `J'(q, q') q'` of `point` on `link`, `[linear; angular]`: the point's
    /// acceleration and the link's angular acceleration at `q'' = 0`.
    ///
    /// # Errors
    /// Link out of range, or no state computed.
    fn point_bias_acceleration(
        &self,
        data: &Self::Data,
        link: usize,
        point: &[f64; 3],
    ) -> Result<[f64; 6], Error>;
    /// The base-frame direction of `axis`, given in `link`'s coordinates.
    ///
    /// # Errors
    /// Link out of range, or no state computed.
    fn frame_axis(
        &self,
        data: &Self::Data,
        link: usize,
        axis: &[f64; 3],
    ) -> Result<[f64; 3], Error>;
}

/// A shared model is a model: many constraint sets, plants and threads can use one
/// robot, each with data of its own.
impl<D: RigidBodyDynamics + ?Sized> RigidBodyDynamics for Arc<D> {
    type Data = D::Data;

    fn new_data(&self) -> D::Data {
        (**self).new_data()
    }

    fn dof(&self) -> usize {
        (**self).dof()
    }

    fn link_count(&self) -> usize {
        (**self).link_count()
    }

    fn update(&self, data: &mut D::Data, q: &[f64], qd: &[f64]) -> Result<(), Error> {
        (**self).update(data, q, qd)
    }

    fn solve_mass(&self, data: &D::Data, rhs: &mut [f64]) -> Result<(), Error> {
        (**self).solve_mass(data, rhs)
    }

    fn bias<'d>(&self, data: &'d D::Data) -> Result<&'d [f64], Error> {
        (**self).bias(data)
    }

    fn point_position(
        &self,
        data: &D::Data,
        link: usize,
        point: &[f64; 3],
    ) -> Result<[f64; 3], Error> {
        (**self).point_position(data, link, point)
    }

    fn point_jacobian(
        &self,
        data: &D::Data,
        link: usize,
        point: &[f64; 3],
        out: &mut [f64],
    ) -> Result<(), Error> {
        (**self).point_jacobian(data, link, point, out)
    }

    fn point_bias_acceleration(
        &self,
        data: &D::Data,
        link: usize,
        point: &[f64; 3],
    ) -> Result<[f64; 6], Error> {
        (**self).point_bias_acceleration(data, link, point)
    }

    fn frame_axis(&self, data: &D::Data, link: usize, axis: &[f64; 3]) -> Result<[f64; 3], Error> {
        (**self).frame_axis(data, link, axis)
    }
}
