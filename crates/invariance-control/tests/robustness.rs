//! When the plant is not the model (SPEC 14): on random two-axis Cartesian robots
//! whose true input gain differs from the model's by up to `rho` and which feel a
//! disturbance of up to `d` on the acceleration, the robust novel law (the model
//! error declared, `b + eps`, 14.1) keeps every plane non-positive at the samples
//! and between them; without the bound the same plants are crossed, so the
//! property can fail. One sample of actuation delay: predicting through it
//! (14.3) keeps the planes, ignoring it does not.

use invariance_control::{
    ChatteringReductionLaw, ConstantModelError, InputGainError, InputLimits, InvarianceFilter,
    LinearConstraint, LinearConstraints, ModelErrorSum, SmoothBrakingLaw,
};
use invariance_fixtures::splitmix::SplitMix64;
use nalgebra::DMatrix;
use proptest::prelude::*;

const T_A: f64 = 1e-3;
const MASS: f64 = 2.0;
/// The force box on each axis, N.
const FORCE: f64 = 400.0;

/// A random plant: the gain error, the disturbance's size and phase, the planes'
/// tilt, gamma and the target the nominal drives to.
#[derive(Clone, Debug)]
struct Case {
    gain: [f64; 2],
    disturbance: f64,
    phase: f64,
    tilt: f64,
    gamma: f64,
    target: [f64; 2],
}

fn case(rng: &mut SplitMix64, rho: f64, d: f64) -> Case {
    Case {
        gain: [
            rng.uniform(1.0 - rho, 1.0 + rho),
            rng.uniform(1.0 - rho, 1.0 + rho),
        ],
        disturbance: d,
        phase: rng.uniform(0.0, std::f64::consts::TAU),
        tilt: rng.uniform(0.2, 1.5),
        gamma: rng.uniform(-30.0, -8.0),
        target: [rng.uniform(0.8, 1.6), rng.uniform(0.8, 1.6)],
    }
}

/// `x1 <= 0.5`, `x2 <= 0.6` and the tilted plane `tilt x1 + x2 <= 0.9`.
fn model(gamma: f64) -> LinearConstraints {
    LinearConstraints::cartesian_robot(
        &DMatrix::from_diagonal_element(2, 2, MASS),
        &[
            LinearConstraint::new(vec![1.0, 0.0], -0.5, gamma),
            LinearConstraint::new(vec![0.0, 1.0], -0.6, gamma),
        ],
    )
    .unwrap()
}

fn model_with_tilt(case: &Case) -> (LinearConstraints, Vec<[f64; 3]>) {
    let planes = vec![[1.0, 0.0, -0.5], [0.0, 1.0, -0.6], [case.tilt, 1.0, -0.9]];
    let constraints: Vec<LinearConstraint> = planes
        .iter()
        .map(|p| LinearConstraint::new(vec![p[0], p[1]], p[2], case.gamma))
        .collect();
    let model = LinearConstraints::cartesian_robot(
        &DMatrix::from_diagonal_element(2, 2, MASS),
        &constraints,
    )
    .unwrap();
    (model, planes)
}

/// The disturbance on both axes, held over each interval (piecewise constant,
/// so the true flow is exact), `|d| <= case.disturbance`.
fn disturbance(case: &Case, k: usize) -> [f64; 2] {
    let t = k as f64 * T_A;
    [
        case.disturbance * (7.0 * t + case.phase).sin(),
        case.disturbance * (5.0 * t + 2.0 * case.phase).cos(),
    ]
}

/// Runs 2 s of the PD nominal towards the target; returns the largest value of
/// every plane over the samples and 20 points inside every interval. `robust`:
/// the filter declares the gain error `rho` and the disturbance `d`; `delay`: the
/// plant applies each command one sample late, and `predict` makes the filter
/// predict through it.
fn run(case: &Case, rho: f64, robust: bool, delay: bool, predict: bool) -> f64 {
    let (model, planes) = model_with_tilt(case);
    let box_limits = InputLimits::symmetric(&[FORCE, FORCE]).unwrap();
    let filter = InvarianceFilter::new(model, ChatteringReductionLaw::new())
        .unwrap()
        .with_input_limits(box_limits)
        .unwrap();
    let filter = if robust {
        let bound = ModelErrorSum::new(
            InputGainError::new(rho).unwrap(),
            // The disturbance acts on each axis: plane i feels up to
            // (|c_i1| + |c_i2|) d of it in its pseudo input.
            ConstantModelError::new(
                planes
                    .iter()
                    .map(|p| (p[0].abs() + p[1].abs()) * case.disturbance)
                    .collect(),
            )
            .unwrap(),
            planes.len(),
        );
        filter.with_model_error(bound)
    } else {
        filter
    };
    let mut filter = if predict {
        filter.with_actuation_delay()
    } else {
        filter
    };
    let (mut q, mut v) = ([0.0_f64; 2], [0.0_f64; 2]);
    let mut applied = [0.0_f64; 2];
    let mut worst = f64::NEG_INFINITY;
    for k in 0..2000 {
        let t = k as f64 * T_A;
        let u_no = [
            300.0 * (case.target[0] - q[0]) - 40.0 * v[0],
            300.0 * (case.target[1] - q[1]) - 40.0 * v[1],
        ];
        let x = [q[0], q[1], v[0], v[1]];
        let u = match filter.step_at(t, &x, &u_no, T_A) {
            Ok(u) => [u[0], u[1]],
            Err(e) => panic!("step {k}: {e}"),
        };
        let acting = if delay { applied } else { u };
        applied = u;
        let d = disturbance(case, k);
        let acceleration = [
            case.gain[0] * acting[0] / MASS + d[0],
            case.gain[1] * acting[1] / MASS + d[1],
        ];
        for j in 1..=20 {
            let s = T_A * j as f64 / 20.0;
            let p = [
                q[0] + v[0] * s + 0.5 * acceleration[0] * s * s,
                q[1] + v[1] * s + 0.5 * acceleration[1] * s * s,
            ];
            for plane in &planes {
                worst = worst.max(plane[0] * p[0] + plane[1] * p[1] + plane[2]);
            }
        }
        for i in 0..2 {
            q[i] += v[i] * T_A + 0.5 * acceleration[i] * T_A * T_A;
            v[i] += acceleration[i] * T_A;
        }
    }
    worst
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Proposition 2 for every plant within the declared bound (SPEC 14.1).
    #[test]
    fn the_robust_novel_law_keeps_every_plant_within_the_bound(
        seed in any::<u64>(),
        rho in 0.0..0.3_f64,
        d in 0.0..3.0_f64,
    ) {
        let case = case(&mut SplitMix64::new(seed), rho, d);
        let worst = run(&case, rho, true, false, false);
        prop_assert!(worst <= 1e-12, "{case:?}: crossed by {worst:e}");
    }
}

#[test]
fn without_the_bound_the_same_plants_are_crossed() {
    let mut rng = SplitMix64::new(11);
    let (rho, d) = (0.25, 2.5);
    let mut crossed = 0;
    for _ in 0..12 {
        let case = case(&mut rng, rho, d);
        assert!(run(&case, rho, true, false, false) <= 1e-12);
        if run(&case, rho, false, false, false) > 1e-6 {
            crossed += 1;
        }
    }
    assert!(
        crossed >= 6,
        "only {crossed} of 12 plants crossed without the bound"
    );
}

#[test]
fn predicting_through_one_sample_of_delay_keeps_the_planes() {
    let mut rng = SplitMix64::new(5);
    let mut ignored = 0;
    for _ in 0..8 {
        let exact = Case {
            gain: [1.0, 1.0],
            disturbance: 0.0,
            ..case(&mut rng, 0.0, 0.0)
        };
        let predicted = run(&exact, 0.0, false, true, true);
        assert!(predicted <= 1e-12, "{exact:?}: {predicted:e}");
        if run(&exact, 0.0, false, true, false) > 1e-6 {
            ignored += 1;
        }
    }
    assert!(
        ignored >= 4,
        "ignoring the delay crossed only {ignored} of 8"
    );
}

#[test]
fn the_model_error_is_b_plus_eps_for_every_law() {
    // Wall 2.6 mm away at 0.3 m/s, the smooth law: the robust command equals the
    // plain one on outputs whose drift term is raised by eps (SPEC 14.2).
    let eps = 1.5;
    let x = [0.4974, 0.0, 0.3, 0.0];
    let u_no = [100.0, 0.0];
    let mut robust = InvarianceFilter::new(model(-18.0), SmoothBrakingLaw::default())
        .unwrap()
        .with_model_error(ConstantModelError::uniform(eps, 2).unwrap());
    let u = robust.step(&x, &u_no, T_A).unwrap().to_vec();
    assert_eq!(robust.model_error(), &[eps, eps]);
    let mut plain = invariance_control::OutputFilter::new(
        robust.outputs().clone(),
        SmoothBrakingLaw::default(),
    );
    for i in 0..2 {
        *plain.outputs_mut().row_mut(i).2 += eps;
    }
    let v = plain.step(&u_no, T_A).unwrap();
    assert_eq!(u, v);
    // The robust brake is harder by eps on the row: a (u_robust - u_plain) = -eps.
    let mut exact = InvarianceFilter::new(model(-18.0), SmoothBrakingLaw::default()).unwrap();
    let w = exact.step(&x, &u_no, T_A).unwrap();
    assert!(((u[0] - w[0]) / MASS + eps).abs() < 1e-9, "{u:?} {w:?}");
    // A bound of the wrong length is an error, not a panic.
    let mut wrong = InvarianceFilter::new(model(-18.0), SmoothBrakingLaw::default())
        .unwrap()
        .with_model_error(ConstantModelError::uniform(eps, 3).unwrap());
    assert!(wrong.step(&x, &u_no, T_A).is_err());
}
