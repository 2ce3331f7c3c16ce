//! One variant after checking: its constraints with their `gamma` and its input
//! limits.

use super::constraints::Constraint;
use super::true_plant::TruePlantSpec;
use invariance_control::{InputLimits, LinearConstraint, PiecewisePolynomial};

/// One variant after checking: its name and all its constraints.
#[derive(Clone, Debug)]
pub struct Variant {
    /// Name.
    pub name: String,
    /// Shared and own constraints, in file order (shared first): the order of
    /// `h1, h2, ...` in every report.
    pub constraints: Vec<Constraint>,
    /// The planes among them, for the figures and the exact linear model.
    pub planes: Vec<LinearConstraint>,
    /// Its input limits (its own, else the file's), if any (SPEC 10).
    pub input_limits: Option<InputLimits>,
    /// Its true plant (its own, else the file's) where it differs from the
    /// filter's model (SPEC 14).
    pub true_plant: Option<TruePlantSpec>,
}

impl Variant {
    /// True when every constraint is a plane.
    pub fn is_linear(&self) -> bool {
        self.planes.len() == self.constraints.len()
    }

    /// The motion of every constraint's offset (SPEC 11), in order; `None` for
    /// those that do not move.
    pub fn motions(&self) -> Vec<Option<PiecewisePolynomial>> {
        self.constraints.iter().map(Constraint::motion).collect()
    }

    /// True when some constraint moves (a plane's offset or normal, a sphere's
    /// centre).
    pub fn moves(&self) -> bool {
        self.constraints.iter().any(|c| c.shape.moves())
    }
}
