//! The C entry points against the Rust library they wrap: the same commands to the
//! last bit on the same inputs, the same reports, the robot's queries against the
//! robot crate and against identities of the dynamics, and every error path with
//! its status and message.

mod common;

use std::ffi::{CStr, CString};
use std::ptr;
use std::sync::Arc;

use common::*;
use invariance_capi::constraints::*;
use invariance_capi::filter::*;
use invariance_capi::law::*;
use invariance_capi::motion::*;
use invariance_capi::report::*;
use invariance_capi::robot::*;
use invariance_capi::*;
use invariance_control::{
    build_law, ChatteringReductionLaw, ConstraintModel, InputLimits, InvarianceFilter, LinkSphere,
    ObstacleSphere, OutputFilter, ParameterValue, PiecewisePolynomial, RobotConstraints,
    TightenedConstraints,
};
use invariance_fixtures::paper::{linear_model, samples_case_b, Sample, Variant, T_A};

/// The fixture states with none, one and two active constraints, in both cases b.
fn samples() -> Vec<Sample> {
    let mut all = invariance_fixtures::paper::samples();
    all.extend(samples_case_b());
    all
}
use invariance_robot::{with_joint_position_limits, with_joint_velocity_limits, Model};

/// Reads the report through every accessor and compares it with the Rust one.
fn assert_same_report(view: *const IcReport, rust: &invariance_control::Report) {
    let l = rust.cases().len();
    let mut count = 0;
    // SAFETY: a live view and buffers of the stated lengths.
    unsafe {
        ok(ic_report_constraint_count(view, &mut count));
        assert_eq!(count, l);
        let mut active = vec![usize::MAX; l];
        ok(ic_report_active(view, active.as_mut_ptr(), l, &mut count));
        assert_eq!(&active[..count], rust.active());
        ok(ic_report_unenforced(
            view,
            active.as_mut_ptr(),
            l,
            &mut count,
        ));
        assert_eq!(&active[..count], rust.unenforced());
        let mut cases = vec![IcCase::Barrier; l];
        ok(ic_report_cases(view, cases.as_mut_ptr(), l));
        let expected: Vec<IcCase> = rust.cases().iter().map(|&c| c.into()).collect();
        assert_eq!(cases, expected);
        for (i, case) in rust.cases().iter().enumerate() {
            let mut label = ptr::null();
            ok(ic_report_case_label(view, i, &mut label));
            assert_eq!(CStr::from_ptr(label).to_str().unwrap(), case.label());
        }
        let mut values = vec![f64::NAN; l];
        ok(ic_report_targets(view, values.as_mut_ptr(), l));
        assert_eq!(bits(&values), bits(rust.targets()));
        ok(ic_report_nominal_pseudo_inputs(
            view,
            values.as_mut_ptr(),
            l,
        ));
        assert_eq!(bits(&values), bits(rust.nominal_pseudo_inputs()));
        ok(ic_report_shortfall(view, values.as_mut_ptr(), l));
        assert_eq!(bits(&values), bits(rust.shortfall()));
        let mut number = f64::NAN;
        ok(ic_report_max_shortfall(view, &mut number));
        assert_eq!(number, rust.max_shortfall());
        let mut source = IcCommandSource::Overridden;
        ok(ic_report_command_source(view, &mut source));
        assert_eq!(source, IcCommandSource::from(rust.command_source()));
        let mut flag = false;
        ok(ic_report_guarantee_holds(view, &mut flag));
        assert_eq!(flag, rust.guarantee_holds());
        let mut losses = vec![IcGuaranteeLoss::Missed; l];
        ok(ic_report_guarantee_loss(view, losses.as_mut_ptr(), l));
        let expected: Vec<IcGuaranteeLoss> =
            (0..l).map(|i| rust.guarantee_loss(i).into()).collect();
        assert_eq!(losses, expected);
        ok(ic_report_input_saturated(view, &mut flag));
        assert_eq!(flag, rust.input_saturated());
        ok(ic_report_rounds(view, &mut count));
        assert_eq!(count, rust.rounds());
    }
}

#[test]
fn the_paper_plant_gives_the_rust_commands_and_reports_bit_for_bit() {
    let set = paper_constraints();
    let law = law("novel");
    let c_filter = filter(set, law, &[]);
    let mut rust =
        InvarianceFilter::new(linear_model(Variant::H1), ChatteringReductionLaw::new()).unwrap();
    let mut corrected = 0;
    for sample in samples() {
        let expected = rust.step(&sample.x, &sample.u_no, T_A).unwrap().to_vec();
        let got = step(c_filter, None, &sample.x, &sample.u_no, T_A).unwrap();
        assert_eq!(bits(&got), bits(&expected), "{}", sample.label);
        assert_same_report(report(c_filter), rust.report());
        corrected += usize::from(!rust.report().active().is_empty());
    }
    assert!(corrected >= 2, "the samples must include corrections");
    // SAFETY: live handles, freed once.
    unsafe {
        ic_filter_free(c_filter);
        ic_law_free(law);
        ic_constraints_free(set);
    }
}

#[test]
fn every_registered_law_is_reachable_by_name_with_its_parameters() {
    assert_eq!(
        ic_law_count(),
        invariance_control::laws::registry::LAWS.len()
    );
    for (i, entry) in invariance_control::laws::registry::LAWS.iter().enumerate() {
        let (mut name, mut summary) = (ptr::null(), ptr::null());
        // SAFETY: writable outputs.
        ok(unsafe { ic_law_name(i, &mut name, &mut summary) });
        // SAFETY: static strings.
        let (name, summary) = unsafe { (CStr::from_ptr(name), CStr::from_ptr(summary)) };
        assert_eq!(name.to_str().unwrap(), entry.name);
        assert_eq!(summary.to_str().unwrap(), entry.summary);
    }
    let mut name = ptr::null();
    // SAFETY: as above.
    let status = unsafe { ic_law_name(ic_law_count(), &mut name, ptr::null_mut()) };
    assert_eq!(status, IcStatus::DimensionMismatch);

    // A per-constraint parameter as a list, and a flag: the commands are the
    // registry's law's.
    let lambda = CString::new("lambda").unwrap();
    let reuse = CString::new("reuse_solver").unwrap();
    let poles = [20.0, 25.0, 30.0, 35.0];
    let parameters = [
        IcLawParameter {
            name: lambda.as_ptr(),
            kind: IC_PARAMETER_NUMBERS,
            number: 0.0,
            numbers: poles.as_ptr(),
            numbers_len: poles.len(),
            flag: 0,
        },
        IcLawParameter {
            name: reuse.as_ptr(),
            kind: IC_PARAMETER_FLAG,
            number: 0.0,
            numbers: ptr::null(),
            numbers_len: 0,
            flag: 1,
        },
    ];
    let cbf = CString::new("cbf_qp").unwrap();
    let mut law = ptr::null_mut();
    // SAFETY: valid arguments.
    ok(unsafe { ic_law_new(cbf.as_ptr(), parameters.as_ptr(), 2, &mut law) });
    let rust_law = build_law(
        "cbf_qp",
        &[
            ("lambda", ParameterValue::Numbers(poles.to_vec())),
            ("reuse_solver", ParameterValue::Flag(true)),
        ],
    )
    .unwrap();
    let set = paper_constraints();
    let c_filter = filter(set, law, &[]);
    let mut rust = InvarianceFilter::new(linear_model(Variant::H1), rust_law).unwrap();
    for sample in samples() {
        let expected = rust.step(&sample.x, &sample.u_no, T_A).unwrap().to_vec();
        let got = step(c_filter, None, &sample.x, &sample.u_no, T_A).unwrap();
        assert_eq!(bits(&got), bits(&expected), "{}", sample.label);
    }
    // SAFETY: live handles.
    unsafe {
        ic_filter_free(c_filter);
        ic_law_free(law);
        ic_constraints_free(set);
    }
}

#[test]
fn law_arguments_are_checked_where_they_are_given() {
    let mut law = ptr::null_mut();
    let fast = CString::new("fast").unwrap();
    // SAFETY: valid arguments.
    let status = unsafe { ic_law_new(fast.as_ptr(), ptr::null(), 0, &mut law) };
    assert_eq!(status, IcStatus::InvalidArgument);
    assert_eq!(
        last_error(),
        "ic_law_new: law fast: no law of that name; known: standard, euler, novel, cbf_qp, smooth"
    );
    assert!(law.is_null());
    let lambda = CString::new("lambda").unwrap();
    let smooth = CString::new("smooth").unwrap();
    let bad_kind = IcLawParameter {
        name: lambda.as_ptr(),
        kind: 7,
        number: 1.0,
        numbers: ptr::null(),
        numbers_len: 0,
        flag: 0,
    };
    // SAFETY: valid arguments.
    let status = unsafe { ic_law_new(smooth.as_ptr(), &bad_kind, 1, &mut law) };
    assert_eq!(status, IcStatus::InvalidArgument);
    assert!(last_error().starts_with("ic_law_new: parameters[0].kind = 7"));
    let negative = IcLawParameter {
        kind: IC_PARAMETER_NUMBER,
        number: -1.0,
        ..bad_kind
    };
    // SAFETY: valid arguments.
    let status = unsafe { ic_law_new(smooth.as_ptr(), &negative, 1, &mut law) };
    assert_eq!(status, IcStatus::InvalidArgument);
    assert!(last_error().contains("lambda"), "{}", last_error());
    let flag = IcLawParameter {
        kind: IC_PARAMETER_FLAG,
        ..bad_kind
    };
    // SAFETY: valid arguments.
    let status = unsafe { ic_law_new(smooth.as_ptr(), &flag, 1, &mut law) };
    assert_eq!(status, IcStatus::InvalidArgument);
    assert_eq!(
        last_error(),
        "ic_law_new: law smooth: parameter lambda takes a number or one number per constraint"
    );
}

/// The Panda with a plane, a box, keep-out spheres (one obstacle moving), joint
/// position and velocity limits and an orientation cone, built in Rust.
fn rust_panda_set(model: &Arc<Model>) -> RobotConstraints<Arc<Model>> {
    let hand = invariance_robot::link_index(model, "panda_hand").unwrap();
    let link4 = invariance_robot::link_index(model, "panda_link4").unwrap();
    let set = RobotConstraints::new(Arc::clone(model)).unwrap();
    let set = with_joint_position_limits(set, model, -5.0, 0.05).unwrap();
    let set = with_joint_velocity_limits(set, model, -20.0, 0.9).unwrap();
    let set = set
        .with_plane(hand, [0.0, 0.0, 0.1], [0.0, 0.0, -2.0], -0.1, -10.0)
        .unwrap()
        .with_box(hand, [0.0; 3], [-0.9, -0.9, 0.05], [0.9, 0.9, 1.3], -10.0)
        .unwrap()
        .with_keep_out_sphere(
            LinkSphere {
                link: link4,
                center: [0.0; 3],
                radius: 0.1,
            },
            ObstacleSphere {
                center: [0.5, 0.4, 0.5],
                radius: 0.1,
            },
            -8.0,
        )
        .unwrap()
        .with_keep_out_sphere(
            LinkSphere {
                link: hand,
                center: [0.0; 3],
                radius: 0.05,
            },
            ObstacleSphere {
                center: [0.4, -0.3, 0.4],
                radius: 0.08,
            },
            -8.0,
        )
        .unwrap()
        .with_joint_position_limits(3, -2.9, -0.2, -4.0)
        .unwrap()
        .with_joint_velocity_limit(6, 2.0, -30.0)
        .unwrap()
        .with_orientation_cone(hand, [0.0, 0.0, 1.0], [0.0, 0.0, -1.0], 1.2, -6.0)
        .unwrap();
    let rows = set.constraints().len();
    let motion = PiecewisePolynomial::new(
        vec![0.0, 1.0, 3.0],
        &[vec![0.0, 0.1], vec![0.1, 0.0, -0.02]],
    )
    .unwrap();
    let still = PiecewisePolynomial::constant(0.0).unwrap();
    set.with_obstacle_motion(rows - 6, [motion.clone(), still.clone(), still])
        .unwrap()
        .with_plane_motion(28, motion)
        .unwrap()
}

/// The same set through the C API.
fn c_panda_set(robot: *mut IcRobot) -> *mut IcConstraints {
    let hand = link(robot, "panda_hand");
    let link4 = link(robot, "panda_link4");
    let mut set = ptr::null_mut();
    let knots = [0.0, 1.0, 3.0];
    let coefficients = [0.0, 0.1, 0.0, 0.1, 0.0, -0.02];
    let mut motion = ptr::null_mut();
    // SAFETY: valid arguments throughout.
    unsafe {
        ok(ic_constraints_robot(robot, &mut set));
        ok(ic_constraints_add_urdf_joint_limits(set, -5.0, 0.05));
        ok(ic_constraints_add_urdf_velocity_limits(set, -20.0, 0.9));
        ok(ic_constraints_add_plane(
            set,
            hand,
            vec3(0.0, 0.0, 0.1),
            vec3(0.0, 0.0, -2.0),
            -0.1,
            -10.0,
        ));
        ok(ic_constraints_add_box(
            set,
            hand,
            vec3(0.0, 0.0, 0.0),
            vec3(-0.9, -0.9, 0.05),
            vec3(0.9, 0.9, 1.3),
            -10.0,
        ));
        ok(ic_constraints_add_keep_out_sphere(
            set,
            link4,
            vec3(0.0, 0.0, 0.0),
            0.1,
            vec3(0.5, 0.4, 0.5),
            0.1,
            -8.0,
        ));
        ok(ic_constraints_add_keep_out_sphere(
            set,
            hand,
            vec3(0.0, 0.0, 0.0),
            0.05,
            vec3(0.4, -0.3, 0.4),
            0.08,
            -8.0,
        ));
        ok(ic_constraints_add_joint_position_limits(
            set, 3, -2.9, -0.2, -4.0,
        ));
        ok(ic_constraints_add_joint_velocity_limit(set, 6, 2.0, -30.0));
        ok(ic_constraints_add_orientation_cone(
            set,
            hand,
            vec3(0.0, 0.0, 1.0),
            vec3(0.0, 0.0, -1.0),
            1.2,
            -6.0,
        ));
        let mut rows = 0;
        ok(ic_constraints_count(set, &mut rows));
        ok(ic_motion_new(
            knots.as_ptr(),
            3,
            coefficients.as_ptr(),
            6,
            &mut motion,
        ));
        ok(ic_constraints_set_obstacle_motion(
            set,
            rows - 6,
            motion,
            ptr::null(),
            ptr::null(),
        ));
        ok(ic_constraints_set_plane_motion(set, 28, motion));
        ic_motion_free(motion);
    }
    set
}

#[test]
fn robot_constraints_of_every_kind_give_the_rust_commands_bit_for_bit() {
    let model = Arc::new(Model::from_urdf_file(panda_path()).unwrap());
    let rust_set = rust_panda_set(&model);
    assert!(rust_set.is_time_varying());
    let robot = robot(&panda_path());
    let set = c_panda_set(robot);
    // The set shares the model: the robot handle may go first.
    // SAFETY: a live handle, freed once.
    unsafe { ic_robot_free(robot) };
    let mut rows = 0;
    // SAFETY: valid arguments.
    ok(unsafe { ic_constraints_count(set, &mut rows) });
    assert_eq!(rows, rust_set.constraints().len());
    for (name, margins) in [
        ("novel", vec![]),
        ("smooth", vec![1e-3]),
        ("standard", vec![2e-3; rows]),
    ] {
        let law = law(name);
        let c_filter = filter(set, law, &margins);
        let rust_law = build_law(name, &[]).unwrap();
        let mut rust = match margins.as_slice() {
            [] => InvarianceFilter::new(
                invariance_control::DynConstraintModel::new(rust_set.clone()),
                rust_law,
            ),
            many => InvarianceFilter::new(
                invariance_control::DynConstraintModel::new(
                    TightenedConstraints::new(
                        rust_set.clone(),
                        if many.len() == 1 {
                            vec![many[0]; rows]
                        } else {
                            many.to_vec()
                        },
                    )
                    .unwrap(),
                ),
                rust_law,
            ),
        }
        .unwrap();
        let mut seed = invariance_fixtures::SplitMix64::new(11);
        let mut corrected = 0;
        for k in 0..200 {
            let t = 0.017 * k as f64;
            let q = [0.3, -0.6, 0.4, -1.9, 0.2, 1.4, -0.5];
            let mut x: Vec<f64> = q.iter().map(|v| v + seed.uniform(-0.3, 0.3)).collect();
            x.extend((0..7).map(|_| seed.uniform(-2.2, 2.2)));
            let u_no: Vec<f64> = (0..7).map(|_| seed.uniform(-60.0, 60.0)).collect();
            let expected = rust.step_at(t, &x, &u_no, T_A).map(|u| u.to_vec());
            let got = step(c_filter, Some(t), &x, &u_no, T_A);
            match (expected, got) {
                (Ok(e), Ok(g)) => {
                    assert_eq!(bits(&g), bits(&e), "{name} sample {k}");
                    assert_same_report(report(c_filter), rust.report());
                    corrected += usize::from(!rust.report().active().is_empty());
                }
                (Err(e), Err((_, message))) => assert!(message.ends_with(&e.to_string())),
                (e, g) => panic!("{name} sample {k}: Rust {e:?}, C {g:?}"),
            }
        }
        assert!(corrected > 10, "{name}: {corrected} corrected samples");
        // A moving model needs the time.
        let (status, message) = step(c_filter, None, &[0.0; 14], &[0.0; 7], T_A).unwrap_err();
        assert_eq!(status, IcStatus::TimeRequired);
        assert!(message.starts_with("ic_filter_step: the constraints move"));
        // SAFETY: live handles.
        unsafe {
            ic_filter_free(c_filter);
            ic_law_free(law);
        }
    }
    // SAFETY: a live handle.
    unsafe { ic_constraints_free(set) };
}

#[test]
fn input_limits_and_the_output_filter_match_the_library() {
    let set = paper_constraints();
    let law = law("novel");
    let c_filter = filter(set, law, &[]);
    let (lower, upper) = ([-120.0, -60.0, -50.0], [80.0, 70.0, 50.0]);
    // SAFETY: valid arguments.
    ok(unsafe { ic_filter_set_input_limits(c_filter, lower.as_ptr(), 3, upper.as_ptr(), 3) });
    let limits = InputLimits::new(lower.to_vec(), upper.to_vec()).unwrap();
    let mut rust = InvarianceFilter::new(linear_model(Variant::H1), ChatteringReductionLaw::new())
        .unwrap()
        .with_input_limits(limits.clone())
        .unwrap();
    // The output filter on the outputs the model gives, through the C API.
    let model = linear_model(Variant::H1);
    let degrees = [2_usize; 4];
    let gammas = [-18.0];
    let mut outputs_filter = ptr::null_mut();
    // SAFETY: valid arguments.
    ok(unsafe {
        ic_output_filter_new(
            3,
            degrees.as_ptr(),
            4,
            gammas.as_ptr(),
            1,
            law,
            &mut outputs_filter,
        )
    });
    // SAFETY: valid arguments.
    ok(unsafe {
        ic_output_filter_set_input_limits(outputs_filter, lower.as_ptr(), 3, upper.as_ptr(), 3)
    });
    let mut rust_outputs =
        OutputFilter::new(model.outputs().unwrap(), ChatteringReductionLaw::new())
            .with_input_limits(limits)
            .unwrap();
    let mut saturated = 0;
    for sample in samples() {
        let expected = rust.step(&sample.x, &sample.u_no, T_A).unwrap().to_vec();
        let got = step(c_filter, None, &sample.x, &sample.u_no, T_A).unwrap();
        assert_eq!(bits(&got), bits(&expected), "{}", sample.label);
        assert_same_report(report(c_filter), rust.report());
        saturated += usize::from(rust.report().input_saturated());

        let outputs = rust.outputs();
        let xi: Vec<f64> = (0..4).flat_map(|i| outputs.xi(i).to_vec()).collect();
        let a: Vec<f64> = (0..4).flat_map(|i| outputs.a(i).to_vec()).collect();
        let b: Vec<f64> = (0..4).map(|i| outputs.b(i)).collect();
        *rust_outputs.outputs_mut() = outputs.clone();
        let expected = rust_outputs.step(&sample.u_no, T_A).unwrap().to_vec();
        let mut u = [f64::NAN; 3];
        // SAFETY: valid arguments.
        ok(unsafe {
            ic_output_filter_step(
                outputs_filter,
                xi.as_ptr(),
                xi.len(),
                a.as_ptr(),
                a.len(),
                b.as_ptr(),
                b.len(),
                sample.u_no.as_ptr(),
                3,
                T_A,
                u.as_mut_ptr(),
                3,
            )
        });
        assert_eq!(bits(&u), bits(&expected), "{}", sample.label);
        let mut view = ptr::null();
        // SAFETY: valid arguments.
        ok(unsafe { ic_output_filter_report(outputs_filter, &mut view) });
        assert_same_report(view, rust_outputs.report());
    }
    assert!(saturated > 0, "the box must change some command");
    // Without the limits the commands are the law's again.
    // SAFETY: a live handle.
    ok(unsafe { ic_filter_clear_input_limits(c_filter) });
    let mut plain =
        InvarianceFilter::new(linear_model(Variant::H1), ChatteringReductionLaw::new()).unwrap();
    let sample = &samples()[0];
    assert_eq!(
        bits(&step(c_filter, None, &sample.x, &sample.u_no, T_A).unwrap()),
        bits(plain.step(&sample.x, &sample.u_no, T_A).unwrap())
    );
    // SAFETY: live handles.
    unsafe {
        ic_output_filter_free(outputs_filter);
        ic_filter_free(c_filter);
        ic_law_free(law);
        ic_constraints_free(set);
    }
}

#[test]
fn the_general_linear_model_and_a_moving_offset_match_the_library() {
    // A double integrator per axis written as x' = F x + B u (the paper's plant
    // with M = 2 I2), one moving plane.
    let drift = [
        0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
    ];
    let input = [0.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.5];
    let normals = [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0];
    let offsets = [-0.5, -0.4];
    let gammas = [-3.0, -4.0];
    let mut set = ptr::null_mut();
    let (knots, coefficients) = ([0.0, 2.0], [0.0, 0.05]);
    let mut motion = ptr::null_mut();
    // SAFETY: valid arguments.
    unsafe {
        ok(ic_constraints_linear(
            4,
            2,
            drift.as_ptr(),
            16,
            input.as_ptr(),
            8,
            normals.as_ptr(),
            8,
            offsets.as_ptr(),
            2,
            gammas.as_ptr(),
            2,
            &mut set,
        ));
        ok(ic_motion_new(
            knots.as_ptr(),
            2,
            coefficients.as_ptr(),
            2,
            &mut motion,
        ));
        let mut value = 0.0;
        ok(ic_motion_value(motion, 1.0, &mut value));
        assert_eq!(value, 0.05);
        ok(ic_constraints_set_plane_motion(set, 1, motion));
        ic_motion_free(motion);
    }
    let rows: Vec<invariance_control::LinearConstraint> = (0..2)
        .map(|i| {
            invariance_control::LinearConstraint::new(
                normals[4 * i..4 * i + 4].to_vec(),
                offsets[i],
                gammas[i],
            )
        })
        .collect();
    let rust_set = invariance_control::LinearConstraints::new(
        &nalgebra::DMatrix::from_row_slice(4, 4, &drift),
        &nalgebra::DMatrix::from_row_slice(4, 2, &input),
        &rows,
    )
    .unwrap()
    .with_motion(
        1,
        PiecewisePolynomial::new(vec![0.0, 2.0], &[vec![0.0, 0.05]]).unwrap(),
    )
    .unwrap();
    let law = law("novel");
    let c_filter = filter(set, law, &[]);
    let mut moves = false;
    // SAFETY: valid arguments.
    ok(unsafe { ic_filter_is_time_varying(c_filter, &mut moves) });
    assert!(moves);
    let (mut n, mut m, mut l) = (0, 0, 0);
    // SAFETY: valid arguments.
    ok(unsafe { ic_filter_dimensions(c_filter, &mut n, &mut m, &mut l) });
    assert_eq!((n, m, l), (4, 2, 2));
    let mut rust = InvarianceFilter::new(rust_set, ChatteringReductionLaw::new()).unwrap();
    let mut corrected = 0;
    for k in 0..400 {
        let t = 0.005 * k as f64;
        let x = [0.49 - 0.0004 * k as f64, 0.3 + 0.0003 * k as f64, 0.4, 0.6];
        let u_no = [3.0, 2.0];
        let expected = rust.step_at(t, &x, &u_no, T_A).unwrap().to_vec();
        let got = step(c_filter, Some(t), &x, &u_no, T_A).unwrap();
        assert_eq!(bits(&got), bits(&expected), "sample {k}");
        corrected += usize::from(!rust.report().active().is_empty());
    }
    assert!(corrected > 10);
    // SAFETY: live handles.
    unsafe {
        ic_filter_free(c_filter);
        ic_law_free(law);
        ic_constraints_free(set);
    }
}

#[test]
fn robot_queries_match_the_robot_crate_and_the_equations_of_motion() {
    let model = Model::from_urdf_file(panda_path()).unwrap();
    let mut data = invariance_robot::Workspace::new(&model);
    let robot = robot(&panda_path());
    let n = model.dof();
    let q = [0.3, -0.6, 0.4, -1.9, 0.2, 1.4, -0.5];
    let qd = [0.8, -0.5, 1.0, 0.6, -1.2, 0.9, 1.5];
    data.update(&model, &q, &qd).unwrap();
    let hand = link(robot, "panda_hand");
    let (mut dof, mut links) = (0, 0);
    // SAFETY: valid arguments throughout.
    unsafe {
        ok(ic_robot_dof(robot, &mut dof));
        ok(ic_robot_link_count(robot, &mut links));
        assert_eq!((dof, links), (n, model.frames().len()));
        // Queries before an update are refused.
        let mut bias = vec![0.0; n];
        assert_eq!(
            ic_robot_bias(robot, bias.as_mut_ptr(), n),
            IcStatus::InvalidArgument
        );
        assert_eq!(
            last_error(),
            "ic_robot_bias: no state yet: call ic_robot_update(robot, q, qd) first"
        );
        ok(ic_robot_update(robot, q.as_ptr(), n, qd.as_ptr(), n));

        let (mut position, mut rotation) = ([0.0; 3], [0.0; 9]);
        ok(ic_robot_frame_pose(
            robot,
            hand,
            position.as_mut_ptr(),
            3,
            rotation.as_mut_ptr(),
            9,
        ));
        let pose = data
            .frame_pose(&model, model.frame_id("panda_hand").unwrap())
            .unwrap();
        assert_eq!(position, [pose.pos.x, pose.pos.y, pose.pos.z]);
        for r in 0..3 {
            for c in 0..3 {
                assert!((rotation[3 * r + c] - pose.rot[(r, c)]).abs() < 1e-15);
            }
        }
        let point = [0.01, -0.02, 0.1];
        let mut jacobian = vec![0.0; 6 * n];
        ok(ic_robot_point_jacobian(
            robot,
            hand,
            vec3(point[0], point[1], point[2]),
            jacobian.as_mut_ptr(),
            6 * n,
        ));
        let mut reference = nalgebra::Matrix6xX::zeros(n);
        data.point_jacobian(
            &model,
            model.frame_id("panda_hand").unwrap(),
            &nalgebra::Vector3::from(point),
            &mut reference,
        )
        .unwrap();
        for r in 0..6 {
            for j in 0..n {
                assert_eq!(jacobian[r * n + j], reference[(r, j)], "row {r} joint {j}");
            }
        }
        let mut p = [0.0; 3];
        ok(ic_robot_point_position(
            robot,
            hand,
            vec3(point[0], point[1], point[2]),
            p.as_mut_ptr(),
            3,
        ));
        let rp = data
            .point_position(
                &model,
                model.frame_id("panda_hand").unwrap(),
                &nalgebra::Vector3::from(point),
            )
            .unwrap();
        assert_eq!(p, [rp.x, rp.y, rp.z]);

        let mut mass = vec![0.0; n * n];
        ok(ic_robot_mass_matrix(robot, mass.as_mut_ptr(), n * n));
        ok(ic_robot_bias(robot, bias.as_mut_ptr(), n));
        let tau = [5.0, -3.0, 2.0, 4.0, -1.0, 1.0, 0.5];
        let mut qdd = vec![0.0; n];
        ok(ic_robot_forward_dynamics(
            robot,
            tau.as_ptr(),
            n,
            qdd.as_mut_ptr(),
            n,
        ));
        let mut expected = vec![0.0; n];
        data.forward_dynamics(&tau, &mut expected).unwrap();
        assert_eq!(bits(&qdd), bits(&expected));
        // M q'' + c + g = tau (the equations of motion), relative to the torques.
        for r in 0..n {
            let lhs: f64 = (0..n).map(|c| mass[r * n + c] * qdd[c]).sum::<f64>() + bias[r];
            assert!(
                (lhs - tau[r]).abs() < 1e-10 * (1.0 + tau[r].abs()),
                "joint {r}"
            );
            for c in 0..n {
                assert_eq!(mass[r * n + c], mass[c * n + r], "M is symmetric");
            }
        }
        let (mut lower, mut upper, mut velocity, mut effort) =
            (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        ok(ic_robot_joint_limits(
            robot,
            lower.as_mut_ptr(),
            upper.as_mut_ptr(),
            velocity.as_mut_ptr(),
            effort.as_mut_ptr(),
            n,
        ));
        for (j, joint) in model.joints().iter().enumerate() {
            assert_eq!(
                (lower[j], upper[j], velocity[j], effort[j]),
                (
                    joint.limits.lower,
                    joint.limits.upper,
                    joint.limits.velocity,
                    joint.limits.effort
                )
            );
        }
        ic_robot_free(robot);
    }
}

#[test]
fn bad_arguments_are_statuses_with_messages_naming_them() {
    let set = paper_constraints();
    let law = law("novel");
    let c_filter = filter(set, law, &[]);
    let x = [0.6, 0.15, 0.0, 0.0, 0.0, 0.0];
    let u_no = [1.0, 2.0, 3.0];
    let mut u = [7.0; 3];
    // SAFETY: each call passes arguments that are valid or refused before use.
    unsafe {
        // Wrong lengths, null buffers and handles, misaligned pointers: u stays.
        let status = ic_filter_step(
            c_filter,
            x.as_ptr(),
            5,
            u_no.as_ptr(),
            3,
            T_A,
            u.as_mut_ptr(),
            3,
        );
        assert_eq!(status, IcStatus::DimensionMismatch);
        assert_eq!(last_error(), "ic_filter_step: x: expected length 6, got 5");
        let status = ic_filter_step(
            c_filter,
            x.as_ptr(),
            6,
            u_no.as_ptr(),
            3,
            T_A,
            u.as_mut_ptr(),
            2,
        );
        assert_eq!(status, IcStatus::DimensionMismatch);
        assert_eq!(last_error(), "ic_filter_step: u: expected length 3, got 2");
        let status = ic_filter_step(
            c_filter,
            ptr::null(),
            6,
            u_no.as_ptr(),
            3,
            T_A,
            u.as_mut_ptr(),
            3,
        );
        assert_eq!(status, IcStatus::NullPointer);
        assert_eq!(last_error(), "ic_filter_step: x is a null pointer");
        let status = ic_filter_step(
            ptr::null_mut(),
            x.as_ptr(),
            6,
            u_no.as_ptr(),
            3,
            T_A,
            u.as_mut_ptr(),
            3,
        );
        assert_eq!(status, IcStatus::NullPointer);
        assert_eq!(last_error(), "ic_filter_step: filter is a null pointer");
        let misaligned = x.as_ptr().cast::<u8>().add(4).cast::<f64>();
        let status = ic_filter_step(
            c_filter,
            misaligned,
            6,
            u_no.as_ptr(),
            3,
            T_A,
            u.as_mut_ptr(),
            3,
        );
        assert_eq!(status, IcStatus::MisalignedPointer);
        // A handle of another type.
        let status = ic_filter_step(
            set.cast(),
            x.as_ptr(),
            6,
            u_no.as_ptr(),
            3,
            T_A,
            u.as_mut_ptr(),
            3,
        );
        assert_eq!(status, IcStatus::WrongHandle);
        assert_eq!(
            last_error(),
            "ic_filter_step: filter must be an IcFilter handle, and is not one (another handle \
             type, or not a handle)"
        );
        // Values out of range are the library's errors.
        let status = ic_filter_step(
            c_filter,
            x.as_ptr(),
            6,
            u_no.as_ptr(),
            3,
            -1.0,
            u.as_mut_ptr(),
            3,
        );
        assert_eq!(status, IcStatus::InvalidArgument);
        assert_eq!(
            last_error(),
            "ic_filter_step: sampling interval T_A must be finite and > 0, got -1"
        );
        let nan = [f64::NAN, 2.0, 3.0];
        let status = ic_filter_step(
            c_filter,
            x.as_ptr(),
            6,
            nan.as_ptr(),
            3,
            T_A,
            u.as_mut_ptr(),
            3,
        );
        assert_eq!(status, IcStatus::InvalidArgument);
        let status = ic_filter_step_at(
            c_filter,
            f64::INFINITY,
            x.as_ptr(),
            6,
            u_no.as_ptr(),
            3,
            T_A,
            u.as_mut_ptr(),
            3,
        );
        assert_eq!(status, IcStatus::InvalidArgument);
        assert_eq!(u, [7.0; 3], "a failed step writes no command");
        assert_eq!(
            ic_filter_set_input_limits(c_filter, u_no.as_ptr(), 3, x.as_ptr(), 2),
            IcStatus::DimensionMismatch
        );
        assert_eq!(
            ic_filter_set_input_limits(c_filter, u_no.as_ptr(), 3, [0.0; 3].as_ptr(), 3),
            IcStatus::InvalidArgument
        );
        assert!(last_error().starts_with("ic_filter_set_input_limits: input limits of input 0"));
        // Margins: one per constraint, none negative.
        let mut other = ptr::null_mut();
        assert_eq!(
            ic_filter_new(set, law, [0.1, 0.1].as_ptr(), 2, &mut other),
            IcStatus::DimensionMismatch
        );
        assert_eq!(
            ic_filter_new(set, law, &-0.1, 1, &mut other),
            IcStatus::InvalidArgument
        );
        assert!(other.is_null());
        // A robot constraint on a linear set leaves the set as it was.
        let status = ic_constraints_add_joint_velocity_limit(set, 0, 1.0, -1.0);
        assert_eq!(status, IcStatus::InvalidArgument);
        let mut count = 0;
        ok(ic_constraints_count(set, &mut count));
        assert_eq!(count, 4);
        // Report views: null, and capacity too small.
        let view = report(c_filter);
        let mut indices = [0_usize; 0];
        let mut cases = [IcCase::None; 3];
        assert_eq!(
            ic_report_cases(view, cases.as_mut_ptr(), 3),
            IcStatus::DimensionMismatch
        );
        assert_eq!(
            last_error(),
            "ic_report_cases: cases: expected length 4, got 3"
        );
        let corner = &samples()[2];
        ok(ic_filter_step(
            c_filter,
            corner.x.as_ptr(),
            6,
            corner.u_no.as_ptr(),
            3,
            T_A,
            u.as_mut_ptr(),
            3,
        ));
        assert_eq!(
            ic_report_active(view, indices.as_mut_ptr(), 0, &mut count),
            IcStatus::DimensionMismatch,
            "sample {} has an active constraint",
            corner.label
        );
        assert_eq!(
            ic_report_guarantee_holds(ptr::null(), &mut false),
            IcStatus::NullPointer
        );
        assert_eq!(
            ic_report_guarantee_loss(ptr::null(), ptr::null_mut(), 0),
            IcStatus::NullPointer
        );
        // Freeing null is nothing; freeing through the wrong type frees nothing.
        ic_filter_free(ptr::null_mut());
        ic_law_free(set.cast());
        assert!(last_error().starts_with("ic_law_free: law must be an IcLaw handle"));
        ok(ic_constraints_count(set, &mut count));
        ic_filter_free(c_filter);
        ic_law_free(law);
        ic_constraints_free(set);
    }
}

#[test]
fn a_bad_urdf_is_an_error_not_a_robot() {
    let mut robot = ptr::null_mut();
    let missing = CString::new("robots/no-such-robot.urdf").unwrap();
    // SAFETY: valid arguments.
    let status = unsafe { ic_robot_from_urdf_file(missing.as_ptr(), &mut robot) };
    assert_eq!(status, IcStatus::Io);
    assert!(robot.is_null());
    assert!(
        last_error().starts_with("ic_robot_from_urdf_file: cannot read robots/no-such-robot.urdf")
    );
    let dir = std::env::temp_dir().join(format!("ic-capi-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let garbage = dir.join("garbage.urdf");
    std::fs::write(&garbage, "<robot name=\"r\"><link name=\"a\"/></robot>").unwrap();
    let path = CString::new(garbage.to_str().unwrap()).unwrap();
    // SAFETY: valid arguments.
    let status = unsafe { ic_robot_from_urdf_file(path.as_ptr(), &mut robot) };
    assert_eq!(status, IcStatus::InvalidRobot, "{}", last_error());
    assert!(robot.is_null());
    std::fs::remove_dir_all(&dir).unwrap();
    // SAFETY: null output pointer.
    let status = unsafe { ic_robot_from_urdf_file(missing.as_ptr(), ptr::null_mut()) };
    assert_eq!(status, IcStatus::NullPointer);
    let real = robot_handle_for_errors();
    let name = CString::new("panda_wrist").unwrap();
    let mut index = 0;
    // SAFETY: valid arguments.
    let status = unsafe { ic_robot_link_index(real, name.as_ptr(), &mut index) };
    assert_eq!(status, IcStatus::InvalidArgument);
    assert!(last_error().starts_with(
        "ic_robot_link_index: no link named \"panda_wrist\"; the links are panda_link0, "
    ));
    let mut set = ptr::null_mut();
    // SAFETY: valid arguments.
    unsafe {
        ok(ic_constraints_robot(real, &mut set));
        let status =
            ic_constraints_add_plane(set, 99, vec3(0.0, 0.0, 0.0), vec3(1.0, 0.0, 0.0), 1.0, -1.0);
        assert_eq!(status, IcStatus::DimensionMismatch);
        let status =
            ic_constraints_add_plane(set, 1, vec3(0.0, 0.0, 0.0), vec3(1.0, 0.0, 0.0), 1.0, 1.0);
        assert_eq!(status, IcStatus::InvalidArgument);
        assert!(last_error().contains("gamma must be finite and <= -1e-12"));
        let mut count = 1;
        ok(ic_constraints_count(set, &mut count));
        assert_eq!(count, 0, "failed additions leave the set as it was");
        ic_constraints_free(set);
        ic_robot_free(real);
    }
}

fn robot_handle_for_errors() -> *mut IcRobot {
    robot(&panda_path())
}

#[test]
fn filters_on_two_threads_share_one_constraint_set_without_a_lock() {
    let robot = robot(&panda_path());
    let set = c_panda_set(robot);
    let law = law("novel");
    let filters: Vec<usize> = (0..2).map(|_| filter(set, law, &[]) as usize).collect();
    // SAFETY: live handles, freed once.
    unsafe {
        ic_law_free(law);
        ic_constraints_free(set);
        ic_robot_free(robot);
    }
    let x: Vec<f64> = [
        0.3, -0.6, 0.4, -1.9, 0.2, 1.4, -0.5, 0.8, -0.5, 1.0, 0.6, -1.2, 0.9, 1.5,
    ]
    .to_vec();
    let runs: Vec<Vec<Vec<u64>>> = std::thread::scope(|scope| {
        let handles: Vec<_> = filters
            .iter()
            .map(|&f| {
                let x = x.clone();
                scope.spawn(move || {
                    (0..100)
                        .map(|k| {
                            let u_no = vec![10.0 * (k as f64 * 0.1).sin(); 7];
                            bits(
                                &step(f as *mut IcFilter, Some(0.01 * k as f64), &x, &u_no, T_A)
                                    .unwrap(),
                            )
                        })
                        .collect()
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(runs[0], runs[1]);
    for f in filters {
        // SAFETY: live handles.
        unsafe { ic_filter_free(f as *mut IcFilter) };
    }
}

/// An `IcModelError` with no source.
fn no_model_error() -> IcModelError {
    IcModelError {
        constant: ptr::null(),
        constant_len: 0,
        gain: 0.0,
        payload_link: ptr::null(),
        payload_mass: 0.0,
        payload_lower: [0.0; 3],
        payload_upper: [0.0; 3],
        relative_inertia: 0.0,
    }
}

#[test]
fn a_declared_model_error_and_the_delay_give_the_rust_commands_bit_for_bit() {
    // The Panda's constraints of every kind with a payload range, a relative
    // inertia error and a constant, summed, and one sample of delay (SPEC 14):
    // the C filter against the Rust one built with the same bounds.
    let model = Arc::new(Model::from_urdf_file(panda_path()).unwrap());
    let rust_set = rust_panda_set(&model);
    let robot = robot(&panda_path());
    let set = c_panda_set(robot);
    let law = law("smooth");
    let c_filter = filter(set, law, &[]);
    let hand = CString::new("panda_hand").unwrap();
    let constant = [0.01];
    let spec = IcModelError {
        constant: constant.as_ptr(),
        constant_len: 1,
        payload_link: hand.as_ptr(),
        payload_mass: 0.5,
        payload_lower: [-0.02, -0.02, 0.05],
        payload_upper: [0.02, 0.02, 0.12],
        relative_inertia: 0.1,
        ..no_model_error()
    };
    // SAFETY: live handles and a valid spec.
    unsafe {
        ok(ic_filter_set_model_error(c_filter, &spec));
        ok(ic_filter_set_actuation_delay(c_filter, true));
    }
    let rows = rust_set.constraints().len();
    let frame = model.frame_id("panda_hand").unwrap();
    let bound = invariance_control::ModelErrorSum::new(
        invariance_control::ModelErrorSum::new(
            invariance_control::ConstantModelError::uniform(0.01, rows).unwrap(),
            invariance_robot::PayloadError::new(
                model.clone(),
                frame,
                0.5,
                [-0.02, -0.02, 0.05],
                [0.02, 0.02, 0.12],
            )
            .unwrap(),
            rows,
        ),
        invariance_robot::InertialParameterError::new(model.clone(), 0.1).unwrap(),
        rows,
    );
    let mut rust = InvarianceFilter::new(
        invariance_control::DynConstraintModel::new(rust_set.clone()),
        build_law("smooth", &[]).unwrap(),
    )
    .unwrap()
    .with_model_error(bound)
    .with_actuation_delay();
    let mut seed = invariance_fixtures::SplitMix64::new(5);
    let (mut eps, mut at) = (vec![f64::NAN; rows], vec![f64::NAN; rows]);
    for k in 0..50 {
        let t = 0.02 * k as f64;
        let q = [0.3, -0.6, 0.4, -1.9, 0.2, 1.4, -0.5];
        let mut x: Vec<f64> = q.iter().map(|v| v + seed.uniform(-0.3, 0.3)).collect();
        x.extend((0..7).map(|_| seed.uniform(-2.2, 2.2)));
        let u_no: Vec<f64> = (0..7).map(|_| seed.uniform(-60.0, 60.0)).collect();
        let expected = rust.step_at(t, &x, &u_no, T_A).unwrap().to_vec();
        let got = step(c_filter, Some(t), &x, &u_no, T_A).unwrap();
        assert_eq!(bits(&got), bits(&expected), "sample {k}");
        assert_same_report(report(c_filter), rust.report());
        // SAFETY: buffers of `rows` doubles.
        ok(unsafe { ic_filter_model_error(c_filter, eps.as_mut_ptr(), at.as_mut_ptr(), rows) });
        assert_eq!(bits(&eps), bits(rust.model_error()));
        assert_eq!(bits(&at), bits(rust.model_error_at_command()));
        // A robust round's bound, or the plain law's command (SPEC 14.6: the
        // robust targets admit no command that meets the model's), whose
        // guarantee the report withholds.
        let plain = eps.iter().all(|e| *e == 0.0);
        assert!(plain || eps.iter().all(|e| *e >= 0.01 && e.is_finite()));
        assert!(!plain || !rust.report().guarantee_holds(), "sample {k}");
    }
    // SAFETY: live handles; the second filter is on linear constraints.
    unsafe {
        // Removing the bound gives zeros.
        ok(ic_filter_set_model_error(c_filter, ptr::null()));
        ok(ic_filter_set_actuation_delay(c_filter, false));
        let x = [
            0.3, -0.6, 0.4, -1.9, 0.2, 1.4, -0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        ];
        step(c_filter, Some(0.0), &x, &[0.0; 7], T_A).unwrap();
        ok(ic_filter_model_error(
            c_filter,
            eps.as_mut_ptr(),
            at.as_mut_ptr(),
            rows,
        ));
        assert!(eps.iter().chain(&at).all(|e| *e == 0.0));
        // No source, a robot's source on a linear plant, a bad link, a bad value.
        assert_eq!(
            ic_filter_set_model_error(c_filter, &no_model_error()),
            IcStatus::InvalidArgument
        );
        assert!(last_error().contains("names no source"));
        let nowhere = CString::new("panda_nowhere").unwrap();
        let bad_link = IcModelError {
            payload_link: nowhere.as_ptr(),
            payload_mass: 0.5,
            ..no_model_error()
        };
        assert_ne!(ic_filter_set_model_error(c_filter, &bad_link), IcStatus::Ok);
        assert!(last_error().contains("panda_nowhere"), "{}", last_error());
        let negative = IcModelError {
            gain: -0.1,
            ..no_model_error()
        };
        assert_ne!(ic_filter_set_model_error(c_filter, &negative), IcStatus::Ok);
        let paper = paper_constraints();
        let novel = common::law("novel");
        let linear = filter(paper, novel, &[]);
        let inertia = IcModelError {
            relative_inertia: 0.1,
            ..no_model_error()
        };
        assert_eq!(
            ic_filter_set_model_error(linear, &inertia),
            IcStatus::InvalidArgument
        );
        assert!(last_error().contains("robot constraints"));
        ic_filter_free(linear);
        ic_constraints_free(paper);
        ic_law_free(novel);
        ic_filter_free(c_filter);
        ic_law_free(law);
        ic_constraints_free(set);
        ic_robot_free(robot);
    }
}
