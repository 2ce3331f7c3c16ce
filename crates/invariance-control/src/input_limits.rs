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
//! the slack QP (SPEC 10.2) gives the command that misses them least, reported as
//! [`CommandSource::TargetsMissed`] with the shortfall per constraint
//! ([`crate::Report::shortfall`]): never silently, never a non-finite command.
//!
//! Whether the box can brake at `gamma` at all is decided before a run for linear
//! constraints without drift (`M q'' = u`, integrator chains) by
//! [`crate::LinearConstraints::braking_reachability`] (SPEC 10.3).
//!
//! A sample inside the box allocates nothing; a sample where the box changes a
//! command with constraints to respect builds a Clarabel problem and allocates
//! (as the QP fallback of SPEC 4.1 does).

use crate::corrective::{residual, CommandSource, ACTIVE_TOLERANCE, QP_TARGET_TOLERANCE};
use crate::error::Error;
use crate::laws::{Case, CorrectiveLaw, Report};
use crate::outputs::ConstraintOutputs;
use crate::qp::{
    bounded_projection, box_rows, slack_projection, BoundedProjection, Projection,
};
use crate::TARGET_TOLERANCE;
use nalgebra::{DMatrix, DVector};

/// Weight of the squared slacks in the slack QP (SPEC 10.2), against the squared
/// distance `||u - u_no||^2` of the command. Both terms are in units of force
/// squared (each slack is the missing force along its row, `sigma_i = shortfall_i
/// / ||a_i||`), so at the optimum the missing force is `||u - u_no|| / weight`
/// away from the least one the box allows: with `1e6`, a millinewton for a
/// command a kilonewton from the nominal one. Larger weights bring nothing the
/// interior-point solver can resolve (its tolerances are `1e-8` relative to the
/// data) and degrade its scaling.
pub const SLACK_WEIGHT: f64 = 1e6;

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

    /// Applies the box to the command `u` a law computed from `u_no` and
    /// described in `report` (module docs, SPEC 10): no change inside the box,
    /// else the bounded QP, else the slack QP. `u` stays finite and in the box.
    pub(crate) fn enforce(
        &self,
        law: &impl CorrectiveLaw,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        sampling_interval: f64,
        report: &mut Report,
        u: &mut [f64],
    ) {
        if self.contains(u) {
            return;
        }
        report.saturated = true;
        let l = outputs.len();
        // The law's bounds: targets in K, pseudo inputs under u_c outside it.
        let mut bounds = report.targets.clone();
        let unenforced = report.is_unenforced.clone();
        let enforced = |i: usize| !unenforced[i];
        let mut rows: Vec<usize> = (0..l).filter(|&i| report.is_active[i]).collect();
        let law_command = u.to_vec();
        let mut candidate = vec![0.0; u.len()];
        let mut missed = false;
        loop {
            if !missed {
                missed = !self.bounded(outputs, u_no, &rows, &bounds, &mut candidate);
            }
            if missed {
                match slack_projection(
                    outputs,
                    u_no,
                    &rows,
                    &bounds,
                    &self.lower,
                    &self.upper,
                    SLACK_WEIGHT,
                ) {
                    Some(x) => candidate.copy_from_slice(&x),
                    None => candidate.copy_from_slice(&law_command),
                }
                self.clip(&mut candidate);
            }
            let before = rows.len();
            for i in 0..l {
                if !enforced(i)
                    || rows.contains(&i)
                    || residual(outputs, i, &candidate, bounds[i]) <= 0.0
                {
                    continue;
                }
                let z = outputs.pseudo_input(i, &candidate);
                match law.constraint_target(outputs, i, z, sampling_interval) {
                    TargetQuery::NoCorrection => continue,
                    TargetQuery::Unknown => {}
                    TargetQuery::Target(case, target) => {
                        bounds[i] = target;
                        report.cases[i] = case;
                        report.targets[i] = target;
                        report.is_active[i] = true;
                        report.active.push(i);
                    }
                }
                rows.push(i);
            }
            if rows.len() == before {
                break;
            }
        }
        u.copy_from_slice(&candidate);
        report.source = match (missed, rows.is_empty()) {
            (true, _) => CommandSource::TargetsMissed,
            (false, true) => CommandSource::Clipped,
            (false, false) => CommandSource::BoundedQuadraticProgram,
        };
        for i in 0..l {
            if missed && enforced(i) {
                report.shortfall[i] = residual(outputs, i, u, bounds[i]).max(0.0);
            }
            if !report.is_active[i] && !report.is_unenforced[i] {
                report.targets[i] = outputs.pseudo_input(i, u);
            }
        }
    }

    /// The QP (16) with the box over `rows` into `u`, made exact on its binding
    /// rows where possible; false when no command in the box meets the bounds
    /// (or the solver failed).
    fn bounded(
        &self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        rows: &[usize],
        bounds: &[f64],
        u: &mut [f64],
    ) -> bool {
        if rows.is_empty() {
            u.copy_from_slice(u_no);
            self.clip(u);
            return true;
        }
        let qp = match bounded_projection(outputs, u_no, rows, bounds, &self.lower, &self.upper)
        {
            BoundedProjection::Solved(qp) => qp,
            BoundedProjection::Infeasible | BoundedProjection::Failed => return false,
        };
        let meets = |u: &[f64], relative: f64| {
            rows.iter().all(|&i| {
                residual(outputs, i, u, bounds[i])
                    <= relative * (1.0 + bounds[i].abs() + outputs.b(i).abs())
            })
        };
        if self.polish(outputs, u_no, rows, bounds, &qp, u) && meets(u, TARGET_TOLERANCE) {
            return true;
        }
        u.copy_from_slice(&qp.x);
        self.clip(u);
        meets(u, QP_TARGET_TOLERANCE)
    }

    /// The exact point of the bounded QP from Clarabel's: the inputs whose box
    /// side binds are fixed at it, and on the others the equality projection of
    /// `u_no` onto the binding constraint rows is taken (SPEC 10.1), through an
    /// SVD pseudo-inverse. False when it leaves the box or is not finite.
    fn polish(
        &self,
        outputs: &ConstraintOutputs,
        u_no: &[f64],
        rows: &[usize],
        bounds: &[f64],
        qp: &Projection,
        u: &mut [f64],
    ) -> bool {
        let m = u_no.len();
        let binds = |p: usize, excess: f64, rhs: f64| {
            qp.z[p] > qp.s[p] || excess >= -ACTIVE_TOLERANCE * (1.0 + rhs.abs())
        };
        u.copy_from_slice(u_no);
        let mut fixed = vec![false; m];
        for (p, side) in box_rows(&self.lower, &self.upper).iter().enumerate() {
            let j = side.input;
            let (bound, excess) = if side.upper {
                (self.upper[j], qp.x[j] - self.upper[j])
            } else {
                (self.lower[j], self.lower[j] - qp.x[j])
            };
            if binds(rows.len() + p, excess, bound) && !fixed[j] {
                fixed[j] = true;
                u[j] = bound;
            }
        }
        let binding: Vec<usize> = rows
            .iter()
            .enumerate()
            .filter(|&(p, &i)| {
                let rhs = bounds[i] - outputs.b(i);
                binds(p, outputs.pseudo_input(i, &qp.x) - bounds[i], rhs)
            })
            .map(|(_, &i)| i)
            .collect();
        let free: Vec<usize> = (0..m).filter(|&j| !fixed[j]).collect();
        if !binding.is_empty() && !free.is_empty() {
            let a = DMatrix::from_fn(binding.len(), free.len(), |p, c| {
                outputs.a(binding[p])[free[c]]
            });
            let rhs = DVector::from_fn(binding.len(), |p, _| {
                let i = binding[p];
                bounds[i] - outputs.pseudo_input(i, u)
            });
            let Some(step) = nalgebra::SVD::try_new(a, true, true, f64::EPSILON, 0)
                .and_then(|svd| {
                    let scale = svd.singular_values.max();
                    svd.solve(&rhs, scale * 1e-9).ok()
                })
            else {
                return false;
            };
            for (c, &j) in free.iter().enumerate() {
                u[j] += step[c];
            }
        }
        u.iter().all(|x| x.is_finite()) && self.contains(u)
    }
}

/// What a law answers when the input limits ask it about one constraint at a
/// pseudo input ([`CorrectiveLaw::constraint_target`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TargetQuery {
    /// The law cannot say: the filter bounds the constraint by its pseudo input
    /// under the law's command.
    Unknown,
    /// No correction is needed at that pseudo input.
    NoCorrection,
    /// A correction is needed: the case and the target `z_c,i`.
    Target(Case, f64),
}

impl From<Option<(Case, f64)>> for TargetQuery {
    fn from(target: Option<(Case, f64)>) -> Self {
        match target {
            Some((case, target)) => TargetQuery::Target(case, target),
            None => TargetQuery::NoCorrection,
        }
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
            Err(Error::DimensionMismatch { expected: 2, got: 1, .. })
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
}
