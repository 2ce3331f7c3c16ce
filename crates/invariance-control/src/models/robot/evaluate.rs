//! The evaluation of [`RobotConstraints`]: the robot's dynamics once per sample, then
//! every distinct link point once, then each constraint from precomputed columns
//! (module docs of [`super`]).

use super::{cross, RigidBodyDynamics, RobotConstraint, RobotConstraints};
use crate::constraint_model::{check_time, time_required, ConstraintModel};
use crate::error::Error;
use crate::measurement::{not_measurable, row_out_of_range, Measurement};
use crate::outputs::{check_vector, dot, ConstraintOutputs};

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

/// The data of [`RobotConstraints`] at one state: the robot's data, the free
/// acceleration and, per distinct link point `k` (shared by every constraint on it),
/// its position, its `6 x n` Jacobian `J_k`, `J_k q'`, `J_k' q'`, `J_k q''_0` and the
/// mobility `M^-1 J_k^T`, so that a constraint's row is a combination of six
/// precomputed columns and costs no solve of its own.
#[derive(Debug, Clone)]
pub struct RobotConstraintsData<E> {
    dynamics: E,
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
    /// `M^-1 J_k^T` per point: row `r` of `J_k` solved, at `(6 k + r) n..`; the
    /// angular rows `r >= 3` only for a point with an orientation cone.
    mobility: Vec<f64>,
}

impl<E> RobotConstraintsData<E> {
    /// The robot's data at the last evaluated state (its kinematics and dynamics).
    pub fn dynamics(&self) -> &E {
        &self.dynamics
    }
}

impl<D: RigidBodyDynamics> ConstraintModel for RobotConstraints<D> {
    type Data = RobotConstraintsData<D::Data>;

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

    fn new_data(&self) -> Self::Data {
        let n = self.dof;
        let points = self.points.len();
        RobotConstraintsData {
            dynamics: self.dynamics.new_data(),
            free_acceleration: vec![0.0; n],
            inverse_mass: if self.has_joint_constraints {
                vec![0.0; n * n]
            } else {
                Vec::new()
            },
            position: vec![[0.0; 3]; points],
            jacobian: vec![0.0; 6 * n * points],
            velocity: vec![[0.0; 6]; points],
            bias_acceleration: vec![[0.0; 6]; points],
            free_point_acceleration: vec![[0.0; 6]; points],
            mobility: vec![0.0; 6 * n * points],
        }
    }

    fn is_time_varying(&self) -> bool {
        self.obstacle_motions.iter().any(Option::is_some)
            || self.offset_motions.iter().any(Option::is_some)
            || self.measured_obstacles.iter().any(Option::is_some)
            || self.measured_offsets.iter().any(Option::is_some)
    }

    /// An [`ObstacleState`](crate::ObstacleState) for a keep-out sphere (its
    /// obstacle's centre in base coordinates), an
    /// [`OffsetState`](crate::OffsetState) for a plane or box face (`d` of
    /// `n^T p <= d` along the unit normal), or [`Measurement::Clear`].
    fn set_measurement(&mut self, row: usize, measurement: &Measurement) -> Result<(), Error> {
        let Some(constraint) = self.constraints.get(row) else {
            return Err(row_out_of_range(self.constraints.len(), row));
        };
        measurement.check()?;
        match (measurement, constraint) {
            (Measurement::Obstacle(state), RobotConstraint::KeepOutSphere { .. }) => {
                self.measured_obstacles[row] = Some(*state);
            }
            (Measurement::Offset(state), RobotConstraint::Plane { .. }) => {
                self.measured_offsets[row] = Some(*state);
            }
            (Measurement::Clear, _) => {
                self.measured_obstacles[row] = None;
                self.measured_offsets[row] = None;
            }
            (Measurement::Obstacle(_), _) => {
                return Err(not_measurable(
                    "only a keep-out sphere has an obstacle; the row is another kind",
                ))
            }
            (Measurement::Offset(_), _) => {
                return Err(not_measurable(
                    "only a plane (or a box face) has an offset; the row is another kind",
                ))
            }
        }
        Ok(())
    }

    fn evaluate(
        &self,
        x: &[f64],
        data: &mut Self::Data,
        out: &mut ConstraintOutputs,
    ) -> Result<(), Error> {
        if self.is_time_varying() {
            return Err(time_required());
        }
        self.fill(0.0, x, data, out)
    }

    fn evaluate_at(
        &self,
        t: f64,
        x: &[f64],
        data: &mut Self::Data,
        out: &mut ConstraintOutputs,
    ) -> Result<(), Error> {
        check_time(t)?;
        self.fill(t, x, data, out)
    }
}

impl<D: RigidBodyDynamics> RobotConstraints<D> {
    /// The outputs at `(x, t)` (module docs of [`super`]).
    fn fill(
        &self,
        t: f64,
        x: &[f64],
        ev: &mut RobotConstraintsData<D::Data>,
        out: &mut ConstraintOutputs,
    ) -> Result<(), Error> {
        check_vector("state", x, 2 * self.dof)?;
        out.check_layout(&self.relative_degrees, self.dof)?;
        let n = self.dof;
        if ev.free_acceleration.len() != n
            || ev.position.len() != self.points.len()
            || (self.has_joint_constraints && ev.inverse_mass.len() != n * n)
        {
            return Err(Error::InvalidModel {
                what: "robot constraint data",
                reason: "was created for another constraint set (use this model's new_data)",
            });
        }
        let (q, qd) = x.split_at(n);
        let robot = &self.dynamics;
        robot.update(&mut ev.dynamics, q, qd)?;
        let dynamics = &ev.dynamics;
        // Once per sample: q''_0 = -M^-1 (c + g), then per distinct point its
        // kinematics and M^-1 J^T, so that b_i = curvature + J_h q''_0 and
        // a_i = M^-1 J_h^T need no solve per constraint.
        let free = &mut ev.free_acceleration;
        for (f, b) in free.iter_mut().zip(robot.bias(dynamics)?) {
            *f = -b;
        }
        robot.solve_mass(dynamics, free)?;
        if self.has_joint_constraints {
            for (j, column) in ev.inverse_mass.chunks_exact_mut(n).enumerate() {
                column.fill(0.0);
                column[j] = 1.0;
                robot.solve_mass(dynamics, column)?;
            }
        }
        for (k, &(link, point)) in self.points.iter().enumerate() {
            let jacobian = &mut ev.jacobian[6 * n * k..6 * n * (k + 1)];
            robot.point_jacobian(dynamics, link, &point, jacobian)?;
            ev.position[k] = robot.point_position(dynamics, link, &point)?;
            ev.bias_acceleration[k] = robot.point_bias_acceleration(dynamics, link, &point)?;
            ev.velocity[k] = jacobian_times(jacobian, qd);
            ev.free_point_acceleration[k] = jacobian_times(jacobian, free);
            // Planes and spheres read the linear rows only (offset 0 below).
            let rows = if self.angular_points[k] { 6 } else { 3 };
            let mobility = &mut ev.mobility[6 * n * k..6 * n * k + rows * n];
            for (r, row) in mobility.chunks_exact_mut(n).enumerate() {
                for (m, column) in row.iter_mut().zip(jacobian.chunks_exact(6)) {
                    *m = column[r];
                }
                robot.solve_mass(dynamics, row)?;
            }
        }
        for (i, ((constraint, &k), (xi, a, b))) in self
            .constraints
            .iter()
            .zip(&self.point_of)
            .zip(out.rows_mut())
            .enumerate()
        {
            // Point constraints: J_h = row^T J_k[offset..offset + 3], so
            // a = M^-1 J_h^T = sum_r row_r (M^-1 J_k^T)_r.
            let (row, offset, h, curvature, velocity) = match *constraint {
                RobotConstraint::Plane { normal, offset, .. } => {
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
                RobotConstraint::KeepOutSphere {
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
                    if let Some(Some(state)) = self.measured_obstacles.get(i) {
                        // SPEC 13: the measured centre, predicted to t.
                        let (c, velocity, acceleration) = state.predict(t);
                        center = c;
                        for axis in 0..3 {
                            v[axis] -= velocity[axis];
                            bias_acceleration[axis] -= acceleration[axis];
                        }
                    } else if let Some(Some(motion)) = self.obstacle_motions.get(i) {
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
                RobotConstraint::OrientationCone {
                    link,
                    axis,
                    direction,
                    cos_angle,
                } => {
                    let w = robot.frame_axis(dynamics, link, &axis)?;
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
                RobotConstraint::JointPosition { joint, limit, sign } => {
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
                RobotConstraint::JointVelocity { joint, limit, sign } => {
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
            let mobility = &ev.mobility[6 * n * k + offset * n..6 * n * k + (offset + 3) * n];
            let (m0, rest) = mobility.split_at(n);
            let (m1, m2) = rest.split_at(n);
            for (((a, m0), m1), m2) in a.iter_mut().zip(m0).zip(m1).zip(m2) {
                *a = row[0] * m0 + row[1] * m1 + row[2] * m2;
            }
            xi[0] = h;
            xi[1] = dot3(&row, &velocity, offset);
            *b = curvature + dot3(&row, &ev.free_point_acceleration[k], offset);
            // SPEC 13: a measured offset d(t) replaces the plane's own: y gains
            // d_0 - d(t), y' and b lose d' and d''.
            if let (Some(Some(state)), RobotConstraint::Plane { offset, .. }) =
                (self.measured_offsets.get(i), constraint)
            {
                let mut d = [0.0; 3];
                state.derivatives(t, &mut d);
                xi[0] += offset - d[0];
                xi[1] -= d[1];
                *b -= d[2];
            } else if let Some(Some(motion)) = self.offset_motions.get(i) {
                // SPEC 11: a plane moving along its normal adds m, m' and m''.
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
