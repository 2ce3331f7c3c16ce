//! Input limits `u_min <= u <= u_max` on the filter, for every law (SPEC 10).
//!
//! After the law has computed its command `u_c`, the filter checks it against the
//! box. Inside, nothing changes: the command and the report are those of the law,
//! bit for bit. Outside, the command becomes the solution of the QP (16) with the
//! box added (SPEC 10.1),
//!
//! ```text
//! min ||u - u_no||^2  s.t.  a_i^T u + b_i <= z_c,i  (i in R),   u_min <= u <= u_max,
//! ```
//!
//! `R` starting as the law's active set `K` with its targets. A constraint outside
//! `K` whose pseudo input the bounded command raises above `z_i(u_c)` (its pseudo
//! input under the law's command) is tested again by the law at the raised value
//! ([`CorrectiveLaw::constraint_target`]): it enters `R` with the law's target
//! there if it needs a correction, as in the iteration (28). A law that cannot
//! say gives it the bound `z_i(u_c)`: every test of (13), (26) and SPEC 5 and 9 is
//! monotone in `z`, so a constraint that needed no correction at `z_i(u_c)` needs
//! none at any smaller pseudo input. With `K` empty
//! and no constraint raised this is the clipping of `u_no` to the box
//! ([`CommandSource::Clipped`]). When no command in the box meets every bound,
//! the bounds of `R` are first relaxed to the largest targets that still keep the
//! law's guarantee ([`CorrectiveLaw::guaranteeing_target`]: for the novel law
//! `gamma`, `0` or `z_c1` by case instead of `min(z_c1, z_c2)`), and the bounded QP
//! is solved again; the report's targets are then the relaxed ones. Only when that
//! fails too, the least-shortfall command (SPEC 10.2) gives the command that
//! misses them least, keeping the bounds of the constraints still inside their
//! invariant sets where the box can: reported as
//! [`CommandSource::TargetsMissed`] with the shortfall per constraint
//! ([`crate::Report::shortfall`]): never silently, never a non-finite command.
//!
//! Without a box the same procedure runs where the law's own targets contradict
//! each other (the law's command is [`CommandSource::LeastShortfall`]): relaxed
//! targets first, then the least shortfall over them.
//!
//! Whether the box can brake at `gamma` at all is decided before a run for linear
//! constraints without drift (`M q'' = u`, integrator chains) by
//! [`crate::LinearConstraints::braking_reachability`] (SPEC 10.3).
//!
//! Every QP here is the dense one ([`crate::dense_qp`]) in buffers sized when the
//! limits are set: no sample allocates.

use crate::corrective::{
    inside_invariant_set, record_shortfall, CommandSource, CorrectiveControl, LimitBuffers,
};
use crate::dense_qp::{residual, QpOutcome, QpProblem, RowPass};
use crate::error::Error;
use crate::laws::{CorrectiveLaw, Report, TargetQuery, Workspace};
use crate::outputs::ConstraintOutputs;

/// Relative margin by which [`BrakingReachability::proposed_gammas`] stays inside
/// the largest reachable `|gamma|`, so that the LP of SPEC 10.3 accepts the
/// proposal on a second run despite its own tolerance.
pub const PROPOSAL_MARGIN: f64 = 1e-6;

/// Box limits `lower <= u <= upper` on the command, one pair per input; a side may
/// be infinite (no limit there).
#[derive(Clone, Debug, PartialEq)]
pub struct InputLimits {
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl InputLimits {
    /// The box `lower <= u <= upper`.
    ///
    /// # Errors
    /// [`Error::Empty`] without inputs; [`Error::DimensionMismatch`] when the
    /// lengths differ; [`Error::InvalidInputLimits`] for a NaN, `lower > upper`,
    /// `lower = +inf` or `upper = -inf`.
    pub fn new(lower: Vec<f64>, upper: Vec<f64>) -> Result<Self, Error> {
        if lower.is_empty() {
            return Err(Error::Empty {
                what: "input limits",
            });
        }
        if upper.len() != lower.len() {
            return Err(Error::DimensionMismatch {
                what: "input limits upper",
                expected: lower.len(),
                got: upper.len(),
            });
        }
        for (input, (&lo, &hi)) in lower.iter().zip(&upper).enumerate() {
            // Written so that NaN fails.
            let valid = lo <= hi && lo < f64::INFINITY && hi > f64::NEG_INFINITY;
            if !valid {
                return Err(Error::InvalidInputLimits {
                    input,
                    lower: lo,
                    upper: hi,
                });
            }
        }
        Ok(Self { lower, upper })
    }

    /// The symmetric box `-bound_j <= u_j <= bound_j`.
    ///
    /// # Errors
    /// As [`InputLimits::new`]; a negative bound gives `lower > upper`.
    pub fn symmetric(bound: &[f64]) -> Result<Self, Error> {
        Self::new(bound.iter().map(|b| -b).collect(), bound.to_vec())
    }

    /// The lower bounds.
    pub fn lower(&self) -> &[f64] {
        &self.lower
    }

    /// The upper bounds.
    pub fn upper(&self) -> &[f64] {
        &self.upper
    }

    /// The number of inputs.
    pub fn len(&self) -> usize {
        self.lower.len()
    }

    /// Always false: construction rejects an empty box.
    pub fn is_empty(&self) -> bool {
        self.lower.is_empty()
    }

    /// Whether `u` lies in the box (sides included).
    pub fn contains(&self, u: &[f64]) -> bool {
        u.iter()
            .zip(self.lower.iter().zip(&self.upper))
            .all(|(&x, (&lo, &hi))| lo <= x && x <= hi)
    }

    /// Clips `u` to the box, entry by entry: the closest point of the box.
    pub fn clip(&self, u: &mut [f64]) {
        for (x, (&lo, &hi)) in u.iter_mut().zip(self.lower.iter().zip(&self.upper)) {
            *x = x.clamp(lo, hi);
        }
    }
}

/// The box sides as the dense QP takes them: empty slices without limits.
fn sides(limits: Option<&InputLimits>) -> (&[f64], &[f64]) {
    match limits {
        Some(limits) => (&limits.lower, &limits.upper),
        None => (&[], &[]),
    }
}

/// Applies the input limits `limits` (if any) to the command `u` that `law`
/// computed from `u_no` and described in the workspace's report (module docs,
/// SPEC 10): no change inside the box, else the bounded QP, else the least
/// shortfall; and, without a box, resolves targets of the law that contradict
/// each other the same way. `u` stays finite and in the box.
pub(crate) fn enforce(
    limits: Option<&InputLimits>,
    law: &impl CorrectiveLaw,
    outputs: &ConstraintOutputs,
    u_no: &[f64],
    sampling_interval: f64,
    workspace: &mut Workspace,
    u: &mut [f64],
) {
    let (report, control) = workspace.limit_parts();
    let outside = limits.is_some_and(|limits| !limits.contains(u));
    let contradiction = report.source == CommandSource::LeastShortfall;
    if !outside && !contradiction {
        return;
    }
    report.saturated = outside;
    // Whatever is recomputed here stays in the box, if there is one: a
    // contradiction resolved without it could leave it (found by fuzzing a
    // CBF-QP whose least-shortfall command sat inside a box of width zero).
    let (lower, upper) = sides(limits);
    let mut buffers = std::mem::take(control.limit_buffers());
    let b = &mut buffers;
    let l = outputs.len();
    // The law's bounds: targets in K, pseudo inputs under u_c outside it.
    b.bounds.copy_from_slice(&report.targets);
    b.rows.clear();
    b.in_rows.fill(false);
    for i in 0..l {
        if report.is_active[i] {
            b.rows.push(i);
            b.in_rows[i] = true;
        }
    }
    b.law_command.copy_from_slice(u);
    // The law's targets contradict each other without the box: relax at once.
    let mut missed = limits.is_none();
    let mut relaxed = false;
    // The largest bound that still keeps the law's guarantee (SPEC 10.2), for
    // when the law's own target cannot be given.
    let relax = |i: usize, bound: f64| {
        law.guaranteeing_target(outputs, i, sampling_interval)
            .map_or(bound, |t| t.max(bound))
    };
    loop {
        if !missed {
            missed = !bounded(control, report, outputs, u_no, b, lower, upper);
        }
        if missed && !relaxed {
            relaxed = true;
            let mut changed = false;
            for &i in &b.rows {
                let bound = relax(i, b.bounds[i]);
                changed |= bound != b.bounds[i];
                b.bounds[i] = bound;
            }
            if changed {
                missed = !bounded(control, report, outputs, u_no, b, lower, upper);
            }
        }
        if missed {
            least_shortfall(control, report, outputs, u_no, b, lower, upper);
        }
        let before = b.rows.len();
        for i in 0..l {
            if report.is_unenforced[i] || b.in_rows[i] {
                continue;
            }
            // Raised beyond its tolerance? One pass over the row; the plain
            // residual decides far from the tolerance.
            let bound = b.bounds[i];
            let pass = RowPass::new(outputs, i, &b.candidate, bound);
            let tolerance = pass.tolerance(outputs, i, bound);
            let raised = if pass.decides(tolerance) {
                pass.plain > tolerance
            } else {
                residual(outputs, i, &b.candidate, bound) > tolerance
            };
            if !raised {
                continue;
            }
            let z = outputs.pseudo_input(i, &b.candidate);
            match law.constraint_target(outputs, i, z, sampling_interval) {
                TargetQuery::NoCorrection => continue,
                TargetQuery::Unknown => {}
                TargetQuery::Target(case, target) => {
                    b.bounds[i] = if relaxed { relax(i, target) } else { target };
                    report.cases[i] = case;
                    report.is_active[i] = true;
                    report.active.push(i);
                }
            }
            b.rows.push(i);
            b.in_rows[i] = true;
        }
        if b.rows.len() == before {
            break;
        }
    }
    u.copy_from_slice(&b.candidate);
    report.shortfall.fill(0.0);
    let short = missed && record_shortfall(outputs, &b.rows, &b.bounds, u, &mut report.shortfall);
    report.source = match (limits.is_some(), short, b.rows.is_empty()) {
        (true, true, _) => CommandSource::TargetsMissed,
        (true, false, true) => CommandSource::Clipped,
        (true, false, false) => CommandSource::BoundedQuadraticProgram,
        (false, true, _) => CommandSource::LeastShortfall,
        (false, false, _) => CommandSource::QuadraticProgram,
    };
    for i in 0..l {
        if report.is_active[i] {
            report.targets[i] = b.bounds[i];
        } else if !report.is_unenforced[i] {
            report.targets[i] = outputs.pseudo_input(i, u);
        }
    }
    *control.limit_buffers() = buffers;
}

/// The QP (16) with the box over `R` into `b.candidate`, exact on its active rows
/// (the dense QP, warm-started from the last sample's active set); false when no
/// command in the box meets the bounds, or the solve did not settle.
fn bounded(
    control: &mut CorrectiveControl,
    report: &mut Report,
    outputs: &ConstraintOutputs,
    u_no: &[f64],
    b: &mut LimitBuffers,
    lower: &[f64],
    upper: &[f64],
) -> bool {
    if b.rows.is_empty() {
        b.candidate.copy_from_slice(u_no);
        clip_to(lower, upper, &mut b.candidate);
        return true;
    }
    let problem = QpProblem {
        halfspaces: outputs,
        hard: &b.rows,
        soft: &[],
        bounds: &b.bounds,
        lower,
        upper,
        nominal: u_no,
    };
    match control.qp().solve(&problem, true, &mut b.candidate) {
        Ok(QpOutcome::Solved) => true,
        Ok(QpOutcome::IterationLimit) => {
            report.iteration_limit = true;
            false
        }
        _ => false,
    }
}

/// The least-shortfall command over `R` (SPEC 10.2) into `b.candidate`: the
/// constraints inside their invariant sets keep their bounds where the box can
/// hold them all, the others miss theirs by the least total missing force, the
/// closest command to `u_no` among those; all are missed least when the box
/// cannot hold those inside. Without any solution (an overflow), the law's
/// command clipped to the box.
fn least_shortfall(
    control: &mut CorrectiveControl,
    report: &mut Report,
    outputs: &ConstraintOutputs,
    u_no: &[f64],
    b: &mut LimitBuffers,
    lower: &[f64],
    upper: &[f64],
) {
    b.hard.clear();
    b.soft.clear();
    for &i in &b.rows {
        if inside_invariant_set(outputs, i) {
            b.hard.push(i);
        } else {
            b.soft.push(i);
        }
    }
    let mut outcome = Ok(QpOutcome::Infeasible);
    for attempt in 0..2 {
        if attempt == 1 {
            b.soft.append(&mut b.hard);
        }
        let problem = QpProblem {
            halfspaces: outputs,
            hard: &b.hard,
            soft: &b.soft,
            bounds: &b.bounds,
            lower,
            upper,
            nominal: u_no,
        };
        if b.soft.is_empty() {
            // Every row inside: the hard rows alone are the bounded QP that
            // failed; all of them are missed least.
            continue;
        }
        outcome = control.qp().solve(&problem, false, &mut b.candidate);
        if outcome != Ok(QpOutcome::Infeasible) {
            break;
        }
    }
    match outcome {
        Ok(QpOutcome::Solved | QpOutcome::Inexact) => {}
        Ok(QpOutcome::IterationLimit) => report.iteration_limit = true,
        _ => b.candidate.copy_from_slice(&b.law_command),
    }
    clip_to(lower, upper, &mut b.candidate);
}

/// Clips `u` to the box `lower <= u <= upper` (no box: empty slices).
fn clip_to(lower: &[f64], upper: &[f64], u: &mut [f64]) {
    for (x, (&lo, &hi)) in u.iter_mut().zip(lower.iter().zip(upper)) {
        *x = x.clamp(lo, hi);
    }
}

/// A set of constraints that the box cannot brake at their `gamma` together
/// (SPEC 10.3).
#[derive(Clone, Debug, PartialEq)]
pub struct UnreachableBraking {
    /// The constraints, ascending: one alone, or several whose boundaries meet on
    /// the admissible set (a corner or edge).
    pub constraints: Vec<usize>,
    /// The largest `theta` such that some command in the box gives every one of
    /// them `z_i <= theta gamma_i`; below 1 here, `<= 0` when the box cannot even
    /// hold them at `z_i <= 0`.
    pub scale: f64,
    /// `theta gamma_i` for each of them, in the order of `constraints`: the
    /// largest `|gamma_i|` reachable with the others scaled alike.
    pub reachable_gammas: Vec<f64>,
}

/// The result of [`crate::LinearConstraints::braking_reachability`].
#[derive(Clone, Debug, PartialEq)]
pub struct BrakingReachability {
    /// Every set checked: each constraint alone, then the sets whose boundaries
    /// meet on the admissible set.
    pub checked: Vec<Vec<usize>>,
    /// The sets that cannot brake at their `gamma` inside the box.
    pub unreachable: Vec<UnreachableBraking>,
    /// Per constraint, a `gamma` the box can give in every checked set: its own
    /// when it is in no unreachable set, else `gamma_i` times the smallest scale
    /// of those sets, `(1 - PROPOSAL_MARGIN)`; `None` when that scale is `<= 0`
    /// (no braking at all is reachable) or the result is below
    /// [`crate::MIN_GAMMA_MAGNITUDE`].
    pub proposed_gammas: Vec<Option<f64>>,
}

impl BrakingReachability {
    /// True when every checked set can brake at its `gamma`.
    pub fn is_reachable(&self) -> bool {
        self.unreachable.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::laws::{Case, GuaranteeLoss};

    #[test]
    fn limits_are_validated() {
        assert!(InputLimits::new(vec![-1.0, f64::NEG_INFINITY], vec![1.0, 2.0]).is_ok());
        assert!(InputLimits::new(vec![0.0], vec![0.0]).is_ok());
        assert_eq!(
            InputLimits::new(vec![], vec![]),
            Err(Error::Empty {
                what: "input limits"
            })
        );
        assert!(matches!(
            InputLimits::new(vec![0.0, 0.0], vec![1.0]),
            Err(Error::DimensionMismatch {
                expected: 2,
                got: 1,
                ..
            })
        ));
        for (lo, hi) in [
            (1.0, -1.0),
            (f64::NAN, 1.0),
            (0.0, f64::NAN),
            (f64::INFINITY, f64::INFINITY),
            (f64::NEG_INFINITY, f64::NEG_INFINITY),
        ] {
            assert!(
                matches!(
                    InputLimits::new(vec![0.0, lo], vec![1.0, hi]),
                    Err(Error::InvalidInputLimits { input: 1, .. })
                ),
                "[{lo}, {hi}]"
            );
        }
        assert!(InputLimits::symmetric(&[-1.0]).is_err());
    }

    #[test]
    fn clip_and_contains() {
        let limits = InputLimits::new(vec![-1.0, f64::NEG_INFINITY], vec![2.0, 0.0]).unwrap();
        assert!(limits.contains(&[2.0, -1e300]));
        assert!(!limits.contains(&[2.5, 0.0]));
        let mut u = [3.0, 5.0];
        limits.clip(&mut u);
        assert_eq!(u, [2.0, 0.0]);
    }

    use crate::{
        ChatteringReductionLaw, InvarianceFilter, LinearConstraint, LinearConstraints, StandardLaw,
        Workspace,
    };
    use nalgebra::DMatrix;

    /// `q'' = u` (unit mass) against the wall `q <= 0`, `gamma = -18`.
    fn wall_1d() -> LinearConstraints {
        let wall = LinearConstraint::new(vec![1.0], 0.0, -18.0);
        LinearConstraints::cartesian_robot(&DMatrix::identity(1, 1), &[wall]).unwrap()
    }

    /// 1 cm from the wall at 1 m/s: `Phi(gamma) = -0.01 + 1/36 > 0`, case 1 of
    /// (26) and the activation of (13): both laws ask for `z = gamma = -18`.
    const OUTSIDE: [f64; 2] = [-0.01, 1.0];

    #[test]
    fn a_box_exactly_enough_changes_nothing_bit_for_bit() {
        let limits = InputLimits::symmetric(&[18.0]).unwrap();
        for law in 0..2 {
            let run = |limits: Option<InputLimits>| {
                let mut filter: InvarianceFilter<_, Box<dyn CorrectiveLaw>> =
                    InvarianceFilter::new(
                        wall_1d(),
                        if law == 0 {
                            Box::new(StandardLaw::new()) as Box<dyn CorrectiveLaw>
                        } else {
                            Box::new(ChatteringReductionLaw::new())
                        },
                    )
                    .unwrap();
                filter.set_input_limits(limits).unwrap();
                let u = filter.step(&OUTSIDE, &[100.0], 1e-3).unwrap().to_vec();
                (u, filter.report().clone())
            };
            let (free, free_report) = run(None);
            let (limited, report) = run(Some(limits.clone()));
            assert_eq!(free, [-18.0]);
            assert_eq!(limited[0].to_bits(), free[0].to_bits());
            assert_eq!(report.command_source(), free_report.command_source());
            assert_eq!(report.targets(), free_report.targets());
            assert!(!report.input_saturated());
            // The state is outside the invariant set: the box meets the target,
            // but no law promises h <= 0 from there.
            assert_eq!(
                report.guarantee_loss(0),
                Some(GuaranteeLoss::OutsideInvariantSet)
            );
            assert!(!report.guarantee_holds());
        }
    }

    #[test]
    fn a_box_not_enough_gives_the_least_shortfall_and_says_so() {
        // |u| <= 10 cannot give z = u = -18: the closest is u = -10, 8 short.
        let mut filter = InvarianceFilter::new(wall_1d(), StandardLaw::new())
            .unwrap()
            .with_input_limits(InputLimits::symmetric(&[10.0]).unwrap())
            .unwrap();
        let u = filter.step(&OUTSIDE, &[100.0], 1e-3).unwrap().to_vec();
        let report = filter.report();
        assert!((u[0] + 10.0).abs() < 1e-9, "{u:?}");
        assert!(u[0] >= -10.0);
        assert_eq!(report.command_source(), CommandSource::TargetsMissed);
        assert!(
            (report.shortfall()[0] - 8.0).abs() < 1e-6,
            "{:?}",
            report.shortfall()
        );
        assert!(report.input_saturated());
        assert!(!report.guarantee_holds());
        assert_eq!(report.active(), &[0]);
        // The step at a time bounds the command the same way.
        let at = filter
            .step_at(2.5, &OUTSIDE, &[100.0], 1e-3)
            .unwrap()
            .to_vec();
        assert_eq!(at, u);
        assert_eq!(
            filter.report().command_source(),
            CommandSource::TargetsMissed
        );
    }

    #[test]
    fn the_novel_laws_one_step_braking_is_relaxed_to_z_c1_when_the_box_cannot_give_it() {
        // y = -0.00255, y' = 0.3 inside the invariant set of gamma = -18; 100 N
        // would leave it within one step: case 2b, target min(z_c1, z_c2) with
        // z_c2 = -y'/T_A = -300 and z_c1 = y'^2 / (2 y) = -17.647.
        let x = [-0.00255, 0.3];
        let mut filter = InvarianceFilter::new(wall_1d(), ChatteringReductionLaw::new())
            .unwrap()
            .with_input_limits(InputLimits::symmetric(&[18.0]).unwrap())
            .unwrap();
        let u = filter.step(&x, &[100.0], 1e-3).unwrap().to_vec();
        let report = filter.report();
        assert_eq!(report.cases()[0], Case::Case2b);
        let z_c1 = 0.09 / (2.0 * -0.00255);
        assert!((u[0] - z_c1).abs() < 1e-12, "{u:?} against {z_c1}");
        assert_eq!(
            report.command_source(),
            CommandSource::BoundedQuadraticProgram
        );
        assert!(report.guarantee_holds() && report.max_shortfall() == 0.0);
        assert!((report.targets()[0] - z_c1).abs() < 1e-12);
        // Braking at z_c1 keeps the output below zero for ever.
        assert!(crate::invariance_function(&x, u[0]) <= 1e-15);
        // The standard law has no such relaxation: gamma is its target.
        let mut standard = InvarianceFilter::new(wall_1d(), StandardLaw::new())
            .unwrap()
            .with_input_limits(InputLimits::symmetric(&[10.0]).unwrap())
            .unwrap();
        standard.step(&OUTSIDE, &[100.0], 1e-3).unwrap();
        assert_eq!(
            standard.report().command_source(),
            CommandSource::TargetsMissed
        );
    }

    #[test]
    fn a_nominal_command_outside_the_box_is_clipped_and_reported() {
        // Far from the wall and at rest: no correction, the nominal 100 is clipped.
        let mut filter = InvarianceFilter::new(wall_1d(), ChatteringReductionLaw::new())
            .unwrap()
            .with_input_limits(InputLimits::new(vec![-5.0], vec![50.0]).unwrap())
            .unwrap();
        let u = filter.step(&[-10.0, 0.0], &[100.0], 1e-3).unwrap().to_vec();
        assert_eq!(u, [50.0]);
        let report = filter.report();
        assert_eq!(report.command_source(), CommandSource::Clipped);
        assert!(report.input_saturated() && report.guarantee_holds());
        assert_eq!(report.targets(), &[50.0]);
        // Inside the box again: pass-through, not saturated.
        filter.step(&[-10.0, 0.0], &[20.0], 1e-3).unwrap();
        assert_eq!(filter.report().command_source(), CommandSource::PassThrough);
        assert!(!filter.report().input_saturated());
    }

    /// Unit masses on two axes; the wall `q1 <= 0` and the floor `q2 >= -1`.
    fn wall_and_floor() -> LinearConstraints {
        let planes = [
            LinearConstraint::new(vec![1.0, 0.0], 0.0, -18.0),
            LinearConstraint::new(vec![0.0, -1.0], -1.0, -18.0),
        ];
        LinearConstraints::cartesian_robot(&DMatrix::identity(2, 2), &planes).unwrap()
    }

    /// Standard invariance control that does not answer the filter's question.
    struct Opaque(StandardLaw);

    impl CorrectiveLaw for Opaque {
        fn name(&self) -> &'static str {
            "opaque"
        }
        fn correct(
            &mut self,
            outputs: &ConstraintOutputs,
            u_no: &[f64],
            sampling_interval: f64,
            workspace: &mut Workspace,
            u: &mut [f64],
        ) -> Result<(), Error> {
            self.0
                .correct(outputs, u_no, sampling_interval, workspace, u)
        }
    }

    #[test]
    fn the_bounded_qp_meets_the_target_exactly_and_asks_the_law_about_raised_rows() {
        // The law brakes axis 1 to -18; axis 2 asks for 200 N away from the floor,
        // 50 allowed. The floor's pseudo input rises from -200 to -50.
        let x = [-0.01, 0.0, 1.0, 0.0];
        let box50 = InputLimits::symmetric(&[50.0, 50.0]).unwrap();
        let mut filter = InvarianceFilter::new(wall_and_floor(), StandardLaw::new())
            .unwrap()
            .with_input_limits(box50.clone())
            .unwrap();
        let u = filter.step(&x, &[100.0, 200.0], 1e-3).unwrap().to_vec();
        assert_eq!(u, [-18.0, 50.0]);
        let report = filter.report();
        assert_eq!(
            report.command_source(),
            CommandSource::BoundedQuadraticProgram
        );
        assert_eq!(report.active(), &[0]);
        // Axis 1 starts outside its invariant set; the floor is inside its own.
        assert_eq!(
            report.guarantee_loss(0),
            Some(GuaranteeLoss::OutsideInvariantSet)
        );
        assert_eq!(report.guarantee_loss(1), None);
        assert_eq!(report.max_shortfall(), 0.0);
        // A law that cannot say keeps the floor at -200, which the box cannot
        // give: the slack QP, with the floor's shortfall of 150.
        let mut opaque = InvarianceFilter::new(wall_and_floor(), Opaque(StandardLaw::new()))
            .unwrap()
            .with_input_limits(box50)
            .unwrap();
        let u = opaque.step(&x, &[100.0, 200.0], 1e-3).unwrap().to_vec();
        let report = opaque.report();
        assert_eq!(report.command_source(), CommandSource::TargetsMissed);
        assert!(
            (u[0] + 18.0).abs() < 1e-6 && (u[1] - 50.0).abs() < 1e-9,
            "{u:?}"
        );
        assert!(
            (report.shortfall()[1] - 150.0).abs() < 1e-3,
            "{:?}",
            report.shortfall()
        );
        assert!(report.shortfall()[0] < 1e-6);
    }

    #[test]
    fn limits_of_the_wrong_length_are_refused_and_the_old_ones_kept() {
        let mut filter = InvarianceFilter::new(wall_and_floor(), StandardLaw::new()).unwrap();
        let one = InputLimits::symmetric(&[1.0]).unwrap();
        assert!(matches!(
            filter.set_input_limits(Some(one)),
            Err(Error::DimensionMismatch {
                what: "input limits",
                expected: 2,
                got: 1
            })
        ));
        assert!(filter.input_limits().is_none());
    }
}
