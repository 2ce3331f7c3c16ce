//! The Panda arm as a plant of scenario files: its integrator against a finer one,
//! the shipped panda scenarios (shortened by a test-only end time), every new field
//! of the plant, the nominal controller and the robot constraint kinds rejected
//! with its name, and a full filter sample on panda-obstacles allocating nothing.

use invariance_control::ConstraintModel;
use invariance_sim::{Controller, Scenario};

invariance_fixtures::install_counting_allocator!();

mod common;
use common::{shipped, shortened, shortened_text, SCENARIOS as DIR};

/// As [`shortened`], without the default input box of the URDF efforts.
fn shortened_unbounded(name: &str, end_time: &str, laws: &[&str]) -> Scenario {
    let text = shipped(name).replacen("[plant]\n", "[plant]\neffort_limits = false\n", 1);
    assert!(text.contains("effort_limits = false"));
    shortened_text(name, text, end_time, laws)
}

#[test]
fn the_arm_integrator_matches_a_sixteen_times_finer_one() {
    let scenario = shortened("panda-workspace.toml", "0.001", &["novel"]);
    let mut plant = scenario.simulation().unwrap().plant;
    let mut x = scenario.simulation().unwrap().initial_state;
    x[7] = 0.8; // joint 1 swinging, joint 4 under gravity
    x[10] = -0.5;
    let u = [5.0, -20.0, 1.0, 10.0, 0.5, 1.0, 0.2];
    let n = plant.state_dim();
    let (mut coarse, mut interior) = (vec![0.0; n], vec![0.0; 10 * n]);
    plant
        .step(&x, &u, 1e-2, &mut coarse, &mut interior)
        .unwrap();
    // The same step as 16 steps of T/16 (each with its own 11 segments).
    let mut fine = x.clone();
    let mut next = vec![0.0; n];
    for _ in 0..16 {
        plant
            .step(&fine, &u, 1e-2 / 16.0, &mut next, &mut interior)
            .unwrap();
        fine.copy_from_slice(&next);
    }
    let error = coarse
        .iter()
        .zip(&fine)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    // RK4 on h = 10 ms / 11: the global error is far below the 1e-9 rad scale
    // of the inter-sample values reported.
    assert!(error < 1e-9, "{error}");
    // And it moved: the torques do something.
    assert!((coarse[0] - x[0]).abs() > 1e-3);
}

#[test]
fn the_output_is_the_tool_position_and_the_circle_starts_there() {
    let scenario = shortened("panda-workspace.toml", "0.001", &["novel"]);
    let mut simulation = scenario.simulation().unwrap();
    let mut y = [0.0; 3];
    simulation.plant.output(&simulation.initial_state, &mut y);
    // invctl robot at the configuration: the default tool panda_tcp (0.1034 m
    // along the hand's z from the flange) at (0.46348, 0, 0.40279).
    for (got, want) in y.iter().zip([0.46348, 0.0, 0.40279]) {
        assert!((got - want).abs() < 1e-5, "{y:?}");
    }
}

#[test]
fn the_novel_law_keeps_the_workspace_constraints_to_the_drift_and_exactly_with_a_margin() {
    // Without torque limits (the effort-limited default is the next test). The
    // arm's a(x) and b(x) change inside an interval, so Proposition 2 holds to the
    // drift of SPEC 12, at the samples too (8.3e-10 measured on the Panda's
    // published inertias); the margin of SPEC 12 makes it exact.
    let scenario = shortened_unbounded("panda-workspace.toml", "2.0", &["unfiltered", "novel"]);
    assert!(scenario.variants()[0].input_limits.is_none());
    let variant = &scenario.variants()[0];
    let laws = scenario.laws();
    let nominal = scenario.run(variant, &laws[0], &mut |_| {}).unwrap();
    let novel = scenario.run(variant, &laws[1], &mut |_| {}).unwrap();
    // The nominal controller leaves the cone at once (its axis is 16.7 deg off).
    assert!(nominal.metrics().max_violation > 0.01);
    let at_samples = novel
        .constraint_values
        .iter()
        .fold(f64::NEG_INFINITY, |a, &b| a.max(b));
    assert!(at_samples <= 1e-8, "{at_samples}");
    let m = novel.metrics();
    assert!(m.corrective_steps > 0);
    // Between the samples the nonlinear plant moves a and b: a small excess only.
    assert!(m.max_violation < 1e-6, "{}", m.max_violation);
    let text = shipped("panda-workspace.toml")
        .replacen("[plant]\n", "[plant]\neffort_limits = false\n", 1)
        .replacen("\ngamma = ", "\nconstraint_margin = 1e-8\ngamma = ", 1);
    let tightened = shortened_text("panda-workspace.toml", text, "2.0", &["novel"]);
    let exact = tightened
        .run(&tightened.variants()[0], &tightened.laws()[0], &mut |_| {})
        .unwrap();
    assert!(
        exact.metrics().max_violation <= 0.0,
        "{}",
        exact.metrics().max_violation
    );
    let arm = scenario.arm_metrics(variant, &novel).unwrap().unwrap();
    assert_eq!(arm.max_torque.len(), 7);
    assert_eq!(arm.effort_limit[0], 87.0);
    let kinds: Vec<&str> = arm
        .max_violation_by_kind
        .keys()
        .map(String::as_str)
        .collect();
    assert_eq!(
        kinds,
        [
            "box",
            "joint_limits",
            "joint_velocity_limits",
            "keep_out_sphere",
            "orientation_cone",
            "plane"
        ]
    );
    let rows = scenario.row_kinds(variant).unwrap().len();
    // 1 plane + 6 box faces + 1 sphere + 14 position + 14 velocity + 1 cone.
    assert_eq!(rows, 37);
}

#[test]
fn the_urdf_efforts_bound_every_command_by_default() {
    let scenario = shortened(
        "panda-workspace.toml",
        "2.0",
        &["unfiltered", "novel", "smooth"],
    );
    let variant = &scenario.variants()[0];
    let limits = variant.input_limits.as_ref().expect("the URDF efforts");
    // The Panda's URDF: 87 N m on joints 1-4, 12 N m on 5-7.
    let effort = [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0];
    assert_eq!(limits.upper(), effort);
    assert_eq!(limits.lower(), effort.map(|e| -e));
    let laws = scenario.laws();
    let mut saturated = Vec::new();
    for law in laws {
        let trace = scenario.run(variant, law, &mut |_| {}).unwrap();
        let arm = scenario.arm_metrics(variant, &trace).unwrap().unwrap();
        for (j, (tau, e)) in arm.max_torque.iter().zip(effort).enumerate() {
            assert!(*tau <= e * (1.0 + 1e-9), "{}: joint {j}: {tau}", law.name());
        }
        saturated.push(trace.metrics().saturated_steps);
        if law.name() == "smooth" {
            // Its braking is spread over time: it never needs the box, and keeps
            // every constraint at the samples.
            assert_eq!(trace.metrics().saturated_steps, 0);
            let at_samples = trace
                .constraint_values
                .iter()
                .fold(f64::NEG_INFINITY, |a, &b| a.max(b));
            assert!(at_samples <= 1e-12, "{at_samples}");
        }
    }
    // The novel law's one-step brakes (case 2b) ask more than the wrist's 12 N m.
    assert!(saturated[1] > 0, "{saturated:?}");
    // The unbounded file has no box at all.
    let unbounded = shortened_unbounded("panda-workspace.toml", "0.01", &["novel"]);
    assert!(unbounded.variants()[0].input_limits.is_none());
}

#[test]
fn panda_obstacles_has_over_400_constraints_and_a_full_sample_allocates_nothing() {
    let scenario = shortened("panda-obstacles.toml", "0.05", &["novel", "smooth"]);
    let variant = &scenario.variants()[0];
    let model = scenario.constraint_model(variant).unwrap();
    assert!(
        model.relative_degrees().len() >= 400,
        "{}",
        model.relative_degrees().len()
    );
    assert_eq!(model.relative_degrees().len(), 428);
    let mut simulation = scenario.simulation().unwrap();
    let x = simulation.initial_state.clone();
    let mut u_no = vec![0.0; 7];
    let (mut p, mut v) = (vec![0.0; 3], vec![0.0; 3]);
    simulation.reference.sample(0.0, &mut p, &mut v);
    simulation.nominal.command(0.0, &x, &p, &v, &mut u_no);
    for law in scenario.laws() {
        let Controller::Filter(mut filter) = scenario.controller(variant, law).unwrap() else {
            panic!("a filter");
        };
        filter.step(&x, &u_no, 1e-3).unwrap();
        let before = invariance_fixtures::allocations();
        for _ in 0..10 {
            filter.step(&x, &u_no, 1e-3).unwrap();
        }
        let after = invariance_fixtures::allocations();
        assert_eq!(
            after - before,
            0,
            "{}: allocations per 10 samples",
            law.name()
        );
    }
    // The counter counts.
    let v: Vec<u8> = Vec::with_capacity(3);
    assert!(invariance_fixtures::allocations() > 0 && v.capacity() >= 3);
}

const ROBOT: &str = r#"
name = "arm"
sampling_interval = 0.001
end_time = 0.01
gamma = -10.0

[plant]
kind = "robot"
urdf = "../robots/panda/panda.urdf"
configuration = [0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785]
damping = [0.1, 0.1, 0.1, 0.1, 0.05, 0.05, 0.05]

[nominal]
kind = "cartesian_impedance"
stiffness = [800.0, 800.0, 800.0]
damping = [60.0, 60.0, 60.0]
rotational_stiffness = 20.0
tool_axis = [0.0, 0.0, 1.0]
axis_direction = [0.0, 0.0, -1.0]

[reference]
kind = "constant"
position = [0.46, 0.0, 0.40]

[[constraint]]
kind = "plane"
normal = [1.0, 0.0, 0.0]
offset = -0.6

[[constraint]]
kind = "box"
lower = [0.2, -0.3, 0.1]
upper = [0.7, 0.3, 0.8]
faces = ["x+", "z-"]

[[constraint]]
kind = "keep_out_sphere"
link = "panda_hand"
radius = 0.05
obstacle_centre = [0.3, 0.3, 0.5]
obstacle_radius = 0.05

[[constraint]]
kind = "keep_out_spheres"
links = ["panda_link4", "panda_hand"]
radius = 0.08
obstacles = [[0.8, 0.5, 0.5, 0.05]]

[[constraint]]
kind = "joint_limits"
margin = 0.01

[[constraint]]
kind = "joint_velocity_limits"
fraction = 0.5

[[constraint]]
kind = "orientation_cone"
axis = [0.0, 0.0, 1.0]
direction = [0.0, 0.0, -1.0]
angle = 0.3

[[variant]]
name = "base"

[[law]]
kind = "novel"
"#;

fn robot_error(text: &str) -> String {
    match Scenario::from_toml(text, format!("{DIR}/broken.toml")) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

fn assert_mentions(message: &str, parts: &[&str]) {
    for part in parts {
        assert!(message.contains(part), "no {part:?} in:\n{message}");
    }
}

#[test]
fn the_valid_robot_file_builds_with_every_kind() {
    let scenario =
        Scenario::from_toml(ROBOT, format!("{DIR}/arm.toml")).unwrap_or_else(|e| panic!("{e}"));
    let variant = &scenario.variants()[0];
    // 1 + 2 faces + 1 + 2 + 14 + 14 + 1.
    assert_eq!(
        scenario
            .constraint_model(variant)
            .unwrap()
            .relative_degrees()
            .len(),
        35
    );
    scenario.dry_run().unwrap();
}

#[test]
fn every_robot_field_with_a_broken_value_is_named() {
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "urdf = \"../robots/panda/panda.urdf\"",
            "urdf = \"nowhere.urdf\"",
            &["`plant.urdf`", "nowhere.urdf"],
        ),
        (
            "urdf = \"../robots/panda/panda.urdf\"",
            "urdf = \"../robots/panda/panda.urdf\"\ntool = \"hand\"",
            &["`plant.tool`", "hand"],
        ),
        (
            "configuration = [0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785]",
            "configuration = [0.0, -0.3]",
            &["`plant.configuration`", "7 entries"],
        ),
        (
            "configuration = [0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785]",
            "configuration = [0.0, -0.3, 0.0, 2.2, 0.0, 1.9, 0.785]",
            &["`plant.configuration[3]`", "URDF limits"],
        ),
        (
            "damping = [0.1, 0.1, 0.1, 0.1, 0.05, 0.05, 0.05]",
            "damping = [-0.1, 0.1, 0.1, 0.1, 0.05, 0.05, 0.05]",
            &["`plant.damping`", ">= 0"],
        ),
        (
            "damping = [0.1, 0.1, 0.1, 0.1, 0.05, 0.05, 0.05]",
            "damping = [0.1]\nsubsteps = 1",
            &["`plant.damping`", "7 entries"],
        ),
        (
            "damping = [0.1, 0.1, 0.1, 0.1, 0.05, 0.05, 0.05]",
            "substeps = 0",
            &["`plant.substeps`", "at least 1"],
        ),
        (
            "damping = [0.1, 0.1, 0.1, 0.1, 0.05, 0.05, 0.05]",
            "effort_limits = \"yes\"",
            &["effort_limits", "bool"],
        ),
        (
            "gamma = -10.0",
            "gamma = -10.0\ninput_limits = { lower = [-1.0, -1.0, -1.0], upper = [1.0, 1.0, 1.0] }",
            &["`input_limits.lower`", "7 entries"],
        ),
        (
            "stiffness = [800.0, 800.0, 800.0]",
            "stiffness = [800.0, 800.0]",
            &["`nominal.stiffness`", "3 entries"],
        ),
        (
            "damping = [60.0, 60.0, 60.0]",
            "damping = [60.0, -1.0, 60.0]",
            &["`nominal.damping`", ">= 0"],
        ),
        (
            "rotational_stiffness = 20.0",
            "rotational_stiffness = -20.0",
            &["`nominal.rotational_stiffness`", "-20.0"],
        ),
        (
            "rotational_stiffness = 20.0",
            "rotational_damping = inf",
            &["`nominal.rotational_damping`", "inf"],
        ),
        (
            "rotational_stiffness = 20.0",
            "null_space_stiffness = -1.0",
            &["`nominal.null_space_stiffness`"],
        ),
        (
            "rotational_stiffness = 20.0",
            "null_space_damping = nan",
            &["`nominal.null_space_damping`"],
        ),
        (
            "tool_axis = [0.0, 0.0, 1.0]",
            "tool_axis = [0.0, 0.0, 0.0]",
            &["`nominal.tool_axis`", "not be zero"],
        ),
        (
            "axis_direction = [0.0, 0.0, -1.0]",
            "axis_direction = [0.0, nan, -1.0]",
            &["`nominal.axis_direction`", "finite"],
        ),
        (
            "normal = [1.0, 0.0, 0.0]",
            "normal = [1.0, 0.0]",
            &["`constraint[0].normal`", "3 entries"],
        ),
        (
            "lower = [0.2, -0.3, 0.1]",
            "lower = [0.8, -0.3, 0.1]",
            &["`constraint[1].upper`", "exceed lower"],
        ),
        (
            "lower = [0.2, -0.3, 0.1]",
            "lower = [0.2, nan, 0.1]",
            &["`constraint[1].lower`", "finite"],
        ),
        (
            "upper = [0.7, 0.3, 0.8]",
            "upper = [0.7, 0.3, inf]",
            &["`constraint[1].upper`", "finite"],
        ),
        (
            "faces = [\"x+\", \"z-\"]",
            "faces = [\"x+\", \"w\"]",
            &["`constraint[1].faces`", "\"w\""],
        ),
        (
            "faces = [\"x+\", \"z-\"]",
            "faces = []",
            &["`constraint[1].faces`", "empty"],
        ),
        (
            "faces = [\"x+\", \"z-\"]",
            "link = \"nowhere\"",
            &["`constraint[1].link`", "nowhere"],
        ),
        (
            "faces = [\"x+\", \"z-\"]",
            "point = [0.0, nan, 0.0]",
            &["`constraint[1].point`", "finite"],
        ),
        (
            "link = \"panda_hand\"",
            "link = \"panda_foot\"",
            &["`constraint[2].link`", "panda_foot"],
        ),
        (
            "link = \"panda_hand\"",
            "point = [inf, 0.0, 0.0]",
            &["`constraint[2].point`"],
        ),
        (
            "radius = 0.05",
            "radius = 0.0",
            &["`constraint[2].radius`", "> 0"],
        ),
        (
            "obstacle_centre = [0.3, 0.3, 0.5]",
            "obstacle_centre = [0.3, nan, 0.5]",
            &["`constraint[2].obstacle_centre`"],
        ),
        (
            "obstacle_radius = 0.05",
            "obstacle_radius = -0.05",
            &["`constraint[2].obstacle_radius`", ">= 0"],
        ),
        (
            "links = [\"panda_link4\", \"panda_hand\"]",
            "links = []",
            &["`constraint[3].links`", "empty"],
        ),
        (
            "links = [\"panda_link4\", \"panda_hand\"]",
            "links = [\"panda_link4\", \"panda_fist\"]",
            &["`constraint[3].links[1]`", "panda_fist"],
        ),
        (
            "radius = 0.08",
            "radius = -0.08",
            &["`constraint[3].radius`"],
        ),
        (
            "obstacles = [[0.8, 0.5, 0.5, 0.05]]",
            "obstacles = []",
            &["`constraint[3].obstacles`", "empty"],
        ),
        (
            "obstacles = [[0.8, 0.5, 0.5, 0.05]]",
            "obstacles = [[0.8, 0.5, 0.5, -0.05]]",
            &["`constraint[3].obstacles[0]`", "4th entry"],
        ),
        (
            "obstacles = [[0.8, 0.5, 0.5, 0.05]]",
            "obstacles = [[0.8, nan, 0.5, 0.05]]",
            &["`constraint[3].obstacles[0]`", "finite"],
        ),
        (
            "margin = 0.01",
            "margin = -0.01",
            &["`constraint[4].margin`", ">= 0"],
        ),
        (
            "margin = 0.01",
            "margin = 2.0",
            &["`constraint[4].margin`", "no room"],
        ),
        (
            "fraction = 0.5",
            "fraction = 1.5",
            &["`constraint[5].fraction`", "(0, 1]"],
        ),
        (
            "fraction = 0.5",
            "fraction = 0.0",
            &["`constraint[5].fraction`"],
        ),
        (
            "\naxis = [0.0, 0.0, 1.0]",
            "\naxis = [0.0, 0.0, 0.0]",
            &["`constraint[6].axis`", "not be zero"],
        ),
        (
            "direction = [0.0, 0.0, -1.0]\nangle",
            "direction = [nan, 0.0, -1.0]\nangle",
            &["`constraint[6].direction`", "finite"],
        ),
        (
            "angle = 0.3",
            "angle = 3.5",
            &["`constraint[6].angle`", "(0, pi)"],
        ),
        (
            "angle = 0.3",
            "angle = 0.3\nlink = \"nowhere\"",
            &["`constraint[6].link`", "nowhere"],
        ),
        (
            "urdf = \"../robots/panda/panda.urdf\"",
            "urdf = \"../robots/panda/panda.urdf\"\nmjcf = \"../robots/panda/panda.xml\"",
            &["`plant.mjcf`", "exactly one", "panda.xml"],
        ),
        (
            "urdf = \"../robots/panda/panda.urdf\"",
            "",
            &["`plant.urdf`", "mjcf = "],
        ),
        (
            "urdf = \"../robots/panda/panda.urdf\"",
            "mjcf = \"nowhere.xml\"",
            &["`plant.mjcf`", "nowhere.xml"],
        ),
        (
            "urdf = \"../robots/panda/panda.urdf\"",
            "mjcf = \"../robots/panda/panda.urdf\"",
            &["`plant.mjcf`", "panda.urdf"],
        ),
        (
            "urdf = \"../robots/panda/panda.urdf\"",
            "mjcf = 3",
            &["mjcf"],
        ),
        (
            "damping = [0.1, 0.1, 0.1, 0.1, 0.05, 0.05, 0.05]",
            "lock = { panda_joint9 = 0.0 }",
            &[
                "`plant.lock.panda_joint9`",
                "no moving joint",
                "panda_joint7",
            ],
        ),
        (
            "damping = [0.1, 0.1, 0.1, 0.1, 0.05, 0.05, 0.05]",
            "lock = { panda_joint4 = 1.0 }",
            &["`plant.lock.panda_joint4`", "1.0", "outside its limits"],
        ),
        (
            "damping = [0.1, 0.1, 0.1, 0.1, 0.05, 0.05, 0.05]",
            "lock = { panda_joint4 = nan }",
            &["`plant.lock.panda_joint4`", "NaN"],
        ),
        (
            "damping = [0.1, 0.1, 0.1, 0.1, 0.05, 0.05, 0.05]",
            "lock = { panda_joint4 = \"bent\" }",
            &["lock", "f64"],
        ),
        (
            "damping = [0.1, 0.1, 0.1, 0.1, 0.05, 0.05, 0.05]",
            "lock = { panda_joint1 = 0.0, panda_joint2 = 0.0, panda_joint3 = 0.0, \
             panda_joint4 = -2.0, panda_joint5 = 0.0, panda_joint6 = 1.9, panda_joint7 = 0.0 }",
            &["`plant.lock`", "every one is locked"],
        ),
        (
            // One joint locked: the configuration and damping have one entry per
            // remaining joint.
            "damping = [0.1, 0.1, 0.1, 0.1, 0.05, 0.05, 0.05]",
            "lock = { panda_joint7 = 0.785 }",
            &["`plant.configuration`", "6 entries"],
        ),
        (
            "damping = [0.1, 0.1, 0.1, 0.1, 0.05, 0.05, 0.05]",
            "accept_nonphysical_inertia = \"yes\"",
            &["accept_nonphysical_inertia", "bool"],
        ),
    ];
    for (from, to, parts) in cases {
        assert!(ROBOT.contains(from), "{from}");
        let e = robot_error(&ROBOT.replacen(from, to, 1));
        assert_mentions(&e, parts);
        assert_mentions(&e, &["broken.toml"]);
    }
}

#[test]
fn an_mjcf_file_and_a_locked_joint_build_with_the_files_armature_and_damping() {
    let rows = |scenario: &Scenario| {
        scenario
            .constraint_model(&scenario.variants()[0])
            .unwrap()
            .relative_degrees()
            .len()
    };
    // The MJCF Panda without a damping of its own: the file's armature 0.1 and
    // damping 1 in the filter's model. MJCF has no velocity limits: the kind is
    // refused, named.
    let text = ROBOT
        .replacen(
            "urdf = \"../robots/panda/panda.urdf\"",
            "mjcf = \"../robots/panda/panda.xml\"",
            1,
        )
        .replacen("damping = [0.1, 0.1, 0.1, 0.1, 0.05, 0.05, 0.05]\n", "", 1);
    assert_mentions(
        &robot_error(&text),
        &["`constraint[5].kind`", "no joint a velocity limit"],
    );
    let velocity = "[[constraint]]\nkind = \"joint_velocity_limits\"\nfraction = 0.5\n\n";
    assert!(text.contains(velocity));
    let text = text.replacen(velocity, "", 1);
    let scenario =
        Scenario::from_toml(&text, format!("{DIR}/arm.toml")).unwrap_or_else(|e| panic!("{e}"));
    let robot = scenario.file().plant.robot().unwrap();
    let model = robot.model().unwrap();
    assert!(model.joints().iter().all(|j| j.armature == 0.1));
    assert_eq!(robot.dynamics().unwrap().damping(), [1.0; 7]);
    // 1 + 2 faces + 1 + 2 + 14 + 1.
    assert_eq!(rows(&scenario), 21);
    assert!(
        scenario.warnings().iter().all(|w| !w.contains("plant.")),
        "{:?}",
        scenario.warnings()
    );
    scenario.dry_run().unwrap();
    // The URDF Panda with the scenario's damping, which replaces the file's 1.
    let scenario = Scenario::from_toml(ROBOT, format!("{DIR}/arm.toml")).unwrap();
    let robot = scenario.file().plant.robot().unwrap();
    assert_eq!(
        robot.dynamics().unwrap().damping(),
        [0.1, 0.1, 0.1, 0.1, 0.05, 0.05, 0.05]
    );
    assert!(robot
        .model()
        .unwrap()
        .joints()
        .iter()
        .all(|j| j.damping == 1.0));
    // Joint 7 held: six joints, two joint-limit and two velocity-limit rows fewer.
    let text = ROBOT.replacen(
        "configuration = [0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785]\n\
         damping = [0.1, 0.1, 0.1, 0.1, 0.05, 0.05, 0.05]",
        "configuration = [0.0, -0.3, 0.0, -2.2, 0.0, 1.9]\nlock = { panda_joint7 = 0.785 }",
        1,
    );
    assert!(text.contains("lock = "));
    let scenario =
        Scenario::from_toml(&text, format!("{DIR}/arm.toml")).unwrap_or_else(|e| panic!("{e}"));
    let model = scenario.file().plant.robot().unwrap().model().unwrap();
    assert_eq!(model.dof(), 6);
    assert!(model.joints().iter().all(|j| j.name != "panda_joint7"));
    assert_eq!(rows(&scenario), 31);
    scenario.dry_run().unwrap();
}

#[test]
fn a_nonphysical_inertia_is_refused_unless_accepted_and_then_warned_of() {
    let dir = std::env::temp_dir().join(format!("invariance-sim-panda-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = shipped("../robots/panda/panda.urdf");
    let good = r#"<inertia ixx="0.00315" ixy="8.2904e-7""#;
    assert_eq!(urdf.matches(good).count(), 1);
    let bad = urdf.replacen(good, r#"<inertia ixx="-0.00315" ixy="8.2904e-7""#, 1);
    std::fs::write(dir.join("negative.urdf"), bad).unwrap();
    let text = ROBOT.replacen(
        "urdf = \"../robots/panda/panda.urdf\"",
        "urdf = \"negative.urdf\"",
        1,
    );
    let scenario_path = dir.join("negative.toml");
    let e = match Scenario::from_toml(&text, &scenario_path) {
        Ok(_) => panic!("accepted a negative principal moment"),
        Err(e) => e.to_string(),
    };
    assert_mentions(
        &e,
        &[
            "`plant.urdf`",
            "negative.urdf",
            "accept_nonphysical_inertia",
        ],
    );
    let text = text.replacen(
        "urdf = \"negative.urdf\"",
        "urdf = \"negative.urdf\"\naccept_nonphysical_inertia = true",
        1,
    );
    let scenario = Scenario::from_toml(&text, &scenario_path).unwrap_or_else(|e| panic!("{e}"));
    // The loader's warning first, then the variant's (the effort box's braking).
    let warnings = scenario.warnings();
    assert_eq!(warnings.len(), 2, "{warnings:?}");
    assert!(warnings[1].starts_with("variant `base`"), "{warnings:?}");
    assert_mentions(
        &warnings[0],
        &[
            "plant.urdf",
            "negative.urdf",
            "panda_link0",
            "positive semidefinite",
            "kept as written",
        ],
    );
    // `false` is the default: refused again.
    let text = text.replacen(
        "accept_nonphysical_inertia = true",
        "accept_nonphysical_inertia = false",
        1,
    );
    assert!(Scenario::from_toml(&text, &scenario_path).is_err());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn kinds_that_do_not_fit_the_plant_are_refused() {
    // A Cartesian position ball on a robot.
    let text = ROBOT.replacen(
        "kind = \"plane\"\nnormal = [1.0, 0.0, 0.0]\noffset = -0.6",
        "kind = \"ball\"\ncentre = [0.5, 0.0, 0.4]\nradius = 0.3",
        1,
    );
    assert_mentions(
        &robot_error(&text),
        &["`constraint[0].kind`", "keep_out_sphere"],
    );
    // Another nominal kind on a robot.
    let text = ROBOT.replacen(
        "kind = \"cartesian_impedance\"\nstiffness = [800.0, 800.0, 800.0]\ndamping = [60.0, 60.0, 60.0]\nrotational_stiffness = 20.0\ntool_axis = [0.0, 0.0, 1.0]\naxis_direction = [0.0, 0.0, -1.0]",
        "kind = \"pd\"\nproportional = [1.0, 1.0, 1.0]\nderivative = [1.0, 1.0, 1.0]",
        1,
    );
    assert_mentions(
        &robot_error(&text),
        &["`nominal.kind`", "cartesian_impedance"],
    );
    // Robot kinds and the Cartesian impedance on a Cartesian plant.
    let cartesian = r#"
name = "wall"
sampling_interval = 0.001
end_time = 0.01
gamma = -18.0
[plant]
kind = "cartesian_robot"
mass = [15.0, 15.0, 15.0]
[nominal]
kind = "impedance"
stiffness = [600.0, 600.0, 600.0]
damping = [80.0, 80.0, 80.0]
[reference]
kind = "constant"
position = [0.8, 0.3, 0.0]
[[constraint]]
kind = "joint_limits"
[[variant]]
name = "base"
[[law]]
kind = "novel"
"#;
    let e = match Scenario::from_toml(cartesian, "broken.toml") {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    };
    assert_mentions(&e, &["`constraint[0].kind`", "\"robot\""]);
    let text = cartesian
        .replacen(
            "kind = \"joint_limits\"",
            "kind = \"plane\"\nnormal = [1.0, 0.0, 0.0]\noffset = -0.7",
            1,
        )
        .replacen("kind = \"impedance\"", "kind = \"cartesian_impedance\"", 1);
    let e = match Scenario::from_toml(&text, "broken.toml") {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    };
    assert_mentions(&e, &["`nominal.kind`", "\"robot\""]);
}
