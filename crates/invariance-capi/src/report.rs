//! `IcReport`: what the law did at a filter's last sample, read through accessors
//! (a view into the filter: valid while the filter lives, updated by every step).

use invariance_control::{Case, CommandSource, GuaranteeLoss, Report};

use crate::args::{exact_mut, handle_ref, slice_mut, write_out, Handle};
use crate::status::{guard, CError, IcStatus};

/// The report of a filter's last sample.
pub enum IcReport {}

/// What an `IcReport` pointer points to: the report inside its filter.
pub(crate) struct ReportView(*const Report);

impl Handle for ReportView {
    const TAG: u64 = 0x4943_5245_504f_5201;
    const NAME: &'static str = "IcReport";
}

impl ReportView {
    /// A view of nothing yet; [`ReportView::point_at`] aims it at its filter's report.
    pub(crate) fn empty() -> Self {
        Self(std::ptr::null())
    }

    /// Aims the view at `report`, which lives as long as the filter that owns both.
    pub(crate) fn point_at(&mut self, report: &Report) {
        self.0 = report;
    }
}

/// Which branch of a law a constraint fell in (the library's `Case`): the cases
/// of (26), the standard law's boundary activation, the Euler look-ahead, a
/// binding barrier condition.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IcCase {
    /// No correction.
    None = 0,
    /// `Phi_k(gamma) > 0`: outside the invariant set.
    Case1 = 1,
    /// Leaves the invariant set within one step; `Phi_k(0) <= 0`.
    Case2a = 2,
    /// Leaves the invariant set within one step; `Phi_k(0) > 0`.
    Case2b = 3,
    /// Crosses zero between the samples; `Phi_k(0) <= 0`.
    Case3a = 4,
    /// Crosses zero between the samples; `Phi_k(0) > 0`.
    Case3b = 5,
    /// Standard law: `Phi_k(gamma) >= 0` and `z > gamma`.
    Boundary = 6,
    /// Euler look-ahead law.
    LookAhead = 7,
    /// CBF-QP or smooth braking: the barrier condition binds.
    Barrier = 8,
}

impl From<Case> for IcCase {
    fn from(case: Case) -> Self {
        match case {
            Case::None => IcCase::None,
            Case::Case1 => IcCase::Case1,
            Case::Case2a => IcCase::Case2a,
            Case::Case2b => IcCase::Case2b,
            Case::Case3a => IcCase::Case3a,
            Case::Case3b => IcCase::Case3b,
            Case::Boundary => IcCase::Boundary,
            Case::LookAhead => IcCase::LookAhead,
            Case::Barrier => IcCase::Barrier,
        }
    }
}

/// How the command of a sample was computed (the library's `CommandSource`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IcCommandSource {
    /// No active constraint: the nominal command passed through.
    PassThrough = 0,
    /// Corrective control (17) through the pseudo-inverse of `A_K`.
    PseudoInverse = 1,
    /// The QP (16): Assumption 5 or 7 failed.
    QuadraticProgram = 2,
    /// Contradictory targets: the least-shortfall command (SPEC 6a.2); the
    /// constraints inside their invariant sets keep their targets, the others
    /// miss theirs least (see the shortfall).
    LeastShortfall = 3,
    /// Input limits: the nominal command clipped to the box.
    Clipped = 4,
    /// Input limits: the QP (16) with the box, every target met.
    BoundedQuadraticProgram = 5,
    /// Input limits: no command in the box meets every target (see the shortfall).
    TargetsMissed = 6,
    /// A decorator law replaced the inner law's command.
    Overridden = 7,
    /// The CBF-QP baseline's own QP: its normal path, not a fallback.
    BarrierQuadraticProgram = 8,
}

/// Why a constraint's guarantee does not hold at a sample (the library's
/// `GuaranteeLoss`), or `IC_GUARANTEE_LOSS_NONE` when it holds.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IcGuaranteeLoss {
    /// The guarantee holds for this constraint.
    None = 0,
    /// Its row is zero or nearly so: it is left out of `K` (unenforced).
    Unenforced = 1,
    /// No command (inside the input limits, if any) meets its bound with the
    /// others': see the shortfall.
    Missed = 2,
    /// It is outside its invariant set, `Phi_i(gamma_i) > 0` (case 1).
    OutsideInvariantSet = 3,
    /// The declared model error bound at the command exceeds the bound the law
    /// ran on: its rounds did not settle (SPEC 14.6).
    ModelErrorExceeded = 4,
}

impl From<Option<GuaranteeLoss>> for IcGuaranteeLoss {
    fn from(loss: Option<GuaranteeLoss>) -> Self {
        match loss {
            None => IcGuaranteeLoss::None,
            Some(GuaranteeLoss::Unenforced) => IcGuaranteeLoss::Unenforced,
            Some(GuaranteeLoss::Missed) => IcGuaranteeLoss::Missed,
            Some(GuaranteeLoss::OutsideInvariantSet) => IcGuaranteeLoss::OutsideInvariantSet,
            Some(GuaranteeLoss::ModelErrorExceeded) => IcGuaranteeLoss::ModelErrorExceeded,
        }
    }
}

impl From<CommandSource> for IcCommandSource {
    fn from(source: CommandSource) -> Self {
        match source {
            CommandSource::PassThrough => IcCommandSource::PassThrough,
            CommandSource::PseudoInverse => IcCommandSource::PseudoInverse,
            CommandSource::QuadraticProgram => IcCommandSource::QuadraticProgram,
            CommandSource::LeastShortfall => IcCommandSource::LeastShortfall,
            CommandSource::Clipped => IcCommandSource::Clipped,
            CommandSource::BoundedQuadraticProgram => IcCommandSource::BoundedQuadraticProgram,
            CommandSource::TargetsMissed => IcCommandSource::TargetsMissed,
            CommandSource::Overridden => IcCommandSource::Overridden,
            CommandSource::BarrierQuadraticProgram => IcCommandSource::BarrierQuadraticProgram,
        }
    }
}

/// The library's case labels (`Case::label`) as C strings, indexed by [`IcCase`]:
/// literals, so that reading one allocates nothing; a unit test checks them
/// against the library's.
const CASE_LABELS: [&std::ffi::CStr; 9] = [
    c"none",
    c"1",
    c"2a",
    c"2b",
    c"3a",
    c"3b",
    c"boundary",
    c"lookahead",
    c"barrier",
];

/// The report behind a view.
///
/// # Safety
/// `report` is a view obtained from a filter that is alive (or is refused by the
/// checks).
unsafe fn report_of<'a>(report: *const IcReport) -> Result<&'a Report, CError> {
    // SAFETY: the caller's contract.
    let view = unsafe { handle_ref::<ReportView, _>(report, "report") }?;
    if view.0.is_null() {
        return Err(CError::new(
            IcStatus::WrongHandle,
            "report: not yet aimed at a filter",
        ));
    }
    // SAFETY: the view points into its filter, which the caller keeps alive.
    Ok(unsafe { &*view.0 })
}

/// Reads one scalar of a report into `out`.
///
/// # Safety
/// `report` as in [`report_of`]; `out` is writable.
unsafe fn scalar<T>(
    function: &str,
    report: *const IcReport,
    out: *mut T,
    read: impl FnOnce(&Report) -> T,
) -> IcStatus {
    guard(function, || {
        // SAFETY: the caller's contract.
        let report = unsafe { report_of(report) }?;
        // SAFETY: as above.
        unsafe { write_out(out, "out", read(report)) }
    })
}

/// The number of constraints the report covers (the length of its per-constraint
/// arrays).
///
/// # Safety
/// `report` is a live report view; `count` points to a writable `size_t`.
#[no_mangle]
pub unsafe extern "C" fn ic_report_constraint_count(
    report: *const IcReport,
    count: *mut usize,
) -> IcStatus {
    // SAFETY: the caller's contract.
    unsafe {
        scalar("ic_report_constraint_count", report, count, |r| {
            r.cases().len()
        })
    }
}

/// Copies a list of constraint indices (the active or the unenforced set) into
/// `indices` (capacity `capacity`) and its length into `*count`.
///
/// # Safety
/// `report` is a live report view; `indices` holds `capacity` writable `size_t`;
/// `count` is writable.
unsafe fn index_list(
    function: &str,
    report: *const IcReport,
    indices: *mut usize,
    capacity: usize,
    count: *mut usize,
    list: fn(&Report) -> &[usize],
) -> IcStatus {
    guard(function, || {
        // SAFETY: the caller's contract.
        let report = unsafe { report_of(report) }?;
        let list = list(report);
        crate::args::check_out(count, "count")?;
        if capacity < list.len() {
            return Err(CError::new(
                IcStatus::DimensionMismatch,
                format!(
                    "indices: capacity {capacity} is below the {} indices (a capacity of the \
                     constraint count always suffices)",
                    list.len()
                ),
            ));
        }
        // SAFETY: as above.
        let out = unsafe { slice_mut(indices, list.len(), "indices") }?;
        out.copy_from_slice(list);
        // SAFETY: as above.
        unsafe { write_out(count, "count", list.len()) }
    })
}

/// The active set `K` of the last sample, in the order its constraints were added:
/// `*count` indices into `indices` (capacity `capacity`; the constraint count
/// always suffices).
///
/// # Safety
/// `report` is a live report view; `indices` holds `capacity` writable `size_t`;
/// `count` points to a writable `size_t`.
#[no_mangle]
pub unsafe extern "C" fn ic_report_active(
    report: *const IcReport,
    indices: *mut usize,
    capacity: usize,
    count: *mut usize,
) -> IcStatus {
    // SAFETY: the caller's contract.
    unsafe {
        index_list(
            "ic_report_active",
            report,
            indices,
            capacity,
            count,
            Report::active,
        )
    }
}

/// The constraints that needed a correction their row could not give (a nearly
/// zero row, Assumption 5 fails there): the guarantee does not hold for them at
/// this sample. As `ic_report_active`.
///
/// # Safety
/// As `ic_report_active`.
#[no_mangle]
pub unsafe extern "C" fn ic_report_unenforced(
    report: *const IcReport,
    indices: *mut usize,
    capacity: usize,
    count: *mut usize,
) -> IcStatus {
    // SAFETY: the caller's contract.
    unsafe {
        index_list(
            "ic_report_unenforced",
            report,
            indices,
            capacity,
            count,
            Report::unenforced,
        )
    }
}

/// The case of every constraint (`len` = the constraint count).
///
/// # Safety
/// `report` is a live report view; `cases` holds `len` writable `IcCase`.
#[no_mangle]
pub unsafe extern "C" fn ic_report_cases(
    report: *const IcReport,
    cases: *mut IcCase,
    len: usize,
) -> IcStatus {
    guard("ic_report_cases", || {
        // SAFETY: the caller's contract.
        let report = unsafe { report_of(report) }?;
        // SAFETY: as above.
        let out = unsafe { exact_mut(cases, len, report.cases().len(), "cases") }?;
        for (o, c) in out.iter_mut().zip(report.cases()) {
            *o = (*c).into();
        }
        Ok(())
    })
}

/// Why the guarantee of every constraint does not hold at the last sample
/// (`IC_GUARANTEE_LOSS_NONE` where it holds; `len` = the constraint count).
///
/// # Safety
/// `report` is a live report view; `losses` holds `len` writable
/// `IcGuaranteeLoss`.
#[no_mangle]
pub unsafe extern "C" fn ic_report_guarantee_loss(
    report: *const IcReport,
    losses: *mut IcGuaranteeLoss,
    len: usize,
) -> IcStatus {
    guard("ic_report_guarantee_loss", || {
        // SAFETY: the caller's contract.
        let report = unsafe { report_of(report) }?;
        let count = report.cases().len();
        // SAFETY: as above.
        let out = unsafe { exact_mut(losses, len, count, "losses") }?;
        for (i, o) in out.iter_mut().enumerate() {
            *o = report.guarantee_loss(i).into();
        }
        Ok(())
    })
}

/// Copies one per-constraint array of a report.
///
/// # Safety
/// `report` is a live report view; `values` holds `len` writable doubles.
unsafe fn per_constraint(
    function: &str,
    report: *const IcReport,
    values: *mut f64,
    len: usize,
    read: fn(&Report) -> &[f64],
) -> IcStatus {
    guard(function, || {
        // SAFETY: the caller's contract.
        let report = unsafe { report_of(report) }?;
        let source = read(report);
        // SAFETY: as above.
        let out = unsafe { exact_mut(values, len, source.len(), "values") }?;
        out.copy_from_slice(source);
        Ok(())
    })
}

/// The target pseudo input `z_c,i` of every constraint: the corrective value for
/// active and unenforced constraints, the pseudo input under the final command
/// otherwise (`len` = the constraint count).
///
/// # Safety
/// `report` is a live report view; `targets` holds `len` writable doubles.
#[no_mangle]
pub unsafe extern "C" fn ic_report_targets(
    report: *const IcReport,
    targets: *mut f64,
    len: usize,
) -> IcStatus {
    // SAFETY: the caller's contract.
    unsafe { per_constraint("ic_report_targets", report, targets, len, Report::targets) }
}

/// The nominal pseudo inputs `z_no,i = a_i^T u_no + b_i` (8) of the last sample.
///
/// # Safety
/// `report` is a live report view; `values` holds `len` writable doubles.
#[no_mangle]
pub unsafe extern "C" fn ic_report_nominal_pseudo_inputs(
    report: *const IcReport,
    values: *mut f64,
    len: usize,
) -> IcStatus {
    // SAFETY: the caller's contract.
    unsafe {
        per_constraint(
            "ic_report_nominal_pseudo_inputs",
            report,
            values,
            len,
            Report::nominal_pseudo_inputs,
        )
    }
}

/// Per constraint, how far the command misses the bound the law set (SPEC 10.2),
/// in units of `y_i^(r_i)`; all zero unless the command source is
/// `IC_COMMAND_SOURCE_TARGETS_MISSED` or `IC_COMMAND_SOURCE_OVERRIDDEN`.
///
/// # Safety
/// `report` is a live report view; `shortfall` holds `len` writable doubles.
#[no_mangle]
pub unsafe extern "C" fn ic_report_shortfall(
    report: *const IcReport,
    shortfall: *mut f64,
    len: usize,
) -> IcStatus {
    // SAFETY: the caller's contract.
    unsafe {
        per_constraint(
            "ic_report_shortfall",
            report,
            shortfall,
            len,
            Report::shortfall,
        )
    }
}

/// The largest entry of the shortfall.
///
/// # Safety
/// `report` is a live report view; `value` points to a writable double.
#[no_mangle]
pub unsafe extern "C" fn ic_report_max_shortfall(
    report: *const IcReport,
    value: *mut f64,
) -> IcStatus {
    // SAFETY: the caller's contract.
    unsafe {
        scalar(
            "ic_report_max_shortfall",
            report,
            value,
            Report::max_shortfall,
        )
    }
}

/// How the command of the last sample was computed.
///
/// # Safety
/// `report` is a live report view; `source` points to a writable `IcCommandSource`.
#[no_mangle]
pub unsafe extern "C" fn ic_report_command_source(
    report: *const IcReport,
    source: *mut IcCommandSource,
) -> IcStatus {
    // SAFETY: the caller's contract.
    unsafe {
        scalar("ic_report_command_source", report, source, |r| {
            r.command_source().into()
        })
    }
}

/// True when the law's guarantee holds at this sample for every constraint:
/// nothing unenforced, no target missed (contradictory targets, the input
/// limits, an overriding command), every constraint inside its invariant set
/// (`ic_report_guarantee_loss` says which fails and why).
///
/// # Safety
/// `report` is a live report view; `holds` points to a writable bool.
#[no_mangle]
pub unsafe extern "C" fn ic_report_guarantee_holds(
    report: *const IcReport,
    holds: *mut bool,
) -> IcStatus {
    // SAFETY: the caller's contract.
    unsafe {
        scalar(
            "ic_report_guarantee_holds",
            report,
            holds,
            Report::guarantee_holds,
        )
    }
}

/// True when the filter's input limits changed the law's command at this sample.
///
/// # Safety
/// `report` is a live report view; `saturated` points to a writable bool.
#[no_mangle]
pub unsafe extern "C" fn ic_report_input_saturated(
    report: *const IcReport,
    saturated: *mut bool,
) -> IcStatus {
    // SAFETY: the caller's contract.
    unsafe {
        scalar(
            "ic_report_input_saturated",
            report,
            saturated,
            Report::input_saturated,
        )
    }
}

/// Rounds of the active-set iteration (28) that added constraints.
///
/// # Safety
/// `report` is a live report view; `rounds` points to a writable `size_t`.
#[no_mangle]
pub unsafe extern "C" fn ic_report_rounds(report: *const IcReport, rounds: *mut usize) -> IcStatus {
    // SAFETY: the caller's contract.
    unsafe { scalar("ic_report_rounds", report, rounds, Report::rounds) }
}

/// The short label of constraint `index`'s case (`"none"`, `"1"`, `"2a"`, `"2b"`,
/// `"3a"`, `"3b"`, `"boundary"`, `"lookahead"`, `"barrier"`), a static string.
///
/// # Safety
/// `report` is a live report view; `label` points to writable storage for a
/// pointer.
#[no_mangle]
pub unsafe extern "C" fn ic_report_case_label(
    report: *const IcReport,
    index: usize,
    label: *mut *const std::ffi::c_char,
) -> IcStatus {
    guard("ic_report_case_label", || {
        // SAFETY: the caller's contract.
        let report = unsafe { report_of(report) }?;
        let Some(case) = report.cases().get(index) else {
            return Err(CError::new(
                IcStatus::DimensionMismatch,
                format!(
                    "index {index} is out of range: the report has {} constraints",
                    report.cases().len()
                ),
            ));
        };
        let text = CASE_LABELS[IcCase::from(*case) as usize].as_ptr();
        // SAFETY: as above.
        unsafe { write_out(label, "label", text) }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every case, in the order of [`IcCase`]'s values.
    const CASES: [Case; 9] = [
        Case::None,
        Case::Case1,
        Case::Case2a,
        Case::Case2b,
        Case::Case3a,
        Case::Case3b,
        Case::Boundary,
        Case::LookAhead,
        Case::Barrier,
    ];

    #[test]
    fn the_c_case_labels_are_the_librarys_in_the_order_of_the_c_values() {
        for (i, case) in CASES.iter().enumerate() {
            assert_eq!(IcCase::from(*case) as usize, i);
            assert_eq!(CASE_LABELS[i].to_str().unwrap(), case.label());
        }
    }
}
