//! Every way a URDF can be unusable gives a typed error naming the element (and its
//! line); none panics. Elements the dynamics never use never make a file fail.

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
        assert!(
            matches!(&err, RobotError::FloatingBase { element, reason }
                if element.contains("joint \"free\" (line 1)") && reason.contains(kind)),
            "{err}"
        );
        assert!(err.to_string().contains("floating base"), "{err}");
    }
    let joint =
        r#"<joint name="ball" type="spherical"><parent link="a"/><child link="b"/></joint>"#;
    assert_eq!(
        load(&two_links_with(joint)).unwrap_err(),
        RobotError::UnsupportedJointType {
            joint: "ball".into(),
            kind: "spherical".into()
        }
    );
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
fn a_branching_tree_loads_with_its_parent_array() {
    let body = format!(
        "{}{}{}{}{}{}{}",
        link("a"),
        link("b"),
        link("c"),
        link("d"),
        revolute("ab", "a", "b"),
        revolute("ac", "a", "c"),
        revolute("bd", "b", "d")
    );
    let m = load(&body).unwrap();
    // Depth first in file order: ab, then its child bd, then ac.
    let names: Vec<&str> = m.joints().iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["ab", "bd", "ac"]);
    let parents: Vec<usize> = m.joints().iter().map(|j| j.parent_body).collect();
    assert_eq!(parents, [0, 1, 0]);
    assert_eq!(
        (1..=3).map(|b| m.parent_body(b)).collect::<Vec<_>>(),
        [0, 1, 0]
    );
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
        matches!(&err, RobotError::InvalidInertia { link, reason } if link.starts_with("link \"b\" (line") && reason.contains("positive semidefinite")),
        "{err}"
    );
    let err = load(&with_inertia(0.01, 0.01, -0.01, 0.0, 1.0)).unwrap_err();
    assert!(
        matches!(&err, RobotError::InvalidInertia { link, .. } if link.contains("\"b\"")),
        "{err}"
    );
}

#[test]
fn inertia_violating_the_triangle_inequality() {
    let err = load(&with_inertia(0.01, 0.01, 0.03, 0.0, 1.0)).unwrap_err();
    assert!(
        matches!(&err, RobotError::InvalidInertia { link, reason } if link.contains("\"b\"") && reason.contains("triangle")),
        "{err}"
    );
    // The flat limit I1 + I2 = I3 is a physical body (a lamina).
    assert!(load(&with_inertia(0.01, 0.01, 0.02, 0.0, 1.0)).is_ok());
}

#[test]
fn non_positive_mass() {
    // Mass 0 with a non-zero tensor is not physical (accepted only with the option).
    let err = load(&with_inertia(0.01, 0.01, 0.01, 0.0, 0.0)).unwrap_err();
    assert!(
        matches!(&err, RobotError::InvalidInertia { link, reason } if link.contains("\"b\"") && reason.contains("mass 0 with a non-zero inertia tensor")),
        "{err}"
    );
    for mass in [-1.0, -1e-3] {
        let err = load(&with_inertia(0.01, 0.01, 0.01, 0.0, mass)).unwrap_err();
        assert!(
            matches!(&err, RobotError::NonPositiveMass { link, mass: m } if link.contains("\"b\"") && *m == mass),
            "{err}"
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
            "\"j\"",
        ),
        (
            revolute("j", "a", "b").replace(
                "<axis xyz=\"0 0 1\"/>",
                "<origin rpy=\"0 inf 0\"/><axis xyz=\"0 0 1\"/>",
            ),
            "\"j\"",
        ),
        (revolute("j", "a", "b").replace("0 0 1", "0 nan 1"), "\"j\""),
        (
            revolute("j", "a", "b").replace("upper=\"1\"", "upper=\"inf\""),
            "\"j\"",
        ),
        (
            revolute("j", "a", "b").replace("velocity=\"1\"", "velocity=\"nan\""),
            "\"j\"",
        ),
    ];
    for (joint, owner) in cases {
        let err = load(&two_links_with(&joint)).unwrap_err();
        assert!(
            matches!(&err, RobotError::InvalidAttribute { element, reason, .. }
                if element.contains(owner) && reason.contains("not finite")),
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
            matches!(&err, RobotError::InvalidAttribute { element, reason, .. }
                if element.contains("of link \"b\"") && reason.contains("not finite")),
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

#[test]
fn negative_effort_or_velocity_limits_are_refused_with_the_element() {
    for (attribute, given, value) in [("effort", "10", "-1"), ("velocity", "1", "-0.5")] {
        let joint = revolute("j", "a", "b").replace(
            &format!("{attribute}=\"{given}\""),
            &format!("{attribute}=\"{value}\""),
        );
        let err = load(&two_links_with(&joint)).unwrap_err();
        assert!(
            matches!(&err, RobotError::InvalidAttribute { element, attribute: a, value: v, reason }
                if element.contains("limit") && element.contains("joint \"j\"")
                    && a == attribute && v == value && reason.contains(">= 0")),
            "{attribute}: {err}"
        );
    }
}

#[test]
fn values_outside_the_physical_ranges_are_named_at_load() {
    let cases = [
        (INERTIAL.replace("value=\"1\"", "value=\"1e300\""), "mass"),
        (
            INERTIAL.replace("ixx=\"0.01\"", "ixx=\"1e308\""),
            "inertia entry",
        ),
        (
            INERTIAL.replace("xyz=\"0 0 0.1\"", "xyz=\"0 1e300 0.1\""),
            "length",
        ),
    ];
    for (inertial, needle) in cases {
        let body = format!(
            r#"{}<link name="b">{inertial}</link>{}"#,
            link("a"),
            revolute("j", "a", "b")
        );
        let err = load(&body).unwrap_err();
        let text = err.to_string();
        assert!(
            text.contains("\"b\"") && text.contains(needle) && text.contains("physical range"),
            "{text}"
        );
    }
    let joint = revolute("j", "a", "b").replace("<axis", "<origin xyz=\"1e308 0 0\"/><axis");
    let err = load(&two_links_with(&joint)).unwrap_err();
    assert!(
        matches!(&err, RobotError::InvalidAttribute { element, attribute, .. }
            if element.contains("origin") && element.contains("joint \"j\"") && attribute == "xyz"),
        "{err}"
    );
}

#[test]
fn deep_nesting_is_an_error_not_a_stack_overflow() {
    let depth = 20_000;
    let text = format!(
        "<robot name=\"deep\">{}{}{}{}</robot>",
        two_links_with(&revolute("j", "a", "b")),
        "<gazebo>".repeat(depth),
        "</gazebo>".repeat(depth),
        ""
    );
    let err = Model::from_urdf_str(&text).unwrap_err();
    assert_eq!(
        err,
        RobotError::LimitExceeded {
            what: "XML nesting depth",
            limit: invariance_robot::LoadLimits::default().max_depth
        }
    );
    // Within the limit, unknown nested elements are ignored.
    let text = format!(
        "<robot name=\"ok\">{}{}{}</robot>",
        two_links_with(&revolute("j", "a", "b")),
        "<gazebo>".repeat(100),
        "</gazebo>".repeat(100)
    );
    assert!(Model::from_urdf_str(&text).is_ok());
}

#[test]
fn sizes_beyond_the_limits_are_refused() {
    let limits = invariance_robot::LoadLimits {
        max_links: 3,
        ..Default::default()
    };
    let options = invariance_robot::LoadOptions {
        limits,
        ..Default::default()
    };
    let body: String = (0..4).map(|i| link(&format!("l{i}"))).collect();
    let err = Model::load_urdf_str(&robot(&body), &options).unwrap_err();
    assert_eq!(
        err,
        RobotError::LimitExceeded {
            what: "links",
            limit: 3
        }
    );
    let options = invariance_robot::LoadOptions {
        limits: invariance_robot::LoadLimits {
            max_file_bytes: 100,
            ..Default::default()
        },
        ..Default::default()
    };
    let err = Model::load_urdf_str(&robot(&two_links_with(&revolute("j", "a", "b"))), &options)
        .unwrap_err();
    assert!(matches!(
        err,
        RobotError::LimitExceeded {
            what: "file size in bytes",
            limit: 100
        }
    ));
    let options = invariance_robot::LoadOptions {
        limits: invariance_robot::LoadLimits {
            max_moving_joints: 1,
            ..Default::default()
        },
        ..Default::default()
    };
    let body = format!(
        "{}{}{}{}{}",
        link("a"),
        link("b"),
        link("c"),
        revolute("ab", "a", "b"),
        revolute("bc", "b", "c")
    );
    assert_eq!(
        Model::load_urdf_str(&robot(&body), &options).unwrap_err(),
        RobotError::LimitExceeded {
            what: "moving joints",
            limit: 1
        }
    );
}

#[test]
fn elements_the_dynamics_never_use_never_make_a_file_fail() {
    let noise = r#"<visual><geometry><mesh/></geometry><material name="m"><color rgba="1 0 0 1"/></material></visual>
        <collision><geometry><mesh scale="x y z"/></geometry></collision><sensor type="?"><whatever deep="1"><x/></whatever></sensor>"#;
    let body = format!(
        r#"<link name="a">{INERTIAL}{noise}</link><link name="b">{INERTIAL}{noise}</link>{}
        <transmission name="t"><type>SimpleTransmission</type><joint name="j"/></transmission>
        <gazebo reference="b"><plugin filename="lib.so"><a><b><c/></b></a></plugin></gazebo>
        <material name="blue"/><unknown_element attribute="nonsense"/>"#,
        revolute("j", "a", "b")
    );
    let m = load(&body).unwrap();
    assert_eq!(m.dof(), 1);
}

#[test]
fn massless_frames_and_point_masses_load() {
    // A frame link with mass 0 and a zero tensor, one without <inertial>, and a 1e-9 kg
    // point mass (a gripper frame written as a tiny mass with zero inertia).
    let body = format!(
        r#"{}{}<link name="sensor"><inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
        <link name="plain"/><link name="tip"><inertial><origin xyz="0 0 0.05"/><mass value="1e-9"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
        {}<joint name="s" type="fixed"><parent link="b"/><child link="sensor"/></joint>
        <joint name="p" type="fixed"><parent link="sensor"/><child link="plain"/></joint>
        <joint name="t" type="fixed"><parent link="plain"/><child link="tip"/></joint>"#,
        link("a"),
        link("b"),
        revolute("j", "a", "b")
    );
    let m = load(&body).unwrap();
    assert_eq!(m.frames().len(), 5);
    assert_eq!(m.bodies()[1].inertia.mass, 1.0 + 1e-9);
    let tip = m.frame(m.frame_id("tip").unwrap()).unwrap();
    assert_eq!((tip.body, tip.mass), (1, 1e-9));
}

#[test]
fn nonphysical_inertia_loads_with_a_warning_only_when_asked() {
    let text = robot(&with_inertia(0.01, 0.01, -1e-6, 0.0, 1.0));
    let err = Model::from_urdf_str(&text).unwrap_err();
    assert!(
        err.to_string().contains("accept_nonphysical_inertia"),
        "{err}"
    );
    let options = invariance_robot::LoadOptions::default().accepting_nonphysical_inertia();
    let loaded = Model::load_urdf_str(&text, &options).unwrap();
    assert_eq!(loaded.warnings.len(), 1);
    let warning = loaded.warnings[0].to_string();
    assert!(
        warning.contains("link \"b\"") && warning.contains("not positive semidefinite"),
        "{warning}"
    );
    assert_eq!(loaded.model.bodies()[1].inertia.mass, 1.0);
}

#[test]
fn errors_name_the_line_of_the_element() {
    let text = "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\">\n<inertial><mass value=\"-2\"/></inertial></link>\n</robot>";
    let err = Model::from_urdf_str(text).unwrap_err();
    assert!(err.to_string().contains("link \"b\" (line 3)"), "{err}");
    let text = "<robot name=\"r\">\n<link name=\"a\"/>\n<joint name=\"j\" type=\"revolute\">\n<parent/></joint></robot>";
    let err = Model::from_urdf_str(text).unwrap_err();
    assert_eq!(
        err,
        RobotError::MissingAttribute {
            element: "parent (line 4) of joint \"j\" (line 3)".into(),
            attribute: "link".into()
        }
    );
}
