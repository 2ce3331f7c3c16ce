//! A declared model error that depends on the command, evaluated at the law's
//! command and iterated with the law (SPEC 14.6): a settled round's bound covers
//! the plant at the command the filter gives (closed form for the gain error), an
//! unsettled one withholds the guarantee, the rounds are bounded, and no round
//! allocates.

use invariance_control::{
    ChatteringReductionLaw, ConstantModelError, ConstraintOutputs, Error, GuaranteeLoss,
    InputGainError, InputLimits, InvarianceFilter, LinearConstraint, LinearConstraints,
    ModelErrorBound, MODEL_ERROR_ROUNDS,
};
use nalgebra::DMatrix;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

invariance_fixtures::install_counting_allocator!();

const T_A: f64 = 1e-3;
const MASS: f64 = 2.0;

/// `x <= 0.5` on a 2 kg mass, `gamma = -10`.
fn wall() -> LinearConstraints {
    LinearConstraints::cartesian_robot(
        &DMatrix::from_diagonal_element(1, 1, MASS),
        &[LinearConstraint::new(vec![1.0], -0.5, -10.0)],
    )
    .unwrap()
}

/// A bound `eps = scale |u|` per constraint that counts its evaluations.
struct Growing {
    scale: f64,
    at_command: Arc<AtomicUsize>,
    over_the_box: Arc<AtomicUsize>,
}

impl ModelErrorBound for Growing {
    fn bound(
        &mut self,
        _t: f64,
        _x: &[f64],
        outputs: &ConstraintOutputs,
        _limits: Option<&InputLimits>,
        eps: &mut [f64],
    ) -> Result<(), Error> {
        self.over_the_box.fetch_add(1, Ordering::Relaxed);
        eps[..outputs.len()].fill(f64::INFINITY);
        Ok(())
    }

    fn depends_on_command(&self) -> bool {
        true
    }

    fn bound_at_command(
        &mut self,
        _t: f64,
        _x: &[f64],
        outputs: &ConstraintOutputs,
        u: &[f64],
        _limits: Option<&InputLimits>,
        eps: &mut [f64],
    ) -> Result<(), Error> {
        self.at_command.fetch_add(1, Ordering::Relaxed);
        let size: f64 = u.iter().map(|v| v.abs()).sum();
        eps[..outputs.len()].fill(self.scale * size);
        Ok(())
    }
}

/// The mass 0.2 mm inside its invariant set (braking at 10 m/s^2 stops it at
/// 0.4998), moving towards the wall: the novel law corrects.
const NEAR: [f64; 2] = [0.4918, 0.4];

#[test]
fn a_settled_round_covers_the_gain_error_at_the_command_without_a_box() {
    // Without input limits the bound over the box refuses (14.2); at the command
    // it is rho |a u| (14.6), and the rounds settle.
    let rho = 0.2;
    let mut filter = InvarianceFilter::new(wall(), ChatteringReductionLaw::new())
        .unwrap()
        .with_model_error(InputGainError::new(rho).unwrap());
    let u_no = [40.0];
    let u = filter.step(&NEAR, &u_no, T_A).unwrap()[0];
    let report = filter.report();
    assert!(report.is_active(0), "the wall is threatened");
    assert!(report.guarantee_holds());
    assert_eq!(report.guarantee_loss(0), None);
    // The settled bound covers the error at the command: rho |a u| <= eps, and
    // the command meets the target on b + eps, so the truth for every gain within
    // rho meets it: a (1 + delta) u + b <= a u + b + eps <= z_c.
    let (a, eps) = (1.0 / MASS, filter.model_error()[0]);
    assert!((filter.model_error_at_command()[0] - rho * (a * u).abs()).abs() < 1e-12);
    assert!(rho * (a * u).abs() <= eps);
    let target = report.targets()[0];
    for delta in [-rho, 0.0, rho] {
        assert!(a * (1.0 + delta) * u <= target + 1e-12 * target.abs());
    }
    // The plain law's command is larger: the round took the error into account.
    let mut plain = InvarianceFilter::new(wall(), ChatteringReductionLaw::new()).unwrap();
    assert!(plain.step(&NEAR, &u_no, T_A).unwrap()[0] > u);
}

/// 2 s of a PD nominal driving the mass into the wall, the true plant's gain
/// `gain` times the model's, the exact ZOH flow; the wall's largest value at the
/// samples and 20 points inside every interval. `rho`: the declared gain error.
fn closed_loop(gain: f64, rho: Option<f64>) -> f64 {
    let filter = InvarianceFilter::new(wall(), ChatteringReductionLaw::new()).unwrap();
    let mut filter = match rho {
        Some(rho) => filter.with_model_error(InputGainError::new(rho).unwrap()),
        None => filter,
    };
    let (mut q, mut v) = (0.0_f64, 0.0_f64);
    let mut worst = f64::NEG_INFINITY;
    for _ in 0..2000 {
        let u_no = [300.0 * (0.8 - q) - 20.0 * v];
        let u = filter.step(&[q, v], &u_no, T_A).unwrap()[0];
        if filter.report().guarantee_holds() {
            assert!(filter.model_error_at_command()[0] <= filter.model_error()[0]);
        }
        let acceleration = gain * u / MASS;
        for k in 1..=20 {
            let s = T_A * k as f64 / 20.0;
            worst = worst.max(q + v * s + 0.5 * acceleration * s * s - 0.5);
        }
        q += v * T_A + 0.5 * acceleration * T_A * T_A;
        v += acceleration * T_A;
    }
    worst
}

#[test]
fn the_robust_novel_law_keeps_the_wall_on_every_gain_within_the_bound() {
    let rho = 0.3;
    for gain in [1.0 - rho, 1.0 + rho] {
        let worst = closed_loop(gain, Some(rho));
        assert!(worst <= 1e-12, "gain {gain}: the wall crossed by {worst}");
    }
    // Without the bound a plant within the same error crosses.
    let plain = closed_loop(1.0 - rho, None).max(closed_loop(1.0 + rho, None));
    // Measured: 3.6e-5 m.
    assert!(plain > 1e-9, "the plain law kept the wall ({plain})");
}

#[test]
fn an_unsettled_round_withholds_the_guarantee_after_a_bounded_number_of_rounds() {
    // eps = 2.5 |u| on a row a = 1/2: a correction of the bound by d moves u
    // by 2 d and raises the bound by 5 d, so no round settles (a bound so large
    // that the correction exceeds MAX_CORRECTION_RATIO would leave the row
    // unenforced instead).
    let (at_command, over_the_box) = (Arc::new(AtomicUsize::new(0)), Arc::new(AtomicUsize::new(0)));
    let bound = Growing {
        scale: 2.5,
        at_command: at_command.clone(),
        over_the_box: over_the_box.clone(),
    };
    let mut filter = InvarianceFilter::new(wall(), ChatteringReductionLaw::new())
        .unwrap()
        .with_model_error(bound);
    let u = filter.step(&NEAR, &[40.0], T_A).unwrap()[0];
    assert!(u.is_finite());
    let report = filter.report();
    assert!(!report.guarantee_holds());
    assert!(report.exceeds_model_error(0));
    assert_eq!(
        report.guarantee_loss(0),
        Some(GuaranteeLoss::ModelErrorExceeded)
    );
    assert!(filter.model_error_at_command()[0] > filter.model_error()[0]);
    // One evaluation per round (the first on the plain law); never the box's.
    assert_eq!(at_command.load(Ordering::Relaxed), MODEL_ERROR_ROUNDS);
    assert_eq!(over_the_box.load(Ordering::Relaxed), 0);
    // With the delay, one more at the held command.
    let counted = Arc::new(AtomicUsize::new(0));
    let mut delayed = InvarianceFilter::new(wall(), ChatteringReductionLaw::new())
        .unwrap()
        .with_model_error(Growing {
            scale: 2.5,
            at_command: counted.clone(),
            over_the_box: Arc::new(AtomicUsize::new(0)),
        })
        .with_actuation_delay();
    delayed.step(&NEAR, &[40.0], T_A).unwrap();
    assert_eq!(counted.load(Ordering::Relaxed), 1 + MODEL_ERROR_ROUNDS);
    // Where the law does not correct: the plain law, then the bound at the
    // nominal command, which settles.
    let quiet = Arc::new(AtomicUsize::new(0));
    let mut far = InvarianceFilter::new(wall(), ChatteringReductionLaw::new())
        .unwrap()
        .with_model_error(Growing {
            scale: 2.5,
            at_command: quiet.clone(),
            over_the_box: Arc::new(AtomicUsize::new(0)),
        });
    far.step(&[-1.0, 0.0], &[1.0], T_A).unwrap();
    assert!(far.report().guarantee_holds());
    assert_eq!(quiet.load(Ordering::Relaxed), 2);
}

#[test]
fn a_bound_that_does_not_depend_on_the_command_is_evaluated_once() {
    let mut filter = InvarianceFilter::new(wall(), ChatteringReductionLaw::new())
        .unwrap()
        .with_model_error(ConstantModelError::new(vec![0.7]).unwrap());
    filter.step(&NEAR, &[40.0], T_A).unwrap();
    assert_eq!(filter.model_error(), &[0.7]);
    assert_eq!(filter.model_error_at_command(), &[0.7]);
}

#[test]
fn the_rounds_allocate_nothing() {
    let limits = InputLimits::symmetric(&[60.0]).unwrap();
    let mut filter = InvarianceFilter::new(wall(), ChatteringReductionLaw::new())
        .unwrap()
        .with_input_limits(limits)
        .unwrap()
        .with_model_error(InputGainError::new(0.2).unwrap())
        .with_actuation_delay();
    filter.step(&NEAR, &[40.0], T_A).unwrap();
    let before = invariance_fixtures::allocations();
    for k in 0..200 {
        let q = 0.3 + 0.001 * k as f64;
        filter.step(&[q, 0.5], &[40.0], T_A).unwrap();
    }
    assert_eq!(invariance_fixtures::allocations() - before, 0);
}

/// A bound that is finite at the nominal command and not a number at any other.
struct NotANumberAtTheCorrection;

impl ModelErrorBound for NotANumberAtTheCorrection {
    fn bound(
        &mut self,
        _t: f64,
        _x: &[f64],
        outputs: &ConstraintOutputs,
        _limits: Option<&InputLimits>,
        eps: &mut [f64],
    ) -> Result<(), Error> {
        eps[..outputs.len()].fill(0.1);
        Ok(())
    }

    fn depends_on_command(&self) -> bool {
        true
    }

    fn bound_at_command(
        &mut self,
        _t: f64,
        _x: &[f64],
        outputs: &ConstraintOutputs,
        u: &[f64],
        _limits: Option<&InputLimits>,
        eps: &mut [f64],
    ) -> Result<(), Error> {
        let value = if u == [40.0] { 0.1 } else { f64::NAN };
        eps[..outputs.len()].fill(value);
        Ok(())
    }
}

#[test]
fn a_bound_that_is_not_a_number_at_the_command_withholds_the_guarantee() {
    let mut filter = InvarianceFilter::new(wall(), ChatteringReductionLaw::new())
        .unwrap()
        .with_model_error(NotANumberAtTheCorrection);
    let u = filter.step(&NEAR, &[40.0], T_A).unwrap()[0];
    assert!(u.is_finite() && u != 40.0, "the law corrects");
    let report = filter.report();
    assert!(report.exceeds_model_error(0));
    assert!(!report.guarantee_holds());
}

#[test]
fn at_the_boundary_the_robust_law_holds_as_the_plain_law_does() {
    // The mass at the wall at rest (h = 0, h' = 0), the nominal pushing in: case
    // 2a, target 0. The plain law's command is 0, and the gain error's bound at
    // it is 0, so the first run (the law on the model as it is) settles and the
    // robust law holds the wall with the plain law's command (SPEC 14.6). A
    // first round on the nominal command's bound would pull back by
    // G rho |a u_no| / a = 10 N.
    let (rho, u_no) = (0.2, [40.0]);
    let mut filter = InvarianceFilter::new(wall(), ChatteringReductionLaw::new())
        .unwrap()
        .with_model_error(InputGainError::new(rho).unwrap());
    let at_wall = [0.5, 0.0];
    for _ in 0..3 {
        let u = filter.step(&at_wall, &u_no, T_A).unwrap()[0];
        assert_eq!(u, 0.0);
        let report = filter.report();
        assert_eq!(report.cases()[0], invariance_control::Case::Case2a);
        assert!(report.guarantee_holds());
        assert_eq!(filter.model_error(), &[0.0]);
    }
}

#[test]
fn a_braking_command_settles_and_shrinks_to_the_bound_at_its_command() {
    // NEAR: the novel law brakes, target T = a u_p < 0 (u_p the plain law's
    // command, b = 0). Gain error rho = 0.1 at the command, eps(u) = rho |a u|.
    // Run 1, the plain law: eps(u_p) = rho |T| > 0, not settled. Run 2 on
    // eps_2 = G rho |T|: a u = T - eps_2, its bound rho (1 + G rho) |T| <= eps_2
    // (1 + G rho <= G for rho <= 0.2): settled. Run 3, the shrink, on eps_3 =
    // rho (1 + G rho) |T|: its bound rho (|T| + eps_3) <= eps_3 since
    // (1 - rho)(1 + G rho) >= 1: settled, and with one run left the command is
    // u = (T - eps_3) / a (SPEC 14.6). The fixed point is rho |T| / (1 + rho).
    let (rho, growth, u_no) = (0.1, invariance_control::MODEL_ERROR_GROWTH, [40.0]);
    let mut plain = InvarianceFilter::new(wall(), ChatteringReductionLaw::new()).unwrap();
    let u_p = plain.step(&NEAR, &u_no, T_A).unwrap()[0];
    assert!(u_p < 0.0, "the plain law brakes ({u_p})");
    let a = 1.0 / MASS;
    let target = a * u_p;
    let mut robust = InvarianceFilter::new(wall(), ChatteringReductionLaw::new())
        .unwrap()
        .with_model_error(InputGainError::new(rho).unwrap());
    let u = robust.step(&NEAR, &u_no, T_A).unwrap()[0];
    let eps_3 = rho * (1.0 + growth * rho) * target.abs();
    let expected = (target - eps_3) / a;
    assert!(
        (u - expected).abs() <= 1e-12 * expected.abs(),
        "{u} against {expected}"
    );
    assert!((robust.model_error()[0] - eps_3).abs() <= 1e-12 * eps_3);
    assert!(robust.report().guarantee_holds());
    assert!(robust.model_error_at_command()[0] <= robust.model_error()[0]);
    let fixed_point = rho * target.abs() / (1.0 + rho);
    assert!(eps_3 > fixed_point && eps_3 < growth * rho * target.abs());
}

#[test]
fn the_prediction_through_the_delay_runs_on_the_bound_at_the_held_command() {
    // One row, r = 2, a = 1/2, b = 0.1: the law reads b + eps, the prediction
    // over the held command's interval a u_held + b + eps_held (SPEC 14.3, 14.6).
    let outputs = ConstraintOutputs::new(1, &[2], &[-10.0]).unwrap();
    let mut filter = invariance_control::OutputFilter::new(outputs, ChatteringReductionLaw::new())
        .with_actuation_delay();
    {
        let (xi, a, b) = filter.outputs_mut().row_mut(0);
        xi.copy_from_slice(&[-0.3, 0.2]);
        a[0] = 0.5;
        *b = 0.1;
    }
    filter.set_held_command(&[4.0]).unwrap();
    filter.set_model_error(&[0.7]).unwrap();
    filter.set_held_model_error(&[0.25]).unwrap();
    filter.step(&[0.0], T_A).unwrap();
    let working = filter.working_outputs();
    let z_held = 0.5 * 4.0 + 0.1 + 0.25;
    let y = -0.3 + 0.2 * T_A + 0.5 * z_held * T_A * T_A;
    let dy = 0.2 + z_held * T_A;
    assert!((working.xi(0)[0] - y).abs() < 1e-15);
    assert!((working.xi(0)[1] - dy).abs() < 1e-15);
    assert_eq!(working.b(0), 0.1 + 0.7);
    // set_model_error sets both again.
    filter.set_model_error(&[0.7]).unwrap();
    filter.set_held_command(&[4.0]).unwrap();
    filter.step(&[0.0], T_A).unwrap();
    let z_held = 0.5 * 4.0 + 0.1 + 0.7;
    let dy = 0.2 + z_held * T_A;
    assert!((filter.working_outputs().xi(0)[1] - dy).abs() < 1e-15);
    assert!(filter.set_held_model_error(&[-1.0]).is_err());
    assert!(filter.set_held_model_error(&[0.1, 0.2]).is_err());
}
