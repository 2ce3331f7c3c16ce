//! The Panda per sample: one `update` (kinematics, `M(q)` by CRBA, its Cholesky factor,
//! the bias by RNEA), one point Jacobian, `J' q'`, and `M⁻¹ Jᵀ` for 6 and 300 right-hand
//! sides with the cached factor.

use criterion::{criterion_group, criterion_main, Criterion};
use invariance_robot::{Model, Workspace};
use nalgebra::{DMatrix, Matrix6xX, Vector3};
use std::hint::black_box;

fn panda() -> Model {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/panda/panda.urdf");
    match Model::from_urdf_file(path) {
        Ok(m) => m,
        Err(e) => panic!("the shipped Panda: {e}"),
    }
}

fn dynamics(c: &mut Criterion) {
    let model = panda();
    let n = model.dof();
    let mut ws = Workspace::new(&model);
    let q = [0.3, -0.6, 0.4, -1.9, 0.2, 1.4, -0.5];
    let qd = [0.8, -0.5, 1.0, 0.6, -1.2, 0.9, 1.5];
    let tool = model.default_tool();
    let point = Vector3::new(0.0, 0.0, 0.0);
    c.bench_function("panda update (kinematics + M + Cholesky + bias)", |b| {
        b.iter(|| ws.update(&model, black_box(&q), black_box(&qd)))
    });
    let _ = ws.update(&model, &q, &qd);
    let mut j = Matrix6xX::zeros(n);
    c.bench_function("panda point Jacobian", |b| {
        b.iter(|| ws.point_jacobian(&model, tool, black_box(&point), &mut j))
    });
    c.bench_function("panda point J' q'", |b| {
        b.iter(|| ws.point_jdot_qdot(&model, tool, black_box(&point)))
    });
    let mut tau = vec![0.0; n];
    let qdd = [0.1; 7];
    c.bench_function("panda inverse dynamics (RNEA)", |b| {
        b.iter(|| ws.inverse_dynamics(&model, black_box(&qdd), &mut tau))
    });
    for cols in [6usize, 300] {
        let rhs = DMatrix::from_fn(n, cols, |r, c| ((r * 7 + c) % 11) as f64 - 5.0);
        let mut x = rhs.clone();
        c.bench_function(&format!("panda M^-1 rhs, {cols} columns"), |b| {
            b.iter(|| {
                x.copy_from(&rhs);
                ws.solve_mass_in_place(&mut x)
            })
        });
    }
}

criterion_group!(benches, dynamics);
criterion_main!(benches);
