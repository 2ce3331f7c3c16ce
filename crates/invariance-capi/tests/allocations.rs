//! The C API's real-time path allocates nothing: with the counting global
//! allocator of `invariance-fixtures`, the allocations made on this thread by the
//! step functions, the report accessors and the robot queries are counted over
//! closed loops that visit samples with no, one and two active constraints and,
//! on the Panda, the law's QP fallback (SPEC 4.1, on the dense QP of SPEC 6a.1):
//! every sample is counted.

mod common;

use std::ptr;

use common::*;
use invariance_capi::filter::*;
use invariance_capi::law::*;
use invariance_capi::report::*;
use invariance_capi::robot::*;
use invariance_fixtures::allocations;
use invariance_fixtures::paper::{MASS, START, T_A};

invariance_fixtures::install_counting_allocator!();

/// Reads every part of the report, as a logging loop would.
fn read_report(
    view: *const IcReport,
    indices: &mut [usize],
    values: &mut [f64],
    cases: &mut [IcCase],
) -> usize {
    let mut count = 0;
    let mut flag = false;
    let mut source = IcCommandSource::PassThrough;
    let mut label = ptr::null();
    // SAFETY: a live view, buffers of the stated lengths.
    unsafe {
        ok(ic_report_active(
            view,
            indices.as_mut_ptr(),
            indices.len(),
            &mut count,
        ));
        let active = count;
        ok(ic_report_unenforced(
            view,
            indices.as_mut_ptr(),
            indices.len(),
            &mut count,
        ));
        ok(ic_report_cases(view, cases.as_mut_ptr(), cases.len()));
        ok(ic_report_case_label(view, 0, &mut label));
        ok(ic_report_targets(view, values.as_mut_ptr(), values.len()));
        ok(ic_report_nominal_pseudo_inputs(
            view,
            values.as_mut_ptr(),
            values.len(),
        ));
        ok(ic_report_shortfall(view, values.as_mut_ptr(), values.len()));
        ok(ic_report_command_source(view, &mut source));
        ok(ic_report_guarantee_holds(view, &mut flag));
        let mut losses = [IcGuaranteeLoss::None; 64];
        let rows = cases.len().min(losses.len());
        ok(ic_report_guarantee_loss(view, losses.as_mut_ptr(), rows));
        ok(ic_report_input_saturated(view, &mut flag));
        active
    }
}

#[test]
fn the_paper_plant_loop_through_the_c_api_allocates_nothing() {
    use invariance_fixtures::paper::PLANES;
    let set = paper_constraints();
    for name in ["novel", "standard", "euler", "smooth"] {
        let law = law(name);
        let filter = filter(set, law, &[]);
        let degrees = [2_usize; 4];
        let mut outputs_filter = ptr::null_mut();
        // SAFETY: valid arguments.
        ok(unsafe {
            ic_output_filter_new(3, degrees.as_ptr(), 4, &-18.0, 1, law, &mut outputs_filter)
        });
        let (mut xi, mut a, b) = ([0.0; 8], [0.0; 12], [0.0; 4]);
        let (mut h, mut u_outputs) = ([0.0; 4], [0.0; 3]);
        let mut x = START;
        let target = [0.80, 0.45, 0.0];
        let (mut u_no, mut u) = ([0.0; 3], [0.0; 3]);
        let (mut indices, mut values, mut cases) = ([0; 4], [0.0; 4], [IcCase::None; 4]);
        let (mut count, mut most_active) = (0, 0);
        for _ in 0..3000 {
            for k in 0..3 {
                u_no[k] = 600.0 * (target[k] - x[k]) - 80.0 * x[3 + k];
            }
            let before = allocations();
            // SAFETY: live handles, buffers of the stated lengths.
            let status = unsafe {
                ic_filter_step_at(
                    filter,
                    0.0,
                    x.as_ptr(),
                    6,
                    u_no.as_ptr(),
                    3,
                    T_A,
                    u.as_mut_ptr(),
                    3,
                )
            };
            let view = report(filter);
            let active = read_report(view, &mut indices, &mut values, &mut cases);
            // The output filter on the same outputs: xi = (n^T q + d, n^T q'),
            // a = n / M, b = 0.
            for (i, (n, d)) in PLANES.iter().enumerate() {
                xi[2 * i] = n[0] * x[0] + n[1] * x[1] + n[2] * x[2] + d;
                xi[2 * i + 1] = n[0] * x[3] + n[1] * x[4] + n[2] * x[5];
                for k in 0..3 {
                    a[3 * i + k] = n[k] / MASS;
                }
            }
            // SAFETY: as above.
            let outputs_status = unsafe {
                ok(ic_filter_constraint_values(filter, h.as_mut_ptr(), 4));
                ic_output_filter_step(
                    outputs_filter,
                    xi.as_ptr(),
                    8,
                    a.as_ptr(),
                    12,
                    b.as_ptr(),
                    4,
                    u_no.as_ptr(),
                    3,
                    T_A,
                    u_outputs.as_mut_ptr(),
                    3,
                )
            };
            count += allocations() - before;
            ok(status);
            ok(outputs_status);
            assert!(
                u.iter()
                    .zip(&u_outputs)
                    .all(|(p, q)| (p - q).abs() <= 1e-9 * (1.0 + p.abs())),
                "{name}: the output filter gives the state filter's command"
            );
            assert!((h[2] - (x[0] - 0.70)).abs() < 1e-15, "the wall's value");
            most_active = most_active.max(active);
            for k in 0..3 {
                let acceleration = u[k] / MASS;
                x[k] += T_A * x[3 + k] + 0.5 * T_A * T_A * acceleration;
                x[3 + k] += T_A * acceleration;
            }
        }
        assert_eq!(count, 0, "{name}: allocations in 3000 samples");
        assert_eq!(most_active, 2, "{name}: the loop reaches the corner");
        // SAFETY: live handles.
        unsafe {
            ic_output_filter_free(outputs_filter);
            ic_filter_free(filter);
            ic_law_free(law);
        }
    }
    // SAFETY: a live handle.
    unsafe { invariance_capi::constraints::ic_constraints_free(set) };
}

#[test]
fn the_panda_loop_through_the_c_api_allocates_nothing() {
    use invariance_capi::constraints::*;
    let robot = robot(&panda_path());
    let hand = link(robot, "panda_hand");
    let mut set = ptr::null_mut();
    // SAFETY: valid arguments.
    unsafe {
        ok(ic_constraints_robot(robot, &mut set));
        ok(ic_constraints_add_urdf_joint_limits(set, -5.0, 0.0));
        ok(ic_constraints_add_urdf_velocity_limits(set, -20.0, 1.0));
        // The hand may not go below z = 0.45 m nor into a ball in front of it.
        ok(ic_constraints_add_plane(
            set,
            hand,
            vec3(0.0, 0.0, 0.0),
            vec3(0.0, 0.0, -1.0),
            -0.45,
            -10.0,
        ));
        ok(ic_constraints_add_keep_out_sphere(
            set,
            hand,
            vec3(0.0, 0.0, 0.0),
            0.05,
            vec3(0.45, 0.0, 0.75),
            0.05,
            -10.0,
        ));
    }
    let law = law("novel");
    let filter = filter(set, law, &[]);
    let n = 7;
    let mut q = [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8];
    let mut qd = [0.0; 7];
    let (mut tau_no, mut tau, mut qdd, mut bias) = ([0.0; 7], [0.0; 7], [0.0; 7], [0.0; 7]);
    let mut mass = [0.0; 49];
    let mut jacobian = [0.0; 42];
    let (mut position, mut rotation) = ([0.0; 3], [0.0; 9]);
    let mut x = [0.0; 14];
    let (mut indices, mut values, mut cases) = (vec![0; 64], vec![0.0; 64], vec![IcCase::None; 64]);
    let mut rows = 0;
    // SAFETY: a live handle.
    ok(unsafe { ic_constraints_count(set, &mut rows) });
    let (values, cases) = (&mut values[..rows], &mut cases[..rows]);
    let (mut count, mut corrected, mut fallback) = (0, 0, 0);
    for k in 0..1500 {
        let before = allocations();
        // SAFETY: live handles, buffers of the stated lengths.
        unsafe {
            ok(ic_robot_update(robot, q.as_ptr(), n, qd.as_ptr(), n));
            ok(ic_robot_frame_pose(
                robot,
                hand,
                position.as_mut_ptr(),
                3,
                rotation.as_mut_ptr(),
                9,
            ));
            ok(ic_robot_point_jacobian(
                robot,
                hand,
                vec3(0.0, 0.0, 0.0),
                jacobian.as_mut_ptr(),
                42,
            ));
            ok(ic_robot_mass_matrix(robot, mass.as_mut_ptr(), 49));
            ok(ic_robot_bias(robot, bias.as_mut_ptr(), n));
            ok(ic_robot_point_position(
                robot,
                hand,
                vec3(0.0, 0.0, 0.1),
                position.as_mut_ptr(),
                3,
            ));
            // Gravity compensation and a push of the hand down and forward
            // through J^T f: the plane and the ball stop it.
            for j in 0..n {
                let push = 30.0 * jacobian[j] - 40.0 * jacobian[2 * n + j];
                tau_no[j] = bias[j] + push - 5.0 * qd[j];
            }
            x[..n].copy_from_slice(&q);
            x[n..].copy_from_slice(&qd);
            ok(ic_filter_step(
                filter,
                x.as_ptr(),
                14,
                tau_no.as_ptr(),
                n,
                T_A,
                tau.as_mut_ptr(),
                n,
            ));
            corrected += usize::from(read_report(report(filter), &mut indices, values, cases) > 0);
            ok(ic_robot_forward_dynamics(
                robot,
                tau.as_ptr(),
                n,
                qdd.as_mut_ptr(),
                n,
            ));
        }
        let made = allocations() - before;
        let mut source = IcCommandSource::PassThrough;
        // SAFETY: a live view.
        ok(unsafe { ic_report_command_source(report(filter), &mut source) });
        // Every path allocates nothing, the QP fallback of SPEC 4.1 (more active
        // rows than independent directions, on the dense QP of SPEC 6a.1)
        // included; the count of its samples shows the loop reaches it.
        count += made;
        if !matches!(
            source,
            IcCommandSource::PassThrough | IcCommandSource::PseudoInverse
        ) {
            fallback += 1;
        }
        for j in 0..n {
            qd[j] += T_A * qdd[j];
            q[j] += T_A * qd[j];
        }
        assert!(q.iter().all(|v| v.is_finite()), "sample {k}");
    }
    assert_eq!(
        count, 0,
        "allocations in the 1500 samples ({fallback} of them on the QP fallback)"
    );
    assert!(fallback > 0, "the loop must reach the QP fallback");
    assert!(
        corrected > 100,
        "the loop must meet the constraints: {corrected} corrected samples"
    );
    // SAFETY: live handles.
    unsafe {
        ic_filter_free(filter);
        ic_law_free(law);
        ic_constraints_free(set);
        ic_robot_free(robot);
    }
}
