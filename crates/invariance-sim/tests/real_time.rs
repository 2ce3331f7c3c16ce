//! Every path a sample can take allocates nothing: a closed-loop Panda run inside
//! the URDF effort box (`scenarios/panda-workspace.toml`, 37 constraints), every
//! filtered law, with the counting allocator around each filter call. The loop
//! reaches the samples the box changes (the bounded QP and the least shortfall of
//! SPEC 10) and, for the CBF-QP, its own program, so the count covers them.

use invariance_sim::Controller;
use std::collections::BTreeSet;

invariance_fixtures::install_counting_allocator!();

mod common;
use common::shortened;

/// Seconds of the run: the first close approaches to the plane, the box face and
/// the sphere happen within them.
const END_TIME: &str = "6.0";

#[test]
fn a_panda_run_inside_the_effort_box_allocates_nothing_on_any_sample() {
    let laws = ["standard", "euler", "novel", "smooth", "cbf_qp"];
    let scenario = shortened("panda-workspace.toml", END_TIME, &laws);
    let variant = &scenario.variants()[0];
    let mut saturated_somewhere = false;
    for law in scenario.laws() {
        let mut simulation = scenario.simulation().unwrap();
        let Controller::Filter(mut filter) = scenario.controller(variant, law).unwrap() else {
            panic!("{}: a filter", law.name());
        };
        assert!(
            filter.input_limits().is_some(),
            "the URDF efforts by default"
        );
        let (n, m) = (simulation.initial_state.len(), filter.command().len());
        let t_a = simulation.sampling_interval;
        let samples = (simulation.end_time / t_a).round() as usize;
        let mut x = simulation.initial_state.clone();
        let (mut next, mut interior) = (vec![0.0; n], vec![0.0; 10 * n]);
        let (mut p, mut v) = (vec![0.0; 3], vec![0.0; 3]);
        let (mut u_no, mut u) = (vec![0.0; m], vec![0.0; m]);
        let (mut allocations, mut saturated) = (0, 0);
        let mut sources = BTreeSet::new();
        for k in 0..samples {
            let t = k as f64 * t_a;
            simulation.reference.sample(t, &mut p, &mut v);
            simulation.nominal.command(t, &x, &p, &v, &mut u_no);
            let before = invariance_fixtures::allocations();
            let command = filter.step_at(t, &x, &u_no, t_a);
            allocations += invariance_fixtures::allocations() - before;
            u.copy_from_slice(command.unwrap_or_else(|e| panic!("{}: {e}", law.name())));
            sources.insert(filter.report().command_source().label());
            saturated += usize::from(filter.report().input_saturated());
            simulation
                .plant
                .step(&x, &u, t_a, &mut next, &mut interior)
                .unwrap();
            x.copy_from_slice(&next);
        }
        assert_eq!(
            allocations,
            0,
            "{}: allocations over {samples} samples (sources {sources:?}, {saturated} saturated)",
            law.name()
        );
        assert!(sources.len() > 1, "{}: {sources:?}", law.name());
        if law.kind() == "cbf_qp" {
            assert!(sources.contains("cbf_qp"), "{sources:?}");
        }
        saturated_somewhere |= saturated > 0;
    }
    assert!(
        saturated_somewhere,
        "the run must reach samples the effort box changes"
    );
}
