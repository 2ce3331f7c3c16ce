//! Keep-out spheres against a moving obstacle on the shipped Panda (SPEC 11,
//! "moving planes and obstacle spheres on a robot"): the outputs against central differences
//! in time of `h(q(t), t)` along the exact motion (RK4 of the arm's dynamics) with
//! the obstacle's closed-form path, a constant motion equal to the static sphere
//! bit for bit, and a filter sample with a moving obstacle allocating nothing.

mod common;
use invariance_control::{
    ConstraintModel, ConstraintOutputs, Error, LinkSphere, ObstacleSphere, PiecewisePolynomial,
    RigidBodyDynamics, RobotConstraint, RobotConstraints,
};
use invariance_robot::{link_index, Model, Workspace};

/// The robot model with data of its own, for the direct computations of this file.
struct RobotDynamics {
    model: Model,
    data: Workspace,
}

impl RobotDynamics {
    fn new(model: Model) -> Self {
        let data = model.new_data();
        Self { model, data }
    }
    fn update(&mut self, q: &[f64], qd: &[f64]) -> Result<(), Error> {
        self.model.update(&mut self.data, q, qd)
    }
    fn point_position(&self, link: usize, point: &[f64; 3]) -> Result<[f64; 3], Error> {
        self.model.point_position(&self.data, link, point)
    }
    fn bias(&self) -> Result<&[f64], Error> {
        self.model.bias(&self.data)
    }
    fn solve_mass(&self, rhs: &mut [f64]) -> Result<(), Error> {
        self.model.solve_mass(&self.data, rhs)
    }
}

invariance_fixtures::install_counting_allocator!();

const URDF: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/panda/panda.urdf");

fn panda() -> Model {
    Model::from_urdf_file(URDF).unwrap()
}

/// The obstacle's displacement per axis on `[0, 2)`: cubics with non-zero
/// velocity, acceleration and jerk, so that every term of `y'` and `b` shows.
fn cubic(axis: usize) -> [f64; 4] {
    [
        [0.0, 0.12, 0.3, -0.2],
        [0.0, -0.08, 0.25, 0.1],
        [0.0, 0.05, -0.4, 0.15],
    ][axis]
}

fn displacement(axis: usize, t: f64) -> f64 {
    let c = cubic(axis);
    c[0] + c[1] * t + c[2] * t * t + c[3] * t * t * t
}

fn motion() -> [PiecewisePolynomial; 3] {
    [0, 1, 2].map(|axis| PiecewisePolynomial::new(vec![0.0, 2.0], &[cubic(axis).to_vec()]).unwrap())
}

/// Two spheres on the tool and on link 5 against obstacles that follow
/// [`motion`], the second one at rest, through the two builders.
fn moving_spheres(model: &Model) -> RobotConstraints<Model> {
    let tool = model.default_tool().index();
    let link5 = link_index(model, "panda_link5").unwrap();
    RobotConstraints::new(model.clone())
        .unwrap()
        .with_moving_keep_out_sphere(
            LinkSphere {
                link: tool,
                center: [0.0, 0.0, 0.02],
                radius: 0.03,
            },
            ObstacleSphere {
                center: [0.7, 0.15, 0.35],
                radius: 0.05,
            },
            motion(),
            -5.0,
        )
        .unwrap()
        .with_keep_out_sphere(
            LinkSphere {
                link: link5,
                center: [0.0, 0.05, -0.1],
                radius: 0.08,
            },
            ObstacleSphere {
                center: [0.1, -0.4, 0.6],
                radius: 0.1,
            },
            -5.0,
        )
        .unwrap()
        .with_obstacle_motion(1, motion())
        .unwrap()
}

/// `h = rho + R - |p(q) - o(t)|` from forward kinematics and the closed-form path.
fn direct_h(
    dynamics: &mut RobotDynamics,
    sphere: (usize, [f64; 3], f64, [f64; 3], f64),
    x: &[f64],
    t: f64,
) -> f64 {
    let (link, center, radius, rest, obstacle_radius) = sphere;
    let n = x.len() / 2;
    dynamics.update(&x[..n], &x[n..]).unwrap();
    let p = dynamics.point_position(link, &center).unwrap();
    let d2: f64 = (0..3)
        .map(|a| (p[a] - rest[a] - displacement(a, t)).powi(2))
        .sum();
    radius + obstacle_radius - d2.sqrt()
}

/// RK4 of `q'' = M^-1 (tau - c - g)` under constant `tau` over `duration` (may be
/// negative), from the dynamics alone.
fn integrate(dynamics: &mut RobotDynamics, x: &[f64], tau: &[f64], duration: f64) -> Vec<f64> {
    let n = x.len() / 2;
    let steps = 20;
    let h = duration / steps as f64;
    let mut f = |x: &[f64]| -> Vec<f64> {
        dynamics.update(&x[..n], &x[n..]).unwrap();
        let mut qdd: Vec<f64> = tau
            .iter()
            .zip(dynamics.bias().unwrap())
            .map(|(t, b)| t - b)
            .collect();
        dynamics.solve_mass(&mut qdd).unwrap();
        x[n..].iter().copied().chain(qdd).collect()
    };
    let mut x = x.to_vec();
    for _ in 0..steps {
        let k1 = f(&x);
        let x2: Vec<f64> = x.iter().zip(&k1).map(|(x, k)| x + 0.5 * h * k).collect();
        let k2 = f(&x2);
        let x3: Vec<f64> = x.iter().zip(&k2).map(|(x, k)| x + 0.5 * h * k).collect();
        let k3 = f(&x3);
        let x4: Vec<f64> = x.iter().zip(&k3).map(|(x, k)| x + h * k).collect();
        let k4 = f(&x4);
        for i in 0..x.len() {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    x
}

fn sphere_of(model: &RobotConstraints<Model>, i: usize) -> (usize, [f64; 3], f64, [f64; 3], f64) {
    match model.constraints()[i] {
        RobotConstraint::KeepOutSphere {
            link,
            center,
            radius,
            obstacle_center,
            obstacle_radius,
        } => (link, center, radius, obstacle_center, obstacle_radius),
        other => panic!("not a sphere: {other:?}"),
    }
}

#[test]
fn moving_obstacle_outputs_match_time_differences_along_the_exact_motion() {
    let model = panda();
    let set = moving_spheres(&model);
    let mut reference = RobotDynamics::new(model.clone());
    let mut out = set.outputs().unwrap();
    let q = [0.1, -0.4, 0.2, -2.0, 0.1, 1.8, 0.6];
    let qd = [0.5, -0.3, 0.4, 0.6, -0.8, 0.2, 0.7];
    let x: Vec<f64> = q.iter().chain(&qd).copied().collect();
    let delta = 2e-4;
    let mut worst = [0.0_f64; 3];
    for t in [0.0, 0.35, 1.2] {
        set.evaluate_at(t, &x, &mut set.new_data(), &mut out)
            .unwrap();
        for tau in [[0.0; 7], [8.0, -15.0, 4.0, 10.0, -2.0, 3.0, 1.0]] {
            let forward = integrate(&mut reference, &x, &tau, delta);
            let backward = integrate(&mut reference, &x, &tau, -delta);
            for i in 0..2 {
                let sphere = sphere_of(&set, i);
                let h0 = direct_h(&mut reference, sphere, &x, t);
                let hf = direct_h(&mut reference, sphere, &forward, t + delta);
                let hb = direct_h(&mut reference, sphere, &backward, t - delta);
                let d1 = (hf - hb) / (2.0 * delta);
                let d2 = (hf - 2.0 * h0 + hb) / (delta * delta);
                let xi = out.xi(i);
                let z = out.pseudo_input(i, &tau);
                let errors = [
                    (xi[0] - h0).abs(),
                    (xi[1] - d1).abs() / (1.0 + d1.abs()),
                    (z - d2).abs() / (1.0 + d2.abs()),
                ];
                assert!(errors[0] < 1e-12, "t {t}, row {i}: y {} vs {h0}", xi[0]);
                assert!(errors[1] < 1e-6, "t {t}, row {i}: y' {} vs {d1}", xi[1]);
                assert!(errors[2] < 1e-4, "t {t}, row {i}: y'' {z} vs {d2}");
                for (w, e) in worst.iter_mut().zip(errors) {
                    *w = w.max(e);
                }
            }
        }
    }
    // The motion matters: at t = 0.35 the obstacle's velocity changes y' by more
    // than the tolerance (o'(0.35) has a norm of 0.34 m/s).
    let still = RobotConstraints::new(model.clone())
        .unwrap()
        .with_keep_out_sphere(
            LinkSphere {
                link: model.default_tool().index(),
                center: [0.0, 0.0, 0.02],
                radius: 0.03,
            },
            ObstacleSphere {
                center: set.obstacle_center_at(0, 0.35).unwrap(),
                radius: 0.05,
            },
            -5.0,
        )
        .unwrap();
    let mut fixed = still.outputs().unwrap();
    still
        .evaluate(&x, &mut still.new_data(), &mut fixed)
        .unwrap();
    set.evaluate_at(0.35, &x, &mut set.new_data(), &mut out)
        .unwrap();
    assert_eq!(fixed.xi(0)[0], out.xi(0)[0]);
    assert!((fixed.xi(0)[1] - out.xi(0)[1]).abs() > 0.05);
    assert!((fixed.b(0) - out.b(0)).abs() > 0.05);
    println!(
        "worst errors: y {:.1e}, y' {:.1e}, y'' {:.1e}",
        worst[0], worst[1], worst[2]
    );
}

fn same_bits(a: &ConstraintOutputs, b: &ConstraintOutputs) -> bool {
    (0..a.len()).all(|i| {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        bits(a.xi(i)) == bits(b.xi(i))
            && bits(a.a(i)) == bits(b.a(i))
            && a.b(i).to_bits() == b.b(i).to_bits()
    })
}

#[test]
fn a_constant_obstacle_motion_is_the_static_sphere_bit_for_bit() {
    let model = panda();
    let tool = model.default_tool().index();
    let rest = [0.55, 0.1, 0.3];
    let offset = [0.013, -0.021, 0.007];
    let constant = offset.map(|c| PiecewisePolynomial::constant(c).unwrap());
    let moved = [
        rest[0] + offset[0],
        rest[1] + offset[1],
        rest[2] + offset[2],
    ];
    let build = || RobotConstraints::new(model.clone()).unwrap();
    let moving = build()
        .with_moving_keep_out_sphere(
            LinkSphere {
                link: tool,
                center: [0.0; 3],
                radius: 0.03,
            },
            ObstacleSphere {
                center: rest,
                radius: 0.05,
            },
            constant,
            -5.0,
        )
        .unwrap()
        .with_keep_out_sphere(
            LinkSphere {
                link: tool,
                center: [0.0; 3],
                radius: 0.02,
            },
            ObstacleSphere {
                center: [0.2, 0.3, 0.4],
                radius: 0.05,
            },
            -5.0,
        )
        .unwrap();
    let still = build()
        .with_keep_out_sphere(
            LinkSphere {
                link: tool,
                center: [0.0; 3],
                radius: 0.03,
            },
            ObstacleSphere {
                center: moved,
                radius: 0.05,
            },
            -5.0,
        )
        .unwrap()
        .with_keep_out_sphere(
            LinkSphere {
                link: tool,
                center: [0.0; 3],
                radius: 0.02,
            },
            ObstacleSphere {
                center: [0.2, 0.3, 0.4],
                radius: 0.05,
            },
            -5.0,
        )
        .unwrap();
    let (mut a, mut b) = (moving.outputs().unwrap(), still.outputs().unwrap());
    let q = [0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785];
    for qd in [[0.0; 7], [0.3, -0.2, 0.5, 0.1, -0.4, 0.6, -0.1]] {
        let x: Vec<f64> = q.iter().chain(&qd).copied().collect();
        still.evaluate(&x, &mut still.new_data(), &mut b).unwrap();
        for t in [-1.0, 0.0, 0.5, 3.0] {
            moving
                .evaluate_at(t, &x, &mut moving.new_data(), &mut a)
                .unwrap();
            assert!(same_bits(&a, &b), "t {t}, qd {qd:?}");
        }
        assert_eq!(
            moving.evaluate(&x, &mut moving.new_data(), &mut a),
            Err(Error::TimeRequired)
        );
    }
}

#[test]
fn a_sample_with_a_moving_obstacle_allocates_nothing() {
    let model = panda();
    let set = moving_spheres(&model);
    let x: Vec<f64> = [0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785]
        .iter()
        .chain(&[0.1; 7])
        .copied()
        .collect();
    let mut filter = invariance_control::InvarianceFilter::new(
        set,
        invariance_control::ChatteringReductionLaw::new(),
    )
    .unwrap();
    filter.step_at(0.0, &x, &[0.0; 7], 1e-3).unwrap();
    let before = invariance_fixtures::allocations();
    for k in 1..=10 {
        filter
            .step_at(k as f64 * 1e-3, &x, &[0.0; 7], 1e-3)
            .unwrap();
    }
    let after = invariance_fixtures::allocations();
    assert_eq!(after - before, 0, "allocations per 10 samples");
    // The counter counts.
    let v: Vec<u8> = Vec::with_capacity(3);
    assert!(invariance_fixtures::allocations() > 0 && v.capacity() >= 3);
}

#[test]
fn the_obstacle_crossing_the_circle_hits_the_nominal_tool_and_not_the_filtered_one() {
    // The first encounter, at x = 0.61 m, is at t = 3.6 s.
    let scenario = common::shortened(
        "panda-moving-obstacle.toml",
        "4.0",
        &["unfiltered", "novel", "smooth"],
    );
    let variant = &scenario.variants()[0];
    let laws = scenario.laws();
    let runs: Vec<_> = laws
        .iter()
        .map(|law| scenario.run(variant, law, &mut |_| {}).unwrap())
        .collect();
    let sphere = |trace: &invariance_sim::Trace| {
        let l = trace.constraints;
        let at_samples = trace.constraint_values.iter().step_by(l);
        let between = trace.inter_sample_max.iter().step_by(l);
        at_samples
            .chain(between)
            .fold(f64::NEG_INFINITY, |a, &b| a.max(b))
    };
    // The nominal tool runs into the obstacle by centimetres.
    assert!(sphere(&runs[0]) > 0.05, "{}", sphere(&runs[0]));
    assert_eq!(runs[0].metrics().max_violation, sphere(&runs[0]));
    // The smooth law stays out, at the samples and between them. The novel law
    // brakes inside the URDF effort box with the box's QP on about 170 samples;
    // the arm's pseudo input drifts within an interval (SPEC 12), and with those
    // hard brakes the drift lets it in by micrometres (1.5e-6 m measured on the
    // Panda's published inertias), which the margin of SPEC 12 takes back.
    for run in &runs[1..] {
        assert!(run.metrics().corrective_steps > 0);
    }
    let (novel, smooth) = (runs[1].metrics(), runs[2].metrics());
    assert!(smooth.max_violation <= 0.0, "{}", smooth.max_violation);
    assert!(novel.saturated_steps > 0);
    assert!(novel.max_violation < 1e-5, "{}", novel.max_violation);
    let text = common::shipped("panda-moving-obstacle.toml").replacen(
        "\ngamma = ",
        "\nconstraint_margin = 1e-5\ngamma = ",
        1,
    );
    let with_margin = common::shortened_text("panda-moving-obstacle.toml", text, "4.0", &["novel"]);
    let variant_m = &with_margin.variants()[0];
    let margin_run = with_margin
        .run(variant_m, &with_margin.laws()[0], &mut |_| {})
        .unwrap();
    assert!(
        margin_run.metrics().max_violation <= 0.0,
        "{}",
        margin_run.metrics().max_violation
    );
    // The metrics evaluate the sphere at each sample's own time: h from forward
    // kinematics with the obstacle where it is at t_k.
    let model = panda();
    let tool = model.default_tool().index();
    let mut dynamics = RobotDynamics::new(model);
    let trace = &runs[0];
    let (n, l) = (trace.state_dim, trace.constraints);
    for k in [0, 1800, 3600, 4000] {
        let t = trace.time[k];
        let x = &trace.state[k * n..(k + 1) * n];
        dynamics.update(&x[..n / 2], &x[n / 2..]).unwrap();
        let p = dynamics.point_position(tool, &[0.0; 3]).unwrap();
        let o = [0.95 - 0.09 * t, 0.15, 0.40];
        let d = ((p[0] - o[0]).powi(2) + (p[1] - o[1]).powi(2) + (p[2] - o[2]).powi(2)).sqrt();
        let h = 0.03 + 0.05 - d;
        let got = trace.constraint_values[k * l];
        assert!((got - h).abs() < 1e-12, "t {t}: {got} vs {h}");
    }
}
