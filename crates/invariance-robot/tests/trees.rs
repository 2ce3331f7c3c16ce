//! Kinematic trees and locked joints: a torso with two arms (one with a prismatic
//! finger), checked against references that do not share the tree code: the two arms
//! loaded as separate serial chains (a tree on a fixed base is block diagonal), the
//! kinetic energy `½ q'ᵀ M q'` summed body by body, finite differences of the poses,
//! and for locked joints the full model with those joints held and a closed form.

mod common;

use invariance_robot::{LoadOptions, Model, RobotError, Workspace};
use nalgebra::{DMatrix, DVector, Matrix6xX, Vector3};

fn inertial(mass: f64, com: [f64; 3], i: [f64; 3]) -> String {
    format!(
        r#"<inertial><origin xyz="{} {} {}" rpy="0.1 0.2 0.3"/><mass value="{mass}"/><inertia ixx="{}" ixy="0.001" ixz="-0.002" iyy="{}" iyz="0.0015" izz="{}"/></inertial>"#,
        com[0], com[1], com[2], i[0], i[1], i[2]
    )
}

fn link(name: &str, mass: f64) -> String {
    format!(
        r#"<link name="{name}">{}</link>"#,
        inertial(mass, [0.05, -0.02, 0.1], [0.03, 0.04, 0.05])
    )
}

fn joint(name: &str, kind: &str, parent: &str, child: &str, xyz: &str, axis: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/><origin xyz="{xyz}" rpy="0.3 -0.2 0.5"/><axis xyz="{axis}"/><limit lower="-2" upper="2" effort="5" velocity="2"/></joint>"#
    )
}

/// One arm `prefix` hanging from `parent`: two revolute joints and a prismatic finger.
fn arm(prefix: &str, parent: &str, side: f64) -> String {
    [
        link(&format!("{prefix}1"), 1.5),
        link(&format!("{prefix}2"), 1.0),
        link(&format!("{prefix}finger"), 0.2),
        joint(
            &format!("{prefix}_j1"),
            "revolute",
            parent,
            &format!("{prefix}1"),
            &format!("0 {side} 0.4"),
            "0 1 0",
        ),
        joint(
            &format!("{prefix}_j2"),
            "revolute",
            &format!("{prefix}1"),
            &format!("{prefix}2"),
            "0.3 0 0",
            "0 0.6 0.8",
        ),
        joint(
            &format!("{prefix}_f"),
            "prismatic",
            &format!("{prefix}2"),
            &format!("{prefix}finger"),
            "0.2 0 0",
            "1 0 0",
        ),
    ]
    .concat()
}

/// Two arms on a base (`torso = false`) or on a torso turning about z.
fn two_arms(torso: bool) -> String {
    let carrier = if torso { "torso" } else { "base" };
    let mut body = link("base", 5.0);
    if torso {
        body += &link("torso", 3.0);
        body += &joint("torso_j", "revolute", "base", "torso", "0 0 0.5", "0 0 1");
    }
    body += &arm("left", carrier, 0.2);
    body += &arm("right", carrier, -0.2);
    format!(r#"<robot name="two_arms">{body}</robot>"#)
}

fn one_arm(prefix: &str, side: f64) -> Model {
    let text = format!(
        r#"<robot name="one">{}{}</robot>"#,
        link("base", 5.0),
        arm(prefix, "base", side)
    );
    Model::from_urdf_str(&text).unwrap()
}

fn state(model: &Model, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = common::Rng::new(seed);
    (rng.vector(model.dof(), 1.5), rng.vector(model.dof(), 1.5))
}

fn dynamics(model: &Model, q: &[f64], qd: &[f64]) -> (DMatrix<f64>, DVector<f64>) {
    let mut ws = Workspace::new(model);
    ws.update(model, q, qd).unwrap();
    (
        ws.mass_matrix().unwrap().clone(),
        ws.bias().unwrap().clone(),
    )
}

fn max_abs(m: impl IntoIterator<Item = f64>) -> f64 {
    m.into_iter().fold(0.0, |a, b| a.max(b.abs()))
}

#[test]
fn two_arms_on_a_fixed_base_are_the_two_serial_arms() {
    let tree = Model::from_urdf_str(&two_arms(false)).unwrap();
    let names: Vec<&str> = tree.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(
        names,
        ["left_j1", "left_j2", "left_f", "right_j1", "right_j2", "right_f"]
    );
    let parents: Vec<usize> = tree.joints().iter().map(|j| j.parent_body).collect();
    assert_eq!(parents, [0, 1, 2, 0, 4, 5]);
    let (left, right) = (one_arm("left", 0.2), one_arm("right", -0.2));
    for seed in 0..5 {
        let (q, qd) = state(&tree, seed);
        let (m, b) = dynamics(&tree, &q, &qd);
        let (ml, bl) = dynamics(&left, &q[..3], &qd[..3]);
        let (mr, br) = dynamics(&right, &q[3..], &qd[3..]);
        let mut expected = DMatrix::zeros(6, 6);
        expected.view_mut((0, 0), (3, 3)).copy_from(&ml);
        expected.view_mut((3, 3), (3, 3)).copy_from(&mr);
        let scale = max_abs(expected.iter().copied());
        assert!(
            max_abs((&m - &expected).iter().copied()) <= 1e-13 * scale,
            "M\n{m}\n{expected}"
        );
        let expected_b: Vec<f64> = bl.iter().chain(br.iter()).copied().collect();
        let scale = max_abs(expected_b.iter().copied());
        assert!(max_abs(b.iter().zip(&expected_b).map(|(a, e)| a - e)) <= 1e-13 * scale);
        // Frames of one branch do not depend on the other branch's joints.
        let mut ws = Workspace::new(&tree);
        ws.update_kinematics(&tree, &q, &qd).unwrap();
        let mut wl = Workspace::new(&left);
        wl.update_kinematics(&left, &q[..3], &qd[..3]).unwrap();
        let tip = ws
            .frame_pose(&tree, tree.frame_id("leftfinger").unwrap())
            .unwrap();
        let tip_left = wl
            .frame_pose(&left, left.frame_id("leftfinger").unwrap())
            .unwrap();
        assert!((tip.pos - tip_left.pos).norm() <= 1e-14);
    }
}

#[test]
fn the_tree_mass_matrix_is_twice_the_kinetic_energy_of_the_bodies() {
    // ½ q'ᵀ M q' against Σ ½ vᵢ · Iᵢ vᵢ with each body's velocity from the Jacobian of
    // its frame (a different path through the code than CRBA).
    let tree = Model::from_urdf_str(&two_arms(true)).unwrap();
    assert_eq!(tree.dof(), 7);
    for seed in 10..15 {
        let (q, qd) = state(&tree, seed);
        let (m, _) = dynamics(&tree, &q, &qd);
        let mut ws = Workspace::new(&tree);
        ws.update_kinematics(&tree, &q, &qd).unwrap();
        let v = DVector::from_column_slice(&qd);
        let quadratic = 0.5 * (v.transpose() * &m * &v)[(0, 0)];
        let energy = ws.kinetic_energy(&tree).unwrap();
        assert!(
            (quadratic - energy).abs() <= 1e-12 * energy,
            "{quadratic} vs {energy}"
        );
        // M q'' + c + g is what RNEA returns.
        let qdd: Vec<f64> = common::Rng::new(seed).vector(7, 2.0);
        let mut tau = vec![0.0; 7];
        ws.update(&tree, &q, &qd).unwrap();
        ws.inverse_dynamics(&tree, &qdd, &mut tau).unwrap();
        let expected = &m * DVector::from_column_slice(&qdd) + ws.bias().unwrap();
        assert!(
            max_abs(expected.iter().zip(&tau).map(|(a, b)| a - b))
                <= 1e-12 * max_abs(tau.iter().copied())
        );
        // Joints on the other branch do not couple: M[left, right] = 0 exactly.
        for i in 1..4 {
            for j in 4..7 {
                assert_eq!(m[(i, j)], 0.0);
            }
        }
    }
}

#[test]
fn tree_jacobians_match_finite_differences_of_every_frame() {
    let tree = Model::from_urdf_str(&two_arms(true)).unwrap();
    let (q, qd) = state(&tree, 21);
    let point = Vector3::new(0.01, -0.03, 0.02);
    let mut ws = Workspace::new(&tree);
    ws.update_kinematics(&tree, &q, &qd).unwrap();
    for (i, frame) in tree.frames().iter().enumerate() {
        let id = tree.frame_id(&frame.name).unwrap();
        assert_eq!(id.index(), i);
        let mut j = Matrix6xX::zeros(tree.dof());
        ws.point_jacobian(&tree, id, &point, &mut j).unwrap();
        let fd = common::jacobian_by_differences(&tree, &q, id, &point, 1e-6);
        assert!(
            max_abs((&j - &fd).iter().copied()) < 1e-8,
            "{}: {j}\n{fd}",
            frame.name
        );
        let a = ws.point_jdot_qdot(&tree, id, &point).unwrap();
        let fd = common::jdot_qdot_by_differences(&tree, &q, &qd, id, &point, 1e-6);
        assert!(max_abs((a - fd).iter().copied()) < 1e-7, "{}", frame.name);
    }
}

#[test]
fn a_locked_model_is_the_full_model_with_those_joints_held() {
    let full = Model::from_urdf_str(&two_arms(true)).unwrap();
    let locks = [("left_f", 0.05), ("torso_j", -0.7), ("right_j2", 0.4)];
    let locked = full.locked(&locks).unwrap();
    assert_eq!(locked.dof(), 4);
    assert_eq!(locked.locked_joints().len(), 3);
    let keep: Vec<usize> = locked
        .joints()
        .iter()
        .map(|j| full.joints().iter().position(|f| f.name == j.name).unwrap())
        .collect();
    assert_eq!(keep, [1, 2, 4, 6]);
    // Loading with the option gives the same model.
    let options = LoadOptions::default().with_locked(locks);
    assert_eq!(
        Model::load_urdf_str(&two_arms(true), &options)
            .unwrap()
            .model,
        locked
    );
    for seed in 30..35 {
        let (q_small, qd_small) = state(&locked, seed);
        let mut q = vec![0.0; full.dof()];
        let mut qd = vec![0.0; full.dof()];
        for (k, &i) in keep.iter().enumerate() {
            q[i] = q_small[k];
            qd[i] = qd_small[k];
        }
        for (name, value) in locks {
            q[full.joints().iter().position(|j| j.name == name).unwrap()] = value;
        }
        let (m_full, b_full) = dynamics(&full, &q, &qd);
        let (m, b) = dynamics(&locked, &q_small, &qd_small);
        let scale = max_abs(m.iter().copied());
        for (r, &i) in keep.iter().enumerate() {
            for (c, &j) in keep.iter().enumerate() {
                assert!((m[(r, c)] - m_full[(i, j)]).abs() <= 1e-13 * scale);
            }
            assert!((b[r] - b_full[i]).abs() <= 1e-12 * max_abs(b.iter().copied()));
        }
        let mut wf = Workspace::new(&full);
        wf.update_kinematics(&full, &q, &qd).unwrap();
        let mut wl = Workspace::new(&locked);
        wl.update_kinematics(&locked, &q_small, &qd_small).unwrap();
        for frame in full.frames() {
            let a = wf
                .frame_pose(&full, full.frame_id(&frame.name).unwrap())
                .unwrap();
            let b = wl
                .frame_pose(&locked, locked.frame_id(&frame.name).unwrap())
                .unwrap();
            assert!(
                (a.pos - b.pos).norm() <= 1e-14 && (a.rot - b.rot).norm() <= 1e-14,
                "{}",
                frame.name
            );
        }
    }
}

#[test]
fn a_two_link_arm_with_its_elbow_locked_is_a_pendulum_of_the_combined_body() {
    // Point masses m1 at l1 and m2 at l1 + l2 along x on a z-axis joint under gravity
    // along -y: with the elbow held straight, M = m1 l1² + m2 (l1 + l2)², and the
    // gravity torque at q is g cos(q) (m1 l1 + m2 (l1 + l2)).
    let (m1, m2, l1, l2, g) = (2.0, 0.5, 0.7, 0.4, 9.81);
    let point = |name: &str, mass: f64, x: f64| {
        format!(
            r#"<link name="{name}"><inertial><origin xyz="{x} 0 0"/><mass value="{mass}"/></inertial></link>"#
        )
    };
    let text = format!(
        r#"<robot name="arm"><link name="base"/>{}{}
        <joint name="shoulder" type="continuous"><parent link="base"/><child link="upper"/><axis xyz="0 0 1"/></joint>
        <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/><origin xyz="{l1} 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#,
        point("upper", m1, l1),
        point("fore", m2, l2)
    );
    let mut model = Model::from_urdf_str(&text)
        .unwrap()
        .locked(&[("elbow", 0.0)])
        .unwrap();
    model.set_gravity(Vector3::new(0.0, -g, 0.0)).unwrap();
    for q in [-1.0, 0.0, 0.3, 2.5] {
        let (m, b) = dynamics(&model, &[q], &[0.7]);
        let inertia = m1 * l1 * l1 + m2 * (l1 + l2) * (l1 + l2);
        assert!((m[(0, 0)] - inertia).abs() <= 1e-14 * inertia);
        let torque = g * q.cos() * (m1 * l1 + m2 * (l1 + l2));
        assert!(
            (b[0] - torque).abs() <= 1e-13 * (m1 + m2) * g * (l1 + l2),
            "{} vs {torque}",
            b[0]
        );
    }
}

#[test]
fn locking_refuses_unknown_repeated_or_out_of_range_joints() {
    let full = Model::from_urdf_str(&two_arms(true)).unwrap();
    let reason = |locks: &[(&str, f64)]| match full.locked(locks).unwrap_err() {
        RobotError::InvalidLock { reason, .. } => reason,
        other => panic!("{other}"),
    };
    assert!(reason(&[("ghost", 0.0)]).contains("left_j1"));
    assert!(reason(&[("left_f", 0.0), ("left_f", 0.1)]).contains("twice"));
    assert!(reason(&[("left_f", 2.5)]).contains("outside its limits [-2, 2]"));
    assert!(reason(&[("left_f", f64::NAN)]).contains("outside"));
    let all: Vec<(&str, f64)> = full
        .joints()
        .iter()
        .map(|j| (j.name.as_str(), 0.0))
        .collect();
    assert_eq!(full.locked(&all).unwrap_err(), RobotError::NoMovingJoints);
}

#[test]
fn armature_adds_to_the_diagonal_and_damping_is_d_times_qd() {
    let text = r#"<mujoco><compiler angle="radian"/><worldbody>
        <body name="a" pos="0 0 0.5"><joint name="j1" axis="0 1 0" armature="0.25" damping="3"/>
          <geom type="box" size="0.1 0.05 0.2" pos="0 0 0.2" density="800"/>
          <body name="b" pos="0 0 0.4"><joint name="j2" axis="1 0 0" armature="0.5" damping="0.5"/>
            <geom type="capsule" fromto="0 0 0 0 0.3 0" size="0.04"/></body></body>
        </worldbody></mujoco>"#;
    let with = Model::from_mjcf_str(text).unwrap();
    let without = Model::from_mjcf_str(
        &text
            .replace("armature=\"0.25\"", "")
            .replace("armature=\"0.5\"", ""),
    )
    .unwrap();
    let (q, qd) = ([0.4, -0.9], [1.5, -2.0]);
    let (m1, b1) = dynamics(&with, &q, &qd);
    let (m0, b0) = dynamics(&without, &q, &qd);
    let d = &m1 - &m0;
    assert_eq!(
        (d[(0, 0)], d[(1, 1)], d[(0, 1)], d[(1, 0)]),
        (0.25, 0.5, 0.0, 0.0)
    );
    assert_eq!(b1, b0);
    let mut ws = Workspace::new(&with);
    ws.update(&with, &q, &qd).unwrap();
    let mut out = [0.0; 2];
    ws.damping_torques(&with, &mut out).unwrap();
    assert_eq!(out, [3.0 * 1.5, 0.5 * -2.0]);
    // Inverse dynamics includes the armature's torque, so it inverts forward dynamics.
    let tau = [0.3, -0.2];
    let mut qdd = [0.0; 2];
    ws.forward_dynamics(&tau, &mut qdd).unwrap();
    let mut back = [0.0; 2];
    ws.inverse_dynamics(&with, &qdd, &mut back).unwrap();
    assert!((back[0] - tau[0]).abs() < 1e-14 && (back[1] - tau[1]).abs() < 1e-14);
}

#[test]
fn the_effort_box_is_plus_minus_effort_and_unbounded_without_one() {
    let text = two_arms(false).replacen("effort=\"5\"", "effort=\"0\"", 1);
    let model = Model::from_urdf_str(&text).unwrap();
    let b = model.effort_box();
    assert_eq!(b.upper[0], f64::INFINITY);
    assert_eq!(b.lower[0], f64::NEG_INFINITY);
    assert_eq!(&b.upper[1..], &[5.0; 5]);
    assert_eq!(&b.lower[1..], &[-5.0; 5]);
    assert!(!b.is_unbounded());
    let none =
        Model::from_urdf_str(&two_arms(false).replace("effort=\"5\"", "effort=\"0\"")).unwrap();
    assert!(none.effort_box().is_unbounded());
}

#[test]
fn a_joint_moving_only_massless_links_can_be_locked_at_load() {
    let text = two_arms(false).replace(&link("rightfinger", 0.2), r#"<link name="rightfinger"/>"#);
    assert_eq!(
        Model::from_urdf_str(&text).unwrap_err(),
        RobotError::MasslessJoint {
            joint: "right_f".into()
        }
    );
    let options = LoadOptions::default().with_locked([("right_f", 0.0)]);
    let model = Model::load_urdf_str(&text, &options).unwrap().model;
    assert_eq!(model.dof(), 5);
}
