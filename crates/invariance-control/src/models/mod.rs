//! The ways to describe constraints, all implementing
//! [`ConstraintModel`](crate::ConstraintModel):
//!
//! * [`analytic`]: the user supplies `xi_i`, `a_i`, `b_i` directly (fastest);
//! * [`autodiff`]: the user writes `f`, `G`, `h` once as generic functions; Lie
//!   derivatives come from forward automatic differentiation (`num-dual`) and the
//!   relative degree is found at construction;
//! * [`linear`]: linear output constraints `h = c^T x + d` on linear plants, with
//!   the ready-made case of the paper's Cartesian robot `M q'' = u`;
//! * [`position`]: planes, keep-out spheres and keep-in balls on the position of
//!   any plant (the Cartesian robot, a linear plant, your own), by automatic
//!   differentiation, with obstacles and offsets measured at run time;
//! * [`robot`]: constraints on a rigid-body robot `M(q) q'' + c + g = tau`
//!   whose dynamics a [`robot::RigidBodyDynamics`] implementation provides;
//! * [`time_varying`]: constraints `h(x, t)` that move, by automatic
//!   differentiation with time as one more state (SPEC 11);
//! * [`tightened`]: any model with a margin on every constraint, for plants whose
//!   pseudo input drifts inside the interval.

pub mod analytic;
pub mod autodiff;
pub mod linear;
mod mass_matrix;
pub mod position;
pub mod robot;
pub mod tightened;
pub mod time_varying;

/// Default threshold on `max_k |a_ik|` below which a candidate relative degree is
/// rejected: `a_i = L_G L_f^(r-1) h_i` counts as zero.
pub const DEFAULT_RELATIVE_DEGREE_TOLERANCE: f64 = 1e-10;
