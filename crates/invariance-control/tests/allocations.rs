//! After construction, a control step allocates nothing (issue: real time). A
//! counting global allocator records allocations made on this test's thread while
//! the filter runs the paper's plant into the upper-right corner, so that samples
//! with no, one and two active constraints are all covered.

use invariance_control::{
    AnalyticConstraints, AutoDiffConstraints, ChatteringReductionLaw, ConstraintFunctions,
    ConstraintModel, CorrectiveLaw, EulerLookAheadLaw, InvarianceFilter, LinearConstraint,
    LinearConstraints, MechanicalSystem, RelativeDegreeSearch, Scalar, StandardLaw,
};
use nalgebra::DMatrix;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // try_with: thread-local storage may be gone while a thread shuts down.
        let _ = COUNTING.try_with(|on| {
            if on.get() {
                let _ = COUNT.try_with(|c| c.set(c.get() + 1));
            }
        });
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = COUNTING.try_with(|on| {
            if on.get() {
                let _ = COUNT.try_with(|c| c.set(c.get() + 1));
            }
        });
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

const PLANES: [([f64; 3], f64); 4] = [
    ([-1.0, 0.0, 0.0], 0.57),
    ([0.0, -1.0, 0.0], 0.13),
    ([1.0, 0.0, 0.0], -0.70),
    ([0.86, 1.0, 0.0], -1.0),
];
const MASS: f64 = 15.0;

fn linear() -> LinearConstraints {
    let planes: Vec<_> = PLANES
        .iter()
        .map(|(n, c)| LinearConstraint::new(n.to_vec(), *c, -18.0))
        .collect();
    LinearConstraints::mechanical(&DMatrix::from_diagonal_element(3, 3, MASS), &planes).unwrap()
}

fn analytic() -> AnalyticConstraints {
    let mut set = AnalyticConstraints::new(6, 3).unwrap();
    for (n, c) in PLANES {
        set = set
            .with_constraint(2, -18.0, move |x, xi, a| {
                xi[0] = n[0] * x[0] + n[1] * x[1] + n[2] * x[2] + c;
                xi[1] = n[0] * x[3] + n[1] * x[4] + n[2] * x[5];
                for k in 0..3 {
                    a[k] = n[k] / MASS;
                }
                0.0
            })
            .unwrap();
    }
    set
}

struct Planes;
impl ConstraintFunctions for Planes {
    fn count(&self) -> usize {
        4
    }
    fn constraint<D: Scalar>(&self, i: usize, x: &[D]) -> D {
        let (n, c) = PLANES[i];
        x[0] * n[0] + x[1] * n[1] + x[2] * n[2] + c
    }
}

fn autodiff() -> AutoDiffConstraints<MechanicalSystem, Planes> {
    AutoDiffConstraints::new(
        MechanicalSystem::new(&DMatrix::from_diagonal_element(3, 3, MASS)).unwrap(),
        Planes,
        &[-18.0; 4],
        &[0.6, 0.15, 0.0, 0.0, 0.0, 0.0],
        RelativeDegreeSearch::default(),
    )
    .unwrap()
}

/// Drives the robot from the start towards a point beyond the corner of
/// `x1 <= 0.70` and the tilted plane; returns (allocations, max active count).
fn count_allocations(model: impl ConstraintModel, law: impl CorrectiveLaw) -> (usize, usize) {
    let mut filter = InvarianceFilter::new(model, law).unwrap();
    let mut x = [0.6, 0.15, 0.0, 0.0, 0.0, 0.0];
    let target = [0.80, 0.45, 0.0];
    let mut u_no = [0.0; 3];
    let mut u = [0.0; 3];
    let mut most_active = 0;
    COUNT.with(|c| c.set(0));
    for _ in 0..3000 {
        COUNTING.with(|on| on.set(true));
        for k in 0..3 {
            u_no[k] = 600.0 * (target[k] - x[k]) - 80.0 * x[3 + k];
        }
        let ok = match filter.step(&x, &u_no, 1e-3) {
            Ok(command) => {
                u.copy_from_slice(command);
                true
            }
            Err(_) => false,
        };
        let active = filter.report().active().len();
        let fallback = filter.report().command_source().is_fallback();
        COUNTING.with(|on| on.set(false));
        assert!(ok && !fallback);
        most_active = most_active.max(active);
        for k in 0..3 {
            let acc = u[k] / MASS;
            x[k] += 1e-3 * x[3 + k] + 0.5e-6 * acc;
            x[3 + k] += 1e-3 * acc;
        }
    }
    (COUNT.with(|c| c.get()), most_active)
}

#[test]
fn control_steps_do_not_allocate() {
    type Run = Box<dyn Fn() -> (usize, usize)>;
    let cases: Vec<(&str, Run)> = vec![
        (
            "linear/novel",
            Box::new(|| count_allocations(linear(), ChatteringReductionLaw::new())),
        ),
        (
            "linear/standard",
            Box::new(|| count_allocations(linear(), StandardLaw::new())),
        ),
        (
            "linear/euler",
            Box::new(|| count_allocations(linear(), EulerLookAheadLaw::new())),
        ),
        (
            "analytic/novel",
            Box::new(|| count_allocations(analytic(), ChatteringReductionLaw::new())),
        ),
        (
            "autodiff/novel",
            Box::new(|| count_allocations(autodiff(), ChatteringReductionLaw::new())),
        ),
    ];
    for (name, run) in cases {
        let (allocations, most_active) = run();
        assert_eq!(allocations, 0, "{name}: {allocations} allocations");
        assert!(
            most_active >= 2,
            "{name}: the corner was not reached ({most_active})"
        );
    }
}
