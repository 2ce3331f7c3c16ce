//! Constraint kinds: each one type that owns its function `h`, its checks (with
//! the field path), its linear form if it has one and its outline for the figures.
//! Adding a kind is its type and one line in [`Shape`] and in `each_shape!`.

use super::validate::Check;
use crate::error::ScenarioError;
use invariance_control::{ConstraintFunctions, LinearConstraint, PiecewisePolynomial, Scalar};
use serde::Deserialize;

/// What a constraint kind provides. `h` must be written once for `f64` and for the
/// dual numbers of the library's automatic differentiation.
pub trait ConstraintKind {
    /// `h(q)` on the position `q`.
    fn h<D: Scalar>(&self, q: &[D]) -> D;
    /// Checks the fields for a plant of `axes` axes; `at` is the table's path,
    /// e.g. `variant[1].constraint[0]`.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the field.
    fn check(&self, axes: usize, at: &str, check: &Check<'_>) -> Result<(), ScenarioError>;
    /// `(normal, offset)` when `h = normal^T q + offset`.
    fn linear(&self) -> Option<(&[f64], f64)> {
        None
    }
    /// Its boundary in the `x1`-`x2` plane, for the figures.
    fn outline(&self) -> Option<Outline>;
    /// Its motion, for a plane whose offset moves (SPEC 11).
    fn motion(&self) -> Option<&Motion> {
        None
    }
    /// The displacement of its centre, one motion per axis, for a sphere that
    /// moves (SPEC 11).
    fn centre_motion(&self) -> Option<&[Motion]> {
        None
    }
    /// The motion of its normal, one per axis, for a plane that turns (SPEC 11).
    fn normal_motion(&self) -> Option<&[Motion]> {
        None
    }
    /// `h(q, t)` of a kind that moves, with its motions built once: the offset's
    /// (and the normal's) for a plane, one per axis for a sphere (as
    /// [`Shape::motions`]); a kind that does not move ignores them and `t`.
    fn h_at<D: Scalar>(&self, q: &[D], motions: &[PiecewisePolynomial], t: D) -> D {
        let _ = (motions, t);
        self.h(q)
    }
}

/// The motion of a constraint (SPEC 11), `motion = { knots = [...], coefficients =
/// [[...], ...] }`: a piecewise polynomial of time added to the offset, one
/// coefficient list per pair of consecutive knots, in ascending powers of the time
/// since the piece's first knot. Before the first knot and after the last the
/// offset holds its end values.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Motion {
    /// Strictly increasing times, s.
    pub knots: Vec<f64>,
    /// Per piece, 1 to 8 coefficients: `sum_p c_p (t - t_j)^p`, m.
    pub coefficients: Vec<Vec<f64>>,
}

impl Motion {
    /// The library's piecewise polynomial, with its checks.
    ///
    /// # Errors
    /// As [`PiecewisePolynomial::new`].
    pub fn polynomial(&self) -> Result<PiecewisePolynomial, invariance_control::Error> {
        PiecewisePolynomial::new(self.knots.clone(), &self.coefficients)
    }
}

/// A boundary drawn in the `x1`-`x2` plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Outline {
    /// The line `a x1 + b x2 + c = 0`.
    Line {
        /// Coefficient of `x1`.
        a: f64,
        /// Coefficient of `x2`.
        b: f64,
        /// Offset.
        c: f64,
    },
    /// A circle.
    Circle {
        /// Centre `(x1, x2)`.
        centre: (f64, f64),
        /// Radius.
        radius: f64,
    },
}

/// The plane `normal^T q + offset <= 0` in position space (relative degree 2).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plane {
    /// Normal in position space.
    pub normal: Vec<f64>,
    /// Offset.
    pub offset: f64,
    /// The plane moves: `normal^T q + offset + m(t) <= 0` (SPEC 11).
    #[serde(default)]
    pub motion: Option<Motion>,
    /// The plane turns: its normal is `normal_j + n_j(t)` on axis `j`, one
    /// [`Motion`] per axis (SPEC 11); such a plane goes through automatic
    /// differentiation with time as a state, not the exact linear model.
    #[serde(default)]
    pub normal_motion: Option<Vec<Motion>>,
}

impl ConstraintKind for Plane {
    fn h<D: Scalar>(&self, q: &[D]) -> D {
        let mut h = D::from(self.offset);
        for (&x, &n) in q.iter().zip(&self.normal) {
            h += x * n;
        }
        h
    }

    fn check(&self, axes: usize, at: &str, check: &Check<'_>) -> Result<(), ScenarioError> {
        let field = format!("{at}.normal");
        check.vector(&field, &self.normal, axes, false)?;
        if self.normal.iter().all(|&v| v == 0.0) {
            return Err(check.invalid(field, &self.normal, "must not be zero"));
        }
        if !self.offset.is_finite() {
            return Err(check.invalid(format!("{at}.offset"), self.offset, "must be finite"));
        }
        if let Some(motion) = &self.motion {
            motion
                .polynomial()
                .map_err(|e| check.invalid(format!("{at}.motion"), motion, e.to_string()))?;
        }
        if let Some(motion) = &self.normal_motion {
            check_axis_motions(
                motion,
                axes,
                &format!("{at}.normal_motion"),
                "of the normal",
                check,
            )?;
        }
        Ok(())
    }

    fn linear(&self) -> Option<(&[f64], f64)> {
        self.normal_motion
            .is_none()
            .then_some((&self.normal, self.offset))
    }

    /// `motions`: the offset's first (a constant 0 when only the normal turns),
    /// then one per axis of the normal when it turns ([`Shape::motions`]).
    fn h_at<D: Scalar>(&self, q: &[D], motions: &[PiecewisePolynomial], t: D) -> D {
        let Some((offset, normal)) = motions.split_first() else {
            return self.h(q);
        };
        let mut h = D::from(self.offset) + offset.at(t);
        for (j, (&x, &n)) in q.iter().zip(&self.normal).enumerate() {
            h += match normal.get(j) {
                Some(m) => x * (m.at(t) + n),
                None => x * n,
            };
        }
        h
    }

    fn motion(&self) -> Option<&Motion> {
        self.motion.as_ref()
    }

    fn normal_motion(&self) -> Option<&[Motion]> {
        self.normal_motion.as_deref()
    }

    fn outline(&self) -> Option<Outline> {
        let n = &self.normal;
        (n.len() >= 2 && n.iter().skip(2).all(|&v| v == 0.0)).then(|| Outline::Line {
            a: n[0],
            b: n[1],
            c: self.offset,
        })
    }
}

/// Stay inside the ball `||q - centre|| <= radius`:
/// `h = ||q - centre||^2 - radius^2` (relative degree 2 away from the centre).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ball {
    /// Centre, one entry per axis.
    pub centre: Vec<f64>,
    /// Radius > 0, m.
    pub radius: f64,
    /// The centre moves: `centre_j + m_j(t)` on axis `j`, one [`Motion`] per axis
    /// (SPEC 11).
    #[serde(default)]
    pub motion: Option<Vec<Motion>>,
}

/// Stay outside the ball `||q - centre|| >= radius` (an obstacle):
/// `h = radius^2 - ||q - centre||^2`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    /// Centre, one entry per axis.
    pub centre: Vec<f64>,
    /// Radius > 0, m.
    pub radius: f64,
    /// The centre moves: `centre_j + m_j(t)` on axis `j`, one [`Motion`] per axis
    /// (SPEC 11); a constant speed `v` is one piece `[0, v]`.
    #[serde(default)]
    pub motion: Option<Vec<Motion>>,
}

fn squared_distance<D: Scalar>(q: &[D], centre: &[f64]) -> D {
    let mut d2 = D::from(0.0);
    for (&x, &c) in q.iter().zip(centre) {
        let e = x - c;
        d2 += e * e;
    }
    d2
}

/// `||q - c(t)||^2` with `c_j(t) = centre_j + m_j(t)` for the motions given (none:
/// the centre at rest).
fn squared_distance_at<D: Scalar>(
    q: &[D],
    centre: &[f64],
    motions: &[PiecewisePolynomial],
    t: D,
) -> D {
    if motions.is_empty() {
        return squared_distance(q, centre);
    }
    let mut d2 = D::from(0.0);
    for ((&x, &c), m) in q.iter().zip(centre).zip(motions) {
        let e = x - m.at(t) - c;
        d2 += e * e;
    }
    d2
}

fn check_sphere(
    centre: &[f64],
    radius: f64,
    motion: Option<&[Motion]>,
    axes: usize,
    at: &str,
    check: &Check<'_>,
) -> Result<(), ScenarioError> {
    check.vector(&format!("{at}.centre"), centre, axes, false)?;
    if !(radius.is_finite() && radius > 0.0) {
        return Err(check.invalid(format!("{at}.radius"), radius, "must be finite and > 0"));
    }
    if let Some(motion) = motion {
        check_axis_motions(
            motion,
            axes,
            &format!("{at}.motion"),
            "of the centre",
            check,
        )?;
    }
    Ok(())
}

/// The knots of the `motions` that move (a motion of one constant piece is at
/// rest), in increasing order, each once: where the figures draw a boundary.
pub fn moving_knots<'a>(motions: impl Iterator<Item = &'a PiecewisePolynomial>) -> Vec<f64> {
    let mut knots: Vec<f64> = motions
        .filter(|m| m.degree() > 0 || m.knots().len() > 2)
        .flat_map(|m| m.knots().to_vec())
        .collect();
    knots.sort_by(f64::total_cmp);
    knots.dedup();
    knots
}

/// One valid motion per axis at `field` (`what`: of a sphere's centre, of a
/// plane's normal).
fn check_axis_motions(
    motion: &[Motion],
    axes: usize,
    field: &str,
    what: &str,
    check: &Check<'_>,
) -> Result<(), ScenarioError> {
    if motion.len() != axes {
        return Err(check.invalid(
            field,
            motion,
            format!(
                "must have {axes} entries (one motion {what} per axis), got {}",
                motion.len()
            ),
        ));
    }
    for (j, m) in motion.iter().enumerate() {
        m.polynomial()
            .map_err(|e| check.invalid(format!("{field}[{j}]"), m, e.to_string()))?;
    }
    Ok(())
}

/// The outline of a sphere at time `t`, its centre moved by its motions.
fn moved_circle(outline: Outline, motions: &[PiecewisePolynomial], t: f64) -> Outline {
    match (outline, motions) {
        (Outline::Circle { centre, radius }, [m1, m2, ..]) => Outline::Circle {
            centre: (centre.0 + m1.value(t), centre.1 + m2.value(t)),
            radius,
        },
        (outline, _) => outline,
    }
}

fn circle(centre: &[f64], radius: f64) -> Option<Outline> {
    (centre.len() >= 2).then(|| Outline::Circle {
        centre: (centre[0], centre[1]),
        radius,
    })
}

impl ConstraintKind for Ball {
    fn h<D: Scalar>(&self, q: &[D]) -> D {
        squared_distance(q, &self.centre) - self.radius * self.radius
    }

    fn h_at<D: Scalar>(&self, q: &[D], motions: &[PiecewisePolynomial], t: D) -> D {
        squared_distance_at(q, &self.centre, motions, t) - self.radius * self.radius
    }

    fn check(&self, axes: usize, at: &str, check: &Check<'_>) -> Result<(), ScenarioError> {
        let motion = self.motion.as_deref();
        check_sphere(&self.centre, self.radius, motion, axes, at, check)
    }

    fn centre_motion(&self) -> Option<&[Motion]> {
        self.motion.as_deref()
    }

    fn outline(&self) -> Option<Outline> {
        circle(&self.centre, self.radius)
    }
}

impl ConstraintKind for Obstacle {
    fn h<D: Scalar>(&self, q: &[D]) -> D {
        -squared_distance(q, &self.centre) + self.radius * self.radius
    }

    fn h_at<D: Scalar>(&self, q: &[D], motions: &[PiecewisePolynomial], t: D) -> D {
        -squared_distance_at(q, &self.centre, motions, t) + self.radius * self.radius
    }

    fn check(&self, axes: usize, at: &str, check: &Check<'_>) -> Result<(), ScenarioError> {
        let motion = self.motion.as_deref();
        check_sphere(&self.centre, self.radius, motion, axes, at, check)
    }

    fn centre_motion(&self) -> Option<&[Motion]> {
        self.motion.as_deref()
    }

    fn outline(&self) -> Option<Outline> {
        circle(&self.centre, self.radius)
    }
}

/// The constraint kinds; `kind = "..."` is the variant name in snake case.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Shape {
    /// See [`Plane`].
    Plane(Plane),
    /// See [`Ball`].
    Ball(Ball),
    /// See [`Obstacle`].
    Obstacle(Obstacle),
    /// See [`BoxFaces`]; written `kind = "box"`.
    #[serde(rename = "box")]
    BoxFaces(BoxFaces),
    /// See [`KeepOutSphere`].
    KeepOutSphere(KeepOutSphere),
    /// See [`KeepOutSpheres`].
    KeepOutSpheres(KeepOutSpheres),
    /// See [`JointLimits`].
    JointLimits(JointLimits),
    /// See [`JointVelocityLimits`].
    JointVelocityLimits(JointVelocityLimits),
    /// See [`OrientationCone`].
    OrientationCone(OrientationCone),
}

/// Calls `$body` with `$kind` bound to the kind type inside a [`Shape`].
macro_rules! each_shape {
    ($shape:expr, $kind:ident => $body:expr) => {
        match $shape {
            Shape::Plane($kind) => $body,
            Shape::Ball($kind) => $body,
            Shape::Obstacle($kind) => $body,
            Shape::BoxFaces($kind) => $body,
            Shape::KeepOutSphere($kind) => $body,
            Shape::KeepOutSpheres($kind) => $body,
            Shape::JointLimits($kind) => $body,
            Shape::JointVelocityLimits($kind) => $body,
            Shape::OrientationCone($kind) => $body,
        }
    };
}

impl Shape {
    /// The kinds, as written in `kind = "..."`.
    pub const KINDS: &'static [&'static str] = &[
        "plane",
        "ball",
        "obstacle",
        "box",
        "keep_out_sphere",
        "keep_out_spheres",
        "joint_limits",
        "joint_velocity_limits",
        "orientation_cone",
    ];

    /// The kind, as written in `kind = "..."` (one of [`Self::KINDS`]).
    pub fn kind_name(&self) -> &'static str {
        match self {
            Shape::Plane(_) => "plane",
            Shape::Ball(_) => "ball",
            Shape::Obstacle(_) => "obstacle",
            Shape::BoxFaces(_) => "box",
            Shape::KeepOutSphere(_) => "keep_out_sphere",
            Shape::KeepOutSpheres(_) => "keep_out_spheres",
            Shape::JointLimits(_) => "joint_limits",
            Shape::JointVelocityLimits(_) => "joint_velocity_limits",
            Shape::OrientationCone(_) => "orientation_cone",
        }
    }

    /// `h(q)`.
    pub fn h<D: Scalar>(&self, q: &[D]) -> D {
        each_shape!(self, kind => kind.h(q))
    }

    /// The kind's checks.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the field.
    pub fn check(&self, axes: usize, at: &str, check: &Check<'_>) -> Result<(), ScenarioError> {
        each_shape!(self, kind => kind.check(axes, at, check))
    }

    /// `(normal, offset)` for a linear `h`.
    pub fn linear(&self) -> Option<(&[f64], f64)> {
        each_shape!(self, kind => kind.linear())
    }

    /// The boundary in the `x1`-`x2` plane.
    pub fn outline(&self) -> Option<Outline> {
        each_shape!(self, kind => kind.outline())
    }

    /// The motion of a plane's offset, for a plane that moves.
    pub fn motion(&self) -> Option<&Motion> {
        each_shape!(self, kind => kind.motion())
    }

    /// The motion of a sphere's centre, one per axis, for a sphere that moves.
    pub fn centre_motion(&self) -> Option<&[Motion]> {
        each_shape!(self, kind => kind.centre_motion())
    }

    /// The motion of a plane's normal, one per axis, for a plane that turns.
    pub fn normal_motion(&self) -> Option<&[Motion]> {
        each_shape!(self, kind => kind.normal_motion())
    }

    /// True when the kind moves (SPEC 11): a plane's offset or normal, or a
    /// sphere's centre.
    pub fn moves(&self) -> bool {
        self.motion().is_some() || self.centre_motion().is_some() || self.normal_motion().is_some()
    }

    /// Every motion of the kind, built: for a plane the offset's, then one per
    /// axis of its normal when it turns (the offset's a constant 0 when only the
    /// normal turns); one per axis for a sphere; empty for a kind that does not
    /// move (and for a motion the checks would reject).
    pub fn motions(&self) -> Vec<PiecewisePolynomial> {
        let build = |written: &[Motion]| -> Vec<PiecewisePolynomial> {
            written
                .iter()
                .map(Motion::polynomial)
                .collect::<Result<_, _>>()
                .unwrap_or_default()
        };
        match (self.motion(), self.centre_motion(), self.normal_motion()) {
            (offset, _, Some(normal)) => {
                let offset = match offset {
                    Some(m) => m.polynomial().ok(),
                    None => PiecewisePolynomial::constant(0.0).ok(),
                };
                let normal = build(normal);
                match offset {
                    Some(offset) if !normal.is_empty() => {
                        std::iter::once(offset).chain(normal).collect()
                    }
                    _ => Vec::new(),
                }
            }
            (Some(m), _, None) => build(std::slice::from_ref(m)),
            (None, Some(ms), None) => build(ms),
            (None, None, None) => Vec::new(),
        }
    }

    /// `h(q, t)` with the kind's motions built once ([`Shape::motions`]).
    pub fn h_at<D: Scalar>(&self, q: &[D], motions: &[PiecewisePolynomial], t: D) -> D {
        each_shape!(self, kind => kind.h_at(q, motions, t))
    }
}

/// A constraint as written: its kind and an optional `gamma` (default: the
/// scenario's).
#[derive(Clone, Debug, PartialEq)]
pub struct ConstraintSpec {
    /// The kind and its fields.
    pub shape: Shape,
    /// Controller parameter `gamma < 0`; default: the scenario's `gamma`.
    pub gamma: Option<f64>,
}

impl ConstraintSpec {
    /// Reads `{ kind = "...", gamma = ..., fields... }`: `gamma` belongs to every
    /// kind, the other fields to the kind.
    pub(crate) fn from_table(mut table: toml::Table) -> Result<Self, String> {
        let gamma = match table.remove("gamma") {
            None => None,
            Some(value) => Some(
                value
                    .try_into::<f64>()
                    .map_err(|e| format!("{} in `gamma`", super::schema::one_line(&e)))?,
            ),
        };
        Ok(Self {
            shape: super::schema::tagged_value(table)?,
            gamma,
        })
    }
}

/// One constraint of a variant after checking, with its `gamma`.
#[derive(Clone, Debug, PartialEq)]
pub struct Constraint {
    /// The kind and its fields.
    pub shape: Shape,
    /// Controller parameter `gamma < 0`.
    pub gamma: f64,
}

impl Constraint {
    /// The controller parameter `gamma`.
    pub fn gamma(&self) -> f64 {
        self.gamma
    }

    /// The plane with its `gamma`, for a linear constraint.
    pub fn plane(&self) -> Option<LinearConstraint> {
        self.shape
            .linear()
            .map(|(normal, offset)| LinearConstraint::new(normal.to_vec(), offset, self.gamma))
    }

    /// The boundary in the `x1`-`x2` plane, for the figures.
    pub fn outline(&self) -> Option<Outline> {
        self.shape.outline()
    }

    /// The motion `m(t)` of a constraint that moves (SPEC 11); `None` for one
    /// that does not (and for a motion the checks would reject).
    pub fn motion(&self) -> Option<PiecewisePolynomial> {
        self.shape.motion().and_then(|m| m.polynomial().ok())
    }

    /// The boundary at time `t`: a moving plane's line with the offset
    /// `offset + m(t)`, a moving sphere's circle about its centre at `t`.
    pub fn outline_at(&self, t: f64) -> Option<Outline> {
        let motions = self.shape.motions();
        Some(match self.outline()? {
            // Only a plane has a line: its motions are the offset's, then the
            // normal's per axis ([`Shape::motions`]).
            Outline::Line { a, b, c } => {
                let value = |j: usize| motions.get(j).map_or(0.0, |m| m.value(t));
                Outline::Line {
                    a: a + value(1),
                    b: b + value(2),
                    c: c + value(0),
                }
            }
            circle => moved_circle(circle, &motions, t),
        })
    }

    /// The instants at which the figures draw a moving boundary: the knots of the
    /// motions that change it in the `x1`-`x2` plane (where a motion starts,
    /// changes and stops; a motion of one constant piece, and a sphere's motion
    /// beyond the second axis, count as at rest), in increasing order, each once;
    /// `[0]` for a constraint that does not move.
    pub fn motion_instants(&self) -> Vec<f64> {
        // A plane's offset and the first two entries of its normal; a sphere's
        // first two axes.
        let shown = match self.shape {
            Shape::Plane(_) => 3,
            _ => 2,
        };
        let mut instants = moving_knots(self.shape.motions().iter().take(shown));
        if instants.is_empty() {
            instants.push(0.0);
        }
        instants
    }
}

/// Position constraints written once for automatic differentiation: the first
/// `axes` states are the position `q`; for constraints that move (SPEC 11) the
/// state `clock` is the time (the state the library's `TimeExtendedSystem`
/// appends), and the motions are built once here.
#[derive(Clone, Debug)]
pub(crate) struct PositionConstraints {
    axes: usize,
    constraints: Vec<Constraint>,
    motions: Vec<Vec<PiecewisePolynomial>>,
    clock: Option<usize>,
}

impl PositionConstraints {
    /// The constraints on the first `axes` states; `clock`: the index of the time
    /// state, for constraints that move.
    pub(crate) fn new(axes: usize, constraints: Vec<Constraint>, clock: Option<usize>) -> Self {
        let motions = constraints.iter().map(|c| c.shape.motions()).collect();
        Self {
            axes,
            constraints,
            motions,
            clock,
        }
    }
}

impl ConstraintFunctions for PositionConstraints {
    fn count(&self) -> usize {
        self.constraints.len()
    }

    fn constraint<D: Scalar>(&self, i: usize, x: &[D]) -> D {
        let q = &x[..self.axes.min(x.len())];
        match self.clock.and_then(|k| x.get(k)) {
            Some(&t) => self.constraints[i].shape.h_at(q, &self.motions[i], t),
            None => self.constraints[i].shape.h(q),
        }
    }
}

/// The tool point (or `point` on `link`) inside the axis-aligned box
/// `lower <= p <= upper`: six faces, in the order `x+, x-, y+, y-, z+, z-`
/// (robot plants only).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxFaces {
    /// URDF link name (default: the tool).
    pub link: Option<String>,
    /// The point in link coordinates (default: the origin).
    pub point: Option<[f64; 3]>,
    /// Lower corner, base coordinates, m.
    pub lower: [f64; 3],
    /// Upper corner, m.
    pub upper: [f64; 3],
    /// The faces to keep, of `x+, x-, y+, y-, z+, z-` (default: all six).
    pub faces: Option<Vec<String>>,
}

/// The six face names of [`BoxFaces`], in row order.
pub const BOX_FACES: [&str; 6] = ["x+", "x-", "y+", "y-", "z+", "z-"];

/// A sphere on a link (`radius`, centred at `point`) outside an obstacle sphere
/// (robot plants only): `h = radius + obstacle_radius - |p - obstacle_centre|`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KeepOutSphere {
    /// URDF link name (default: the tool).
    pub link: Option<String>,
    /// Sphere centre in link coordinates (default: the origin).
    pub point: Option<[f64; 3]>,
    /// Sphere radius > 0, m.
    pub radius: f64,
    /// Obstacle centre, base coordinates, m.
    pub obstacle_centre: [f64; 3],
    /// Obstacle radius >= 0, m.
    pub obstacle_radius: f64,
    /// The obstacle moves (SPEC 11): its centre is `obstacle_centre + m(t)`, one
    /// motion per base axis `x, y, z` (the displacement in m; constant speed `v`
    /// is one piece `[0, v]`).
    #[serde(default)]
    pub obstacle_motion: Option<[Motion; 3]>,
}

/// One sphere on every link of `links` against every obstacle of `obstacles`
/// (`[x, y, z, r]`): `links.len() * obstacles.len()` keep-out constraints, link
/// by link (robot plants only).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KeepOutSpheres {
    /// URDF link names.
    pub links: Vec<String>,
    /// Sphere radius > 0 on every link, m.
    pub radius: f64,
    /// Obstacles `[x, y, z, radius]`, base coordinates, m.
    pub obstacles: Vec<[f64; 4]>,
    /// The obstacles move (SPEC 11): one entry per obstacle, each three motions
    /// (base axes `x, y, z`) added to its centre, as `keep_out_sphere`'s
    /// `obstacle_motion`; an obstacle at rest has three constant motions `0`.
    #[serde(default)]
    pub obstacle_motions: Option<Vec<[Motion; 3]>>,
}

/// The position limits of every joint from the URDF (two rows per joint with
/// finite limits, upper first), shrunk by `margin` rad on each side (robot plants
/// only).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointLimits {
    /// Distance kept from each URDF limit, rad (default 0).
    pub margin: Option<f64>,
}

/// `|q'_j| <= fraction * v_j` for the URDF velocity limit `v_j` of every joint
/// that has one (two rows each, relative degree 1; robot plants only).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointVelocityLimits {
    /// Fraction of the URDF limit in `(0, 1]` (default 1).
    pub fraction: Option<f64>,
}

/// A link axis within `angle` of a direction (robot plants only):
/// `h = cos(angle) - direction^T w(q)`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrientationCone {
    /// URDF link name (default: the tool).
    pub link: Option<String>,
    /// The axis in link coordinates.
    pub axis: [f64; 3],
    /// The cone's direction, base coordinates.
    pub direction: [f64; 3],
    /// Half angle in `(0, pi)`, rad.
    pub angle: f64,
}

/// Robot kinds have no function of a position: the position plants reject them in
/// [`ConstraintKind::check`], so their `h` is never differentiated.
macro_rules! robot_only {
    ($($kind:ty),*) => {$(
        impl ConstraintKind for $kind {
            fn h<D: Scalar>(&self, _q: &[D]) -> D {
                D::from(f64::NAN)
            }
            fn check(&self, _axes: usize, at: &str, check: &Check<'_>) -> Result<(), ScenarioError> {
                Err(check.invalid(
                    format!("{at}.kind"),
                    "a robot constraint",
                    "needs a plant of kind \"robot\"",
                ))
            }
            fn outline(&self) -> Option<Outline> {
                None
            }
        }
    )*};
}

robot_only!(
    BoxFaces,
    KeepOutSphere,
    KeepOutSpheres,
    JointLimits,
    JointVelocityLimits,
    OrientationCone
);
