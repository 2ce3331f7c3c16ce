//! Behaviour tests: the paper's Fig. 3 claims (SPEC 8) on the full `paper-fig3`
//! scenario, 3 variants x 4 laws x 60 s at 1 kHz.

use invariance_sim::{Metrics, Scenario};
use std::collections::BTreeMap;
use std::sync::OnceLock;

/// What the tests read from one run.
struct Run {
    metrics: Metrics,
    /// Output `y_out(t_k)`, three entries per sample.
    position: Vec<f64>,
    /// Per sample: the reference has been at least [`MARGIN`] inside every
    /// constraint for the last [`SETTLE`] seconds.
    away: Vec<bool>,
}

/// Distance from every boundary that counts as "away from the boundaries", m.
const MARGIN: f64 = 0.01;
/// Time the reference must have stayed away, s: the impedance loop (45) with
/// `D_p / (2 M) = 2.7 1/s` forgets a deviation to 0.5 % in 2 s.
const SETTLE: f64 = 2.0;

/// Every run, keyed by (variant, law); computed once for all tests.
fn runs() -> &'static BTreeMap<(String, String), Run> {
    static RUNS: OnceLock<BTreeMap<(String, String), Run>> = OnceLock::new();
    RUNS.get_or_init(|| {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenarios/paper-fig3.toml"
        );
        let scenario = Scenario::from_path(path).expect("the paper scenario parses");
        let mut simulation = scenario.simulation().unwrap();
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
                let position: Vec<f64> = trace
                    .state
                    .chunks_exact(6)
                    .flat_map(|x| x[..3].to_vec())
                    .collect();
                let inside: Vec<bool> = trace
                    .reference
                    .chunks_exact(3)
                    .map(|y| {
                        variant.planes.iter().all(|p| {
                            let h: f64 =
                                p.normal.iter().zip(y).map(|(a, b)| a * b).sum::<f64>() + p.offset;
                            let norm = p.normal.iter().map(|a| a * a).sum::<f64>().sqrt();
                            h / norm <= -MARGIN
                        })
                    })
                    .collect();
                let settle = (SETTLE / simulation.sampling_interval).round() as usize;
                let mut since = 0;
                let away = inside
                    .iter()
                    .map(|&ok| {
                        since = if ok { since + 1 } else { 0 };
                        since > settle
                    })
                    .collect();
                let run = Run {
                    metrics,
                    position,
                    away,
                };
                out.insert((variant.name.clone(), law.name().to_string()), run);
            }
        }
        out
    })
}

fn run(variant: &str, law: &str) -> &'static Run {
    &runs()[&(variant.to_string(), law.to_string())]
}

fn get(variant: &str, law: &str) -> &'static Metrics {
    &run(variant, law).metrics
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

#[test]
fn all_laws_track_the_reference_alike_away_from_the_boundaries() {
    for v in VARIANTS {
        let nominal = run(v, "unfiltered");
        let away = nominal.away.iter().filter(|&&a| a).count();
        // The circle spends a good part of the 60 s far from every plane.
        assert!(
            away > 5_000,
            "{v}: only {away} samples away from the boundaries"
        );
        for law in ["standard", "euler", "novel"] {
            let other = run(v, law);
            let gap = (0..nominal.away.len())
                .filter(|&k| nominal.away[k])
                .map(|k| {
                    (0..3)
                        .map(|j| (other.position[3 * k + j] - nominal.position[3 * k + j]).powi(2))
                        .sum::<f64>()
                        .sqrt()
                })
                .fold(0.0, f64::max);
            eprintln!("{v} {law}: largest distance to the nominal run away from the boundaries {gap:.3e} m");
            // Far below the margin: the filter leaves no trace once the reference is
            // back inside.
            assert!(
                gap < 0.1 * MARGIN,
                "{v} {law}: {gap} m from the nominal run"
            );
        }
        let rms: Vec<f64> = ["standard", "euler", "novel"]
            .iter()
            .map(|law| get(v, law).rms_tracking)
            .collect();
        let (lo, hi) = rms
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &r| (a.min(r), b.max(r)));
        assert!(hi <= 1.02 * lo, "{v}: rms tracking of the filters {rms:?}");
    }
}
