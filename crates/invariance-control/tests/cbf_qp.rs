//! Behaviour of the CBF-QP baseline: closed-form projections for one plane
//! (relative degree 1 and 2) and for a corner of two orthogonal planes, the inactive
//! case, dependent and contradictory conditions, parameter errors, and a closed loop
//! on a double integrator pushed against a wall.

use invariance_control::{
    barrier_bound, Case, CbfQpLaw, CommandSource, ConstraintModel, ConstraintOutputs,
    CorrectiveLaw, Error, InvarianceFilter, LinearConstraint, LinearConstraints, Workspace,
};
use nalgebra::DMatrix;

/// Solver tolerance of the comparisons (Clarabel's default tolerances are 1e-8).
const TOL: f64 = 1e-6;

fn run(
    law: &mut CbfQpLaw,
    model: &impl ConstraintModel,
    x: &[f64],
    u_no: &[f64],
) -> (Vec<f64>, Workspace, ConstraintOutputs) {
    let mut out = model.outputs().unwrap();
    model.evaluate(x, &mut model.new_data(), &mut out).unwrap();
    let mut ws = Workspace::new(&out);
    let mut u = vec![f64::NAN; u_no.len()];
    law.correct(&out, u_no, 1e-3, &mut ws, &mut u).unwrap();
    (u, ws, out)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Projection of `u_no` onto the half-space `a^T u <= beta`, by hand.
fn project(u_no: &[f64], a: &[f64], beta: f64) -> Vec<f64> {
    let excess = dot(a, u_no) - beta;
    if excess <= 0.0 {
        return u_no.to_vec();
    }
    let norm2 = dot(a, a);
    u_no.iter()
        .zip(a)
        .map(|(u, ai)| u - excess * ai / norm2)
        .collect()
}

#[test]
fn relative_degree_one_plane_is_a_projection() {
    // x' = u in R^2, h = 3 x1 + 4 x2 - 1 <= 0: a = (3, 4), b = 0, xi = (h).
    let model = LinearConstraints::new(
        &DMatrix::zeros(2, 2),
        &DMatrix::identity(2, 2),
        &[LinearConstraint::new(vec![3.0, 4.0], -1.0, -1.0)],
    )
    .unwrap();
    let lambda = 5.0;
    let mut law = CbfQpLaw::new(lambda).unwrap();
    let x = [0.1, 0.1]; // y = 0.7 - 1 = -0.3
    let u_no = [2.0, 1.0]; // z_no = 10 > beta = -5 (-0.3) = 1.5
    let (u, ws, _) = run(&mut law, &model, &x, &u_no);
    let beta: f64 = -lambda * (-0.3);
    let expected = project(&u_no, &[3.0, 4.0], beta);
    // (10 - 1.5) / 25 = 0.34: u = (2 - 1.02, 1 - 1.36)
    assert!((expected[0] - 0.98).abs() < 1e-12 && (expected[1] + 0.36).abs() < 1e-12);
    for (a, b) in u.iter().zip(&expected) {
        assert!((a - b).abs() < TOL, "{u:?} vs {expected:?}");
    }
    let report = ws.report();
    assert_eq!(report.active(), &[0]);
    assert_eq!(report.cases()[0], Case::Barrier);
    assert_eq!(
        report.command_source(),
        CommandSource::BarrierQuadraticProgram
    );
    assert!((report.targets()[0] - beta).abs() < 1e-12);
}

#[test]
fn relative_degree_two_plane_is_a_projection() {
    // M q'' = u, M = 2 I2, plane q1 + q2 - 1 <= 0: a = (0.5, 0.5), b = 0.
    let mass = DMatrix::from_diagonal_element(2, 2, 2.0);
    let model = LinearConstraints::cartesian_robot(
        &mass,
        &[LinearConstraint::new(vec![1.0, 1.0], -1.0, -1.0)],
    )
    .unwrap();
    let lambda = 4.0;
    let mut law = CbfQpLaw::new(lambda).unwrap();
    let x = [0.4, 0.5, 0.2, 0.1]; // y = -0.1, y' = 0.3
    let u_no = [3.0, -1.0]; // z_no = 1.0
    let (u, ws, out) = run(&mut law, &model, &x, &u_no);
    let (y, dy): (f64, f64) = (-0.1, 0.3);
    // (s + 4)^2 = s^2 + 8 s + 16: beta = -(16 y + 8 y') = 1.6 - 2.4 = -0.8
    let beta = -(lambda * lambda * y + 2.0 * lambda * dy);
    assert!((beta + 0.8).abs() < 1e-12);
    assert!((barrier_bound(out.xi(0), lambda) - beta).abs() < 1e-12);
    let expected = project(&u_no, &[0.5, 0.5], beta);
    for (a, b) in u.iter().zip(&expected) {
        assert!((a - b).abs() < TOL, "{u:?} vs {expected:?}");
    }
    assert!((out.pseudo_input(0, &u) - beta).abs() < TOL);
    assert_eq!(ws.report().active(), &[0]);
}

fn corner_model() -> LinearConstraints {
    // M = I3, q1 <= 0.7 and q2 <= 0.5: orthogonal planes, so the projection onto
    // both half-spaces acts on each coordinate alone.
    LinearConstraints::cartesian_robot(
        &DMatrix::identity(3, 3),
        &[
            LinearConstraint::new(vec![1.0, 0.0, 0.0], -0.7, -18.0),
            LinearConstraint::new(vec![0.0, 1.0, 0.0], -0.5, -18.0),
        ],
    )
    .unwrap()
}

#[test]
fn corner_of_two_planes_clips_each_coordinate() {
    let model = corner_model();
    let lambda = 10.0;
    let mut law = CbfQpLaw::new(lambda).unwrap();
    let x = [0.69, 0.48, 0.0, 0.2, 0.1, 0.0];
    let u_no = [5.0, 4.0, -2.0];
    let (u, ws, _) = run(&mut law, &model, &x, &u_no);
    let beta1: f64 = -(100.0 * (0.69 - 0.7) + 20.0 * 0.2); // -3
    let beta2: f64 = -(100.0 * (0.48 - 0.5) + 20.0 * 0.1); // 0
    let expected = [beta1.min(5.0), beta2.min(4.0), -2.0];
    for (a, b) in u.iter().zip(&expected) {
        assert!((a - b).abs() < TOL, "{u:?} vs {expected:?}");
    }
    assert_eq!(ws.report().active(), &[0, 1]);
    assert_eq!(ws.report().cases(), &[Case::Barrier, Case::Barrier]);
}

#[test]
fn one_of_two_active_leaves_the_other_untouched() {
    let model = corner_model();
    let mut law = CbfQpLaw::new(10.0).unwrap();
    let x = [0.69, 0.2, 0.0, 0.2, 0.0, 0.0];
    let u_no = [5.0, 4.0, -2.0]; // beta2 = 30 > 4: inactive
    let (u, ws, out) = run(&mut law, &model, &x, &u_no);
    assert!((u[0] + 3.0).abs() < TOL && (u[1] - 4.0).abs() < TOL && (u[2] + 2.0).abs() < TOL);
    assert_eq!(ws.report().active(), &[0]);
    assert!(!ws.report().is_active(1));
    // An inactive constraint's target is its pseudo input under the command.
    assert_eq!(ws.report().targets()[1], out.pseudo_input(1, &u));
}

#[test]
fn inactive_case_returns_the_nominal_command_exactly() {
    let model = corner_model();
    let mut law = CbfQpLaw::default();
    let x = [0.3, 0.2, 0.0, 0.0, 0.0, 0.0];
    let u_no = [1.25, -0.5, 3.0];
    let (u, ws, _) = run(&mut law, &model, &x, &u_no);
    assert_eq!(u, u_no);
    assert!(ws.report().active().is_empty());
    assert_eq!(ws.report().command_source(), CommandSource::PassThrough);
    assert_eq!(ws.report().rounds(), 0);
}

#[test]
fn duplicated_planes_are_handled_by_the_qp() {
    // Dependent rows defeat the pseudo-inverse (17) but not the QP.
    let plane = LinearConstraint::new(vec![1.0, 0.0], -0.7, -18.0);
    let model = LinearConstraints::cartesian_robot(
        &DMatrix::identity(2, 2),
        &[plane.clone(), plane.clone(), plane],
    )
    .unwrap();
    let mut law = CbfQpLaw::new(10.0).unwrap();
    let (u, ws, _) = run(&mut law, &model, &[0.69, 0.0, 0.2, 0.0], &[5.0, 1.0]);
    assert!(
        (u[0] + 3.0).abs() < TOL && (u[1] - 1.0).abs() < TOL,
        "{u:?}"
    );
    assert_eq!(ws.report().active(), &[0, 1, 2]);
    assert_eq!(
        ws.report().command_source(),
        CommandSource::BarrierQuadraticProgram
    );
}

/// One input, two first-order outputs filled by hand: `u <= -y0` and `u >= y1`.
fn contradictory_outputs(y0: f64, y1: f64) -> ConstraintOutputs {
    let mut out = ConstraintOutputs::new(1, &[1, 1], &[-1.0, -1.0]).unwrap();
    for (i, (y, a)) in [(y0, 1.0), (y1, -1.0)].into_iter().enumerate() {
        let (xi, row, b) = out.row_mut(i);
        xi[0] = y;
        row[0] = a;
        *b = 0.0;
    }
    out
}

#[test]
fn infeasible_conditions_give_a_finite_command_and_say_so() {
    // lambda = 1: u <= -1 and u >= 1 cannot both hold.
    let mut law = CbfQpLaw::new(1.0).unwrap();
    let out = contradictory_outputs(1.0, 1.0);
    let mut ws = Workspace::new(&out);
    let mut u = [f64::NAN];
    law.correct(&out, &[0.0], 1e-3, &mut ws, &mut u).unwrap();
    assert!(u[0].is_finite());
    // Both constraints are outside their invariant sets (y = 1 > 0): the least
    // shortfall (SPEC 10.2). Every u in [-1, 1] misses the two rows by 2 in
    // total; the closest to u_no = 0 is 0, each row missed by 1.
    assert!(u[0].abs() < 1e-12, "{u:?}");
    assert_eq!(ws.report().command_source(), CommandSource::LeastShortfall);
    assert_eq!(ws.report().active(), &[0, 1]);
    assert!((ws.report().shortfall()[0] - 1.0).abs() < 1e-12);
    assert!((ws.report().shortfall()[1] - 1.0).abs() < 1e-12);
    assert!(!ws.report().guarantee_holds());

    // From u_no = 5 the closest of those is u = 1: the second row is met, the
    // first missed by 2 (least squares over the violated row gave -1, which
    // missed the second row by 2 instead; SPEC 10.2 takes the closest).
    law.correct(&out, &[5.0], 1e-3, &mut ws, &mut u).unwrap();
    assert!((u[0] - 1.0).abs() < 1e-12, "{u:?}");
    assert_eq!(ws.report().command_source(), CommandSource::LeastShortfall);
    assert_eq!(ws.report().active(), &[0, 1]);
    assert!((ws.report().shortfall()[0] - 2.0).abs() < 1e-12);
    assert_eq!(ws.report().shortfall()[1], 0.0);
    assert_eq!(
        ws.report().guarantee_loss(0),
        Some(invariance_control::GuaranteeLoss::Missed)
    );
    // The second row is met, but its state is outside its invariant set too.
    assert_eq!(
        ws.report().guarantee_loss(1),
        Some(invariance_control::GuaranteeLoss::OutsideInvariantSet)
    );
}

#[test]
fn bad_arguments_are_typed_errors() {
    let model = corner_model();
    let mut out = model.outputs().unwrap();
    model
        .evaluate(&[0.3, 0.2, 0.0, 0.0, 0.0, 0.0], &mut (), &mut out)
        .unwrap();
    let mut ws = Workspace::new(&out);
    let mut u = [0.0; 3];
    let mut law = CbfQpLaw::default();
    assert!(matches!(
        law.correct(&out, &[0.0, f64::NAN, 0.0], 1e-3, &mut ws, &mut u),
        Err(Error::NonFinite { what: "u_no", .. })
    ));
    assert!(matches!(
        law.correct(&out, &[0.0, 0.0], 1e-3, &mut ws, &mut u),
        Err(Error::DimensionMismatch { what: "u_no", .. })
    ));
    assert!(matches!(
        law.correct(&out, &[0.0; 3], 0.0, &mut ws, &mut u),
        Err(Error::InvalidSamplingInterval { .. })
    ));
    let mut three_poles = CbfQpLaw::with_poles(&[1.0, 2.0, 3.0]).unwrap();
    assert!(matches!(
        three_poles.correct(&out, &[0.0; 3], 1e-3, &mut ws, &mut u),
        Err(Error::DimensionMismatch {
            what: "poles",
            expected: 2,
            got: 3
        })
    ));
    assert!(matches!(
        CbfQpLaw::new(-2.0),
        Err(Error::InvalidParameter { name: "lambda", .. })
    ));
}

#[test]
fn per_constraint_poles_set_each_bound() {
    let model = corner_model();
    let mut law = CbfQpLaw::with_poles(&[10.0, 1.0]).unwrap();
    let x = [0.69, 0.48, 0.0, 0.2, 0.1, 0.0];
    let (u, ws, _) = run(&mut law, &model, &x, &[5.0, 4.0, 0.0]);
    let beta1 = -(100.0 * -0.01 + 20.0 * 0.2); // -3
    let beta2 = -(1.0 * -0.02 + 2.0 * 0.1); // -0.18
    assert!(
        (u[0] - beta1).abs() < TOL && (u[1] - beta2).abs() < TOL,
        "{u:?}"
    );
    assert_eq!(ws.report().active(), &[0, 1]);
    assert_eq!(law.name(), "cbf_qp");
}

/// Closed loop: a unit mass on a line, `q'' = u`, started at `(q, q') = (q0, v0)`
/// and pushed towards the wall `q <= 0.7` by a PD law aiming at `q = 1`, with
/// zero-order hold at `T_A = 1 ms` (the exact discretisation of the double
/// integrator). The barrier condition is imposed at the samples only; between them
/// the output follows the held pseudo input exactly, a parabola, sampled here at 10
/// points per interval. Returns (max h at samples, max h between, corrective
/// samples, final q).
fn closed_loop(lambda: f64, q0: f64, v0: f64) -> (f64, f64, usize, f64) {
    let model = LinearConstraints::cartesian_robot(
        &DMatrix::identity(1, 1),
        &[LinearConstraint::new(vec![1.0], -0.7, -18.0)],
    )
    .unwrap();
    let mut filter = InvarianceFilter::new(model, CbfQpLaw::new(lambda).unwrap()).unwrap();
    let t_a = 1e-3;
    let (mut q, mut v) = (q0, v0);
    let mut max_sample = f64::NEG_INFINITY;
    let mut max_between = f64::NEG_INFINITY;
    let mut corrective = 0;
    for _ in 0..3000 {
        let u_no = [400.0 * (1.0 - q) - 40.0 * v];
        let u = filter.step(&[q, v], &u_no, t_a).unwrap()[0];
        assert!(u.is_finite());
        if (u - u_no[0]).abs() > 1e-9 {
            corrective += 1;
        }
        for k in 1..=10 {
            let s = t_a * k as f64 / 10.0;
            max_between = max_between.max(q + v * s + 0.5 * u * s * s - 0.7);
        }
        q += v * t_a + 0.5 * u * t_a * t_a;
        v += u * t_a;
        max_sample = max_sample.max(q - 0.7);
    }
    eprintln!(
        "cbf_qp closed loop, lambda {lambda}, q0 {q0}, v0 {v0}: max h at samples \
         {max_sample:e}, between {max_between:e}, {corrective} corrective samples"
    );
    (max_sample, max_between, corrective, q)
}

#[test]
fn closed_loop_double_integrator_stays_below_the_wall() {
    // From rest: the critically damped barrier approach (pole -20 twice).
    let (at_samples, between, corrective, q) = closed_loop(20.0, 0.0, 0.0);
    assert!(corrective > 1000, "corrective samples: {corrective}");
    assert!(q > 0.7 - 1e-3, "q = {q}");
    assert!(at_samples <= 1e-9, "max h at samples: {at_samples:e}");
    assert!(between <= 1e-9, "max h between samples: {between:e}");
}

#[test]
fn closed_loop_fast_approach_with_a_fast_pole() {
    // 3 m/s towards the wall from 5 cm, pole -200 (T_A lambda = 0.2): the
    // condition is exact in continuous time only, so the sampled loop may
    // overshoot; this measures by how much.
    let (at_samples, between, corrective, _) = closed_loop(200.0, 0.65, 3.0);
    assert!(corrective > 0);
    assert!(at_samples <= 1e-6, "max h at samples: {at_samples:e}");
    assert!(between <= 1e-6, "max h between samples: {between:e}");
}

#[test]
fn closed_loop_with_a_pole_beyond_the_sampling_rate_violates() {
    // lambda T_A = 2: the continuous-time condition no longer describes the sampled
    // loop, and the output crosses the wall (by about 0.3 mm on this run at the
    // time of writing; the limitation the chattering-reduction law removes).
    let (_, between, _, _) = closed_loop(2000.0, 0.65, 3.0);
    assert!(between > 1e-5, "max h between samples: {between:e}");
}

#[test]
fn a_reused_solver_gives_the_same_commands_as_a_new_one() {
    let model = corner_model();
    let mut fresh = CbfQpLaw::new(10.0).unwrap();
    let mut reused = CbfQpLaw::new(10.0).unwrap().reusing_solver();
    assert!(reused.reuses_solver() && !fresh.reuses_solver());
    let mut out = model.outputs().unwrap();
    let mut ws_fresh = Workspace::new(&out);
    let mut ws_reused = Workspace::new(&out);
    let (mut u_fresh, mut u_reused) = ([0.0; 3], [0.0; 3]);
    // Corner, one plane, none, corner again: the pattern of A never changes, the
    // bounds and u_no do.
    let states = [
        ([0.69, 0.48, 0.0, 0.2, 0.1, 0.0], [5.0, 4.0, -2.0]),
        ([0.69, 0.2, 0.0, 0.2, 0.0, 0.0], [5.0, 4.0, -2.0]),
        ([0.3, 0.2, 0.0, 0.0, 0.0, 0.0], [1.25, -0.5, 3.0]),
        ([0.695, 0.49, 0.0, 0.3, 0.3, 0.0], [50.0, 40.0, 0.0]),
    ];
    for (x, u_no) in states {
        model.evaluate(&x, &mut (), &mut out).unwrap();
        fresh
            .correct(&out, &u_no, 1e-3, &mut ws_fresh, &mut u_fresh)
            .unwrap();
        reused
            .correct(&out, &u_no, 1e-3, &mut ws_reused, &mut u_reused)
            .unwrap();
        for (a, b) in u_fresh.iter().zip(&u_reused) {
            assert!((a - b).abs() < TOL, "{u_fresh:?} vs {u_reused:?}");
        }
        assert_eq!(ws_fresh.report().active(), ws_reused.report().active());
    }
    // A clone starts with its own solver and agrees too.
    let mut clone = reused.clone();
    clone
        .correct(&out, &states[0].1, 1e-3, &mut ws_reused, &mut u_reused)
        .unwrap();
    assert!(clone.reuses_solver());
}

#[test]
fn a_reused_solver_recovers_after_an_infeasible_sample() {
    let mut law = CbfQpLaw::new(1.0).unwrap().reusing_solver();
    let mut u = [f64::NAN];
    let infeasible = contradictory_outputs(1.0, 1.0);
    let mut ws = Workspace::new(&infeasible);
    law.correct(&infeasible, &[0.0], 1e-3, &mut ws, &mut u)
        .unwrap();
    assert_eq!(ws.report().command_source(), CommandSource::LeastShortfall);
    // u <= 0.5 and u >= -0.5: u_no = 2 is projected to 0.5.
    let feasible = contradictory_outputs(-0.5, -0.5);
    law.correct(&feasible, &[2.0], 1e-3, &mut ws, &mut u)
        .unwrap();
    assert!((u[0] - 0.5).abs() < TOL, "{u:?}");
    assert_eq!(
        ws.report().command_source(),
        CommandSource::BarrierQuadraticProgram
    );
    assert_eq!(ws.report().active(), &[0]);
}
