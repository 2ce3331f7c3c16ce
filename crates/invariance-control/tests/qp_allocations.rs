//! After construction, no path of a sample allocates (issue 26, section 2): the
//! samples the input limits change (the bounded QP of SPEC 10.1 and the least
//! shortfall of 10.2), the QP fallback of corrective control (SPEC 4.1), the
//! least shortfall of contradictory targets, the CBF-QP baseline and the smooth
//! law's projection all run on the dense QP in buffers sized when the filter and
//! its limits are built. The counting allocator of `invariance-fixtures` counts
//! the allocations made on this test's thread during the samples; every test also
//! checks that the path it is about was taken.

use invariance_control::{
    AnalyticConstraints, CbfQpLaw, ChatteringReductionLaw, CommandSource, ConstraintModel,
    CorrectiveLaw, InputLimits, InvarianceFilter, LinearConstraint, LinearConstraints,
    SmoothBrakingLaw, StandardLaw,
};
use invariance_fixtures::allocations;
use invariance_fixtures::paper::{linear_model, Variant, MASS, START};
use nalgebra::DMatrix;
use std::collections::BTreeSet;

invariance_fixtures::install_counting_allocator!();

/// Drives the paper's robot from the start towards a point beyond the corner of
/// `x1 <= 0.70` and the tilted plane (PD 600 / 80, 3 s at 1 kHz) through a
/// filter built with `limits`; returns the allocations during the samples and
/// the command sources seen.
fn drive(
    model: impl ConstraintModel,
    law: impl CorrectiveLaw,
    limits: Option<InputLimits>,
) -> (usize, BTreeSet<&'static str>) {
    let mut filter = InvarianceFilter::new(model, law).unwrap();
    filter.set_input_limits(limits).unwrap();
    let mut x = START;
    let target = [0.80, 0.45, 0.0];
    let mut u_no = [0.0; 3];
    let mut u = [0.0; 3];
    let mut sources = BTreeSet::new();
    let mut count = 0;
    for _ in 0..3000 {
        for k in 0..3 {
            u_no[k] = 600.0 * (target[k] - x[k]) - 80.0 * x[3 + k];
        }
        let before = allocations();
        let ok = filter.step_into(&x, &u_no, 1e-3, &mut u).is_ok();
        count += allocations() - before;
        assert!(ok);
        sources.insert(filter.report().command_source().label());
        for k in 0..3 {
            let acc = u[k] / MASS;
            x[k] += 1e-3 * x[3 + k] + 0.5e-6 * acc;
            x[3 + k] += 1e-3 * acc;
        }
    }
    (count, sources)
}

#[test]
fn samples_the_input_limits_change_allocate_nothing() {
    // Boxes of 2 kN (it binds in the corner where the novel law brakes in one
    // step: the bounded QP), 500 N (one wall at gamma needs 270 N, the acute
    // corner 810 N), 200 N and 20 N (below what gamma alone needs: the relaxed
    // targets and the least shortfall), every law.
    let laws: [fn() -> Box<dyn CorrectiveLaw>; 4] = [
        || Box::new(ChatteringReductionLaw::new()),
        || Box::new(StandardLaw::new()),
        || Box::new(SmoothBrakingLaw::default()),
        || Box::new(CbfQpLaw::default()),
    ];
    for make in laws {
        let name = make().name();
        let mut seen = BTreeSet::new();
        for bound in [2e3, 500.0, 200.0, 20.0] {
            let limits = InputLimits::symmetric(&[bound; 3]).unwrap();
            let (count, sources) = drive(linear_model(Variant::H3), make(), Some(limits));
            assert_eq!(
                count, 0,
                "{name}, {bound} N: {count} allocations, {sources:?}"
            );
            seen.extend(sources);
        }
        // The standard law's gamma fits 500 N and not 200 N: it takes the
        // bounded QP on the way to the least shortfall only.
        assert!(
            seen.contains("qp_box") || name == "standard",
            "{name}: {seen:?}"
        );
        assert!(seen.contains("missed"), "{name}: {seen:?}");
    }
}

#[test]
fn the_qp_fallback_and_the_cbf_qp_allocate_nothing() {
    // Duplicated planes: Assumption 7 fails, the QP (16) gives the command.
    let mut planes = invariance_fixtures::paper::constraints(Variant::H1);
    planes.push(planes[2].clone());
    let mass = DMatrix::from_diagonal_element(3, 3, MASS);
    let model = LinearConstraints::cartesian_robot(&mass, &planes).unwrap();
    let (count, sources) = drive(model.clone(), ChatteringReductionLaw::new(), None);
    assert_eq!(count, 0, "{sources:?}");
    assert!(sources.contains("qp"), "{sources:?}");
    let (count, sources) = drive(model, CbfQpLaw::default(), None);
    assert_eq!(count, 0, "{sources:?}");
    assert!(sources.contains("cbf_qp"), "{sources:?}");
    let (count, sources) = drive(
        linear_model(Variant::H1),
        CbfQpLaw::default().reusing_solver(),
        None,
    );
    assert_eq!(count, 0, "{sources:?}");
}

/// Two opposite walls on one axis, both outside their invariant sets: their
/// targets contradict each other at every sample.
fn opposite_walls() -> AnalyticConstraints {
    let mut model = AnalyticConstraints::new(2, 1).unwrap();
    for sign in [1.0, -1.0] {
        model = model
            .with_constraint(2, -1.0, move |x, xi, a| {
                xi[0] = 0.01 + 0.0 * x[0];
                xi[1] = 1.0;
                a[0] = sign;
                0.0
            })
            .unwrap();
    }
    model
}

#[test]
fn contradictory_targets_allocate_nothing() {
    for law in [
        Box::new(ChatteringReductionLaw::new()) as Box<dyn CorrectiveLaw>,
        Box::new(StandardLaw::new()),
        Box::new(SmoothBrakingLaw::default()),
        Box::new(CbfQpLaw::default()),
    ] {
        let name = law.name();
        let mut filter = InvarianceFilter::new(opposite_walls(), law).unwrap();
        let mut u = [0.0];
        let before = allocations();
        for k in 0..100 {
            // Within (-1, 1): both walls active for the standard law too.
            let u_no = [(k as f64 - 50.0) * 0.01];
            filter.step_into(&[0.0, 0.0], &u_no, 1e-3, &mut u).unwrap();
            assert_eq!(
                filter.report().command_source(),
                CommandSource::LeastShortfall,
                "{name}"
            );
        }
        assert_eq!(allocations() - before, 0, "{name}");
    }
    // The same with a box: the least shortfall inside it.
    let wall = LinearConstraint::new(vec![1.0], 0.0, -1.0);
    let model =
        LinearConstraints::cartesian_robot(&DMatrix::identity(1, 1), std::slice::from_ref(&wall))
            .unwrap();
    let mut filter = InvarianceFilter::new(model, ChatteringReductionLaw::new())
        .unwrap()
        .with_input_limits(InputLimits::symmetric(&[1e-3]).unwrap())
        .unwrap();
    let before = allocations();
    for _ in 0..100 {
        filter.step(&[-0.01, 1.0], &[10.0], 1e-3).unwrap();
        assert_eq!(
            filter.report().command_source(),
            CommandSource::TargetsMissed
        );
    }
    assert_eq!(allocations() - before, 0);
}
