//! Nominal controllers: the command `u_no` the invariance filter passes through
//! while no constraint is threatened.
//!
//! * [`Impedance`]: the impedance law (45),
//!   `u_no = f_ext + D_p (y_des' - y_out') + K_p (y_des - y_out)`;
//! * [`Pd`]: a PD law on the position error with damping on the velocity,
//!   `u_no = K_p (y_des - y_out) - K_d y_out'`.
//!
//! * [`StateFeedback`]: a state feedback for chains of integrators,
//!   `u_no = -k_0 (q - y_des) - k_1 q' - ... - k_(r-1) q^(r-1)`.
//!
//! The first two read the mechanical state `x = (q, q')` with `y_out = q` (44);
//! their gains are diagonal, as in Table I.

use crate::error::SimError;
use crate::reference::PiecewiseLinear;

fn check_gains(what: &'static str, gains: &[f64], axes: usize) -> Result<(), SimError> {
    if gains.len() != axes {
        return Err(SimError::DimensionMismatch {
            what,
            expected: axes,
            got: gains.len(),
        });
    }
    match gains.iter().find(|g| !g.is_finite()) {
        Some(&value) => Err(SimError::InvalidParameter {
            name: what,
            value,
            reason: "must be finite",
        }),
        None => Ok(()),
    }
}

/// A nominal controller.
pub trait NominalController: Send {
    /// Number of axes `p`: the length of `u`, of the reference and of `q`.
    fn dim(&self) -> usize;
    /// The state dimension it reads: `2 p` for the mechanical state `(q, q')`.
    fn state_dim(&self) -> usize {
        2 * self.dim()
    }
    /// Writes `u_no` at time `t` for state `x = (q, q')` and reference position and
    /// velocity into `u`.
    fn command(&mut self, t: f64, x: &[f64], position: &[f64], velocity: &[f64], u: &mut [f64]);
}

/// The external force `f_ext(t)` of the impedance law.
#[derive(Clone, Debug)]
pub enum ExternalForce {
    /// `f_ext = 0`, the paper's case.
    Zero,
    /// A constant force.
    Constant(Vec<f64>),
    /// Linear interpolation between way points, held outside them.
    PiecewiseLinear(PiecewiseLinear),
}

impl ExternalForce {
    /// The number of force components, `None` for [`ExternalForce::Zero`].
    pub fn dim(&self) -> Option<usize> {
        match self {
            ExternalForce::Zero => None,
            ExternalForce::Constant(f) => Some(f.len()),
            ExternalForce::PiecewiseLinear(profile) => Some(profile.dim()),
        }
    }

    /// Adds `f_ext(t)` to `u`.
    fn add(&self, t: f64, u: &mut [f64]) {
        match self {
            ExternalForce::Zero => {}
            ExternalForce::Constant(f) => {
                for (ui, fi) in u.iter_mut().zip(f) {
                    *ui += fi;
                }
            }
            ExternalForce::PiecewiseLinear(profile) => {
                for (i, ui) in u.iter_mut().enumerate() {
                    *ui += profile.component(t, i);
                }
            }
        }
    }
}

/// The impedance law (45) with diagonal stiffness `K_p` and damping `D_p`.
#[derive(Clone, Debug)]
pub struct Impedance {
    stiffness: Vec<f64>,
    damping: Vec<f64>,
    external_force: ExternalForce,
}

impl Impedance {
    /// The law with `K_p = diag(stiffness)`, `D_p = diag(damping)` and `f_ext`;
    /// the length of `stiffness` is the number of axes.
    ///
    /// # Errors
    /// [`SimError::DimensionMismatch`] for gains or forces of another length,
    /// [`SimError::InvalidParameter`] for non-finite gains.
    pub fn new(
        stiffness: Vec<f64>,
        damping: Vec<f64>,
        external_force: ExternalForce,
    ) -> Result<Self, SimError> {
        let axes = stiffness.len();
        check_gains("stiffness", &stiffness, axes)?;
        check_gains("damping", &damping, axes)?;
        if let Some(got) = external_force.dim().filter(|&d| d != axes) {
            return Err(SimError::DimensionMismatch {
                what: "external force",
                expected: axes,
                got,
            });
        }
        Ok(Self {
            stiffness,
            damping,
            external_force,
        })
    }
}

impl NominalController for Impedance {
    fn dim(&self) -> usize {
        self.stiffness.len()
    }

    fn command(&mut self, t: f64, x: &[f64], position: &[f64], velocity: &[f64], u: &mut [f64]) {
        let p = u.len();
        for i in 0..p {
            u[i] = self.damping[i] * (velocity[i] - x[p + i])
                + self.stiffness[i] * (position[i] - x[i]);
        }
        self.external_force.add(t, u);
    }
}

/// `u_no = K_p (y_des - q) - K_d q'` with diagonal gains.
#[derive(Clone, Debug)]
pub struct Pd {
    proportional: Vec<f64>,
    derivative: Vec<f64>,
}

impl Pd {
    /// The law with `K_p = diag(proportional)`, `K_d = diag(derivative)`.
    ///
    /// # Errors
    /// [`SimError::DimensionMismatch`] for gains of different lengths,
    /// [`SimError::InvalidParameter`] for non-finite gains.
    pub fn new(proportional: Vec<f64>, derivative: Vec<f64>) -> Result<Self, SimError> {
        check_gains("proportional gains", &proportional, proportional.len())?;
        check_gains("derivative gains", &derivative, proportional.len())?;
        Ok(Self {
            proportional,
            derivative,
        })
    }
}

impl NominalController for Pd {
    fn dim(&self) -> usize {
        self.proportional.len()
    }

    fn command(&mut self, _t: f64, x: &[f64], position: &[f64], _velocity: &[f64], u: &mut [f64]) {
        let p = u.len();
        for i in 0..p {
            u[i] = self.proportional[i] * (position[i] - x[i]) - self.derivative[i] * x[p + i];
        }
    }
}

/// `u_j = -k_0 (q_j - y_des_j) - sum_(i >= 1) k_i q_j^(i)` on the state
/// `(q, q', ..., q^(r-1))` of chains of integrators, the same gains on every axis.
/// The gains of `(s + a)^r` place every pole of `q^(r) = u` at `-a`.
#[derive(Clone, Debug)]
pub struct StateFeedback {
    axes: usize,
    gains: Vec<f64>,
}

impl StateFeedback {
    /// The feedback with gains `k_0 .. k_(r-1)` on `axes` axes.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for no axis, no gain or a non-finite gain.
    pub fn new(axes: usize, gains: Vec<f64>) -> Result<Self, SimError> {
        if axes == 0 || gains.is_empty() {
            return Err(SimError::InvalidParameter {
                name: "state feedback gains",
                value: gains.len() as f64,
                reason: "need at least one axis and one gain",
            });
        }
        check_gains("state feedback gains", &gains, gains.len())?;
        Ok(Self { axes, gains })
    }
}

impl NominalController for StateFeedback {
    fn dim(&self) -> usize {
        self.axes
    }

    fn state_dim(&self) -> usize {
        self.axes * self.gains.len()
    }

    fn command(&mut self, _t: f64, x: &[f64], position: &[f64], _velocity: &[f64], u: &mut [f64]) {
        let p = self.axes;
        for (j, uj) in u.iter_mut().enumerate().take(p) {
            let mut v = -self.gains[0] * (x[j] - position[j]);
            for (i, k) in self.gains.iter().enumerate().skip(1) {
                v -= k * x[i * p + j];
            }
            *uj = v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn state_feedback_is_the_written_sum() {
        // r = 3: u = -27 (q - 2) - 27 q' - 9 q''.
        let mut law = StateFeedback::new(1, vec![27.0, 27.0, 9.0]).unwrap();
        assert_eq!(law.state_dim(), 3);
        let mut u = [0.0];
        law.command(0.0, &[0.5, 0.1, -0.2], &[2.0], &[0.0], &mut u);
        assert!((u[0] - (-27.0 * (0.5 - 2.0) - 27.0 * 0.1 - 9.0 * -0.2)).abs() < 1e-12);
        assert!(StateFeedback::new(1, vec![]).is_err());
        assert!(StateFeedback::new(1, vec![f64::NAN]).is_err());
    }

    #[test]
    fn impedance_law_is_equation_45() {
        let mut law = Impedance::new(
            vec![600.0, 600.0],
            vec![80.0, 80.0],
            ExternalForce::Constant(vec![1.0, -2.0]),
        )
        .unwrap();
        let mut u = [0.0; 2];
        law.command(
            0.0,
            &[0.5, 0.2, 0.1, -0.1],
            &[0.6, 0.25],
            &[0.0, 0.3],
            &mut u,
        );
        assert!((u[0] - (1.0 + 80.0 * -0.1 + 600.0 * 0.1)).abs() < 1e-12);
        assert!((u[1] - (-2.0 + 80.0 * 0.4 + 600.0 * 0.05)).abs() < 1e-12);
    }

    #[test]
    fn piecewise_linear_force_is_interpolated() {
        let profile = PiecewiseLinear::new(vec![0.0, 2.0], vec![vec![0.0], vec![10.0]]).unwrap();
        let mut law = Impedance::new(
            vec![0.0],
            vec![0.0],
            ExternalForce::PiecewiseLinear(profile),
        )
        .unwrap();
        let mut u = [0.0];
        law.command(0.5, &[0.0, 0.0], &[0.0], &[0.0], &mut u);
        assert!((u[0] - 2.5).abs() < 1e-14);
    }

    #[test]
    fn pd_law_damps_the_velocity_not_the_error_rate() {
        let mut law = Pd::new(vec![100.0], vec![20.0]).unwrap();
        let mut u = [0.0];
        law.command(0.0, &[0.1, 0.5], &[0.3], &[7.0], &mut u);
        assert!((u[0] - (100.0 * 0.2 - 20.0 * 0.5)).abs() < 1e-12);
    }

    #[test]
    fn gains_and_forces_of_the_wrong_length_are_rejected() {
        assert!(Impedance::new(vec![1.0; 3], vec![1.0; 2], ExternalForce::Zero).is_err());
        assert!(Impedance::new(
            vec![1.0; 2],
            vec![1.0; 2],
            ExternalForce::Constant(vec![0.0])
        )
        .is_err());
        assert!(Pd::new(vec![1.0; 2], vec![f64::NAN; 2]).is_err());
        assert_eq!(Pd::new(vec![1.0; 2], vec![1.0; 2]).unwrap().dim(), 2);
    }
}
