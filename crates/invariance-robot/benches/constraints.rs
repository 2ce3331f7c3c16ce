//! One filter sample on the Panda: 8 spheres along the links against 50 obstacle
//! spheres (400 keep-out constraints) plus the URDF joint limits (14 position, 14
//! velocity constraints: `|q'_j| <= v_j` is two each), `model.evaluate` followed by
//! `law.correct`, for the novel law and for the CBF-QP filter.

use criterion::{criterion_group, criterion_main, Criterion};
use invariance_control::{
    CbfQpLaw, ChatteringReductionLaw, ConstraintModel, CorrectiveLaw, LinkSphere, ObstacleSphere,
    RobotConstraints, Workspace, DEFAULT_POLE,
};
use invariance_robot::{link_index, with_joint_position_limits, with_joint_velocity_limits, Model};
use std::hint::black_box;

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

fn panda() -> Model {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/panda/panda.urdf");
    match Model::from_urdf_file(path) {
        Ok(m) => m,
        Err(e) => panic!("the shipped Panda: {e}"),
    }
}

/// SplitMix64, so the obstacles are the same in every run.
fn uniform(state: &mut u64, lo: f64, hi: f64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    lo + (hi - lo) * ((z >> 11) as f64 / (1u64 << 53) as f64)
}

fn constraints(model: &Model, x: &[f64]) -> RobotConstraints<Model> {
    let links: Vec<usize> = LINKS
        .iter()
        .map(|name| link_index(model, name).unwrap_or_else(|e| panic!("{name}: {e}")))
        .collect();
    let set = RobotConstraints::new(model.clone()).unwrap_or_else(|e| panic!("{e}"));
    let set = with_joint_position_limits(set, model, -5.0, 0.0).unwrap_or_else(|e| panic!("{e}"));
    let mut set =
        with_joint_velocity_limits(set, model, -20.0, 1.0).unwrap_or_else(|e| panic!("{e}"));
    let mut seed = 17_u64;
    let mut obstacles = 0;
    // Obstacles in the workspace, each kept clear of every link sphere at the bench
    // state (h <= -0.05 m), so that the state is admissible.
    while obstacles < 50 {
        let centre = [
            uniform(&mut seed, -0.9, 0.9),
            uniform(&mut seed, -0.9, 0.9),
            uniform(&mut seed, 0.0, 1.2),
        ];
        let radius = uniform(&mut seed, 0.03, 0.1);
        let mut candidate = RobotConstraints::new(model.clone()).unwrap_or_else(|e| panic!("{e}"));
        for &link in &links {
            candidate = candidate
                .with_keep_out_sphere(
                    LinkSphere {
                        link,
                        center: [0.0; 3],
                        radius: 0.08,
                    },
                    ObstacleSphere {
                        center: centre,
                        radius,
                    },
                    -5.0,
                )
                .unwrap_or_else(|e| panic!("{e}"));
        }
        let mut out = candidate.outputs().unwrap_or_else(|e| panic!("{e}"));
        candidate
            .evaluate(x, &mut candidate.new_data(), &mut out)
            .unwrap_or_else(|e| panic!("{e}"));
        if (0..out.len()).all(|i| out.xi(i)[0] <= -0.05) {
            for &link in &links {
                set = set
                    .with_keep_out_sphere(
                        LinkSphere {
                            link,
                            center: [0.0; 3],
                            radius: 0.08,
                        },
                        ObstacleSphere {
                            center: centre,
                            radius,
                        },
                        -5.0,
                    )
                    .unwrap_or_else(|e| panic!("{e}"));
            }
            obstacles += 1;
        }
    }
    set
}

fn sample(c: &mut Criterion) {
    let model = panda();
    let q = [0.3, -0.6, 0.4, -1.9, 0.2, 1.4, -0.5];
    let qd = [0.8, -0.5, 1.0, 0.6, -1.2, 0.9, 1.5];
    let x: Vec<f64> = q.iter().chain(&qd).copied().collect();
    let model_set = constraints(&model, &x);
    let mut outputs = model_set.outputs().unwrap_or_else(|e| panic!("{e}"));
    let mut data = model_set.new_data();
    println!("constraints: {}", outputs.len());
    let u_no = [5.0, -3.0, 2.0, 4.0, -1.0, 1.0, 0.5];
    let mut u = [0.0; 7];
    let mut workspace = Workspace::new(&outputs);
    c.bench_function("panda 428 constraints: evaluate", |b| {
        b.iter(|| model_set.evaluate(black_box(&x), &mut data, &mut outputs))
    });
    let mut novel = ChatteringReductionLaw::new();
    c.bench_function("panda 428 constraints: evaluate + novel law", |b| {
        b.iter(|| {
            model_set.evaluate(black_box(&x), &mut data, &mut outputs)?;
            novel.correct(&outputs, black_box(&u_no), 1e-3, &mut workspace, &mut u)
        })
    });
    println!("novel law active: {}", workspace.report().active().len());
    let mut cbf = CbfQpLaw::new(DEFAULT_POLE).unwrap_or_else(|e| panic!("{e}"));
    let mut workspace = Workspace::new(&outputs);
    c.bench_function("panda 428 constraints: evaluate + CBF-QP", |b| {
        b.iter(|| {
            model_set.evaluate(black_box(&x), &mut data, &mut outputs)?;
            cbf.correct(&outputs, black_box(&u_no), 1e-3, &mut workspace, &mut u)
        })
    });
}

criterion_group!(benches, sample);
criterion_main!(benches);
