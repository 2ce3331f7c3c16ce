//! The unactuated, undamped Panda under gravity conserves `T + V`: RK4 at 1e-4 s over
//! 10 s (1e5 steps, 4e5 forward-dynamics evaluations) must keep the relative energy drift
//! `max_t |E(t) − E(0)| / |E(0)|` below 1e-6 (measured: about 1e-12). An error that does
//! work breaks this by orders of magnitude (scaling the velocity-product acceleration
//! `v ×m S q'` by 0.9 gives a drift of 0.84). Dropping the gyroscopic force `v ×* I v`
//! does no work (`v · (v ×* I v) = 0`) and passes here; the closed-form and Pinocchio
//! tests catch that one.

mod common;

use invariance_robot::{Model, Workspace};

fn energy(model: &Model, ws: &mut Workspace, q: &[f64], qd: &[f64]) -> f64 {
    ws.update_kinematics(model, q, qd).unwrap();
    ws.kinetic_energy(model).unwrap() + ws.potential_energy(model).unwrap()
}

#[test]
fn free_motion_conserves_energy() {
    let model = common::panda();
    let n = model.dof();
    let mut ws = Workspace::new(&model);
    let tau = vec![0.0; n];
    let mut q = vec![0.3, -0.6, 0.4, -1.9, 0.2, 1.4, -0.5];
    let mut qd = vec![0.8, -0.5, 1.0, 0.6, -1.2, 0.9, 1.5];
    let e0 = energy(&model, &mut ws, &q, &qd);
    assert!(e0.abs() > 10.0, "a reference energy far from zero: {e0}");
    let dt = 1e-4;
    let steps = 100_000;
    let mut k = [[0.0; 7]; 8]; // (dq, dqd) for the four stages
    let mut qs = vec![0.0; n];
    let mut vs = vec![0.0; n];
    let mut acc = vec![0.0; n];
    let mut worst: f64 = 0.0;
    for step in 0..steps {
        for stage in 0..4 {
            let c = [0.0, 0.5, 0.5, 1.0][stage] * dt;
            for i in 0..n {
                let (dq, dv) = if stage == 0 {
                    (0.0, 0.0)
                } else {
                    (k[2 * stage - 2][i], k[2 * stage - 1][i])
                };
                qs[i] = q[i] + c * dq;
                vs[i] = qd[i] + c * dv;
            }
            ws.update(&model, &qs, &vs).unwrap();
            ws.forward_dynamics(&tau, &mut acc).unwrap();
            k[2 * stage].copy_from_slice(&vs);
            k[2 * stage + 1].copy_from_slice(&acc);
        }
        for i in 0..n {
            q[i] += dt / 6.0 * (k[0][i] + 2.0 * k[2][i] + 2.0 * k[4][i] + k[6][i]);
            qd[i] += dt / 6.0 * (k[1][i] + 2.0 * k[3][i] + 2.0 * k[5][i] + k[7][i]);
        }
        if step % 100 == 99 {
            let drift = (energy(&model, &mut ws, &q, &qd) - e0).abs() / e0.abs();
            worst = worst.max(drift);
        }
    }
    let moved: f64 = q.iter().map(|x| x.abs()).sum();
    assert!(moved.is_finite());
    println!("E0 = {e0} J, max relative drift over 10 s = {worst:e}");
    assert!(worst < 1e-6, "relative energy drift {worst:e}");
}
