//! One full filter sample on `scenarios/panda-obstacles.toml` (428 constraints: 8
//! link spheres against 50 obstacles, 14 joint position and 14 velocity limits):
//! `InvarianceFilter::step`, that is the dynamics update (kinematics, `M(q)`, its
//! Cholesky factor, the bias), every constraint's row and curvature term, the law
//! and the corrective command, for the novel law and for the CBF-QP baseline
//! (`lambda = 20 rad/s`) in the same run, without input limits, at the sample of a
//! 3 s unbounded run of the novel law with the most active constraints, so the law
//! corrects; and the novel law inside the URDF effort box (the scenario's default)
//! at the busiest sample of a 3 s run inside the box whose command the box
//! changed, so the bounded QP of SPEC 10.1 runs; the smooth law (default pole) at
//! the same two states, and both laws without the box at the state inside it.
//! The group `panda_obstacles_pieces` splits the full
//! sample at the same states into the constraint model's evaluation alone
//! (kinematics, dynamics and the 428 rows) and the law with the box
//! enforcement alone (an `OutputFilter` on the outputs of that state), so that
//! the two parts can be compared with the full sample of the same run.
//!
//! The unbounded busy state, its nominal command and the scenario's constraint
//! set are written to `target/panda-obstacles-sample.json`, from which
//! `crates/invariance-capi/benches/capi.rs` (Rust and the C API) and
//! `python/benchmarks/panda_obstacles.py` (Python) time the same sample.
//!
//! For counts of instructions, which a shared machine disturbs far less than
//! times: with `PANDA_BENCH_CALLS=N` and `PANDA_BENCH_ENTRY=group/name` the bench
//! makes the same setup, then runs that entry's call `N` times outside criterion
//! and nothing else, in `counted_calls`, so that a counter of instructions
//! confined to it gives the instructions per call.
//!
//! `cargo bench -p invariance-sim --bench panda`

use criterion::{criterion_group, criterion_main, Criterion};
use invariance_control::{build_law, ConstraintModel, OutputFilter, ParameterValue};
use invariance_sim::simulation::DynFilter;
use invariance_sim::{Controller, LawSpec, Scenario, Variant};
use std::hint::black_box;

fn scenario() -> Scenario {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/panda-obstacles.toml"
    );
    Scenario::from_path(path).unwrap_or_else(|e| panic!("{e}"))
}

/// The state, nominal command and number of active constraints of the busiest
/// sample of the first 3 s with the novel law: unbounded, or inside the effort box
/// among the samples the box changed.
fn busy_sample(scenario: &Scenario, effort_limited: bool) -> (Vec<f64>, Vec<f64>, usize) {
    let variant = &scenario.variants()[0];
    let mut simulation = scenario.simulation().unwrap_or_else(|e| panic!("{e}"));
    simulation.end_time = 3.0;
    let mut controller = scenario
        .controller(variant, &LawSpec::of("novel"))
        .unwrap_or_else(|e| panic!("{e}"));
    if let (Controller::Filter(filter), false) = (&mut controller, effort_limited) {
        filter
            .set_input_limits(None)
            .unwrap_or_else(|e| panic!("{e}"));
    }
    let mut monitor = scenario.monitor(variant).unwrap_or_else(|e| panic!("{e}"));
    let trace = simulation
        .run(&mut controller, monitor.as_mut(), &mut |_| {})
        .unwrap_or_else(|e| panic!("{e}"));
    let (l, n, m) = (trace.constraints, trace.state_dim, trace.input_dim);
    let (k, active) = (0..trace.samples())
        .filter(|&k| !effort_limited || trace.saturated[k])
        .map(|k| {
            (
                k,
                trace.active[k * l..(k + 1) * l]
                    .iter()
                    .filter(|a| **a)
                    .count(),
            )
        })
        .max_by_key(|(_, a)| *a)
        .unwrap_or((0, 0));
    (
        trace.state[k * n..(k + 1) * n].to_vec(),
        trace.u_no[k * m..(k + 1) * m].to_vec(),
        active,
    )
}

/// Writes the busy unbounded state, its nominal command and the scenario's
/// constraint set (module docs) for the benches of the bindings.
fn write_sample(x: &[f64], u_no: &[f64]) {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let text = std::fs::read_to_string(format!("{root}/scenarios/panda-obstacles.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    let file: toml::Value = toml::from_str(&text).unwrap_or_else(|e| panic!("{e}"));
    let constraints = file["constraint"]
        .as_array()
        .unwrap_or_else(|| panic!("constraints"));
    let spheres = &constraints[0];
    let sample = serde_json::json!({
        "scenario": "scenarios/panda-obstacles.toml",
        "urdf": "robots/panda/panda.urdf",
        "x": x,
        "u_no": u_no,
        "sampling_interval": 1e-3,
        "links": spheres["links"].as_array(),
        "radius": spheres["radius"].as_float(),
        "obstacles": spheres["obstacles"].as_array(),
        "gamma": file["gamma"].as_float(),
        "velocity_gamma": constraints[2]["gamma"].as_float(),
    });
    std::fs::write(
        format!("{root}/target/panda-obstacles-sample.json"),
        sample.to_string(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
}

const FULL_SAMPLE: &str = "panda_obstacles_full_sample";
const PIECES: &str = "panda_obstacles_pieces";

/// Times `call` as the entry `name` of `group` (called `group_name`), or, in the
/// counting mode (module docs), runs it `N` times if it is the chosen entry.
fn entry(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    group_name: &str,
    name: &str,
    mut call: impl FnMut() -> f64,
) {
    let calls = std::env::var("PANDA_BENCH_CALLS").ok();
    if let Some(calls) = calls.and_then(|n| n.parse::<usize>().ok()) {
        let chosen = std::env::var("PANDA_BENCH_ENTRY").unwrap_or_default();
        if chosen == format!("{group_name}/{name}") {
            counted_calls(calls, &mut call);
        }
        return;
    }
    group.bench_function(name, |b| b.iter(&mut call));
}

/// Whether the counting mode (module docs) chose an entry outside `group_name`,
/// so that the group's setup can be skipped.
fn counting_elsewhere(group_name: &str) -> bool {
    std::env::var("PANDA_BENCH_CALLS").is_ok()
        && !std::env::var("PANDA_BENCH_ENTRY")
            .unwrap_or_default()
            .starts_with(&format!("{group_name}/"))
}

/// The loop of the counting mode, kept out of line so that a tool can count
/// inside it alone (`valgrind --tool=callgrind --collect-atstart=no
/// --toggle-collect='*counted_calls*'`, where the machine has no hardware
/// counters for `perf stat`).
#[inline(never)]
fn counted_calls(calls: usize, call: &mut impl FnMut() -> f64) {
    for _ in 0..calls {
        black_box(call());
    }
}

/// The scenario's filter for `law`: inside the URDF effort box (the scenario's
/// default), or without input limits.
fn filter_of(
    scenario: &Scenario,
    variant: &Variant,
    law: &LawSpec,
    effort_limited: bool,
    name: &str,
) -> Box<DynFilter> {
    let Ok(Controller::Filter(mut filter)) = scenario.controller(variant, law) else {
        panic!("a filter for {name}");
    };
    assert!(
        filter.input_limits().is_some(),
        "the URDF efforts by default"
    );
    if !effort_limited {
        filter
            .set_input_limits(None)
            .unwrap_or_else(|e| panic!("{e}"));
    }
    filter
}

fn full_sample(c: &mut Criterion) {
    if counting_elsewhere(FULL_SAMPLE) {
        return;
    }
    let scenario = scenario();
    let variant = &scenario.variants()[0];
    let unbounded = busy_sample(&scenario, false);
    write_sample(&unbounded.0, &unbounded.1);
    let saturated = busy_sample(&scenario, true);
    let mut group = c.benchmark_group(FULL_SAMPLE);
    let cbf_qp = |reuse_solver| {
        LawSpec::with_arguments(
            "cbf_qp",
            vec![("reuse_solver".into(), ParameterValue::Flag(reuse_solver))],
        )
    };
    // The `_unbounded_at_saturated` entries run the law without the box at the
    // state of the `_effort_limited` ones: their ratio is what the box itself
    // costs at that state.
    for (name, law, effort_limited, at_saturated) in [
        ("novel", LawSpec::of("novel"), false, false),
        ("cbf_qp", cbf_qp(false), false, false),
        ("cbf_qp_reused", cbf_qp(true), false, false),
        ("smooth", LawSpec::of("smooth"), false, false),
        ("novel_effort_limited", LawSpec::of("novel"), true, true),
        ("smooth_effort_limited", LawSpec::of("smooth"), true, true),
        (
            "novel_unbounded_at_saturated",
            LawSpec::of("novel"),
            false,
            true,
        ),
        (
            "smooth_unbounded_at_saturated",
            LawSpec::of("smooth"),
            false,
            true,
        ),
    ] {
        let mut filter = filter_of(&scenario, variant, &law, effort_limited, name);
        let (x, u_no, active) = if at_saturated { &saturated } else { &unbounded };
        let corrects = filter.step(x, u_no, 1e-3).map(|u| u != u_no.as_slice());
        eprintln!(
            "{name}: {} constraints, {active} active at the state, corrects: {corrects:?}, \
             command source {:?}, {} rounds",
            filter.model().relative_degrees().len(),
            filter.report().command_source(),
            filter.report().rounds()
        );
        entry(&mut group, FULL_SAMPLE, name, || {
            let u = filter
                .step(black_box(x), black_box(u_no), 1e-3)
                .unwrap_or_else(|e| panic!("{e}"));
            u[0]
        });
    }
    group.finish();
}

/// The two parts of a full sample at the states of [`full_sample`]: the model's
/// evaluation, and the law with the box on the outputs it gives.
fn pieces(c: &mut Criterion) {
    if counting_elsewhere(PIECES) {
        return;
    }
    let scenario = scenario();
    let variant = &scenario.variants()[0];
    let unbounded = busy_sample(&scenario, false);
    let saturated = busy_sample(&scenario, true);
    let mut group = c.benchmark_group(PIECES);
    for (name, law, effort_limited) in [
        ("novel", "novel", false),
        ("smooth", "smooth", false),
        ("novel_effort_limited", "novel", true),
        ("smooth_effort_limited", "smooth", true),
    ] {
        let mut filter = filter_of(&scenario, variant, &LawSpec::of(law), effort_limited, name);
        let (x, u_no, _) = if effort_limited {
            &saturated
        } else {
            &unbounded
        };
        let u_full = filter
            .step(x, u_no, 1e-3)
            .unwrap_or_else(|e| panic!("{e}"))
            .to_vec();
        if name == "novel" {
            let mut outputs = filter.outputs().clone();
            let mut data = filter.model().new_data();
            entry(&mut group, PIECES, "evaluate", || {
                filter
                    .model()
                    .evaluate(black_box(x), &mut data, &mut outputs)
                    .unwrap_or_else(|e| panic!("{e}"));
                outputs.b(0)
            });
        }
        let fresh = build_law(law, &[]).unwrap_or_else(|e| panic!("{e}"));
        let mut output_filter = OutputFilter::new(filter.outputs().clone(), fresh);
        output_filter
            .set_input_limits(filter.input_limits().cloned())
            .unwrap_or_else(|e| panic!("{e}"));
        let u_law = output_filter
            .step(u_no, 1e-3)
            .unwrap_or_else(|e| panic!("{e}"))
            .to_vec();
        assert_eq!(
            u_law, u_full,
            "the law alone gives the full sample's command"
        );
        entry(&mut group, PIECES, &format!("law_{name}"), || {
            let u = output_filter
                .step(black_box(u_no), 1e-3)
                .unwrap_or_else(|e| panic!("{e}"));
            u[0]
        });
    }
    group.finish();
}

criterion_group!(benches, full_sample, pieces);
criterion_main!(benches);
