//! Nonlinear constraints (a spherical obstacle, a ball workspace) through the
//! library's automatic differentiation, in the sampled-data loop.

use invariance_sim::{Metrics, Scenario};

const SCENARIO: &str = r#"
name = "nonlinear"
sampling_interval = 0.001
end_time = 3.0
gamma = -18.0
initial_state = [0.60, 0.30, 0.0, 0.0, 0.0, 0.0]

[plant]
kind = "cartesian_robot"
mass = [15.0, 15.0, 15.0]

[nominal]
kind = "impedance"
stiffness = [600.0, 600.0, 600.0]
damping = [80.0, 80.0, 80.0]

[reference]
kind = "piecewise_linear"
times = [0.0, 1.0]
positions = [[0.60, 0.30, 0.0], [0.80, 0.31, 0.0]]

[[variant]]
name = "obstacle"
[[variant.constraint]]
kind = "obstacle"
centre = [0.72, 0.30, 0.0]
radius = 0.05

[[variant]]
name = "ball"
[[variant.constraint]]
kind = "ball"
centre = [0.60, 0.30, 0.0]
radius = 0.1

[[law]]
kind = "unfiltered"
[[law]]
kind = "standard"
[[law]]
kind = "euler"
[[law]]
kind = "novel"
"#;

fn run(variant: &str, law: &str) -> Metrics {
    let scenario = Scenario::from_toml(SCENARIO, "nonlinear.toml").unwrap();
    let mut simulation = scenario.simulation().unwrap();
    let variant = scenario
        .variants()
        .into_iter()
        .find(|v| v.name == variant)
        .unwrap();
    let law = scenario.laws().iter().find(|l| l.name() == law).unwrap();
    let mut controller = scenario.controller(&variant, law).unwrap();
    let mut monitor = scenario.monitor(&variant).unwrap();
    simulation
        .run(&mut controller, monitor.as_mut(), &mut |_| {})
        .unwrap()
        .metrics()
}

#[test]
fn the_novel_law_keeps_the_robot_off_an_obstacle_and_inside_a_ball() {
    for variant in ["obstacle", "ball"] {
        let nominal = run(variant, "unfiltered");
        let standard = run(variant, "standard");
        let novel = run(variant, "novel");
        eprintln!("{variant}: nominal {nominal:?}\nstandard {standard:?}\nnovel {novel:?}");
        // The reference lies beyond the surface: unfiltered, the robot crosses it.
        assert!(
            nominal.max_violation > 1e-3,
            "{variant}: {}",
            nominal.max_violation
        );
        assert!(
            standard.max_violation > 1e-6,
            "{variant}: {}",
            standard.max_violation
        );
        // For a curved surface a(x) changes within an interval, so Proposition 2
        // is exact only to second order in T_A; measured: no violation at all.
        assert!(
            novel.max_violation <= 1e-9,
            "{variant}: {}",
            novel.max_violation
        );
        assert!(novel.corrective_steps > 0);
    }
}
