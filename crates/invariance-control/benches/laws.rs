//! Per-sample cost of every law on the paper's plant (SPEC 8), at states with no,
//! one and two active constraints, with the CBF-QP baseline at the same states in
//! the same run. One sample is `InvarianceFilter::step`: evaluating the four
//! linear constraints and running the law.
//!
//! `cargo bench -p invariance-control --bench laws`

mod common;

use common::{
    allocations, checked_filter, criterion, paper_model, paper_samples, paper_samples_case_b,
    CountingAllocator, Sample, T_A,
};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use invariance_control::{
    Case, CbfQpLaw, ChatteringReductionLaw, CorrectiveLaw, EulerLookAheadLaw, InvarianceFilter,
    LinearConstraints, SmoothBrakingLaw, StandardLaw,
};
use std::hint::black_box;

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

/// Measures one law at one sample, after checking its active count and counting
/// its allocations per step (zero required).
fn bench_law<L: CorrectiveLaw + 'static>(c: &mut Criterion, group: &str, law: L, sample: &Sample) {
    let filter = checked_filter(paper_model(), law, sample);
    bench_filter(c, group, filter, sample);
}

/// [`bench_law`] without the check of the active count, for the smooth-braking
/// law: its barrier bound may bind at states where the sample's count (that of
/// the invariance laws) does not.
fn bench_filter<L: CorrectiveLaw + 'static>(
    c: &mut Criterion,
    group: &str,
    mut filter: InvarianceFilter<LinearConstraints, L>,
    sample: &Sample,
) {
    let name = label(filter.law());
    let before = allocations();
    for _ in 0..100 {
        black_box(
            filter
                .step(&sample.x, &sample.u_no, T_A)
                .expect("valid step"),
        );
    }
    let per_step = (allocations() - before) as f64 / 100.0;
    eprintln!(
        "allocations per step: {name} at {}: {per_step}",
        sample.label
    );
    // Every law, the CBF-QP on the dense QP included, allocates nothing.
    assert_eq!(per_step, 0.0, "{name} allocates at {}", sample.label);
    c.benchmark_group(group)
        .bench_function(BenchmarkId::new(name, sample.label), |b| {
            b.iter(|| {
                black_box(
                    filter
                        .step(black_box(&sample.x), black_box(&sample.u_no), T_A)
                        .expect("valid step")[0],
                )
            })
        });
}

/// The law's name, with `cbf_qp_reused` for the CBF-QP filter that keeps its
/// solver.
fn label<L: CorrectiveLaw + 'static>(law: &L) -> &'static str {
    let any: &dyn std::any::Any = law;
    match any.downcast_ref::<CbfQpLaw>() {
        Some(cbf) if cbf.reuses_solver() => "cbf_qp_reused",
        _ => law.name(),
    }
}

fn paper_plant(c: &mut Criterion) {
    for sample in paper_samples() {
        // Just beyond the boundary the novel law is in case 1.
        let filter = checked_filter(paper_model(), ChatteringReductionLaw::new(), &sample);
        let report = filter.report();
        assert!(report
            .active()
            .iter()
            .all(|&i| report.cases()[i] == Case::Case1));
        bench_law(c, "paper_plant", StandardLaw::new(), &sample);
        bench_law(c, "paper_plant", EulerLookAheadLaw::new(), &sample);
        bench_law(c, "paper_plant", ChatteringReductionLaw::new(), &sample);
        bench_smooth(c, &sample);
        bench_law(c, "paper_plant", CbfQpLaw::default(), &sample);
        bench_law(
            c,
            "paper_plant",
            CbfQpLaw::default().reusing_solver(),
            &sample,
        );
    }
    // The novel law's most expensive branch (C1 and C2), against the baseline at
    // the same states.
    for sample in paper_samples_case_b() {
        let filter = checked_filter(paper_model(), ChatteringReductionLaw::new(), &sample);
        let report = filter.report();
        for &i in report.active() {
            assert!(
                matches!(report.cases()[i], Case::Case2b | Case::Case3b),
                "{}: {:?}",
                sample.label,
                report.cases()
            );
        }
        bench_law(c, "paper_plant", ChatteringReductionLaw::new(), &sample);
        bench_smooth(c, &sample);
        bench_law(c, "paper_plant", CbfQpLaw::default(), &sample);
    }
}

/// The smooth-braking law with the default pole, the CBF-QP's, at one sample.
fn bench_smooth(c: &mut Criterion, sample: &Sample) {
    let mut filter =
        InvarianceFilter::new(paper_model(), SmoothBrakingLaw::default()).expect("valid filter");
    filter
        .step(&sample.x, &sample.u_no, T_A)
        .expect("valid step");
    eprintln!(
        "smooth at {}: active {:?}, cases {:?}",
        sample.label,
        filter.report().active(),
        filter.report().cases()
    );
    bench_filter(c, "paper_plant", filter, sample);
}

criterion_group! {
    name = benches;
    config = criterion();
    targets = paper_plant
}
criterion_main!(benches);
