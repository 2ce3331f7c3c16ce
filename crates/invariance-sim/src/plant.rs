//! Continuous plants under zero-order hold (SPEC 7): one trait, [`Plant`], that
//! advances the state over a sampling interval with the input held and also
//! returns the states at equally spaced points inside the interval, for the
//! inter-sample constraint values.
//!
//! * [`CartesianRobot`]: the paper's plant `M q'' = u` (44), exact step;
//! * [`ControlAffinePlant`]: any `x' = f(x) + G(x) u` (1) written as a
//!   [`ControlAffineSystem`], integrated by classical Runge-Kutta (RK4) on fixed
//!   sub-steps whose boundaries include the inter-sample points;
//! * [`IntegratorChain`]: chains of integrators `q^(r) = u`, exact step.

use crate::error::SimError;
use invariance_control::ControlAffineSystem;
use nalgebra::DMatrix;

/// A continuous plant driven by a piecewise-constant input.
///
/// The state has the mechanical layout `x = (q, q')` as far as the nominal
/// controllers and the tracking metric are concerned: its first
/// [`Plant::output_dim`] entries are the output `y_out` (44).
pub trait Plant: Send {
    /// State dimension `n`.
    fn state_dim(&self) -> usize;
    /// Input dimension `m`.
    fn input_dim(&self) -> usize;
    /// Dimension of the output `y_out`, the leading entries of the state.
    fn output_dim(&self) -> usize;
    /// Writes the output `y_out` (length [`Plant::output_dim`]) at the state `x`:
    /// by default its leading entries; a robot arm computes its tool position.
    fn output(&mut self, x: &[f64], y: &mut [f64]) {
        for (yi, xi) in y.iter_mut().zip(x) {
            *yi = *xi;
        }
    }
    /// Advances `x` over `dt` with `u` held constant and writes `x(dt)` into
    /// `next`. `interior` holds `P = interior.len() / n` states: entry `j` is
    /// `x(dt (j + 1) / (P + 1))`, so the points split the interval equally.
    ///
    /// # Errors
    /// [`SimError::DimensionMismatch`] for buffers of the wrong length.
    fn step(
        &mut self,
        x: &[f64],
        u: &[f64],
        dt: f64,
        next: &mut [f64],
        interior: &mut [f64],
    ) -> Result<(), SimError>;
}

fn check_len(what: &'static str, v: &[f64], expected: usize) -> Result<(), SimError> {
    if v.len() == expected {
        Ok(())
    } else {
        Err(SimError::DimensionMismatch {
            what,
            expected,
            got: v.len(),
        })
    }
}

pub(crate) fn check_buffers(
    n: usize,
    m: usize,
    x: &[f64],
    u: &[f64],
    next: &[f64],
    interior: &[f64],
) -> Result<(), SimError> {
    check_len("state", x, n)?;
    check_len("input", u, m)?;
    check_len("next state", next, n)?;
    if !interior.len().is_multiple_of(n) {
        return Err(SimError::DimensionMismatch {
            what: "inter-sample states (a multiple of the state dimension)",
            expected: (interior.len() / n) * n,
            got: interior.len(),
        });
    }
    Ok(())
}

/// The paper's simplified Cartesian robot `M q'' = u`, `y_out = q` (44), state
/// `x = (q, q')`. Under zero-order hold the motion over an interval is the exact
/// quadratic `q(s) = q + q' s + M^-1 u s^2 / 2`, `q'(s) = q' + M^-1 u s`.
#[derive(Clone, Debug)]
pub struct CartesianRobot {
    mass: DMatrix<f64>,
    inverse_mass: DMatrix<f64>,
}

impl CartesianRobot {
    /// A robot with the symmetric positive definite mass matrix `M`.
    ///
    /// # Errors
    /// [`SimError::DimensionMismatch`] for a non-square or empty matrix,
    /// [`SimError::InvalidParameter`] unless `M` is finite, symmetric and positive
    /// definite.
    pub fn new(mass: DMatrix<f64>) -> Result<Self, SimError> {
        let p = mass.nrows();
        if p == 0 || mass.ncols() != p {
            return Err(SimError::DimensionMismatch {
                what: "mass matrix columns",
                expected: p.max(1),
                got: mass.ncols(),
            });
        }
        if let Some(&bad) = mass.iter().find(|v| !v.is_finite()) {
            return Err(SimError::InvalidParameter {
                name: "mass matrix entry",
                value: bad,
                reason: "must be finite",
            });
        }
        let asymmetry = (&mass - mass.transpose()).amax();
        if asymmetry > 1e-12 * mass.amax() {
            return Err(SimError::InvalidParameter {
                name: "mass matrix asymmetry",
                value: asymmetry,
                reason: "the mass matrix must be symmetric",
            });
        }
        let Some(cholesky) = mass.clone().cholesky() else {
            return Err(SimError::InvalidParameter {
                name: "mass matrix smallest eigenvalue",
                value: mass.symmetric_eigenvalues().min(),
                reason: "the mass matrix must be positive definite",
            });
        };
        Ok(Self {
            inverse_mass: cholesky.inverse(),
            mass,
        })
    }

    /// A robot with the diagonal mass matrix `diag(masses)`.
    ///
    /// # Errors
    /// As [`CartesianRobot::new`].
    pub fn diagonal(masses: &[f64]) -> Result<Self, SimError> {
        Self::new(DMatrix::from_diagonal(
            &nalgebra::DVector::from_column_slice(masses),
        ))
    }

    /// The mass matrix `M`.
    pub fn mass(&self) -> &DMatrix<f64> {
        &self.mass
    }

    /// The state at time `s` into the interval: the exact zero-order-hold solution.
    fn state_at(&self, x: &[f64], acceleration: &[f64], s: f64, out: &mut [f64]) {
        let p = self.mass.nrows();
        for j in 0..p {
            out[j] = x[j] + x[p + j] * s + 0.5 * acceleration[j] * s * s;
            out[p + j] = x[p + j] + acceleration[j] * s;
        }
    }
}

/// Largest number of inputs handled without allocation by [`CartesianRobot`].
const STACK_INPUTS: usize = 16;

impl Plant for CartesianRobot {
    fn state_dim(&self) -> usize {
        2 * self.mass.nrows()
    }

    fn input_dim(&self) -> usize {
        self.mass.nrows()
    }

    fn output_dim(&self) -> usize {
        self.mass.nrows()
    }

    fn step(
        &mut self,
        x: &[f64],
        u: &[f64],
        dt: f64,
        next: &mut [f64],
        interior: &mut [f64],
    ) -> Result<(), SimError> {
        let p = self.mass.nrows();
        let n = 2 * p;
        check_buffers(n, p, x, u, next, interior)?;
        let mut stack = [0.0; STACK_INPUTS];
        let mut heap = Vec::new();
        let acceleration: &mut [f64] = if p <= STACK_INPUTS {
            &mut stack[..p]
        } else {
            heap.resize(p, 0.0);
            &mut heap
        };
        for (i, a) in acceleration.iter_mut().enumerate() {
            *a = (0..p).map(|j| self.inverse_mass[(i, j)] * u[j]).sum();
        }
        let points = interior.len() / n;
        for (j, state) in interior.chunks_exact_mut(n).enumerate() {
            let s = dt * (j + 1) as f64 / (points + 1) as f64;
            self.state_at(x, acceleration, s, state);
        }
        self.state_at(x, acceleration, dt, next);
        Ok(())
    }
}

/// A general control-affine plant `x' = f(x) + G(x) u` (1), integrated with the
/// classical fourth-order Runge-Kutta method on `substeps` equal sub-steps between
/// consecutive inter-sample points (so `substeps * (P + 1)` per interval).
///
/// The system is the same [`ControlAffineSystem`] the library differentiates for
/// [`invariance_control::AutoDiffConstraints`], evaluated here with `f64`.
#[derive(Clone, Debug)]
pub struct ControlAffinePlant<S> {
    system: S,
    output_dim: usize,
    substeps: usize,
}

impl<S: ControlAffineSystem> ControlAffinePlant<S> {
    /// The plant for `system`, whose first `output_dim` states are the output,
    /// with `substeps >= 1` RK4 steps between inter-sample points.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for `substeps == 0` or an output larger than
    /// the state.
    pub fn new(system: S, output_dim: usize, substeps: usize) -> Result<Self, SimError> {
        if substeps == 0 {
            return Err(SimError::InvalidParameter {
                name: "substeps",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        if output_dim == 0 || output_dim > system.state_dim() {
            return Err(SimError::InvalidParameter {
                name: "output dimension",
                value: output_dim as f64,
                reason: "must be between 1 and the state dimension",
            });
        }
        Ok(Self {
            system,
            output_dim,
            substeps,
        })
    }

    /// The system.
    pub fn system(&self) -> &S {
        &self.system
    }

    /// `x' = f(x) + G(x) u` into `dx`, with `g` as scratch of length `n`.
    fn rate(&self, x: &[f64], u: &[f64], dx: &mut [f64], g: &mut [f64]) {
        self.system.drift(x, dx);
        for (k, &uk) in u.iter().enumerate() {
            self.system.input_field(x, k, g);
            for (d, gk) in dx.iter_mut().zip(g.iter()) {
                *d += gk * uk;
            }
        }
    }
}

/// The buffers of [`rk4_step`] for a state of dimension `n`.
#[derive(Clone, Debug)]
pub(crate) struct Rk4Scratch {
    k: [Vec<f64>; 4],
    stage: Vec<f64>,
}

impl Rk4Scratch {
    pub(crate) fn new(n: usize) -> Self {
        Self {
            k: std::array::from_fn(|_| vec![0.0; n]),
            stage: vec![0.0; n],
        }
    }
}

/// One classical Runge-Kutta step of length `h` of `x' = rate(x)` in place.
pub(crate) fn rk4_step<E>(
    x: &mut [f64],
    h: f64,
    scratch: &mut Rk4Scratch,
    mut rate: impl FnMut(&[f64], &mut [f64]) -> Result<(), E>,
) -> Result<(), E> {
    let Rk4Scratch { k, stage } = scratch;
    let [k1, k2, k3, k4] = k;
    rate(x, k1)?;
    for i in 0..x.len() {
        stage[i] = x[i] + 0.5 * h * k1[i];
    }
    rate(stage, k2)?;
    for i in 0..x.len() {
        stage[i] = x[i] + 0.5 * h * k2[i];
    }
    rate(stage, k3)?;
    for i in 0..x.len() {
        stage[i] = x[i] + h * k3[i];
    }
    rate(stage, k4)?;
    for i in 0..x.len() {
        x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    Ok(())
}

/// The interval `[0, dt]` of a plant integrated by `substep(x, h)`: `substeps`
/// equal steps between consecutive inter-sample points, whose states go into
/// `interior` (`interior.len() / n` points), the end state into `next`.
pub(crate) fn integrate_interval<E>(
    x: &[f64],
    dt: f64,
    substeps: usize,
    next: &mut [f64],
    interior: &mut [f64],
    mut substep: impl FnMut(&mut [f64], f64) -> Result<(), E>,
) -> Result<(), E> {
    let n = x.len();
    let points = interior.len() / n.max(1);
    let h = dt / ((points + 1) * substeps) as f64;
    next.copy_from_slice(x);
    for j in 0..=points {
        for _ in 0..substeps {
            substep(next, h)?;
        }
        if j < points {
            interior[j * n..(j + 1) * n].copy_from_slice(next);
        }
    }
    Ok(())
}

impl<S: ControlAffineSystem> Plant for ControlAffinePlant<S> {
    fn state_dim(&self) -> usize {
        self.system.state_dim()
    }

    fn input_dim(&self) -> usize {
        self.system.input_dim()
    }

    fn output_dim(&self) -> usize {
        self.output_dim
    }

    fn step(
        &mut self,
        x: &[f64],
        u: &[f64],
        dt: f64,
        next: &mut [f64],
        interior: &mut [f64],
    ) -> Result<(), SimError> {
        let n = self.state_dim();
        check_buffers(n, self.input_dim(), x, u, next, interior)?;
        // Sub-step buffers: a step of a simulation with a general plant is far
        // costlier than these small allocations.
        let mut scratch = Rk4Scratch::new(n);
        let mut g = vec![0.0; n];
        integrate_interval(x, dt, self.substeps, next, interior, |state, h| {
            rk4_step(state, h, &mut scratch, |at, dx| {
                self.rate(at, u, dx, &mut g);
                Ok::<(), SimError>(())
            })
        })
    }
}

/// A robot with friction, `m_j q_j'' = u_j - d_j q_j' - c_j q_j'^3` per axis: a
/// nonlinear control-affine plant (1) for [`ControlAffinePlant`] and the library's
/// automatic-differentiation constraints. With `d = c = 0` it is the Cartesian
/// robot (44).
#[derive(Clone, Debug)]
pub struct DampedRobot {
    mass: Vec<f64>,
    viscous: Vec<f64>,
    cubic: Vec<f64>,
}

impl DampedRobot {
    /// Masses `m_j > 0`, viscous coefficients `d_j >= 0` and cubic drag
    /// coefficients `c_j >= 0`, one per axis.
    ///
    /// # Errors
    /// [`SimError::DimensionMismatch`] for lists of different lengths or none,
    /// [`SimError::InvalidParameter`] for values out of range.
    pub fn new(mass: Vec<f64>, viscous: Vec<f64>, cubic: Vec<f64>) -> Result<Self, SimError> {
        let p = mass.len();
        for (what, v) in [
            ("masses", &mass),
            ("viscous coefficients", &viscous),
            ("cubic coefficients", &cubic),
        ] {
            if v.len() != p || p == 0 {
                return Err(SimError::DimensionMismatch {
                    what,
                    expected: p.max(1),
                    got: v.len(),
                });
            }
        }
        if let Some(&m) = mass.iter().find(|m| !(m.is_finite() && **m > 0.0)) {
            return Err(SimError::InvalidParameter {
                name: "mass",
                value: m,
                reason: "must be finite and > 0",
            });
        }
        if let Some(&c) = viscous
            .iter()
            .chain(&cubic)
            .find(|c| !(c.is_finite() && **c >= 0.0))
        {
            return Err(SimError::InvalidParameter {
                name: "friction coefficient",
                value: c,
                reason: "must be finite and >= 0",
            });
        }
        Ok(Self {
            mass,
            viscous,
            cubic,
        })
    }
}

impl ControlAffineSystem for DampedRobot {
    fn state_dim(&self) -> usize {
        2 * self.mass.len()
    }

    fn input_dim(&self) -> usize {
        self.mass.len()
    }

    fn drift<D: invariance_control::Scalar>(&self, x: &[D], f: &mut [D]) {
        let p = self.mass.len();
        for j in 0..p {
            let v = x[p + j];
            f[j] = v;
            f[p + j] = -(v * self.viscous[j] + v * v * v * self.cubic[j]) / self.mass[j];
        }
    }

    fn input_field<D: invariance_control::Scalar>(&self, _x: &[D], k: usize, g: &mut [D]) {
        let p = self.mass.len();
        g.fill(D::from(0.0));
        g[p + k] = D::from(1.0 / self.mass[k]);
    }
}

/// Highest order of [`IntegratorChain`]: the library's automatic differentiation
/// finds relative degrees up to 4.
pub const MAX_CHAIN_ORDER: usize = 4;

/// Chains of `r` integrators, `q_j^(r) = u_j` on every axis `j`, output `y_out = q`.
/// The state is `x = (q, q', ..., q^(r-1))`, derivative after derivative (for
/// `r = 2` the mechanical layout of [`CartesianRobot`] with `M = I`). Under zero-order
/// hold the step is exact: `q^(i)(s) = sum_{k=i}^{r-1} q^(k) s^(k-i) / (k-i)! +
/// u s^(r-i) / (r-i)!`.
#[derive(Clone, Debug, PartialEq)]
pub struct IntegratorChain {
    axes: usize,
    order: usize,
}

impl IntegratorChain {
    /// `axes >= 1` chains of order `1 <= order <= MAX_CHAIN_ORDER`.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] outside those ranges.
    pub fn new(axes: usize, order: usize) -> Result<Self, SimError> {
        if axes == 0 {
            return Err(SimError::InvalidParameter {
                name: "axes",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        if !(1..=MAX_CHAIN_ORDER).contains(&order) {
            return Err(SimError::InvalidParameter {
                name: "order",
                value: order as f64,
                reason: "must be between 1 and 4",
            });
        }
        Ok(Self { axes, order })
    }

    /// Number of axes `p`.
    pub fn axes(&self) -> usize {
        self.axes
    }

    /// The order `r` of every chain.
    pub fn order(&self) -> usize {
        self.order
    }

    /// The drift matrix `F` of `x' = F x + B u`: `q^(i)' = q^(i+1)`.
    pub fn drift_matrix(&self) -> DMatrix<f64> {
        let (p, n) = (self.axes, self.axes * self.order);
        DMatrix::from_fn(n, n, |row, col| if col == row + p { 1.0 } else { 0.0 })
    }

    /// The input matrix `B`: `q^(r-1)' = u`.
    pub fn input_matrix(&self) -> DMatrix<f64> {
        let (p, n) = (self.axes, self.axes * self.order);
        DMatrix::from_fn(n, p, |row, col| if row == n - p + col { 1.0 } else { 0.0 })
    }

    fn state_at(&self, x: &[f64], u: &[f64], s: f64, out: &mut [f64]) {
        let (p, r) = (self.axes, self.order);
        for i in 0..r {
            for j in 0..p {
                // Horner in s: v = c_m + v s / (m + 1) from the input down to q^(i).
                let mut value = u[j];
                for k in (i..r).rev() {
                    value = x[k * p + j] + value * s / (k - i + 1) as f64;
                }
                out[i * p + j] = value;
            }
        }
    }
}

impl Plant for IntegratorChain {
    fn state_dim(&self) -> usize {
        self.axes * self.order
    }

    fn input_dim(&self) -> usize {
        self.axes
    }

    fn output_dim(&self) -> usize {
        self.axes
    }

    fn step(
        &mut self,
        x: &[f64],
        u: &[f64],
        dt: f64,
        next: &mut [f64],
        interior: &mut [f64],
    ) -> Result<(), SimError> {
        let n = self.axes * self.order;
        check_buffers(n, self.axes, x, u, next, interior)?;
        let points = interior.len() / n;
        for (j, state) in interior.chunks_exact_mut(n).enumerate() {
            let s = dt * (j + 1) as f64 / (points + 1) as f64;
            self.state_at(x, u, s, state);
        }
        self.state_at(x, u, dt, next);
        Ok(())
    }
}

impl ControlAffineSystem for IntegratorChain {
    fn state_dim(&self) -> usize {
        self.axes * self.order
    }

    fn input_dim(&self) -> usize {
        self.axes
    }

    fn drift<D: invariance_control::Scalar>(&self, x: &[D], f: &mut [D]) {
        let (p, n) = (self.axes, self.axes * self.order);
        for (i, fi) in f.iter_mut().enumerate().take(n) {
            *fi = if i + p < n { x[i + p] } else { D::from(0.0) };
        }
    }

    fn input_field<D: invariance_control::Scalar>(&self, _x: &[D], k: usize, g: &mut [D]) {
        let n = self.axes * self.order;
        g.fill(D::from(0.0));
        g[n - self.axes + k] = D::from(1.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use invariance_control::Scalar;

    #[test]
    fn chain_step_matches_the_closed_form_and_order_two_is_the_unit_mass_robot() {
        // r = 3, one axis: q(s) = q + q' s + q'' s^2/2 + u s^3/6.
        let mut chain = IntegratorChain::new(1, 3).unwrap();
        let (x, u, dt) = ([0.3, -0.5, 2.0], [6.0], 0.1);
        let mut next = [0.0; 3];
        let mut interior = [0.0; 3 * 10];
        chain.step(&x, &u, dt, &mut next, &mut interior).unwrap();
        let q = 0.3 - 0.5 * dt + 2.0 * dt * dt / 2.0 + 6.0 * dt.powi(3) / 6.0;
        let dq = -0.5 + 2.0 * dt + 6.0 * dt * dt / 2.0;
        let ddq = 2.0 + 6.0 * dt;
        for (got, want) in next.iter().zip([q, dq, ddq]) {
            assert!((got - want).abs() < 1e-15, "{got} {want}");
        }
        // r = 2 on three axes is the Cartesian robot with M = I.
        let mut chain = IntegratorChain::new(3, 2).unwrap();
        let mut robot = CartesianRobot::diagonal(&[1.0; 3]).unwrap();
        let x = [0.6, 0.15, 0.0, 0.2, -0.1, 0.05];
        let u = [30.0, -15.0, 4.5];
        let (mut a, mut b) = ([0.0; 6], [0.0; 6]);
        let (mut ia, mut ib) = ([0.0; 60], [0.0; 60]);
        chain.step(&x, &u, 1e-3, &mut a, &mut ia).unwrap();
        robot.step(&x, &u, 1e-3, &mut b, &mut ib).unwrap();
        for (p, q) in a.iter().chain(&ia).zip(b.iter().chain(&ib)) {
            assert!((p - q).abs() < 1e-15);
        }
        // F and B are the chain's.
        let chain = IntegratorChain::new(2, 3).unwrap();
        let (f, b) = (chain.drift_matrix(), chain.input_matrix());
        let mut dx = [0.0; 6];
        let x = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        chain.drift(&x, &mut dx);
        let fx = &f * nalgebra::DVector::from_column_slice(&x);
        assert_eq!(fx.as_slice(), &dx);
        assert_eq!(b[(4, 0)], 1.0);
        assert_eq!(b[(5, 1)], 1.0);
        assert_eq!(b.sum(), 2.0);
        assert!(IntegratorChain::new(1, 5).is_err() && IntegratorChain::new(0, 2).is_err());
    }

    #[test]
    fn cartesian_step_matches_the_closed_form_and_the_interior_points_split_equally() {
        let mut robot = CartesianRobot::diagonal(&[15.0, 15.0, 15.0]).unwrap();
        let x = [0.6, 0.15, 0.0, 0.2, -0.1, 0.05];
        let u = [30.0, -15.0, 4.5];
        let dt = 1e-3;
        let mut next = [0.0; 6];
        let mut interior = [0.0; 6 * 10];
        robot.step(&x, &u, dt, &mut next, &mut interior).unwrap();
        for i in 0..3 {
            let a = u[i] / 15.0;
            assert!((next[i] - (x[i] + x[3 + i] * dt + 0.5 * a * dt * dt)).abs() < 1e-16);
            assert!((next[3 + i] - (x[3 + i] + a * dt)).abs() < 1e-16);
            // Point 4 of 10 is at s = 5 dt / 11.
            let s = 5.0 * dt / 11.0;
            let q = interior[4 * 6 + i];
            assert!((q - (x[i] + x[3 + i] * s + 0.5 * a * s * s)).abs() < 1e-16);
        }
    }

    #[test]
    fn cartesian_step_with_a_full_mass_matrix_uses_its_inverse() {
        let mass = DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 3.0]);
        let mut robot = CartesianRobot::new(mass).unwrap();
        let mut next = [0.0; 4];
        // M^-1 (5, 5) = (2, 1): q'(1) = (2, 1).
        robot
            .step(&[0.0; 4], &[5.0, 5.0], 1.0, &mut next, &mut [])
            .unwrap();
        assert!((next[2] - 2.0).abs() < 1e-14 && (next[3] - 1.0).abs() < 1e-14);
        assert!((next[0] - 1.0).abs() < 1e-14 && (next[1] - 0.5).abs() < 1e-14);
    }

    #[test]
    fn invalid_mass_matrices_are_rejected() {
        assert!(CartesianRobot::diagonal(&[15.0, -1.0]).is_err());
        assert!(CartesianRobot::new(DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 0.0, 1.0])).is_err());
        assert!(CartesianRobot::diagonal(&[]).is_err());
    }

    /// A pendulum with viscous friction, `th'' = -sin th - 0.3 th' + u`.
    struct Pendulum;

    impl ControlAffineSystem for Pendulum {
        fn state_dim(&self) -> usize {
            2
        }
        fn input_dim(&self) -> usize {
            1
        }
        fn drift<D: Scalar>(&self, x: &[D], f: &mut [D]) {
            f[0] = x[1];
            f[1] = -x[0].sin() - x[1] * 0.3;
        }
        fn input_field<D: Scalar>(&self, _x: &[D], _k: usize, g: &mut [D]) {
            g[0] = D::from(0.0);
            g[1] = D::from(1.0);
        }
    }

    fn pendulum_step(substeps: usize, dt: f64, x: &[f64]) -> ([f64; 2], Vec<f64>) {
        let mut plant = ControlAffinePlant::new(Pendulum, 1, substeps).unwrap();
        let mut next = [0.0; 2];
        let mut interior = vec![0.0; 2 * 10];
        plant.step(x, &[0.4], dt, &mut next, &mut interior).unwrap();
        (next, interior)
    }

    #[test]
    fn rk4_matches_a_much_finer_reference_integration() {
        // A long interval makes the error measurable: 0.5 s, 11 segments.
        let x = [1.2, -0.5];
        let (reference, reference_interior) = pendulum_step(400, 0.5, &x);
        let (coarse, coarse_interior) = pendulum_step(1, 0.5, &x);
        let (finer, _) = pendulum_step(2, 0.5, &x);
        let error = |a: &[f64]| (a[0] - reference[0]).abs().max((a[1] - reference[1]).abs());
        let e1 = error(&coarse);
        let e2 = error(&finer);
        assert!(e1 < 1e-7, "one sub-step per segment: error {e1}");
        // Fourth order: halving the step divides the error by about 16.
        assert!(e1 / e2 > 12.0 && e1 / e2 < 20.0, "ratio {}", e1 / e2);
        let interior_error = coarse_interior
            .iter()
            .zip(&reference_interior)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(interior_error < 1e-7);
    }

    #[test]
    fn rk4_on_a_double_integrator_is_exact() {
        // The exact quadratic is a polynomial of degree 2: RK4 reproduces it.
        struct DoubleIntegrator;
        impl ControlAffineSystem for DoubleIntegrator {
            fn state_dim(&self) -> usize {
                2
            }
            fn input_dim(&self) -> usize {
                1
            }
            fn drift<D: Scalar>(&self, x: &[D], f: &mut [D]) {
                f[0] = x[1];
                f[1] = D::from(0.0);
            }
            fn input_field<D: Scalar>(&self, _x: &[D], _k: usize, g: &mut [D]) {
                g[0] = D::from(0.0);
                g[1] = D::from(1.0 / 15.0);
            }
        }
        let mut plant = ControlAffinePlant::new(DoubleIntegrator, 1, 1).unwrap();
        let mut robot = CartesianRobot::diagonal(&[15.0]).unwrap();
        let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
        let (mut ia, mut ib) = ([0.0; 20], [0.0; 20]);
        plant
            .step(&[0.3, 0.2], &[7.0], 0.01, &mut a, &mut ia)
            .unwrap();
        robot
            .step(&[0.3, 0.2], &[7.0], 0.01, &mut b, &mut ib)
            .unwrap();
        for (p, q) in a.iter().chain(&ia).zip(b.iter().chain(&ib)) {
            assert!((p - q).abs() < 1e-15);
        }
    }
}

#[cfg(test)]
mod damped_tests {
    use super::*;

    #[test]
    fn viscous_robot_under_constant_force_matches_the_closed_form() {
        // m v' = u - d v from rest: v(t) = u/d (1 - exp(-d t / m)),
        // q(t) = u/d (t - m/d (1 - exp(-d t / m))).
        let (m, d, u) = (15.0, 30.0, 45.0);
        let robot = DampedRobot::new(vec![m], vec![d], vec![0.0]).unwrap();
        let mut plant = ControlAffinePlant::new(robot, 1, 1).unwrap();
        let dt = 0.05;
        let mut next = [0.0; 2];
        let mut interior = [0.0; 20];
        plant
            .step(&[0.0, 0.0], &[u], dt, &mut next, &mut interior)
            .unwrap();
        let decay = (-d * dt / m).exp();
        let v = u / d * (1.0 - decay);
        let q = u / d * (dt - m / d * (1.0 - decay));
        // RK4 on e^(-lambda t): local error (lambda h)^5 / 120 relative, here
        // h = dt / 11, lambda h = 0.009, so about 1e-11 after 11 steps.
        assert!((next[1] - v).abs() < 5e-11, "{} vs {v}", next[1]);
        assert!((next[0] - q).abs() < 5e-11, "{} vs {q}", next[0]);
        // Ten times the steps: 1e5 times smaller error, down to rounding.
        let mut fine = ControlAffinePlant::new(plant.system().clone(), 1, 10).unwrap();
        fine.step(&[0.0, 0.0], &[u], dt, &mut next, &mut interior)
            .unwrap();
        assert!((next[1] - v).abs() < 1e-14 && (next[0] - q).abs() < 1e-14);
    }
}
