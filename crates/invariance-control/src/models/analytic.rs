//! Constraints whose output state, pseudo-input row and drift term the user computes
//! by hand: the fastest path.

use crate::constraint_model::ConstraintModel;
use crate::error::Error;
use crate::outputs::{check_gamma, check_vector, ConstraintOutputs};
use crate::polynomial::MAX_RELATIVE_DEGREE;

/// `f(x, xi, a) -> b`: writes `xi = (y, ..., y^(r-1))` and `a^T = L_G L_f^(r-1) h`
/// at state `x`, returns `b = L_f^r h`. Must not allocate if the loop is to stay
/// allocation-free.
pub type OutputFn = Box<dyn Fn(&[f64], &mut [f64], &mut [f64]) -> f64 + Send + Sync>;

/// A constraint set given by hand-derived functions, one per constraint.
pub struct AnalyticConstraints {
    state_dim: usize,
    input_dim: usize,
    relative_degrees: Vec<usize>,
    gammas: Vec<f64>,
    functions: Vec<OutputFn>,
}

impl std::fmt::Debug for AnalyticConstraints {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AnalyticConstraints")
            .field("state_dim", &self.state_dim)
            .field("input_dim", &self.input_dim)
            .field("relative_degrees", &self.relative_degrees)
            .field("gammas", &self.gammas)
            .finish_non_exhaustive()
    }
}

impl AnalyticConstraints {
    /// An empty set for a plant with `state_dim` states and `input_dim` inputs.
    ///
    /// # Errors
    /// [`Error::Empty`] if either dimension is zero.
    pub fn new(state_dim: usize, input_dim: usize) -> Result<Self, Error> {
        if state_dim == 0 {
            return Err(Error::Empty { what: "state" });
        }
        if input_dim == 0 {
            return Err(Error::Empty { what: "input" });
        }
        Ok(Self {
            state_dim,
            input_dim,
            relative_degrees: Vec::new(),
            gammas: Vec::new(),
            functions: Vec::new(),
        })
    }

    /// Adds a constraint of relative degree `r` with parameter `gamma`.
    ///
    /// # Errors
    /// [`Error::InvalidRelativeDegree`], [`Error::InvalidGamma`].
    pub fn with_constraint(
        mut self,
        relative_degree: usize,
        gamma: f64,
        output: impl Fn(&[f64], &mut [f64], &mut [f64]) -> f64 + Send + Sync + 'static,
    ) -> Result<Self, Error> {
        let constraint = self.functions.len();
        if relative_degree == 0 || relative_degree > MAX_RELATIVE_DEGREE {
            return Err(Error::InvalidRelativeDegree {
                constraint,
                relative_degree,
                max: MAX_RELATIVE_DEGREE,
            });
        }
        check_gamma(constraint, gamma)?;
        self.relative_degrees.push(relative_degree);
        self.gammas.push(gamma);
        self.functions.push(Box::new(output));
        Ok(self)
    }
}

impl ConstraintModel for AnalyticConstraints {
    type Data = ();

    fn state_dim(&self) -> usize {
        self.state_dim
    }

    fn input_dim(&self) -> usize {
        self.input_dim
    }

    fn relative_degrees(&self) -> &[usize] {
        &self.relative_degrees
    }

    fn gammas(&self) -> &[f64] {
        &self.gammas
    }

    fn new_data(&self) {}

    fn evaluate(&self, x: &[f64], _: &mut (), out: &mut ConstraintOutputs) -> Result<(), Error> {
        check_vector("state", x, self.state_dim)?;
        out.check_layout(&self.relative_degrees, self.input_dim)?;
        for (i, function) in self.functions.iter().enumerate() {
            let (xi, a, b) = out.row_mut(i);
            *b = function(x, xi, a);
        }
        out.validate()
    }
}
