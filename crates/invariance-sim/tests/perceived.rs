//! Behaviour test: a constraint the filter knows only from measurements (SPEC 13,
//! issue 24), `scenarios/perceived-obstacle.toml`: the obstacle's true motion
//! (from rest at 16 s, -0.018 m/s^2 along x1 until 22 s, then 0.108 m/s) is what
//! the monitor uses and what the simulation measures before every sample.

use invariance_control::{
    ConstraintModel, ConstraintOutputs, DynConstraintModel, Measurement, ObstacleState,
};
use invariance_sim::simulation::DynFilter;
use invariance_sim::{Controller, Scenario, Simulation, Trace, Variant};

invariance_fixtures::install_counting_allocator!();

mod common;
use common::{shipped, shortened, shortened_text, SCENARIOS};

const FILE: &str = "perceived-obstacle.toml";
/// The run is cut after the obstacle has met the robot (21.6 s) and passed.
const END_TIME: &str = "23.0";
const RADIUS: f64 = 0.05;
const MASS: f64 = 15.0;

/// The obstacle's true centre, velocity and acceleration along x1 (closed form of
/// the file's motion; x2 = 0.30, x3 = 0 at rest).
fn true_centre(t: f64) -> ([f64; 3], [f64; 3], [f64; 3]) {
    let (x, v, a) = if t < 16.0 {
        (0.0, 0.0, 0.0)
    } else if t < 22.0 {
        let s = t - 16.0;
        (-0.009 * s * s, -0.018 * s, -0.018)
    } else if t < 30.0 {
        let s = t - 22.0;
        (-0.324 - 0.108 * s, -0.108, 0.0)
    } else {
        (-0.324 - 0.108 * 8.0, 0.0, 0.0)
    };
    ([1.0283 + x, 0.30, 0.0], [v, 0.0, 0.0], [a, 0.0, 0.0])
}

/// `rho^2 - |q - c|^2` and its derivatives on `M q'' = u` (SPEC 11):
/// `y' = -2 e.(q' - c')`, `a = -2 e / M`, `b = -2 |q' - c'|^2 + 2 e.c''`.
fn closed_form(x: &[f64], c: [f64; 3], cv: [f64; 3], ca: [f64; 3]) -> (f64, f64, [f64; 3], f64) {
    let mut y = RADIUS * RADIUS;
    let (mut dy, mut b) = (0.0, 0.0);
    let mut a = [0.0; 3];
    for k in 0..3 {
        let e = x[k] - c[k];
        let w = x[3 + k] - cv[k];
        y -= e * e;
        dy -= 2.0 * e * w;
        a[k] = -2.0 * e / MASS;
        b += -2.0 * w * w + 2.0 * e * ca[k];
    }
    (y, dy, a, b)
}

fn scenario(laws: &[&str]) -> Scenario {
    shortened(FILE, END_TIME, laws)
}

fn variant(scenario: &Scenario, name: &str) -> Variant {
    scenario
        .variants()
        .into_iter()
        .find(|v| v.name == name)
        .expect("the variant is in the file")
}

fn outputs_at(model: &DynConstraintModel, t: f64, x: &[f64]) -> ConstraintOutputs {
    let mut out = model.outputs().unwrap();
    model
        .evaluate_at(t, x, &mut model.new_data(), &mut out)
        .unwrap();
    out
}

fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 1e-12 * scale
}

#[test]
fn a_measured_centre_gives_the_closed_form_outputs_of_the_known_motion() {
    let scenario = scenario(&["novel"]);
    let known = variant(&scenario, "known");
    let perceived = variant(&scenario, "perceived-exact");
    assert!(perceived.perceives() && !known.perceives());
    let mut model = scenario.constraint_model(&perceived).unwrap();
    let planned = scenario.constraint_model(&known).unwrap();
    let sensor = perceived.perceived().unwrap();
    assert_eq!(sensor.len(), 1);
    assert_eq!(sensor[0].row(), 1, "the plane is row 0, the obstacle row 1");
    // During the acceleration, near the obstacle, moving towards it.
    let t = 19.0;
    let x = [0.9, 0.33, 0.01, 0.1, -0.05, 0.02];
    let truth = sensor[0].truth(t);
    model.set_measurement(1, &truth).unwrap();
    let measured = outputs_at(&model, t, &x);
    let known_out = outputs_at(&planned, t, &x);
    let (c, cv, ca) = true_centre(t);
    let (y, dy, a, b) = closed_form(&x, c, cv, ca);
    for out in [&measured, &known_out] {
        assert!(close(out.xi(1)[0], y, 1e-2), "{} {y}", out.xi(1)[0]);
        assert!(close(out.xi(1)[1], dy, 1e-1), "{} {dy}", out.xi(1)[1]);
        for k in 0..3 {
            assert!(close(out.a(1)[k], a[k], 1e-2), "{:?} {a:?}", out.a(1));
        }
        assert!(close(out.b(1), b, 1e-1), "{} {b}", out.b(1));
        // The plane x2 >= 0.13 is not measured.
        assert_eq!(out.xi(0), [0.13 - x[1], -x[4]]);
    }
    // Told zero acceleration, b lacks exactly 2 e.c'' (SPEC 13.1).
    let Measurement::Obstacle(state) = truth else {
        panic!("a centre is measured as an obstacle state");
    };
    let zero = ObstacleState {
        acceleration: [0.0; 3],
        ..state
    };
    model
        .set_measurement(1, &Measurement::Obstacle(zero))
        .unwrap();
    let told_zero = outputs_at(&model, t, &x);
    let missing = 2.0 * (x[0] - c[0]) * ca[0];
    assert!(missing.abs() > 1e-3);
    assert!(close(told_zero.b(1), b - missing, 1e-1));
    assert_eq!(told_zero.xi(1), measured.xi(1));
    // Between samples the model predicts the centre with the acceleration it
    // was told: 5 ms later, with the true one, the truth again.
    let later = t + 0.005;
    model.set_measurement(1, &truth).unwrap();
    let predicted = outputs_at(&model, later, &x);
    let (c, cv, ca) = true_centre(later);
    let (y, dy, _, b) = closed_form(&x, c, cv, ca);
    assert!(close(predicted.xi(1)[0], y, 1e-2));
    assert!(close(predicted.xi(1)[1], dy, 1e-1));
    assert!(close(predicted.b(1), b, 1e-1));
    // Clear: back to the planned motion.
    model.set_measurement(1, &Measurement::Clear).unwrap();
    let cleared = outputs_at(&model, later, &x);
    assert!(close(cleared.xi(1)[0], y, 1e-2));
}

fn run(scenario: &Scenario, variant: &Variant, law: &str) -> (Trace, Controller) {
    let law = scenario
        .laws()
        .iter()
        .find(|l| l.name() == law)
        .expect("the law is in the file");
    let mut simulation = scenario.simulation_for(variant).unwrap();
    let mut controller = scenario.controller(variant, law).unwrap();
    let mut monitor = scenario.monitor(variant).unwrap();
    let trace = simulation
        .run(&mut controller, monitor.as_mut(), &mut |_| {})
        .unwrap();
    (trace, controller)
}

/// Largest `|u_1 - u_2|` over the run, and the largest `|u|`.
fn command_difference(one: &Trace, two: &Trace) -> (f64, f64) {
    let diff = one
        .u
        .iter()
        .zip(&two.u)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let scale = one.u.iter().map(|u| u.abs()).fold(0.0, f64::max);
    (diff, scale)
}

#[test]
fn measured_exactly_with_the_true_acceleration_the_filter_sees_the_known_motion() {
    let laws = ["standard", "novel", "smooth", "cbf_qp"];
    let scenario = scenario(&laws);
    let known = variant(&scenario, "known");
    let exact = variant(&scenario, "perceived-exact");
    let zero = variant(&scenario, "perceived-zero-acceleration");
    for law in laws {
        let (planned, _) = run(&scenario, &known, law);
        let (measured, _) = run(&scenario, &exact, law);
        assert!(
            planned.metrics().corrective_steps > 0,
            "{law}: the obstacle is met"
        );
        // Along the planned run's states, the filter's inputs agree to rounding
        // (the centre c + m(t) is summed in another order).
        let mut model = scenario.constraint_model(&exact).unwrap();
        let plan = scenario.constraint_model(&known).unwrap();
        let mut sensor = exact.perceived().unwrap();
        let (mut one, mut two) = (model.outputs().unwrap(), model.outputs().unwrap());
        let (mut data_one, mut data_two) = (model.new_data(), plan.new_data());
        for k in 0..planned.samples() {
            let t = planned.time[k];
            let x = &planned.state[k * 6..(k + 1) * 6];
            model.set_measurement(1, &sensor[0].measure(t)).unwrap();
            model.evaluate_at(t, x, &mut data_one, &mut one).unwrap();
            plan.evaluate_at(t, x, &mut data_two, &mut two).unwrap();
            assert!(close(one.xi(1)[0], two.xi(1)[0], 1e-2), "{law} t = {t}");
            assert!(close(one.xi(1)[1], two.xi(1)[1], 1e-1), "{law} t = {t}");
            assert!(close(one.b(1), two.b(1), 1e-1), "{law} t = {t}");
            for k in 0..3 {
                assert!(close(one.a(1)[k], two.a(1)[k], 1e-2), "{law} t = {t}");
            }
        }
        let (diff, scale) = command_difference(&planned, &measured);
        if law == "novel" {
            // The novel law's one-sample brakes switch on the sign of `Phi`: a
            // rounding difference can flip a sample, so the runs agree only
            // up to the first such flip; they start identical.
            let first = planned.u.iter().zip(&measured.u).position(|(a, b)| a != b);
            let first = first.map_or(planned.samples(), |i| i / 3);
            eprintln!("{law}: first command that differs at sample {first}");
            assert!(
                first as f64 * 1e-3 > 21.0,
                "{law}: first difference at {first}"
            );
            continue;
        }
        eprintln!("{law}: commands differ by at most {diff:e} (|u| <= {scale})");
        assert!(
            diff <= 1e-9 * scale,
            "{law}: commands differ by {diff} (|u| <= {scale})"
        );
        // Told zero acceleration, the filter's commands are not the same.
        let (told_zero, _) = run(&scenario, &zero, law);
        let (diff, _) = command_difference(&planned, &told_zero);
        assert!(diff > 1e-6 * scale, "{law}: {diff}");
    }
}

#[test]
fn told_zero_acceleration_the_cbf_qp_settles_outside_by_the_missing_term_over_lambda_squared() {
    // The CBF-QP keeps y'' + 2 lambda y' + lambda^2 y <= 0 with b short of the
    // obstacle's 2 e.c'' (SPEC 13.1): at rest on the boundary it settles where
    // lambda^2 y = 2 e.c'', at most 2 rho |c''| / lambda^2 = 4.5e-6 m^2.
    let scenario = scenario(&["cbf_qp"]);
    let (exact, _) = run(&scenario, &variant(&scenario, "perceived-exact"), "cbf_qp");
    let (zero, _) = run(
        &scenario,
        &variant(&scenario, "perceived-zero-acceleration"),
        "cbf_qp",
    );
    let bound = 2.0 * RADIUS * 0.018 / (20.0 * 20.0);
    assert_eq!(exact.metrics().max_violation, 0.0);
    let crossed = zero.metrics().max_violation;
    assert!(
        crossed <= bound && crossed >= 0.5 * bound,
        "{crossed} against {bound}"
    );
}

/// The samples' obstacle values `h_2(t_k, x_k)` of the true motion, closed form.
fn true_values(trace: &Trace) -> Vec<f64> {
    (0..trace.time.len())
        .map(|k| {
            let (c, cv, ca) = true_centre(trace.time[k]);
            closed_form(&trace.state[k * 6..(k + 1) * 6], c, cv, ca).0
        })
        .collect()
}

#[test]
fn with_noise_the_filter_sees_the_seeded_measurements_and_the_monitor_the_truth() {
    let scenario = scenario(&["smooth"]);
    let noisy = variant(&scenario, "perceived");
    let (trace, controller) = run(&scenario, &noisy, "smooth");
    let Controller::Filter(filter) = controller else {
        panic!("smooth is a filter");
    };
    // Replay the sensor: the same seeded draws, one measurement per sample.
    let mut sensor = noisy.perceived().unwrap();
    let samples = trace.samples();
    let mut errors = Vec::with_capacity(3 * samples);
    let mut last = None;
    for k in 0..samples {
        let t = trace.time[k];
        let (Measurement::Obstacle(seen), Measurement::Obstacle(truth)) =
            (sensor[0].measure(t), sensor[0].truth(t))
        else {
            panic!("a centre is measured as an obstacle state");
        };
        for j in 0..3 {
            errors.push(seen.position[j] - truth.position[j]);
        }
        assert_eq!(seen.velocity, truth.velocity, "no velocity noise");
        assert_eq!(seen.acceleration, [0.0; 3], "zero acceleration told");
        last = Some(seen);
    }
    // The noise is white with the deviation of the file, 1e-4 m.
    let n = errors.len() as f64;
    let mean = errors.iter().sum::<f64>() / n;
    let deviation = (errors.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / n).sqrt();
    assert!(mean.abs() < 4.0 * 1e-4 / n.sqrt(), "mean {mean}");
    assert!(
        (deviation / 1e-4 - 1.0).abs() < 0.02,
        "deviation {deviation}"
    );
    let lag_one = errors.windows(4).map(|w| w[0] * w[3]).sum::<f64>() / (n * deviation * deviation);
    assert!(
        lag_one.abs() < 0.02,
        "correlation between samples {lag_one}"
    );
    // The filter's last outputs are those of the last measured centre, at the
    // last sample's state.
    let seen = last.expect("samples");
    let k = samples - 1;
    let x = &trace.state[k * 6..(k + 1) * 6];
    let (y, dy, _, _) = closed_form(x, seen.position, seen.velocity, seen.acceleration);
    let xi = filter.outputs().xi(1);
    assert!(
        close(xi[0], y, 1e-2) && close(xi[1], dy, 1e-1),
        "{xi:?} {y} {dy}"
    );
    // The monitor judges the true motion: the closed form of the truth at every
    // sample, where the measured obstacle differs by the noise.
    let obstacle: Vec<f64> = trace
        .constraint_values
        .chunks_exact(2)
        .map(|h| h[1])
        .collect();
    let truth = true_values(&trace);
    let worst = obstacle
        .iter()
        .zip(&truth)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst <= 1e-14, "monitor against the truth: {worst}");
    let truth_last = truth[k];
    assert!(
        (xi[0] - truth_last).abs() > 1e-7,
        "the filter saw noise: {}",
        xi[0] - truth_last
    );
}

#[test]
fn measuring_and_filtering_a_perceived_obstacle_allocates_nothing() {
    let laws = ["standard", "novel", "smooth", "cbf_qp"];
    let scenario = scenario(&laws);
    let noisy = variant(&scenario, "perceived");
    for law in scenario.laws() {
        let mut simulation = scenario.simulation_for(&noisy).unwrap();
        let Controller::Filter(mut filter) = scenario.controller(&noisy, law).unwrap() else {
            panic!("{}: a filter", law.name());
        };
        // The closed loop from t = 0; allocations counted over 20.5-22.5 s, the
        // approach to the obstacle and the contact.
        let (allocations, corrected) =
            closed_loop_allocations(&mut simulation, &mut filter, law.name(), 22_500, 20_500);
        assert_eq!(allocations, 0, "{}", law.name());
        assert!(corrected > 0, "{}: the obstacle is met", law.name());
    }
}

/// `samples` samples of the closed loop of `simulation` under `filter`, every
/// sample's measurements set on the filter before its step as the simulation
/// sets them: the heap allocations of the samples from `counted_from` on (the
/// measurements and the step), and how many commands differ from the nominal.
fn closed_loop_allocations(
    simulation: &mut Simulation,
    filter: &mut DynFilter,
    name: &str,
    samples: usize,
    counted_from: usize,
) -> (usize, usize) {
    let t_a = simulation.sampling_interval;
    let mut x = simulation.initial_state.clone();
    let (n, m) = (x.len(), filter.outputs().input_dim());
    let mut next = vec![0.0; n];
    let mut interior = vec![0.0; simulation.inter_sample_points * n];
    let (mut p, mut v) = (vec![0.0; 3], vec![0.0; 3]);
    let (mut u_no, mut u) = (vec![0.0; m], vec![0.0; m]);
    let (mut allocations, mut corrected) = (0, 0);
    for k in 0..samples {
        let t = k as f64 * t_a;
        simulation.reference.sample(t, &mut p, &mut v);
        simulation.nominal.command(t, &x, &p, &v, &mut u_no);
        let before = invariance_fixtures::allocations();
        for sensor in &mut simulation.perceived {
            let measurement = sensor.measure(t);
            filter.set_measurement(sensor.row(), &measurement).unwrap();
        }
        let command = filter.step_at(t, &x, &u_no, t_a);
        if k >= counted_from {
            allocations += invariance_fixtures::allocations() - before;
        }
        u.copy_from_slice(command.unwrap_or_else(|e| panic!("{name}: {e}")));
        corrected += usize::from(u != u_no);
        simulation
            .plant
            .step(&x, &u, t_a, &mut next, &mut interior)
            .unwrap();
        x.copy_from_slice(&next);
    }
    (allocations, corrected)
}

/// The error of the shipped file with `from` replaced by `to`.
fn broken(from: &str, to: &str) -> String {
    let text = shipped(FILE);
    assert!(text.contains(from), "{from}");
    match Scenario::from_toml(&text.replacen(from, to, 1), format!("{SCENARIOS}/{FILE}")) {
        Ok(_) => panic!("{to}: accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn broken_perceived_fields_are_refused_with_their_names() {
    let noisy = "perceived = { position_noise = 1e-4, velocity_noise = 0.0, seed = 1 }";
    let message = broken(
        noisy,
        "perceived = { position_noise = -1e-4, velocity_noise = 0.0, seed = 1 }",
    );
    assert!(
        message.contains("variant[3].constraint[0].perceived.position_noise")
            && message.contains("must be finite and >= 0"),
        "{message}"
    );
    let message = broken(
        noisy,
        "perceived = { position_noise = 1e-4, velocity_noise = nan }",
    );
    assert!(message.contains("perceived.velocity_noise"), "{message}");
    let message = broken(noisy, "perceived = { position_nois = 1e-4 }");
    assert!(
        message.contains("unknown field `position_nois`"),
        "{message}"
    );
    let message = broken(noisy, "perceived = { seed = -1 }");
    assert!(message.contains("seed"), "{message}");
    let message = broken(noisy, "perceived = { true_acceleration = 1 }");
    assert!(
        message.contains("true_acceleration") || message.contains("boolean"),
        "{message}"
    );
    // A plane that turns cannot be measured through its offset.
    let message = broken(
        "offset = 0.13\n",
        "offset = 0.13\nperceived = {}\nnormal_motion = [{ knots = [0.0, 1.0], coefficients = [[0.0]] }, \
         { knots = [0.0, 1.0], coefficients = [[0.0]] }, { knots = [0.0, 1.0], coefficients = [[0.0]] }]\n",
    );
    assert!(
        message.contains("constraint[0].normal_motion") && message.contains("perceived"),
        "{message}"
    );
}

/// The Panda file with the obstacle far away and a plane `2 x - 0.94 + m(t) <= 0`
/// on the tool (`x <= 0.47 - m(t) / 2`, a normal of length 2 so that the unit
/// normal's scaling shows), `m = 0.1 t + 0.2 t^2`, with `perceived` (if given).
fn panda_plane_text(perceived: Option<&str>) -> String {
    let plane = "[[constraint]]\nkind = \"plane\"\nnormal = [2.0, 0.0, 0.0]\noffset = -0.94\n\
                 motion = { knots = [0.0, 10.0], coefficients = [[0.0, 0.1, 0.2]] }\n";
    let plane = match perceived {
        Some(p) => format!("{plane}perceived = {p}\n"),
        None => plane.to_string(),
    };
    let text = shipped(PANDA);
    let at = text
        .find("[[constraint]]")
        .expect("the Panda file has constraints");
    format!("{}{plane}\n{}", &text[..at], &text[at..])
}

#[test]
fn a_robot_plane_measured_exactly_gives_the_commands_of_its_known_motion() {
    // The library's robot plane is `n^T p / |n| <= d` on the unit normal: the
    // offset measured is `d(t) = -(offset + m(t)) / |n|` (SPEC 13.4), which the
    // known-motion run reaches through the plane's motion (SPEC 11).
    let laws = ["novel", "smooth", "cbf_qp"];
    let known = shortened_text(PANDA, panda_plane_text(None), PANDA_END_TIME, &laws);
    let exact = shortened_text(
        PANDA,
        panda_plane_text(Some("{ true_acceleration = true }")),
        PANDA_END_TIME,
        &laws,
    );
    let (known_arm, exact_arm) = (variant(&known, "arm"), variant(&exact, "arm"));
    assert!(exact_arm.perceives() && !known_arm.perceives());
    let sensor = exact.perceived(&exact_arm).unwrap();
    assert_eq!(sensor.len(), 1);
    assert_eq!(sensor[0].row(), 0, "the plane is the first row");
    // The truth measured at t: d = -(-0.94 + 0.1 t + 0.2 t^2) / 2.
    let t = 0.25;
    match sensor[0].truth(t) {
        Measurement::Offset(state) => {
            let m = 0.1 * t + 0.2 * t * t;
            assert!(close(state.offset, -(-0.94 + m) / 2.0, 1.0), "{state:?}");
            assert!(close(state.rate, -(0.1 + 0.4 * t) / 2.0, 1.0), "{state:?}");
            assert!(close(state.acceleration, -0.2, 1.0), "{state:?}");
        }
        other => panic!("a plane's offset, got {other:?}"),
    }
    for law in laws {
        let (planned, _) = run(&known, &known_arm, law);
        let (measured, _) = run(&exact, &exact_arm, law);
        assert!(
            planned.active.iter().any(|&a| a),
            "{law}: the plane is met in the run"
        );
        let (diff, scale) = command_difference(&planned, &measured);
        assert!(diff <= 1e-9 * scale, "{law}: {diff} of {scale}");
    }
    // With noise the filter commands otherwise; a turning plane stays refused.
    let noisy = shortened_text(
        PANDA,
        panda_plane_text(Some("{ position_noise = 1e-4, seed = 2 }")),
        PANDA_END_TIME,
        &["smooth"],
    );
    let (planned, _) = run(&known, &known_arm, "smooth");
    let (seen, _) = run(&noisy, &variant(&noisy, "arm"), "smooth");
    assert!(command_difference(&planned, &seen).0 > 0.0);
}

#[test]
fn a_perceived_plane_offset_measured_exactly_gives_the_commands_of_its_known_motion() {
    // paper-fig3-moving: the wall x1 <= 0.70 - m(t), m of degree 2 with knots on
    // samples; planes alone go through the exact linear model, which takes the
    // measured offset itself.
    let name = "paper-fig3-moving.toml";
    let text = shipped(name);
    let wall = "offset = -0.70\n# Pieces";
    assert!(text.contains(wall));
    let perceived = text.replacen(
        wall,
        "offset = -0.70\nperceived = { true_acceleration = true }\n# Pieces",
        1,
    );
    let known = shortened_text(name, text, "17.0", &["novel", "smooth"]);
    let measured = shortened_text(name, perceived, "17.0", &["novel", "smooth"]);
    let v_known = variant(&known, "braking");
    let v_measured = variant(&measured, "braking");
    assert!(v_measured.perceives());
    assert_eq!(v_measured.perceived().unwrap()[0].row(), 3);
    for law in ["novel", "smooth"] {
        let (one, _) = run(&known, &v_known, law);
        let (two, _) = run(&measured, &v_measured, law);
        assert!(one.metrics().corrective_steps > 0, "{law}");
        let (diff, scale) = command_difference(&one, &two);
        assert!(diff <= 1e-9 * scale, "{law}: {diff}");
        let worst = one
            .constraint_values
            .iter()
            .zip(&two.constraint_values)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(worst <= 1e-12, "{law}: the same truth to rounding: {worst}");
    }
}

#[test]
fn a_perceived_ball_takes_its_measured_centre_and_measured_where_it_is_gives_its_commands() {
    // obstacle-circle's `workspace`: the ball |x - (0.60, 0.27, 0)| <= 0.13 at rest.
    let name = "obstacle-circle.toml";
    let text = shipped(name);
    let ball = "centre = [0.60, 0.27, 0.0]\nradius = 0.13\n";
    assert!(text.contains(ball));
    let perceived = text.replacen(ball, &format!("{ball}perceived = {{}}\n"), 1);
    let moved = text.replacen(ball, "centre = [0.61, 0.26, 0.0]\nradius = 0.13\n", 1);
    let laws = ["novel", "smooth"];
    let known = shortened_text(name, text, "30.0", &laws);
    let measured = shortened_text(name, perceived, "30.0", &laws);
    let moved = shortened_text(name, moved, "30.0", &laws);
    let (v_known, v_measured) = (
        variant(&known, "workspace"),
        variant(&measured, "workspace"),
    );
    // The model takes a measured centre: the ball built there, to rounding.
    let mut model = measured.constraint_model(&v_measured).unwrap();
    let there = moved
        .constraint_model(&variant(&moved, "workspace"))
        .unwrap();
    let row = v_measured.perceived().unwrap()[0].row();
    let centre = ObstacleState::at_rest(4.0, [0.61, 0.26, 0.0]);
    model
        .set_measurement(row, &Measurement::Obstacle(centre))
        .unwrap();
    let x = [0.7, 0.35, 0.0, 0.2, 0.1, 0.0];
    let (one, two) = (outputs_at(&model, 4.0, &x), outputs_at(&there, 4.0, &x));
    for i in 0..one.len() {
        assert!(close(one.xi(i)[0], two.xi(i)[0], 1e-1), "row {i}");
        assert!(close(one.xi(i)[1], two.xi(i)[1], 1.0), "row {i}");
        assert!(close(one.b(i), two.b(i), 1.0), "row {i}");
    }
    // A plane takes no centre.
    assert!(model
        .set_measurement(0, &Measurement::Obstacle(centre))
        .is_err());
    for law in laws {
        let (a, _) = run(&known, &v_known, law);
        let (b, _) = run(&measured, &v_measured, law);
        assert!(a.metrics().corrective_steps > 0, "{law}: the ball is met");
        let (diff, scale) = command_difference(&a, &b);
        assert!(diff <= 1e-9 * scale, "{law}: {diff}");
    }
}

// A perceived obstacle on a robot (`keep_out_sphere`, SPEC 13):
// `panda-moving-obstacle.toml` with the obstacle started 10 cm from the tool so
// that it is met within the short run.

const PANDA: &str = "panda-moving-obstacle.toml";
const PANDA_END_TIME: &str = "0.3";
/// The Panda's state `(q, q')`.
const PANDA_STATE: usize = 14;

/// The Panda file with the obstacle near the tool and `perceived` (if given) on
/// its keep-out sphere.
fn panda_text(perceived: Option<&str>) -> String {
    let text = shipped(PANDA).replacen(
        "obstacle_centre = [0.95, 0.15, 0.40]",
        "obstacle_centre = [0.56, 0.02, 0.40]",
        1,
    );
    match perceived {
        Some(p) => text.replacen(
            "obstacle_radius = 0.05\n",
            &format!("obstacle_radius = 0.05\nperceived = {p}\n"),
            1,
        ),
        None => text,
    }
}

fn panda(perceived: Option<&str>, laws: &[&str]) -> (Scenario, Variant) {
    let scenario = shortened_text(PANDA, panda_text(perceived), PANDA_END_TIME, laws);
    let variant = variant(&scenario, "arm");
    (scenario, variant)
}

#[test]
fn a_robot_obstacle_measured_exactly_gives_the_commands_of_its_known_motion() {
    let laws = ["novel", "smooth", "cbf_qp"];
    let (known, known_arm) = panda(None, &laws);
    let (exact, exact_arm) = panda(Some("{ true_acceleration = true }"), &laws);
    assert!(exact_arm.perceives() && !known_arm.perceives());
    let sensor = exact.perceived(&exact_arm).unwrap();
    assert_eq!(sensor.len(), 1);
    assert_eq!(sensor[0].row(), 0, "the keep-out sphere is the first row");
    for law in laws {
        let (planned, _) = run(&known, &known_arm, law);
        let (measured, _) = run(&exact, &exact_arm, law);
        assert!(
            planned.active.iter().step_by(29).any(|&a| a),
            "{law}: the obstacle is met in the run"
        );
        let (diff, scale) = command_difference(&planned, &measured);
        assert!(diff <= 1e-9 * scale, "{law}: {diff} of {scale}");
        assert_eq!(
            planned.constraint_values.len(),
            measured.constraint_values.len()
        );
    }
}

#[test]
fn a_noisy_robot_obstacle_reaches_the_filter_and_the_monitor_keeps_the_truth() {
    let (scenario, arm) = panda(
        Some("{ position_noise = 1e-4, velocity_noise = 0.0, seed = 3 }"),
        &["smooth"],
    );
    let (trace, controller) = run(&scenario, &arm, "smooth");
    let Controller::Filter(filter) = controller else {
        panic!("smooth is a filter");
    };
    let rows = scenario.row_kinds(&arm).unwrap().len();
    // The model without measurements is the truth (the file's motion); with the
    // sensor's measurement set on row 0 it is what the filter saw.
    let truth = scenario.constraint_model(&arm).unwrap();
    let mut seen_model = scenario.constraint_model(&arm).unwrap();
    let mut sensor = scenario.perceived(&arm).unwrap();
    let samples = trace.samples();
    let (mut worst_monitor, mut largest_seen) = (0.0_f64, 0.0_f64);
    for k in 0..samples {
        let t = trace.time[k];
        let x = &trace.state[k * PANDA_STATE..(k + 1) * PANDA_STATE];
        let measurement = sensor[0].measure(t);
        assert_ne!(measurement, sensor[0].truth(t), "noise at {t}");
        seen_model.set_measurement(0, &measurement).unwrap();
        let h_true = outputs_at(&truth, t, x).xi(0)[0];
        let h_seen = outputs_at(&seen_model, t, x).xi(0)[0];
        let recorded = trace.constraint_values[k * rows];
        worst_monitor = worst_monitor.max((recorded - h_true).abs());
        largest_seen = largest_seen.max((h_seen - h_true).abs());
        if k == samples - 1 {
            // The filter's last outputs are those of the last measurement.
            let xi = filter.outputs().xi(0);
            assert!(close(xi[0], h_seen, 1.0), "{} {h_seen}", xi[0]);
            assert!((xi[0] - h_true).abs() > 1e-7, "the filter saw the noise");
        }
    }
    assert!(
        worst_monitor <= 1e-14,
        "monitor against the truth: {worst_monitor}"
    );
    // The noise (1e-4 m on the centre) moves the filter's h by up to some 1e-4.
    assert!(
        largest_seen > 1e-5 && largest_seen < 1e-3,
        "measured against true h: {largest_seen}"
    );
    // A run told the motion in advance commands otherwise.
    let (known, known_arm) = panda(None, &["smooth"]);
    let (planned, _) = run(&known, &known_arm, "smooth");
    let (diff, scale) = command_difference(&planned, &trace);
    assert!(
        diff > 1e-9 * scale,
        "the noise changed the commands: {diff}"
    );
}

#[test]
fn perceived_robot_obstacles_after_a_box_and_joint_limits_are_measured_at_their_own_rows() {
    let before = "[[constraint]]              # a box for the tool (6 rows)\n\
        kind = \"box\"\nlower = [0.25, -0.20, 0.20]\nupper = [0.70, 0.40, 0.70]\n\n\
        [[constraint]]              # 14 rows\nkind = \"joint_limits\"\n\n\
        [[constraint]]              # 2 links x 2 obstacles, far from the arm\n\
        kind = \"keep_out_spheres\"\nlinks = [\"panda_link7\", \"panda_hand\"]\nradius = 0.05\n\
        obstacles = [[-0.6, 0.5, 0.3, 0.05], [-0.6, -0.5, 0.3, 0.05]]\n\
        perceived = { position_noise = 1e-4, seed = 5 }\n\n";
    let text = panda_text(Some("{ position_noise = 1e-4, seed = 9 }"));
    let at = text
        .find("[[constraint]]")
        .expect("the file has constraints");
    let text = format!("{}{before}{}", &text[..at], &text[at..]);
    let scenario = shortened_text(PANDA, text, "0.02", &["smooth"]);
    let arm = variant(&scenario, "arm");
    let kinds = scenario.row_kinds(&arm).unwrap();
    assert_eq!(kinds.len(), 6 + 14 + 4 + 1 + 14 + 14);
    let mut sensor = scenario.perceived(&arm).unwrap();
    let rows: Vec<usize> = sensor.iter().map(|s| s.row()).collect();
    assert_eq!(rows, [20, 21, 22, 23, 24]);
    // Counted one row per constraint, the rows would be 2 and 3: refused.
    assert!(arm.perceived().is_err());
    assert_eq!(&kinds[20..24], ["keep_out_spheres"; 4]);
    assert_eq!(kinds[24], "keep_out_sphere");
    assert_eq!((kinds[19], kinds[25]), ("joint_limits", "joint_limits"));
    // Rows l * 2 + j measure obstacle j: one reading of each obstacle on every
    // link's row, the obstacles' noises independent.
    let readings: Vec<Measurement> = sensor.iter_mut().map(|s| s.measure(0.0)).collect();
    assert_eq!(readings[0], readings[2]);
    assert_eq!(readings[1], readings[3]);
    let (Measurement::Obstacle(first), Measurement::Obstacle(second)) = (readings[0], readings[1])
    else {
        panic!("a centre is measured as an obstacle state");
    };
    let noise = |seen: [f64; 3], at: [f64; 3]| [seen[0] - at[0], seen[1] - at[1], seen[2] - at[2]];
    assert_ne!(
        noise(first.position, [-0.6, 0.5, 0.3]),
        noise(second.position, [-0.6, -0.5, 0.3])
    );
    // The run sets each measurement on its row: a box face or a joint limit
    // would refuse an obstacle state, and the filter's row 24 is the measured
    // sphere's.
    let (trace, controller) = run(&scenario, &arm, "smooth");
    let Controller::Filter(filter) = controller else {
        panic!("smooth is a filter");
    };
    for s in &mut sensor {
        s.restart();
    }
    let mut model = scenario.constraint_model(&arm).unwrap();
    let k = trace.samples() - 1;
    let t = trace.time[k];
    for _ in 0..k {
        for s in &mut sensor {
            s.measure(0.0);
        }
    }
    for s in &mut sensor {
        model.set_measurement(s.row(), &s.measure(t)).unwrap();
    }
    let x = &trace.state[k * PANDA_STATE..(k + 1) * PANDA_STATE];
    let expected = outputs_at(&model, t, x);
    for row in 20..=24 {
        assert!(
            close(filter.outputs().xi(row)[0], expected.xi(row)[0], 1.0),
            "row {row}: {} {}",
            filter.outputs().xi(row)[0],
            expected.xi(row)[0]
        );
    }
    let truth = outputs_at(&scenario.constraint_model(&arm).unwrap(), t, x);
    assert!((filter.outputs().xi(24)[0] - truth.xi(24)[0]).abs() > 1e-7);
}

#[test]
fn broken_perceived_fields_on_robot_obstacles_are_refused_with_their_names() {
    let refused = |perceived: &str, on_spheres: bool| -> String {
        let text = if on_spheres {
            shipped("panda-obstacles.toml").replacen(
                "kind = \"keep_out_spheres\"\n",
                &format!("kind = \"keep_out_spheres\"\nperceived = {perceived}\n"),
                1,
            )
        } else {
            panda_text(Some(perceived))
        };
        let name = if on_spheres {
            "panda-obstacles.toml"
        } else {
            PANDA
        };
        match Scenario::from_toml(&text, format!("{SCENARIOS}/{name}")) {
            Ok(_) => panic!("{perceived}: accepted"),
            Err(e) => {
                let message = e.to_string();
                println!("{message}");
                message
            }
        }
    };
    let message = refused("{ position_noise = -1e-4 }", false);
    assert!(
        message.contains("constraint[0].perceived.position_noise")
            && message.contains("must be finite and >= 0"),
        "{message}"
    );
    let message = refused("{ velocity_noise = nan }", true);
    assert!(
        message.contains(".perceived.velocity_noise") && message.contains(">= 0"),
        "{message}"
    );
    let message = refused("{ position_nois = 1e-4 }", false);
    assert!(
        message.contains("unknown field `position_nois`"),
        "{message}"
    );
    // Accepted where it is well formed: the shipped files with it parse.
    assert!(Scenario::from_toml(&panda_text(Some("{}")), format!("{SCENARIOS}/{PANDA}")).is_ok());
}

#[test]
fn measuring_and_filtering_perceived_robot_constraints_allocates_nothing() {
    // The Panda with a measured plane and a measured keep-out obstacle, both with
    // noise: every sample's measurements and filter step, the first excepted.
    let laws = ["standard", "novel", "smooth", "cbf_qp"];
    let text = panda_plane_text(Some("{ position_noise = 1e-4, seed = 4 }")).replacen(
        "obstacle_radius = 0.05\n",
        "obstacle_radius = 0.05\nperceived = { position_noise = 1e-4, seed = 5 }\n",
        1,
    );
    let text = text.replacen(
        "obstacle_centre = [0.95, 0.15, 0.40]",
        "obstacle_centre = [0.56, 0.02, 0.40]",
        1,
    );
    let scenario = shortened_text(PANDA, text, PANDA_END_TIME, &laws);
    let arm = variant(&scenario, "arm");
    for law in scenario.laws() {
        let mut simulation = scenario.simulation_for(&arm).unwrap();
        assert_eq!(simulation.perceived.len(), 2, "the plane and the obstacle");
        let Controller::Filter(mut filter) = scenario.controller(&arm, law).unwrap() else {
            panic!("{}: a filter", law.name());
        };
        let (allocations, corrected) =
            closed_loop_allocations(&mut simulation, &mut filter, law.name(), 300, 1);
        assert_eq!(allocations, 0, "{}", law.name());
        assert!(corrected > 0, "{}: a constraint is met", law.name());
    }
}
