//! The scalar type of automatic differentiation: what the user's plant and
//! constraint functions compute with ([`crate::models::autodiff`]), and what a
//! motion of time evaluates on ([`crate::PiecewisePolynomial::at`]). A leaf module,
//! so that the models and the motions depend on it and not on each other.

use num_dual::DualNum;

/// A real number or a (nested) dual number: what the user's functions compute with.
///
/// It has the arithmetic of [`num_dual::DualNum`] (re-exported as
/// [`crate::num_dual`]): `+ - * /` between two `Scalar`s and with an `f64` on the
/// right (`x * 2.0`, `x - 0.2`), negation, and the elementary functions as methods
/// (`x.sin()`, `x.sqrt()`, `x.powi(3)`, `x.exp()`, ...). An `f64` on the left does
/// not compile (`2.0 * x`, `0.2 - x`): write `x * 2.0` and `-x + 0.2`, or lift the
/// constant with `D::from(0.2)`.
///
/// ```
/// use invariance_control::{
///     AutoDiffConstraints, ConstraintFunctions, ConstraintModel, CartesianRobotSystem,
///     RelativeDegreeSearch, Scalar,
/// };
/// use nalgebra::DMatrix;
///
/// // Stay inside the disc (q1 - 0.6)^2 + (q2 - 0.3)^2 <= 0.15^2 with M q'' = u.
/// struct Disc;
/// impl ConstraintFunctions for Disc {
///     fn count(&self) -> usize {
///         1
///     }
///     fn constraint<D: Scalar>(&self, _i: usize, x: &[D]) -> D {
///         let dx = x[0] - 0.6;
///         let dy = x[1] - 0.3;
///         dx * dx + dy * dy - D::from(0.15 * 0.15)
///     }
/// }
///
/// let plant = CartesianRobotSystem::new(&DMatrix::from_diagonal_element(2, 2, 15.0))?;
/// // The probe state must not be the centre, where the gradient of h vanishes.
/// let probe = [0.7, 0.3, 0.0, 0.0];
/// let model = AutoDiffConstraints::new(plant, Disc, &[-18.0], &probe,
///     RelativeDegreeSearch::default())?;
/// assert_eq!(model.relative_degrees(), &[2]);
/// let mut outputs = model.outputs()?;
/// model.evaluate(&[0.7, 0.3, 1.0, 0.0], &mut (), &mut outputs)?;
/// // y = 0.1^2 - 0.0225, y' = 2 (0.1)(1.0), a = 2 (0.1, 0) / 15, b = 2 |q'|^2.
/// assert!((outputs.xi(0)[0] - (0.01 - 0.0225)).abs() < 1e-15);
/// assert!((outputs.xi(0)[1] - 0.2).abs() < 1e-15);
/// assert!((outputs.a(0)[0] - 0.2 / 15.0).abs() < 1e-15);
/// assert!((outputs.b(0) - 2.0).abs() < 1e-15);
/// # Ok::<(), invariance_control::Error>(())
/// ```
pub trait Scalar: DualNum<Primitive = f64> + Copy {}
impl<T: DualNum<Primitive = f64> + Copy> Scalar for T {}
