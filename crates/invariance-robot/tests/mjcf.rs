//! The MJCF reader: the fixture `tests/mjcf/tree.xml` (compared with MuJoCo in
//! `python/tests/test_robot_mjcf.py`), inertias derived from geoms against closed forms
//! and a brute-force integration, and every refusal naming its element.

mod common;

use invariance_robot::{LoadLimits, LoadOptions, Model, RobotError, Workspace};
use std::f64::consts::PI;

fn fixture() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/mjcf/tree.xml")
}

#[test]
fn the_fixture_loads_as_a_tree_in_mujoco_joint_order() {
    let model = Model::from_mjcf_file(fixture()).unwrap();
    let names: Vec<&str> = model.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "torso_yaw",
            "left_shoulder",
            "left_elbow_a",
            "left_elbow_b",
            "left_wrist",
            "finger_a_slide",
            "finger_b_slide",
            "right_shoulder",
            "right_wrist"
        ]
    );
    let parents: Vec<usize> = model.joints().iter().map(|j| j.parent_body).collect();
    assert_eq!(parents, [0, 1, 2, 3, 4, 5, 5, 1, 8]);
    assert_eq!(
        model.frame(model.default_tool()).unwrap().name,
        "right_tool"
    );
    assert_eq!(model.gravity().as_slice(), &[0.3, -0.2, -9.7]);
    // Degrees: the torso's range is ±170°.
    let torso = &model.joints()[0];
    assert!((torso.limits.upper - 170.0 * PI / 180.0).abs() < 1e-15);
    // Unlimited hinge (no range, autolimits): continuous.
    assert_eq!(model.joints()[2].limits.upper, f64::INFINITY);
    let mut ws = Workspace::new(&model);
    let mut rng = common::Rng::new(4);
    ws.update(&model, &rng.vector(9, 0.5), &rng.vector(9, 1.0))
        .unwrap();
}

/// One body with one geom on a hinge about y through the world origin.
fn one_geom(geom: &str) -> Model {
    Model::from_mjcf_str(&format!(
        r#"<mujoco><compiler angle="radian"/><option gravity="0 0 0"/><worldbody>
        <body name="b"><joint name="j" axis="0 1 0"/>{geom}</body></worldbody></mujoco>"#
    ))
    .unwrap()
}

fn inertia_about_the_joint(model: &Model) -> f64 {
    let mut ws = Workspace::new(model);
    ws.update(model, &[0.0], &[0.0]).unwrap();
    ws.mass_matrix().unwrap()[(0, 0)]
}

#[test]
fn geom_inertias_match_their_closed_forms() {
    let (rho, r, d) = (800.0, 0.05, 0.3);
    let m = rho * 4.0 / 3.0 * PI * r * r * r;
    let model = one_geom(&format!(
        r#"<geom type="sphere" size="{r}" pos="{d} 0 0" density="{rho}"/>"#
    ));
    let expected = 0.4 * m * r * r + m * d * d;
    assert!((inertia_about_the_joint(&model) - expected).abs() < 1e-14 * expected);
    // A box of half-sizes (a, b, c) about y through its centre: m (a² + c²) / 3.
    let (a, b, c) = (0.1, 0.2, 0.3);
    let model = one_geom(&format!(
        r#"<geom type="box" size="{a} {b} {c}" mass="2"/>"#
    ));
    let expected = 2.0 * (a * a + c * c) / 3.0;
    assert!((inertia_about_the_joint(&model) - expected).abs() < 1e-14 * expected);
    // A cylinder along x (fromto) about y: m (3 r² + L²) / 12 + m (L/2)².
    let (r, l): (f64, f64) = (0.04, 0.5);
    let model = one_geom(&format!(
        r#"<geom type="cylinder" fromto="0 0 0 {l} 0 0" size="{r}" mass="3"/>"#
    ));
    let expected = 3.0 * (3.0 * r * r + l * l) / 12.0 + 3.0 * (l / 2.0).powi(2);
    assert!((inertia_about_the_joint(&model) - expected).abs() < 1e-14 * expected);
    // An ellipsoid rotated 90° about z: its x radius now lies along y.
    let model = one_geom(
        r#"<geom type="ellipsoid" size="0.3 0.1 0.2" mass="1" euler="0 0 1.5707963267948966"/>"#,
    );
    let expected = (0.1f64.powi(2) + 0.2f64.powi(2)) / 5.0;
    assert!((inertia_about_the_joint(&model) - expected).abs() < 1e-12 * expected);
}

#[test]
fn capsule_inertia_matches_a_brute_force_integration() {
    // A capsule along z (radius r, half-length h) about the y axis through its centre,
    // by summing the second moment over a fine grid of cubes inside it.
    let (r, h, rho) = (0.05, 0.1, 1000.0);
    let model = one_geom(&format!(
        r#"<geom type="capsule" size="{r} {h}" density="{rho}"/>"#
    ));
    let n = 200;
    let step = 2.0 * (h + r) / n as f64;
    let mut sum = 0.0;
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let x = -(r) + (i as f64 + 0.5) * step * r / (h + r);
                let y = -(r) + (j as f64 + 0.5) * step * r / (h + r);
                let z = -(h + r) + (k as f64 + 0.5) * step;
                let axial = (z.abs() - h).max(0.0);
                if x * x + y * y + axial * axial <= r * r {
                    sum += (x * x + z * z) * rho * step.powi(3) * (r / (h + r)).powi(2);
                }
            }
        }
    }
    let ours = inertia_about_the_joint(&model);
    assert!((ours - sum).abs() < 2e-3 * sum, "{ours} vs {sum}");
}

#[test]
fn unsupported_and_broken_elements_are_named() {
    let body = |inner: &str| {
        format!(r#"<mujoco><worldbody><body name="b">{inner}</body></worldbody></mujoco>"#)
    };
    let geom = r#"<geom size="0.1"/>"#;
    let err = Model::from_mjcf_str(&body(&format!("<freejoint/>{geom}"))).unwrap_err();
    assert!(
        matches!(&err, RobotError::FloatingBase { element, .. } if element.starts_with("freejoint (line 1)")),
        "{err}"
    );
    let err = Model::from_mjcf_str(&body(&format!(r#"<joint name="f" type="free"/>{geom}"#)))
        .unwrap_err();
    assert!(
        matches!(&err, RobotError::FloatingBase { element, .. } if element.contains("joint \"f\"")),
        "{err}"
    );
    let err = Model::from_mjcf_str(&body(&format!(r#"<joint name="ball" type="ball"/>{geom}"#)))
        .unwrap_err();
    assert_eq!(
        err,
        RobotError::UnsupportedJointType {
            joint: "ball".into(),
            kind: "ball".into()
        }
    );
    let err = Model::from_mjcf_str(&body(
        r#"<joint name="j"/><geom name="m" type="mesh" mesh="arm"/>"#,
    ))
    .unwrap_err();
    assert!(
        err.to_string().contains("geom \"m\"") && err.to_string().contains("mesh"),
        "{err}"
    );
    // With an <inertial>, a mesh geom is not read.
    assert!(Model::from_mjcf_str(&body(r#"<joint name="j"/><inertial pos="0 0 0" mass="1" diaginertia="0.1 0.1 0.1"/><geom type="mesh" mesh="arm"/>"#)).is_ok());
    let err = Model::from_mjcf_str(&body(r#"<joint name="j" class="nope"/><geom size="0.1"/>"#))
        .unwrap_err();
    assert!(
        matches!(&err, RobotError::InvalidAttribute { attribute, value, .. } if attribute == "class" && value == "nope"),
        "{err}"
    );
    let err = Model::from_mjcf_str(&body(r#"<joint name="j" damping="-1"/><geom size="0.1"/>"#))
        .unwrap_err();
    assert!(
        matches!(&err, RobotError::InvalidAttribute { attribute, .. } if attribute == "damping"),
        "{err}"
    );
    let err = Model::from_mjcf_str(&body(
        r#"<joint name="j"/><geom size="0.1" pos="1e300 0 0"/>"#,
    ))
    .unwrap_err();
    assert!(err.to_string().contains("physical range"), "{err}");
    let err = Model::from_mjcf_str(r#"<mujoco><include file="x.xml"/></mujoco>"#).unwrap_err();
    assert!(err.to_string().contains("cannot include"), "{err}");
    let err = Model::from_mjcf_str(&body(r#"<frame><body/></frame>"#)).unwrap_err();
    assert!(
        err.to_string().contains("<frame> is not supported"),
        "{err}"
    );
    let err = Model::from_urdf_str(r#"<mujoco/>"#).unwrap_err();
    assert!(err.to_string().contains("must be <robot>"), "{err}");
    let err = Model::from_mjcf_str(r#"<robot/>"#).unwrap_err();
    assert!(err.to_string().contains("must be <mujoco>"), "{err}");
    let err = Model::from_mjcf_str(&body(
        r#"<joint name="j" range="-1 1" limited="true"/><geom size="0.1" quat="0 0 0 0"/>"#,
    ))
    .unwrap_err();
    assert!(err.to_string().contains("quat"), "{err}");
}

#[test]
fn includes_are_bounded() {
    let dir = std::env::temp_dir().join(format!("invariance-robot-mjcf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // A file that includes itself.
    std::fs::write(
        dir.join("self.xml"),
        r#"<mujoco><include file="self.xml"/></mujoco>"#,
    )
    .unwrap();
    let err = Model::from_mjcf_file(dir.join("self.xml")).unwrap_err();
    assert!(
        matches!(
            err,
            RobotError::LimitExceeded {
                what: "included files",
                ..
            } | RobotError::LimitExceeded {
                what: "XML nesting depth",
                ..
            }
        ),
        "{err}"
    );
    let options = LoadOptions {
        limits: LoadLimits {
            max_includes: 0,
            ..Default::default()
        },
        ..Default::default()
    };
    let err = Model::load_mjcf_file(fixture(), &options).unwrap_err();
    assert_eq!(
        err,
        RobotError::LimitExceeded {
            what: "included files",
            limit: 0
        }
    );
    std::fs::write(
        dir.join("missing.xml"),
        r#"<mujoco><include file="nowhere.xml"/></mujoco>"#,
    )
    .unwrap();
    let err = Model::from_mjcf_file(dir.join("missing.xml")).unwrap_err();
    assert!(
        err.to_string().contains("include (line 1)") && err.to_string().contains("nowhere.xml"),
        "{err}"
    );
}
