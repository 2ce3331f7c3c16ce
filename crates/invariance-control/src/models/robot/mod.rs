//! Constraints on a rigid-body robot `M(q) q'' + c(q, q') + g(q) = tau`,
//! state `x = (q, q')` (length `2n`), input `tau` (length `n`).
//!
//! For a configuration constraint `h(q) <= 0` with gradient row `J_h = dh/dq`, the
//! output is `y = h`, `y' = J_h q'` and (SPEC 1, eq. (8))
//!
//! ```text
//! y'' = J_h q'' + q'^T H_h q' = J_h M^-1 tau + (q'^T H_h q' - J_h M^-1 (c + g)),
//! a   = M^-1 J_h^T,            b = q'^T H_h q' + J_h q''_0,   q''_0 = -M^-1 (c + g),
//! ```
//!
//! with the curvature term `q'^T H_h q' = (d/dt J_h) q'` obtained from the point's
//! `J' q'` (never a Hessian). A joint velocity limit `h = +-q'_j - v <= 0` has relative
//! degree 1: `y' = +-q''_j`, `a = +-M^-1 e_j`, `b = +-(q''_0)_j`.
//!
//! [`RobotConstraints`] evaluates the dynamics (factor of `M`, bias, free acceleration
//! `q''_0`) **once per sample** through [`RigidBodyDynamics::update`], then, once per
//! distinct link point, its Jacobian `J_k`, `J_k' q'` and the mobility `M^-1 J_k^T`
//! (three solves with the cached factor for its linear rows, six where an orientation
//! cone reads the angular ones), and `M^-1` itself (n solves) if there are joint
//! constraints. Each constraint then costs a gradient, a curvature term and a
//! combination of three precomputed columns: many constraints on one point (keep-out
//! spheres against many obstacles) share its solves.
//!
//! A keep-out sphere's obstacle may move, `o(t) = o + m(t)` with one
//! [`PiecewisePolynomial`] per base axis ([`RobotConstraints::with_obstacle_motion`],
//! SPEC 11, "moving planes and obstacle spheres on a robot"): with the relative velocity
//! `v = J_p q' - o'(t)`, `y' = -u^T v` and `b` gains `u^T o''(t)` and the relative
//! velocity's share of the curvature; `a` does not change. A plane may move along
//! its normal ([`RobotConstraints::with_plane_motion`]): `y`, `y'` and `b` gain
//! `m`, `m'` and `m''`.
//!
//! The model is split as every constraint model is ([`crate::constraint_model`]):
//! [`RobotConstraints`] holds the robot model and the constraints and never changes
//! while it is evaluated; [`RobotConstraintsData`] holds the robot's data at the
//! state and the per-point buffers, created once by `new_data`.

mod dynamics;
mod evaluate;

pub use dynamics::RigidBodyDynamics;
pub use evaluate::RobotConstraintsData;

use crate::error::Error;
use crate::measurement::{ObstacleState, OffsetState};
use crate::motion::PiecewisePolynomial;
use crate::outputs::{check_gamma, check_vector, dot};

/// One constraint kind of [`RobotConstraints`]; the maths of each is on its variant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RobotConstraint {
    /// A point `p(q)` on a link on the inner side of a plane: `h = n^T p - d`, `n` unit.
    /// `J_h = n^T J_p`, curvature `n^T (J_p' q')`.
    Plane {
        /// Link index.
        link: usize,
        /// The point in link coordinates.
        point: [f64; 3],
        /// Unit outward normal `n` in base coordinates.
        normal: [f64; 3],
        /// Offset `d`.
        offset: f64,
    },
    /// A sphere of radius `rho` centred at `p(q)` on a link, outside an obstacle sphere
    /// `(o, R)`: `h = rho + R - |p - o|`. With `u = (p - o) / |p - o|`:
    /// `J_h = -u^T J_p`, curvature `-u^T (J_p' q') - (|p'|^2 - (u^T p')^2) / |p - o|`.
    /// The obstacle may move ([`RobotConstraints::with_obstacle_motion`]): `o` is
    /// then its centre at rest, `o(t) = o + m(t)`.
    KeepOutSphere {
        /// Link index.
        link: usize,
        /// Sphere centre in link coordinates.
        center: [f64; 3],
        /// Sphere radius `rho`.
        radius: f64,
        /// Obstacle centre `o` in base coordinates.
        obstacle_center: [f64; 3],
        /// Obstacle radius `R`.
        obstacle_radius: f64,
    },
    /// `h = sign (q_j - limit)`: `sign = +1` for an upper limit, `-1` for a lower one.
    /// `J_h = sign e_j^T`, no curvature.
    JointPosition {
        /// Joint index.
        joint: usize,
        /// The position limit.
        limit: f64,
        /// `+1` upper, `-1` lower.
        sign: f64,
    },
    /// Relative degree 1: `h = sign q'_j - limit`, `a = sign M^-1 e_j`,
    /// `b = sign (q''_0)_j`.
    JointVelocity {
        /// Joint index.
        joint: usize,
        /// The speed limit `> 0`.
        limit: f64,
        /// `+1` bounds `q'_j` above, `-1` below.
        sign: f64,
    },
    /// A link axis `w(q)` within the angle `alpha` of the direction `d`:
    /// `h = cos(alpha) - d^T w`. With `w' = omega x w`, `omega = J_w q'`:
    /// `J_h = -(w x d)^T J_w`, curvature
    /// `-(w x d)^T (J_w' q') - d^T (omega x (omega x w))`.
    OrientationCone {
        /// Link index.
        link: usize,
        /// Unit axis in link coordinates.
        axis: [f64; 3],
        /// Unit direction `d` in base coordinates.
        direction: [f64; 3],
        /// `cos(alpha)`.
        cos_angle: f64,
    },
}

impl RobotConstraint {
    fn relative_degree(&self) -> usize {
        match self {
            RobotConstraint::JointVelocity { .. } => 1,
            _ => 2,
        }
    }
}

/// Constraints on a rigid-body plant (module docs): planes and box faces on link
/// points, keep-out spheres, joint position and velocity limits, orientation cones.
///
/// The model never changes while it is evaluated, so it is `Sync` whenever the
/// dynamics model is and can be shared by threads (`Arc`), each evaluating with its
/// own [`RobotConstraintsData`]; nothing locks.
#[derive(Debug, Clone)]
pub struct RobotConstraints<D> {
    dynamics: D,
    dof: usize,
    links: usize,
    constraints: Vec<RobotConstraint>,
    relative_degrees: Vec<usize>,
    gammas: Vec<f64>,
    /// Distinct `(link, point)` pairs the constraints are attached to.
    points: Vec<(usize, [f64; 3])>,
    /// Per constraint, its index into `points` (unused for joint constraints).
    point_of: Vec<usize>,
    /// Per point, whether an orientation cone reads its angular rows: only then
    /// are the angular rows of `M^-1 J^T` solved for it.
    angular_points: Vec<bool>,
    has_joint_constraints: bool,
    /// Per constraint, the motion `m(t)` of its obstacle centre, one polynomial
    /// per base axis (keep-out spheres only; SPEC 11).
    obstacle_motions: Vec<Option<Box<ObstacleMotion>>>,
    /// Per constraint, the motion `m(t)` of a plane along its unit normal (planes
    /// only; SPEC 11).
    offset_motions: Vec<Option<PiecewisePolynomial>>,
    /// Per constraint, its obstacle's centre as last measured (keep-out spheres;
    /// SPEC 13): it replaces `o + m(t)` while set.
    measured_obstacles: Vec<Option<ObstacleState>>,
    /// Per constraint, its plane's offset as last measured (planes; SPEC 13).
    measured_offsets: Vec<Option<OffsetState>>,
}

/// A sphere attached to a link: the centre in the link's coordinates and a radius
/// `>= 0` (`0` for a point, such as the tool centre point).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkSphere {
    /// Link index.
    pub link: usize,
    /// Centre in link coordinates.
    pub center: [f64; 3],
    /// Radius `rho >= 0`.
    pub radius: f64,
}

/// An obstacle sphere in base coordinates: its centre (at rest, when it moves) and
/// a radius `>= 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObstacleSphere {
    /// Centre `o` in base coordinates.
    pub center: [f64; 3],
    /// Radius `R >= 0`.
    pub radius: f64,
}

fn check_radius(name: &'static str, radius: f64) -> Result<(), Error> {
    if radius >= 0.0 && radius.is_finite() {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name,
            value: radius,
            reason: "must be finite and >= 0",
        })
    }
}

/// The displacement `m(t)` of an obstacle centre from its position at rest, one
/// piecewise polynomial of time per base axis `x, y, z` (SPEC 11).
pub type ObstacleMotion = [PiecewisePolynomial; 3];

fn check_point(what: &'static str, v: &[f64; 3]) -> Result<(), Error> {
    check_vector(what, v, 3)
}

fn normalized(what: &'static str, v: &[f64; 3]) -> Result<[f64; 3], Error> {
    check_point(what, v)?;
    let norm = dot(v, v).sqrt();
    if !(norm > 0.0 && norm.is_finite()) {
        return Err(Error::InvalidModel {
            what,
            reason: "the vector must be non-zero",
        });
    }
    Ok([v[0] / norm, v[1] / norm, v[2] / norm])
}

fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

impl<D: RigidBodyDynamics> RobotConstraints<D> {
    /// An empty constraint set on `dynamics`.
    ///
    /// # Errors
    /// [`Error::Empty`] for a plant without joints.
    pub fn new(dynamics: D) -> Result<Self, Error> {
        let dof = dynamics.dof();
        if dof == 0 {
            return Err(Error::Empty { what: "joints" });
        }
        Ok(Self {
            dof,
            links: dynamics.link_count(),
            constraints: Vec::new(),
            relative_degrees: Vec::new(),
            gammas: Vec::new(),
            points: Vec::new(),
            point_of: Vec::new(),
            angular_points: Vec::new(),
            has_joint_constraints: false,
            obstacle_motions: Vec::new(),
            offset_motions: Vec::new(),
            measured_obstacles: Vec::new(),
            measured_offsets: Vec::new(),
            dynamics,
        })
    }

    /// The constraints, in output order.
    pub fn constraints(&self) -> &[RobotConstraint] {
        &self.constraints
    }

    /// The dynamics model.
    pub fn dynamics(&self) -> &D {
        &self.dynamics
    }

    /// Gives the dynamics back.
    pub fn into_dynamics(self) -> D {
        self.dynamics
    }

    fn push(mut self, constraint: RobotConstraint, gamma: f64) -> Result<Self, Error> {
        check_gamma(self.constraints.len(), gamma)?;
        let attached = match constraint {
            RobotConstraint::Plane { link, point, .. } => Some((link, point)),
            RobotConstraint::KeepOutSphere { link, center, .. } => Some((link, center)),
            RobotConstraint::OrientationCone { link, .. } => Some((link, [0.0; 3])),
            _ => None,
        };
        match attached {
            Some(key) => {
                let k = match self.points.iter().position(|p| *p == key) {
                    Some(k) => k,
                    None => {
                        self.points.push(key);
                        self.angular_points.push(false);
                        self.points.len() - 1
                    }
                };
                if let RobotConstraint::OrientationCone { .. } = constraint {
                    self.angular_points[k] = true;
                }
                self.point_of.push(k);
            }
            None => {
                self.has_joint_constraints = true;
                self.point_of.push(0);
            }
        }
        self.relative_degrees.push(constraint.relative_degree());
        self.obstacle_motions.push(None);
        self.offset_motions.push(None);
        self.measured_obstacles.push(None);
        self.measured_offsets.push(None);
        self.gammas.push(gamma);
        self.constraints.push(constraint);
        Ok(self)
    }

    fn check_link(&self, link: usize) -> Result<(), Error> {
        if link < self.links {
            Ok(())
        } else {
            Err(Error::DimensionMismatch {
                what: "link index (expected below the link count)",
                expected: self.links,
                got: link,
            })
        }
    }

    fn check_joint(&self, joint: usize) -> Result<(), Error> {
        if joint < self.dof {
            Ok(())
        } else {
            Err(Error::DimensionMismatch {
                what: "joint index (expected below the joint count)",
                expected: self.dof,
                got: joint,
            })
        }
    }

    /// `normal^T p <= offset` for `point` on `link` (the normal is normalised, the
    /// offset scaled with it).
    ///
    /// # Errors
    /// Link out of range, non-finite or zero normal, non-finite point or offset, gamma.
    pub fn with_plane(
        self,
        link: usize,
        point: [f64; 3],
        normal: [f64; 3],
        offset: f64,
        gamma: f64,
    ) -> Result<Self, Error> {
        self.check_link(link)?;
        check_point("plane point", &point)?;
        check_vector("plane offset", &[offset], 1)?;
        let unit = normalized("plane normal", &normal)?;
        let scale = dot(&normal, &normal).sqrt();
        self.push(
            RobotConstraint::Plane {
                link,
                point,
                normal: unit,
                offset: offset / scale,
            },
            gamma,
        )
    }

    /// `lower <= p <= upper` componentwise for `point` on `link`: the six faces of an
    /// axis-aligned box as planes, in the order `x+, x-, y+, y-, z+, z-`.
    ///
    /// # Errors
    /// As [`RobotConstraints::with_plane`], and [`Error::InvalidModel`] unless
    /// `lower < upper` in every axis.
    pub fn with_box(
        mut self,
        link: usize,
        point: [f64; 3],
        lower: [f64; 3],
        upper: [f64; 3],
        gamma: f64,
    ) -> Result<Self, Error> {
        check_point("box lower corner", &lower)?;
        check_point("box upper corner", &upper)?;
        if lower.iter().zip(&upper).any(|(l, u)| l >= u) {
            return Err(Error::InvalidModel {
                what: "box",
                reason: "lower corner must be below the upper corner in every axis",
            });
        }
        for axis in 0..3 {
            let mut normal = [0.0; 3];
            normal[axis] = 1.0;
            self = self.with_plane(link, point, normal, upper[axis], gamma)?;
            normal[axis] = -1.0;
            self = self.with_plane(link, point, normal, -lower[axis], gamma)?;
        }
        Ok(self)
    }

    /// The sphere `sphere` on a link kept outside the obstacle sphere `obstacle`:
    /// `h = rho + R - |p - o|` (a point, `rho = 0`, is the tool centre point kept out
    /// of a ball). The two are different types so that they cannot be swapped.
    ///
    /// # Errors
    /// Link out of range, non-finite values, a negative radius.
    pub fn with_keep_out_sphere(
        self,
        sphere: LinkSphere,
        obstacle: ObstacleSphere,
        gamma: f64,
    ) -> Result<Self, Error> {
        self.check_link(sphere.link)?;
        check_point("sphere centre", &sphere.center)?;
        check_point("obstacle centre", &obstacle.center)?;
        check_radius("sphere radius", sphere.radius)?;
        check_radius("obstacle radius", obstacle.radius)?;
        self.push(
            RobotConstraint::KeepOutSphere {
                link: sphere.link,
                center: sphere.center,
                radius: sphere.radius,
                obstacle_center: obstacle.center,
                obstacle_radius: obstacle.radius,
            },
            gamma,
        )
    }

    /// A keep-out sphere as [`RobotConstraints::with_keep_out_sphere`] whose
    /// obstacle moves: its centre is `obstacle.center + motion(t)` (SPEC 11).
    ///
    /// # Errors
    /// As [`RobotConstraints::with_keep_out_sphere`].
    pub fn with_moving_keep_out_sphere(
        self,
        sphere: LinkSphere,
        obstacle: ObstacleSphere,
        motion: ObstacleMotion,
        gamma: f64,
    ) -> Result<Self, Error> {
        let set = self.with_keep_out_sphere(sphere, obstacle, gamma)?;
        let row = set.constraints.len() - 1;
        set.with_obstacle_motion(row, motion)
    }

    /// Makes the obstacle of the keep-out sphere in row `row` move: its centre
    /// becomes `o + motion(t)`, one polynomial per base axis (SPEC 11), replacing
    /// any motion it had. The motions' values at rest are not checked against the
    /// sphere: a centre that meets the link point at some time is an error of the
    /// evaluation at that time.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] for a row out of range,
    /// [`Error::InvalidModel`] for a row that is not a keep-out sphere.
    pub fn with_obstacle_motion(
        mut self,
        row: usize,
        motion: ObstacleMotion,
    ) -> Result<Self, Error> {
        self.check_motion_row(
            row,
            |c| matches!(c, RobotConstraint::KeepOutSphere { .. }),
            "constraint row of an obstacle motion (expected below the row count)",
            "obstacle motion",
            "only a keep-out sphere's obstacle can move; the row is another kind",
        )?;
        self.obstacle_motions[row] = Some(Box::new(motion));
        Ok(self)
    }

    /// That `row` exists and is of the kind a motion needs.
    fn check_motion_row(
        &self,
        row: usize,
        kind: fn(&RobotConstraint) -> bool,
        out_of_range: &'static str,
        what: &'static str,
        reason: &'static str,
    ) -> Result<(), Error> {
        match self.constraints.get(row) {
            None => Err(Error::DimensionMismatch {
                what: out_of_range,
                expected: self.constraints.len(),
                got: row,
            }),
            Some(c) if kind(c) => Ok(()),
            Some(_) => Err(Error::InvalidModel { what, reason }),
        }
    }

    /// The motion of the obstacle of row `i`, if it moves.
    pub fn obstacle_motion(&self, i: usize) -> Option<&ObstacleMotion> {
        self.obstacle_motions.get(i)?.as_deref()
    }

    /// Makes the plane in row `row` (a plane or a box face) move along its unit
    /// normal: `h = n^T p - d + m(t)`, `m` in metres (SPEC 11), replacing any
    /// motion it had. `y'` gains `m'(t)` and `b` gains `m''(t)`; the row `a` does
    /// not change.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] for a row out of range,
    /// [`Error::InvalidModel`] for a row that is not a plane.
    pub fn with_plane_motion(
        mut self,
        row: usize,
        motion: PiecewisePolynomial,
    ) -> Result<Self, Error> {
        self.check_motion_row(
            row,
            |c| matches!(c, RobotConstraint::Plane { .. }),
            "constraint row of a plane motion (expected below the row count)",
            "plane motion",
            "only a plane (or a box face) can move along its normal; the row is another kind",
        )?;
        self.offset_motions[row] = Some(motion);
        Ok(self)
    }

    /// The motion of the plane of row `i` along its unit normal, if it moves.
    pub fn plane_motion(&self, i: usize) -> Option<&PiecewisePolynomial> {
        self.offset_motions.get(i)?.as_ref()
    }

    /// The obstacle centre of the keep-out sphere in row `i` at time `t`: its
    /// measured centre predicted to `t` (SPEC 13) if one is set, else `o + m(t)`;
    /// `None` for a row that is not a keep-out sphere.
    pub fn obstacle_center_at(&self, i: usize, t: f64) -> Option<[f64; 3]> {
        let RobotConstraint::KeepOutSphere {
            obstacle_center, ..
        } = self.constraints.get(i)?
        else {
            return None;
        };
        if let Some(Some(state)) = self.measured_obstacles.get(i) {
            return Some(state.predict(t).0);
        }
        let mut center = *obstacle_center;
        if let Some(motion) = self.obstacle_motion(i) {
            for (c, m) in center.iter_mut().zip(motion) {
                *c += m.value(t);
            }
        }
        Some(center)
    }

    /// `lower <= q_j <= upper` as two constraints (upper first). Infinite bounds (a
    /// continuous joint) add nothing on that side.
    ///
    /// # Errors
    /// Joint out of range, NaN bounds, `lower >= upper`, gamma.
    pub fn with_joint_position_limits(
        mut self,
        joint: usize,
        lower: f64,
        upper: f64,
        gamma: f64,
    ) -> Result<Self, Error> {
        self.check_joint(joint)?;
        if lower.is_nan() || upper.is_nan() || lower >= upper {
            return Err(Error::InvalidModel {
                what: "joint position limits",
                reason: "need lower < upper (not NaN)",
            });
        }
        check_gamma(self.constraints.len(), gamma)?;
        if upper.is_finite() {
            self = self.push(
                RobotConstraint::JointPosition {
                    joint,
                    limit: upper,
                    sign: 1.0,
                },
                gamma,
            )?;
        }
        if lower.is_finite() {
            self = self.push(
                RobotConstraint::JointPosition {
                    joint,
                    limit: lower,
                    sign: -1.0,
                },
                gamma,
            )?;
        }
        Ok(self)
    }

    /// `|q'_j| <= limit` as two constraints of relative degree 1 (`q'_j <= limit` first).
    ///
    /// # Errors
    /// Joint out of range, `limit` not finite and `> 0`, gamma.
    pub fn with_joint_velocity_limit(
        self,
        joint: usize,
        limit: f64,
        gamma: f64,
    ) -> Result<Self, Error> {
        self.check_joint(joint)?;
        if !(limit > 0.0 && limit.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "joint velocity limit",
                value: limit,
                reason: "must be finite and > 0",
            });
        }
        self.push(
            RobotConstraint::JointVelocity {
                joint,
                limit,
                sign: 1.0,
            },
            gamma,
        )?
        .push(
            RobotConstraint::JointVelocity {
                joint,
                limit,
                sign: -1.0,
            },
            gamma,
        )
    }

    /// The axis `axis` of `link` within `angle` (rad, in `(0, pi)`) of `direction`.
    ///
    /// # Errors
    /// Link out of range, zero or non-finite vectors, angle outside `(0, pi)`, gamma.
    pub fn with_orientation_cone(
        self,
        link: usize,
        axis: [f64; 3],
        direction: [f64; 3],
        angle: f64,
        gamma: f64,
    ) -> Result<Self, Error> {
        self.check_link(link)?;
        let axis = normalized("cone axis", &axis)?;
        let direction = normalized("cone direction", &direction)?;
        if !(angle > 0.0 && angle < std::f64::consts::PI) {
            return Err(Error::InvalidParameter {
                name: "cone angle",
                value: angle,
                reason: "must lie in (0, pi)",
            });
        }
        self.push(
            RobotConstraint::OrientationCone {
                link,
                axis,
                direction,
                cos_angle: angle.cos(),
            },
            gamma,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constraint_model::ConstraintModel;
    use crate::outputs::ConstraintOutputs;

    /// A point mass on the x axis under a constant load: `M = mass`, `c + g = g0`
    /// (a force), the point at `(q, 0, 0)`. Its data is the position and the bias.
    #[derive(Clone)]
    struct Slider {
        mass: f64,
        g0: f64,
    }

    impl RigidBodyDynamics for Slider {
        type Data = [f64; 2];
        fn new_data(&self) -> [f64; 2] {
            [0.0, self.g0]
        }
        fn dof(&self) -> usize {
            1
        }
        fn link_count(&self) -> usize {
            1
        }
        fn update(&self, data: &mut [f64; 2], q: &[f64], _qd: &[f64]) -> Result<(), Error> {
            data[0] = q[0];
            Ok(())
        }
        fn solve_mass(&self, _: &[f64; 2], rhs: &mut [f64]) -> Result<(), Error> {
            rhs[0] /= self.mass;
            Ok(())
        }
        fn bias<'d>(&self, data: &'d [f64; 2]) -> Result<&'d [f64], Error> {
            Ok(&data[1..])
        }
        fn point_position(&self, d: &[f64; 2], _: usize, p: &[f64; 3]) -> Result<[f64; 3], Error> {
            Ok([d[0] + p[0], p[1], p[2]])
        }
        fn point_jacobian(
            &self,
            _: &[f64; 2],
            _: usize,
            _: &[f64; 3],
            out: &mut [f64],
        ) -> Result<(), Error> {
            out.copy_from_slice(&[1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
            Ok(())
        }
        fn point_bias_acceleration(
            &self,
            _: &[f64; 2],
            _: usize,
            _: &[f64; 3],
        ) -> Result<[f64; 6], Error> {
            Ok([0.0; 6])
        }
        fn frame_axis(&self, _: &[f64; 2], _: usize, axis: &[f64; 3]) -> Result<[f64; 3], Error> {
            Ok(*axis)
        }
    }

    fn slider() -> Slider {
        Slider { mass: 2.0, g0: 6.0 }
    }

    /// The sphere of radius 0.1 at the slider's point and the obstacle of radius 0.2
    /// at `x = -1`.
    fn spheres() -> (LinkSphere, ObstacleSphere) {
        (
            LinkSphere {
                link: 0,
                center: [0.0; 3],
                radius: 0.1,
            },
            ObstacleSphere {
                center: [-1.0, 0.0, 0.0],
                radius: 0.2,
            },
        )
    }

    fn evaluate<M: ConstraintModel>(model: &M, t: Option<f64>, x: &[f64]) -> ConstraintOutputs {
        let mut out = model.outputs().unwrap();
        let mut data = model.new_data();
        match t {
            Some(t) => model.evaluate_at(t, x, &mut data, &mut out).unwrap(),
            None => model.evaluate(x, &mut data, &mut out).unwrap(),
        }
        out
    }

    #[test]
    fn slider_closed_forms() {
        // M = 2, c + g = 6: q'' = (tau - 6) / 2.
        let slider = slider();
        let model = RobotConstraints::new(slider)
            .unwrap()
            .with_plane(0, [0.0; 3], [2.0, 0.0, 0.0], 1.0, -1.0)
            .unwrap()
            .with_joint_velocity_limit(0, 0.5, -1.0)
            .unwrap()
            .with_keep_out_sphere(spheres().0, spheres().1, -1.0)
            .unwrap();
        let out = evaluate(&model, None, &[0.3, 0.4]);
        // Plane 2 x <= 1 normalised: x - 0.5 <= 0; y'' = q''.
        assert!((out.xi(0)[0] + 0.2).abs() < 1e-15 && (out.xi(0)[1] - 0.4).abs() < 1e-15);
        assert_eq!((out.a(0)[0], out.b(0)), (0.5, -3.0));
        // q' <= 0.5 and -q' <= 0.5, relative degree 1.
        assert_eq!(
            (out.xi(1)[0], out.a(1)[0], out.b(1)),
            (0.4 - 0.5, 0.5, -3.0)
        );
        assert_eq!(
            (out.xi(2)[0], out.a(2)[0], out.b(2)),
            (-0.4 - 0.5, -0.5, 3.0)
        );
        // Sphere: h = 0.3 - (q + 1), moving straight away, no curvature.
        assert!((out.xi(3)[0] + 1.0).abs() < 1e-15);
        assert_eq!((out.xi(3)[1], out.a(3)[0], out.b(3)), (-0.4, -0.5, 3.0));
    }

    fn polynomial(knots: Vec<f64>, coefficients: &[Vec<f64>]) -> PiecewisePolynomial {
        PiecewisePolynomial::new(knots, coefficients).unwrap()
    }

    #[test]
    fn a_moving_obstacle_adds_its_velocity_and_acceleration() {
        // Obstacle centre x(t) = -1 + 0.5 t + 0.25 t^2 on [0, 2): at t = 1 it is at
        // -0.25 with o' = 1 and o'' = 0.5; y and z stay.
        let slider = slider();
        let motion = [
            polynomial(vec![0.0, 2.0], &[vec![0.0, 0.5, 0.25]]),
            PiecewisePolynomial::constant(0.0).unwrap(),
            PiecewisePolynomial::constant(0.0).unwrap(),
        ];
        let model = RobotConstraints::new(slider)
            .unwrap()
            .with_moving_keep_out_sphere(spheres().0, spheres().1, motion, -1.0)
            .unwrap();
        assert!(model.is_time_varying());
        assert_eq!(model.obstacle_center_at(0, 1.0), Some([-0.25, 0.0, 0.0]));
        let out = evaluate(&model, Some(1.0), &[0.3, 0.4]);
        // d = 0.55, u = +1: h = 0.3 - 0.55, y' = -(0.4 - 1), a = -1/2 unchanged,
        // b = -(0 - o'') - J q''_0 = 0.5 + 3.
        assert!((out.xi(0)[0] + 0.25).abs() < 1e-15);
        assert!((out.xi(0)[1] - 0.6).abs() < 1e-15);
        assert_eq!((out.a(0)[0], out.b(0)), (-0.5, 3.5));
        // At time 0 the centre is at -1 with the motion's start velocity 0.5;
        // without a time the moving model is an error.
        let out = evaluate(&model, Some(0.0), &[0.3, 0.4]);
        let mut data = model.new_data();
        let mut scratch = model.outputs().unwrap();
        assert_eq!(
            model.evaluate(&[0.3, 0.4], &mut data, &mut scratch),
            Err(Error::TimeRequired)
        );
        assert!((out.xi(0)[0] + 1.0).abs() < 1e-15);
        assert!((out.xi(0)[1] + 0.4 - 0.5).abs() < 1e-15);
        assert_eq!(out.b(0), 3.5);
    }

    #[test]
    fn a_plane_moving_along_its_normal_adds_m_and_its_derivatives() {
        // The plane 2 x <= 1 (unit normal: x - 0.5 <= 0) moving by
        // m(t) = 0.1 t + 0.3 t^2 in metres along the normal.
        let at_rest = RobotConstraints::new(slider())
            .unwrap()
            .with_plane(0, [0.0; 3], [2.0, 0.0, 0.0], 1.0, -1.0)
            .unwrap();
        let motion = polynomial(vec![0.0, 2.0], &[vec![0.0, 0.1, 0.3]]);
        let moving = at_rest
            .clone()
            .with_plane_motion(0, motion.clone())
            .unwrap();
        assert!(moving.is_time_varying() && !at_rest.is_time_varying());
        assert_eq!(moving.plane_motion(0), Some(&motion));
        let (t, x) = (0.5, [0.3, 0.4]);
        let still = evaluate(&at_rest, None, &x);
        let out = evaluate(&moving, Some(t), &x);
        // h = x - 0.5 + m, y' = x' + m', a = 1/2, b = -g0/M + m'' = -3 + 0.6.
        assert!((out.xi(0)[0] - (0.3 - 0.5 + 0.05 + 0.075)).abs() < 1e-15);
        assert!((out.xi(0)[1] - (0.4 + 0.1 + 0.3)).abs() < 1e-15);
        assert_eq!(out.a(0), still.a(0));
        assert!((out.b(0) - (still.b(0) + 0.6)).abs() < 1e-15);
        assert_eq!(still.b(0), -3.0);
        // Only planes move along a normal.
        let sphere = RobotConstraints::new(slider())
            .unwrap()
            .with_keep_out_sphere(spheres().0, spheres().1, -1.0)
            .unwrap();
        assert!(matches!(
            sphere.with_plane_motion(0, motion.clone()),
            Err(Error::InvalidModel { .. })
        ));
        assert!(matches!(
            at_rest.with_plane_motion(1, motion),
            Err(Error::DimensionMismatch { got: 1, .. })
        ));
    }

    #[test]
    fn a_measured_obstacle_or_offset_equals_the_planned_motion_of_the_same_acceleration() {
        use crate::{Measurement, ObstacleState, OffsetState};
        // The obstacle of `spheres()` moving along x with c(t) = -1 + 0.5 t +
        // 0.25 t^2 (o'' = 0.5): planned as a motion, or measured at t = 0.4.
        let motion = [
            polynomial(vec![0.0, 2.0], &[vec![0.0, 0.5, 0.25]]),
            PiecewisePolynomial::constant(0.0).unwrap(),
            PiecewisePolynomial::constant(0.0).unwrap(),
        ];
        let (sphere, obstacle) = spheres();
        let planned = RobotConstraints::new(slider())
            .unwrap()
            .with_moving_keep_out_sphere(sphere, obstacle, motion, -1.0)
            .unwrap()
            .with_plane(0, [0.0; 3], [1.0, 0.0, 0.0], 0.5, -1.0)
            .unwrap()
            .with_plane_motion(1, polynomial(vec![0.0, 2.0], &[vec![0.0, 0.1, 0.3]]))
            .unwrap();
        let mut measured = RobotConstraints::new(slider())
            .unwrap()
            .with_keep_out_sphere(sphere, obstacle, -1.0)
            .unwrap()
            .with_plane(0, [0.0; 3], [1.0, 0.0, 0.0], 0.5, -1.0)
            .unwrap();
        let t0 = 0.4;
        let state = ObstacleState {
            time: t0,
            position: [-1.0 + 0.5 * t0 + 0.25 * t0 * t0, 0.0, 0.0],
            velocity: [0.5 + 0.5 * t0, 0.0, 0.0],
            acceleration: [0.5, 0.0, 0.0],
        };
        measured
            .set_measurement(0, &Measurement::Obstacle(state))
            .unwrap();
        // The plane n^T p <= 0.5 - m(t): its measured offset is d = 0.5 - m.
        let m = |t: f64| 0.1 * t + 0.3 * t * t;
        let offset = OffsetState {
            time: t0,
            offset: 0.5 - m(t0),
            rate: -(0.1 + 0.6 * t0),
            acceleration: -0.6,
        };
        measured
            .set_measurement(1, &Measurement::Offset(offset))
            .unwrap();
        assert!(measured.is_time_varying());
        for t in [0.4, 0.7, 1.5] {
            let a = evaluate(&planned, Some(t), &[0.3, 0.4]);
            let b = evaluate(&measured, Some(t), &[0.3, 0.4]);
            for i in 0..2 {
                for j in 0..2 {
                    assert!(
                        (a.xi(i)[j] - b.xi(i)[j]).abs() < 1e-14,
                        "t {t} row {i} y^({j})"
                    );
                }
                assert!((a.b(i) - b.b(i)).abs() < 1e-14, "t {t} row {i} b");
                assert_eq!(a.a(i), b.a(i));
            }
            let c = measured.obstacle_center_at(0, t).unwrap();
            assert!((c[0] - planned.obstacle_center_at(0, t).unwrap()[0]).abs() < 1e-15);
        }
        // A keep-out sphere takes no offset, a plane no obstacle; Clear returns
        // to the geometry at rest.
        assert!(measured
            .set_measurement(0, &Measurement::Offset(offset))
            .is_err());
        assert!(measured
            .set_measurement(1, &Measurement::Obstacle(state))
            .is_err());
        measured.set_measurement(0, &Measurement::Clear).unwrap();
        measured.set_measurement(1, &Measurement::Clear).unwrap();
        assert!(!measured.is_time_varying());
    }

    #[test]
    fn obstacle_motions_need_a_keep_out_sphere_row() {
        let slider = slider();
        let still = || {
            [
                PiecewisePolynomial::constant(0.0).unwrap(),
                PiecewisePolynomial::constant(0.0).unwrap(),
                PiecewisePolynomial::constant(0.0).unwrap(),
            ]
        };
        let model = RobotConstraints::new(slider)
            .unwrap()
            .with_plane(0, [0.0; 3], [1.0, 0.0, 0.0], 0.5, -1.0)
            .unwrap();
        assert!(!model.is_time_varying());
        assert!(matches!(
            model.clone().with_obstacle_motion(0, still()),
            Err(Error::InvalidModel { .. })
        ));
        assert!(matches!(
            model.with_obstacle_motion(1, still()),
            Err(Error::DimensionMismatch {
                expected: 1,
                got: 1,
                ..
            })
        ));
    }

    #[test]
    fn one_model_is_shared_by_threads_each_with_its_own_data() {
        fn send_and_sync<T: Send + Sync>(_: &T) {}
        let model = RobotConstraints::new(slider())
            .unwrap()
            .with_plane(0, [0.0; 3], [1.0, 0.0, 0.0], 0.5, -1.0)
            .unwrap();
        send_and_sync(&model);
        let shared = std::sync::Arc::new(model);
        let rows: Vec<(f64, f64)> = std::thread::scope(|scope| {
            let handles: Vec<_> = [0.1, 0.2]
                .into_iter()
                .map(|q| {
                    let m = std::sync::Arc::clone(&shared);
                    scope.spawn(move || {
                        let out = evaluate(&m, None, &[q, 0.0]);
                        (out.xi(0)[0], out.a(0)[0])
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        assert_eq!(rows, vec![(0.1 - 0.5, 0.5), (0.2 - 0.5, 0.5)]);
    }

    #[test]
    fn a_point_keeps_out_of_a_ball_and_radii_are_checked() {
        // The slider's point (radius 0) against the obstacle of radius 0.2 at -1:
        // h = 0.2 - (q + 1).
        let point = LinkSphere {
            radius: 0.0,
            ..spheres().0
        };
        let model = RobotConstraints::new(slider())
            .unwrap()
            .with_keep_out_sphere(point, spheres().1, -1.0)
            .unwrap();
        let out = evaluate(&model, None, &[0.3, 0.4]);
        assert!((out.xi(0)[0] - (0.2 - 1.3)).abs() < 1e-15);
        for bad in [-0.1, f64::NAN, f64::INFINITY] {
            let sphere = LinkSphere {
                radius: bad,
                ..spheres().0
            };
            assert!(matches!(
                RobotConstraints::new(slider())
                    .unwrap()
                    .with_keep_out_sphere(sphere, spheres().1, -1.0),
                Err(Error::InvalidParameter {
                    name: "sphere radius",
                    ..
                })
            ));
            let obstacle = ObstacleSphere {
                radius: bad,
                ..spheres().1
            };
            assert!(matches!(
                RobotConstraints::new(slider())
                    .unwrap()
                    .with_keep_out_sphere(spheres().0, obstacle, -1.0),
                Err(Error::InvalidParameter {
                    name: "obstacle radius",
                    ..
                })
            ));
        }
    }

    #[test]
    fn data_of_another_constraint_set_is_refused() {
        let one = RobotConstraints::new(slider())
            .unwrap()
            .with_plane(0, [0.0; 3], [1.0, 0.0, 0.0], 0.5, -1.0)
            .unwrap();
        let two = one
            .clone()
            .with_plane(0, [0.1, 0.0, 0.0], [1.0, 0.0, 0.0], 0.5, -1.0)
            .unwrap();
        let mut out = one.outputs().unwrap();
        assert!(matches!(
            one.evaluate(&[0.1, 0.0], &mut two.new_data(), &mut out),
            Err(Error::InvalidModel { .. })
        ));
    }
}
