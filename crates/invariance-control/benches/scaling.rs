//! Cost per sample against the number of constraints `l`, with few active.
//!
//! * `l` = 4, 16, 64, 256, 1024 random planes on double integrators with
//!   `n/2 = m` = 3 and 7, three planes active (coordinate planes the state moves
//!   into), the others random and far;
//! * relative degree 1, 2, 3 on chains of integrators, `m = 3`, `l` = 16 and 256.
//!
//! The novel law and the CBF-QP baseline (a new solver per call, and one solver
//! kept and updated, `cbf_qp_reused`, in the first group) in the same run; every setup checks that
//! both have exactly three active constraints.
//!
//! `cargo bench -p invariance-control --bench scaling`

mod common;

use common::{checked_filter, criterion, integrator_chains, T_A};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use invariance_control::{CbfQpLaw, ChatteringReductionLaw, CorrectiveLaw};
use std::hint::black_box;

const ACTIVE: usize = 3;

fn bench_point<L: CorrectiveLaw + 'static>(
    c: &mut Criterion,
    group: &str,
    law: L,
    r: usize,
    m: usize,
    l: usize,
) {
    let any: &dyn std::any::Any = &law;
    let name = match any.downcast_ref::<CbfQpLaw>() {
        Some(cbf) if cbf.reuses_solver() => "cbf_qp_reused",
        _ => law.name(),
    };
    let (model, sample) = integrator_chains(r, m, l, ACTIVE);
    let mut filter = checked_filter(model, law, &sample);
    let mut g = c.benchmark_group(group);
    g.throughput(Throughput::Elements(l as u64));
    if name.starts_with("cbf_qp") && l >= 256 {
        // Milliseconds per call: criterion's minimum of 10 samples keeps it short.
        g.sample_size(10);
    }
    g.bench_function(BenchmarkId::new(name, l), |b| {
        b.iter(|| {
            black_box(
                filter
                    .step(black_box(&sample.x), black_box(&sample.u_no), T_A)
                    .expect("valid step")[0],
            )
        })
    });
    g.finish();
}

fn constraints(c: &mut Criterion) {
    for m in [3, 7] {
        let group = format!("scaling_m{m}");
        for l in [4, 16, 64, 256, 1024] {
            bench_point(c, &group, ChatteringReductionLaw::new(), 2, m, l);
            bench_point(c, &group, CbfQpLaw::default(), 2, m, l);
            bench_point(c, &group, CbfQpLaw::default().reusing_solver(), 2, m, l);
        }
    }
}

fn relative_degree(c: &mut Criterion) {
    for r in [1, 2, 3] {
        let group = format!("relative_degree_r{r}_m3");
        for l in [16, 256] {
            bench_point(c, &group, ChatteringReductionLaw::new(), r, 3, l);
            bench_point(c, &group, CbfQpLaw::default(), r, 3, l);
        }
    }
}

criterion_group! {
    name = benches;
    config = criterion();
    targets = constraints, relative_degree
}
criterion_main!(benches);
