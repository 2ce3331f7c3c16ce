//! The whole `paper-fig3` scenario (SPEC 8) as one benchmark: every variant and
//! every law of `scenarios/paper-fig3.toml`, 60 s at 1 kHz each, with the plant
//! simulation, the inter-sample monitor and the metrics. Beside it, the novel law
//! and the CBF-QP baseline (pole `-20 rad/s`, the library's default) alone over the
//! three variants, so their ratio covers a whole closed-loop run, and the
//! unfiltered loop (`nominal`) for the cost of simulation and metrics alone.
//!
//! `cargo bench -p invariance-sim --bench paper_fig3`

use criterion::{criterion_group, criterion_main, Criterion};
use invariance_control::{ParameterValue, DEFAULT_POLE};
use invariance_sim::{LawSpec, Scenario};
use std::hint::black_box;
use std::time::Duration;

fn scenario() -> Scenario {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/paper-fig3.toml"
    );
    Scenario::from_path(path).expect("the paper scenario parses")
}

/// Runs `laws` on every variant; returns the sum of the maxima of the violation so
/// the work cannot be optimised away.
fn run(scenario: &Scenario, laws: &[LawSpec]) -> f64 {
    let mut simulation = scenario.simulation().expect("valid simulation");
    let mut total = 0.0;
    for variant in scenario.variants() {
        let mut monitor = scenario.monitor(&variant).expect("valid monitor");
        for law in laws {
            let mut controller = scenario.controller(&variant, law).expect("valid law");
            let trace = simulation
                .run(&mut controller, monitor.as_mut(), &mut |_| {})
                .expect("the run completes");
            total += trace.metrics().max_violation;
        }
    }
    total
}

fn paper_fig3(c: &mut Criterion) {
    let scenario = scenario();
    let laws = scenario.laws().to_vec();
    eprintln!(
        "paper-fig3: {} variants, laws {:?}",
        scenario.variants().len(),
        laws.iter().map(LawSpec::name).collect::<Vec<_>>()
    );
    let mut group = c.benchmark_group("paper_fig3");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(100))
        .measurement_time(Duration::from_secs(5));
    group.bench_function("scenario_all_laws", |b| {
        b.iter(|| black_box(run(&scenario, &laws)))
    });
    for name in ["unfiltered", "novel"] {
        let law: Vec<LawSpec> = laws.iter().filter(|l| l.name() == name).cloned().collect();
        assert_eq!(law.len(), 1, "the scenario lists the law {name} once");
        group.bench_function(format!("{name}_all_variants"), |b| {
            b.iter(|| black_box(run(&scenario, &law)))
        });
    }
    for (name, reuse_solver) in [
        ("cbf_qp_all_variants", false),
        ("cbf_qp_reused_all_variants", true),
    ] {
        let cbf = [LawSpec::with_arguments(
            "cbf_qp",
            vec![
                ("lambda".to_string(), ParameterValue::Number(DEFAULT_POLE)),
                (
                    "reuse_solver".to_string(),
                    ParameterValue::Flag(reuse_solver),
                ),
            ],
        )];
        group.bench_function(name, |b| b.iter(|| black_box(run(&scenario, &cbf))));
    }
    group.finish();
}

criterion_group!(benches, paper_fig3);
criterion_main!(benches);
