//! Constraints from generic functions `f`, `G`, `h`, with Lie derivatives by forward
//! automatic differentiation (`num-dual`).
//!
//! `L_v phi(x) = d/dt phi(x + t v(x)) |_{t=0}` is one dual-number evaluation of `phi`
//! with `x + eps v(x)`. Nesting it gives `L_f^j h` (order `j` nested duals) and
//! `L_gk L_f^(r-1) h` (SPEC 1, equation (8)). The nesting depth is a type, so the
//! orders up to [`MAX_AD_ORDER`] are instantiated at compile time and chosen at run
//! time; all buffers live on the stack (state dimension up to [`MAX_AD_STATE_DIM`]).
//!
//! The relative degree of each constraint is the smallest `r` with
//! `max_k |L_gk L_f^(r-1) h(x_probe)| > tolerance`, found once at construction.
//!
//! Constraints that move, `h(x, t)` (SPEC 11), take time as one more state: the
//! module [`super::time_varying`] extends the plant's state by `tau` with
//! `tau' = 1` in the drift and `0` in every input field, so that the Lie
//! derivatives carry the time derivatives (`L_f h = dh/dx f + dh/dtau`), and
//! evaluates the model at `(x, t)`.

use super::DEFAULT_RELATIVE_DEGREE_TOLERANCE;
use crate::constraint_model::ConstraintModel;
use crate::error::Error;
use crate::outputs::{check_gamma, check_vector, ConstraintOutputs};
pub use crate::scalar::Scalar;
use num_dual::Dual;
use std::marker::PhantomData;

/// Largest state dimension of the automatic-differentiation path (stack buffers).
pub const MAX_AD_STATE_DIM: usize = 32;

/// Largest relative degree the automatic-differentiation path searches.
pub const MAX_AD_ORDER: usize = 4;

/// A control-affine plant `x' = f(x) + G(x) u` (1), written once for any [`Scalar`].
pub trait ControlAffineSystem: Send + Sync {
    /// State dimension `n`.
    fn state_dim(&self) -> usize;
    /// Input dimension `m`.
    fn input_dim(&self) -> usize;
    /// Writes the drift `f(x)` into `f` (length `n`).
    fn drift<D: Scalar>(&self, x: &[D], f: &mut [D]);
    /// Writes the input field `g_k(x)`, column `k` of `G(x)`, into `g` (length `n`).
    fn input_field<D: Scalar>(&self, x: &[D], k: usize, g: &mut [D]);
}

/// The constraint functions `h_i(x) <= 0` (5), written once for any [`Scalar`].
pub trait ConstraintFunctions: Send + Sync {
    /// Number of constraints `l`.
    fn count(&self) -> usize;
    /// `h_i(x)`.
    fn constraint<D: Scalar>(&self, i: usize, x: &[D]) -> D;
}

/// The mechanical system `M q'' = u` with a constant mass matrix, state
/// `x = (q, q')`: `f(x) = (q', 0)`, `G = [0; M^-1]`. The paper's Cartesian robot
/// (SPEC 8) is `M = 15 kg I3`; with [`AutoDiffConstraints`] it carries nonlinear
/// constraints on the position.
#[derive(Clone, Debug)]
pub struct CartesianRobotSystem {
    dof: usize,
    /// `M^-1`, row-major.
    inverse_mass: Vec<f64>,
}

impl CartesianRobotSystem {
    /// `M q'' = u` for a symmetric positive definite `M`.
    ///
    /// # Errors
    /// [`Error::Empty`], [`Error::DimensionMismatch`] for a non-square `M` or one
    /// with more than `MAX_AD_STATE_DIM / 2` rows, [`Error::NonFinite`],
    /// [`Error::InvalidModel`] unless `M` is symmetric positive definite.
    pub fn new(mass: &nalgebra::DMatrix<f64>) -> Result<Self, Error> {
        let dof = mass.nrows();
        if dof == 0 {
            return Err(Error::Empty { what: "state" });
        }
        if mass.ncols() != dof {
            return Err(Error::DimensionMismatch {
                what: "mass matrix columns",
                expected: dof,
                got: mass.ncols(),
            });
        }
        if 2 * dof > MAX_AD_STATE_DIM {
            return Err(Error::DimensionMismatch {
                what: "state dimension (automatic differentiation bound)",
                expected: MAX_AD_STATE_DIM,
                got: 2 * dof,
            });
        }
        let inverse = super::mass_matrix::inverse_mass(mass)?;
        Ok(Self {
            dof,
            inverse_mass: inverse.transpose().as_slice().to_vec(),
        })
    }
}

impl ControlAffineSystem for CartesianRobotSystem {
    fn state_dim(&self) -> usize {
        2 * self.dof
    }

    fn input_dim(&self) -> usize {
        self.dof
    }

    fn drift<D: Scalar>(&self, x: &[D], f: &mut [D]) {
        let p = self.dof;
        f[..p].copy_from_slice(&x[p..2 * p]);
        f[p..].fill(D::from(0.0));
    }

    fn input_field<D: Scalar>(&self, _x: &[D], k: usize, g: &mut [D]) {
        let p = self.dof;
        g[..p].fill(D::from(0.0));
        for (j, gj) in g[p..].iter_mut().enumerate() {
            *gj = D::from(self.inverse_mass[j * p + k]);
        }
    }
}

/// How the relative degree is searched at construction.
#[derive(Clone, Copy, Debug)]
pub struct RelativeDegreeSearch {
    /// `a` counts as zero while `max_k |a_k| <= tolerance`.
    pub tolerance: f64,
    /// Largest order tried, at most [`MAX_AD_ORDER`].
    pub max_order: usize,
}

impl Default for RelativeDegreeSearch {
    /// `tolerance` = [`DEFAULT_RELATIVE_DEGREE_TOLERANCE`] (`1e-10`: a row
    /// `a = L_G L_f^(r-1) h` whose largest entry is at most `1e-10` at the probe
    /// state counts as zero) and `max_order` = [`MAX_AD_ORDER`] (4).
    fn default() -> Self {
        Self {
            tolerance: DEFAULT_RELATIVE_DEGREE_TOLERANCE,
            max_order: MAX_AD_ORDER,
        }
    }
}

/// Constraints whose outputs come from automatic differentiation. `Clone` when the
/// plant and the constraint functions are.
#[derive(Clone, Debug)]
pub struct AutoDiffConstraints<S, H> {
    system: S,
    functions: H,
    relative_degrees: Vec<usize>,
    gammas: Vec<f64>,
}

impl<S: ControlAffineSystem, H: ConstraintFunctions> AutoDiffConstraints<S, H> {
    /// Builds the set and finds each relative degree at `probe_state`.
    ///
    /// # Errors
    /// [`Error::Empty`], [`Error::DimensionMismatch`] (state dimension above
    /// [`MAX_AD_STATE_DIM`] included), [`Error::NonFinite`], [`Error::InvalidGamma`],
    /// [`Error::InvalidParameter`] for a bad search, [`Error::RelativeDegreeNotFound`].
    pub fn new(
        system: S,
        functions: H,
        gammas: &[f64],
        probe_state: &[f64],
        search: RelativeDegreeSearch,
    ) -> Result<Self, Error> {
        let n = system.state_dim();
        if n == 0 {
            return Err(Error::Empty { what: "state" });
        }
        if system.input_dim() == 0 {
            return Err(Error::Empty { what: "input" });
        }
        if n > MAX_AD_STATE_DIM {
            return Err(Error::DimensionMismatch {
                what: "state dimension (automatic differentiation bound)",
                expected: MAX_AD_STATE_DIM,
                got: n,
            });
        }
        if functions.count() == 0 {
            return Err(Error::Empty {
                what: "constraint set",
            });
        }
        if gammas.len() != functions.count() {
            return Err(Error::DimensionMismatch {
                what: "gammas",
                expected: functions.count(),
                got: gammas.len(),
            });
        }
        if !(search.tolerance >= 0.0 && search.tolerance.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "tolerance",
                value: search.tolerance,
                reason: "must be finite and >= 0",
            });
        }
        if search.max_order == 0 || search.max_order > MAX_AD_ORDER {
            return Err(Error::InvalidParameter {
                name: "max_order",
                value: search.max_order as f64,
                reason: "must be in 1..=MAX_AD_ORDER",
            });
        }
        check_vector("probe state", probe_state, n)?;
        for (constraint, &gamma) in gammas.iter().enumerate() {
            check_gamma(constraint, gamma)?;
        }
        let mut relative_degrees = Vec::with_capacity(gammas.len());
        for i in 0..functions.count() {
            let found = (1..=search.max_order).find(|&r| {
                (0..system.input_dim()).any(|k| {
                    input_lie_derivative(&system, &functions, i, r - 1, k, probe_state).abs()
                        > search.tolerance
                })
            });
            match found {
                Some(r) => relative_degrees.push(r),
                None => {
                    return Err(Error::RelativeDegreeNotFound {
                        constraint: i,
                        max_order: search.max_order,
                        tolerance: search.tolerance,
                    })
                }
            }
        }
        Ok(Self {
            system,
            functions,
            relative_degrees,
            gammas: gammas.to_vec(),
        })
    }

    /// `L_f^order h_i(x)`.
    pub fn lie_derivative(&self, i: usize, order: usize, x: &[f64]) -> f64 {
        lie_derivative(&self.system, &self.functions, i, order, x)
    }

    /// The plant.
    pub fn system(&self) -> &S {
        &self.system
    }

    /// The constraint functions.
    pub fn functions(&self) -> &H {
        &self.functions
    }

    /// The constraint functions, to change their parameters between samples
    /// (run-time data, SPEC 13). The relative degrees found at construction stay:
    /// a change must keep each constraint's structure (a sphere stays a sphere).
    pub fn functions_mut(&mut self) -> &mut H {
        &mut self.functions
    }
}

impl<S: ControlAffineSystem, H: ConstraintFunctions> ConstraintModel for AutoDiffConstraints<S, H> {
    type Data = ();

    fn state_dim(&self) -> usize {
        self.system.state_dim()
    }

    fn input_dim(&self) -> usize {
        self.system.input_dim()
    }

    fn relative_degrees(&self) -> &[usize] {
        &self.relative_degrees
    }

    fn gammas(&self) -> &[f64] {
        &self.gammas
    }

    fn new_data(&self) {}

    fn evaluate(&self, x: &[f64], _: &mut (), out: &mut ConstraintOutputs) -> Result<(), Error> {
        check_vector("state", x, self.system.state_dim())?;
        out.check_layout(&self.relative_degrees, self.system.input_dim())?;
        for (i, &r) in self.relative_degrees.iter().enumerate() {
            let (xi, a, b) = out.row_mut(i);
            for (j, xij) in xi.iter_mut().enumerate() {
                *xij = lie_derivative(&self.system, &self.functions, i, j, x);
            }
            for (k, ak) in a.iter_mut().enumerate() {
                *ak = input_lie_derivative(&self.system, &self.functions, i, r - 1, k, x);
            }
            *b = lie_derivative(&self.system, &self.functions, i, r, x);
        }
        out.validate()
    }
}

/// `L_f^order h_i` at nesting depth `order`, as a type.
trait Order {
    fn lie<D: Scalar, S: ControlAffineSystem, H: ConstraintFunctions>(
        system: &S,
        functions: &H,
        i: usize,
        x: &[D],
    ) -> D;
}

struct Zero;
struct Next<L>(PhantomData<L>);

impl Order for Zero {
    fn lie<D: Scalar, S: ControlAffineSystem, H: ConstraintFunctions>(
        _: &S,
        functions: &H,
        i: usize,
        x: &[D],
    ) -> D {
        functions.constraint(i, x)
    }
}

impl<L: Order> Order for Next<L> {
    fn lie<D: Scalar, S: ControlAffineSystem, H: ConstraintFunctions>(
        system: &S,
        functions: &H,
        i: usize,
        x: &[D],
    ) -> D {
        let n = x.len();
        let mut f = [D::from(0.0); MAX_AD_STATE_DIM];
        system.drift(x, &mut f[..n]);
        directional::<L, D, S, H>(system, functions, i, x, &f[..n])
    }
}

/// `d/dt L(x + t v)` at `t = 0` with one level of dual numbers.
fn directional<L: Order, D: Scalar, S: ControlAffineSystem, H: ConstraintFunctions>(
    system: &S,
    functions: &H,
    i: usize,
    x: &[D],
    v: &[D],
) -> D {
    let n = x.len();
    let mut seeded = [Dual::from_re(D::from(0.0)); MAX_AD_STATE_DIM];
    for j in 0..n {
        seeded[j] = Dual::new(x[j], v[j]);
    }
    L::lie::<Dual<D>, S, H>(system, functions, i, &seeded[..n]).eps
}

type Order1 = Next<Zero>;
type Order2 = Next<Order1>;
type Order3 = Next<Order2>;
type Order4 = Next<Order3>;

fn lie_derivative<S: ControlAffineSystem, H: ConstraintFunctions>(
    system: &S,
    functions: &H,
    i: usize,
    order: usize,
    x: &[f64],
) -> f64 {
    match order {
        0 => Zero::lie(system, functions, i, x),
        1 => Order1::lie(system, functions, i, x),
        2 => Order2::lie(system, functions, i, x),
        3 => Order3::lie(system, functions, i, x),
        4 => Order4::lie(system, functions, i, x),
        _ => f64::NAN,
    }
}

/// `L_gk L_f^order h_i(x)`.
fn input_lie_derivative<S: ControlAffineSystem, H: ConstraintFunctions>(
    system: &S,
    functions: &H,
    i: usize,
    order: usize,
    k: usize,
    x: &[f64],
) -> f64 {
    let n = x.len();
    let mut g = [0.0; MAX_AD_STATE_DIM];
    system.input_field(x, k, &mut g[..n]);
    let g = &g[..n];
    match order {
        0 => directional::<Zero, f64, S, H>(system, functions, i, x, g),
        1 => directional::<Order1, f64, S, H>(system, functions, i, x, g),
        2 => directional::<Order2, f64, S, H>(system, functions, i, x, g),
        3 => directional::<Order3, f64, S, H>(system, functions, i, x, g),
        _ => f64::NAN,
    }
}
