//! The shipped Panda (`robots/panda/panda.urdf` and `panda.xml`, written by
//! `robots/panda/make_panda.py` from the published inertial figures): the two files
//! agree to 1e-12 at random states (every frame, `M` up to the MJCF armature, the bias),
//! carry the figures' masses, damping, armature and effort limits, and put the tool
//! centre point where the kinematics say. (Against Pinocchio and MuJoCo:
//! `python/tests/test_robot_corpus.py`, `test_robot_mjcf.py`.)

mod common;

use invariance_robot::{Model, Workspace};
use nalgebra::{DMatrix, Vector3};

fn robots() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/panda")
}

fn both() -> (Model, Model) {
    (
        Model::from_urdf_file(robots().join("panda.urdf")).unwrap(),
        Model::from_mjcf_file(robots().join("panda.xml")).unwrap(),
    )
}

#[test]
fn the_urdf_and_the_mjcf_agree_to_1e_12() {
    let (urdf, mjcf) = both();
    let names = |m: &Model| {
        m.joints()
            .iter()
            .map(|j| j.name.clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(names(&urdf), names(&mjcf));
    let mut wu = Workspace::new(&urdf);
    let mut wm = Workspace::new(&mjcf);
    let mut rng = common::Rng::new(12);
    let armature = DMatrix::from_diagonal_element(7, 7, 0.1);
    let mut compared = 0;
    for _ in 0..20 {
        let q: Vec<f64> = urdf
            .joints()
            .iter()
            .map(|j| rng.uniform(j.limits.lower, j.limits.upper))
            .collect();
        let qd = rng.vector(7, 2.0);
        wu.update(&urdf, &q, &qd).unwrap();
        wm.update(&mjcf, &q, &qd).unwrap();
        let mu = wu.mass_matrix().unwrap();
        let mm = wm.mass_matrix().unwrap() - &armature;
        let scale = mu.amax();
        assert!((mu - &mm).amax() <= 1e-12 * scale, "M\n{mu}\n{mm}");
        let (bu, bm) = (wu.bias().unwrap(), wm.bias().unwrap());
        assert!((bu - bm).amax() <= 1e-12 * bu.amax());
        for frame in urdf.frames() {
            let Ok(id) = mjcf.frame_id(&frame.name) else {
                continue;
            };
            let a = wu
                .frame_pose(&urdf, urdf.frame_id(&frame.name).unwrap())
                .unwrap();
            let b = wm.frame_pose(&mjcf, id).unwrap();
            assert!(
                (a.pos - b.pos).amax() <= 1e-12 && (a.rot - b.rot).amax() <= 1e-12,
                "{}",
                frame.name
            );
            compared += 1;
        }
    }
    // Every URDF link is a body or a site of the MJCF file.
    assert_eq!(compared, 20 * urdf.frames().len());
}

#[test]
fn the_files_carry_the_published_figures() {
    let (urdf, mjcf) = both();
    // Links 0-7 of the figures, the hand and two fingers.
    let links = [
        0.629769, 4.970684, 0.646926, 3.228604, 3.587895, 1.225946, 1.666555, 0.735522,
    ];
    let total: f64 = links.iter().sum::<f64>() + 0.81 + 0.2;
    for m in [&urdf, &mjcf] {
        assert!(
            (m.total_mass() - total).abs() <= 1e-14 * total,
            "{}",
            m.total_mass()
        );
        assert_eq!(m.frame(m.default_tool()).unwrap().name, "panda_tcp");
        let efforts: Vec<f64> = m.effort_box().upper;
        assert_eq!(efforts, [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0]);
        assert!(m.joints().iter().all(|j| j.damping == 1.0));
    }
    assert!(urdf.joints().iter().all(|j| j.armature == 0.0));
    assert!(mjcf.joints().iter().all(|j| j.armature == 0.1));
}

#[test]
fn the_tool_centre_point_is_0_1034_m_beyond_the_flange() {
    // At q = 0 the arm stands with link 7's z axis pointing down, the flange 0.107 m
    // below link 7's origin at (0.088, 0, 0.333 + 0.316 + 0.384).
    let (urdf, mjcf) = both();
    for m in [&urdf, &mjcf] {
        let mut ws = Workspace::new(m);
        ws.update_kinematics(m, &[0.0; 7], &[0.0; 7]).unwrap();
        let tcp = ws.frame_pose(m, m.default_tool()).unwrap();
        let expected = Vector3::new(0.088, 0.0, 0.333 + 0.316 + 0.384 - 0.107 - 0.1034);
        assert!((tcp.pos - expected).amax() < 1e-15, "{}", tcp.pos);
        // The quarter turns about x round to about 1e-16 per joint.
        assert!((tcp.rot * Vector3::z() + Vector3::z()).amax() < 1e-14);
    }
}
