//! The UR5e (`robots/ur5e/ur5e.urdf`) as a plant of `scenarios/ur5e-workspace.toml`:
//! the whole 10 s circle inside the URDF effort box, with the outcomes measured on it
//! (`docs/results.md`, "A second arm: the UR5e"). The nominal controller crosses both
//! workspace planes and the keep-out sphere; the smooth law keeps every constraint to
//! the drift remainder of SPEC 12 without saturating, and exactly with a margin; the
//! novel law keeps the planes, the sphere and the joint positions to the drift
//! remainder but, outside its invariant set on some samples (case 1), not the wrist's
//! velocity limits.

use invariance_sim::Scenario;

mod common;
use common::{shipped, shortened, shortened_text};

const FILE: &str = "ur5e-workspace.toml";

/// The whole shipped file (10 s) with only `laws`.
fn scenario(laws: &[&str]) -> Scenario {
    shortened(FILE, "10.0", laws)
}

fn worst(values: &[f64]) -> f64 {
    values.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b))
}

#[test]
fn the_smooth_law_keeps_the_ur5e_to_the_drift_and_exactly_with_a_margin_the_novel_law_not_its_wrist_velocities(
) {
    let scenario = scenario(&["unfiltered", "novel", "smooth"]);
    let variant = &scenario.variants()[0];
    // The URDF effort box is the input box: 150 N m on the shoulder and elbow,
    // 28 N m on the wrist.
    let limits = variant.input_limits.as_ref().expect("the URDF efforts");
    assert_eq!(limits.upper(), [150.0, 150.0, 150.0, 28.0, 28.0, 28.0]);
    // 2 planes + 1 sphere + 12 position + 12 velocity rows.
    assert_eq!(scenario.row_kinds(variant).unwrap().len(), 27);
    let run = |k: usize| {
        let trace = scenario
            .run(variant, &scenario.laws()[k], &mut |_| {})
            .unwrap();
        let arm = scenario.arm_metrics(variant, &trace).unwrap().unwrap();
        (trace, arm.max_violation_by_kind)
    };

    // The nominal tool crosses both planes and enters the sphere by about 3 cm.
    let (nominal, kinds) = run(0);
    assert!(kinds["plane"] > 0.02, "{kinds:?}");
    assert!(kinds["keep_out_sphere"] > 0.02, "{kinds:?}");
    assert_eq!(nominal.metrics().saturated_steps, 0);

    // Smooth: never the box; 1.4e-8 measured between the samples (the arm's a and
    // b drift inside an interval, SPEC 12).
    let (smooth, _) = run(2);
    let m = smooth.metrics();
    assert_eq!(m.saturated_steps, 0);
    assert!(m.corrective_steps > 0);
    assert!(m.max_violation < 1e-7, "{}", m.max_violation);
    assert!(worst(&smooth.constraint_values) < 1e-7);
    assert!(m.outside_invariant_set_steps.iter().all(|&n| n == 0));

    // Novel: the planes, the sphere and the joint positions to the drift (2.5e-8
    // measured); the wrist's velocity limits by 8.3e-5 rad/s, after samples on
    // which it reports that it is outside the invariant set.
    let (novel, kinds) = run(1);
    for kind in ["plane", "keep_out_sphere", "joint_limits"] {
        assert!(kinds[kind] < 1e-7, "{kind}: {kinds:?}");
    }
    assert!(kinds["joint_velocity_limits"] > 1e-6, "{kinds:?}");
    assert!(kinds["joint_velocity_limits"] < 1e-3, "{kinds:?}");
    assert!(
        novel
            .metrics()
            .outside_invariant_set_steps
            .iter()
            .sum::<usize>()
            > 0
    );

    // A margin of 1e-7 on every constraint: the smooth law exactly.
    let text = shipped(FILE).replacen("\ngamma = ", "\nconstraint_margin = 1e-7\ngamma = ", 1);
    assert!(text.contains("constraint_margin = 1e-7"));
    let tightened = shortened_text(FILE, text, "10.0", &["smooth"]);
    let exact = tightened
        .run(&tightened.variants()[0], &tightened.laws()[0], &mut |_| {})
        .unwrap();
    let m = exact.metrics();
    assert!(m.max_violation <= 0.0, "{}", m.max_violation);
    assert_eq!(m.saturated_steps, 0);
}
