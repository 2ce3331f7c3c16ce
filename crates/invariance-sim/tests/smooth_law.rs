//! Behaviour tests of the smooth-braking law (SPEC 9): the paper's scenario
//! (SPEC 8, three variants, 60 s) against the CBF-QP filter with the same pole,
//! and chains of integrators of order 1 to 4 against the standard law. Every run's
//! metrics are printed (`--nocapture`) as the table of the report.

use invariance_control::{
    fitted_pole, CbfQpLaw, ChatteringReductionLaw, DynLaw, InvarianceFilter, LinearConstraint,
    LinearConstraints, SmoothBrakingLaw, StandardLaw,
};
use invariance_sim::metrics::{self, Metrics};
use invariance_sim::{Controller, Scenario};
use nalgebra::DMatrix;
use std::collections::BTreeMap;
use std::sync::OnceLock;

/// The barrier pole of the comparison, rad/s (the and `DEFAULT_POLE`).
const LAMBDA: f64 = 20.0;

fn law(name: &str) -> DynLaw {
    match name {
        "smooth" => Box::new(SmoothBrakingLaw::new(LAMBDA).unwrap()),
        "cbf_qp" => Box::new(CbfQpLaw::new(LAMBDA).unwrap()),
        "novel" => Box::new(ChatteringReductionLaw::new()),
        _ => Box::new(StandardLaw::new()),
    }
}

/// The paper scenario's runs, keyed by (variant, law).
fn paper_runs() -> &'static BTreeMap<(String, String), Metrics> {
    static RUNS: OnceLock<BTreeMap<(String, String), Metrics>> = OnceLock::new();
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
            for name in ["smooth", "cbf_qp", "novel", "standard"] {
                let filter =
                    InvarianceFilter::new(scenario.constraint_model(&variant).unwrap(), law(name))
                        .unwrap();
                let mut controller = Controller::Filter(Box::new(filter));
                let trace = simulation
                    .run(&mut controller, monitor.as_mut(), &mut |_| {})
                    .unwrap();
                let m = trace.metrics();
                eprintln!(
                    "paper {} {name:8}: max_violation {:.3e} switches {} TV {:.1} rms {:.6} median {:.2} us",
                    variant.name,
                    m.max_violation,
                    m.switches,
                    m.total_variation_u,
                    m.rms_tracking,
                    m.step_time_median_s * 1e6
                );
                out.insert((variant.name.clone(), name.to_string()), m);
            }
        }
        out
    })
}

#[test]
fn paper_example_smooth_law_is_safe_and_as_smooth_as_the_barrier_filter() {
    let runs = paper_runs();
    for v in ["h1", "h2", "h3"] {
        let smooth = &runs[&(v.to_string(), "smooth".to_string())];
        let cbf = &runs[&(v.to_string(), "cbf_qp".to_string())];
        assert!(
            smooth.max_violation <= 1e-12,
            "{v}: {}",
            smooth.max_violation
        );
        let ratio = smooth.total_variation_u / cbf.total_variation_u;
        assert!(ratio <= 1.5, "{v}: total variation ratio {ratio}");
        let rms = (smooth.rms_tracking / cbf.rms_tracking - 1.0).abs();
        assert!(rms <= 0.005, "{v}: rms differs by {rms}");
    }
}

fn factorial(j: usize) -> f64 {
    (1..=j).map(|k| k as f64).product()
}

fn binomial(n: usize, k: usize) -> f64 {
    factorial(n) / (factorial(k) * factorial(n - k))
}

/// The chain `x^(r) = u` after `s` seconds of constant `u`, exactly.
fn chain_flow(x: &[f64], u: f64, s: f64) -> Vec<f64> {
    let r = x.len();
    (0..r)
        .map(|j| {
            (j..r)
                .map(|m| x[m] * s.powi((m - j) as i32) / factorial(m - j))
                .sum::<f64>()
                + u * s.powi((r - j) as i32) / factorial(r - j)
        })
        .collect()
}

/// `x_1 <= 1` on the chain of order `r`, `gamma = -20`.
fn chain_model(r: usize) -> LinearConstraints {
    let mut f = DMatrix::zeros(r, r);
    for j in 0..r - 1 {
        f[(j, j + 1)] = 1.0;
    }
    let mut b = DMatrix::zeros(r, 1);
    b[(r - 1, 0)] = 1.0;
    let mut normal = vec![0.0; r];
    normal[0] = 1.0;
    LinearConstraints::new(&f, &b, &[LinearConstraint::new(normal, -1.0, CHAIN_GAMMA)]).unwrap()
}

const CHAIN_GAMMA: f64 = -20.0;
const CHAIN_T_A: f64 = 1e-3;
const CHAIN_STEPS: usize = 5000;
const CHAIN_POINTS: usize = 50;

/// The chain experiment: state feedback with the gains of `(s + 3)^r`
/// towards `x = 2`, from rest at 0, 5 s at 1 kHz; metrics as SPEC 8 (no
/// reference: `rms_tracking` is that of `x_1 - 2`).
fn run_chain(r: usize, law: DynLaw) -> Metrics {
    let mut filter = InvarianceFilter::new(chain_model(r), law).unwrap();
    let mut x = vec![0.0; r];
    let (mut us, mut u_nos, mut values) = (Vec::new(), Vec::new(), Vec::new());
    let mut squares = 0.0;
    for _ in 0..CHAIN_STEPS {
        let u_no: f64 = -(0..r)
            .map(|j| {
                binomial(r, j) * 3f64.powi((r - j) as i32) * (x[j] - if j == 0 { 2.0 } else { 0.0 })
            })
            .sum::<f64>();
        let u = filter.step(&x, &[u_no], CHAIN_T_A).unwrap()[0];
        assert!(u.is_finite());
        for p in 1..=CHAIN_POINTS {
            let s = CHAIN_T_A * p as f64 / (CHAIN_POINTS + 1) as f64;
            values.push(chain_flow(&x, u, s)[0] - 1.0);
        }
        x = chain_flow(&x, u, CHAIN_T_A);
        values.push(x[0] - 1.0);
        squares += (x[0] - 2.0).powi(2);
        us.push(u);
        u_nos.push(u_no);
    }
    let flags = metrics::corrective_flags(&us, &u_nos, 1);
    Metrics {
        max_violation: metrics::max_violation(&values),
        corrective_steps: metrics::corrective_steps(&flags),
        switches: metrics::switches(&flags),
        total_variation_u: metrics::total_variation(&us, 1),
        max_command_jump: metrics::max_command_jump(&us, 1),
        rms_tracking: metrics::rms_of_squares(squares, CHAIN_STEPS),
        step_time_median_s: 0.0,
        step_time_p99_s: 0.0,
        step_time_p999_s: 0.0,
        step_time_max_s: 0.0,
        saturated_steps: 0,
        outside_invariant_set_steps: vec![0],
        max_model_error: 0.0,
        max_model_error_over_bound: None,
        guarantee_lost_steps: 0,
        false_guarantee_steps: 0,
    }
}

fn chain_table(r: usize, smooth: SmoothBrakingLaw) -> [Metrics; 3] {
    let runs = [
        run_chain(r, Box::new(smooth)),
        run_chain(r, Box::new(ChatteringReductionLaw::new())),
        run_chain(r, Box::new(StandardLaw::new())),
    ];
    for (name, m) in ["smooth", "novel", "standard"].iter().zip(&runs) {
        eprintln!(
            "chain r={r} {name:8}: max_violation {:.3e} switches {} TV {:.4e} rms {:.6}",
            m.max_violation, m.switches, m.total_variation_u, m.rms_tracking
        );
    }
    runs
}

/// On every chain, the law with the pole fitted to `gamma` and the distance 1
/// from the start to the boundary (SPEC 9.5) keeps max violation 0 and switches
/// no more often, with no more total variation, than the standard law.
#[test]
fn chains_with_the_fitted_pole_are_safe_and_smoother_than_the_standard_law() {
    for r in 1..=4 {
        let lambda = fitted_pole(CHAIN_GAMMA, r, 1.0, CHAIN_T_A).unwrap();
        eprintln!("chain r={r}: fitted lambda {lambda:.4}");
        let [smooth, novel, standard] = chain_table(r, SmoothBrakingLaw::new(lambda).unwrap());
        let cbf = run_chain(r, Box::new(CbfQpLaw::new(lambda).unwrap()));
        eprintln!(
            "chain r={r} cbf_qp  : max_violation {:.3e} switches {} TV {:.4e} rms {:.6}",
            cbf.max_violation, cbf.switches, cbf.total_variation_u, cbf.rms_tracking
        );
        assert!(
            novel.max_violation <= 1e-12,
            "r={r}: novel {}",
            novel.max_violation
        );
        assert!(
            smooth.max_violation <= 1e-12,
            "r={r}: {}",
            smooth.max_violation
        );
        assert!(
            smooth.switches <= standard.switches,
            "r={r}: {} > {}",
            smooth.switches,
            standard.switches
        );
        assert!(
            smooth.total_variation_u <= standard.total_variation_u,
            "r={r}: {} > {}",
            smooth.total_variation_u,
            standard.total_variation_u
        );
    }
}

/// Where the barrier filter fails: `lambda = 2000 rad/s` at 1 ms (`lambda T_A = 2`)
/// on the paper's `h1` variant. The CBF-QP imposes its condition at the samples
/// only and crosses the boundary between them; the smooth law keeps the novel
/// law's targets under the barrier bound and does not.
#[test]
fn large_lambda_t_a_breaks_the_barrier_filter_but_not_the_smooth_law() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/paper-fig3.toml"
    );
    let scenario = Scenario::from_path(path).unwrap();
    let mut simulation = scenario.simulation().unwrap();
    simulation.end_time = 20.0;
    let variant = &scenario.variants()[0];
    let mut monitor = scenario.monitor(variant).unwrap();
    let mut run = |law: DynLaw| {
        let filter =
            InvarianceFilter::new(scenario.constraint_model(variant).unwrap(), law).unwrap();
        let mut controller = Controller::Filter(Box::new(filter));
        simulation
            .run(&mut controller, monitor.as_mut(), &mut |_| {})
            .unwrap()
            .metrics()
    };
    let cbf = run(Box::new(CbfQpLaw::new(2000.0).unwrap()));
    let smooth = run(Box::new(SmoothBrakingLaw::new(2000.0).unwrap()));
    eprintln!(
        "lambda 2000, h1, 20 s: cbf_qp max_violation {:.3e} switches {} TV {:.1}; smooth {:.3e} {} {:.1}",
        cbf.max_violation,
        cbf.switches,
        cbf.total_variation_u,
        smooth.max_violation,
        smooth.switches,
        smooth.total_variation_u
    );
    assert!(cbf.max_violation > 1e-6, "{}", cbf.max_violation);
    assert!(smooth.max_violation <= 1e-12, "{}", smooth.max_violation);
}
