//! Robot kinds: constraints that are rows of the library's `RobotConstraints` on a
//! serial arm (plant kind `robot`), checked against the arm's URDF model.

use super::super::check::Check;
use super::super::perceived::PerceivedSpec;
use crate::arm::ArmDynamics;
use crate::error::{ScenarioError, SimError};
use crate::perception::PerceivedQuantity;
use invariance_control::RobotConstraints;
use invariance_robot::{FrameId, Model};
use std::sync::Arc;

/// A robot arm's constraint set as the kinds build it, row by row.
pub type ArmConstraints = RobotConstraints<ArmDynamics>;

/// What a robot kind provides.
pub trait RobotKind {
    /// Checks the fields against `arm`; `at` is the table's path.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the field.
    fn check(&self, arm: &Arm<'_>, at: &str, check: &Check<'_>) -> Result<(), ScenarioError>;
    /// `set` with the kind's rows added, each with `gamma`.
    ///
    /// # Errors
    /// The library's checks of each row, unknown links.
    fn add_rows(
        &self,
        set: ArmConstraints,
        arm: &Arm<'_>,
        gamma: f64,
    ) -> Result<ArmConstraints, SimError>;
    /// The kind's rows the filter knows only from measurements (SPEC 13), each
    /// with its `perceived` field and the true quantity measured; the row is
    /// counted from the kind's first row, in the order of
    /// [`RobotKind::add_rows`]. None by default.
    fn perceived(&self) -> Vec<(usize, PerceivedSpec, PerceivedQuantity)> {
        Vec::new()
    }
}

/// The arm a robot kind constrains: its URDF model and its tool frame.
#[derive(Clone, Copy, Debug)]
pub struct Arm<'a> {
    /// The model, shared by the plant, the nominal controller and the filters.
    pub model: &'a Arc<Model>,
    /// The tool frame, the default `link` of a kind.
    pub tool: FrameId,
}

impl Arm<'_> {
    /// The frame index of the URDF link `name`, the tool when `None`.
    ///
    /// # Errors
    /// An unknown link name.
    pub fn link(&self, name: &Option<String>) -> Result<usize, SimError> {
        Ok(match name {
            Some(name) => self.model.frame_id(name)?.index(),
            None => self.tool.index(),
        })
    }

    /// [`Arm::link`] as a check of the field `field`.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming `field` with the robot crate's message.
    pub fn check_link(
        &self,
        check: &Check<'_>,
        field: String,
        name: &Option<String>,
    ) -> Result<(), ScenarioError> {
        self.link(name)
            .map(|_| ())
            .map_err(|e| check.invalid(field, name, e.to_string()))
    }
}
