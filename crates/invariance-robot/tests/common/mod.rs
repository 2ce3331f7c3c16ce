//! Shared by the behaviour tests: the shipped Panda, a seeded generator and finite
//! differences of forward kinematics.
#![allow(dead_code)]

use invariance_robot::{FrameId, Model, Workspace};
use nalgebra::{Matrix3, Matrix6xX, Vector3, Vector6};

pub fn panda_path() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../robots/panda/panda-placeholder-inertia.urdf")
}

pub fn panda() -> Model {
    Model::from_urdf_file(panda_path()).expect("the shipped Panda loads")
}

/// SplitMix64: a small seeded generator, so the tests draw the same states every run.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }

    pub fn vector(&mut self, n: usize, scale: f64) -> Vec<f64> {
        (0..n).map(|_| self.uniform(-scale, scale)).collect()
    }
}

/// The pose (rotation, position) of `point` on `frame` at `q`.
pub fn point_pose(
    model: &Model,
    q: &[f64],
    frame: FrameId,
    point: &Vector3<f64>,
) -> (Matrix3<f64>, Vector3<f64>) {
    let mut ws = Workspace::new(model);
    ws.update_kinematics(model, q, &vec![0.0; model.dof()])
        .unwrap();
    let pose = ws.frame_pose(model, frame).unwrap();
    (pose.rot, pose.point_to_parent(point))
}

/// The `[linear; angular]` Jacobian by central differences of forward kinematics.
pub fn jacobian_by_differences(
    model: &Model,
    q: &[f64],
    frame: FrameId,
    point: &Vector3<f64>,
    h: f64,
) -> Matrix6xX<f64> {
    let n = model.dof();
    let (r0, _) = point_pose(model, q, frame, point);
    let mut j = Matrix6xX::zeros(n);
    for k in 0..n {
        let mut qp = q.to_vec();
        let mut qm = q.to_vec();
        qp[k] += h;
        qm[k] -= h;
        let (rp, xp) = point_pose(model, &qp, frame, point);
        let (rm, xm) = point_pose(model, &qm, frame, point);
        let lin = (xp - xm) / (2.0 * h);
        // dR/dq R^T = omega x
        let w = (rp - rm) / (2.0 * h) * r0.transpose();
        let ang = Vector3::new(
            w[(2, 1)] - w[(1, 2)],
            w[(0, 2)] - w[(2, 0)],
            w[(1, 0)] - w[(0, 1)],
        ) * 0.5;
        j.fixed_view_mut::<3, 1>(0, k).copy_from(&lin);
        j.fixed_view_mut::<3, 1>(3, k).copy_from(&ang);
    }
    j
}

/// `J' q'` by central differences of `J(q + t q') q'` in `t`.
pub fn jdot_qdot_by_differences(
    model: &Model,
    q: &[f64],
    qd: &[f64],
    frame: FrameId,
    point: &Vector3<f64>,
    h: f64,
) -> Vector6<f64> {
    let n = model.dof();
    let mut ws = Workspace::new(model);
    let mut jac = |t: f64| {
        let qt: Vec<f64> = q.iter().zip(qd).map(|(q, v)| q + t * v).collect();
        ws.update_kinematics(model, &qt, &vec![0.0; n]).unwrap();
        let mut j = Matrix6xX::zeros(n);
        ws.point_jacobian(model, frame, point, &mut j).unwrap();
        j * nalgebra::DVector::from_column_slice(qd)
    };
    let jp = jac(h);
    let jm = jac(-h);
    let d = (jp - jm) / (2.0 * h);
    Vector6::from_iterator(d.iter().copied())
}
