//! The command of a sample where the targets cannot all be met (SPEC 6a, 10.2;
//! issue 23, items 8, 9 and 15): the constraints still inside their invariant sets
//! keep their targets, the others miss theirs by the least total missing force,
//! and the report says which constraint lost its guarantee and by how much; a box
//! of any size brakes, and the shortfall is that of a brute-force reference.

mod common;

use invariance_control::{
    invariance_function, AnalyticConstraints, CbfQpLaw, ChatteringReductionLaw, CommandSource,
    ConstraintModel, CorrectiveLaw, GuaranteeLoss, InputLimits, InvarianceFilter, LinearConstraint,
    LinearConstraints, SmoothBrakingLaw, StandardLaw, Workspace,
};
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

// --- a relative-degree-1 obstacle beside a box of walls (item 15) -------------

/// The sample of issue 23, item 15: a point mass (1 kg, three axes) in the box
/// `-1 <= q_i <= 1` (six walls of relative degree 2, `gamma = -0.406`) and a
/// user-built obstacle row of relative degree 1 (`gamma = -1`), the outputs as
/// the user's filter saw them (`xi`: one value for the obstacle, two per wall).
const XI: [f64; 13] = [
    0.47660146204835807,
    -1.8478488245709968,
    -0.35061151994631506,
    -1.7266553343330315,
    -0.17433606961197978,
    -1.5848327247894114,
    0.011275840284851346,
    -0.15215117542900336,
    0.35061151994631506,
    -0.27334466566696836,
    0.17433606961197978,
    -0.4151672752105886,
    -0.011275840284851346,
];
const OBSTACLE_ROW: [f64; 3] = [1.7642854175206724, 0.9396789278354756, 0.06557803066483137];
const OBSTACLE_B: f64 = -1.0444461377251293;
const U_NO: [f64; 3] = [1.1984603445173116, 0.9009914039450114, 0.57355688450456];
const T_A: f64 = 1.0 / 240.0;

/// Wall `k` of the box (0..6: `q_1 <= 1`, `q_2 <= 1`, `q_3 <= 1`, then `q_1 >=
/// -1`, ...): its axis and the sign of its normal.
fn wall(k: usize) -> (usize, f64) {
    (k % 3, if k < 3 { 1.0 } else { -1.0 })
}

/// The issue's outputs as a model (whatever the state).
fn issue_model() -> AnalyticConstraints {
    let mut model = AnalyticConstraints::new(6, 3)
        .unwrap()
        .with_constraint(1, -1.0, |_, xi, a| {
            xi[0] = XI[0];
            a.copy_from_slice(&OBSTACLE_ROW);
            OBSTACLE_B
        })
        .unwrap();
    for k in 0..6 {
        model = model
            .with_constraint(2, -0.406, move |_, xi, a| {
                xi.copy_from_slice(&XI[1 + 2 * k..3 + 2 * k]);
                let (axis, sign) = wall(k);
                a.fill(0.0);
                a[axis] = sign;
                0.0
            })
            .unwrap();
    }
    model
}

/// The smooth law with the issue's poles: 3 for the obstacle, sqrt(3) per wall.
fn issue_smooth_law() -> SmoothBrakingLaw {
    let mut poles = vec![3.0];
    poles.extend([3f64.sqrt(); 6]);
    SmoothBrakingLaw::with_poles(&poles).unwrap()
}

#[test]
fn a_contradiction_keeps_the_walls_inside_their_invariant_sets() {
    // The obstacle is outside its invariant set (case 1, z <= -1); walls 4 and 5
    // (q_1 >= -1, q_2 >= -1) are inside but approaching (case 2b) and the floor
    // q_3 >= -1 inside (2a): no command meets all four targets. Least squares over
    // the four gave u = (84.1, 41.8, -2862.7), which drives the mass 3.6 m through
    // the floor. Now the walls keep their targets, relaxed to the largest that
    // keep Proposition 2 (z_c1 = y'^2 / (2 y) for 2b, 0 for 2a, SPEC 10.2), and the
    // obstacle misses its target by the least: the unique such command is the
    // corner u = (-z_c1 of wall 4, -z_c1 of wall 5, 0).
    let z_c1 = |k: usize| XI[2 + 2 * k].powi(2) / (2.0 * XI[1 + 2 * k]);
    let want = [-z_c1(3), -z_c1(4), 0.0];
    for law in [
        Box::new(issue_smooth_law()) as Box<dyn CorrectiveLaw>,
        Box::new(ChatteringReductionLaw::new()),
    ] {
        let name = law.name();
        let mut filter = InvarianceFilter::new(issue_model(), law).unwrap();
        let u = filter.step(&[0.0; 6], &U_NO, T_A).unwrap().to_vec();
        let report = filter.report();
        for j in 0..3 {
            assert!(
                (u[j] - want[j]).abs() <= 1e-12,
                "{name}: {u:?} against {want:?}"
            );
        }
        assert_eq!(report.command_source(), CommandSource::LeastShortfall);
        assert_eq!(
            report.guarantee_loss(0),
            Some(GuaranteeLoss::Missed),
            "{name}"
        );
        let missed = OBSTACLE_ROW.iter().zip(&u).map(|(a, x)| a * x).sum::<f64>() + OBSTACLE_B
            - report.targets()[0];
        assert!(
            (report.shortfall()[0] - missed).abs() <= 1e-12 * missed,
            "{name}"
        );
        for k in 1..7 {
            assert_eq!(report.guarantee_loss(k), None, "{name}: wall {k}");
            let (axis, sign) = wall(k - 1);
            assert!(
                sign * u[axis] <= report.targets()[k] + 1e-12,
                "{name}: wall {k}"
            );
        }
        assert!(!report.guarantee_holds());
    }
    // The law alone (no filter, no relaxation): the walls keep their own targets,
    // the one-step braking of 2b, and the floor is not pushed through either.
    let model = issue_model();
    let mut outputs = model.outputs().unwrap();
    model.evaluate(&[0.0; 6], &mut (), &mut outputs).unwrap();
    let mut workspace = Workspace::new(&outputs);
    let mut u = [0.0; 3];
    ChatteringReductionLaw::new()
        .correct(&outputs, &U_NO, T_A, &mut workspace, &mut u)
        .unwrap();
    let report = workspace.report();
    assert_eq!(report.command_source(), CommandSource::LeastShortfall);
    assert!((u[0] + report.targets()[4]).abs() <= 1e-12, "{u:?}");
    assert!((u[1] + report.targets()[5]).abs() <= 1e-12, "{u:?}");
    assert!(u[2] >= 0.0, "{u:?}");
    assert_eq!(report.guarantee_loss(0), Some(GuaranteeLoss::Missed));
}

/// The same plant in closed loop: state `x = (q, q')`; the obstacle is a sphere
/// of radius `rho` about `o` that the user keeps out of with the first-order row
/// `y = g' + kappa g`, `g = rho^2 - |q - o|^2`, so `a = -2 (q - o)` and
/// `b = -2 |q'|^2 - 2 kappa (q - o)^T q'`. The centre, radius and `kappa` are those
/// that give the issue's obstacle row at its state.
fn point_mass_model() -> AnalyticConstraints {
    // At the issue's state q = (-0.848, -0.727, -0.585), q' = (-0.351, -0.174,
    // 0.011): a = -2 (q - o) fixes o, and y, b fix kappa and rho.
    let x = issue_state();
    let (q, qd) = ([x[0], x[1], x[2]], [x[3], x[4], x[5]]);
    let centre = [0, 1, 2].map(|j| q[j] + 0.5 * OBSTACLE_ROW[j]);
    let d = [0, 1, 2].map(|j| q[j] - centre[j]);
    let speed2: f64 = qd.iter().map(|v| v * v).sum();
    let d_qd: f64 = (0..3).map(|j| d[j] * qd[j]).sum();
    let kappa = -(OBSTACLE_B + 2.0 * speed2) / (2.0 * d_qd);
    let d2: f64 = d.iter().map(|v| v * v).sum();
    let rho2 = d2 + (XI[0] + 2.0 * d_qd) / kappa;
    let mut model = AnalyticConstraints::new(6, 3)
        .unwrap()
        .with_constraint(1, -1.0, move |x, xi, a| {
            let d = [0, 1, 2].map(|j| x[j] - centre[j]);
            let d2: f64 = d.iter().map(|v| v * v).sum();
            let d_qd: f64 = (0..3).map(|j| d[j] * x[3 + j]).sum();
            let speed2: f64 = (0..3).map(|j| x[3 + j] * x[3 + j]).sum();
            xi[0] = -2.0 * d_qd + kappa * (rho2 - d2);
            for j in 0..3 {
                a[j] = -2.0 * d[j];
            }
            -2.0 * speed2 - 2.0 * kappa * d_qd
        })
        .unwrap();
    for k in 0..6 {
        let (axis, sign) = wall(k);
        model = model
            .with_constraint(2, -0.406, move |x, xi, a| {
                xi[0] = sign * x[axis] - 1.0;
                xi[1] = sign * x[3 + axis];
                a.fill(0.0);
                a[axis] = sign;
                0.0
            })
            .unwrap();
    }
    model
}

/// The issue's state of the mass, `(q, q')`, from the walls `q_j <= 1`: their
/// outputs are `(q_j - 1, q_j')`.
fn issue_state() -> [f64; 6] {
    [XI[1] + 1.0, XI[3] + 1.0, XI[5] + 1.0, XI[2], XI[4], XI[6]]
}

/// 20 s at 240 Hz from the issue's state (inside the obstacle's unsafe set) under
/// a PD nominal command towards a point outside the obstacle, the exact flow of
/// `q'' = u` under zero-order hold: the largest wall value over the samples and
/// 10 points inside every interval, the largest command, the time the obstacle's
/// output first reaches zero, its largest value afterwards, and the number of
/// samples whose targets contradicted each other (the least shortfall).
fn closed_loop(law: Box<dyn CorrectiveLaw>) -> (f64, f64, Option<f64>, f64, usize) {
    let mut filter = InvarianceFilter::new(point_mass_model(), law).unwrap();
    let mut x = issue_state();
    let goal = [0.6, 0.6, 0.6];
    let (mut worst_wall, mut largest, mut recovered, mut after) =
        (f64::NEG_INFINITY, 0.0_f64, None, f64::NEG_INFINITY);
    let mut fallbacks = 0;
    let mut outputs = point_mass_model().outputs().unwrap();
    for k in 0..4800 {
        let model = point_mass_model();
        model.evaluate(&x, &mut (), &mut outputs).unwrap();
        let y = outputs.xi(0)[0];
        match recovered {
            None if y <= 0.0 => recovered = Some(k as f64 * T_A),
            Some(_) => after = after.max(y),
            None => {}
        }
        let u_no: Vec<f64> = (0..3).map(|j| (goal[j] - x[j]) - x[3 + j]).collect();
        let u = filter.step(&x, &u_no, T_A).unwrap().to_vec();
        if filter.report().command_source() == CommandSource::LeastShortfall {
            fallbacks += 1;
        }
        largest = largest.max(u.iter().fold(0.0_f64, |m, v| m.max(v.abs())));
        for s in (1..=10).map(|i| i as f64 * T_A / 10.0) {
            for axis in 0..3 {
                let q = x[axis] + x[3 + axis] * s + 0.5 * u[axis] * s * s;
                worst_wall = worst_wall.max(q.abs() - 1.0);
            }
        }
        for axis in 0..3 {
            x[axis] += x[3 + axis] * T_A + 0.5 * u[axis] * T_A * T_A;
            x[3 + axis] += u[axis] * T_A;
        }
    }
    (worst_wall, largest, recovered, after, fallbacks)
}

#[test]
fn the_mass_recovers_from_inside_the_obstacle_without_crossing_a_wall() {
    // The novel and the smooth law keep every wall (inside its invariant set) at
    // its target while the obstacle's row recovers: no wall is crossed, at the
    // samples or between them, and the obstacle's output comes back to zero and
    // stays there (within the drift of its row over an interval, SPEC 12).
    for law in [
        Box::new(issue_smooth_law()) as Box<dyn CorrectiveLaw>,
        Box::new(ChatteringReductionLaw::new()),
    ] {
        let name = law.name();
        let (wall, largest, recovered, after, fallbacks) = closed_loop(law);
        eprintln!(
            "{name}: largest wall value {wall:.4} m, largest command {largest:.3} N, \
             obstacle output <= 0 from {recovered:?} s, largest after {after:e}, \
             {fallbacks} least-shortfall samples"
        );
        assert!(fallbacks > 0, "{name}: the fallback never ran");
        assert!(wall <= 0.0, "{name}: a wall crossed by {wall} m");
        // Corrective control (17) meets the obstacle's target through its small
        // component along the third axis at times (about 200 N); the fallback
        // gave 2862 N at the first sample and drove the mass through the floor.
        assert!(largest <= 1e3, "{name}: command {largest}");
        let recovered = recovered.expect("the obstacle's output recovers");
        assert!(recovered < 10.0, "{name}: {recovered} s");
        // The row's drift b depends on the velocity, so one interval's prediction
        // is not exact (SPEC 12): the output may exceed zero by that drift,
        // measured at 6.5e-6 (smooth) and 5.7e-3 (novel, commands of up to
        // 200 N change the velocity by 0.8 m/s within an interval) on an output
        // of order rho^2 = 2.3.
        assert!(after <= 1e-2, "{name}: {after}");
    }
    // The laws without that promise, measured for SPEC 6a.
    for law in [Box::new(StandardLaw::new()) as Box<dyn CorrectiveLaw>, {
        let mut poles = vec![3.0];
        poles.extend([3f64.sqrt(); 6]);
        Box::new(CbfQpLaw::with_poles(&poles).unwrap())
    }] {
        let name = law.name();
        let (wall, largest, recovered, after, fallbacks) = closed_loop(law);
        eprintln!(
            "{name}: largest wall value {wall:.4} m, largest command {largest:.3} N, \
             obstacle output <= 0 from {recovered:?} s, largest after {after:e}, \
             {fallbacks} least-shortfall samples"
        );
    }
}

// --- a box of any size brakes (item 8) --------------------------------------

/// `q'' = u` (unit mass) against the wall `q <= 0`, `gamma = -18`.
fn wall_1d() -> LinearConstraints {
    let wall = LinearConstraint::new(vec![1.0], 0.0, -18.0);
    LinearConstraints::cartesian_robot(&DMatrix::identity(1, 1), &[wall]).unwrap()
}

#[test]
fn a_tiny_box_brakes_with_all_it_has() {
    // 1 cm from the wall at 1 m/s: case 1, target gamma = -18. A box of +-1e-9 N
    // gave +1e-9 (pushing into the wall: the interior-point slack QP could not
    // resolve a problem of that size); the least shortfall is the box's -1e-9, at
    // every size of box.
    for bound in [1e-12, 1e-9, 1e-3, 1.0, 10.0] {
        for law in [
            Box::new(StandardLaw::new()) as Box<dyn CorrectiveLaw>,
            Box::new(ChatteringReductionLaw::new()),
        ] {
            let name = law.name();
            let mut filter = InvarianceFilter::new(wall_1d(), law)
                .unwrap()
                .with_input_limits(InputLimits::symmetric(&[bound]).unwrap())
                .unwrap();
            let u = filter.step(&[-0.01, 1.0], &[100.0], 1e-3).unwrap()[0];
            let report = filter.report();
            assert_eq!(u, -bound, "{name}, box {bound:e}");
            assert_eq!(report.command_source(), CommandSource::TargetsMissed);
            assert!((report.shortfall()[0] - (18.0 - bound)).abs() <= 1e-12 * 18.0);
            assert_eq!(report.guarantee_loss(0), Some(GuaranteeLoss::Missed));
        }
    }
    // The braking check proposes the gamma the box can give: the box over the
    // mass, (1 - PROPOSAL_MARGIN) inside, and it accepts that gamma.
    for bound in [1e-9, 1e-3, 10.0] {
        let limits = InputLimits::symmetric(&[bound]).unwrap();
        let check = wall_1d().braking_reachability(&limits).unwrap();
        let proposed = check.proposed_gammas[0].expect("a gamma");
        let want = -bound * (1.0 - invariance_control::PROPOSAL_MARGIN);
        assert!(
            (proposed - want).abs() <= 1e-12 * bound,
            "{proposed} against {want}"
        );
        let wall = LinearConstraint::new(vec![1.0], 0.0, proposed);
        let model = LinearConstraints::cartesian_robot(&DMatrix::identity(1, 1), &[wall]).unwrap();
        assert!(model.braking_reachability(&limits).unwrap().is_reachable());
    }
}

// --- the report says what the command misses, and only that (item 9) -------

/// Unit masses on two axes: the wall `q1 <= 0` and the floor `q2 >= -1`.
fn wall_and_floor() -> LinearConstraints {
    let planes = [
        LinearConstraint::new(vec![1.0, 0.0], 0.0, -18.0),
        LinearConstraint::new(vec![0.0, -1.0], -1.0, -18.0),
    ];
    LinearConstraints::cartesian_robot(&DMatrix::identity(2, 2), &planes).unwrap()
}

#[test]
fn only_the_constraint_that_misses_is_charged_a_shortfall() {
    // Outside the wall, far above the floor; |u| <= 10 cannot brake at -18. The
    // box raises the floor's pseudo input from -200 (under the law's command) to
    // -10, which needs no correction: the floor was charged 190 of shortfall and
    // the report said "targets missed" for it. Only the wall misses, by 8.
    let x = [-0.01, 0.0, 1.0, 0.0];
    for u_no in [
        [100.0, 200.0],
        [1e300, 200.0],
        [1e300, 1e300],
        [1e18, -1e300],
    ] {
        let mut filter = InvarianceFilter::new(wall_and_floor(), StandardLaw::new())
            .unwrap()
            .with_input_limits(InputLimits::symmetric(&[10.0, 10.0]).unwrap())
            .unwrap();
        let u = filter.step(&x, &u_no, 1e-3).unwrap().to_vec();
        let report = filter.report();
        assert_eq!(u[0], -10.0, "{u_no:?}: {u:?}");
        assert_eq!(u[1], u_no[1].clamp(-10.0, 10.0), "{u_no:?}: {u:?}");
        assert_eq!(report.command_source(), CommandSource::TargetsMissed);
        assert_eq!(report.shortfall(), &[8.0, 0.0], "{u_no:?}");
        assert_eq!(report.guarantee_loss(0), Some(GuaranteeLoss::Missed));
        assert_eq!(report.guarantee_loss(1), None);
        assert_eq!(report.active(), &[0]);
    }
    // Pushed away from the wall at -1e300, the law corrects nothing, but the box
    // raises the wall's pseudo input to -10, where it needs -18: missed by 8, the
    // box's hardest braking given.
    let mut filter = InvarianceFilter::new(wall_and_floor(), StandardLaw::new())
        .unwrap()
        .with_input_limits(InputLimits::symmetric(&[10.0, 10.0]).unwrap())
        .unwrap();
    let u = filter.step(&x, &[-1e300, 0.0], 1e-3).unwrap().to_vec();
    assert_eq!(u, [-10.0, 0.0]);
    assert_eq!(filter.report().shortfall(), &[8.0, 0.0]);
    // Far from the wall at rest, clipping needs no correction anywhere: no
    // target, no shortfall, the guarantee holds.
    let x = [-1.0, 0.0, 1.0, 0.0];
    for u_no in [[-1e300, 0.0], [100.0, 1e300]] {
        let mut filter = InvarianceFilter::new(wall_and_floor(), StandardLaw::new())
            .unwrap()
            .with_input_limits(InputLimits::symmetric(&[10.0, 10.0]).unwrap())
            .unwrap();
        filter.step(&x, &u_no, 1e-3).unwrap();
        let report = filter.report();
        assert_eq!(report.command_source(), CommandSource::Clipped, "{u_no:?}");
        assert_eq!(report.max_shortfall(), 0.0);
        assert!(report.guarantee_holds());
    }
}

/// Three planes on two unit masses: the wall `q1 <= 0`, the floor `q2 >= -1`
/// and the tilted plane `q1 + q2 <= 0.5`.
fn three_planes(gamma: f64) -> LinearConstraints {
    let planes = [
        LinearConstraint::new(vec![1.0, 0.0], 0.0, gamma),
        LinearConstraint::new(vec![0.0, -1.0], -1.0, gamma),
        LinearConstraint::new(vec![1.0, 1.0], -0.5, gamma),
    ];
    LinearConstraints::cartesian_robot(&DMatrix::identity(2, 2), &planes).unwrap()
}

/// The least-shortfall command of SPEC 10.2 by brute force, for `rows` (normal,
/// bound of `a^T u`, inside its invariant set) in the box `[-bound, bound]^2`:
/// among the projections of `u_no` onto at most two of the rows' and the box's
/// lines, those in the box that meet the rows inside (all rows soft when none
/// does), the least total missing force and then the closest to `u_no`.
fn brute_force(rows: &[([f64; 2], f64, bool)], bound: f64, u_no: [f64; 2]) -> [f64; 2] {
    let mut lines: Vec<([f64; 2], f64)> = rows.iter().map(|(n, c, _)| (*n, *c)).collect();
    lines.extend([
        ([1.0, 0.0], bound),
        ([1.0, 0.0], -bound),
        ([0.0, 1.0], bound),
        ([0.0, 1.0], -bound),
    ]);
    let mut candidates = vec![u_no];
    for i in 0..lines.len() {
        let mut chosen = vec![i];
        for j in i..lines.len() {
            if j > i {
                chosen = vec![i, j];
            }
            let a = DMatrix::from_fn(chosen.len(), 2, |r, c| lines[chosen[r]].0[c]);
            if a.rank(1e-12) < chosen.len() {
                continue;
            }
            let mut u = u_no.to_vec();
            let gram = (&a * a.transpose()).lu();
            for _ in 0..3 {
                let rhs = DVector::from_fn(chosen.len(), |r, _| {
                    let (n, c) = lines[chosen[r]];
                    c - n[0] * u[0] - n[1] * u[1]
                });
                let step = a.transpose() * gram.solve(&rhs).unwrap();
                u[0] += step[0];
                u[1] += step[1];
            }
            candidates.push([u[0], u[1]]);
        }
    }
    let scale = bound.max(u_no[0].abs()).max(u_no[1].abs());
    let in_box = |u: &[f64; 2]| u.iter().all(|v| v.abs() <= bound * (1.0 + 1e-12));
    let meets = |u: &[f64; 2], (n, c, _): &([f64; 2], f64, bool)| {
        n[0] * u[0] + n[1] * u[1] - c <= 1e-12 * scale
    };
    let hard_possible = candidates
        .iter()
        .any(|u| in_box(u) && rows.iter().filter(|r| r.2).all(|r| meets(u, r)));
    let force = |u: &[f64; 2]| -> f64 {
        rows.iter()
            .filter(|r| !(hard_possible && r.2))
            .map(|(n, c, _)| (n[0] * u[0] + n[1] * u[1] - c).max(0.0) / n[0].hypot(n[1]))
            .sum()
    };
    let mut best: Option<([f64; 2], f64, f64)> = None;
    for u in candidates {
        let admissible =
            in_box(&u) && (!hard_possible || rows.iter().filter(|r| r.2).all(|r| meets(&u, r)));
        if !admissible {
            continue;
        }
        let (f, d) = (
            force(&u),
            (u[0] - u_no[0]).powi(2) + (u[1] - u_no[1]).powi(2),
        );
        let better = match &best {
            None => true,
            Some((_, bf, bd)) => f < bf - 1e-12 * scale || (f <= bf + 1e-12 * scale && d < *bd),
        };
        if better {
            best = Some((u, f, d));
        }
    }
    best.expect("the box holds a candidate").0
}

fn check_least_shortfall(seed: u64) -> Result<bool, TestCaseError> {
    let mut rng = common::Rng::new(seed);
    let gamma = -rng.log_uniform(0.0, 2.0);
    let model = three_planes(gamma);
    let bound = rng.log_uniform(-1.0, 1.0) * gamma.abs();
    let x = [
        rng.uniform(-0.3, 0.05),
        rng.uniform(-1.05, 0.3),
        rng.uniform(-2.0, 2.0),
        rng.uniform(-2.0, 2.0),
    ];
    let u_no = [
        rng.uniform(-3.0, 3.0) * bound,
        rng.uniform(-3.0, 3.0) * bound,
    ];
    let mut filter = InvarianceFilter::new(model.clone(), ChatteringReductionLaw::new())
        .unwrap()
        .with_input_limits(InputLimits::symmetric(&[bound, bound]).unwrap())
        .unwrap();
    let u = filter.step(&x, &u_no, 1e-3).unwrap().to_vec();
    let report = filter.report();
    if report.command_source() != CommandSource::TargetsMissed {
        return Ok(false);
    }
    let outputs = filter.outputs();
    let rows: Vec<([f64; 2], f64, bool)> = report
        .active()
        .iter()
        .map(|&i| {
            let a = outputs.a(i);
            let inside = invariance_function(outputs.xi(i), outputs.gamma(i)) <= 0.0;
            ([a[0], a[1]], report.targets()[i] - outputs.b(i), inside)
        })
        .collect();
    let want = brute_force(&rows, bound, u_no);
    let scale = bound.max(u_no[0].abs()).max(u_no[1].abs());
    prop_assert!(
        (u[0] - want[0]).abs() <= 1e-9 * scale && (u[1] - want[1]).abs() <= 1e-9 * scale,
        "{u:?} against {want:?}, rows {rows:?}, box {bound}"
    );
    for (p, &i) in report.active().iter().enumerate() {
        let (n, c, _) = rows[p];
        let miss = n[0] * u[0] + n[1] * u[1] - c;
        let tolerance = 1e-9 * (gamma.abs() + c.abs()) + 1e-12 * scale;
        if miss > tolerance {
            prop_assert!((report.shortfall()[i] - miss).abs() <= tolerance);
            prop_assert_eq!(report.guarantee_loss(i), Some(GuaranteeLoss::Missed));
        } else {
            prop_assert_eq!(report.shortfall()[i], 0.0);
        }
    }
    Ok(true)
}

proptest! {
    #![proptest_config(common::config(512, "proptest-regressions/fallback.txt"))]

    /// Random states near the wall, the floor and the tilted plane of two unit
    /// masses, random boxes and nominal commands, the novel law: where the box
    /// cannot meet the targets, the command is the brute-force least shortfall
    /// (SPEC 10.2) and the report's shortfall is what the command misses.
    #[test]
    fn the_least_shortfall_through_the_filter_is_the_brute_force_one(seed in any::<u64>()) {
        check_least_shortfall(seed)?;
    }
}

#[test]
fn the_property_above_meets_missed_targets() {
    // Of 200 fixed seeds, a good share reaches the least shortfall (29 when
    // written): the property checks something.
    let missed = (0..200)
        .filter(|&seed| check_least_shortfall(seed).expect("the property holds"))
        .count();
    assert!(missed >= 20, "{missed} of 200");
}
