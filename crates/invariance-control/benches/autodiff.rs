//! The automatic-differentiation path against the analytic paths on the same
//! problem: the paper's plant (SPEC 8) as `AutoDiffConstraints` (generic `f`, `G`,
//! `h`, Lie derivatives by nested dual numbers), as `LinearConstraints` (rows
//! `c^T F^j` precomputed) and as `AnalyticConstraints` (closures by hand). Measured:
//! the model evaluation alone, and a whole sample with the novel law at the
//! corner state (two active).
//!
//! `cargo bench -p invariance-control --bench autodiff`

mod common;

use common::{criterion, paper_model, paper_samples, GAMMA, T_A};
use criterion::{criterion_group, criterion_main, Criterion};
use invariance_control::{
    AutoDiffConstraints, ChatteringReductionLaw, ConstraintModel, ConstraintOutputs,
    ControlAffineSystem, InvarianceFilter, RelativeDegreeSearch, Scalar,
};
use invariance_fixtures::paper::{analytic_model, PaperPlanes, START};
use std::hint::black_box;

/// `M q'' = u`, `M = 15 kg I3`, state `(q, q')`.
struct CartesianRobot;

impl ControlAffineSystem for CartesianRobot {
    fn state_dim(&self) -> usize {
        6
    }
    fn input_dim(&self) -> usize {
        3
    }
    fn drift<D: Scalar>(&self, x: &[D], f: &mut [D]) {
        for j in 0..3 {
            f[j] = x[3 + j];
            f[3 + j] = D::from(0.0);
        }
    }
    fn input_field<D: Scalar>(&self, _x: &[D], k: usize, g: &mut [D]) {
        g.fill(D::from(0.0));
        g[3 + k] = D::from(1.0 / 15.0);
    }
}

fn autodiff_model() -> AutoDiffConstraints<CartesianRobot, PaperPlanes> {
    AutoDiffConstraints::new(
        CartesianRobot,
        PaperPlanes,
        &[GAMMA; 4],
        &START,
        RelativeDegreeSearch::default(),
    )
    .expect("valid model")
}

fn assert_same(a: &ConstraintOutputs, b: &ConstraintOutputs) {
    for i in 0..a.len() {
        let pairs = a.xi(i).iter().zip(b.xi(i)).chain(a.a(i).iter().zip(b.a(i)));
        for (p, q) in pairs {
            assert!((p - q).abs() <= 1e-12, "constraint {i}: {p} vs {q}");
        }
        assert!((a.b(i) - b.b(i)).abs() <= 1e-12);
    }
}

fn bench_model<M: ConstraintModel>(c: &mut Criterion, name: &str, model: M, x: &[f64]) {
    let mut out = model.outputs().expect("valid outputs");
    let mut data = model.new_data();
    c.benchmark_group("autodiff_evaluate")
        .bench_function(name, |b| {
            b.iter(|| {
                model
                    .evaluate(black_box(x), &mut data, &mut out)
                    .expect("valid state");
                black_box(out.b(0))
            })
        });
}

fn bench_step<M: ConstraintModel>(c: &mut Criterion, name: &str, model: M) {
    let sample = &paper_samples()[2];
    let mut filter = InvarianceFilter::new(model, ChatteringReductionLaw::new()).expect("valid");
    filter
        .step(&sample.x, &sample.u_no, T_A)
        .expect("valid step");
    assert_eq!(filter.report().active().len(), 2);
    c.benchmark_group("autodiff_step_novel_two")
        .bench_function(name, |b| {
            b.iter(|| {
                black_box(
                    filter
                        .step(black_box(&sample.x), black_box(&sample.u_no), T_A)
                        .expect("valid step")[0],
                )
            })
        });
}

fn paths(c: &mut Criterion) {
    let x = paper_samples()[2].x.clone();
    let reference = {
        let model = paper_model();
        let mut out = model.outputs().expect("valid outputs");
        model.evaluate(&x, &mut (), &mut out).expect("valid state");
        out
    };
    let mut out = reference.clone();
    autodiff_model()
        .evaluate(&x, &mut (), &mut out)
        .expect("valid state");
    assert_same(&reference, &out);
    analytic_model()
        .evaluate(&x, &mut (), &mut out)
        .expect("valid state");
    assert_same(&reference, &out);
    bench_model(c, "autodiff", autodiff_model(), &x);
    bench_model(c, "analytic", analytic_model(), &x);
    bench_model(c, "linear", paper_model(), &x);
    bench_step(c, "autodiff", autodiff_model());
    bench_step(c, "analytic", analytic_model());
    bench_step(c, "linear", paper_model());
}

criterion_group! {
    name = benches;
    config = criterion();
    targets = paths
}
criterion_main!(benches);
