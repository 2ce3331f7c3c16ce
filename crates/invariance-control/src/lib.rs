//! # Invariance control with chattering reduction
//!
//! A sampled-data safety filter for control-affine MIMO plants
//! `x' = f(x) + G(x) u` (1) with any number of constraints `h_i(x) <= 0` (5) of any
//! relative degree. It passes the nominal command `u_no` through while no
//! constraint is threatened and otherwise emits the corrective command closest to
//! it (16), so that the constraints hold at the samples and between them.
//!
//! ## The mathematics (SPEC sections 1-6)
//!
//! For constraint `i` of relative degree `r`, the pseudo input is
//! `z = y^(r) = a(x)^T u + b(x)` (8) and the output state is
//! `xi = (y, y', ..., y^(r-1))`. Holding `z` constant, the output follows the
//! prediction polynomial `p(s; xi, z) = sum_j xi_j s^j / j! + z s^r / r!` (10); the
//! invariance function is `Phi(xi, gamma) = max_{s>=0} p(s; xi, gamma)` (9), and the
//! invariant set is `{x : Phi_i <= 0 for all i}` (7). See [`invariance_function()`] and the module [`mod@invariance_function`].
//!
//! Five laws implement [`CorrectiveLaw`]:
//! * [`StandardLaw`]: standard invariance control (13)(17)(18), the baseline;
//! * [`EulerLookAheadLaw`]: a reconstruction of the earlier chattering reduction \[9\];
//! * [`ChatteringReductionLaw`]: the novel law (26) with the iterative active set
//!   (28), which keeps the continuous output non-positive between samples
//!   (Proposition 2);
//! * [`CbfQpLaw`]: for comparison, a control barrier function QP filter with the
//!   exponential (high-order) barrier condition on the pseudo input, solved by the
//!   dense QP ([`dense_qp`]) at every sample: the optimisation-based baseline;
//! * [`SmoothBrakingLaw`]: the project's law beyond the paper (SPEC 9): per
//!   constraint the smaller of the novel law's target and the barrier bound,
//!   combined by the exact inequality projection, so it keeps Proposition 2 and
//!   approaches a boundary as smoothly as the barrier filter.
//!
//! Active constraints are combined by corrective control (17),
//! `u = u_no + A_K^+ (z_c,K - z_no,K)`; where more constraints are active than
//! there are inputs, or their rows are dependent, the QP (16) is solved instead,
//! where the targets contradict each other the least-shortfall command keeps the
//! constraints inside their invariant sets, and the [`Report`] says so
//! ([`Report::guarantee_loss`]). Every step checks that the command meets the active
//! targets ([`TARGET_TOLERANCE`]) and refuses corrections that a nearly zero row
//! would turn into an enormous command ([`MAX_CORRECTION_RATIO`],
//! [`Report::unenforced`]).
//!
//! ## The public traits, and why they have these shapes
//!
//! * [`ConstraintModel`] is split into an immutable **model** and its **data**
//!   ([`ConstraintModel::Data`], made once by [`ConstraintModel::new_data`] and
//!   lent to every evaluation), as rigid-body libraries split a robot model from
//!   its per-state data. Every method takes `&self`, so one model serves several
//!   filters, a monitor and several threads (`Arc<M>` is a model) without a lock,
//!   and an evaluation allocates nothing. Parameters that change between samples
//!   are set through `&mut self` methods of the model type between evaluations
//!   ([`InvarianceFilter::model_mut`]). [`DynConstraintModel`] erases the type for
//!   models chosen at run time. A model that moves must be evaluated at a time:
//!   [`ConstraintModel::evaluate`] on it is [`Error::TimeRequired`], never a
//!   silent `t = 0`.
//! * [`RigidBodyDynamics`], what [`RobotConstraints`] needs of a robot, has the
//!   same split (the robot crate's `Model` with its `Workspace` as data).
//! * [`CorrectiveLaw`] is one call per sample on filled outputs with a
//!   [`Workspace`] that owns the [`Report`]; a law of the active-set kind only
//!   implements [`TargetRule`] (a blanket implementation makes it a law), a law
//!   that post-processes another's command hands it to
//!   [`Workspace::override_command`], which keeps the report honest. Laws are
//!   found by name in [`laws::registry::LAWS`] ([`build_law`]): scenario files and
//!   the bindings read that one list.
//! * [`OutputFilter`] is the corrector on outputs the caller fills (a law, its
//!   workspace and the input limits); [`InvarianceFilter`] is a model with its
//!   data in front of one. Both correct through the same path.
//!
//! ## Choosing `gamma`
//!
//! `gamma_i < 0` is, per constraint, the value of the `r_i`-th derivative of the
//! output that the plant can always produce while braking: for a position
//! constraint of relative degree 2 on a robot, a deceleration in m/s^2 that the
//! actuators can deliver in every state of the workspace. The invariant set (7) is
//! the set of states from which braking at `gamma` keeps the output non-positive,
//! so a smaller `|gamma|` makes the filter start braking earlier and more gently,
//! a larger one lets the plant approach a boundary faster. It does not bound the
//! command: the novel law's case 2b (25) brakes within one sample and can ask for
//! much more than `gamma` for that sample. `|gamma|` must be at least
//! [`MIN_GAMMA_MAGNITUDE`].
//!
//! ## Example: the paper's Cartesian robot against a wall
//!
//! ```
//! use invariance_control::{
//!     ChatteringReductionLaw, InvarianceFilter, LinearConstraint, LinearConstraints,
//! };
//! use nalgebra::DMatrix;
//!
//! // M q'' = u with M = 15 kg I3; the wall x1 <= 0.70 as -0.70 + x1 <= 0.
//! let mass = DMatrix::from_diagonal_element(3, 3, 15.0);
//! let wall = LinearConstraint::new(vec![1.0, 0.0, 0.0], -0.70, -18.0);
//! let model = LinearConstraints::cartesian_robot(&mass, &[wall])?;
//! let mut filter = InvarianceFilter::new(model, ChatteringReductionLaw::new())?;
//!
//! // 2.6 mm from the wall, moving towards it at 0.3 m/s, pushed on by 100 N:
//! // braking at gamma = -18 m/s^2 from the next sample would be too late.
//! let x = [0.6974, 0.3, 0.0, 0.3, 0.0, 0.0];
//! let u = filter.step(&x, &[100.0, 0.0, 0.0], 1e-3)?.to_vec();
//! assert!(u[0] < 0.0); // it brakes
//! assert_eq!(filter.report().active(), &[0]);
//! assert_eq!(filter.report().cases()[0], invariance_control::Case::Case2b);
//! # Ok::<(), invariance_control::Error>(())
//! ```
#![deny(missing_docs)]

pub mod barrier;
pub mod constraint_model;
pub mod corrective;
pub mod dense_qp;
pub mod diagnostics;
pub mod error;
pub mod filter;
pub mod input_limits;
pub mod invariance_function;
pub mod laws;
pub mod measurement;
pub mod model_error;
pub mod models;
pub mod motion;
pub mod outputs;
mod polynomial;
mod projection;
mod qp;
mod scalar;

/// The automatic-differentiation crate whose dual numbers implement [`Scalar`].
pub use num_dual;

/// The crate README's example, compiled and run as a doc test. It is the crate's own
/// file, so the test also runs from the published package; the workspace README
/// carries the same example, kept identical by `.ci/check-readme-example`.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeExample;

pub use barrier::{barrier_bound, barrier_gains, DEFAULT_POLE};
pub use constraint_model::{check_time, ConstraintModel, DynConstraintModel, DynModelData};
pub use corrective::{CommandSource, RANK_TOLERANCE, TARGET_TOLERANCE};
pub use dense_qp::{DenseQp, SLACK_WEIGHT};
pub use error::Error;
pub use filter::{InvarianceFilter, OutputFilter, MODEL_ERROR_GROWTH, MODEL_ERROR_ROUNDS};
pub use input_limits::{BrakingReachability, InputLimits, UnreachableBraking, PROPOSAL_MARGIN};
pub use invariance_function::{
    invariance_function, max_over_interval, prediction_polynomial, taylor_step, z_c1, z_c2,
};
pub use laws::cbf_qp::CbfQpLaw;
pub use laws::euler::EulerLookAheadLaw;
pub use laws::novel::{corrective_pseudo_input, guaranteeing_pseudo_input, ChatteringReductionLaw};
pub use laws::smooth::{barrier_peak_braking, fitted_gamma, fitted_pole, SmoothBrakingLaw};
pub use laws::standard::StandardLaw;
pub use laws::{
    build_law, law_entry, run_active_set, ActiveSetRounds, Case, CorrectiveLaw, DynLaw,
    GuaranteeLoss, LawArguments, LawEntry, LawParameter, ParameterKind, ParameterValue, Report,
    TargetQuery, TargetRule, Workspace, MAX_CORRECTION_RATIO,
};
pub use measurement::{Measurement, ObstacleState, OffsetState};
pub use model_error::{ConstantModelError, InputGainError, ModelErrorBound, ModelErrorSum};
pub use models::analytic::AnalyticConstraints;
pub use models::autodiff::{
    AutoDiffConstraints, CartesianRobotSystem, ConstraintFunctions, ControlAffineSystem,
    RelativeDegreeSearch, Scalar, MAX_AD_STATE_DIM,
};
pub use models::linear::{LinearConstraint, LinearConstraints};
pub use models::position::{Geometry, LinearSystem, PositionConstraints, MAX_POSITION_AXES};
pub use models::robot::{
    LinkSphere, ObstacleMotion, ObstacleSphere, RigidBodyDynamics, RobotConstraint,
    RobotConstraints, RobotConstraintsData,
};
pub use models::tightened::TightenedConstraints;
pub use models::time_varying::{TimeExtendedSystem, TimeVaryingConstraints};
pub use motion::{PiecewisePolynomial, MAX_MOTION_DEGREE};
pub use outputs::{check_gamma, ConstraintOutputs, MIN_GAMMA_MAGNITUDE};
pub use polynomial::MAX_RELATIVE_DEGREE;
