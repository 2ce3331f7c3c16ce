//! `invctl robot` end to end: the shipped Panda as tables and as JSON (checked against
//! the library), and a one-line error with a non-zero exit for every kind of bad input.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn invctl(args: &[&str]) -> Output {
    // Without the backtrace variables a user's shell has by default, an error is one line.
    Command::new(env!("CARGO_BIN_EXE_invctl"))
        .args(args)
        .env_remove("RUST_BACKTRACE")
        .env_remove("RUST_LIB_BACKTRACE")
        .output()
        .unwrap()
}

fn panda() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../robots/panda/panda-placeholder-inertia.urdf")
        .display()
        .to_string()
}

fn scratch_file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("invctl-robot-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn fails_with_one_line(output: &Output, needle: &str) {
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(stderr.contains(needle), "{needle:?} not in {stderr}");
}

#[test]
fn panda_tables_show_the_chain_and_the_dynamics() {
    let out = invctl(&["robot", &panda()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("robot panda: 7 moving joints"));
    for needle in [
        "panda_joint1",
        "panda_joint7",
        "revolute",
        "panda_grasptarget",
        "mass matrix M(q)",
        "c + g",
        "Jacobian of the tool point (origin of panda_grasptarget)",
    ] {
        assert!(text.contains(needle), "{needle} missing:\n{text}");
    }
}

#[test]
fn panda_json_agrees_with_the_library() {
    let q = "0.1,-0.7,0.2,-2.0,0.3,1.5,0.6";
    let out = invctl(&[
        "robot",
        &panda(),
        "--q",
        q,
        "--qd",
        "0.5,0,0,0,0,0,-1",
        "--tool",
        "panda_hand",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["dof"], 7);
    assert_eq!(doc["tool"], "panda_hand");
    assert_eq!(doc["joints"][3]["upper"], 0.0);
    let total = doc["total_mass"].as_f64().unwrap();
    // Link masses of the shipped file: 2.9 + 2.7 + 2.73 + 2.04 + 2.08 + 3 + 1.3 + 0.2 + 0.81 + 0.1 + 0.1.
    assert!((total - 17.96).abs() < 1e-12, "{total}");
    let m = &doc["mass_matrix"];
    assert_eq!(m.as_array().unwrap().len(), 7);
    for i in 0..7 {
        for j in 0..7 {
            assert_eq!(m[i][j], m[j][i]);
        }
    }
    // The hand sits 0.107 m along link 7's z axis: the flange and the hand share an origin.
    let poses = doc["frame_poses"].as_array().unwrap();
    let pos = |name: &str| poses.iter().find(|p| p["link"] == name).unwrap()["position"].clone();
    assert_eq!(pos("panda_link8"), pos("panda_hand"));
    assert_eq!(doc["tool_jacobian"].as_array().unwrap().len(), 6);
    let qs: Vec<f64> = doc["q"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(qs, vec![0.1, -0.7, 0.2, -2.0, 0.3, 1.5, 0.6]);
    // c + g differs from g at non-zero velocity.
    assert_ne!(doc["bias"], doc["gravity_torques"]);
    // The printed M is the library's, to the digits JSON carries.
    let model = invariance_robot::Model::from_urdf_file(panda()).unwrap();
    let mut ws = invariance_robot::Workspace::new(&model);
    ws.update(&model, &qs, &[0.5, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0])
        .unwrap();
    let lib = ws.mass_matrix().unwrap();
    for i in 0..7 {
        for j in 0..7 {
            assert_eq!(m[i][j].as_f64().unwrap(), lib[(i, j)]);
        }
    }
}

#[test]
fn bad_input_gives_a_one_line_error() {
    let panda = panda();
    fails_with_one_line(
        &invctl(&["robot", &panda, "--q", "0,0,0"]),
        "7 moving joints, got 3",
    );
    fails_with_one_line(
        &invctl(&["robot", &panda, "--q", "0,0,0,NaN,0,0,0"]),
        "not a finite number",
    );
    fails_with_one_line(
        &invctl(&["robot", &panda, "--qd", "0,0,x,0,0,0,0"]),
        "not a finite number",
    );
    fails_with_one_line(
        &invctl(&["robot", &panda, "--tool", "no_such_link"]),
        "no_such_link",
    );
    fails_with_one_line(&invctl(&["robot", "/no/such/robot.urdf"]), "cannot read");
    let looped = scratch_file(
        "loop.urdf",
        r#"<robot name="loop">
          <link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
          <link name="b"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
          <joint name="ab" type="continuous"><parent link="a"/><child link="b"/></joint>
          <joint name="ba" type="continuous"><parent link="b"/><child link="a"/></joint>
        </robot>"#,
    );
    fails_with_one_line(
        &invctl(&["robot", looped.to_str().unwrap()]),
        "kinematic loop",
    );
    let garbage = scratch_file("garbage.urdf", "this is not xml");
    fails_with_one_line(
        &invctl(&["robot", garbage.to_str().unwrap()]),
        "cannot parse",
    );
}

/// A hand of two fingers on one prismatic joint each, on a revolute wrist: a tree.
const GRIPPER: &str = r#"<robot name="gripper">
  <link name="base"/>
  <link name="palm"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="left"><inertial><origin xyz="0 0 0.05"/><mass value="0.1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <link name="right"><inertial><origin xyz="0 0 0.05"/><mass value="0.1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <joint name="wrist" type="revolute"><parent link="base"/><child link="palm"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="5" velocity="1"/></joint>
  <joint name="left_finger" type="prismatic"><parent link="palm"/><child link="left"/><origin xyz="0 0.02 0.1"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="20" velocity="0.2"/></joint>
  <joint name="right_finger" type="prismatic"><parent link="palm"/><child link="right"/><origin xyz="0 -0.02 0.1"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.04" effort="20" velocity="0.2"/></joint>
</robot>"#;

#[test]
fn a_tree_shows_where_it_branches_and_locked_joints_drop_out() {
    let file = scratch_file("gripper.urdf", GRIPPER);
    let out = invctl(&["robot", file.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("robot gripper: 3 moving joints"), "{text}");
    // right_finger hangs from the wrist's body, not from left_finger's.
    assert!(text.contains("palm -> right [wrist]"), "{text}");
    let out = invctl(&[
        "robot",
        file.to_str().unwrap(),
        "--lock",
        "left_finger=0.01",
        "--lock",
        "right_finger=0.03",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["dof"], 1);
    assert_eq!(doc["locked"][1]["name"], "right_finger");
    assert_eq!(doc["locked"][1]["position"], 0.03);
    // The wrist's inertia is the palm's plus the two fingers at their held openings.
    let m = doc["mass_matrix"][0][0].as_f64().unwrap();
    let expected =
        0.01 + 2.0 * 0.001 + 0.1 * (0.02f64 + 0.01).powi(2) + 0.1 * (0.02f64 + 0.03).powi(2);
    assert!((m - expected).abs() < 1e-15, "{m} vs {expected}");
    fails_with_one_line(
        &invctl(&["robot", file.to_str().unwrap(), "--lock", "left_finger=0.5"]),
        "outside its limits",
    );
    fails_with_one_line(
        &invctl(&["robot", file.to_str().unwrap(), "--lock", "left_finger"]),
        "is not NAME=VALUE",
    );
    fails_with_one_line(
        &invctl(&["robot", file.to_str().unwrap(), "--lock", "thumb=0"]),
        "no moving joint of that name",
    );
}

#[test]
fn an_mjcf_file_loads_and_nonphysical_inertia_warns_only_when_accepted() {
    let mjcf =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../invariance-robot/tests/mjcf/tree.xml");
    let out = invctl(&["robot", mjcf.to_str().unwrap(), "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["dof"], 9);
    assert_eq!(doc["tool"], "right_tool");
    assert_eq!(doc["joints"][0]["armature"], 0.02);
    let bad = scratch_file(
        "negative.urdf",
        &GRIPPER.replace(
            r#"ixx="0.01" ixy="0" ixz="0" iyy="0.01""#,
            r#"ixx="-0.0001" ixy="0" ixz="0" iyy="0.01""#,
        ),
    );
    fails_with_one_line(
        &invctl(&["robot", bad.to_str().unwrap()]),
        "accept_nonphysical_inertia",
    );
    let out = invctl(&[
        "robot",
        bad.to_str().unwrap(),
        "--accept-nonphysical-inertia",
    ]);
    assert!(out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("warning: link \"palm\" (line 3)"),
        "{stderr}"
    );
    let floating = scratch_file(
        "free.xml",
        r#"<mujoco><worldbody><body name="b"><freejoint/><geom size="0.1"/></body></worldbody></mujoco>"#,
    );
    fails_with_one_line(
        &invctl(&["robot", floating.to_str().unwrap()]),
        "floating base",
    );
}
