//! After `Workspace::new`, a full evaluation allocates nothing: update (kinematics, CRBA,
//! Cholesky, bias), Jacobians, `J' q'`, inverse and forward dynamics, gravity torques and
//! in-place solves, counted by a global allocator on this thread.

mod common;

use invariance_robot::Workspace;
use nalgebra::{DMatrix, Matrix6xX, Vector3};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

#[test]
fn evaluations_do_not_allocate() {
    let model = common::panda();
    let n = model.dof();
    let tool = model.default_tool();
    let hand = model.frame_id("panda_hand").unwrap();
    let mut ws = Workspace::new(&model);
    let mut rng = common::Rng::new(9);
    let states: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = (0..50)
        .map(|_| (rng.vector(n, 2.0), rng.vector(n, 2.0), rng.vector(n, 4.0)))
        .collect();
    let mut jacobian = Matrix6xX::zeros(n);
    let mut rows = DMatrix::zeros(n, 200);
    let mut tau = vec![0.0; n];
    let mut qdd = vec![0.0; n];
    let point = Vector3::new(0.01, 0.02, 0.03);
    let before = allocations();
    let mut checksum = 0.0;
    for (q, qd, a) in &states {
        ws.update(&model, q, qd).unwrap();
        ws.point_jacobian(&model, tool, &point, &mut jacobian)
            .unwrap();
        checksum += ws.point_jdot_qdot(&model, hand, &point).unwrap()[0];
        checksum += ws.frame_pose(&model, tool).unwrap().pos.x;
        ws.inverse_dynamics(&model, a, &mut tau).unwrap();
        ws.forward_dynamics(&tau, &mut qdd).unwrap();
        ws.gravity_torques(&model, &mut tau).unwrap();
        // Jᵀ-like right-hand sides, copied entry by entry (a transposed view would allocate).
        for c in 0..rows.ncols() {
            for r in 0..n {
                rows[(r, c)] = jacobian[(c % 6, r)];
            }
        }
        ws.solve_mass_in_place(&mut rows).unwrap();
        ws.solve_factor_in_place(&mut rows).unwrap();
        checksum += rows[(0, 0)] + qdd[0];
    }
    let after = allocations();
    assert!(checksum.is_finite());
    assert_eq!(
        after - before,
        0,
        "allocations during {} evaluations",
        states.len()
    );
    // The counter does count: an allocation on this thread is seen.
    let v = std::hint::black_box(vec![1u8; 16]);
    assert!(allocations() > after && v.len() == 16);
}

#[test]
fn tree_evaluations_do_not_allocate() {
    // A tree with armature (the MJCF fixture: branches, a hand with two fingers).
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/mjcf/tree.xml");
    let model = invariance_robot::Model::from_mjcf_file(path).unwrap();
    let n = model.dof();
    let tool = model.default_tool();
    let mut ws = Workspace::new(&model);
    let mut rng = common::Rng::new(10);
    let states: Vec<(Vec<f64>, Vec<f64>)> = (0..20)
        .map(|_| (rng.vector(n, 0.5), rng.vector(n, 1.0)))
        .collect();
    let mut jacobian = Matrix6xX::zeros(n);
    let mut tau = vec![0.0; n];
    let mut qdd = vec![0.0; n];
    let point = Vector3::new(0.01, 0.0, 0.02);
    let before = allocations();
    let mut checksum = 0.0;
    for (q, qd) in &states {
        ws.update(&model, q, qd).unwrap();
        ws.point_jacobian(&model, tool, &point, &mut jacobian)
            .unwrap();
        checksum += ws.point_jdot_qdot(&model, tool, &point).unwrap()[1];
        ws.inverse_dynamics(&model, qd, &mut tau).unwrap();
        ws.forward_dynamics(&tau, &mut qdd).unwrap();
        ws.damping_torques(&model, &mut tau).unwrap();
        checksum += qdd[0] + tau[0];
    }
    assert!(checksum.is_finite());
    assert_eq!(allocations() - before, 0);
}
