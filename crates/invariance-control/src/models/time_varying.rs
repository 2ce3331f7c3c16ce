//! Time-varying constraints `h(x, t) <= 0` through automatic differentiation, with
//! time as one more state (SPEC 11).
//!
//! [`TimeExtendedSystem`] appends the time state `tau` to any
//! [`ControlAffineSystem`]: `tau' = 1` in the drift and `0` in every input field.
//! On the extended state `(x, tau)` a moving constraint `h(x, tau)` is
//! time-invariant, so the Lie derivatives of [`AutoDiffConstraints`] are its total
//! time derivatives: `L_f h = dh/dx f + dh/dtau`, and `b = L_f^r h` carries the
//! `r`-th time derivative of the motion. [`TimeVaryingConstraints`] is the
//! constraint model of the plant itself (state dimension `n`), evaluated at
//! `(x, t)` by [`ConstraintModel::evaluate_at`].
//!
//! The constraint functions see the extended state: `x[..n]` is the plant state and
//! `x[n]` is `tau`. A motion `m` of the time state is written `motion.at(x[n])`
//! ([`crate::PiecewisePolynomial::at`]).
//!
//! ```
//! use invariance_control::{
//!     ConstraintFunctions, ConstraintModel, CartesianRobotSystem, PiecewisePolynomial,
//!     RelativeDegreeSearch, Scalar, TimeVaryingConstraints,
//! };
//! use nalgebra::DMatrix;
//!
//! // Stay outside a disc of radius 0.1 whose centre moves along x1 at 0.2 m/s
//! // from (0.5, 0.3): h = 0.1^2 - |q - c(tau)|^2, c(tau) = (0.5 + 0.2 tau, 0.3).
//! struct MovingDisc(PiecewisePolynomial);
//! impl ConstraintFunctions for MovingDisc {
//!     fn count(&self) -> usize {
//!         1
//!     }
//!     fn constraint<D: Scalar>(&self, _i: usize, x: &[D]) -> D {
//!         let tau = x[4];
//!         let dx = x[0] - self.0.at(tau) - 0.5;
//!         let dy = x[1] - 0.3;
//!         -(dx * dx + dy * dy) + 0.01
//!     }
//! }
//! let constant_speed = PiecewisePolynomial::new(vec![0.0, 10.0], &[vec![0.0, 0.2]])?;
//! let plant = CartesianRobotSystem::new(&DMatrix::from_diagonal_element(2, 2, 15.0))?;
//! let model = TimeVaryingConstraints::new(
//!     plant, MovingDisc(constant_speed), &[-18.0], &[0.2, 0.3, 0.0, 0.0], 0.0,
//!     RelativeDegreeSearch::default(),
//! )?;
//! assert_eq!(model.state_dim(), 4);
//! let mut outputs = model.outputs()?;
//! // At t = 1 the centre is at (0.7, 0.3); at rest 0.2 m to its left:
//! // y = 0.01 - 0.04, y' = 2 (q - c) c' = 2 (-0.2)(0.2), b = -2 c'^2.
//! model.evaluate_at(1.0, &[0.5, 0.3, 0.0, 0.0], &mut (), &mut outputs)?;
//! assert!((outputs.xi(0)[0] + 0.03).abs() < 1e-15);
//! assert!((outputs.xi(0)[1] + 0.08).abs() < 1e-15);
//! assert!((outputs.b(0) + 0.08).abs() < 1e-15);
//! # Ok::<(), invariance_control::Error>(())
//! ```

use super::autodiff::{
    AutoDiffConstraints, ConstraintFunctions, ControlAffineSystem, RelativeDegreeSearch, Scalar,
    MAX_AD_STATE_DIM,
};
use crate::constraint_model::{check_time, time_required, ConstraintModel};
use crate::error::Error;
use crate::outputs::{check_vector, ConstraintOutputs};

/// The plant `x' = f(x) + G(x) u` with the time state `tau` appended:
/// `(x, tau)' = (f(x), 1) + (G(x), 0) u` (SPEC 11). Its state dimension is `n + 1`.
#[derive(Clone, Debug)]
pub struct TimeExtendedSystem<S> {
    system: S,
}

impl<S: ControlAffineSystem> TimeExtendedSystem<S> {
    /// `system` with time as its last state.
    pub fn new(system: S) -> Self {
        Self { system }
    }

    /// The plant without the time state.
    pub fn plant(&self) -> &S {
        &self.system
    }
}

impl<S: ControlAffineSystem> ControlAffineSystem for TimeExtendedSystem<S> {
    fn state_dim(&self) -> usize {
        self.system.state_dim() + 1
    }

    fn input_dim(&self) -> usize {
        self.system.input_dim()
    }

    fn drift<D: Scalar>(&self, x: &[D], f: &mut [D]) {
        let n = self.system.state_dim();
        self.system.drift(&x[..n], &mut f[..n]);
        f[n] = D::from(1.0);
    }

    fn input_field<D: Scalar>(&self, x: &[D], k: usize, g: &mut [D]) {
        let n = self.system.state_dim();
        self.system.input_field(&x[..n], k, &mut g[..n]);
        g[n] = D::from(0.0);
    }
}

/// Time-varying constraints `h_i(x, t) <= 0` on a plant, by automatic
/// differentiation on the time-extended state (SPEC 11): the constraint model of
/// the plant (state dimension `n`) whose [`ConstraintModel::evaluate_at`] fills
/// the outputs at `(x, t)`, total time derivatives included;
/// [`ConstraintModel::evaluate`] is the time `0`. The functions `H` are written on
/// the extended state (`x[n]` is time). `Clone` when the plant and the functions
/// are.
#[derive(Clone, Debug)]
pub struct TimeVaryingConstraints<S, H> {
    extended: AutoDiffConstraints<TimeExtendedSystem<S>, H>,
    state_dim: usize,
}

impl<S: ControlAffineSystem, H: ConstraintFunctions> TimeVaryingConstraints<S, H> {
    /// Builds the set and finds each relative degree at the plant state
    /// `probe_state` and the time `probe_time`.
    ///
    /// # Errors
    /// As [`AutoDiffConstraints::new`] on the extended state (so the plant's state
    /// dimension is at most `MAX_AD_STATE_DIM - 1`), [`Error::DimensionMismatch`]
    /// and [`Error::NonFinite`] for the probe state, [`Error::NonFinite`] for a
    /// non-finite probe time.
    pub fn new(
        system: S,
        functions: H,
        gammas: &[f64],
        probe_state: &[f64],
        probe_time: f64,
        search: RelativeDegreeSearch,
    ) -> Result<Self, Error> {
        let n = system.state_dim();
        if n + 1 > MAX_AD_STATE_DIM {
            return Err(Error::DimensionMismatch {
                what: "state dimension with the time state (automatic differentiation bound)",
                expected: MAX_AD_STATE_DIM - 1,
                got: n,
            });
        }
        check_vector("probe state", probe_state, n)?;
        check_vector("probe time", &[probe_time], 1)?;
        let mut probe = [0.0; MAX_AD_STATE_DIM];
        probe[..n].copy_from_slice(probe_state);
        probe[n] = probe_time;
        let extended = AutoDiffConstraints::new(
            TimeExtendedSystem::new(system),
            functions,
            gammas,
            &probe[..=n],
            search,
        )?;
        Ok(Self {
            extended,
            state_dim: n,
        })
    }

    /// The model on the extended state `(x, tau)`.
    pub fn extended(&self) -> &AutoDiffConstraints<TimeExtendedSystem<S>, H> {
        &self.extended
    }

    /// The constraint functions, to change their parameters between samples
    /// ([`AutoDiffConstraints::functions_mut`]).
    pub fn functions_mut(&mut self) -> &mut H {
        self.extended.functions_mut()
    }

    /// `d^order/dt^order h_i` along the drift at `(x, t)`: `L_f^order h_i` on the
    /// extended state, NaN for a state of the wrong length, a non-finite entry or an
    /// order above [`super::autodiff::MAX_AD_ORDER`].
    pub fn lie_derivative(&self, i: usize, order: usize, t: f64, x: &[f64]) -> f64 {
        let n = self.state_dim;
        if x.len() != n || !t.is_finite() || x.iter().any(|v| !v.is_finite()) {
            return f64::NAN;
        }
        let mut extended = [0.0; MAX_AD_STATE_DIM];
        extended[..n].copy_from_slice(x);
        extended[n] = t;
        self.extended.lie_derivative(i, order, &extended[..=n])
    }
}

impl<S: ControlAffineSystem, H: ConstraintFunctions> ConstraintModel
    for TimeVaryingConstraints<S, H>
{
    type Data = ();

    fn state_dim(&self) -> usize {
        self.state_dim
    }

    fn input_dim(&self) -> usize {
        self.extended.input_dim()
    }

    fn relative_degrees(&self) -> &[usize] {
        self.extended.relative_degrees()
    }

    fn gammas(&self) -> &[f64] {
        self.extended.gammas()
    }

    fn new_data(&self) {}

    fn is_time_varying(&self) -> bool {
        true
    }

    fn evaluate(&self, _: &[f64], _: &mut (), _: &mut ConstraintOutputs) -> Result<(), Error> {
        Err(time_required())
    }

    fn evaluate_at(
        &self,
        t: f64,
        x: &[f64],
        _: &mut (),
        out: &mut ConstraintOutputs,
    ) -> Result<(), Error> {
        let n = self.state_dim;
        check_vector("state", x, n)?;
        check_time(t)?;
        let mut extended = [0.0; MAX_AD_STATE_DIM];
        extended[..n].copy_from_slice(x);
        extended[n] = t;
        self.extended.evaluate(&extended[..=n], &mut (), out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::autodiff::CartesianRobotSystem;
    use nalgebra::DMatrix;

    struct Wall;
    impl ConstraintFunctions for Wall {
        fn count(&self) -> usize {
            1
        }
        fn constraint<D: Scalar>(&self, _i: usize, x: &[D]) -> D {
            x[0] - 0.7 + x[2] * 0.1
        }
    }

    fn wall() -> TimeVaryingConstraints<CartesianRobotSystem, Wall> {
        let plant = CartesianRobotSystem::new(&DMatrix::from_element(1, 1, 15.0)).unwrap();
        TimeVaryingConstraints::new(
            plant,
            Wall,
            &[-18.0],
            &[0.5, 0.0],
            0.0,
            RelativeDegreeSearch::default(),
        )
        .unwrap()
    }

    #[test]
    fn the_time_state_has_derivative_one_and_no_input() {
        let plant = CartesianRobotSystem::new(&DMatrix::from_element(1, 1, 15.0)).unwrap();
        let extended = TimeExtendedSystem::new(plant);
        assert_eq!(extended.state_dim(), 3);
        assert_eq!(extended.input_dim(), 1);
        let mut f = [0.0; 3];
        extended.drift(&[0.1, 0.4, 2.0], &mut f);
        assert_eq!(f, [0.4, 0.0, 1.0]);
        let mut g = [9.0_f64; 3];
        extended.input_field(&[0.1, 0.4, 2.0], 0, &mut g);
        assert_eq!([g[0], g[2]], [0.0, 0.0]);
        assert!((g[1] - 1.0 / 15.0).abs() < 1e-16);
    }

    #[test]
    fn outputs_at_a_time_carry_the_time_derivative() {
        let model = wall();
        assert_eq!(model.state_dim(), 2);
        assert_eq!(model.relative_degrees(), &[2]);
        let mut out = model.outputs().unwrap();
        model
            .evaluate_at(2.0, &[0.5, 0.3], &mut (), &mut out)
            .unwrap();
        // y = 0.5 - 0.7 + 0.2, y' = 0.3 + 0.1, b = 0.
        assert!((out.xi(0)[0] - 0.0).abs() < 1e-15);
        assert!((out.xi(0)[1] - 0.4).abs() < 1e-15);
        assert_eq!(out.b(0), 0.0);
        model
            .evaluate_at(0.0, &[0.5, 0.3], &mut (), &mut out)
            .unwrap();
        assert!((out.xi(0)[0] + 0.2).abs() < 1e-15);
        assert_eq!(
            model.evaluate(&[0.5, 0.3], &mut (), &mut out),
            Err(Error::TimeRequired)
        );
        assert!((model.lie_derivative(0, 1, 2.0, &[0.5, 0.3]) - 0.4).abs() < 1e-15);
        assert!(model.lie_derivative(0, 1, f64::NAN, &[0.5, 0.3]).is_nan());
        assert!(model.lie_derivative(0, 1, 0.0, &[0.5]).is_nan());
    }

    #[test]
    fn bad_input_is_rejected() {
        let model = wall();
        let mut out = model.outputs().unwrap();
        for t in [f64::NAN, f64::INFINITY] {
            assert!(matches!(
                model.evaluate_at(t, &[0.5, 0.3], &mut (), &mut out),
                Err(Error::NonFinite { what: "time", .. })
            ));
        }
        assert!(matches!(
            model.evaluate_at(0.0, &[0.5], &mut (), &mut out),
            Err(Error::DimensionMismatch { what: "state", .. })
        ));
        assert!(matches!(
            model.evaluate_at(0.0, &[0.5, f64::NAN], &mut (), &mut out),
            Err(Error::NonFinite { what: "state", .. })
        ));
        let plant = || CartesianRobotSystem::new(&DMatrix::from_element(1, 1, 15.0)).unwrap();
        let search = RelativeDegreeSearch::default;
        assert!(matches!(
            TimeVaryingConstraints::new(plant(), Wall, &[-18.0], &[0.5], 0.0, search()),
            Err(Error::DimensionMismatch { .. })
        ));
        assert!(matches!(
            TimeVaryingConstraints::new(plant(), Wall, &[-18.0], &[0.5, 0.0], f64::NAN, search()),
            Err(Error::NonFinite {
                what: "probe time",
                ..
            })
        ));
        assert!(matches!(
            TimeVaryingConstraints::new(plant(), Wall, &[18.0], &[0.5, 0.0], 0.0, search()),
            Err(Error::InvalidGamma { .. })
        ));
        let too_big =
            CartesianRobotSystem::new(&DMatrix::from_diagonal_element(16, 16, 1.0)).unwrap();
        assert!(matches!(
            TimeVaryingConstraints::new(too_big, Wall, &[-18.0], &[0.0; 32], 0.0, search()),
            Err(Error::DimensionMismatch { .. })
        ));
    }
}
