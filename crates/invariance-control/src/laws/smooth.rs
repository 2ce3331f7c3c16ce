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
//! added. The projection is a dense active-set method on at most `m` rows; where
//! it gives up (dependent rows, more than `m` rows binding at once) Clarabel
//! solves the same QP. The final command is recomputed by corrective control (17)
//! on the binding rows, which gives the same command and applies the library's
//! target checks ([`crate::TARGET_TOLERANCE`]).

use super::{correctable, Case, CorrectiveLaw, Workspace};
use crate::barrier::{barrier_bound, check_pole, DEFAULT_POLE};
use crate::corrective::{least_squares, CommandSource, ACTIVE_TOLERANCE};
use crate::error::Error;
use crate::laws::novel::corrective_pseudo_input;
use crate::outputs::ConstraintOutputs;
use crate::projection::HalfspaceProjection;
use crate::qp::project_onto_halfspaces;

/// The poles of the barrier bounds.
#[derive(Clone, Debug, PartialEq)]
enum Poles {
    Uniform(f64),
    PerConstraint(Vec<f64>),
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
        if self.projection.as_ref().map(|p| p.input_dim()) != Some(m) {
            self.projection = Some(HalfspaceProjection::new(m));
        }
        self.rows.clear();
        self.in_rows.fill(false);
    }
}

/// The smooth-braking law (module docs): the novel law's targets (26) capped by
/// the barrier bound of `(s + lambda)^r`, the binding constraints combined by the
/// inequality projection. Buffers are sized at the first call for a constraint
/// set; later calls allocate nothing unless Clarabel's fallback runs.
#[derive(Clone, Debug)]
pub struct SmoothBrakingLaw {
    poles: Poles,
    buffers: Buffers,
}

impl Default for SmoothBrakingLaw {
    /// One pole [`DEFAULT_POLE`] for every constraint, as the CBF-QP baseline.
    fn default() -> Self {
        Self {
            poles: Poles::Uniform(DEFAULT_POLE),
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
        check_pole("lambda", lambda)?;
        Ok(Self {
            poles: Poles::Uniform(lambda),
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
        if lambdas.is_empty() {
            return Err(Error::Empty { what: "poles" });
        }
        for &lambda in lambdas {
            check_pole("lambdas[i]", lambda)?;
        }
        Ok(Self {
            poles: Poles::PerConstraint(lambdas.to_vec()),
            buffers: Buffers::default(),
        })
    }

    /// The pole location `lambda_i` of constraint `i`; `None` when the poles were
    /// given per constraint and `i` is out of range.
    pub fn pole(&self, i: usize) -> Option<f64> {
        match &self.poles {
            Poles::Uniform(lambda) => Some(*lambda),
            Poles::PerConstraint(lambdas) => lambdas.get(i).copied(),
        }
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
        let xi = outputs.xi(i);
        let (case, novel) = corrective_pseudo_input(xi, outputs.gamma(i), z, sampling_interval);
        let barrier = barrier_bound(xi, self.pole(i).unwrap_or(DEFAULT_POLE));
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

    fn check_poles(&self, outputs: &ConstraintOutputs) -> Result<(), Error> {
        match &self.poles {
            Poles::PerConstraint(lambdas) if lambdas.len() != outputs.len() => {
                Err(Error::DimensionMismatch {
                    what: "poles",
                    expected: outputs.len(),
                    got: lambdas.len(),
                })
            }
            _ => Ok(()),
        }
    }
}

impl CorrectiveLaw for SmoothBrakingLaw {
    fn name(&self) -> &'static str {
        "smooth"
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
        self.check_poles(outputs)?;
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
        let mut qp = None;
        let mut gave_up = false;
        let mut rounds = 0;
        // The iteration (28) with the inequality projection: each round adds at
        // least one constraint, so at most l + 1 rounds.
        loop {
            let mut added = false;
            for i in 0..outputs.len() {
                if b.in_rows[i] || workspace.report().unenforced().contains(&i) {
                    continue;
                }
                let z = outputs.pseudo_input(i, u);
                let Some((case, target)) = self.target(outputs, i, z, sampling_interval) else {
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
            if !gave_up && projection.solve(outputs, u_no, &b.rows, &b.bounds, u) {
                continue;
            }
            // The dense method gave up (SPEC 9.4): Clarabel from here on.
            gave_up = true;
            qp = project_onto_halfspaces(outputs, u_no, &b.rows, &b.bounds);
            match &qp {
                Some(solution) => u.copy_from_slice(&solution.x),
                None => break,
            }
        }
        let outcome = if rounds == 0 {
            Ok(())
        } else if let Some(solution) = &qp {
            for (p, &i) in b.rows.iter().enumerate() {
                let rhs = b.bounds[i] - outputs.b(i);
                let tight = outputs.pseudo_input(i, &solution.x) - b.bounds[i]
                    >= -ACTIVE_TOLERANCE * (1.0 + rhs.abs());
                if solution.z[p] > solution.s[p] || tight {
                    workspace.activate(outputs, i, b.cases[i], b.bounds[i], b.entry[i], u_no);
                }
            }
            workspace
                .polish(outputs, u_no, &b.rows, &b.bounds, solution, u)
                .map(|()| workspace.set_command_source(CommandSource::QuadraticProgram))
        } else if gave_up {
            // Clarabel failed too (contradictory bounds): the least-squares last
            // resort over the rows the nominal command violates, as the CBF-QP.
            for &i in &b.rows {
                if outputs.pseudo_input(i, u_no) > b.bounds[i] {
                    workspace.activate(outputs, i, b.cases[i], b.bounds[i], b.entry[i], u_no);
                }
            }
            let report = workspace.report();
            if !report.active().is_empty() {
                least_squares(outputs, u_no, report.active(), report.targets(), u);
            }
            workspace.set_command_source(CommandSource::LeastSquares);
            if u.iter().all(|v| v.is_finite()) {
                Ok(())
            } else {
                Err(Error::CommandOverflow {
                    active: workspace.report().active().len(),
                })
            }
        } else {
            // The projection's binding rows, as equalities through (17): the same
            // command, with the target checks of corrective control.
            for &i in projection.binding() {
                workspace.activate(outputs, i, b.cases[i], b.bounds[i], b.entry[i], u_no);
            }
            workspace.correct_active(outputs, u_no, u)
        };
        b.projection = Some(projection);
        outcome?;
        workspace.report.rounds = rounds;
        workspace.finish(outputs, u);
        Ok(())
    }
}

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
        assert_eq!(SmoothBrakingLaw::default().pole(3), Some(DEFAULT_POLE));
    }
}
