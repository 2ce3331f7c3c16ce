//! Behaviour tests: the paper's Fig. 3 claims (SPEC 8) on the full `paper-fig3`
//! scenario, 3 variants x 4 laws x 60 s at 1 kHz.

use invariance_sim::{Metrics, Scenario};
use std::collections::BTreeMap;
use std::sync::OnceLock;

/// Metrics of every run, keyed by (variant, law); computed once for all tests.
fn runs() -> &'static BTreeMap<(String, String), Metrics> {
    static RUNS: OnceLock<BTreeMap<(String, String), Metrics>> = OnceLock::new();
    RUNS.get_or_init(|| {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenarios/paper-fig3.toml"
        );
        let scenario = Scenario::from_path(path).expect("the paper scenario parses");
        let simulation = scenario.simulation().unwrap();
        let mut out = BTreeMap::new();
        for variant in scenario.variants() {
            let mut monitor = scenario.monitor(&variant).unwrap();
            for law in scenario.laws() {
                let mut controller = scenario.controller(&variant, law).unwrap();
                let trace = simulation
                    .run(&mut controller, monitor.as_mut(), &mut |_| {})
                    .unwrap();
                let metrics = trace.metrics();
                eprintln!("{} {}: {:?}", variant.name, law.name(), metrics);
                out.insert((variant.name.clone(), law.name().to_string()), metrics);
            }
        }
        out
    })
}

fn get(variant: &str, law: &str) -> &'static Metrics {
    &runs()[&(variant.to_string(), law.to_string())]
}

const VARIANTS: [&str; 3] = ["h1", "h2", "h3"];

#[test]
fn novel_law_never_violates_a_constraint_between_samples_either() {
    for v in VARIANTS {
        let m = get(v, "novel");
        assert!(m.max_violation <= 1e-12, "{v}: {}", m.max_violation);
    }
}

#[test]
fn standard_law_violates_and_chatters_ten_times_more_than_the_novel_law() {
    for v in VARIANTS {
        let standard = get(v, "standard");
        let novel = get(v, "novel");
        assert!(
            standard.max_violation > 1e-6,
            "{v}: {}",
            standard.max_violation
        );
        assert!(
            standard.switches >= 10 * novel.switches,
            "{v}: switches {} vs {}",
            standard.switches,
            novel.switches
        );
        assert!(
            standard.total_variation_u >= 10.0 * novel.total_variation_u,
            "{v}: total variation {} vs {}",
            standard.total_variation_u,
            novel.total_variation_u
        );
    }
}

#[test]
fn reconstruction_of_9_lies_between_standard_and_novel_in_violation() {
    for v in VARIANTS {
        let (s, e, n) = (get(v, "standard"), get(v, "euler"), get(v, "novel"));
        assert!(
            n.max_violation <= e.max_violation && e.max_violation <= s.max_violation,
            "{v}: novel {} euler {} standard {}",
            n.max_violation,
            e.max_violation,
            s.max_violation
        );
    }
}
