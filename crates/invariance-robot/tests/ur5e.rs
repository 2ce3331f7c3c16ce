//! The shipped UR5e (`robots/ur5e/ur5e.urdf`, written by `robots/ur5e/make_ur5e.py`)
//! against its published Denavit-Hartenberg table: the tool flange is the product of
//! the DH transforms `Rz(q) Tz(d) Tx(a) Rx(α)`, and each link's centre of mass is the
//! published one (given in the DH frames) carried by that product. (Against Pinocchio:
//! `python/tests/test_robot_corpus.py`.)

mod common;

use invariance_robot::{Model, Workspace};
use nalgebra::{Matrix4, Vector3, Vector4};
use std::f64::consts::FRAC_PI_2;

const D: [f64; 6] = [0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996];
const A: [f64; 6] = [0.0, -0.425, -0.3922, 0.0, 0.0, 0.0];
const ALPHA: [f64; 6] = [FRAC_PI_2, 0.0, 0.0, FRAC_PI_2, -FRAC_PI_2, 0.0];
const MASS: [f64; 6] = [3.761, 8.058, 2.846, 1.37, 1.3, 0.365];
const COM: [[f64; 3]; 6] = [
    [0.0, -0.02561, 0.00193],
    [0.2125, 0.0, 0.11336],
    [0.15, 0.0, 0.0265],
    [0.0, -0.0018, 0.01634],
    [0.0, 0.0018, 0.01634],
    [0.0, 0.0, -0.001159],
];

fn dh(q: f64, d: f64, a: f64, alpha: f64) -> Matrix4<f64> {
    let (cq, sq) = (q.cos(), q.sin());
    let (ca, sa) = (alpha.cos(), alpha.sin());
    Matrix4::new(
        cq,
        -sq * ca,
        sq * sa,
        a * cq,
        sq,
        cq * ca,
        -cq * sa,
        a * sq,
        0.0,
        sa,
        ca,
        d,
        0.0,
        0.0,
        0.0,
        1.0,
    )
}

fn model() -> Model {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/ur5e/ur5e.urdf");
    Model::from_urdf_file(path).unwrap()
}

#[test]
fn the_flange_and_the_centres_of_mass_follow_the_dh_table() {
    let model = model();
    assert_eq!(model.dof(), 6);
    assert_eq!(model.frame(model.default_tool()).unwrap().name, "tool0");
    let mut ws = Workspace::new(&model);
    let mut rng = common::Rng::new(6);
    for _ in 0..20 {
        let q = rng.vector(6, 3.0);
        ws.update_kinematics(&model, &q, &[0.0; 6]).unwrap();
        let mut t = Matrix4::identity();
        for i in 0..6 {
            t *= dh(q[i], D[i], A[i], ALPHA[i]);
            // Body i + 1 carries link i's centre of mass.
            let c = t * Vector4::new(COM[i][0], COM[i][1], COM[i][2], 1.0);
            let body = &model.bodies()[i + 1];
            let ours = ws
                .body_pose(i + 1)
                .unwrap()
                .point_to_parent(&body.inertia.com());
            assert!(
                (ours - c.xyz()).amax() < 1e-14,
                "link {i}: {ours} vs {}",
                c.xyz()
            );
            assert_eq!(body.inertia.mass, MASS[i]);
        }
        let tool = ws.frame_pose(&model, model.default_tool()).unwrap();
        let dh_pos = Vector3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)]);
        assert!((tool.pos - dh_pos).amax() < 1e-14);
        assert!((tool.rot - t.fixed_view::<3, 3>(0, 0)).amax() < 1e-14);
    }
    let efforts = model.effort_box().upper;
    assert_eq!(efforts, [150.0, 150.0, 150.0, 28.0, 28.0, 28.0]);
}
