//! The per-state cache: every buffer the algorithms need, allocated once by
//! [`Workspace::new`] and refilled by [`Workspace::update_kinematics`] and
//! [`Workspace::update`] without allocating.
//!
//! One sample of a controller is meant to run as: `update(q, q')` once (forward
//! kinematics, body velocities, `M(q)` by [`crate::crba`], its Cholesky factor and the bias
//! `c + g` by [`crate::rnea`]), then any number of cheap queries into caller buffers: point
//! Jacobians and `J' q'` ([`crate::jacobian`]), frame poses ([`crate::kinematics`]) and
//! solves with the cached factor ([`crate::forward_dynamics`]).

use crate::error::RobotError;
use crate::model::Model;
use crate::spatial::{ForceVector, MotionVector, SpatialInertia, Transform};
use nalgebra::{DMatrix, DVector};

/// How much of the state has been computed for the stored `(q, q')`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Stage {
    /// Nothing yet.
    Empty,
    /// Poses, velocities and velocity-product accelerations.
    Kinematics,
    /// Also `M`, its Cholesky factor and the bias.
    Dynamics,
}

/// Buffers and cached results for one model (see the module docs). A workspace belongs to
/// the model it was created for; queries check only that the sizes match.
#[derive(Debug, Clone)]
pub struct Workspace {
    pub(crate) dof: usize,
    pub(crate) stage: Stage,
    pub(crate) q: DVector<f64>,
    pub(crate) qd: DVector<f64>,
    /// Body `i`'s pose in its parent body's frame (index 0: identity).
    pub(crate) parent_pose: Vec<Transform>,
    /// Body `i`'s pose in the base frame.
    pub(crate) world_pose: Vec<Transform>,
    /// Joint motion subspace of body `i` in body `i` coordinates (index 0 unused).
    pub(crate) subspace: Vec<MotionVector>,
    /// Body spatial velocities in body coordinates.
    pub(crate) velocity: Vec<MotionVector>,
    /// Body spatial accelerations at `q'' = 0` without gravity, body coordinates.
    pub(crate) velocity_product: Vec<MotionVector>,
    pub(crate) acceleration: Vec<MotionVector>,
    pub(crate) force: Vec<ForceVector>,
    pub(crate) composite: Vec<SpatialInertia>,
    pub(crate) mass: DMatrix<f64>,
    pub(crate) factor: DMatrix<f64>,
    pub(crate) bias: DVector<f64>,
}

impl Workspace {
    /// Allocates every buffer for `model`.
    pub fn new(model: &Model) -> Workspace {
        let n = model.dof();
        let mut subspace = vec![MotionVector::zero(); n + 1];
        for (i, joint) in model.joints().iter().enumerate() {
            subspace[i + 1] = joint.motion_subspace();
        }
        Workspace {
            dof: n,
            stage: Stage::Empty,
            q: DVector::zeros(n),
            qd: DVector::zeros(n),
            parent_pose: vec![Transform::identity(); n + 1],
            world_pose: vec![Transform::identity(); n + 1],
            subspace,
            velocity: vec![MotionVector::zero(); n + 1],
            velocity_product: vec![MotionVector::zero(); n + 1],
            acceleration: vec![MotionVector::zero(); n + 1],
            force: vec![ForceVector::zero(); n + 1],
            composite: vec![SpatialInertia::zero(); n + 1],
            mass: DMatrix::zeros(n, n),
            factor: DMatrix::zeros(n, n),
            bias: DVector::zeros(n),
        }
    }

    /// Computes everything for the state `(q, q')`: kinematics, `M(q)`, its Cholesky
    /// factor and the bias `c(q, q') + g(q)`.
    pub fn update(&mut self, model: &Model, q: &[f64], qd: &[f64]) -> Result<(), RobotError> {
        self.update_kinematics(model, q, qd)?;
        self.compute_mass_matrix(model);
        self.factorize_mass_matrix(model)?;
        self.compute_bias(model);
        self.stage = Stage::Dynamics;
        Ok(())
    }

    /// The number of joints this workspace is sized for.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// The configuration of the last update.
    pub fn q(&self) -> &DVector<f64> {
        &self.q
    }

    /// The joint velocity of the last update.
    pub fn qd(&self) -> &DVector<f64> {
        &self.qd
    }

    /// `M(q)` of the last [`Workspace::update`].
    pub fn mass_matrix(&self) -> Result<&DMatrix<f64>, RobotError> {
        self.require(Stage::Dynamics)?;
        Ok(&self.mass)
    }

    /// The lower Cholesky factor `L` with `M = L Lᵀ` (strictly upper part zero).
    pub fn mass_factor(&self) -> Result<&DMatrix<f64>, RobotError> {
        self.require(Stage::Dynamics)?;
        Ok(&self.factor)
    }

    /// The bias `c(q, q') + g(q)` of the last [`Workspace::update`]: the joint torques that
    /// give `q'' = 0` without damping (MuJoCo's `qfrc_bias`).
    pub fn bias(&self) -> Result<&DVector<f64>, RobotError> {
        self.require(Stage::Dynamics)?;
        Ok(&self.bias)
    }

    /// The viscous damping torques `D q'` (`D = diag(dᵢ)`, [`crate::Joint::damping`]) at
    /// the velocity of the last update, into `out`: the plant's equation is
    /// `M q'' + c + g + D q' = τ`. Needs [`Workspace::update_kinematics`].
    pub fn damping_torques(&self, model: &Model, out: &mut [f64]) -> Result<(), RobotError> {
        self.require(Stage::Kinematics)?;
        self.check_model(model)?;
        self.check_output(out)?;
        for ((o, joint), v) in out.iter_mut().zip(model.joints()).zip(self.qd.iter()) {
            *o = joint.damping * v;
        }
        Ok(())
    }

    pub(crate) fn require(&self, stage: Stage) -> Result<(), RobotError> {
        if self.stage >= stage {
            Ok(())
        } else {
            Err(RobotError::StateNotComputed {
                needed: match stage {
                    Stage::Dynamics => "update",
                    _ => "update_kinematics (or update)",
                },
            })
        }
    }

    pub(crate) fn check_model(&self, model: &Model) -> Result<(), RobotError> {
        if model.dof() == self.dof {
            Ok(())
        } else {
            Err(RobotError::DimensionMismatch {
                what: "workspace for this model",
                expected: model.dof(),
                got: self.dof,
            })
        }
    }
}
