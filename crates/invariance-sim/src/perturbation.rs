//! Plants that are not the filter's model (SPEC 14): what the simulation runs when
//! a scenario gives the true plant other parameters than the model it filters on.
//!
//! * [`JointFriction`]: any rigid-body dynamics with viscous and Coulomb friction
//!   added to its bias, `h_t = h + D q' + F tanh(q' / v_s)`;
//! * [`RigidBodyPlant`]: a plant `M(q) q'' + h(q, q') = tau` of any
//!   [`RigidBodyDynamics`] (a robot with a payload, scaled links, friction), RK4
//!   on sub-steps like [`crate::arm::RobotArm`];
//! * [`AxisFriction`]: axes `m_j q_j'' = u_j - d_j q_j' - c_j q_j'^3 - F_j tanh(q_j' /
//!   v_s)` for the Cartesian plants, a [`ControlAffineSystem`];
//! * [`MeasurementNoise`]: seeded white noise on the positions and velocities the
//!   controller measures.
//!
//! Coulomb friction `F sign(q')` is smoothed to `F tanh(q' / v_s)` so that a
//! fixed-step integrator can follow it; `v_s` is the file's `friction_velocity`.

use crate::error::SimError;
use crate::plant::{check_buffers, integrate_interval, rk4_step, Plant, Rk4Scratch};
use invariance_control::{
    ConstraintModel, ConstraintOutputs, ControlAffineSystem, DynConstraintModel, DynModelData,
    Error, RigidBodyDynamics, Scalar,
};

/// Finite values `>= 0`, one per joint or axis.
fn check_coefficients(what: &'static str, values: &[f64], n: usize) -> Result<(), SimError> {
    if values.len() != n {
        return Err(SimError::DimensionMismatch {
            what,
            expected: n,
            got: values.len(),
        });
    }
    match values.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
        Some(&value) => Err(SimError::InvalidParameter {
            name: what,
            value,
            reason: "must be finite and >= 0",
        }),
        None => Ok(()),
    }
}

fn check_friction_velocity(v: f64) -> Result<(), SimError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(SimError::InvalidParameter {
            name: "friction velocity",
            value: v,
            reason: "must be finite and > 0",
        })
    }
}

/// The dynamics `D` with viscous and (smoothed) Coulomb joint friction in the
/// bias: `h_t = h + d_j q_j' + F_j tanh(q_j' / v_s)` per joint.
#[derive(Clone, Debug)]
pub struct JointFriction<D> {
    inner: D,
    viscous: Vec<f64>,
    coulomb: Vec<f64>,
    velocity: f64,
}

impl<D: RigidBodyDynamics> JointFriction<D> {
    /// `inner` with viscous coefficients `viscous`, Coulomb torques `coulomb` (one
    /// per joint, finite and `>= 0`) smoothed over the velocity `velocity > 0`.
    ///
    /// # Errors
    /// [`SimError`] for lists of the wrong length or values out of range.
    pub fn new(
        inner: D,
        viscous: Vec<f64>,
        coulomb: Vec<f64>,
        velocity: f64,
    ) -> Result<Self, SimError> {
        let n = inner.dof();
        check_coefficients("viscous friction (one per joint)", &viscous, n)?;
        check_coefficients("Coulomb friction (one per joint)", &coulomb, n)?;
        check_friction_velocity(velocity)?;
        Ok(Self {
            inner,
            viscous,
            coulomb,
            velocity,
        })
    }
}

/// The data of [`JointFriction`]: the inner dynamics' and the bias with friction.
#[derive(Debug, Clone)]
pub struct JointFrictionData<T> {
    inner: T,
    bias: Vec<f64>,
}

impl<D: RigidBodyDynamics> RigidBodyDynamics for JointFriction<D> {
    type Data = JointFrictionData<D::Data>;

    fn new_data(&self) -> Self::Data {
        JointFrictionData {
            inner: self.inner.new_data(),
            bias: vec![0.0; self.inner.dof()],
        }
    }
    fn dof(&self) -> usize {
        self.inner.dof()
    }
    fn link_count(&self) -> usize {
        self.inner.link_count()
    }
    fn update(&self, data: &mut Self::Data, q: &[f64], qd: &[f64]) -> Result<(), Error> {
        self.inner.update(&mut data.inner, q, qd)?;
        let bias = self.inner.bias(&data.inner)?;
        for (j, b) in data.bias.iter_mut().enumerate() {
            let v = qd[j];
            *b = bias[j] + self.viscous[j] * v + self.coulomb[j] * (v / self.velocity).tanh();
        }
        Ok(())
    }
    fn solve_mass(&self, data: &Self::Data, rhs: &mut [f64]) -> Result<(), Error> {
        self.inner.solve_mass(&data.inner, rhs)
    }
    fn bias<'d>(&self, data: &'d Self::Data) -> Result<&'d [f64], Error> {
        self.inner.bias(&data.inner)?;
        Ok(&data.bias)
    }
    fn point_position(
        &self,
        data: &Self::Data,
        link: usize,
        point: &[f64; 3],
    ) -> Result<[f64; 3], Error> {
        self.inner.point_position(&data.inner, link, point)
    }
    fn point_jacobian(
        &self,
        data: &Self::Data,
        link: usize,
        point: &[f64; 3],
        out: &mut [f64],
    ) -> Result<(), Error> {
        self.inner.point_jacobian(&data.inner, link, point, out)
    }
    fn point_bias_acceleration(
        &self,
        data: &Self::Data,
        link: usize,
        point: &[f64; 3],
    ) -> Result<[f64; 6], Error> {
        self.inner.point_bias_acceleration(&data.inner, link, point)
    }
    fn frame_axis(
        &self,
        data: &Self::Data,
        link: usize,
        axis: &[f64; 3],
    ) -> Result<[f64; 3], Error> {
        self.inner.frame_axis(&data.inner, link, axis)
    }
}

/// A robot `M(q) q'' + h(q, q') = tau` of any [`RigidBodyDynamics`] as a plant:
/// state `x = (q, q')`, output the base-frame position of the origin of the link
/// `tool`, `tau` held over each interval, RK4 with `substeps` steps between
/// consecutive inter-sample points.
pub struct RigidBodyPlant<D: RigidBodyDynamics> {
    dynamics: D,
    data: D::Data,
    tool: usize,
    substeps: usize,
    rk4: Rk4Scratch,
}

impl<D: RigidBodyDynamics> std::fmt::Debug for RigidBodyPlant<D> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RigidBodyPlant")
            .field("tool", &self.tool)
            .field("substeps", &self.substeps)
            .finish_non_exhaustive()
    }
}

impl<D: RigidBodyDynamics> RigidBodyPlant<D> {
    /// The plant of `dynamics` with output link `tool`, `substeps >= 1`.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for `substeps == 0` or a link out of range.
    pub fn new(dynamics: D, tool: usize, substeps: usize) -> Result<Self, SimError> {
        if substeps == 0 {
            return Err(SimError::InvalidParameter {
                name: "substeps",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        if tool >= dynamics.link_count() {
            return Err(SimError::InvalidParameter {
                name: "tool link",
                value: tool as f64,
                reason: "must be below the link count",
            });
        }
        let n = dynamics.dof();
        Ok(Self {
            data: dynamics.new_data(),
            rk4: Rk4Scratch::new(2 * n),
            dynamics,
            tool,
            substeps,
        })
    }
}

/// `x' = (q', M^-1 (tau - h))` into `dx`.
fn rigid_body_rate<D: RigidBodyDynamics>(
    dynamics: &D,
    data: &mut D::Data,
    x: &[f64],
    u: &[f64],
    dx: &mut [f64],
) -> Result<(), SimError> {
    let n = dynamics.dof();
    let (q, qd) = x.split_at(n);
    dynamics.update(data, q, qd)?;
    let (velocity, acceleration) = dx.split_at_mut(n);
    velocity.copy_from_slice(qd);
    for ((a, t), h) in acceleration.iter_mut().zip(u).zip(dynamics.bias(data)?) {
        *a = t - h;
    }
    dynamics.solve_mass(data, acceleration)?;
    Ok(())
}

impl<D: RigidBodyDynamics + Send> Plant for RigidBodyPlant<D> {
    fn state_dim(&self) -> usize {
        2 * self.dynamics.dof()
    }

    fn input_dim(&self) -> usize {
        self.dynamics.dof()
    }

    fn output_dim(&self) -> usize {
        3
    }

    fn output(&mut self, x: &[f64], y: &mut [f64]) {
        let n = self.dynamics.dof();
        let position = (x.len() == 2 * n)
            .then(|| {
                let (q, qd) = x.split_at(n);
                self.dynamics.update(&mut self.data, q, qd).ok()?;
                self.dynamics
                    .point_position(&self.data, self.tool, &[0.0; 3])
                    .ok()
            })
            .flatten();
        match position {
            Some(p) => {
                for (yi, pi) in y.iter_mut().zip(p) {
                    *yi = pi;
                }
            }
            None => y.fill(f64::NAN),
        }
    }

    fn step(
        &mut self,
        x: &[f64],
        u: &[f64],
        dt: f64,
        next: &mut [f64],
        interior: &mut [f64],
    ) -> Result<(), SimError> {
        check_buffers(self.state_dim(), self.input_dim(), x, u, next, interior)?;
        let Self {
            dynamics,
            data,
            rk4,
            substeps,
            ..
        } = self;
        integrate_interval(x, dt, *substeps, next, interior, |state, h| {
            rk4_step(state, h, rk4, |at, dx| {
                rigid_body_rate(dynamics, data, at, u, dx)
            })
        })
    }
}

/// Axes with friction, `m_j q_j'' = u_j - d_j q_j' - c_j q_j'^3 - F_j tanh(q_j' /
/// v_s)`: the true plant of a Cartesian robot whose masses or friction differ from
/// the model's.
#[derive(Clone, Debug)]
pub struct AxisFriction {
    mass: Vec<f64>,
    viscous: Vec<f64>,
    cubic: Vec<f64>,
    coulomb: Vec<f64>,
    velocity: f64,
}

impl AxisFriction {
    /// Masses `m_j > 0` and friction coefficients `>= 0` (one per axis each), the
    /// Coulomb friction smoothed over `velocity > 0`.
    ///
    /// # Errors
    /// [`SimError`] for lists of different lengths or values out of range.
    pub fn new(
        mass: Vec<f64>,
        viscous: Vec<f64>,
        cubic: Vec<f64>,
        coulomb: Vec<f64>,
        velocity: f64,
    ) -> Result<Self, SimError> {
        let p = mass.len();
        if p == 0 {
            return Err(SimError::DimensionMismatch {
                what: "masses",
                expected: 1,
                got: 0,
            });
        }
        if let Some(&m) = mass.iter().find(|m| !(m.is_finite() && **m > 0.0)) {
            return Err(SimError::InvalidParameter {
                name: "mass",
                value: m,
                reason: "must be finite and > 0",
            });
        }
        check_coefficients("viscous friction (one per axis)", &viscous, p)?;
        check_coefficients("cubic friction (one per axis)", &cubic, p)?;
        check_coefficients("Coulomb friction (one per axis)", &coulomb, p)?;
        check_friction_velocity(velocity)?;
        Ok(Self {
            mass,
            viscous,
            cubic,
            coulomb,
            velocity,
        })
    }
}

impl ControlAffineSystem for AxisFriction {
    fn state_dim(&self) -> usize {
        2 * self.mass.len()
    }

    fn input_dim(&self) -> usize {
        self.mass.len()
    }

    fn drift<T: Scalar>(&self, x: &[T], f: &mut [T]) {
        let p = self.mass.len();
        for j in 0..p {
            let v = x[p + j];
            f[j] = v;
            let friction = v * self.viscous[j]
                + v * v * v * self.cubic[j]
                + (v / self.velocity).tanh() * self.coulomb[j];
            f[p + j] = -friction / self.mass[j];
        }
    }

    fn input_field<T: Scalar>(&self, _x: &[T], k: usize, g: &mut [T]) {
        let p = self.mass.len();
        g.fill(T::from(0.0));
        g[p + k] = T::from(1.0 / self.mass[k]);
    }
}

/// The filter's constraints on the true plant, for the model error
/// `z_true - (a^T u + b)` of every sample: the constraint model of the true
/// plant's rigid bodies (or masses), and the friction of the plant only, which
/// acts on every joint or axis as the command `u_j - d_j q_j' - F_j tanh(q_j' /
/// v_s)` (the inputs are joint torques or axis forces, the velocities follow the
/// positions in the state), so that `z_true = a_true^T (u - friction) + b_true`
/// exactly.
#[derive(Debug)]
pub struct TrueConstraintModel {
    model: DynConstraintModel,
    viscous: Vec<f64>,
    coulomb: Vec<f64>,
    velocity: f64,
}

impl TrueConstraintModel {
    /// The true plant's constraint model, without friction.
    pub fn new(model: DynConstraintModel) -> Self {
        Self {
            model,
            viscous: Vec::new(),
            coulomb: Vec::new(),
            velocity: 1.0,
        }
    }

    /// With the viscous friction `d_j q_j'` and the Coulomb friction `F_j
    /// tanh(q_j' / v_s)` of every joint or axis.
    ///
    /// # Errors
    /// [`SimError`] for lists of the wrong length or values out of range.
    pub fn with_friction(
        mut self,
        viscous: Vec<f64>,
        coulomb: Vec<f64>,
        velocity: f64,
    ) -> Result<Self, SimError> {
        let m = self.model.input_dim();
        if 2 * m > self.model.state_dim() {
            return Err(SimError::DimensionMismatch {
                what: "state with a velocity per input (friction)",
                expected: 2 * m,
                got: self.model.state_dim(),
            });
        }
        check_coefficients("viscous friction (one per joint or axis)", &viscous, m)?;
        check_coefficients("Coulomb friction (one per joint or axis)", &coulomb, m)?;
        check_friction_velocity(velocity)?;
        self.viscous = viscous;
        self.coulomb = coulomb;
        self.velocity = velocity;
        Ok(self)
    }

    /// The constraint model.
    pub fn model(&self) -> &DynConstraintModel {
        &self.model
    }

    /// Working memory: the model's data, its outputs and the effective command.
    ///
    /// # Errors
    /// As [`ConstraintModel::outputs`].
    pub fn new_data(&self) -> Result<(DynModelData, ConstraintOutputs, Vec<f64>), Error> {
        Ok((
            self.model.new_data(),
            self.model.outputs()?,
            vec![0.0; self.model.input_dim()],
        ))
    }

    /// The true pseudo inputs at `(t, x)` under the command `u`, into `z`.
    ///
    /// # Errors
    /// The model's evaluation errors.
    pub fn pseudo_inputs(
        &self,
        t: f64,
        x: &[f64],
        u: &[f64],
        data: &mut (DynModelData, ConstraintOutputs, Vec<f64>),
        z: &mut [f64],
    ) -> Result<(), Error> {
        let (model_data, outputs, command) = data;
        self.model.evaluate_at(t, x, model_data, outputs)?;
        let m = command.len();
        for (j, c) in command.iter_mut().enumerate() {
            let friction = match (self.viscous.get(j), self.coulomb.get(j), x.get(m + j)) {
                (Some(d), Some(f), Some(&v)) => d * v + f * (v / self.velocity).tanh(),
                _ => 0.0,
            };
            *c = u[j] - friction;
        }
        for (i, zi) in z.iter_mut().enumerate() {
            *zi = outputs.pseudo_input(i, command);
        }
        Ok(())
    }
}

/// White noise on the state the controller measures: independent Gaussian errors
/// of standard deviation `position` on the leading `q` entries and `velocity` on
/// the `q'` entries after them, from a seeded generator (the same run every time).
#[derive(Clone, Debug, PartialEq)]
pub struct MeasurementNoise {
    position: f64,
    velocity: f64,
    seed: u64,
    state: u64,
    /// The second value of the last Box-Muller pair.
    spare: Option<f64>,
}

impl MeasurementNoise {
    /// Noise of standard deviations `position` and `velocity` (finite, `>= 0`)
    /// from the generator seeded with `seed`.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for a negative or non-finite deviation.
    pub fn new(position: f64, velocity: f64, seed: u64) -> Result<Self, SimError> {
        for (name, value) in [
            ("position noise (standard deviation)", position),
            ("velocity noise (standard deviation)", velocity),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(SimError::InvalidParameter {
                    name,
                    value,
                    reason: "must be finite and >= 0",
                });
            }
        }
        Ok(Self {
            position,
            velocity,
            seed,
            state: seed,
            spare: None,
        })
    }

    /// The standard deviations `(position, velocity)`.
    pub fn deviations(&self) -> (f64, f64) {
        (self.position, self.velocity)
    }

    /// Back to the first draw of the seed, for the next run.
    pub fn restart(&mut self) {
        self.state = self.seed;
        self.spare = None;
    }

    /// SplitMix64.
    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A standard normal draw (Box-Muller).
    fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        // u1 in (0, 1]: the logarithm stays finite.
        let u1 = ((self.next_u64() >> 11) + 1) as f64 / (1u64 << 53) as f64;
        let u2 = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        let radius = (-2.0 * u1.ln()).sqrt();
        let angle = std::f64::consts::TAU * u2;
        self.spare = Some(radius * angle.sin());
        radius * angle.cos()
    }

    /// `measured = x` plus noise: `positions` entries of position noise, then up
    /// to `positions` of velocity noise; any further entries unchanged.
    pub fn measure(&mut self, x: &[f64], positions: usize, measured: &mut [f64]) {
        for (i, (m, xi)) in measured.iter_mut().zip(x).enumerate() {
            let deviation = if i < positions {
                self.position
            } else if i < 2 * positions {
                self.velocity
            } else {
                0.0
            };
            *m = if deviation > 0.0 {
                xi + deviation * self.normal()
            } else {
                *xi
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::{CartesianRobot, ControlAffinePlant};

    #[test]
    fn the_noise_is_reproducible_and_has_the_given_deviations() {
        let mut noise = MeasurementNoise::new(1e-5, 1e-3, 42).unwrap();
        let x = [0.0; 4];
        let mut m = [0.0; 4];
        let draws = 20_000;
        let (mut sum, mut squares) = ([0.0; 2], [0.0; 2]);
        let mut first = [0.0; 4];
        for k in 0..draws {
            noise.measure(&x, 2, &mut m);
            if k == 0 {
                first = m;
            }
            for (i, v) in m.iter().enumerate() {
                sum[i / 2] += v;
                squares[i / 2] += v * v;
            }
        }
        for (kind, deviation) in [(0, 1e-5), (1, 1e-3)] {
            let n = 2.0 * draws as f64;
            let std = (squares[kind] / n).sqrt();
            // 40 000 draws: the sample deviation is within 2 % (5 sigma: 1.8 %).
            assert!((std / deviation - 1.0).abs() < 0.02, "{std}");
            assert!((sum[kind] / n).abs() < 5.0 * deviation / n.sqrt());
        }
        noise.restart();
        noise.measure(&x, 2, &mut m);
        assert_eq!(m, first);
        // Entries past the velocities (a chain's accelerations) are not touched.
        let mut three = [0.0; 3];
        MeasurementNoise::new(1.0, 1.0, 1)
            .unwrap()
            .measure(&[5.0; 3], 1, &mut three);
        assert_eq!(three[2], 5.0);
        assert!(MeasurementNoise::new(-1.0, 0.0, 1).is_err());
    }

    #[test]
    fn axes_without_friction_are_the_cartesian_robot_and_coulomb_friction_brakes() {
        let free = AxisFriction::new(vec![18.0], vec![0.0], vec![0.0], vec![0.0], 0.01).unwrap();
        let mut plant = ControlAffinePlant::new(free, 1, 1).unwrap();
        let mut exact = CartesianRobot::diagonal(&[18.0]).unwrap();
        let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
        let (mut ia, mut ib) = ([0.0; 20], [0.0; 20]);
        plant
            .step(&[0.1, 0.3], &[9.0], 1e-3, &mut a, &mut ia)
            .unwrap();
        exact
            .step(&[0.1, 0.3], &[9.0], 1e-3, &mut b, &mut ib)
            .unwrap();
        for (p, q) in a.iter().chain(&ia).zip(b.iter().chain(&ib)) {
            assert!((p - q).abs() < 1e-15);
        }
        // At 1 m/s, far above v_s, Coulomb friction is F: the speed falls by
        // F dt / m (tanh(100) = 1 to rounding).
        let sliding = AxisFriction::new(vec![2.0], vec![0.0], vec![0.0], vec![4.0], 0.01).unwrap();
        let mut plant = ControlAffinePlant::new(sliding, 1, 1).unwrap();
        plant
            .step(&[0.0, 1.0], &[0.0], 1e-3, &mut a, &mut ia)
            .unwrap();
        assert!((a[1] - (1.0 - 4.0 / 2.0 * 1e-3)).abs() < 1e-12, "{}", a[1]);
        assert!(AxisFriction::new(vec![1.0], vec![0.0], vec![0.0], vec![-1.0], 0.01).is_err());
        assert!(AxisFriction::new(vec![1.0], vec![0.0], vec![0.0], vec![1.0], 0.0).is_err());
    }
}
