//! Smooth braking: the project's law beyond the paper (SPEC 9). It keeps every
//! guarantee of the chattering-reduction law (SPEC 4, Proposition 2) and shapes
//! the approach to a boundary like a barrier condition.
//!
//! Per constraint `i`, with pseudo input `z_i` under the current command, the
//! target is
//!
//! ```text
//! target_i(z_i) = min( z_c,i(z_i),  z_b,i(xi_i) ),     z_b = -sum_j k_j y^(j)
//! ```
//!
//! `z_c,i` the corrective pseudo input of (26) (`z_i` itself where no case fires)
//! and `z_b,i` the barrier bound with the gains of `(s + lambda_i)^r`
//! ([`crate::barrier`]); the constraint binds when `z_i > target_i`. A pseudo input
//! at or below `z_c,i` keeps the output non-positive over the interval and the next
//! state in the invariant set, since the prediction polynomial `p` is increasing in
//! `z` (SPEC 9.2), so the `min` only ever brakes harder than (26) and never less.
//!
//! The binding constraints are combined by the inequality projection
//! `min ||u - u_no||^2  s.t.  a_i^T u + b_i <= target_i`, not by the equality (17):
//! a constraint stays in the projection's set only while its multiplier is
//! positive, so it is released as soon as it stops binding (SPEC 9.4). As in (28)
//! the constraints are checked again under the projected command until none is
//! added. The projection is the dense QP of the library ([`crate::dense_qp`]);
//! where its bounds contradict each other, the rows go to corrective control's
//! fallback (the least shortfall, SPEC 6a). The projection's command is the
//! command of corrective control (17) on the binding rows; it is kept where it
//! passes the target check of (17) ([`crate::TARGET_TOLERANCE`]), and recomputed
//! by (17) otherwise.

use super::registry::{per_constraint, LawEntry, LawParameter, ParameterKind};
use super::{correctable, Case, CorrectiveLaw, Workspace};
use crate::barrier::BarrierPoles;
use crate::corrective::CommandSource;
use crate::error::Error;
use crate::laws::novel::corrective_pseudo_input;
use crate::outputs::ConstraintOutputs;
use crate::polynomial::MAX_RELATIVE_DEGREE;
use crate::projection::{HalfspaceProjection, ProjectionOutcome};

/// Peak braking of the barrier's closed loop from rest, per unit distance and
/// unit `lambda^r` (SPEC 9.5): the trajectory of `(d/dt + lambda)^r y = 0` from
/// `y = -d` at rest has `y^(r)(t) = d lambda^r e^(-x) L_(r-1)(x)` with
/// `x = lambda t` and the Laguerre polynomial `L_(r-1)`; this returns
/// `c_r = max_(x >= 0) -e^(-x) L_(r-1)(x)` (`0` for `r = 1`, `e^-2` for `r = 2`).
pub fn barrier_peak_braking(relative_degree: usize) -> f64 {
    let n = relative_degree.saturating_sub(1);
    if n == 0 {
        return 0.0;
    }
    let laguerre = |x: f64| {
        // L_n(x) = sum_k C(n, k) (-x)^k / k!, term by term.
        let (mut term, mut sum) = (1.0, 1.0);
        for k in 1..=n {
            term *= -x * (n + 1 - k) as f64 / (k * k) as f64;
            sum += term;
        }
        sum
    };
    let braking = |x: f64| -(-x).exp() * laguerre(x);
    // The extremum lies below x = 4n + 4 (the largest root of L_n is below
    // 4n + 2); a grid, then a ternary search on the unimodal bracket.
    let end = 4.0 * n as f64 + 4.0;
    let points = 2000;
    let step = end / points as f64;
    let best = (0..=points)
        .map(|j| j as f64 * step)
        .fold(
            0.0_f64,
            |best, x| if braking(x) > braking(best) { x } else { best },
        );
    let (mut lo, mut hi) = ((best - step).max(0.0), best + step);
    for _ in 0..100 {
        let (a, b) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
        if braking(a) < braking(b) {
            lo = a;
        } else {
            hi = b;
        }
    }
    braking(0.5 * (lo + hi)).max(0.0)
}

/// The barrier pole fitted to `gamma` (SPEC 9.5): the largest `lambda` whose
/// closed loop from rest at distance `distance` from the boundary never brakes
/// harder than `|gamma|`, `lambda = (|gamma| / (c_r distance))^(1/r)`
/// ([`barrier_peak_braking`]), and at most `0.5 / T_A`, where the sampled barrier
/// condition stops tracking the continuous one (`lambda T_A <= 0.5`, measured in
/// `tests/cbf_qp.rs`). For `r = 1` only the sampling bound applies.
///
/// # Errors
/// [`Error::InvalidParameter`] unless `gamma < 0`, `distance > 0`,
/// `sampling_interval > 0` (all finite) and `1 <= relative_degree <=
/// MAX_RELATIVE_DEGREE`.
pub fn fitted_pole(
    gamma: f64,
    relative_degree: usize,
    distance: f64,
    sampling_interval: f64,
) -> Result<f64, Error> {
    let invalid = |name, value, reason| Error::InvalidParameter {
        name,
        value,
        reason,
    };
    if !(gamma < 0.0 && gamma.is_finite()) {
        return Err(invalid("gamma", gamma, "must be finite and < 0"));
    }
    if !(distance > 0.0 && distance.is_finite()) {
        return Err(invalid("distance", distance, "must be finite and > 0"));
    }
    if !(sampling_interval > 0.0 && sampling_interval.is_finite()) {
        return Err(invalid(
            "sampling_interval",
            sampling_interval,
            "must be finite and > 0",
        ));
    }
    if !(1..=MAX_RELATIVE_DEGREE).contains(&relative_degree) {
        return Err(invalid(
            "relative_degree",
            relative_degree as f64,
            "must be between 1 and MAX_RELATIVE_DEGREE",
        ));
    }
    let sampling = 0.5 / sampling_interval;
    let c = barrier_peak_braking(relative_degree);
    if c <= 0.0 {
        return Ok(sampling);
    }
    let lambda = (-gamma / (c * distance)).powf(1.0 / relative_degree as f64);
    Ok(lambda.min(sampling))
}

/// The `gamma` a barrier pole corresponds to (SPEC 9.5), the inverse of
/// [`fitted_pole`] where the sampling bound does not cut it: the braking the
/// barrier's closed loop with pole `-lambda` asks for at its peak when it starts
/// from rest at `distance` from the boundary, `gamma = -c_r distance lambda^r`
/// ([`barrier_peak_braking`]). Choose `gamma` at least this large in magnitude
/// (the plant must give it) or `lambda` smaller.
///
/// # Errors
/// [`Error::InvalidParameter`] unless `lambda > 0` and `distance > 0` (finite)
/// and `2 <= relative_degree <= MAX_RELATIVE_DEGREE`: at relative degree 1 the
/// barrier never brakes from rest (`c_1 = 0`), so no `gamma` corresponds to a
/// pole.
pub fn fitted_gamma(lambda: f64, relative_degree: usize, distance: f64) -> Result<f64, Error> {
    let invalid = |name, value, reason| Error::InvalidParameter {
        name,
        value,
        reason,
    };
    if !(lambda > 0.0 && lambda.is_finite()) {
        return Err(invalid("lambda", lambda, "must be finite and > 0"));
    }
    if !(distance > 0.0 && distance.is_finite()) {
        return Err(invalid("distance", distance, "must be finite and > 0"));
    }
    if !(2..=MAX_RELATIVE_DEGREE).contains(&relative_degree) {
        return Err(invalid(
            "relative_degree",
            relative_degree as f64,
            "must be between 2 and MAX_RELATIVE_DEGREE: at relative degree 1 the barrier \
             never brakes from rest, so any gamma fits",
        ));
    }
    let gamma =
        -barrier_peak_braking(relative_degree) * distance * lambda.powi(relative_degree as i32);
    if gamma.is_finite() {
        Ok(gamma)
    } else {
        Err(invalid(
            "lambda",
            lambda,
            "gives a braking beyond the range of f64",
        ))
    }
}

/// Buffers sized for one constraint set, kept between calls.
#[derive(Clone, Debug, Default)]
struct Buffers {
    /// Constraints in the projection, in the order they were found binding.
    rows: Vec<usize>,
    in_rows: Vec<bool>,
    /// Bound of every constraint in `rows`, indexed by constraint.
    bounds: Vec<f64>,
    /// Case each constraint in `rows` entered with.
    cases: Vec<Case>,
    /// Pseudo input each constraint in `rows` entered with.
    entry: Vec<f64>,
    projection: Option<HalfspaceProjection>,
}

impl Buffers {
    fn fit(&mut self, l: usize, m: usize) {
        if self.in_rows.len() != l {
            self.rows = Vec::with_capacity(l);
            self.in_rows = vec![false; l];
            self.bounds = vec![0.0; l];
            self.cases = vec![Case::None; l];
            self.entry = vec![0.0; l];
        }
        if self.projection.as_ref().map(|p| p.size()) != Some((m, l)) {
            self.projection = Some(HalfspaceProjection::new(m, l));
        }
        self.reset();
    }

    fn reset(&mut self) {
        self.rows.clear();
        self.in_rows.fill(false);
    }
}

/// How one pass of the iteration ended.
enum Pass {
    Done,
    /// The bounds contradict and some came from the barrier: the pass is to be
    /// repeated with the targets of (26) alone (SPEC 9.3).
    Relax,
}

/// The smooth-braking law (module docs): the novel law's targets (26) capped by
/// the barrier bound of `(s + lambda)^r`, the binding constraints combined by the
/// inequality projection. Buffers are sized by [`CorrectiveLaw::prepare`] (which
/// [`crate::InvarianceFilter::new`] calls) or else at the first call for a
/// constraint set; after that no call allocates.
#[derive(Clone, Debug)]
pub struct SmoothBrakingLaw {
    poles: BarrierPoles,
    buffers: Buffers,
}

impl Default for SmoothBrakingLaw {
    /// One pole [`crate::DEFAULT_POLE`] for every constraint, as the CBF-QP baseline.
    fn default() -> Self {
        Self {
            poles: BarrierPoles::default_uniform(),
            buffers: Buffers::default(),
        }
    }
}

impl SmoothBrakingLaw {
    /// The law with the barrier pole `-lambda` for every constraint.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] unless `lambda > 0` and finite.
    pub fn new(lambda: f64) -> Result<Self, Error> {
        Ok(Self {
            poles: BarrierPoles::uniform(lambda)?,
            buffers: Buffers::default(),
        })
    }

    /// The law with the pole `-lambdas[i]` for constraint `i`; the number of
    /// poles must match the constraint set at every call.
    ///
    /// # Errors
    /// [`Error::Empty`] without poles, [`Error::InvalidParameter`] unless every
    /// `lambda_i > 0` and finite.
    pub fn with_poles(lambdas: &[f64]) -> Result<Self, Error> {
        Ok(Self {
            poles: BarrierPoles::per_constraint(lambdas)?,
            buffers: Buffers::default(),
        })
    }

    /// The pole location `lambda_i` of constraint `i`; `None` when the poles were
    /// given per constraint and `i` is out of range.
    pub fn pole(&self, i: usize) -> Option<f64> {
        self.poles.pole(i)
    }

    /// The case and target of constraint `i` at pseudo input `z` (module docs):
    /// the novel law's case where its target is the smaller, [`Case::Barrier`]
    /// where the barrier bound is; `None` when `z` is at or below the target.
    pub fn target(
        &self,
        outputs: &ConstraintOutputs,
        i: usize,
        z: f64,
        sampling_interval: f64,
    ) -> Option<(Case, f64)> {
        self.shaped_target(outputs, i, z, sampling_interval, true)
    }

    /// [`Self::target`], or with `barrier = false` the target of (26) alone.
    fn shaped_target(
        &self,
        outputs: &ConstraintOutputs,
        i: usize,
        z: f64,
        sampling_interval: f64,
        barrier: bool,
    ) -> Option<(Case, f64)> {
        let xi = outputs.xi(i);
        let (case, novel) = corrective_pseudo_input(xi, outputs.gamma(i), z, sampling_interval);
        let barrier = if barrier {
            self.poles.bound(i, xi)
        } else {
            f64::INFINITY
        };
        let target = novel.min(barrier);
        // NaN never binds here; validated outputs keep both finite or -inf.
        (z > target).then(|| {
            if case.is_corrective() && novel <= barrier {
                (case, novel)
            } else {
                (Case::Barrier, barrier)
            }
        })
    }
}

impl CorrectiveLaw for SmoothBrakingLaw {
    fn name(&self) -> &'static str {
        "smooth"
    }

    fn constraint_target(
        &self,
        outputs: &ConstraintOutputs,
        i: usize,
        z: f64,
        sampling_interval: f64,
    ) -> super::TargetQuery {
        self.target(outputs, i, z, sampling_interval).into()
    }

    /// The barrier bound only smooths the approach (SPEC 9.2): the guarantee is
    /// the novel law's.
    fn guaranteeing_target(
        &self,
        outputs: &ConstraintOutputs,
        i: usize,
        _sampling_interval: f64,
    ) -> Option<f64> {
        Some(super::novel::guaranteeing_pseudo_input(
            outputs.xi(i),
            outputs.gamma(i),
        ))
    }

    fn prepare(&mut self, outputs: &ConstraintOutputs) {
        self.buffers.fit(outputs.len(), outputs.input_dim());
    }

    /// # Errors
    /// As [`CorrectiveLaw::correct`], and [`Error::DimensionMismatch`] when poles
    /// were given per constraint and their number differs from `outputs.len()`.
    fn correct(
        &mut self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        sampling_interval: f64,
        workspace: &mut Workspace,
        u: &mut [f64],
    ) -> Result<(), Error> {
        workspace.begin(outputs, u_no, sampling_interval, u)?;
        self.poles.check(outputs)?;
        let l = outputs.len();
        let mut buffers = std::mem::take(&mut self.buffers);
        buffers.fit(l, outputs.input_dim());
        let result = self.run(outputs, u_no, sampling_interval, workspace, &mut buffers, u);
        self.buffers = buffers;
        if result.is_err() {
            u.copy_from_slice(u_no);
        }
        result
    }
}

impl SmoothBrakingLaw {
    fn run(
        &self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        sampling_interval: f64,
        workspace: &mut Workspace,
        b: &mut Buffers,
        u: &mut [f64],
    ) -> Result<(), Error> {
        let Some(mut projection) = b.projection.take() else {
            return Ok(());
        };
        let mut outcome = self.pass(
            outputs,
            u_no,
            sampling_interval,
            workspace,
            b,
            &mut projection,
            u,
            true,
        );
        if let Ok(Pass::Relax) = outcome {
            // Safety before smoothness (SPEC 9.3): the barrier bounds are a
            // device for a gentle approach, the targets of (26) the guarantee.
            workspace.begin(outputs, u_no, sampling_interval, u)?;
            b.reset();
            outcome = self.pass(
                outputs,
                u_no,
                sampling_interval,
                workspace,
                b,
                &mut projection,
                u,
                false,
            );
        }
        b.projection = Some(projection);
        outcome.map(|_| ())
    }

    /// The iteration (28) with the inequality projection, on the targets of
    /// [`Self::shaped_target`]; [`Pass::Relax`] (with nothing reported yet) where
    /// the bounds contradict and one of them is the barrier's.
    #[allow(clippy::too_many_arguments)]
    fn pass(
        &self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        sampling_interval: f64,
        workspace: &mut Workspace,
        b: &mut Buffers,
        projection: &mut HalfspaceProjection,
        u: &mut [f64],
        barrier: bool,
    ) -> Result<Pass, Error> {
        let mut gave_up = false;
        let mut rounds = 0;
        // Each round adds at least one constraint, so at most l + 1 rounds.
        loop {
            let mut added = false;
            // The first round runs at u = u_no, whose pseudo inputs `begin` has.
            if rounds > 0 {
                outputs.pseudo_inputs(u, &mut workspace.pseudo_inputs)?;
            }
            for i in 0..outputs.len() {
                if b.in_rows[i] || workspace.report.is_unenforced[i] {
                    continue;
                }
                let z = if rounds == 0 {
                    workspace.report.nominal[i]
                } else {
                    workspace.pseudo_inputs[i]
                };
                // Binding is monotone in `z` (SPEC 9.2): a constraint found not
                // binding at some pseudo input need not be checked at or below
                // it (the workspace's `cleared`, reset by `begin`).
                if z <= workspace.cleared[i] {
                    continue;
                }
                let Some((case, target)) =
                    self.shaped_target(outputs, i, z, sampling_interval, barrier)
                else {
                    workspace.cleared[i] = z;
                    continue;
                };
                if !correctable(outputs, i, target, z, u_no) {
                    workspace.activate(outputs, i, case, target, z, u_no);
                    continue;
                }
                b.rows.push(i);
                b.in_rows[i] = true;
                b.bounds[i] = target;
                b.cases[i] = case;
                b.entry[i] = z;
                added = true;
            }
            if !added {
                break;
            }
            rounds += 1;
            match projection.solve(outputs, u_no, &b.rows, &b.bounds, u) {
                ProjectionOutcome::Solved => continue,
                ProjectionOutcome::Infeasible if barrier && self.shaped_by_barrier(b) => {
                    return Ok(Pass::Relax);
                }
                ProjectionOutcome::Infeasible | ProjectionOutcome::GaveUp => {
                    gave_up = true;
                    break;
                }
            }
        }
        if rounds == 0 {
            // Nothing binds: the command is u_no.
        } else if gave_up {
            // The bounds contradict (or the projection did not settle): corrective
            // control's fallback over every row, which keeps the targets of the
            // constraints inside their invariant sets and misses the others least
            // (SPEC 6a, 9.3).
            for &i in &b.rows {
                workspace.activate(outputs, i, b.cases[i], b.bounds[i], b.entry[i], u_no);
            }
            workspace.correct_active(outputs, u_no, u)?;
        } else {
            // The projection's binding rows are the active set. Its command is the
            // projection onto them as equalities, the command of (17); where it
            // passes the target check of (17) it is kept, otherwise (17) recomputes
            // it with its refinement step.
            for &i in projection.binding() {
                workspace.activate(outputs, i, b.cases[i], b.bounds[i], b.entry[i], u_no);
            }
            let source = if workspace.report().active().is_empty() {
                CommandSource::PassThrough
            } else {
                CommandSource::PseudoInverse
            };
            if workspace.report().active().len() == projection.binding().len()
                && projection.meets_targets(outputs, &b.bounds, u)
            {
                workspace.set_command_source(source);
            } else {
                workspace.correct_active(outputs, u_no, u)?;
            }
        }
        workspace.report.rounds = rounds;
        workspace.finish(outputs, u);
        Ok(Pass::Done)
    }

    /// Whether a bound in the projection is the barrier's (relaxing it can
    /// change the outcome).
    fn shaped_by_barrier(&self, b: &Buffers) -> bool {
        b.rows.iter().any(|&i| b.cases[i] == Case::Barrier)
    }
}

/// The registry's entry ([`super::registry::LAWS`]).
pub(crate) const ENTRY: LawEntry = LawEntry::new(
    "smooth",
    "smooth braking: the smaller of the novel law's target and the barrier bound, inequality projection (SPEC 9)",
    &[LawParameter {
        name: "lambda",
        kind: ParameterKind::PerConstraint,
        required: false,
        doc: "pole -lambda of the barrier bound, rad/s, > 0, default 20 (fitted_pole gives the one that fits gamma)",
    }],
    |arguments| match arguments.numbers("lambda") {
        None => Ok(Box::new(SmoothBrakingLaw::default())),
        Some(poles) => Ok(Box::new(per_constraint(
            poles,
            SmoothBrakingLaw::new,
            SmoothBrakingLaw::with_poles,
        )?)),
    },
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poles_are_validated() {
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                SmoothBrakingLaw::new(bad),
                Err(Error::InvalidParameter { name: "lambda", .. })
            ));
            assert!(matches!(
                SmoothBrakingLaw::with_poles(&[1.0, bad]),
                Err(Error::InvalidParameter { .. })
            ));
        }
        assert!(matches!(
            SmoothBrakingLaw::with_poles(&[]),
            Err(Error::Empty { what: "poles" })
        ));
        assert_eq!(
            SmoothBrakingLaw::default().pole(3),
            Some(crate::DEFAULT_POLE)
        );
    }

    #[test]
    fn peak_braking_matches_closed_forms() {
        assert_eq!(barrier_peak_braking(1), 0.0);
        // r = 2: -(1 - x) e^-x peaks at x = 2.
        assert!((barrier_peak_braking(2) - (-2.0_f64).exp()).abs() < 1e-12);
        // r = 3: -(1 - 2x + x^2/2) e^-x peaks where x^2 - 6x + 6 = 0, x = 3 - sqrt 3.
        let x = 3.0 - 3.0_f64.sqrt();
        let want = -(1.0 - 2.0 * x + 0.5 * x * x) * (-x).exp();
        assert!((barrier_peak_braking(3) - want).abs() < 1e-12);
        // r = 2, gamma = -18, 9 cm: lambda = sqrt(18 e^2 / 0.09).
        let lambda = fitted_pole(-18.0, 2, 0.09, 1e-3).unwrap();
        assert!((lambda - (18.0 / (0.09 * (-2.0_f64).exp())).sqrt()).abs() < 1e-9);
        assert_eq!(fitted_pole(-18.0, 1, 0.09, 1e-3).unwrap(), 500.0);
        assert!(fitted_pole(0.0, 2, 1.0, 1e-3).is_err());
        assert!(fitted_pole(-1.0, 0, 1.0, 1e-3).is_err());
        assert!(fitted_pole(-1.0, 2, -1.0, 1e-3).is_err());
    }
}
