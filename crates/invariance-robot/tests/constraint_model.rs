//! `RobotConstraints` on the shipped Panda against an independent computation: every
//! constraint's `h` evaluated directly from forward kinematics along the exact motion
//! (RK4 of `q'' = M^-1 (tau - c - g)`), its derivatives by central differences, and
//! `y^(r) = a^T tau + b` checked for two torques (SPEC 1, eq. (8)). Then the novel law
//! keeps a tool-point plane in closed loop, and a sample allocates nothing.

mod common;

use invariance_control::{
    ChatteringReductionLaw, ConstraintModel, InvarianceFilter, LinkSphere, ObstacleSphere,
    RobotConstraint, RobotConstraints,
};
use invariance_robot::{
    link_index, with_joint_position_limits, with_joint_velocity_limits, Model, Workspace,
};
use nalgebra::{Matrix6xX, Vector3};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = COUNTING.try_with(|on| {
            if on.get() {
                let _ = COUNT.try_with(|c| c.set(c.get() + 1));
            }
        });
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = COUNTING.try_with(|on| {
            if on.get() {
                let _ = COUNT.try_with(|c| c.set(c.get() + 1));
            }
        });
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn counted<T>(f: impl FnOnce() -> T) -> (T, usize) {
    COUNT.with(|c| c.set(0));
    COUNTING.with(|on| on.set(true));
    let result = f();
    COUNTING.with(|on| on.set(false));
    (result, COUNT.with(|c| c.get()))
}

/// Every constraint kind on the Panda: URDF joint limits, a plane and a box on the
/// tool point, keep-out spheres on two links, an orientation cone on the hand.
fn all_kinds(model: &Model) -> RobotConstraints<Model> {
    let tool = model.default_tool().index();
    let link5 = link_index(model, "panda_link5").unwrap();
    let link7 = link_index(model, "panda_link7").unwrap();
    let hand = link_index(model, "panda_hand").unwrap();
    let set = RobotConstraints::new(model.clone()).unwrap();
    let set = with_joint_position_limits(set, model, -5.0, 0.0).unwrap();
    with_joint_velocity_limits(set, model, -20.0, 1.0)
        .unwrap()
        .with_plane(tool, [0.01, -0.02, 0.03], [1.0, 0.5, -0.2], 0.4, -5.0)
        .unwrap()
        .with_box(tool, [0.0; 3], [-0.8, -0.8, 0.05], [0.8, 0.8, 1.2], -5.0)
        .unwrap()
        .with_keep_out_sphere(
            LinkSphere {
                link: link5,
                center: [0.0, 0.05, -0.1],
                radius: 0.08,
            },
            ObstacleSphere {
                center: [0.4, 0.2, 0.5],
                radius: 0.1,
            },
            -5.0,
        )
        .unwrap()
        .with_keep_out_sphere(
            LinkSphere {
                link: link7,
                center: [0.0; 3],
                radius: 0.1,
            },
            ObstacleSphere {
                center: [-0.3, 0.3, 0.7],
                radius: 0.05,
            },
            -5.0,
        )
        .unwrap()
        .with_orientation_cone(hand, [0.0, 0.0, 1.0], [0.0, 0.3, -1.0], 0.6, -5.0)
        .unwrap()
}

/// `h` (or `y` for a velocity limit) straight from forward kinematics at `(q, q')`.
fn output(
    model: &Model,
    ws: &mut Workspace,
    constraint: &RobotConstraint,
    q: &[f64],
    qd: &[f64],
) -> f64 {
    ws.update_kinematics(model, q, qd).unwrap();
    let frame = |link: usize| model.frames()[link].name.clone();
    let position = |ws: &Workspace, link: usize, p: &[f64; 3]| {
        let id = model.frame_id(&frame(link)).unwrap();
        ws.point_position(model, id, &Vector3::from(*p)).unwrap()
    };
    match *constraint {
        RobotConstraint::Plane {
            link,
            point,
            normal,
            offset,
        } => Vector3::from(normal).dot(&position(ws, link, &point)) - offset,
        RobotConstraint::KeepOutSphere {
            link,
            center,
            radius,
            obstacle_center,
            obstacle_radius,
        } => {
            radius + obstacle_radius
                - (position(ws, link, &center) - Vector3::from(obstacle_center)).norm()
        }
        RobotConstraint::JointPosition { joint, limit, sign } => sign * (q[joint] - limit),
        RobotConstraint::JointVelocity { joint, limit, sign } => sign * qd[joint] - limit,
        RobotConstraint::OrientationCone {
            link,
            axis,
            direction,
            cos_angle,
        } => {
            let id = model.frame_id(&frame(link)).unwrap();
            let w = ws.frame_pose(model, id).unwrap().rot * Vector3::from(axis);
            cos_angle - Vector3::from(direction).dot(&w)
        }
    }
}

/// RK4 of the robot dynamics under constant `tau` over `duration` (may be negative).
fn integrate(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    duration: f64,
    steps: usize,
) -> (Vec<f64>, Vec<f64>) {
    let n = q.len();
    let h = duration / steps as f64;
    let mut x: Vec<f64> = q.iter().chain(qd).copied().collect();
    let mut f = |x: &[f64]| -> Vec<f64> {
        ws.update(model, &x[..n], &x[n..]).unwrap();
        let mut qdd = vec![0.0; n];
        ws.forward_dynamics(tau, &mut qdd).unwrap();
        x[n..].iter().copied().chain(qdd).collect()
    };
    for _ in 0..steps {
        let k1 = f(&x);
        let x2: Vec<f64> = x.iter().zip(&k1).map(|(x, k)| x + 0.5 * h * k).collect();
        let k2 = f(&x2);
        let x3: Vec<f64> = x.iter().zip(&k2).map(|(x, k)| x + 0.5 * h * k).collect();
        let k3 = f(&x3);
        let x4: Vec<f64> = x.iter().zip(&k3).map(|(x, k)| x + h * k).collect();
        let k4 = f(&x4);
        for i in 0..2 * n {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    let (q, qd) = x.split_at(n);
    (q.to_vec(), qd.to_vec())
}

fn random_state(model: &Model, rng: &mut common::Rng) -> Vec<f64> {
    let mut x: Vec<f64> = model
        .joints()
        .iter()
        .map(|j| rng.uniform(j.limits.lower + 0.2, j.limits.upper - 0.2))
        .collect();
    x.extend(rng.vector(model.dof(), 1.0));
    x
}

#[test]
fn outputs_match_finite_differences_along_the_exact_motion() {
    let model = common::panda();
    let n = model.dof();
    let constraints = all_kinds(&model);
    assert_eq!(constraints.constraints().len(), 14 + 14 + 1 + 6 + 2 + 1);
    let mut out = constraints.outputs().unwrap();
    let mut data = constraints.new_data();
    let mut ws = Workspace::new(&model);
    let mut rng = common::Rng::new(41);
    let delta = 2e-4;
    let mut worst = [0.0_f64; 3];
    for _ in 0..6 {
        let x = random_state(&model, &mut rng);
        let (q, qd) = x.split_at(n);
        constraints.evaluate(&x, &mut data, &mut out).unwrap();
        let torques = [vec![0.0; n], rng.vector(n, 20.0)];
        for tau in &torques {
            let (qf, qdf) = integrate(&model, &mut ws, q, qd, tau, delta, 20);
            let (qb, qdb) = integrate(&model, &mut ws, q, qd, tau, -delta, 20);
            for (i, c) in constraints.constraints().iter().enumerate() {
                let h0 = output(&model, &mut ws, c, q, qd);
                let hf = output(&model, &mut ws, c, &qf, &qdf);
                let hb = output(&model, &mut ws, c, &qb, &qdb);
                let xi = out.xi(i);
                let z = out.pseudo_input(i, tau);
                let d1 = (hf - hb) / (2.0 * delta);
                let d2 = (hf - 2.0 * h0 + hb) / (delta * delta);
                let e0 = (xi[0] - h0).abs();
                assert!(e0 < 1e-12, "constraint {i} {c:?}: y {} vs {h0}", xi[0]);
                worst[0] = worst[0].max(e0);
                if xi.len() == 2 {
                    let e1 = (xi[1] - d1).abs() / (1.0 + d1.abs());
                    let e2 = (z - d2).abs() / (1.0 + d2.abs());
                    assert!(e1 < 1e-5, "constraint {i} {c:?}: y' {} vs {d1}", xi[1]);
                    assert!(e2 < 1e-4, "constraint {i} {c:?}: y'' {z} vs {d2}");
                    worst[1] = worst[1].max(e1);
                    worst[2] = worst[2].max(e2);
                } else {
                    let e2 = (z - d1).abs() / (1.0 + d1.abs());
                    assert!(e2 < 1e-5, "constraint {i} {c:?}: y' {z} vs {d1}");
                    worst[2] = worst[2].max(e2);
                }
            }
        }
    }
    println!(
        "worst errors: y {:.1e}, y' {:.1e}, y^(r) {:.1e}",
        worst[0], worst[1], worst[2]
    );
}

#[test]
fn invalid_constraints_are_typed_errors() {
    let model = common::panda();
    let c = || RobotConstraints::new(model.clone()).unwrap();
    let tool = model.default_tool().index();
    let links = model.frames().len();
    assert!(c()
        .with_plane(links, [0.0; 3], [1.0, 0.0, 0.0], 0.0, -1.0)
        .is_err());
    assert!(c().with_plane(tool, [0.0; 3], [0.0; 3], 0.0, -1.0).is_err());
    assert!(c()
        .with_plane(tool, [f64::NAN, 0.0, 0.0], [1.0, 0.0, 0.0], 0.0, -1.0)
        .is_err());
    assert!(c()
        .with_plane(tool, [0.0; 3], [1.0, 0.0, 0.0], 0.0, 1.0)
        .is_err());
    // A point (radius 0, the tool centre point) is a sphere too.
    assert!(c()
        .with_keep_out_sphere(
            LinkSphere {
                link: tool,
                center: [0.0; 3],
                radius: 0.0
            },
            ObstacleSphere {
                center: [1.0; 3],
                radius: 0.1
            },
            -1.0
        )
        .is_ok());
    assert!(c()
        .with_keep_out_sphere(
            LinkSphere {
                link: tool,
                center: [0.0; 3],
                radius: 0.1
            },
            ObstacleSphere {
                center: [1.0; 3],
                radius: -0.1
            },
            -1.0
        )
        .is_err());
    assert!(c().with_joint_position_limits(7, -1.0, 1.0, -1.0).is_err());
    assert!(c().with_joint_position_limits(0, 1.0, 1.0, -1.0).is_err());
    assert!(c().with_joint_velocity_limit(0, 0.0, -1.0).is_err());
    assert!(c()
        .with_orientation_cone(tool, [0.0, 0.0, 1.0], [0.0, 0.0, 1.0], 0.0, -1.0)
        .is_err());
    assert!(c()
        .with_orientation_cone(
            tool,
            [0.0, 0.0, 1.0],
            [0.0, 0.0, 1.0],
            std::f64::consts::PI,
            -1.0
        )
        .is_err());
    assert!(c()
        .with_box(tool, [0.0; 3], [0.0, 0.0, 1.0], [1.0, 1.0, 1.0], -1.0)
        .is_err());
    let model_ok = all_kinds(&model);
    let mut out = model_ok.outputs().unwrap();
    let mut data = model_ok.new_data();
    assert!(model_ok.evaluate(&[0.0; 13], &mut data, &mut out).is_err());
    let mut x = vec![0.0; 14];
    x[3] = f64::INFINITY;
    assert!(model_ok.evaluate(&x, &mut data, &mut out).is_err());
}

#[test]
fn evaluation_does_not_allocate() {
    let model = common::panda();
    let constraints = all_kinds(&model);
    let mut out = constraints.outputs().unwrap();
    let mut data = constraints.new_data();
    let mut rng = common::Rng::new(5);
    let states: Vec<Vec<f64>> = (0..50).map(|_| random_state(&model, &mut rng)).collect();
    let (checksum, allocations) = counted(|| {
        let mut s = 0.0;
        for x in &states {
            constraints.evaluate(x, &mut data, &mut out).unwrap();
            s += out.b(0);
        }
        s
    });
    assert!(checksum.is_finite());
    assert_eq!(allocations, 0);
}

/// The tool point pushed through the plane `x <= x_0 + 0.05` by a Cartesian PD with
/// gravity and bias compensation; torque held over each sample, RK4 sub-steps.
fn closed_loop(filtered: bool) -> (f64, f64, usize, usize) {
    let model = common::panda();
    let n = model.dof();
    let tool_id = model.default_tool();
    let tool = tool_id.index();
    let q0 = [0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8];
    let mut ws = Workspace::new(&model);
    ws.update(&model, &q0, &[0.0; 7]).unwrap();
    let p0 = ws
        .point_position(&model, tool_id, &Vector3::zeros())
        .unwrap();
    let wall = p0.x + 0.05;
    let target = p0 + Vector3::new(0.3, 0.0, 0.0);
    let constraints = RobotConstraints::new(model.clone())
        .unwrap()
        .with_plane(tool, [0.0; 3], [1.0, 0.0, 0.0], wall, -5.0)
        .unwrap();
    let mut filter = InvarianceFilter::new(constraints, ChatteringReductionLaw::new()).unwrap();
    let (period, substeps, samples) = (1e-3, 4, 1500);
    let mut x: Vec<f64> = q0.iter().copied().chain([0.0; 7]).collect();
    let mut jacobian = Matrix6xX::zeros(n);
    let mut tau_no = vec![0.0; n];
    let mut tau = vec![0.0; n];
    let (mut at_samples, mut between) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    let (mut active, mut allocations) = (0, 0);
    for _ in 0..samples {
        ws.update(&model, &x[..n], &x[n..]).unwrap();
        let p = ws
            .point_position(&model, tool_id, &Vector3::zeros())
            .unwrap();
        at_samples = at_samples.max(p.x - wall);
        ws.point_jacobian(&model, tool_id, &Vector3::zeros(), &mut jacobian)
            .unwrap();
        let qd = nalgebra::DVector::from_column_slice(&x[n..]);
        let v = jacobian.fixed_rows::<3>(0) * &qd;
        let force = 400.0 * (target - p) - 40.0 * v;
        let joint = jacobian.fixed_rows::<3>(0).transpose() * force - 5.0 * &qd;
        for (t, (j, b)) in tau_no.iter_mut().zip(joint.iter().zip(ws.bias().unwrap())) {
            *t = j + b;
        }
        if filtered {
            let (report, count) = counted(|| {
                filter
                    .step_into(&x, &tau_no, period, &mut tau)
                    .map(|r| !r.active().is_empty())
            });
            allocations += count;
            active += usize::from(report.unwrap());
        } else {
            tau.copy_from_slice(&tau_no);
        }
        let h = period / substeps as f64;
        for _ in 0..substeps {
            let (q, qd) = integrate(&model, &mut ws, &x[..n], &x[n..], &tau, h, 1);
            x[..n].copy_from_slice(&q);
            x[n..].copy_from_slice(&qd);
            ws.update_kinematics(&model, &x[..n], &x[n..]).unwrap();
            let p = ws
                .point_position(&model, tool_id, &Vector3::zeros())
                .unwrap();
            between = between.max(p.x - wall);
        }
    }
    (at_samples, between, active, allocations)
}

#[test]
fn novel_law_keeps_a_tool_point_plane_in_closed_loop() {
    let (nominal, _, _, _) = closed_loop(false);
    assert!(
        nominal > 0.05,
        "the nominal must cross the plane: {nominal}"
    );
    let (at_samples, between, active, allocations) = closed_loop(true);
    println!(
        "plane: nominal overshoot {nominal:.3e} m; filtered max h at samples {at_samples:.3e} m, \
         between samples (RK4 sub-steps) {between:.3e} m; active samples {active}"
    );
    assert!(active > 0);
    assert!(at_samples <= 1e-9, "violation at the samples: {at_samples}");
    assert_eq!(allocations, 0, "filter steps allocated");
}
