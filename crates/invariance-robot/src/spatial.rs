//! Spatial vectors, Plücker transforms and rigid-body inertias (Featherstone, "Rigid Body
//! Dynamics Algorithms", 2008, chapter 2).
//!
//! # Conventions
//!
//! * A **motion vector** (velocity, acceleration, joint axis) is `[ω; v]`: the angular part
//!   first, then the linear velocity of the body-fixed point that is momentarily at the
//!   coordinate origin. A **force vector** is `[n; f]`: the moment about the origin, then
//!   the force. Both are expressed in the coordinates of one frame, named where used.
//!   (Jacobians returned to callers stack `[linear; angular]` instead, the robotics
//!   convention; see [`crate::jacobian`].)
//! * A [`Transform`] is the **pose of a frame B in a frame A**: `rot` has B's axes as
//!   columns in A coordinates and `pos` is B's origin in A coordinates. Its Plücker
//!   transform from A to B coordinates is, with `E = rotᵀ` and `r = pos`,
//!   `ᴮXᴬ = [E 0; −E r× E]` (Featherstone eq. 2.24): [`Transform::motion_to_child`] applies
//!   it, [`Transform::motion_to_parent`] its inverse, and [`Transform::force_to_parent`] /
//!   [`Transform::force_to_child`] the dual maps `ᴬXᴮ* = (ᴮXᴬ)ᵀ` and `ᴮXᴬ* = (ᴬXᴮ)ᵀ`.
//! * The cross products are `m×` on motions, `[ω; v]× = [ω× 0; v× ω×]`, and its dual
//!   `×* = −(×)ᵀ` on forces (eqs. 2.31-2.32).
//! * A [`SpatialInertia`] holds the mass `m`, the first moment `h = m c` (centre of mass `c`)
//!   and the rotational inertia `Ī` **about the origin** (not about the centre of mass);
//!   as a matrix it is `[Ī h×; −h× m1]` (eq. 2.63 with `Ī = I_c − m c× c×`).
//!
//! All operations work on 3-vectors and 3x3 matrices on the stack: nothing allocates.

use nalgebra::{Matrix3, Matrix6, Rotation3, Unit, Vector3, Vector6};

/// The skew-symmetric matrix `a×` with `(a×) b = a × b`.
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// A spatial motion vector `[ω; v]` (velocity, acceleration or joint motion subspace).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MotionVector {
    /// Angular part `ω`.
    pub ang: Vector3<f64>,
    /// Linear part `v`: the velocity of the body point at the coordinate origin.
    pub lin: Vector3<f64>,
}

/// A spatial force vector `[n; f]`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ForceVector {
    /// Moment `n` about the coordinate origin.
    pub ang: Vector3<f64>,
    /// Force `f`.
    pub lin: Vector3<f64>,
}

impl MotionVector {
    /// The zero motion.
    pub fn zero() -> Self {
        Self::default()
    }

    /// `[ang; lin]`.
    pub fn new(ang: Vector3<f64>, lin: Vector3<f64>) -> Self {
        Self { ang, lin }
    }

    /// `self + other`.
    pub fn add(&self, other: &Self) -> Self {
        Self::new(self.ang + other.ang, self.lin + other.lin)
    }

    /// `s self`.
    pub fn scale(&self, s: f64) -> Self {
        Self::new(self.ang * s, self.lin * s)
    }

    /// The motion cross product `self ×m other` (Featherstone eq. 2.31).
    pub fn cross_motion(&self, other: &Self) -> Self {
        Self::new(
            self.ang.cross(&other.ang),
            self.ang.cross(&other.lin) + self.lin.cross(&other.ang),
        )
    }

    /// The force cross product `self ×* f` (Featherstone eq. 2.32).
    pub fn cross_force(&self, f: &ForceVector) -> ForceVector {
        ForceVector::new(
            self.ang.cross(&f.ang) + self.lin.cross(&f.lin),
            self.ang.cross(&f.lin),
        )
    }

    /// The scalar product `self · f` (power).
    pub fn dot(&self, f: &ForceVector) -> f64 {
        self.ang.dot(&f.ang) + self.lin.dot(&f.lin)
    }

    /// `[ang; lin]` as a 6-vector.
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(
            self.ang.x, self.ang.y, self.ang.z, self.lin.x, self.lin.y, self.lin.z,
        )
    }
}

impl ForceVector {
    /// The zero force.
    pub fn zero() -> Self {
        Self::default()
    }

    /// `[ang; lin]`.
    pub fn new(ang: Vector3<f64>, lin: Vector3<f64>) -> Self {
        Self { ang, lin }
    }

    /// `self + other`.
    pub fn add(&self, other: &Self) -> Self {
        Self::new(self.ang + other.ang, self.lin + other.lin)
    }

    /// `[ang; lin]` as a 6-vector.
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(
            self.ang.x, self.ang.y, self.ang.z, self.lin.x, self.lin.y, self.lin.z,
        )
    }
}

/// The pose of a frame B relative to a frame A, used as the Plücker transform `ᴮXᴬ`
/// (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// B's axes as columns in A coordinates (a rotation matrix).
    pub rot: Matrix3<f64>,
    /// B's origin in A coordinates.
    pub pos: Vector3<f64>,
}

impl Default for Transform {
    fn default() -> Self {
        Self::identity()
    }
}

impl Transform {
    /// B coincides with A.
    pub fn identity() -> Self {
        Self {
            rot: Matrix3::identity(),
            pos: Vector3::zeros(),
        }
    }

    /// From a rotation matrix and a translation.
    pub fn new(rot: Matrix3<f64>, pos: Vector3<f64>) -> Self {
        Self { rot, pos }
    }

    /// URDF `<origin xyz rpy>`: `rot = Rz(yaw) Ry(pitch) Rx(roll)`.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        let rot = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
        Self::new(*rot.matrix(), Vector3::new(xyz[0], xyz[1], xyz[2]))
    }

    /// A rotation by `angle` about the unit `axis` through the origin.
    pub fn rotation(axis: &Unit<Vector3<f64>>, angle: f64) -> Self {
        Self::new(
            *Rotation3::from_axis_angle(axis, angle).matrix(),
            Vector3::zeros(),
        )
    }

    /// A translation by `d`.
    pub fn translation(d: Vector3<f64>) -> Self {
        Self::new(Matrix3::identity(), d)
    }

    /// `ᴬTᶜ = ᴬTᴮ ᴮTᶜ` with `self = ᴬTᴮ`.
    pub fn compose(&self, b_to_c: &Transform) -> Transform {
        Transform::new(self.rot * b_to_c.rot, self.pos + self.rot * b_to_c.pos)
    }

    /// `ᴮTᴬ` from `self = ᴬTᴮ`.
    pub fn inverse(&self) -> Transform {
        let rt = self.rot.transpose();
        Transform::new(rt, -(rt * self.pos))
    }

    /// A point given in B coordinates, expressed in A coordinates.
    pub fn point_to_parent(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.pos + self.rot * p
    }

    /// `ᴮXᴬ m`: a motion in A coordinates expressed in B coordinates.
    pub fn motion_to_child(&self, m: &MotionVector) -> MotionVector {
        let rt = self.rot.transpose();
        MotionVector::new(rt * m.ang, rt * (m.lin - self.pos.cross(&m.ang)))
    }

    /// `ᴬXᴮ m`: a motion in B coordinates expressed in A coordinates.
    pub fn motion_to_parent(&self, m: &MotionVector) -> MotionVector {
        let ang = self.rot * m.ang;
        MotionVector::new(ang, self.rot * m.lin + self.pos.cross(&ang))
    }

    /// `ᴬXᴮ* f = (ᴮXᴬ)ᵀ f`: a force in B coordinates expressed in A coordinates.
    pub fn force_to_parent(&self, f: &ForceVector) -> ForceVector {
        let lin = self.rot * f.lin;
        ForceVector::new(self.rot * f.ang + self.pos.cross(&lin), lin)
    }

    /// `ᴮXᴬ* f`: a force in A coordinates expressed in B coordinates.
    pub fn force_to_child(&self, f: &ForceVector) -> ForceVector {
        let rt = self.rot.transpose();
        ForceVector::new(rt * (f.ang - self.pos.cross(&f.lin)), rt * f.lin)
    }

    /// `ᴬXᴮ* I ᴮXᴬ`: an inertia in B coordinates expressed in A coordinates
    /// (Featherstone table 2.8 read backwards).
    pub fn inertia_to_parent(&self, inertia: &SpatialInertia) -> SpatialInertia {
        let h_rot = self.rot * inertia.h;
        let h = h_rot + self.pos * inertia.mass;
        let px = skew(&self.pos);
        let rotational = self.rot * inertia.rotational * self.rot.transpose()
            - px * skew(&h_rot)
            - skew(&h) * px;
        SpatialInertia {
            mass: inertia.mass,
            h,
            rotational,
        }
    }

    /// The 6x6 matrix `ᴮXᴬ` acting on `[ω; v]` (for tests and inspection).
    pub fn motion_matrix(&self) -> Matrix6<f64> {
        let e = self.rot.transpose();
        let mut x = Matrix6::zeros();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&e);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&e);
        x.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&(-e * skew(&self.pos)));
        x
    }
}

/// A rigid body's spatial inertia about a coordinate origin (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialInertia {
    /// Mass `m`.
    pub mass: f64,
    /// First moment of mass `h = m c`, `c` the centre of mass.
    pub h: Vector3<f64>,
    /// Rotational inertia `Ī` about the coordinate origin.
    pub rotational: Matrix3<f64>,
}

impl Default for SpatialInertia {
    fn default() -> Self {
        Self::zero()
    }
}

impl SpatialInertia {
    /// No mass.
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            h: Vector3::zeros(),
            rotational: Matrix3::zeros(),
        }
    }

    /// From the mass, the centre of mass `c` and the rotational inertia `i_c` about the
    /// centre of mass (all in the same coordinates): `Ī = I_c − m c× c×`.
    pub fn from_com(mass: f64, com: Vector3<f64>, i_c: Matrix3<f64>) -> Self {
        let cx = skew(&com);
        Self {
            mass,
            h: com * mass,
            rotational: i_c - cx * cx * mass,
        }
    }

    /// The centre of mass (the origin for a massless body).
    pub fn com(&self) -> Vector3<f64> {
        if self.mass > 0.0 {
            self.h / self.mass
        } else {
            Vector3::zeros()
        }
    }

    /// The rotational inertia about the centre of mass, `I_c = Ī + m c× c×`.
    pub fn rotational_about_com(&self) -> Matrix3<f64> {
        let cx = skew(&self.com());
        self.rotational + cx * cx * self.mass
    }

    /// `self + other` (both about the same origin, in the same coordinates).
    pub fn add(&self, other: &Self) -> Self {
        Self {
            mass: self.mass + other.mass,
            h: self.h + other.h,
            rotational: self.rotational + other.rotational,
        }
    }

    /// `I m`: the momentum of the body moving with `m`.
    pub fn mul_motion(&self, m: &MotionVector) -> ForceVector {
        ForceVector::new(
            self.rotational * m.ang + self.h.cross(&m.lin),
            m.lin * self.mass - self.h.cross(&m.ang),
        )
    }

    /// The 6x6 matrix `[Ī h×; −h× m1]` (for tests and inspection).
    pub fn matrix(&self) -> Matrix6<f64> {
        let hx = skew(&self.h);
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotational);
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&hx);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-hx));
        m.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(Matrix3::identity() * self.mass));
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_transform() -> Transform {
        Transform::from_xyz_rpy([0.3, -0.2, 0.7], [0.4, -1.1, 2.3])
    }

    fn sample_inertia() -> SpatialInertia {
        let ic = Matrix3::new(0.3, 0.01, -0.02, 0.01, 0.25, 0.03, -0.02, 0.03, 0.2);
        SpatialInertia::from_com(2.5, Vector3::new(0.1, -0.3, 0.05), ic)
    }

    #[test]
    fn transforms_agree_with_their_matrices() {
        let t = sample_transform();
        let x = t.motion_matrix();
        let m = MotionVector::new(Vector3::new(0.1, 0.2, -0.3), Vector3::new(1.0, -2.0, 0.5));
        let f = ForceVector::new(Vector3::new(-0.4, 0.9, 0.2), Vector3::new(0.3, 0.1, -1.2));
        let xinv = x.try_inverse().unwrap();
        assert!((t.motion_to_child(&m).to_vector() - x * m.to_vector()).norm() < 1e-12);
        assert!((t.motion_to_parent(&m).to_vector() - xinv * m.to_vector()).norm() < 1e-12);
        assert!((t.force_to_parent(&f).to_vector() - x.transpose() * f.to_vector()).norm() < 1e-12);
        assert!(
            (t.force_to_child(&f).to_vector() - xinv.transpose() * f.to_vector()).norm() < 1e-12
        );
        let i = sample_inertia();
        let moved = t.inertia_to_parent(&i).matrix();
        assert!((moved - x.transpose() * i.matrix() * x).norm() < 1e-12);
        // Power is invariant: (ᴮXᴬ m) · (ᴮXᴬ* f) = m · f.
        assert!((t.motion_to_child(&m).dot(&t.force_to_child(&f)) - m.dot(&f)).abs() < 1e-12);
    }

    #[test]
    fn cross_products_agree_with_their_matrices() {
        let v = MotionVector::new(Vector3::new(0.3, -0.7, 0.2), Vector3::new(0.5, 0.1, -0.9));
        let m = MotionVector::new(Vector3::new(-0.1, 0.4, 0.8), Vector3::new(0.2, -0.6, 0.3));
        let f = ForceVector::new(Vector3::new(0.7, 0.2, -0.5), Vector3::new(-0.3, 0.9, 0.4));
        let mut vx = Matrix6::zeros();
        vx.fixed_view_mut::<3, 3>(0, 0).copy_from(&skew(&v.ang));
        vx.fixed_view_mut::<3, 3>(3, 3).copy_from(&skew(&v.ang));
        vx.fixed_view_mut::<3, 3>(3, 0).copy_from(&skew(&v.lin));
        assert!((v.cross_motion(&m).to_vector() - vx * m.to_vector()).norm() < 1e-12);
        assert!((v.cross_force(&f).to_vector() + vx.transpose() * f.to_vector()).norm() < 1e-12);
        let i = sample_inertia();
        assert!((i.mul_motion(&m).to_vector() - i.matrix() * m.to_vector()).norm() < 1e-12);
    }

    #[test]
    fn inertia_round_trips_through_the_centre_of_mass() {
        let i = sample_inertia();
        assert!((i.com() - Vector3::new(0.1, -0.3, 0.05)).norm() < 1e-14);
        let ic = Matrix3::new(0.3, 0.01, -0.02, 0.01, 0.25, 0.03, -0.02, 0.03, 0.2);
        assert!((i.rotational_about_com() - ic).norm() < 1e-14);
    }
}
