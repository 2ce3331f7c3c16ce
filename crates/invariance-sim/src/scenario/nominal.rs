//! The `[nominal]` section: the nominal controller's kinds, their checks and the
//! controller they build.

use super::check::Check;
use super::plants::PlantSpec;
use super::tagged::tagged_option;
use crate::arm::{CartesianImpedance, ImpedanceGains};
use crate::error::{ScenarioError, SimError};
use crate::nominal::{ExternalForce, Impedance, NominalController, Pd, StateFeedback};
use crate::reference::PiecewiseLinear;
use serde::Deserialize;

/// The nominal controller.
#[derive(Clone, Debug, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum NominalSpec {
    /// The impedance law (45).
    Impedance {
        /// Diagonal of `K_p`, N/m.
        stiffness: Vec<f64>,
        /// Diagonal of `D_p`, Ns/m.
        damping: Vec<f64>,
        /// `f_ext(t)`; default zero (section V).
        #[serde(default, deserialize_with = "tagged_option")]
        external_force: Option<ForceSpec>,
    },
    /// `u_no = K_p (y_des - q) - K_d q'`.
    Pd {
        /// Diagonal of `K_p`.
        proportional: Vec<f64>,
        /// Diagonal of `K_d`.
        derivative: Vec<f64>,
    },
    /// `u_no = -k_0 (q - y_des) - k_1 q' - ... - k_(r-1) q^(r-1)` on every axis,
    /// for `integrator_chain` plants of order `r`.
    StateFeedback {
        /// `k_0 .. k_(r-1)`, one per entry of the state of an axis.
        gains: Vec<f64>,
    },
    /// Cartesian impedance control of a robot's tool point (plant kind `robot`),
    /// see [`CartesianImpedanceSpec`].
    CartesianImpedance(CartesianImpedanceSpec),
}

impl NominalSpec {
    /// The kinds, as written in `kind = "..."`.
    pub const KINDS: &'static [&'static str] =
        &["impedance", "pd", "state_feedback", "cartesian_impedance"];

    /// Checks the fields for `plant`.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the field.
    pub fn check(&self, check: &Check<'_>, plant: &PlantSpec) -> Result<(), ScenarioError> {
        let p = plant.axes();
        if plant.robot().is_some() && !matches!(self, NominalSpec::CartesianImpedance(_)) {
            return Err(check.invalid(
                "nominal.kind",
                "not cartesian_impedance",
                "a robot plant needs the nominal kind \"cartesian_impedance\"",
            ));
        }
        match self {
            NominalSpec::Impedance {
                stiffness,
                damping,
                external_force,
            } => {
                check.vector("nominal.stiffness", stiffness, p, true)?;
                check.vector("nominal.damping", damping, p, true)?;
                match external_force {
                    None | Some(ForceSpec::Zero {}) => {}
                    Some(ForceSpec::Constant { force }) => {
                        check.vector("nominal.external_force.force", force, p, false)?
                    }
                    Some(ForceSpec::PiecewiseLinear { times, forces }) => {
                        check.times("nominal.external_force.times", times)?;
                        check.points("nominal.external_force.forces", times, forces, p)?;
                    }
                }
            }
            NominalSpec::Pd {
                proportional,
                derivative,
            } => {
                check.vector("nominal.proportional", proportional, p, true)?;
                check.vector("nominal.derivative", derivative, p, true)?;
            }
            NominalSpec::CartesianImpedance(spec) => spec.check(check, plant.robot().is_some())?,
            NominalSpec::StateFeedback { gains } => {
                let per_axis = plant.kind().state_dim() / p.max(1);
                if gains.len() != per_axis || gains.iter().any(|g| !g.is_finite()) {
                    return Err(check.invalid(
                        "nominal.gains",
                        gains,
                        format!("must have {per_axis} finite entries (one per state of an axis)"),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The controller for `plant`: the one place the scenario layer boxes a
    /// nominal controller.
    ///
    /// # Errors
    /// The controllers' checks.
    pub fn build(&self, plant: &PlantSpec) -> Result<Box<dyn NominalController>, SimError> {
        Ok(match self {
            NominalSpec::CartesianImpedance(spec) => Box::new(spec.build(plant)?),
            NominalSpec::Impedance {
                stiffness,
                damping,
                external_force,
            } => {
                let force = match external_force {
                    None | Some(ForceSpec::Zero {}) => ExternalForce::Zero,
                    Some(ForceSpec::Constant { force }) => ExternalForce::Constant(force.clone()),
                    Some(ForceSpec::PiecewiseLinear { times, forces }) => {
                        ExternalForce::PiecewiseLinear(PiecewiseLinear::new(
                            times.clone(),
                            forces.clone(),
                        )?)
                    }
                };
                Box::new(Impedance::new(stiffness.clone(), damping.clone(), force)?)
            }
            NominalSpec::Pd {
                proportional,
                derivative,
            } => Box::new(Pd::new(proportional.clone(), derivative.clone())?),
            NominalSpec::StateFeedback { gains } => {
                Box::new(StateFeedback::new(plant.axes(), gains.clone())?)
            }
        })
    }
}

/// The external force of the impedance law.
#[derive(Clone, Debug, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ForceSpec {
    /// `f_ext = 0`.
    Zero {},
    /// A constant force, N.
    Constant {
        /// The force.
        force: Vec<f64>,
    },
    /// Linear interpolation between `(times[j], forces[j])`, held outside.
    PiecewiseLinear {
        /// Strictly increasing times, s.
        times: Vec<f64>,
        /// One force per time, N.
        forces: Vec<Vec<f64>>,
    },
}

impl ForceSpec {
    /// The kinds, as written in `kind = "..."`.
    pub const KINDS: &'static [&'static str] = &["zero", "constant", "piecewise_linear"];
}

/// The nominal kind `cartesian_impedance` ([`crate::arm::CartesianImpedance`]):
///
/// ```toml
/// [nominal]
/// kind = "cartesian_impedance"
/// stiffness = [800.0, 800.0, 800.0]   # K_p, N/m
/// damping = [80.0, 80.0, 80.0]        # D_p, Ns/m
/// rotational_stiffness = 20.0         # K_r, Nm/rad (default 0)
/// rotational_damping = 2.0            # D_r, Nms/rad (default 0)
/// tool_axis = [0.0, 0.0, 1.0]         # in tool coordinates (default z)
/// axis_direction = [0.0, 0.0, -1.0]   # base coordinates (default down)
/// null_space_stiffness = 5.0          # K_n, Nm/rad (default 0)
/// null_space_damping = 2.0            # D_n, Nms/rad (default 0)
/// ```
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CartesianImpedanceSpec {
    /// Diagonal of `K_p`, N/m.
    pub stiffness: Vec<f64>,
    /// Diagonal of `D_p`, Ns/m.
    pub damping: Vec<f64>,
    /// `K_r`, Nm/rad.
    pub rotational_stiffness: Option<f64>,
    /// `D_r`, Nms/rad.
    pub rotational_damping: Option<f64>,
    /// Tool axis held along `axis_direction`, tool coordinates.
    pub tool_axis: Option<[f64; 3]>,
    /// Base-frame direction of the tool axis.
    pub axis_direction: Option<[f64; 3]>,
    /// `K_n`, Nm/rad: the pull to the plant's `configuration` in the null space.
    pub null_space_stiffness: Option<f64>,
    /// `D_n`, Nms/rad.
    pub null_space_damping: Option<f64>,
}

impl CartesianImpedanceSpec {
    /// Checks the fields; `on_robot` says whether the plant is a robot.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the field.
    pub fn check(&self, check: &Check<'_>, on_robot: bool) -> Result<(), ScenarioError> {
        if !on_robot {
            return Err(check.invalid(
                "nominal.kind",
                "cartesian_impedance",
                "needs a plant of kind \"robot\"",
            ));
        }
        check.vector("nominal.stiffness", &self.stiffness, 3, true)?;
        check.vector("nominal.damping", &self.damping, 3, true)?;
        for (field, value) in [
            ("nominal.rotational_stiffness", self.rotational_stiffness),
            ("nominal.rotational_damping", self.rotational_damping),
            ("nominal.null_space_stiffness", self.null_space_stiffness),
            ("nominal.null_space_damping", self.null_space_damping),
        ] {
            check.positive(field.to_string(), value.unwrap_or(0.0), true)?;
        }
        if let Some(axis) = &self.tool_axis {
            check.non_zero("nominal.tool_axis".into(), axis)?;
        }
        if let Some(direction) = &self.axis_direction {
            check.non_zero("nominal.axis_direction".into(), direction)?;
        }
        Ok(())
    }

    /// The controller for the robot `plant`.
    ///
    /// # Errors
    /// No robot plant, or the controller's checks.
    pub fn build(&self, plant: &PlantSpec) -> Result<CartesianImpedance, SimError> {
        let robot = plant.robot().ok_or(SimError::InvalidParameter {
            name: "nominal.kind",
            value: f64::NAN,
            reason: "cartesian_impedance needs a plant of kind \"robot\"",
        })?;
        let three = |v: &[f64]| {
            <[f64; 3]>::try_from(v).map_err(|_| SimError::DimensionMismatch {
                what: "cartesian_impedance gains (one per base axis)",
                expected: 3,
                got: v.len(),
            })
        };
        let gains = ImpedanceGains {
            stiffness: three(&self.stiffness)?,
            damping: three(&self.damping)?,
            rotational_stiffness: self.rotational_stiffness.unwrap_or(0.0),
            rotational_damping: self.rotational_damping.unwrap_or(0.0),
            null_space_stiffness: self.null_space_stiffness.unwrap_or(0.0),
            null_space_damping: self.null_space_damping.unwrap_or(0.0),
        };
        CartesianImpedance::new(
            robot.model()?.clone(),
            robot.tool()?,
            self.tool_axis.unwrap_or([0.0, 0.0, 1.0]),
            self.axis_direction.unwrap_or([0.0, 0.0, -1.0]),
            robot.configuration.clone(),
            gains,
        )
    }
}
