//! Geometric constraints on the position of any control-affine plant, with their
//! derivatives by automatic differentiation, so that no one derives `y'`, `a` and
//! `b` by hand: planes, keep-out spheres and keep-in balls on the position
//! `p = C x` (1 to 3 axes) of a plant `x' = f(x) + G(x) u` ([`LinearSystem`] for
//! `x' = F x + B u`, [`CartesianRobotSystem`] for `M q'' = u`, or any
//! [`ControlAffineSystem`]).
//!
//! ```text
//! plane:             h = n^T p + d            (n as given; d may be measured)
//! keep-out sphere:   h = R - |p - c|          (c may be measured)
//! keep-in ball:      h = |p - c| - R
//! ```
//!
//! The sphere and the ball use the distance, not its square, so that `|dh/dp| = 1`
//! and `gamma` is a braking acceleration of the point along the gradient, as for a
//! plane with a unit normal (and as `RobotConstraints` does).
//!
//! Every geometry may be measured at run time ([`crate::ConstraintModel::set_measurement`],
//! SPEC 13): an obstacle's centre for a sphere or a ball, an offset for a plane,
//! predicted with constant acceleration from the measurement. The model carries
//! time as a state of the automatic differentiation ([`TimeVaryingConstraints`],
//! SPEC 11), so the measured motion's derivatives enter `y'` and `b` exactly; it is
//! time varying while some row has a measurement.

use super::autodiff::{
    CartesianRobotSystem, ConstraintFunctions, ControlAffineSystem, RelativeDegreeSearch, Scalar,
    MAX_AD_STATE_DIM,
};
use super::time_varying::TimeVaryingConstraints;
use crate::constraint_model::{check_time, time_required, ConstraintModel};
use crate::error::Error;
use crate::measurement::{not_measurable, row_out_of_range, Measurement};
use crate::outputs::{check_gamma, check_vector, ConstraintOutputs};
use nalgebra::DMatrix;

/// Most axes of the position: a point in space.
pub const MAX_POSITION_AXES: usize = 3;

/// The linear plant `x' = F x + B u` as a [`ControlAffineSystem`], for
/// [`PositionConstraints`] (linear constraints on it are exact in
/// [`crate::LinearConstraints`]).
#[derive(Clone, Debug)]
pub struct LinearSystem {
    state_dim: usize,
    input_dim: usize,
    /// `F`, row-major.
    drift: Vec<f64>,
    /// `B`, column-major: column `k` is `g_k`.
    input: Vec<f64>,
}

impl LinearSystem {
    /// `x' = drift x + input u`.
    ///
    /// # Errors
    /// [`Error::Empty`] for an empty state or input, [`Error::DimensionMismatch`]
    /// for a non-square `F` or a `B` with another row count, [`Error::NonFinite`]
    /// for non-finite entries.
    pub fn new(drift: &DMatrix<f64>, input: &DMatrix<f64>) -> Result<Self, Error> {
        let n = drift.nrows();
        if n == 0 {
            return Err(Error::Empty { what: "state" });
        }
        if input.ncols() == 0 {
            return Err(Error::Empty { what: "input" });
        }
        for (what, expected, got) in [
            ("drift matrix F columns", n, drift.ncols()),
            ("input matrix B rows", n, input.nrows()),
        ] {
            if expected != got {
                return Err(Error::DimensionMismatch {
                    what,
                    expected,
                    got,
                });
            }
        }
        check_vector("drift matrix F", drift.as_slice(), n * n)?;
        check_vector("input matrix B", input.as_slice(), input.len())?;
        Ok(Self {
            state_dim: n,
            input_dim: input.ncols(),
            drift: drift.transpose().as_slice().to_vec(),
            input: input.as_slice().to_vec(),
        })
    }
}

impl ControlAffineSystem for LinearSystem {
    fn state_dim(&self) -> usize {
        self.state_dim
    }

    fn input_dim(&self) -> usize {
        self.input_dim
    }

    fn drift<D: Scalar>(&self, x: &[D], f: &mut [D]) {
        let n = self.state_dim;
        for (i, fi) in f.iter_mut().enumerate().take(n) {
            let row = &self.drift[i * n..(i + 1) * n];
            let mut sum = D::from(0.0);
            for (&xj, &fij) in x.iter().zip(row) {
                sum += xj * fij;
            }
            *fi = sum;
        }
    }

    fn input_field<D: Scalar>(&self, _x: &[D], k: usize, g: &mut [D]) {
        let n = self.state_dim;
        for (gi, &bik) in g.iter_mut().zip(&self.input[k * n..(k + 1) * n]) {
            *gi = D::from(bik);
        }
    }
}

/// One geometric constraint on the position (module docs). Vectors have
/// [`MAX_POSITION_AXES`] entries; those beyond the position's axes are ignored.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Geometry {
    /// `n^T p + d <= 0`.
    Plane {
        /// The normal `n`.
        normal: [f64; 3],
        /// The offset `d`.
        offset: f64,
    },
    /// `R - |p - c| <= 0`: the point stays outside the sphere.
    KeepOutSphere {
        /// The centre `c`.
        center: [f64; 3],
        /// The radius `R >= 0`.
        radius: f64,
    },
    /// `|p - c| - R <= 0`: the point stays inside the ball.
    KeepInBall {
        /// The centre `c`.
        center: [f64; 3],
        /// The radius `R > 0`.
        radius: f64,
    },
}

/// The constraint functions of [`PositionConstraints`] on the time-extended state.
#[derive(Clone, Debug)]
pub struct GeometryFunctions {
    /// `C`, row-major, `axes x n`.
    output: Vec<f64>,
    axes: usize,
    state_dim: usize,
    shapes: Vec<Geometry>,
    measured: Vec<Measurement>,
}

impl GeometryFunctions {
    /// The position `p = C x` on the plant part of the extended state.
    fn position<D: Scalar>(&self, x: &[D]) -> [D; MAX_POSITION_AXES] {
        let n = self.state_dim;
        let mut p = [D::from(0.0); MAX_POSITION_AXES];
        for (k, pk) in p.iter_mut().enumerate().take(self.axes) {
            let mut sum = D::from(0.0);
            for (&xj, &cj) in x[..n].iter().zip(&self.output[k * n..(k + 1) * n]) {
                sum += xj * cj;
            }
            *pk = sum;
        }
        p
    }

    /// `c + v tau + a tau^2 / 2` of a measured centre at the time state, else the
    /// centre at rest.
    fn center<D: Scalar>(&self, i: usize, center: &[f64; 3], time: D) -> [D; MAX_POSITION_AXES] {
        let mut c = [D::from(0.0); MAX_POSITION_AXES];
        match &self.measured[i] {
            Measurement::Obstacle(state) => {
                let tau = time - state.time;
                for (k, ck) in c.iter_mut().enumerate().take(self.axes) {
                    *ck = tau * tau * (0.5 * state.acceleration[k])
                        + tau * state.velocity[k]
                        + state.position[k];
                }
            }
            _ => {
                for (ck, &value) in c.iter_mut().zip(center).take(self.axes) {
                    *ck = D::from(value);
                }
            }
        }
        c
    }
}

impl ConstraintFunctions for GeometryFunctions {
    fn count(&self) -> usize {
        self.shapes.len()
    }

    fn constraint<D: Scalar>(&self, i: usize, x: &[D]) -> D {
        let p = self.position(x);
        let time = x[self.state_dim];
        let distance = |center: &[f64; 3]| {
            let c = self.center(i, center, time);
            let mut sum = D::from(0.0);
            for k in 0..self.axes {
                let e = p[k] - c[k];
                sum += e * e;
            }
            sum.sqrt()
        };
        match &self.shapes[i] {
            Geometry::Plane { normal, offset } => {
                let mut h = match &self.measured[i] {
                    Measurement::Offset(state) => {
                        let tau = time - state.time;
                        tau * tau * (0.5 * state.acceleration) + tau * state.rate + state.offset
                    }
                    _ => D::from(*offset),
                };
                for k in 0..self.axes {
                    h += p[k] * normal[k];
                }
                h
            }
            Geometry::KeepOutSphere { center, radius } => -distance(center) + *radius,
            Geometry::KeepInBall { center, radius } => distance(center) - *radius,
        }
    }
}

/// Planes, keep-out spheres and keep-in balls on the position `p = C x` of a
/// plant, by automatic differentiation (module docs).
#[derive(Clone, Debug)]
pub struct PositionConstraints<S> {
    inner: TimeVaryingConstraints<S, GeometryFunctions>,
}

impl PositionConstraints<CartesianRobotSystem> {
    /// The geometries on the Cartesian robot `M q'' = u` with state `x = (q, q')`
    /// and position `p = q` (the paper's plant, (44)).
    ///
    /// # Errors
    /// As [`CartesianRobotSystem::new`] and [`PositionConstraints::new`].
    pub fn cartesian_robot(
        mass: &DMatrix<f64>,
        constraints: &[(Geometry, f64)],
    ) -> Result<Self, Error> {
        let system = CartesianRobotSystem::new(mass)?;
        let p = mass.nrows();
        let mut output = DMatrix::zeros(p, 2 * p);
        output.view_mut((0, 0), (p, p)).fill_with_identity();
        Self::new(system, &output, constraints)
    }
}

impl<S: ControlAffineSystem> PositionConstraints<S> {
    /// The geometries with their `gamma`, `constraints[i] = (geometry, gamma)`, on
    /// the position `p = output x` (`output` is `axes x n`, 1 to 3 axes) of
    /// `system`. The relative degrees are found at a state whose position lies
    /// clear of every centre.
    ///
    /// # Errors
    /// [`Error::Empty`] without constraints, [`Error::DimensionMismatch`] for an
    /// output of the wrong shape or more than [`MAX_POSITION_AXES`] axes,
    /// [`Error::NonFinite`] for non-finite data, [`Error::InvalidModel`] for a
    /// zero normal, [`Error::InvalidParameter`] for a negative radius (or a ball
    /// of radius 0), [`Error::InvalidGamma`], and the errors of
    /// [`TimeVaryingConstraints::new`] (a constraint without relative degree).
    pub fn new(
        system: S,
        output: &DMatrix<f64>,
        constraints: &[(Geometry, f64)],
    ) -> Result<Self, Error> {
        let n = system.state_dim();
        let axes = output.nrows();
        if constraints.is_empty() {
            return Err(Error::Empty {
                what: "constraint set",
            });
        }
        if axes == 0 || axes > MAX_POSITION_AXES {
            return Err(Error::DimensionMismatch {
                what: "position axes (rows of the output matrix, 1 to 3)",
                expected: MAX_POSITION_AXES,
                got: axes,
            });
        }
        if output.ncols() != n {
            return Err(Error::DimensionMismatch {
                what: "output matrix columns (the plant's state dimension)",
                expected: n,
                got: output.ncols(),
            });
        }
        check_vector("output matrix", output.as_slice(), axes * n)?;
        if n + 1 > MAX_AD_STATE_DIM {
            return Err(Error::DimensionMismatch {
                what: "state dimension with the time state (automatic differentiation bound)",
                expected: MAX_AD_STATE_DIM - 1,
                got: n,
            });
        }
        let mut shapes = Vec::with_capacity(constraints.len());
        let mut gammas = Vec::with_capacity(constraints.len());
        for (i, (shape, gamma)) in constraints.iter().enumerate() {
            check_geometry(shape)?;
            check_gamma(i, *gamma)?;
            shapes.push(*shape);
            gammas.push(*gamma);
        }
        let probe = probe_state(output, &shapes)?;
        let functions = GeometryFunctions {
            output: output.transpose().as_slice().to_vec(),
            axes,
            state_dim: n,
            measured: vec![Measurement::Clear; shapes.len()],
            shapes,
        };
        let inner = TimeVaryingConstraints::new(
            system,
            functions,
            &gammas,
            &probe,
            0.0,
            RelativeDegreeSearch::default(),
        )?;
        Ok(Self { inner })
    }

    /// The geometries, in output order.
    pub fn geometries(&self) -> &[Geometry] {
        &self.inner.extended().functions().shapes
    }

    /// The measurement of row `i` ([`Measurement::Clear`] without one).
    pub fn measurement(&self, i: usize) -> Option<&Measurement> {
        self.inner.extended().functions().measured.get(i)
    }
}

fn check_geometry(shape: &Geometry) -> Result<(), Error> {
    match shape {
        Geometry::Plane { normal, offset } => {
            check_vector("plane normal", normal, 3)?;
            check_vector("plane offset", &[*offset], 1)?;
            if normal.iter().all(|&v| v == 0.0) {
                return Err(Error::InvalidModel {
                    what: "plane normal",
                    reason: "must not be zero",
                });
            }
        }
        Geometry::KeepOutSphere { center, radius } | Geometry::KeepInBall { center, radius } => {
            check_vector("sphere centre", center, 3)?;
            let ball = matches!(shape, Geometry::KeepInBall { .. });
            let valid = radius.is_finite() && (*radius > 0.0 || (!ball && *radius == 0.0));
            if !valid {
                return Err(Error::InvalidParameter {
                    name: if ball { "ball radius" } else { "sphere radius" },
                    value: *radius,
                    reason: if ball {
                        "must be finite and > 0"
                    } else {
                        "must be finite and >= 0"
                    },
                });
            }
        }
    }
    Ok(())
}

/// A plant state whose position `C x` lies clear of every centre, where the
/// relative degrees are found: a point off every centre by more than its radius
/// (in a direction no simple geometry singles out), mapped to a state by the
/// pseudo-inverse of `C`.
fn probe_state(output: &DMatrix<f64>, shapes: &[Geometry]) -> Result<Vec<f64>, Error> {
    let axes = output.nrows();
    let reach = shapes.iter().fold(1.0_f64, |r, shape| match shape {
        Geometry::Plane { offset, .. } => r.max(offset.abs()),
        Geometry::KeepOutSphere { center, radius } | Geometry::KeepInBall { center, radius } => {
            r.max(center.iter().fold(0.0_f64, |m, c| m.max(c.abs())) + radius)
        }
    });
    // A direction no plane or centre of a simple scene singles out (the
    // Euler-Mascheroni constant, the golden ratio's inverse, 2^(-1/3)), scaled
    // past every centre and radius.
    let direction = [0.577_215_664_9, 0.618_033_988_7, 0.793_700_526_0];
    let point = nalgebra::DVector::from_fn(axes, |k, _| 2.0 * reach * direction[k]);
    let pseudo_inverse = output
        .clone()
        .pseudo_inverse(1e-12 * output.amax().max(f64::MIN_POSITIVE))
        .map_err(|_| Error::InvalidModel {
            what: "output matrix",
            reason: "has no pseudo-inverse",
        })?;
    let probe = pseudo_inverse * point;
    if probe.iter().any(|v| !v.is_finite()) {
        return Err(Error::InvalidModel {
            what: "output matrix",
            reason: "maps no state to a position clear of the centres",
        });
    }
    Ok(probe.as_slice().to_vec())
}

impl<S: ControlAffineSystem> ConstraintModel for PositionConstraints<S> {
    type Data = ();

    fn state_dim(&self) -> usize {
        self.inner.state_dim()
    }

    fn input_dim(&self) -> usize {
        self.inner.input_dim()
    }

    fn relative_degrees(&self) -> &[usize] {
        self.inner.relative_degrees()
    }

    fn gammas(&self) -> &[f64] {
        self.inner.gammas()
    }

    fn new_data(&self) {}

    fn is_time_varying(&self) -> bool {
        self.inner
            .extended()
            .functions()
            .measured
            .iter()
            .any(|m| *m != Measurement::Clear)
    }

    fn evaluate(&self, x: &[f64], _: &mut (), out: &mut ConstraintOutputs) -> Result<(), Error> {
        if self.is_time_varying() {
            return Err(time_required());
        }
        self.inner.evaluate_at(0.0, x, &mut (), out)
    }

    fn evaluate_at(
        &self,
        t: f64,
        x: &[f64],
        _: &mut (),
        out: &mut ConstraintOutputs,
    ) -> Result<(), Error> {
        check_time(t)?;
        self.inner.evaluate_at(t, x, &mut (), out)
    }

    /// An [`ObstacleState`](crate::ObstacleState) for a sphere or a ball (its
    /// centre), an [`OffsetState`](crate::OffsetState) for a plane (its `d`), or
    /// [`Measurement::Clear`].
    fn set_measurement(&mut self, row: usize, measurement: &Measurement) -> Result<(), Error> {
        let functions = self.inner.functions_mut();
        let Some(shape) = functions.shapes.get(row) else {
            return Err(row_out_of_range(functions.shapes.len(), row));
        };
        measurement.check()?;
        let fits = matches!(
            (measurement, shape),
            (Measurement::Clear, _)
                | (Measurement::Offset(_), Geometry::Plane { .. })
                | (
                    Measurement::Obstacle(_),
                    Geometry::KeepOutSphere { .. } | Geometry::KeepInBall { .. }
                )
        );
        if !fits {
            return Err(not_measurable(
                "a plane takes an OffsetState, a sphere or a ball an ObstacleState",
            ));
        }
        functions.measured[row] = *measurement;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ObstacleState, OffsetState};

    fn point_mass(shapes: &[(Geometry, f64)]) -> PositionConstraints<CartesianRobotSystem> {
        PositionConstraints::cartesian_robot(&DMatrix::from_diagonal_element(3, 3, 2.0), shapes)
            .unwrap()
    }

    fn outputs_at(
        model: &PositionConstraints<CartesianRobotSystem>,
        t: f64,
        x: &[f64],
    ) -> ConstraintOutputs {
        let mut out = model.outputs().unwrap();
        model.evaluate_at(t, x, &mut (), &mut out).unwrap();
        out
    }

    #[test]
    fn the_geometries_have_their_closed_forms() {
        // M = 2 I3; p = (0.3, 0.4, 0), p' = (1, 0, 0).
        let model = point_mass(&[
            (
                Geometry::Plane {
                    normal: [1.0, 0.0, 0.0],
                    offset: -0.5,
                },
                -1.0,
            ),
            (
                Geometry::KeepOutSphere {
                    center: [0.0; 3],
                    radius: 0.2,
                },
                -1.0,
            ),
            (
                Geometry::KeepInBall {
                    center: [0.0; 3],
                    radius: 1.0,
                },
                -1.0,
            ),
        ]);
        assert_eq!(model.relative_degrees(), &[2, 2, 2]);
        let x = [0.3, 0.4, 0.0, 1.0, 0.0, 0.0];
        let out = outputs_at(&model, 0.0, &x);
        assert!((out.xi(0)[0] - (0.3 - 0.5)).abs() < 1e-15);
        assert!((out.xi(0)[1] - 1.0).abs() < 1e-15);
        assert!((out.a(0)[0] - 0.5).abs() < 1e-15 && out.b(0).abs() < 1e-15);
        // Sphere: |p| = 0.5, u = p/|p| = (0.6, 0.8, 0): h = 0.2 - 0.5,
        // y' = -u.p' = -0.6, a = -u / 2, b = -(|p'|^2 - (u.p')^2) / |p| = -1.28.
        assert!((out.xi(1)[0] + 0.3).abs() < 1e-15);
        assert!((out.xi(1)[1] + 0.6).abs() < 1e-15);
        assert!((out.a(1)[0] + 0.3).abs() < 1e-15 && (out.a(1)[1] + 0.4).abs() < 1e-15);
        assert!((out.b(1) + 1.28).abs() < 1e-14, "{}", out.b(1));
        // Ball: the opposite signs, radius 1.
        assert!((out.xi(2)[0] - (0.5 - 1.0)).abs() < 1e-15);
        assert!((out.b(2) - 1.28).abs() < 1e-14);
        let mut same = model.outputs().unwrap();
        model.evaluate(&x, &mut (), &mut same).unwrap();
        assert_eq!(same.xi(1), out.xi(1));
    }

    #[test]
    fn a_measured_obstacle_enters_with_its_velocity_and_acceleration() {
        let mut model = point_mass(&[(
            Geometry::KeepOutSphere {
                center: [9.0; 3],
                radius: 0.2,
            },
            -1.0,
        )]);
        // Measured at t = 1 at the origin moving along x at 0.5 m/s, accelerating
        // at 1 m/s^2; at t = 1.2 it is at 0.1 + 0.02 with velocity 0.7.
        let state = ObstacleState {
            time: 1.0,
            position: [0.0; 3],
            velocity: [0.5, 0.0, 0.0],
            acceleration: [1.0, 0.0, 0.0],
        };
        model
            .set_measurement(0, &Measurement::Obstacle(state))
            .unwrap();
        assert!(model.is_time_varying());
        let x = [0.62, 0.0, 0.0, 0.0, 0.0, 0.0];
        let out = outputs_at(&model, 1.2, &x);
        // e = 0.62 - 0.12 = 0.5 along x: h = 0.2 - 0.5, y' = -(0 - 0.7) = 0.7,
        // b = -u.(0 - o'') - 0 = 1.
        assert!((out.xi(0)[0] + 0.3).abs() < 1e-14, "{}", out.xi(0)[0]);
        assert!((out.xi(0)[1] - 0.7).abs() < 1e-14);
        assert!((out.b(0) - 1.0).abs() < 1e-13, "{}", out.b(0));
        let mut data = ();
        let mut scratch = model.outputs().unwrap();
        assert_eq!(
            model.evaluate(&x, &mut data, &mut scratch),
            Err(Error::TimeRequired)
        );
        model.set_measurement(0, &Measurement::Clear).unwrap();
        assert!(!model.is_time_varying());
    }

    #[test]
    fn a_measured_offset_moves_a_plane() {
        let mut model = point_mass(&[(
            Geometry::Plane {
                normal: [1.0, 0.0, 0.0],
                offset: -0.5,
            },
            -1.0,
        )]);
        let state = OffsetState {
            time: 0.0,
            offset: -0.7,
            rate: 0.1,
            acceleration: 0.2,
        };
        model
            .set_measurement(0, &Measurement::Offset(state))
            .unwrap();
        let out = outputs_at(&model, 1.0, &[0.3, 0.0, 0.0, 0.0, 0.0, 0.0]);
        // d(1) = -0.7 + 0.1 + 0.1 = -0.5, d' = 0.3, d'' = 0.2.
        assert!((out.xi(0)[0] - (0.3 - 0.5)).abs() < 1e-15);
        assert!((out.xi(0)[1] - 0.3).abs() < 1e-15);
        assert!((out.b(0) - 0.2).abs() < 1e-15);
        assert!(matches!(
            model.set_measurement(
                0,
                &Measurement::Obstacle(ObstacleState::at_rest(0.0, [0.0; 3]))
            ),
            Err(Error::InvalidModel { .. })
        ));
        assert!(matches!(
            model.set_measurement(1, &Measurement::Clear),
            Err(Error::DimensionMismatch { got: 1, .. })
        ));
    }

    #[test]
    fn a_linear_plant_and_an_output_matrix() {
        // A double integrator written as x' = F x + B u with the position in the
        // second state: p = x_2, x_2' = x_1, x_1' = u.
        let f = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 1.0, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[1.0, 0.0]);
        let c = DMatrix::from_row_slice(1, 2, &[0.0, 1.0]);
        let model = PositionConstraints::new(
            LinearSystem::new(&f, &b).unwrap(),
            &c,
            &[(
                Geometry::Plane {
                    normal: [1.0, 0.0, 0.0],
                    offset: -1.0,
                },
                -2.0,
            )],
        )
        .unwrap();
        assert_eq!(model.relative_degrees(), &[2]);
        let mut out = model.outputs().unwrap();
        model.evaluate(&[0.3, 0.4], &mut (), &mut out).unwrap();
        assert!((out.xi(0)[0] + 0.6).abs() < 1e-15 && (out.xi(0)[1] - 0.3).abs() < 1e-15);
        assert_eq!((out.a(0)[0], out.b(0)), (1.0, 0.0));
    }

    #[test]
    fn bad_geometries_are_refused() {
        let mass = DMatrix::identity(2, 2);
        let build = |shape| PositionConstraints::cartesian_robot(&mass, &[(shape, -1.0)]);
        assert!(matches!(
            build(Geometry::Plane {
                normal: [0.0; 3],
                offset: 0.0
            }),
            Err(Error::InvalidModel { .. })
        ));
        assert!(matches!(
            build(Geometry::KeepInBall {
                center: [0.0; 3],
                radius: 0.0
            }),
            Err(Error::InvalidParameter {
                name: "ball radius",
                ..
            })
        ));
        assert!(build(Geometry::KeepOutSphere {
            center: [0.0; 3],
            radius: 0.0
        })
        .is_ok());
        assert!(matches!(
            build(Geometry::KeepOutSphere {
                center: [f64::NAN, 0.0, 0.0],
                radius: 0.1
            }),
            Err(Error::NonFinite { .. })
        ));
        assert!(matches!(
            PositionConstraints::cartesian_robot(
                &DMatrix::identity(4, 4),
                &[(
                    Geometry::Plane {
                        normal: [1.0, 0.0, 0.0],
                        offset: 0.0
                    },
                    -1.0
                )]
            ),
            Err(Error::DimensionMismatch { .. })
        ));
    }
}
