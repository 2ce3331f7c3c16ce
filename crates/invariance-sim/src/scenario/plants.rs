//! Plant kinds: each one type that checks its fields, builds its plant and the
//! constraint model of a variant for it. Adding a kind is its type and one line
//! in [`PlantSpec`] and in [`PlantSpec::kind`].

use super::constraints::PositionConstraints;
use super::validate::Check;
use super::Variant;
use crate::error::{ScenarioError, SimError};
use crate::monitor::{ConstraintMonitor, ModelMonitor, PlaneMonitor};
use crate::plant::{CartesianRobot, ControlAffinePlant, DampedRobot, IntegratorChain, Plant};
use invariance_control::{
    AutoDiffConstraints, CartesianRobotSystem, DynConstraintModel, InputLimits, LinearConstraints,
    RelativeDegreeSearch, TimeVaryingConstraints,
};
use nalgebra::{DMatrix, DVector};
use serde::Deserialize;

/// What a plant kind provides.
pub trait PlantKind {
    /// Number of axes `p` (output dimension and input dimension).
    fn axes(&self) -> usize;
    /// Number of inputs `m`, the length of `input_limits`: `p` unless the plant
    /// is actuated otherwise (a robot arm: one torque per joint).
    fn input_dim(&self) -> usize {
        self.axes()
    }
    /// The input box of a variant whose file sets no `input_limits` (SPEC 10.4):
    /// none unless the plant has its own (a robot arm: the URDF effort limits).
    ///
    /// # Errors
    /// The library's checks of the box.
    fn default_input_limits(&self) -> Result<Option<InputLimits>, SimError> {
        Ok(None)
    }
    /// State dimension `n`; `2 p` for the mechanical state `(q, q')`.
    fn state_dim(&self) -> usize {
        2 * self.axes()
    }
    /// Checks the fields of `[plant]`.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the field.
    fn check(&self, check: &Check<'_>) -> Result<(), ScenarioError>;
    /// The plant the simulation steps.
    ///
    /// # Errors
    /// The constructors' checks.
    fn plant(&self) -> Result<Box<dyn Plant>, SimError>;
    /// The constraint model of `variant` for this plant; `probe` is the state at
    /// which automatic differentiation finds the relative degrees.
    ///
    /// # Errors
    /// The library's model checks (e.g. an empty admissible set).
    fn constraint_model(
        &self,
        variant: &Variant,
        probe: &[f64],
    ) -> Result<DynConstraintModel, SimError>;
    /// The exact linear model of `variant` when its constraints are linear on this
    /// plant (planes on the Cartesian robot or on chains of integrators), for the
    /// braking check of the input limits (SPEC 10.3); `None` otherwise.
    fn linear_model(&self, variant: &Variant) -> Option<Result<LinearConstraints, SimError>> {
        let _ = variant;
        None
    }
    /// The state at `t = 0` when the file gives none; `None`: at rest at `y_des(0)`.
    fn initial_state(&self) -> Option<Vec<f64>> {
        None
    }
    /// The kind (as in `kind = "..."`) of every row of the constraint model of
    /// `variant`: one per constraint unless a kind adds several rows.
    ///
    /// # Errors
    /// As [`PlantKind::constraint_model`].
    fn row_kinds(&self, variant: &Variant) -> Result<Vec<&'static str>, SimError> {
        Ok(variant
            .constraints
            .iter()
            .map(|c| c.shape.kind_name())
            .collect())
    }
    /// Checks the fields of a constraint at `at` for this plant.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the field.
    fn check_constraint(
        &self,
        shape: &super::constraints::Shape,
        at: &str,
        check: &Check<'_>,
    ) -> Result<(), ScenarioError> {
        shape.check(self.axes(), at, check)
    }
    /// The monitor of the constraint values of `variant`: planes alone on a
    /// mechanical state, else the constraint model.
    ///
    /// # Errors
    /// As [`PlantKind::constraint_model`] and the monitors' constructors.
    fn monitor(
        &self,
        variant: &Variant,
        probe: &[f64],
    ) -> Result<Box<dyn ConstraintMonitor>, SimError> {
        if variant.is_linear() && self.state_dim() == 2 * self.axes() {
            Ok(Box::new(
                PlaneMonitor::new(self.axes(), &variant.planes)?.with_motions(variant.motions()),
            ))
        } else {
            Ok(Box::new(ModelMonitor::new(
                self.constraint_model(variant, probe)?,
            )?))
        }
    }
}

/// The masses shared by the robots: at least one, finite, `> 0`, with a finite
/// inverse (a denormal mass gives an infinite acceleration).
fn check_masses(check: &Check<'_>, mass: &[f64]) -> Result<(), ScenarioError> {
    if mass.is_empty()
        || mass
            .iter()
            .any(|m| !(m.is_finite() && *m > 0.0 && (1.0 / m).is_finite()))
    {
        return Err(check.invalid(
            "plant.mass",
            mass,
            "must list at least one finite mass > 0 kg (with a finite inverse)",
        ));
    }
    Ok(())
}

/// Constraints of a position-output plant through automatic differentiation; a
/// variant that moves (SPEC 11) takes time as one more state
/// ([`TimeVaryingConstraints`]), its constraints evaluated at `(x, t)`.
fn autodiff_model<S: invariance_control::ControlAffineSystem + 'static>(
    system: S,
    axes: usize,
    variant: &Variant,
    probe: &[f64],
) -> Result<DynConstraintModel, SimError> {
    let gammas: Vec<f64> = variant.constraints.iter().map(|c| c.gamma).collect();
    let search = RelativeDegreeSearch::default();
    if variant.moves() {
        let clock = Some(system.state_dim());
        let functions = PositionConstraints::new(axes, variant.constraints.clone(), clock);
        return Ok(DynConstraintModel::new(TimeVaryingConstraints::new(
            system, functions, &gammas, probe, 0.0, search,
        )?));
    }
    let functions = PositionConstraints::new(axes, variant.constraints.clone(), None);
    Ok(DynConstraintModel::new(AutoDiffConstraints::new(
        system, functions, &gammas, probe, search,
    )?))
}

/// The variant's motions (SPEC 11) on its exact linear model.
fn with_motions(
    mut model: LinearConstraints,
    variant: &Variant,
) -> Result<LinearConstraints, SimError> {
    for (i, motion) in variant.motions().into_iter().enumerate() {
        if let Some(motion) = motion {
            model = model.with_motion(i, motion)?;
        }
    }
    Ok(model)
}

/// `M q'' = u` with diagonal `M` (44), exact zero-order-hold step.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CartesianRobotSpec {
    /// Diagonal of `M`, kg; its length is the number of axes.
    pub mass: Vec<f64>,
}

impl PlantKind for CartesianRobotSpec {
    fn axes(&self) -> usize {
        self.mass.len()
    }

    fn check(&self, check: &Check<'_>) -> Result<(), ScenarioError> {
        check_masses(check, &self.mass)
    }

    fn plant(&self) -> Result<Box<dyn Plant>, SimError> {
        Ok(Box::new(CartesianRobot::diagonal(&self.mass)?))
    }

    fn constraint_model(
        &self,
        variant: &Variant,
        probe: &[f64],
    ) -> Result<DynConstraintModel, SimError> {
        if let Some(model) = self.linear_model(variant) {
            return Ok(DynConstraintModel::new(with_motions(model?, variant)?));
        }
        let mass = DMatrix::from_diagonal(&DVector::from_column_slice(&self.mass));
        autodiff_model(
            CartesianRobotSystem::new(&mass)?,
            self.axes(),
            variant,
            probe,
        )
    }

    fn linear_model(&self, variant: &Variant) -> Option<Result<LinearConstraints, SimError>> {
        let mass = DMatrix::from_diagonal(&DVector::from_column_slice(&self.mass));
        variant
            .is_linear()
            .then(|| Ok(LinearConstraints::cartesian_robot(&mass, &variant.planes)?))
    }
}

/// `m_j q_j'' = u_j - d_j q_j' - c_j q_j'^3`, integrated by RK4 on sub-steps;
/// constraints through the library's automatic differentiation.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampedRobotSpec {
    /// Masses, kg.
    pub mass: Vec<f64>,
    /// Viscous coefficients `d_j`, Ns/m.
    pub viscous: Vec<f64>,
    /// Cubic drag coefficients `c_j`, Ns^3/m^3.
    pub cubic: Vec<f64>,
    /// RK4 steps between consecutive inter-sample points.
    pub substeps: usize,
}

impl DampedRobotSpec {
    fn robot(&self) -> Result<DampedRobot, SimError> {
        DampedRobot::new(self.mass.clone(), self.viscous.clone(), self.cubic.clone())
    }
}

impl PlantKind for DampedRobotSpec {
    fn axes(&self) -> usize {
        self.mass.len()
    }

    fn check(&self, check: &Check<'_>) -> Result<(), ScenarioError> {
        check_masses(check, &self.mass)?;
        let p = self.axes();
        check.vector("plant.viscous", &self.viscous, p, true)?;
        check.vector("plant.cubic", &self.cubic, p, true)?;
        if self.substeps == 0 {
            return Err(check.invalid("plant.substeps", self.substeps, "must be at least 1"));
        }
        Ok(())
    }

    fn plant(&self) -> Result<Box<dyn Plant>, SimError> {
        Ok(Box::new(ControlAffinePlant::new(
            self.robot()?,
            self.axes(),
            self.substeps,
        )?))
    }

    fn constraint_model(
        &self,
        variant: &Variant,
        probe: &[f64],
    ) -> Result<DynConstraintModel, SimError> {
        autodiff_model(self.robot()?, self.axes(), variant, probe)
    }
}

/// Chains of integrators `q_j^(r) = u_j` on `axes` axes, exact zero-order-hold
/// step; planes through the exact linear model, other constraints through
/// automatic differentiation.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntegratorChainSpec {
    /// Number of axes `p`.
    pub axes: usize,
    /// Order `r` of every chain, 1 to 4: the state is `(q, q', ..., q^(r-1))`.
    pub order: usize,
}

impl IntegratorChainSpec {
    fn chain(&self) -> Result<IntegratorChain, SimError> {
        IntegratorChain::new(self.axes, self.order)
    }
}

impl PlantKind for IntegratorChainSpec {
    fn axes(&self) -> usize {
        self.axes
    }

    fn state_dim(&self) -> usize {
        self.axes * self.order
    }

    fn check(&self, check: &Check<'_>) -> Result<(), ScenarioError> {
        // The constructor is the validator; its parameter names are the fields.
        self.chain().map(|_| ()).map_err(|e| match &e {
            SimError::InvalidParameter { name: "axes", .. } => {
                check.constructor("plant.axes", self.axes, &e)
            }
            _ => check.constructor("plant.order", self.order, &e),
        })
    }

    fn plant(&self) -> Result<Box<dyn Plant>, SimError> {
        Ok(Box::new(self.chain()?))
    }

    fn constraint_model(
        &self,
        variant: &Variant,
        probe: &[f64],
    ) -> Result<DynConstraintModel, SimError> {
        if let Some(model) = self.linear_model(variant) {
            return Ok(DynConstraintModel::new(with_motions(model?, variant)?));
        }
        autodiff_model(self.chain()?, self.axes, variant, probe)
    }

    fn linear_model(&self, variant: &Variant) -> Option<Result<LinearConstraints, SimError>> {
        if !variant.is_linear() {
            return None;
        }
        let build = || {
            let chain = self.chain()?;
            // Position planes lifted to the state: zeros on the derivatives.
            let n = self.state_dim();
            let lifted: Vec<_> = variant
                .planes
                .iter()
                .map(|plane| {
                    let mut normal = plane.normal.clone();
                    normal.resize(n, 0.0);
                    invariance_control::LinearConstraint::new(normal, plane.offset, plane.gamma)
                })
                .collect();
            Ok(LinearConstraints::new(
                &chain.drift_matrix(),
                &chain.input_matrix(),
                &lifted,
            )?)
        };
        Some(build())
    }
}

/// The plant (SPEC 7); `kind = "..."` is the variant name in snake case.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlantSpec {
    /// See [`CartesianRobotSpec`].
    CartesianRobot(CartesianRobotSpec),
    /// See [`DampedRobotSpec`].
    DampedRobot(DampedRobotSpec),
    /// See [`IntegratorChainSpec`].
    IntegratorChain(IntegratorChainSpec),
    /// See [`super::robot::RobotSpec`].
    Robot(super::robot::RobotSpec),
}

impl PlantSpec {
    /// The kinds, as written in `kind = "..."`.
    pub const KINDS: &'static [&'static str] = &[
        "cartesian_robot",
        "damped_robot",
        "integrator_chain",
        "robot",
    ];

    /// The kind's behaviour.
    pub fn kind(&self) -> &dyn PlantKind {
        match self {
            PlantSpec::CartesianRobot(kind) => kind,
            PlantSpec::DampedRobot(kind) => kind,
            PlantSpec::IntegratorChain(kind) => kind,
            PlantSpec::Robot(kind) => kind,
        }
    }

    /// The robot arm, for the plant kind `robot`.
    pub fn robot(&self) -> Option<&super::robot::RobotSpec> {
        match self {
            PlantSpec::Robot(robot) => Some(robot),
            _ => None,
        }
    }

    /// Number of axes `p` (output dimension and input dimension).
    pub fn axes(&self) -> usize {
        self.kind().axes()
    }
}
