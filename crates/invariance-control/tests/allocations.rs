//! After construction, a control step allocates nothing (issue: real time). The
//! counting global allocator of `invariance-fixtures` records allocations made on
//! this test's thread while the filter runs the paper's plant into the upper-right corner, so that samples
//! with no, one and two active constraints are all covered.

use invariance_control::{
    AutoDiffConstraints, CartesianRobotSystem, ChatteringReductionLaw, ConstraintModel,
    CorrectiveLaw, EulerLookAheadLaw, InputLimits, InvarianceFilter, RelativeDegreeSearch,
    SmoothBrakingLaw, StandardLaw,
};
use invariance_fixtures::allocations;
use invariance_fixtures::paper::{
    analytic_model as analytic, linear_model, mass_matrix, PaperPlanes, Variant, GAMMA, MASS, START,
};

invariance_fixtures::install_counting_allocator!();

fn autodiff() -> AutoDiffConstraints<CartesianRobotSystem, PaperPlanes> {
    AutoDiffConstraints::new(
        CartesianRobotSystem::new(&mass_matrix()).unwrap(),
        PaperPlanes,
        &[GAMMA; 4],
        &START,
        RelativeDegreeSearch::default(),
    )
    .unwrap()
}

/// Drives the robot from the start towards a point beyond the corner of
/// `x1 <= 0.70` and the tilted plane; returns (allocations, max active count).
fn count_allocations(model: impl ConstraintModel, law: impl CorrectiveLaw) -> (usize, usize) {
    count_allocations_with(model, law, None)
}

/// As [`count_allocations`], with input limits on the filter.
fn count_allocations_with(
    model: impl ConstraintModel,
    law: impl CorrectiveLaw,
    limits: Option<InputLimits>,
) -> (usize, usize) {
    let mut filter = InvarianceFilter::new(model, law).unwrap();
    filter.set_input_limits(limits).unwrap();
    let mut x = START;
    let target = [0.80, 0.45, 0.0];
    let mut u_no = [0.0; 3];
    let mut u = [0.0; 3];
    let mut most_active = 0;
    let mut count = 0;
    for _ in 0..3000 {
        let before = allocations();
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
        let saturated = filter.report().input_saturated();
        count += allocations() - before;
        assert!(ok && !fallback && !saturated);
        most_active = most_active.max(active);
        for k in 0..3 {
            let acc = u[k] / MASS;
            x[k] += 1e-3 * x[3 + k] + 0.5e-6 * acc;
            x[3 + k] += 1e-3 * acc;
        }
    }
    (count, most_active)
}

#[test]
fn control_steps_do_not_allocate() {
    type Run = Box<dyn Fn() -> (usize, usize)>;
    let cases: Vec<(&str, Run)> = vec![
        (
            "linear/novel",
            Box::new(|| {
                count_allocations(linear_model(Variant::H1), ChatteringReductionLaw::new())
            }),
        ),
        (
            "linear/standard",
            Box::new(|| count_allocations(linear_model(Variant::H1), StandardLaw::new())),
        ),
        (
            "linear/euler",
            Box::new(|| count_allocations(linear_model(Variant::H1), EulerLookAheadLaw::new())),
        ),
        (
            "linear/smooth",
            Box::new(|| count_allocations(linear_model(Variant::H1), SmoothBrakingLaw::default())),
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

#[test]
fn input_limits_that_the_command_stays_inside_allocate_nothing() {
    // This drive asks between 10 and 15 kN at its hardest sample (case 2b into
    // the corner; a 10 kN box binds, 15 kN does not): a 1 MN box never binds, and
    // checking it costs no allocation (SPEC 10; the samples a box changes are in
    // tests/qp_allocations.rs).
    let limits = InputLimits::symmetric(&[1e6; 3]).unwrap();
    let (allocations, most_active) = count_allocations_with(
        linear_model(Variant::H1),
        ChatteringReductionLaw::new(),
        Some(limits),
    );
    assert_eq!(allocations, 0);
    assert!(most_active >= 2);
}
