//! The shipped Panda against Pinocchio 4.1 (`reference/panda_pinocchio.json`, written by
//! `reference/pinocchio_reference.py`): frame poses, the tool point's Jacobian and
//! `J' q'` (Pinocchio's LOCAL_WORLD_ALIGNED, `[linear; angular]` in base axes), `M`,
//! `g`, `c + g`, RNEA and forward dynamics at five fixed states.
//!
//! Relative error of a quantity (a matrix or vector as a whole):
//! `max |ours − ref| / max |ref|` over its entries; when the reference is zero to
//! `1e-9` (for instance `J' q'` at `q' = 0`) the absolute error `max |ours − ref|` is used.
//! The bound is `1e-9` for every quantity.

mod common;

use invariance_robot::Workspace;
use nalgebra::{DMatrix, Matrix6xX, Vector3};
use serde_json::Value;

const TOLERANCE: f64 = 1e-9;

fn numbers(v: &Value) -> Vec<f64> {
    match v {
        Value::Array(items) => items.iter().flat_map(numbers).collect(),
        Value::Number(x) => vec![x.as_f64().unwrap()],
        other => panic!("not a number: {other}"),
    }
}

fn relative_error(ours: &[f64], reference: &[f64]) -> f64 {
    assert_eq!(ours.len(), reference.len());
    let scale = reference.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let diff = ours
        .iter()
        .zip(reference)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    if scale > 1e-9 {
        diff / scale
    } else {
        diff
    }
}

#[test]
fn panda_agrees_with_pinocchio() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("reference/panda_pinocchio.json");
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let model = common::panda();
    let n = model.dof();
    let names: Vec<&str> = doc["joint_names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    let ours: Vec<&str> = model.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ours);
    assert_eq!(numbers(&doc["gravity"]), model.gravity().as_slice());
    let tool = model.frame_id(doc["tool_frame"].as_str().unwrap()).unwrap();
    assert_eq!(tool, model.default_tool());

    let mut ws = Workspace::new(&model);
    let mut worst: f64 = 0.0;
    let mut check = |what: &str, state: usize, ours: &[f64], reference: &[f64]| {
        let e = relative_error(ours, reference);
        assert!(e < TOLERANCE, "state {state}, {what}: relative error {e:e}");
        worst = worst.max(e);
    };
    for (s, state) in doc["states"].as_array().unwrap().iter().enumerate() {
        let q = numbers(&state["q"]);
        let qd = numbers(&state["qd"]);
        let qdd = numbers(&state["qdd"]);
        let tau = numbers(&state["tau"]);
        ws.update(&model, &q, &qd).unwrap();
        for (name, pose) in state["frame_poses"].as_object().unwrap() {
            let frame = model.frame_id(name).unwrap();
            let p = ws.frame_pose(&model, frame).unwrap();
            let rot_row_major: Vec<f64> = (0..3)
                .flat_map(|r| (0..3).map(move |c| (r, c)))
                .map(|(r, c)| p.rot[(r, c)])
                .collect();
            check(
                &format!("{name} rotation"),
                s,
                &rot_row_major,
                &numbers(&pose["rotation"]),
            );
            check(
                &format!("{name} translation"),
                s,
                p.pos.as_slice(),
                &numbers(&pose["translation"]),
            );
        }
        let mut j = Matrix6xX::zeros(n);
        ws.point_jacobian(&model, tool, &Vector3::zeros(), &mut j)
            .unwrap();
        let j_rows: Vec<f64> = (0..6)
            .flat_map(|r| (0..n).map(move |c| (r, c)))
            .map(|(r, c)| j[(r, c)])
            .collect();
        check(
            "tool Jacobian",
            s,
            &j_rows,
            &numbers(&state["tool_jacobian"]),
        );
        let a = ws.point_jdot_qdot(&model, tool, &Vector3::zeros()).unwrap();
        check(
            "tool J' q'",
            s,
            a.as_slice(),
            &numbers(&state["tool_jdot_qdot"]),
        );
        let m: &DMatrix<f64> = ws.mass_matrix().unwrap();
        // M is symmetric, so row- and column-major agree.
        check("M", s, m.as_slice(), &numbers(&state["mass_matrix"]));
        check(
            "c + g",
            s,
            ws.bias().unwrap().as_slice(),
            &numbers(&state["bias"]),
        );
        let mut out = vec![0.0; n];
        ws.gravity_torques(&model, &mut out).unwrap();
        check("g", s, &out, &numbers(&state["gravity_torques"]));
        ws.inverse_dynamics(&model, &qdd, &mut out).unwrap();
        check("RNEA tau", s, &out, &numbers(&state["rnea_tau"]));
        ws.forward_dynamics(&tau, &mut out).unwrap();
        check("forward dynamics", s, &out, &numbers(&state["aba_qdd"]));
    }
    println!("max relative error against Pinocchio: {worst:e}");
}
