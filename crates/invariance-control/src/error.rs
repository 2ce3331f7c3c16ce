//! Typed errors of the library. Each variant carries the values that explain it.

use thiserror::Error;

/// Everything that can go wrong when building a problem or running a control step.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// A vector or matrix argument has the wrong length.
    #[error("{what}: expected length {expected}, got {got}")]
    DimensionMismatch {
        /// Which argument.
        what: &'static str,
        /// The length the problem was built for.
        expected: usize,
        /// The length passed.
        got: usize,
    },
    /// A number that must be finite is NaN or infinite.
    #[error("{what}[{index}] is not finite: {value}")]
    NonFinite {
        /// Which argument.
        what: &'static str,
        /// Position of the offending entry.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The controller parameter of a constraint is not finite and at most
    /// `-MIN_GAMMA_MAGNITUDE` (`-1e-12`).
    #[error("constraint {constraint}: gamma must be finite and <= -1e-12 (the braking the plant can always give on the output, in units of its r-th derivative), got {gamma:e}")]
    InvalidGamma {
        /// Constraint index.
        constraint: usize,
        /// The value passed.
        gamma: f64,
    },
    /// The sampling interval is not strictly positive and finite.
    #[error("sampling interval T_A must be finite and > 0, got {sampling_interval}")]
    InvalidSamplingInterval {
        /// The value passed.
        sampling_interval: f64,
    },
    /// A relative degree outside `1..=MAX_RELATIVE_DEGREE` was declared.
    #[error("constraint {constraint}: relative degree {relative_degree} is outside 1..={max}")]
    InvalidRelativeDegree {
        /// Constraint index.
        constraint: usize,
        /// The value declared.
        relative_degree: usize,
        /// The largest supported value.
        max: usize,
    },
    /// No relative degree up to the bound: `L_g L_f^(r-1) h` vanished for every `r`.
    #[error(
        "constraint {constraint}: no relative degree up to {max_order} \
         (|L_g L_f^(r-1) h| <= {tolerance} for every r at the probe state)"
    )]
    RelativeDegreeNotFound {
        /// Constraint index.
        constraint: usize,
        /// The largest order tried.
        max_order: usize,
        /// The tolerance on `max_k |L_gk L_f^(r-1) h|`.
        tolerance: f64,
    },
    /// A law parameter is out of its admissible range.
    #[error("parameter {name} = {value} is invalid: {reason}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// The value passed.
        value: f64,
        /// What it must satisfy.
        reason: &'static str,
    },
    /// A problem with no constraints, states or inputs.
    #[error("{what} must not be empty")]
    Empty {
        /// What is empty.
        what: &'static str,
    },
    /// The constant-matrix data of a constraint set is unusable.
    #[error("{what}: {reason}")]
    InvalidModel {
        /// Which part of the model.
        what: &'static str,
        /// Why.
        reason: &'static str,
    },
    /// A motion of a constraint (a piecewise polynomial of time, SPEC 11) is
    /// malformed.
    #[error("motion: {reason}")]
    InvalidMotion {
        /// What it must satisfy.
        reason: &'static str,
    },
    /// The linear constraints admit no point at all (Assumption 2 fails).
    #[error("the admissible set of the linear constraints is empty")]
    EmptyAdmissibleSet,
    /// The corrective command overflowed (inputs so large that `A_K^+ (z_c - z_no)`
    /// is not representable); no command is returned rather than a non-finite one.
    #[error("the corrective command is not finite (overflow); active set of {active} constraints")]
    CommandOverflow {
        /// Size of the active set.
        active: usize,
    },
    /// The command misses the target pseudo input of an active constraint by more
    /// than the tolerance ([`crate::TARGET_TOLERANCE`]) and `cause` says why: the
    /// correction is below the rounding of the command's other components (a
    /// nominal command too large for it to be represented), or the active rows
    /// are too close to dependent for it to be computed (`u` holds `u_no`).
    #[error(
        "constraint {constraint}: the corrective command misses its target pseudo input \
         {target:e} by {residual:e} (tolerance {tolerance:e}): {cause}"
    )]
    TargetNotMet {
        /// Constraint index.
        constraint: usize,
        /// The target `z_c,i`.
        target: f64,
        /// `a_i^T u + b_i - z_c,i` under the command found.
        residual: f64,
        /// The tolerance it exceeds.
        tolerance: f64,
        /// Why the command cannot meet it.
        cause: &'static str,
    },
    /// Input limits with a NaN bound, `lower > upper`, `lower = +inf` or
    /// `upper = -inf` (no finite command in the box) at input `input`.
    #[error(
        "input limits of input {input}: need lower <= upper, no NaN, lower < +inf and \
         upper > -inf (infinite sides are allowed), got [{lower:e}, {upper:e}]"
    )]
    InvalidInputLimits {
        /// The input index.
        input: usize,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
    },
    /// A model whose constraints move (`h(x, t)`, SPEC 11) was evaluated without a
    /// time: call `evaluate_at` (or the filter's `step_at`) with the sample's time.
    #[error("the constraints move (h depends on time): evaluate them at the sample's time (evaluate_at, step_at)")]
    TimeRequired,
    /// A law asked for by name (scenario files, bindings) is not registered, or its
    /// parameters do not fit it.
    #[error("law {law}: {reason}")]
    InvalidLaw {
        /// The name asked for.
        law: String,
        /// What is wrong, with the names that are known.
        reason: String,
    },
    /// The user's model produced a non-finite output state, row or drift term.
    #[error("constraint {constraint}: the model evaluated to a non-finite {what}")]
    NonFiniteModel {
        /// Constraint index.
        constraint: usize,
        /// Which quantity: `xi`, `a` or `b`.
        what: &'static str,
    },
}
