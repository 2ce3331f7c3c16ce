//! The general control-affine path (RK4 plant, constraints by automatic
//! differentiation) against the exact path on the paper's scenario.

use invariance_sim::{Metrics, Scenario};

fn paper_with_plant(plant: &str) -> Scenario {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/paper-fig3.toml"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let exact =
        "[plant]\nkind = \"cartesian_robot\"\nmass = [15.0, 15.0, 15.0]   # M_x = 15 kg I3\n";
    assert!(text.contains(exact));
    Scenario::from_toml(&text.replace(exact, plant), "paper-fig3-variant.toml").unwrap()
}

fn novel_on_h1(scenario: &Scenario) -> Metrics {
    let mut simulation = scenario.simulation().unwrap();
    let variant = &scenario.variants()[0];
    let law = scenario
        .laws()
        .iter()
        .find(|l| l.name() == "novel")
        .unwrap();
    let mut controller = scenario.controller(variant, law).unwrap();
    let mut monitor = scenario.monitor(variant).unwrap();
    simulation
        .run(&mut controller, monitor.as_mut(), &mut |_| {})
        .unwrap()
        .metrics()
}

#[test]
fn frictionless_damped_robot_by_rk4_and_autodiff_reproduces_the_exact_run() {
    let exact = novel_on_h1(&paper_with_plant(
        "[plant]\nkind = \"cartesian_robot\"\nmass = [15.0, 15.0, 15.0]\n",
    ));
    let general = novel_on_h1(&paper_with_plant(
        "[plant]\nkind = \"damped_robot\"\nmass = [15.0, 15.0, 15.0]\n\
         viscous = [0.0, 0.0, 0.0]\ncubic = [0.0, 0.0, 0.0]\nsubsteps = 1\n",
    ));
    eprintln!("exact {exact:?}\ngeneral {general:?}");
    assert!(general.max_violation <= 1e-12);
    // RK4 is exact on the double integrator and the automatic derivatives equal
    // the linear model's, so only rounding separates the runs; but sliding on a
    // boundary, the law's case decisions sit on thresholds (Phi <= 0) and rounding
    // flips some of them: measured 31065 against 30947 corrective steps and a
    // relative rms difference of 3e-6. The trajectories agree, the counts nearly.
    assert!((general.rms_tracking - exact.rms_tracking).abs() <= 1e-4 * exact.rms_tracking);
    let (a, b) = (
        general.corrective_steps as f64,
        exact.corrective_steps as f64,
    );
    assert!((a - b).abs() <= 0.02 * b, "{a} vs {b} corrective steps");
    assert!(general.switches <= 2 * exact.switches + 10);
}

#[test]
fn novel_law_keeps_a_robot_with_friction_inside_too() {
    let metrics = novel_on_h1(&paper_with_plant(
        "[plant]\nkind = \"damped_robot\"\nmass = [15.0, 15.0, 15.0]\n\
         viscous = [20.0, 20.0, 20.0]\ncubic = [500.0, 500.0, 500.0]\nsubsteps = 2\n",
    ));
    eprintln!("{metrics:?}");
    assert!(metrics.corrective_steps > 0);
    // Friction makes the drift b(x) of the pseudo input depend on the velocity,
    // so z is not exactly constant over an interval (Assumption 6 holds only
    // approximately) and Proposition 2 bounds the violation by the drift's change:
    // |dz| ~ (d/m) 18 m/s^2 T_A = 0.024 m/s^2 gives at most |dz| T_A^2 / 6 = 4e-9 m.
    // Measured: 2.9e-11 m.
    assert!(metrics.max_violation <= 4e-9, "{}", metrics.max_violation);
}
