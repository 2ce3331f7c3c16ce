//! Constraints on a rigid-body mechanical plant `M(q) q'' + c(q, q') + g(q) = tau`,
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
//! (six solves with the cached factor), and `M^-1` itself (n solves) if there are joint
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

use std::sync::{Mutex, PoisonError, TryLockError};

use crate::error::Error;
use crate::motion::PiecewisePolynomial;
use crate::outputs::{check_gamma, check_vector, dot, ConstraintModel, ConstraintOutputs};

/// What the constraints of [`RobotConstraints`] need from a rigid-body dynamics
/// implementation at one state. `update` computes everything for `(q, q')`; the other
/// methods read that state. A link is an index `0..link_count()` of the
/// implementation's frames; points and axes are given in that link's coordinates,
/// results are in base coordinates.
pub trait RigidBodyDynamics {
    /// Number `n` of joints.
    fn dof(&self) -> usize;
    /// Number of link frames a constraint can be attached to.
    fn link_count(&self) -> usize;
    /// Kinematics, `M(q)`, its factorisation and the bias `c(q, q') + g(q)` at the
    /// state. Must not allocate.
    ///
    /// # Errors
    /// Any failure of the dynamics (for example a mass matrix that is not positive
    /// definite), as a library error.
    fn update(&mut self, q: &[f64], qd: &[f64]) -> Result<(), Error>;
    /// Overwrites `rhs` (length `n`) with `M^-1 rhs`, using the cached factor.
    ///
    /// # Errors
    /// Wrong length, or no state computed.
    fn solve_mass(&self, rhs: &mut [f64]) -> Result<(), Error>;
    /// The bias `c(q, q') + g(q)` (length `n`).
    ///
    /// # Errors
    /// No state computed.
    fn bias(&self) -> Result<&[f64], Error>;
    /// Base-frame position of `point` on `link`.
    ///
    /// # Errors
    /// Link out of range, or no state computed.
    fn point_position(&self, link: usize, point: &[f64; 3]) -> Result<[f64; 3], Error>;
    /// The `6 x n` geometric Jacobian `[linear; angular]` of `point` on `link`, written
    /// column-major into `out` (length `6 n`): entry (row `r`, joint `j`) is
    /// `out[6 j + r]`.
    ///
    /// # Errors
    /// Link out of range, wrong length, or no state computed.
    fn point_jacobian(&self, link: usize, point: &[f64; 3], out: &mut [f64]) -> Result<(), Error>;
    /// `J'(q, q') q'` of `point` on `link`, `[linear; angular]`: the point's
    /// acceleration and the link's angular acceleration at `q'' = 0`.
    ///
    /// # Errors
    /// Link out of range, or no state computed.
    fn point_bias_acceleration(&self, link: usize, point: &[f64; 3]) -> Result<[f64; 6], Error>;
    /// The base-frame direction of `axis`, given in `link`'s coordinates.
    ///
    /// # Errors
    /// Link out of range, or no state computed.
    fn frame_axis(&self, link: usize, axis: &[f64; 3]) -> Result<[f64; 3], Error>;
}

/// One constraint kind of [`RobotConstraints`]; the maths of each is on its variant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MechanicalConstraint {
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

impl MechanicalConstraint {
    fn relative_degree(&self) -> usize {
        match self {
            MechanicalConstraint::JointVelocity { .. } => 1,
            _ => 2,
        }
    }
}

/// The dynamics and the per-sample buffers, mutated in [`ConstraintModel::evaluate`].
/// Per distinct link point `k` (shared by every constraint on it): its position, its
/// `6 x n` Jacobian `J_k`, `J_k q'`, `J_k' q'`, `J_k q''_0` and the mobility
/// `M^-1 J_k^T`, so that a constraint's row is a combination of six precomputed
/// columns and costs no solve of its own.
#[derive(Debug, Clone)]
struct Evaluation<D> {
    dynamics: D,
    /// Free acceleration `q''_0 = -M^-1 (c + g)`.
    free_acceleration: Vec<f64>,
    /// `M^-1`, column `j` at `j n..(j + 1) n`; filled only with joint constraints.
    inverse_mass: Vec<f64>,
    position: Vec<[f64; 3]>,
    /// `6 x n` per point, column-major.
    jacobian: Vec<f64>,
    velocity: Vec<[f64; 6]>,
    bias_acceleration: Vec<[f64; 6]>,
    free_point_acceleration: Vec<[f64; 6]>,
    /// `M^-1 J_k^T` per point: row `r` of `J_k` solved, at `(6 k + r) n..`.
    mobility: Vec<f64>,
}

/// Constraints on a rigid-body plant (module docs): planes and box faces on link
/// points, keep-out spheres, joint position and velocity limits, orientation cones.
///
/// [`ConstraintModel::evaluate`] takes `&self`, and [`crate::InvarianceFilter`] calls it
/// so; updating the dynamics needs `&mut`. The dynamics and buffers therefore sit in
/// one `Mutex`, taken with `try_lock` once per sample (two uncontended atomic
/// operations, no allocation, beside tens of microseconds of dynamics): the model is
/// `Send` and `Sync` for any `Send` dynamics, so it can sit in a Python object or be
/// shared by threads, and a second evaluation while one runs (from another thread,
/// or re-entrantly from the dynamics) is an error, never a deadlock.
#[derive(Debug)]
pub struct RobotConstraints<D> {
    dof: usize,
    links: usize,
    constraints: Vec<MechanicalConstraint>,
    relative_degrees: Vec<usize>,
    gammas: Vec<f64>,
    /// Distinct `(link, point)` pairs the constraints are attached to.
    points: Vec<(usize, [f64; 3])>,
    /// Per constraint, its index into `points` (unused for joint constraints).
    point_of: Vec<usize>,
    has_joint_constraints: bool,
    /// Per constraint, the motion `m(t)` of its obstacle centre, one polynomial
    /// per base axis (keep-out spheres only; SPEC 11).
    obstacle_motions: Vec<Option<Box<ObstacleMotion>>>,
    /// Per constraint, the motion `m(t)` of a plane along its unit normal (planes
    /// only; SPEC 11).
    offset_motions: Vec<Option<PiecewisePolynomial>>,
    evaluation: Mutex<Evaluation<D>>,
}

/// The displacement `m(t)` of an obstacle centre from its position at rest, one
/// piecewise polynomial of time per base axis `x, y, z` (SPEC 11).
pub type ObstacleMotion = [PiecewisePolynomial; 3];

impl<D: Clone> Clone for RobotConstraints<D> {
    /// A copy with its own dynamics and buffers (waits for an evaluation that
    /// runs on another thread).
    fn clone(&self) -> Self {
        let evaluation = self
            .evaluation
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .clone();
        Self {
            dof: self.dof,
            links: self.links,
            constraints: self.constraints.clone(),
            relative_degrees: self.relative_degrees.clone(),
            gammas: self.gammas.clone(),
            points: self.points.clone(),
            point_of: self.point_of.clone(),
            has_joint_constraints: self.has_joint_constraints,
            obstacle_motions: self.obstacle_motions.clone(),
            offset_motions: self.offset_motions.clone(),
            evaluation: Mutex::new(evaluation),
        }
    }
}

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
            has_joint_constraints: false,
            obstacle_motions: Vec::new(),
            offset_motions: Vec::new(),
            evaluation: Mutex::new(Evaluation {
                dynamics,
                free_acceleration: vec![0.0; dof],
                inverse_mass: Vec::new(),
                position: Vec::new(),
                jacobian: Vec::new(),
                velocity: Vec::new(),
                bias_acceleration: Vec::new(),
                free_point_acceleration: Vec::new(),
                mobility: Vec::new(),
            }),
        })
    }

    /// The constraints, in output order.
    pub fn constraints(&self) -> &[MechanicalConstraint] {
        &self.constraints
    }

    /// Gives the dynamics back.
    pub fn into_dynamics(self) -> D {
        // The buffers are rewritten at every evaluation, so a poisoned lock
        // (a panic inside a user's dynamics) leaves nothing to repair.
        self.evaluation
            .into_inner()
            .unwrap_or_else(PoisonError::into_inner)
            .dynamics
    }

    fn push(mut self, constraint: MechanicalConstraint, gamma: f64) -> Result<Self, Error> {
        check_gamma(self.constraints.len(), gamma)?;
        let attached = match constraint {
            MechanicalConstraint::Plane { link, point, .. } => Some((link, point)),
            MechanicalConstraint::KeepOutSphere { link, center, .. } => Some((link, center)),
            MechanicalConstraint::OrientationCone { link, .. } => Some((link, [0.0; 3])),
            _ => None,
        };
        let n = self.dof;
        let evaluation = self
            .evaluation
            .get_mut()
            .unwrap_or_else(PoisonError::into_inner);
        match attached {
            Some(key) => {
                let k = match self.points.iter().position(|p| *p == key) {
                    Some(k) => k,
                    None => {
                        self.points.push(key);
                        evaluation.position.push([0.0; 3]);
                        evaluation.jacobian.resize(6 * n * self.points.len(), 0.0);
                        evaluation.mobility.resize(6 * n * self.points.len(), 0.0);
                        evaluation.velocity.push([0.0; 6]);
                        evaluation.bias_acceleration.push([0.0; 6]);
                        evaluation.free_point_acceleration.push([0.0; 6]);
                        self.points.len() - 1
                    }
                };
                self.point_of.push(k);
            }
            None => {
                self.has_joint_constraints = true;
                evaluation.inverse_mass.resize(n * n, 0.0);
                self.point_of.push(0);
            }
        }
        self.relative_degrees.push(constraint.relative_degree());
        self.obstacle_motions.push(None);
        self.offset_motions.push(None);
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
            MechanicalConstraint::Plane {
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

    /// A sphere of `radius` centred at `center` on `link` outside the obstacle sphere
    /// `(obstacle_center, obstacle_radius)`.
    ///
    /// # Errors
    /// Link out of range, non-finite values, `radius <= 0`, `obstacle_radius < 0`.
    pub fn with_keep_out_sphere(
        self,
        link: usize,
        center: [f64; 3],
        radius: f64,
        obstacle_center: [f64; 3],
        obstacle_radius: f64,
        gamma: f64,
    ) -> Result<Self, Error> {
        self.check_link(link)?;
        check_point("sphere centre", &center)?;
        check_point("obstacle centre", &obstacle_center)?;
        if !(radius > 0.0 && radius.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "sphere radius",
                value: radius,
                reason: "must be finite and > 0",
            });
        }
        if !(obstacle_radius >= 0.0 && obstacle_radius.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "obstacle radius",
                value: obstacle_radius,
                reason: "must be finite and >= 0",
            });
        }
        self.push(
            MechanicalConstraint::KeepOutSphere {
                link,
                center,
                radius,
                obstacle_center,
                obstacle_radius,
            },
            gamma,
        )
    }

    /// A keep-out sphere as [`RobotConstraints::with_keep_out_sphere`] whose
    /// obstacle moves: its centre is `obstacle_center + motion(t)` (SPEC 11).
    ///
    /// # Errors
    /// As [`RobotConstraints::with_keep_out_sphere`].
    #[allow(clippy::too_many_arguments)]
    pub fn with_moving_keep_out_sphere(
        self,
        link: usize,
        center: [f64; 3],
        radius: f64,
        obstacle_center: [f64; 3],
        obstacle_radius: f64,
        motion: ObstacleMotion,
        gamma: f64,
    ) -> Result<Self, Error> {
        let set = self.with_keep_out_sphere(
            link,
            center,
            radius,
            obstacle_center,
            obstacle_radius,
            gamma,
        )?;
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
            |c| matches!(c, MechanicalConstraint::KeepOutSphere { .. }),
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
        kind: fn(&MechanicalConstraint) -> bool,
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
            |c| matches!(c, MechanicalConstraint::Plane { .. }),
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

    /// True when some obstacle or plane moves.
    pub fn is_time_varying(&self) -> bool {
        self.obstacle_motions.iter().any(Option::is_some)
            || self.offset_motions.iter().any(Option::is_some)
    }

    /// The obstacle centre `o + m(t)` of the keep-out sphere in row `i` at time
    /// `t`; `None` for a row that is not a keep-out sphere.
    pub fn obstacle_center_at(&self, i: usize, t: f64) -> Option<[f64; 3]> {
        let MechanicalConstraint::KeepOutSphere {
            obstacle_center, ..
        } = self.constraints.get(i)?
        else {
            return None;
        };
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
                MechanicalConstraint::JointPosition {
                    joint,
                    limit: upper,
                    sign: 1.0,
                },
                gamma,
            )?;
        }
        if lower.is_finite() {
            self = self.push(
                MechanicalConstraint::JointPosition {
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
            MechanicalConstraint::JointVelocity {
                joint,
                limit,
                sign: 1.0,
            },
            gamma,
        )?
        .push(
            MechanicalConstraint::JointVelocity {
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
            MechanicalConstraint::OrientationCone {
                link,
                axis,
                direction,
                cos_angle: angle.cos(),
            },
            gamma,
        )
    }
}

/// `row^T v[offset..offset + 3]`.
fn dot3(row: &[f64; 3], v: &[f64; 6], offset: usize) -> f64 {
    row[0] * v[offset] + row[1] * v[offset + 1] + row[2] * v[offset + 2]
}

/// `J v` for the column-major `6 x n` Jacobian.
fn jacobian_times(jacobian: &[f64], v: &[f64]) -> [f64; 6] {
    let mut out = [0.0; 6];
    for (column, vj) in jacobian.chunks_exact(6).zip(v) {
        for (o, c) in out.iter_mut().zip(column) {
            *o += c * vj;
        }
    }
    out
}

impl<D: RigidBodyDynamics> ConstraintModel for RobotConstraints<D> {
    fn state_dim(&self) -> usize {
        2 * self.dof
    }

    fn input_dim(&self) -> usize {
        self.dof
    }

    fn relative_degrees(&self) -> &[usize] {
        &self.relative_degrees
    }

    fn gammas(&self) -> &[f64] {
        &self.gammas
    }

    /// At time `0` (SPEC 11): see [`ConstraintModel::evaluate_at`].
    fn evaluate(&self, x: &[f64], out: &mut ConstraintOutputs) -> Result<(), Error> {
        self.evaluate_at(0.0, x, out)
    }

    fn evaluate_at(&self, t: f64, x: &[f64], out: &mut ConstraintOutputs) -> Result<(), Error> {
        check_vector("state", x, 2 * self.dof)?;
        out.check_layout(&self.relative_degrees, self.dof)?;
        let mut guard = match self.evaluation.try_lock() {
            Ok(guard) => guard,
            Err(TryLockError::Poisoned(poisoned)) => poisoned.into_inner(),
            Err(TryLockError::WouldBlock) => {
                return Err(Error::InvalidModel {
                    what: "robot constraints",
                    reason:
                        "evaluated while another evaluation runs (concurrently or re-entrantly)",
                })
            }
        };
        let ev = &mut *guard;
        let n = self.dof;
        let (q, qd) = x.split_at(n);
        let dynamics = &mut ev.dynamics;
        dynamics.update(q, qd)?;
        // Once per sample: q''_0 = -M^-1 (c + g), then per distinct point its
        // kinematics and M^-1 J^T, so that b_i = curvature + J_h q''_0 and
        // a_i = M^-1 J_h^T need no solve per constraint.
        let free = &mut ev.free_acceleration;
        for (f, b) in free.iter_mut().zip(dynamics.bias()?) {
            *f = -b;
        }
        dynamics.solve_mass(free)?;
        if self.has_joint_constraints {
            for (j, column) in ev.inverse_mass.chunks_exact_mut(n).enumerate() {
                column.fill(0.0);
                column[j] = 1.0;
                dynamics.solve_mass(column)?;
            }
        }
        for (k, &(link, point)) in self.points.iter().enumerate() {
            let jacobian = &mut ev.jacobian[6 * n * k..6 * n * (k + 1)];
            dynamics.point_jacobian(link, &point, jacobian)?;
            ev.position[k] = dynamics.point_position(link, &point)?;
            ev.bias_acceleration[k] = dynamics.point_bias_acceleration(link, &point)?;
            ev.velocity[k] = jacobian_times(jacobian, qd);
            ev.free_point_acceleration[k] = jacobian_times(jacobian, free);
            let mobility = &mut ev.mobility[6 * n * k..6 * n * (k + 1)];
            for (r, row) in mobility.chunks_exact_mut(n).enumerate() {
                for (m, column) in row.iter_mut().zip(jacobian.chunks_exact(6)) {
                    *m = column[r];
                }
                dynamics.solve_mass(row)?;
            }
        }
        for (i, (constraint, &k)) in self.constraints.iter().zip(&self.point_of).enumerate() {
            let (xi, a, b) = out.row_mut(i);
            // Point constraints: J_h = row^T J_k[offset..offset + 3], so
            // a = M^-1 J_h^T = sum_r row_r (M^-1 J_k^T)_r.
            let (row, offset, h, curvature, velocity) = match *constraint {
                MechanicalConstraint::Plane { normal, offset, .. } => {
                    let p = &ev.position[k];
                    let h = dot(&normal, p) - offset;
                    (
                        normal,
                        0,
                        h,
                        dot3(&normal, &ev.bias_acceleration[k], 0),
                        ev.velocity[k],
                    )
                }
                MechanicalConstraint::KeepOutSphere {
                    radius,
                    obstacle_center,
                    obstacle_radius,
                    ..
                } => {
                    // SPEC 11: with a moving obstacle o(t), d = p - o(t), the
                    // relative velocity v = J q' - o' and the relative bias
                    // acceleration J' q' - o'' take the place of the point's own;
                    // at rest both differences subtract zeros (bit for bit).
                    let mut center = obstacle_center;
                    let mut v = ev.velocity[k];
                    let mut bias_acceleration = ev.bias_acceleration[k];
                    if let Some(Some(motion)) = self.obstacle_motions.get(i) {
                        let mut m = [0.0; 3];
                        for (axis, polynomial) in motion.iter().enumerate() {
                            polynomial.derivatives(t, &mut m);
                            center[axis] += m[0];
                            v[axis] -= m[1];
                            bias_acceleration[axis] -= m[2];
                        }
                    }
                    let p = &ev.position[k];
                    let d = [p[0] - center[0], p[1] - center[1], p[2] - center[2]];
                    let distance = dot(&d, &d).sqrt();
                    if distance <= 0.0 || !distance.is_finite() {
                        return Err(Error::InvalidModel {
                            what: "keep-out sphere",
                            reason: "the sphere centre is at the obstacle centre (no gradient) or not finite",
                        });
                    }
                    let u = [d[0] / distance, d[1] / distance, d[2] / distance];
                    let along = dot3(&u, &v, 0);
                    let speed2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
                    let curvature =
                        -dot3(&u, &bias_acceleration, 0) - (speed2 - along * along) / distance;
                    (
                        [-u[0], -u[1], -u[2]],
                        0,
                        radius + obstacle_radius - distance,
                        curvature,
                        v,
                    )
                }
                MechanicalConstraint::OrientationCone {
                    link,
                    axis,
                    direction,
                    cos_angle,
                } => {
                    let w = dynamics.frame_axis(link, &axis)?;
                    let v = &ev.velocity[k];
                    let omega = [v[3], v[4], v[5]];
                    let w_x_d = cross(&w, &direction);
                    let omega_x_w = cross(&omega, &w);
                    let curvature = -dot3(&w_x_d, &ev.bias_acceleration[k], 3)
                        - dot(&direction, &cross(&omega, &omega_x_w));
                    (
                        [-w_x_d[0], -w_x_d[1], -w_x_d[2]],
                        3,
                        cos_angle - dot(&direction, &w),
                        curvature,
                        *v,
                    )
                }
                MechanicalConstraint::JointPosition { joint, limit, sign } => {
                    for (a, m) in a
                        .iter_mut()
                        .zip(&ev.inverse_mass[joint * n..(joint + 1) * n])
                    {
                        *a = sign * m;
                    }
                    xi[0] = sign * (q[joint] - limit);
                    xi[1] = sign * qd[joint];
                    *b = sign * free[joint];
                    continue;
                }
                MechanicalConstraint::JointVelocity { joint, limit, sign } => {
                    // Relative degree 1: y' = sign q''_j.
                    for (a, m) in a
                        .iter_mut()
                        .zip(&ev.inverse_mass[joint * n..(joint + 1) * n])
                    {
                        *a = sign * m;
                    }
                    xi[0] = sign * qd[joint] - limit;
                    *b = sign * free[joint];
                    continue;
                }
            };
            // Relative degree 2: xi = (h, J_h q'), b = q'^T H_h q' + J_h q''_0 (8).
            let mobility = &ev.mobility[6 * n * k..6 * n * (k + 1)];
            let rows = |r: usize| &mobility[(offset + r) * n..(offset + r + 1) * n];
            for (j, a) in a.iter_mut().enumerate() {
                *a = row[0] * rows(0)[j] + row[1] * rows(1)[j] + row[2] * rows(2)[j];
            }
            xi[0] = h;
            xi[1] = dot3(&row, &velocity, offset);
            *b = curvature + dot3(&row, &ev.free_point_acceleration[k], offset);
            // SPEC 11: a plane moving along its normal adds m, m' and m''.
            if let Some(Some(motion)) = self.offset_motions.get(i) {
                let mut m = [0.0; 3];
                motion.derivatives(t, &mut m);
                xi[0] += m[0];
                xi[1] += m[1];
                *b += m[2];
            }
        }
        out.validate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A point mass on the x axis under a constant load: `M = mass`, `c + g = g0`
    /// (a force), the point at `(q, 0, 0)`.
    #[derive(Clone)]
    struct Slider {
        mass: f64,
        g0: f64,
        q: f64,
    }

    impl RigidBodyDynamics for Slider {
        fn dof(&self) -> usize {
            1
        }
        fn link_count(&self) -> usize {
            1
        }
        fn update(&mut self, q: &[f64], _qd: &[f64]) -> Result<(), Error> {
            self.q = q[0];
            Ok(())
        }
        fn solve_mass(&self, rhs: &mut [f64]) -> Result<(), Error> {
            rhs[0] /= self.mass;
            Ok(())
        }
        fn bias(&self) -> Result<&[f64], Error> {
            Ok(std::slice::from_ref(&self.g0))
        }
        fn point_position(&self, _link: usize, p: &[f64; 3]) -> Result<[f64; 3], Error> {
            Ok([self.q + p[0], p[1], p[2]])
        }
        fn point_jacobian(&self, _: usize, _: &[f64; 3], out: &mut [f64]) -> Result<(), Error> {
            out.copy_from_slice(&[1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
            Ok(())
        }
        fn point_bias_acceleration(&self, _: usize, _: &[f64; 3]) -> Result<[f64; 6], Error> {
            Ok([0.0; 6])
        }
        fn frame_axis(&self, _: usize, axis: &[f64; 3]) -> Result<[f64; 3], Error> {
            Ok(*axis)
        }
    }

    #[test]
    fn slider_closed_forms() {
        // M = 2, c + g = 6: q'' = (tau - 6) / 2.
        let slider = Slider {
            mass: 2.0,
            g0: 6.0,
            q: 0.0,
        };
        let model = RobotConstraints::new(slider)
            .unwrap()
            .with_plane(0, [0.0; 3], [2.0, 0.0, 0.0], 1.0, -1.0)
            .unwrap()
            .with_joint_velocity_limit(0, 0.5, -1.0)
            .unwrap()
            .with_keep_out_sphere(0, [0.0; 3], 0.1, [-1.0, 0.0, 0.0], 0.2, -1.0)
            .unwrap();
        let mut out = model.outputs().unwrap();
        model.evaluate(&[0.3, 0.4], &mut out).unwrap();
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
        let slider = Slider {
            mass: 2.0,
            g0: 6.0,
            q: 0.0,
        };
        let motion = [
            polynomial(vec![0.0, 2.0], &[vec![0.0, 0.5, 0.25]]),
            PiecewisePolynomial::constant(0.0).unwrap(),
            PiecewisePolynomial::constant(0.0).unwrap(),
        ];
        let model = RobotConstraints::new(slider)
            .unwrap()
            .with_moving_keep_out_sphere(0, [0.0; 3], 0.1, [-1.0, 0.0, 0.0], 0.2, motion, -1.0)
            .unwrap();
        assert!(model.is_time_varying());
        assert_eq!(model.obstacle_center_at(0, 1.0), Some([-0.25, 0.0, 0.0]));
        let mut out = model.outputs().unwrap();
        model.evaluate_at(1.0, &[0.3, 0.4], &mut out).unwrap();
        // d = 0.55, u = +1: h = 0.3 - 0.55, y' = -(0.4 - 1), a = -1/2 unchanged,
        // b = -(0 - o'') - J q''_0 = 0.5 + 3.
        assert!((out.xi(0)[0] + 0.25).abs() < 1e-15);
        assert!((out.xi(0)[1] - 0.6).abs() < 1e-15);
        assert_eq!((out.a(0)[0], out.b(0)), (-0.5, 3.5));
        // evaluate is the time 0: centre at -1, at rest relative to its motion's
        // start velocity 0.5.
        model.evaluate(&[0.3, 0.4], &mut out).unwrap();
        assert!((out.xi(0)[0] + 1.0).abs() < 1e-15);
        assert!((out.xi(0)[1] + 0.4 - 0.5).abs() < 1e-15);
        assert_eq!(out.b(0), 3.5);
    }

    #[test]
    fn a_plane_moving_along_its_normal_adds_m_and_its_derivatives() {
        // The plane 2 x <= 1 (unit normal: x - 0.5 <= 0) moving by
        // m(t) = 0.1 t + 0.3 t^2 in metres along the normal.
        let slider = || Slider {
            mass: 2.0,
            g0: 6.0,
            q: 0.0,
        };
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
        let (mut still, mut out) = (at_rest.outputs().unwrap(), moving.outputs().unwrap());
        let (t, x) = (0.5, [0.3, 0.4]);
        at_rest.evaluate(&x, &mut still).unwrap();
        moving.evaluate_at(t, &x, &mut out).unwrap();
        // h = x - 0.5 + m, y' = x' + m', a = 1/2, b = -g0/M + m'' = -3 + 0.6.
        assert!((out.xi(0)[0] - (0.3 - 0.5 + 0.05 + 0.075)).abs() < 1e-15);
        assert!((out.xi(0)[1] - (0.4 + 0.1 + 0.3)).abs() < 1e-15);
        assert_eq!(out.a(0), still.a(0));
        assert!((out.b(0) - (still.b(0) + 0.6)).abs() < 1e-15);
        assert_eq!(still.b(0), -3.0);
        // Only planes move along a normal.
        let sphere = RobotConstraints::new(slider())
            .unwrap()
            .with_keep_out_sphere(0, [0.0; 3], 0.1, [-1.0, 0.0, 0.0], 0.2, -1.0)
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
    fn obstacle_motions_need_a_keep_out_sphere_row() {
        let slider = Slider {
            mass: 2.0,
            g0: 6.0,
            q: 0.0,
        };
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
    fn shared_by_threads_and_cloned_with_its_own_buffers() {
        fn send_and_sync<T: Send + Sync>(_: &T) {}
        let slider = Slider {
            mass: 2.0,
            g0: 6.0,
            q: 0.0,
        };
        let model = RobotConstraints::new(slider)
            .unwrap()
            .with_plane(0, [0.0; 3], [1.0, 0.0, 0.0], 0.5, -1.0)
            .unwrap();
        send_and_sync(&model);
        let copy = model.clone();
        let rows: Vec<(f64, f64)> = std::thread::scope(|scope| {
            let handles: Vec<_> = [(&model, 0.1), (&copy, 0.2)]
                .into_iter()
                .map(|(m, q)| {
                    scope.spawn(move || {
                        let mut out = m.outputs().unwrap();
                        m.evaluate(&[q, 0.0], &mut out).unwrap();
                        (out.xi(0)[0], out.a(0)[0])
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        assert_eq!(rows, vec![(0.1 - 0.5, 0.5), (0.2 - 0.5, 0.5)]);
    }
}
