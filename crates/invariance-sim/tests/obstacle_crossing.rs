//! Behaviour test: `scenarios/obstacle-crossing.toml` (SPEC 11, issue 16), a
//! spherical obstacle that crosses the paper's circle at constant speed, through
//! automatic differentiation with time as a state. The run is shortened to the
//! first 28 s: the obstacle reaches the robot's path at 21.6 s and has left it by
//! 27 s.

use invariance_sim::{Metrics, Scenario, Trace};

const END_TIME: f64 = 28.0;
const MASS: f64 = 15.0;
const T_A: f64 = 1e-3;

/// The obstacle's centre velocity at `t`: -0.05 m/s along x1 on 16-32 s.
fn centre_velocity(t: f64) -> [f64; 3] {
    if (16.0..32.0).contains(&t) {
        [-0.05, 0.0, 0.0]
    } else {
        [0.0; 3]
    }
}

fn run(law: &str) -> (Metrics, Vec<f64>, Trace) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/obstacle-crossing.toml"
    );
    let scenario = Scenario::from_path(path).expect("the scenario parses");
    let variant = scenario.variants().remove(0);
    assert!(variant.moves());
    let law = scenario
        .laws()
        .iter()
        .find(|l| l.name() == law)
        .expect("the law is in the file")
        .clone();
    let mut simulation = scenario.simulation().unwrap();
    simulation.end_time = END_TIME;
    let mut controller = scenario.controller(&variant, &law).unwrap();
    let mut monitor = scenario.monitor(&variant).unwrap();
    let trace = simulation
        .run(&mut controller, monitor.as_mut(), &mut |_| {})
        .unwrap();
    let metrics = trace.metrics();
    eprintln!("{}: {metrics:?}", law.name());
    // The obstacle's values h_2 at the samples (the plane is h_1).
    let obstacle = trace
        .constraint_values
        .chunks_exact(2)
        .map(|h| h[1])
        .collect();
    (metrics, obstacle, trace)
}

/// SPEC 11 for a sphere whose centre moves at constant speed, on `M q'' = u`:
/// over an interval the relative position `e = q - c` has the constant second
/// derivative `w = u / M`, so `y = rho^2 - |e|^2` leaves the prediction (10) by
/// `-(e'.w) s^3 - |w|^2 s^4 / 4 <= max(0, -e'.w) T_A^3`. The largest of these
/// over the intervals near the obstacle (`h > -1e-3`), from the trace.
fn curvature_bound(trace: &Trace, values: &[f64]) -> f64 {
    let mut bound: f64 = 0.0;
    for (k, (x, u)) in trace
        .state
        .chunks_exact(6)
        .zip(trace.u.chunks_exact(3))
        .enumerate()
    {
        if values[k] < -1e-3 {
            continue;
        }
        let c = centre_velocity(trace.time[k]);
        let along: f64 = (0..3).map(|j| (x[3 + j] - c[j]) * u[j] / MASS).sum();
        bound = bound.max(-along * T_A.powi(3));
    }
    bound
}

#[test]
fn the_nominal_robot_is_run_over_and_the_novel_law_keeps_out_to_the_curvature_bound() {
    let radius2 = 0.05_f64 * 0.05;
    let (nominal, values, _) = run("unfiltered");
    // Unfiltered, the robot ends up near the moving centre: h close to radius^2.
    assert!(nominal.max_violation > 0.9 * radius2, "{nominal:?}");
    // ... at the time the obstacle passes, and not before it starts to move.
    let first = values.iter().position(|&h| h > 0.0).unwrap();
    let t_first = first as f64 * 1e-3;
    assert!((19.0..22.0).contains(&t_first), "{t_first}");
    let (novel, values, trace) = run("novel");
    assert!(novel.corrective_steps > 0);
    // The curved boundary's remainder is the only error (the motion adds none):
    // measured 6.3e-9 m^2 (63 nm at the boundary) over the full run.
    let bound = curvature_bound(&trace, &values);
    eprintln!(
        "novel: max violation {:e}, curvature bound {bound:e}",
        novel.max_violation
    );
    assert!(
        novel.max_violation <= bound,
        "{} > {bound}",
        novel.max_violation
    );
    assert!(bound < 5e-8, "{bound}");
}
