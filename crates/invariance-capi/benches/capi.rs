//! One full filter sample on the Panda with 428 constraints (8 link spheres against
//! 50 obstacle spheres, the URDF joint position and velocity limits, built as
//! `crates/invariance-robot/benches/constraints.rs` builds them), the novel law:
//! through the C API (`ic_filter_step`, a filter of a type chosen at run time)
//! beside the Rust filter on the same set, in the same run. The C call is the
//! Rust one plus the boundary (argument checks, `catch_unwind`, one virtual call
//! each for the model and the law).
//!
//! The group `panda-obstacles busy sample` times the Rust filter and
//! `ic_filter_step` at the busy state of `scenarios/panda-obstacles.toml` that
//! the panda bench of invariance-sim writes to `target/panda-obstacles-sample.json`
//! (run `cargo bench -p invariance-sim --bench panda` first), on the scenario's
//! constraint set built from the URDF as `python/benchmarks/panda_obstacles.py`
//! builds it, so that Rust, C and Python time the same sample.
//!
//! For counts of instructions, which a shared machine disturbs far less than
//! times: with `CAPI_BENCH_CALLS=N` and `CAPI_BENCH_ENTRY=rust` or `c` the bench
//! makes the busy group's setup, then runs that entry's call `N` times in
//! `counted_calls` and nothing else (`valgrind --tool=callgrind
//! --collect-atstart=no --toggle-collect='*counted_calls*'`).

use std::hint::black_box;
use std::ptr;
use std::sync::Arc;

use criterion::{criterion_group, criterion_main, Criterion};
use invariance_capi::constraints::*;
use invariance_capi::filter::*;
use invariance_capi::law::*;
use invariance_capi::robot::*;
use invariance_capi::{IcStatus, IcVec3};
use invariance_control::{
    build_law, ChatteringReductionLaw, ConstraintModel, DynConstraintModel, InvarianceFilter,
    LinkSphere, ObstacleSphere, RobotConstraints,
};
use invariance_fixtures::SplitMix64;
use invariance_robot::{link_index, with_joint_position_limits, with_joint_velocity_limits, Model};

const LINKS: [&str; 8] = [
    "panda_link1",
    "panda_link2",
    "panda_link3",
    "panda_link4",
    "panda_link5",
    "panda_link6",
    "panda_link7",
    "panda_hand",
];

fn check(status: IcStatus) {
    if status != IcStatus::Ok {
        // SAFETY: the library's thread-local string.
        let message = unsafe { std::ffi::CStr::from_ptr(invariance_capi::ic_last_error_message()) };
        panic!("{status:?}: {}", message.to_string_lossy());
    }
}

/// The 50 obstacles (centre, radius) of the robot crate's bench: drawn from
/// SplitMix64 with seed 17, each kept 5 cm clear of every link sphere at `x`.
fn obstacles(model: &Arc<Model>, links: &[usize], x: &[f64]) -> Vec<([f64; 3], f64)> {
    let mut random = SplitMix64::new(17);
    let mut accepted = Vec::new();
    while accepted.len() < 50 {
        let centre = [
            random.uniform(-0.9, 0.9),
            random.uniform(-0.9, 0.9),
            random.uniform(0.0, 1.2),
        ];
        let radius = random.uniform(0.03, 0.1);
        let mut candidate = RobotConstraints::new(Arc::clone(model)).unwrap();
        for &link in links {
            candidate = candidate
                .with_keep_out_sphere(
                    sphere(link),
                    ObstacleSphere {
                        center: centre,
                        radius,
                    },
                    -5.0,
                )
                .unwrap();
        }
        let mut out = candidate.outputs().unwrap();
        candidate
            .evaluate(x, &mut candidate.new_data(), &mut out)
            .unwrap();
        if (0..out.len()).all(|i| out.xi(i)[0] <= -0.05) {
            accepted.push((centre, radius));
        }
    }
    accepted
}

fn sphere(link: usize) -> LinkSphere {
    LinkSphere {
        link,
        center: [0.0; 3],
        radius: 0.08,
    }
}

fn sample(c: &mut Criterion) {
    if std::env::var("CAPI_BENCH_CALLS").is_ok() {
        return;
    }
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/panda/panda.urdf");
    let model = Arc::new(Model::from_urdf_file(&path).unwrap());
    let links: Vec<usize> = LINKS
        .iter()
        .map(|name| link_index(&model, name).unwrap())
        .collect();
    let q = [0.3, -0.6, 0.4, -1.9, 0.2, 1.4, -0.5];
    let qd = [0.8, -0.5, 1.0, 0.6, -1.2, 0.9, 1.5];
    let x: Vec<f64> = q.iter().chain(&qd).copied().collect();
    let obstacles = obstacles(&model, &links, &x);

    // The Rust filter.
    let set = RobotConstraints::new(Arc::clone(&model)).unwrap();
    let set = with_joint_position_limits(set, &model, -5.0, 0.0).unwrap();
    let mut set = with_joint_velocity_limits(set, &model, -20.0, 1.0).unwrap();
    for (centre, radius) in &obstacles {
        for &link in &links {
            set = set
                .with_keep_out_sphere(
                    sphere(link),
                    ObstacleSphere {
                        center: *centre,
                        radius: *radius,
                    },
                    -5.0,
                )
                .unwrap();
        }
    }
    let rows = set.constraints().len();
    // The same model and law behind the types a filter chosen at run time has (the
    // C API's), to tell the boundary's cost from that of the dynamic dispatch.
    let mut rust_dyn = InvarianceFilter::new(
        DynConstraintModel::new(set.clone()),
        build_law("novel", &[]).unwrap(),
    )
    .unwrap();
    let mut rust = InvarianceFilter::new(set, ChatteringReductionLaw::new()).unwrap();

    // The same set and law through the C API.
    let path = std::ffi::CString::new(path.to_str().unwrap()).unwrap();
    let (mut robot, mut constraints) = (ptr::null_mut(), ptr::null_mut());
    // SAFETY: valid arguments; the handles are freed at the end.
    unsafe {
        check(ic_robot_from_urdf_file(path.as_ptr(), &mut robot));
        check(ic_constraints_robot(robot, &mut constraints));
        check(ic_constraints_add_urdf_joint_limits(constraints, -5.0, 0.0));
        check(ic_constraints_add_urdf_velocity_limits(
            constraints,
            -20.0,
            1.0,
        ));
        for (centre, radius) in &obstacles {
            for &link in &links {
                c_keep_out_sphere(constraints, link, 0.08, *centre, *radius, -5.0);
            }
        }
    }
    let (law, filter) = c_novel_filter(constraints, rows);
    println!("constraints: {rows}");

    let u_no = [5.0, -3.0, 2.0, 4.0, -1.0, 1.0, 0.5];
    let mut u = [0.0; 7];
    // Both give the same command (checked bit for bit in tests/api.rs for other sets).
    let expected = rust.step(&x, &u_no, 1e-3).unwrap().to_vec();
    check(c_step(filter, &x, &u_no, &mut u));
    assert_eq!(expected, u);
    assert_eq!(expected, rust_dyn.step(&x, &u_no, 1e-3).unwrap());
    println!("active: {}", rust.report().active().len());

    let mut group = c.benchmark_group("panda 428 constraints, novel law");
    group.bench_function("Rust InvarianceFilter::step", |b| {
        b.iter(|| {
            rust.step(black_box(&x), black_box(&u_no), 1e-3)
                .map(|u| u[0])
                .unwrap_or(f64::NAN)
        })
    });
    group.bench_function(
        "Rust InvarianceFilter<DynConstraintModel, DynLaw>::step",
        |b| {
            b.iter(|| {
                rust_dyn
                    .step(black_box(&x), black_box(&u_no), 1e-3)
                    .map(|u| u[0])
                    .unwrap_or(f64::NAN)
            })
        },
    );
    group.bench_function("C ic_filter_step", |b| {
        b.iter(|| c_step(filter, &x, &u_no, &mut u))
    });
    group.finish();
    // SAFETY: live handles, freed once.
    unsafe {
        ic_filter_free(filter);
        ic_law_free(law);
        ic_constraints_free(constraints);
        ic_robot_free(robot);
    }
}

/// The panda-obstacles sample of the panda bench (module docs): its state,
/// nominal command, links, sphere radius, obstacles and gammas.
struct BusySample {
    x: Vec<f64>,
    u_no: Vec<f64>,
    links: Vec<String>,
    radius: f64,
    obstacles: Vec<[f64; 4]>,
    gamma: f64,
    velocity_gamma: f64,
}

fn busy_sample_file() -> Option<BusySample> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../target/panda-obstacles-sample.json"
    );
    let text = std::fs::read_to_string(path).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    let numbers =
        |key: &str| -> Option<Vec<f64>> { v[key].as_array()?.iter().map(|x| x.as_f64()).collect() };
    Some(BusySample {
        x: numbers("x")?,
        u_no: numbers("u_no")?,
        links: v["links"]
            .as_array()?
            .iter()
            .map(|l| l.as_str().map(String::from))
            .collect::<Option<_>>()?,
        radius: v["radius"].as_f64()?,
        obstacles: v["obstacles"]
            .as_array()?
            .iter()
            .map(|o| {
                let o: Vec<f64> = o
                    .as_array()?
                    .iter()
                    .map(|x| x.as_f64())
                    .collect::<Option<_>>()?;
                o.try_into().ok()
            })
            .collect::<Option<_>>()?,
        gamma: v["gamma"].as_f64()?,
        velocity_gamma: v["velocity_gamma"].as_f64()?,
    })
}

fn busy(c: &mut Criterion) {
    let Some(sample) = busy_sample_file() else {
        eprintln!(
            "no target/panda-obstacles-sample.json: run the panda bench of invariance-sim first"
        );
        return;
    };
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/panda/panda.urdf");
    let model = Arc::new(Model::from_urdf_file(&path).unwrap());
    let links: Vec<usize> = sample
        .links
        .iter()
        .map(|name| link_index(&model, name).unwrap())
        .collect();
    // Spheres link by link, then the position and the velocity limits (the
    // order of the Python script).
    let mut set = RobotConstraints::new(Arc::clone(&model)).unwrap();
    for &link in &links {
        for o in &sample.obstacles {
            set = set
                .with_keep_out_sphere(
                    LinkSphere {
                        link,
                        center: [0.0; 3],
                        radius: sample.radius,
                    },
                    ObstacleSphere {
                        center: [o[0], o[1], o[2]],
                        radius: o[3],
                    },
                    sample.gamma,
                )
                .unwrap();
        }
    }
    let set = with_joint_position_limits(set, &model, sample.gamma, 0.0).unwrap();
    let set = with_joint_velocity_limits(set, &model, sample.velocity_gamma, 1.0).unwrap();
    let rows = set.constraints().len();
    let mut rust = InvarianceFilter::new(set, ChatteringReductionLaw::new()).unwrap();

    let path = std::ffi::CString::new(path.to_str().unwrap()).unwrap();
    let (mut robot, mut constraints) = (ptr::null_mut(), ptr::null_mut());
    // SAFETY: valid arguments; the handles are freed at the end.
    unsafe {
        check(ic_robot_from_urdf_file(path.as_ptr(), &mut robot));
        check(ic_constraints_robot(robot, &mut constraints));
        for &link in &links {
            for o in &sample.obstacles {
                let centre = [o[0], o[1], o[2]];
                c_keep_out_sphere(constraints, link, sample.radius, centre, o[3], sample.gamma);
            }
        }
        check(ic_constraints_add_urdf_joint_limits(
            constraints,
            sample.gamma,
            0.0,
        ));
        check(ic_constraints_add_urdf_velocity_limits(
            constraints,
            sample.velocity_gamma,
            1.0,
        ));
    }
    let (law, filter) = c_novel_filter(constraints, rows);
    let (x, u_no) = (&sample.x, &sample.u_no);
    let mut u = [0.0; 7];
    let expected = rust.step(x, u_no, 1e-3).unwrap().to_vec();
    check(c_step(filter, x, u_no, &mut u));
    assert_eq!(expected, u);
    println!(
        "busy sample: {rows} constraints, {} active, rounds {}, command {expected:?}",
        rust.report().active().len(),
        rust.report().rounds()
    );

    let mut rust_call = || {
        rust.step(black_box(x), black_box(u_no), 1e-3)
            .map(|u| u[0])
            .unwrap_or(f64::NAN)
    };
    let mut c_call = || f64::from(c_step(filter, x, u_no, &mut u) as i32);
    if let Some(calls) = std::env::var("CAPI_BENCH_CALLS")
        .ok()
        .and_then(|n| n.parse::<usize>().ok())
    {
        match std::env::var("CAPI_BENCH_ENTRY").as_deref() {
            Ok("rust") => counted_calls(calls, &mut rust_call),
            Ok("c") => counted_calls(calls, &mut c_call),
            _ => eprintln!("CAPI_BENCH_ENTRY: rust or c"),
        }
    } else {
        let mut group = c.benchmark_group("panda-obstacles busy sample, novel law");
        group.bench_function("Rust InvarianceFilter::step", |b| b.iter(&mut rust_call));
        group.bench_function("C ic_filter_step", |b| b.iter(&mut c_call));
        group.finish();
    }
    // SAFETY: live handles, freed once.
    unsafe {
        ic_filter_free(filter);
        ic_law_free(law);
        ic_constraints_free(constraints);
        ic_robot_free(robot);
    }
}

/// A keep-out sphere of `radius` at the origin of `link` against an obstacle
/// sphere, through the C API.
fn c_keep_out_sphere(
    constraints: *mut IcConstraints,
    link: usize,
    radius: f64,
    centre: [f64; 3],
    obstacle_radius: f64,
    gamma: f64,
) {
    let origin = IcVec3 {
        x: 0.0,
        y: 0.0,
        z: 0.0,
    };
    let [x, y, z] = centre;
    // SAFETY: a live constraint set (the caller's).
    check(unsafe {
        ic_constraints_add_keep_out_sphere(
            constraints,
            link,
            origin,
            radius,
            IcVec3 { x, y, z },
            obstacle_radius,
            gamma,
        )
    });
}

/// The novel law and a filter on `constraints` through the C API, after checking
/// that the set has the `rows` rows of the Rust one.
fn c_novel_filter(constraints: *mut IcConstraints, rows: usize) -> (*mut IcLaw, *mut IcFilter) {
    let (mut law, mut filter) = (ptr::null_mut(), ptr::null_mut());
    let name = std::ffi::CString::new("novel").unwrap();
    // SAFETY: a live constraint set (the caller's); the handles are the caller's
    // to free.
    unsafe {
        check(ic_law_new(name.as_ptr(), ptr::null(), 0, &mut law));
        check(ic_filter_new(constraints, law, ptr::null(), 0, &mut filter));
        let mut count = 0;
        check(ic_constraints_count(constraints, &mut count));
        assert_eq!(count, rows);
    }
    (law, filter)
}

/// One `ic_filter_step` on a live filter of a 7-joint arm, the buffers' lengths
/// passed with them.
fn c_step(filter: *mut IcFilter, x: &[f64], u_no: &[f64], u: &mut [f64]) -> IcStatus {
    // SAFETY: `filter` is live (the caller's), every pointer comes with its
    // slice's length.
    unsafe {
        ic_filter_step(
            filter,
            black_box(x.as_ptr()),
            x.len(),
            black_box(u_no.as_ptr()),
            u_no.len(),
            1e-3,
            u.as_mut_ptr(),
            u.len(),
        )
    }
}

/// `N` calls and nothing else, for a counter of instructions confined to this
/// function.
#[inline(never)]
fn counted_calls(calls: usize, call: &mut impl FnMut() -> f64) {
    for _ in 0..calls {
        black_box(call());
    }
}

criterion_group!(benches, sample, busy);
criterion_main!(benches);
