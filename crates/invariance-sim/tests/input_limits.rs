//! Input limits on the paper's example (`scenarios/paper-fig3-limits.toml`, SPEC
//! 10): the box the check accepts keeps the novel law safe, 200 N per axis is
//! rejected before the run and costs violation, and the gammas the check proposes
//! for 200 N are safe again, the guarantee holding at every sample.

use invariance_sim::{LawSpec, Metrics, Scenario, Trace, Variant};

fn scenario() -> Scenario {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/paper-fig3-limits.toml"
    );
    Scenario::from_path(path).expect("the limits scenario parses")
}

fn variant(scenario: &Scenario, name: &str) -> Variant {
    scenario
        .variants()
        .into_iter()
        .find(|v| v.name == name)
        .expect("variant exists")
}

fn run(scenario: &Scenario, name: &str, law: &LawSpec) -> (Trace, Metrics) {
    let trace = scenario
        .run(&variant(scenario, name), law, &mut |_| {})
        .expect("the run completes");
    let metrics = trace.metrics();
    (trace, metrics)
}

fn warnings_of<'a>(scenario: &'a Scenario, name: &str) -> Vec<&'a String> {
    let tag = format!("variant `{name}`:");
    scenario
        .warnings()
        .iter()
        .filter(|w| w.starts_with(&tag))
        .collect()
}

#[test]
fn the_check_accepts_the_smallest_boxes_and_the_proposed_gammas_and_rejects_200_n() {
    let s = scenario();
    for h in ["h1", "h2", "h3"] {
        assert!(warnings_of(&s, &format!("{h}-box")).is_empty());
        assert!(warnings_of(&s, &format!("{h}-200N-gamma")).is_empty());
        let rejected = warnings_of(&s, &format!("{h}-200N"));
        // One wall alone: 200 N / (15 kg x 18 m/s^2) = 0.7407.
        assert!(
            rejected
                .iter()
                .any(|w| w.contains("h3 alone cannot brake") && w.contains("0.7407")),
            "{rejected:?}"
        );
    }
    // The acute corner of x1 <= 0.70 and h3 needs 810 N on axis 2: 200 / 810.
    assert!(warnings_of(&s, "h3-200N")
        .iter()
        .any(|w| w.contains("h3 and h4 together") && w.contains("0.2469")));
}

#[test]
fn the_novel_law_keeps_zero_violation_in_the_accepted_box_and_with_the_proposed_gammas() {
    let s = scenario();
    for name in [
        "h1-box",
        "h2-box",
        "h3-box",
        "h1-200N-gamma",
        "h2-200N-gamma",
        "h3-200N-gamma",
    ] {
        let (trace, m) = run(&s, name, &LawSpec::of("novel"));
        assert_eq!(m.max_violation, 0.0, "{name}");
        // Where the box cannot give z_c2 of case 2b, z_c1 is enough (SPEC 10.2):
        // the targets the guarantee needs are met at every sample.
        assert!(
            !trace
                .solution
                .contains(&invariance_control::CommandSource::TargetsMissed),
            "{name}"
        );
        let limits = variant(&s, name).input_limits.expect("limits");
        for u in trace.u.chunks_exact(trace.input_dim) {
            assert!(limits.contains(u), "{name}: {u:?} outside the box");
        }
    }
}

#[test]
fn two_hundred_newtons_saturate_and_cost_violation() {
    let s = scenario();
    let (trace, m) = run(&s, "h3-200N", &LawSpec::of("novel"));
    assert!(m.saturated_steps > 0);
    assert!(m.max_violation > 0.0);
    // The samples where the box could not meet the targets are reported.
    let missed = trace
        .solution
        .iter()
        .filter(|s| **s == invariance_control::CommandSource::TargetsMissed)
        .count();
    assert!(missed > 0 && missed <= m.saturated_steps);
    let (_, standard) = run(&s, "h3-200N", &LawSpec::of("standard"));
    assert!(
        standard.saturated_steps > 1000,
        "{}",
        standard.saturated_steps
    );
    assert!(standard.max_violation > 1e-4);
}
