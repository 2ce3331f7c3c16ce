//! One variant after checking: its constraints with their `gamma` and its input
//! limits.

use super::constraints::Constraint;
use super::true_plant::TruePlantSpec;
use crate::error::SimError;
use crate::perception::PerceivedConstraint;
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

    /// True when the filter knows some constraint only from measurements
    /// (`perceived`, SPEC 13).
    pub fn perceives(&self) -> bool {
        self.constraints.iter().any(|c| {
            !c.shape.perceived_rows(false).is_empty() || !c.shape.perceived_rows(true).is_empty()
        })
    }

    /// The measurements the simulation gives the filter's model of this variant
    /// on a position plant (one row per constraint) before every sample: one per
    /// `perceived` constraint, its row that of the constraint. On any plant (a
    /// robot kind adds several rows): [`crate::Scenario::perceived`].
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for a measured robot kind (its rows need
    /// the arm); as [`Variant::perceived_on`].
    pub fn perceived(&self) -> Result<Vec<PerceivedConstraint>, SimError> {
        let robot_rows = |c: &Constraint| {
            c.shape.position().is_none() && !c.shape.perceived_rows(true).is_empty()
        };
        if self.constraints.iter().any(robot_rows) {
            return Err(SimError::InvalidParameter {
                name: "perceived robot constraint",
                value: f64::NAN,
                reason: "a robot kind may add several rows; use Scenario::perceived",
            });
        }
        let first_rows: Vec<usize> = (0..self.constraints.len()).collect();
        self.perceived_on(&first_rows, false)
    }

    /// The measurements the simulation gives the filter's model of this variant
    /// before every sample, when constraint `i`'s rows start at row
    /// `first_rows[i]` of that model: one per measured row
    /// ([`super::constraints::Shape::perceived_rows`], a plane read as a robot's
    /// when `on_robot`).
    ///
    /// # Errors
    /// [`SimError::DimensionMismatch`] for `first_rows` not one per constraint; as
    /// [`PerceivedConstraint::new`] and the noise's checks.
    pub fn perceived_on(
        &self,
        first_rows: &[usize],
        on_robot: bool,
    ) -> Result<Vec<PerceivedConstraint>, SimError> {
        if first_rows.len() != self.constraints.len() {
            return Err(SimError::DimensionMismatch {
                what: "first rows of a variant's constraints (one per constraint)",
                expected: self.constraints.len(),
                got: first_rows.len(),
            });
        }
        let mut perceived = Vec::new();
        for (c, &first) in self.constraints.iter().zip(first_rows) {
            for (row, spec, quantity) in c.shape.perceived_rows(on_robot) {
                perceived.push(PerceivedConstraint::new(
                    first + row,
                    quantity,
                    spec.noise()?,
                    spec.true_acceleration,
                )?);
            }
        }
        Ok(perceived)
    }
}
