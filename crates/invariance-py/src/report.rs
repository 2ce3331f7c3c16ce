//! The one place where the library's per-sample [`Report`] becomes a Python
//! object: a snapshot taken on request, so that a step pays nothing for it.

use invariance_control::{GuaranteeLoss, Report};
use numpy::PyArray1;
use pyo3::prelude::*;

/// What the law did at the last sample.
#[pyclass(name = "Report", module = "invariance_control", frozen)]
pub struct PyReport {
    active: Vec<usize>,
    unenforced: Vec<usize>,
    cases: Vec<&'static str>,
    targets: Vec<f64>,
    command_source: &'static str,
    is_fallback: bool,
    rounds: usize,
    guarantee_holds: bool,
    input_saturated: bool,
    shortfall: Vec<f64>,
    outside_invariant_set: Vec<bool>,
    guarantee_loss: Vec<Option<&'static str>>,
}

/// The label of a [`GuaranteeLoss`] in Python.
fn loss_label(loss: GuaranteeLoss) -> &'static str {
    match loss {
        GuaranteeLoss::Unenforced => "unenforced",
        GuaranteeLoss::Missed => "missed",
        GuaranteeLoss::OutsideInvariantSet => "outside",
        GuaranteeLoss::ModelErrorExceeded => "model_error",
    }
}

impl From<&Report> for PyReport {
    fn from(report: &Report) -> Self {
        Self {
            active: report.active().to_vec(),
            unenforced: report.unenforced().to_vec(),
            cases: report.cases().iter().map(|case| case.label()).collect(),
            targets: report.targets().to_vec(),
            command_source: report.command_source().label(),
            is_fallback: report.command_source().is_fallback(),
            rounds: report.rounds(),
            guarantee_holds: report.guarantee_holds(),
            input_saturated: report.input_saturated(),
            shortfall: report.shortfall().to_vec(),
            outside_invariant_set: report.outside_invariant_set().to_vec(),
            guarantee_loss: (0..report.cases().len())
                .map(|i| report.guarantee_loss(i).map(loss_label))
                .collect(),
        }
    }
}

#[pymethods]
impl PyReport {
    /// The active set K: indices of the corrected constraints, in the order the
    /// law added them.
    #[getter]
    fn active(&self) -> Vec<usize> {
        self.active.clone()
    }

    /// Constraints that needed a correction the command does not enforce (a
    /// near-zero row whose correction would be enormous), as the library reports
    /// them.
    #[getter]
    fn unenforced(&self) -> Vec<usize> {
        self.unenforced.clone()
    }

    /// The case of every constraint: "none", "1", "2a", "2b", "3a", "3b" (the
    /// cases of (26)), "boundary" (standard law), "lookahead" (Euler law) or
    /// "barrier" (CBF-QP).
    #[getter]
    fn cases(&self) -> Vec<&'static str> {
        self.cases.clone()
    }

    /// The target pseudo input z_c of every constraint: the corrective value for
    /// active constraints, the pseudo input under the final command otherwise.
    #[getter]
    fn targets<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.targets)
    }

    /// How the command was computed: "nominal" (no correction), "pinv"
    /// (corrective control (17)), "qp" (the QP (16) fallback), "shortfall" (the
    /// least-shortfall command of contradictory targets), "cbf_qp" (the CBF-QP
    /// baseline's own QP, its normal path), "override" (a decorator law's
    /// command), and with input limits
    /// "clip" (the command clipped, nothing to correct), "qp_box" (the QP (16)
    /// with the box) or "missed" (no command in the box meets the targets; see
    /// `shortfall`).
    #[getter]
    fn command_source(&self) -> &'static str {
        self.command_source
    }

    /// True when a fallback computed the command (Assumption 5 or 7 failed, or the
    /// targets contradict each other); false for the CBF-QP's own QP.
    #[getter]
    fn is_fallback(&self) -> bool {
        self.is_fallback
    }

    /// Rounds of the active-set iteration (28) that added constraints.
    #[getter]
    fn rounds(&self) -> usize {
        self.rounds
    }

    /// Whether the law's guarantee holds for every constraint at this sample:
    /// false for an unenforced row, a missed target (contradictory targets, the
    /// input limits, an overriding law) or a constraint outside its invariant
    /// set. With a declared model error the claim covers every plant within the
    /// bound, and nothing beyond it.
    #[getter]
    fn guarantee_holds(&self) -> bool {
        self.guarantee_holds
    }

    /// Whether the input limits changed the command at this sample.
    #[getter]
    fn input_saturated(&self) -> bool {
        self.input_saturated
    }

    /// Per constraint, how far its pseudo input is above its target because the
    /// input limits could not give it (zeros otherwise, or empty before a step).
    #[getter]
    fn shortfall<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.shortfall)
    }

    /// Per constraint, whether it is outside its invariant set, Phi(gamma) > 0
    /// (case 1), at the outputs the law read.
    #[getter]
    fn outside_invariant_set(&self) -> Vec<bool> {
        self.outside_invariant_set.clone()
    }

    /// Per constraint, why its guarantee does not hold at this sample:
    /// "unenforced", "missed", "outside" (its invariant set), "model_error"
    /// (the declared bound at the command exceeds the one the law ran on, SPEC
    /// 14.6), or None when it holds.
    #[getter]
    fn guarantee_loss(&self) -> Vec<Option<&'static str>> {
        self.guarantee_loss.clone()
    }

    fn __repr__(&self) -> String {
        format!(
            "Report(active={:?}, cases={:?}, targets={:?}, command_source={:?}, rounds={})",
            self.active, self.cases, self.targets, self.command_source, self.rounds
        )
    }
}
