//! Problems shared by the benchmarks: the paper's plant (SPEC 8) and its samples,
//! the seeded generator and the counting allocator (all from `invariance-fixtures`,
//! re-exported under the names the benches use), random planes on chains of
//! integrators and the criterion settings.

#![allow(dead_code, unused_imports)] // each bench uses a part

use criterion::Criterion;
use invariance_control::{
    ConstraintModel, CorrectiveLaw, InvarianceFilter, LinearConstraint, LinearConstraints,
};
use invariance_fixtures::paper::{linear_model, Variant};
pub use invariance_fixtures::paper::{
    samples as paper_samples, samples_case_b as paper_samples_case_b, Sample, GAMMA, T_A,
};
pub use invariance_fixtures::{allocations, CountingAllocator, SplitMix64 as SplitMix};
use nalgebra::DMatrix;
use std::time::Duration;

/// Short runs: the machine is shared, and medians of 1 s of samples are stable
/// enough for ratios of 10 and more.
pub fn criterion() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_millis(400))
        .measurement_time(Duration::from_millis(1200))
        .sample_size(40)
        .noise_threshold(0.05)
}

/// The paper's plant `M q'' = u`, `M = 15 kg I3`, with the planes of variant h1,
/// all with `gamma = -18` (SPEC 8), as linear constraints.
pub fn paper_model() -> LinearConstraints {
    linear_model(Variant::H1)
}

/// A filter at `sample`, checked to have the expected number of active
/// constraints, so the bench measures what its name says.
pub fn checked_filter<M: ConstraintModel, L: CorrectiveLaw>(
    model: M,
    law: L,
    sample: &Sample,
) -> InvarianceFilter<M, L> {
    let mut filter = InvarianceFilter::new(model, law).expect("valid filter");
    let u = filter
        .step(&sample.x, &sample.u_no, T_A)
        .expect("valid step")
        .to_vec();
    assert!(u.iter().all(|v| v.is_finite()));
    let active = filter.report().active().len();
    assert_eq!(
        active,
        sample.active,
        "law {} at {}: active {:?}, cases {:?}",
        filter.law().name(),
        sample.label,
        filter.report().active(),
        filter.report().cases()
    );
    filter
}

/// `m` chains of `r` integrators, `q^(r) = u`, state `x = (q, q', ..., q^(r-1))`
/// (`n = r m`), with `l` planes `n_i^T q + c_i <= 0`, all of relative degree `r`.
///
/// The first `active` planes are the coordinate planes `q_i <= delta_r` (with the
/// state at `q = 0`, moving towards them at `q' = 0.3`, and `u_no = 50` pushing);
/// the other `l - active` have random unit normals (fixed seed) at distance 1 to 2
/// from the origin, so a few constraints are active and most are far.
pub fn integrator_chains(
    r: usize,
    m: usize,
    l: usize,
    active: usize,
) -> (LinearConstraints, Sample) {
    assert!(active <= m && active <= l);
    let n = r * m;
    let mut f = DMatrix::zeros(n, n);
    for k in 0..r - 1 {
        f.view_mut((k * m, (k + 1) * m), (m, m))
            .fill_with_identity();
    }
    let mut b = DMatrix::zeros(n, m);
    b.view_mut(((r - 1) * m, 0), (m, m)).fill_with_identity();
    // Distances at which the novel law and the CBF-QP both engage (checked).
    let delta = match r {
        1 => 0.01,
        2 => 0.003,
        _ => 0.037,
    };
    let mut rng = SplitMix::new(0x5EED_0000 + (r * 1000 + m * 10000 + l) as u64);
    let mut planes = Vec::with_capacity(l);
    for i in 0..l {
        let (normal, offset) = if i < active {
            let mut e = vec![0.0; m];
            e[i] = 1.0;
            (e, -delta)
        } else {
            (rng.unit_vector(m), -(1.0 + rng.unit()))
        };
        let mut lifted = normal;
        lifted.resize(n, 0.0);
        planes.push(LinearConstraint::new(lifted, offset, GAMMA));
    }
    let model = LinearConstraints::new(&f, &b, &planes).expect("valid chains");
    let mut x = vec![0.0; n];
    if r >= 2 {
        x[m..2 * m].fill(0.3);
    }
    let sample = Sample {
        label: "chains",
        x,
        u_no: vec![50.0; m],
        active,
    };
    (model, sample)
}
