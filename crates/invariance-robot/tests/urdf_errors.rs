//! Every way a URDF can be unusable gives a typed error naming the element; none panics.

use invariance_robot::{Model, RobotError};

const INERTIAL: &str = r#"<inertial><origin xyz="0 0 0.1"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;

fn link(name: &str) -> String {
    format!(r#"<link name="{name}">{INERTIAL}</link>"#)
}

fn revolute(name: &str, parent: &str, child: &str) -> String {
    format!(
        r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>"#
    )
}

fn robot(body: &str) -> String {
    format!(r#"<robot name="test">{body}</robot>"#)
}

fn load(body: &str) -> Result<Model, RobotError> {
    Model::from_urdf_str(&robot(body))
}

fn two_links_with(joint: &str) -> String {
    format!("{}{}{joint}", link("a"), link("b"))
}

#[test]
fn a_good_chain_loads() {
    let m = load(&format!(
        "{}{}",
        two_links_with(&revolute("j", "a", "b")),
        ""
    ))
    .unwrap();
    assert_eq!(m.dof(), 1);
    assert_eq!(m.joints()[0].name, "j");
}

#[test]
fn kinematic_loop() {
    let body = format!("{}{}{}{}", link("a"), link("b"), link("c"), "");
    let joints = format!(
        "{}{}{}",
        revolute("ab", "a", "b"),
        revolute("bc", "b", "c"),
        revolute("cb", "c", "a")
    );
    let err = load(&format!("{body}{joints}")).unwrap_err();
    assert!(
        matches!(&err, RobotError::KinematicLoop { joint } if ["ab", "bc", "cb"].contains(&joint.as_str())),
        "{err}"
    );
    // A loop beside a proper root: the root's chain is fine, the loop is unreachable.
    let body = format!(
        "{}{}{}{}{}{}",
        link("root"),
        link("x"),
        link("a"),
        link("b"),
        revolute("r", "root", "x"),
        revolute("ab", "a", "b") + &revolute("ba", "b", "a")
    );
    let err = load(&body).unwrap_err();
    assert!(
        matches!(&err, RobotError::KinematicLoop { joint } if joint == "ab" || joint == "ba"),
        "{err}"
    );
}

#[test]
fn link_with_two_parents() {
    let body = format!(
        "{}{}{}{}{}",
        link("a"),
        link("b"),
        link("c"),
        revolute("ac", "a", "c"),
        revolute("bc", "b", "c")
    );
    let err = load(&body).unwrap_err();
    assert_eq!(
        err,
        RobotError::MultipleParents {
            link: "c".into(),
            first: "ac".into(),
            second: "bc".into()
        }
    );
    assert!(err.to_string().contains("\"c\""));
}

#[test]
fn floating_and_planar_joints() {
    for kind in ["floating", "planar"] {
        let joint = format!(
            r#"<joint name="free" type="{kind}"><parent link="a"/><child link="b"/></joint>"#
        );
        let err = load(&two_links_with(&joint)).unwrap_err();
        assert_eq!(
            err,
            RobotError::UnsupportedJointType {
                joint: "free".into(),
                kind: kind.into()
            }
        );
    }
}

#[test]
fn missing_parent_or_child_link() {
    let err = load(&format!("{}{}", link("a"), revolute("j", "a", "ghost"))).unwrap_err();
    assert_eq!(
        err,
        RobotError::UnknownLink {
            joint: "j".into(),
            role: "child",
            link: "ghost".into()
        }
    );
    let err = load(&format!("{}{}", link("b"), revolute("j", "ghost", "b"))).unwrap_err();
    assert_eq!(
        err,
        RobotError::UnknownLink {
            joint: "j".into(),
            role: "parent",
            link: "ghost".into()
        }
    );
}

#[test]
fn more_than_one_root() {
    let body = format!(
        "{}{}{}",
        two_links_with(&revolute("j", "a", "b")),
        link("lonely"),
        ""
    );
    let err = load(&body).unwrap_err();
    assert_eq!(
        err,
        RobotError::MultipleRoots {
            first: "a".into(),
            second: "lonely".into()
        }
    );
}

#[test]
fn branching_tree() {
    let body = format!(
        "{}{}{}{}{}",
        link("a"),
        link("b"),
        link("c"),
        revolute("ab", "a", "b"),
        revolute("ac", "a", "c")
    );
    let err = load(&body).unwrap_err();
    assert_eq!(
        err,
        RobotError::BranchingChain {
            link: "a".into(),
            first: "ab".into(),
            second: "ac".into()
        }
    );
    // Branching through fixed joints is a serial chain of bodies: fine.
    let fixed = r#"<joint name="ac" type="fixed"><parent link="a"/><child link="c"/></joint>"#;
    assert!(load(&format!(
        "{}{}{}{}",
        link("a"),
        link("b"),
        link("c"),
        revolute("ab", "a", "b") + fixed
    ))
    .is_ok());
}

fn with_inertia(ixx: f64, iyy: f64, izz: f64, ixy: f64, mass: f64) -> String {
    format!(
        r#"<link name="a">{INERTIAL}</link><link name="b"><inertial><mass value="{mass}"/><inertia ixx="{ixx}" ixy="{ixy}" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial></link>{}"#,
        revolute("j", "a", "b")
    )
}

#[test]
fn inertia_not_positive_definite() {
    let err = load(&with_inertia(0.01, 0.01, 0.01, 0.02, 1.0)).unwrap_err();
    assert!(
        matches!(&err, RobotError::InvalidInertia { link, reason } if link == "b" && reason.contains("positive definite")),
        "{err}"
    );
    let err = load(&with_inertia(0.01, 0.01, -0.01, 0.0, 1.0)).unwrap_err();
    assert!(
        matches!(&err, RobotError::InvalidInertia { link, .. } if link == "b"),
        "{err}"
    );
}

#[test]
fn inertia_violating_the_triangle_inequality() {
    let err = load(&with_inertia(0.01, 0.01, 0.03, 0.0, 1.0)).unwrap_err();
    assert!(
        matches!(&err, RobotError::InvalidInertia { link, reason } if link == "b" && reason.contains("triangle")),
        "{err}"
    );
    // The flat limit I1 + I2 = I3 is a physical body (a lamina).
    assert!(load(&with_inertia(0.01, 0.01, 0.02, 0.0, 1.0)).is_ok());
}

#[test]
fn non_positive_mass() {
    for mass in [0.0, -1.0] {
        let err = load(&with_inertia(0.01, 0.01, 0.01, 0.0, mass)).unwrap_err();
        assert_eq!(
            err,
            RobotError::NonPositiveMass {
                link: "b".into(),
                mass
            }
        );
    }
}

#[test]
fn zero_axis() {
    let joint = r#"<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#;
    assert_eq!(
        load(&two_links_with(joint)).unwrap_err(),
        RobotError::ZeroAxis { joint: "j".into() }
    );
}

#[test]
fn nan_and_infinity_anywhere() {
    let cases = [
        (
            revolute("j", "a", "b").replace(
                "<axis xyz=\"0 0 1\"/>",
                "<origin xyz=\"NaN 0 0\"/><axis xyz=\"0 0 1\"/>",
            ),
            "joint",
            "j",
        ),
        (
            revolute("j", "a", "b").replace(
                "<axis xyz=\"0 0 1\"/>",
                "<origin rpy=\"0 inf 0\"/><axis xyz=\"0 0 1\"/>",
            ),
            "joint",
            "j",
        ),
        (
            revolute("j", "a", "b").replace("0 0 1", "0 nan 1"),
            "joint",
            "j",
        ),
        (
            revolute("j", "a", "b").replace("upper=\"1\"", "upper=\"inf\""),
            "joint",
            "j",
        ),
        (
            revolute("j", "a", "b").replace("velocity=\"1\"", "velocity=\"nan\""),
            "joint",
            "j",
        ),
    ];
    for (joint, element, name) in cases {
        let err = load(&two_links_with(&joint)).unwrap_err();
        assert!(
            matches!(&err, RobotError::NonFinite { element: e, name: n, .. } if *e == element && n == name),
            "{joint}: {err}"
        );
    }
    let bad_links = [
        INERTIAL.replace("value=\"1\"", "value=\"nan\""),
        INERTIAL.replace("ixx=\"0.01\"", "ixx=\"inf\""),
        INERTIAL.replace("xyz=\"0 0 0.1\"", "xyz=\"0 -inf 0.1\""),
    ];
    for inertial in bad_links {
        let body = format!(
            r#"{}<link name="b">{inertial}</link>{}"#,
            link("a"),
            revolute("j", "a", "b")
        );
        let err = load(&body).unwrap_err();
        assert!(
            matches!(&err, RobotError::NonFinite { element: "link", name, .. } if name == "b"),
            "{inertial}: {err}"
        );
    }
}

#[test]
fn joint_moving_no_mass() {
    let body = format!(
        r#"{}<link name="b"/>{}"#,
        link("a"),
        revolute("j", "a", "b")
    );
    assert_eq!(
        load(&body).unwrap_err(),
        RobotError::MasslessJoint { joint: "j".into() }
    );
}

#[test]
fn other_unusable_files() {
    assert!(matches!(
        Model::from_urdf_str("<robot"),
        Err(RobotError::Parse(_))
    ));
    assert!(matches!(
        Model::from_urdf_str("not xml at all"),
        Err(RobotError::Parse(_))
    ));
    assert!(matches!(load(&link("a")), Err(RobotError::NoMovingJoints)));
    assert!(matches!(
        load(&format!("{}{}", link("a"), link("a"))),
        Err(RobotError::DuplicateName {
            element: "link",
            ..
        })
    ));
    let limits = revolute("j", "a", "b").replace("lower=\"-1\"", "lower=\"2\"");
    assert!(matches!(
        load(&two_links_with(&limits)),
        Err(RobotError::InvalidLimits { .. })
    ));
    assert!(matches!(
        Model::from_urdf_file("/no/such/file.urdf"),
        Err(RobotError::Io { .. })
    ));
}
