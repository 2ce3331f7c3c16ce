//! The model error bounds of a payload and of errors of the inertial parameters
//! (SPEC 14.4) against the truth: the residual `z_true - (a^T tau + b)` of every
//! constraint row, from a second model that carries the payload or the scaled
//! links, never exceeds the bound for perturbations inside the declared ranges and
//! for torques inside the box; perturbations outside them exceed it, so the tests
//! can fail. A bound allocates nothing.

mod common;

use common::Rng;
use invariance_control::{
    ConstraintModel, ConstraintOutputs, InputLimits, LinkSphere, ModelErrorBound, ObstacleSphere,
    RobotConstraints,
};
use invariance_robot::{with_joint_position_limits, InertialParameterError, Model, PayloadError};
use std::sync::Arc;

invariance_fixtures::install_counting_allocator!();

fn panda() -> Model {
    Model::from_urdf_file(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/panda/panda.urdf"),
    )
    .unwrap()
}

/// Tool planes, a keep-out sphere, the joint limits and a cone: every kind of
/// row, on the given dynamics.
fn rows(model: Model) -> RobotConstraints<Model> {
    let tool = model.default_tool().index();
    let limits = model.clone();
    let set = RobotConstraints::new(model)
        .unwrap()
        .with_plane(tool, [0.0; 3], [0.86, 1.0, 0.3], -0.85, -10.0)
        .unwrap()
        .with_box(tool, [0.0; 3], [0.25, -0.2, 0.2], [0.56, 0.4, 0.7], -10.0)
        .unwrap()
        .with_keep_out_sphere(
            LinkSphere {
                link: tool,
                center: [0.0; 3],
                radius: 0.03,
            },
            ObstacleSphere {
                center: [0.31, 0.15, 0.46],
                radius: 0.05,
            },
            -10.0,
        )
        .unwrap()
        .with_orientation_cone(tool, [0.0, 0.0, 1.0], [0.0, 0.0, -1.0], 0.5, -10.0)
        .unwrap();
    with_joint_position_limits(set, &limits, -10.0, 0.0).unwrap()
}

fn effort_box(model: &Model) -> InputLimits {
    let e = model.effort_box();
    InputLimits::new(e.lower, e.upper).unwrap()
}

/// A state inside the joint limits, velocities up to 1.5 rad/s, and a torque in
/// the box, on a corner of it for every other draw (where the error is largest).
fn draw(rng: &mut Rng, model: &Model, limits: &InputLimits) -> (Vec<f64>, Vec<f64>) {
    let n = model.dof();
    let mut x: Vec<f64> = model
        .joints()
        .iter()
        .map(|j| rng.uniform(j.limits.lower.max(-2.5), j.limits.upper.min(2.5)))
        .collect();
    x.extend(rng.vector(n, 1.5));
    let corner = rng.uniform(0.0, 1.0) < 0.5;
    let tau = (0..n)
        .map(|j| {
            let (lo, hi) = (limits.lower()[j], limits.upper()[j]);
            let s = rng.uniform(0.0, 1.0);
            if corner {
                if s < 0.5 {
                    lo
                } else {
                    hi
                }
            } else {
                lo + (hi - lo) * s
            }
        })
        .collect();
    (x, tau)
}

/// `z_true,i - (a_i^T tau + b_i)` for every row, the truth from `truth`.
struct Residuals {
    model: RobotConstraints<Model>,
    truth: RobotConstraints<Model>,
    data: (
        <RobotConstraints<Model> as ConstraintModel>::Data,
        <RobotConstraints<Model> as ConstraintModel>::Data,
    ),
    outputs: (ConstraintOutputs, ConstraintOutputs),
}

impl Residuals {
    fn new(model: &Model, truth: Model) -> Self {
        let (model, truth) = (rows(model.clone()), rows(truth));
        let data = (model.new_data(), truth.new_data());
        let outputs = (model.outputs().unwrap(), truth.outputs().unwrap());
        Self {
            model,
            truth,
            data,
            outputs,
        }
    }

    fn at(&mut self, x: &[f64], tau: &[f64]) -> Vec<f64> {
        self.model
            .evaluate(x, &mut self.data.0, &mut self.outputs.0)
            .unwrap();
        self.truth
            .evaluate(x, &mut self.data.1, &mut self.outputs.1)
            .unwrap();
        (0..self.outputs.0.len())
            .map(|i| self.outputs.1.pseudo_input(i, tau) - self.outputs.0.pseudo_input(i, tau))
            .collect()
    }
}

/// Where a bound is evaluated: over the effort box (14.4) or at the torque
/// itself (14.6).
#[derive(Clone, Copy, PartialEq)]
enum Evaluated {
    OverTheBox,
    AtTheCommand,
}

/// The largest `|residual_i| / eps_i` over `draws` states and torques, each with
/// its own plant from `plant`.
fn worst_ratio(
    model: &Model,
    bound: &mut dyn ModelErrorBound,
    draws: usize,
    seed: u64,
    plant: impl FnMut(&mut Rng) -> Model,
) -> f64 {
    worst_ratio_evaluated(model, bound, Evaluated::OverTheBox, draws, seed, plant).0
}

/// As [`worst_ratio`], with the bound evaluated as `how` says; also returns the
/// median over rows and draws of `eps_i` over the box's `eps_i` (how much
/// tighter the bound at the command is).
fn worst_ratio_evaluated(
    model: &Model,
    bound: &mut dyn ModelErrorBound,
    how: Evaluated,
    draws: usize,
    seed: u64,
    mut plant: impl FnMut(&mut Rng) -> Model,
) -> (f64, f64) {
    let limits = effort_box(model);
    let mut rng = Rng::new(seed);
    let set = rows(model.clone());
    let mut data = set.new_data();
    let mut outputs = set.outputs().unwrap();
    let mut eps = vec![0.0; outputs.len()];
    let mut over_the_box = vec![0.0; outputs.len()];
    let mut worst = 0.0_f64;
    let mut tightening = Vec::new();
    for _ in 0..draws {
        let truth = plant(&mut rng);
        let (x, tau) = draw(&mut rng, model, &limits);
        set.evaluate(&x, &mut data, &mut outputs).unwrap();
        bound
            .bound(0.0, &x, &outputs, Some(&limits), &mut over_the_box)
            .unwrap();
        match how {
            Evaluated::OverTheBox => eps.copy_from_slice(&over_the_box),
            Evaluated::AtTheCommand => bound
                .bound_at_command(0.0, &x, &outputs, &tau, Some(&limits), &mut eps)
                .unwrap(),
        }
        let residual = Residuals::new(model, truth).at(&x, &tau);
        for ((r, e), b) in residual.iter().zip(&eps).zip(&over_the_box) {
            assert!(*e > 0.0 && e.is_finite());
            worst = worst.max(r.abs() / e);
            tightening.push(e / b);
        }
    }
    tightening.sort_by(f64::total_cmp);
    (worst, tightening[tightening.len() / 2])
}

const HAND_LOWER: [f64; 3] = [-0.02, -0.02, 0.0];
const HAND_UPPER: [f64; 3] = [0.02, 0.02, 0.1];

#[test]
fn a_payload_inside_the_ranges_never_exceeds_its_bound_and_one_outside_can() {
    let model = panda();
    let hand = model.frame_id("panda_hand").unwrap();
    let mut bound =
        PayloadError::new(Arc::new(model.clone()), hand, 0.5, HAND_LOWER, HAND_UPPER).unwrap();
    let inside = worst_ratio(&model, &mut bound, 300, 7, |rng| {
        let r = std::array::from_fn(|k| rng.uniform(HAND_LOWER[k], HAND_UPPER[k]));
        model.with_payload(hand, rng.uniform(0.0, 0.5), r).unwrap()
    });
    assert!(inside <= 1.0, "worst residual / bound {inside}");
    // The bound is not vacuous: the worst case over the box is met within a
    // factor of a few at the box's corners.
    assert!(inside > 0.05, "worst residual / bound {inside}");
    // Ten times the mass at the box's far corner, pushed 20 cm further out.
    let outside = worst_ratio(&model, &mut bound, 300, 7, |_| {
        model.with_payload(hand, 5.0, [0.02, 0.02, 0.3]).unwrap()
    });
    // Measured: 0.23 inside the ranges, 1.06 outside (seed 7, 300 draws).
    assert!(outside > 1.0, "worst residual / bound {outside}");
}

#[test]
fn scaled_links_inside_the_range_never_exceed_their_bound_and_outside_can() {
    let model = panda();
    let n = model.dof();
    let mut bound = InertialParameterError::new(Arc::new(model.clone()), 0.1).unwrap();
    let inside = worst_ratio(&model, &mut bound, 300, 11, |rng| {
        let scale: Vec<f64> = (0..n)
            .map(|_| {
                // Half the draws at the ends of the range, where the error is largest.
                if rng.uniform(0.0, 1.0) < 0.5 {
                    if rng.uniform(0.0, 1.0) < 0.5 {
                        0.9
                    } else {
                        1.1
                    }
                } else {
                    rng.uniform(0.9, 1.1)
                }
            })
            .collect();
        model.with_scaled_inertias(&scale).unwrap()
    });
    assert!(inside <= 1.0, "worst residual / bound {inside}");
    assert!(inside > 0.05, "worst residual / bound {inside}");
    let outside = worst_ratio(&model, &mut bound, 300, 11, |rng| {
        let scale: Vec<f64> = (0..n)
            .map(|_| {
                if rng.uniform(0.0, 1.0) < 0.5 {
                    0.4
                } else {
                    1.6
                }
            })
            .collect();
        model.with_scaled_inertias(&scale).unwrap()
    });
    // Measured: 0.56 inside the range, 10.0 with 60 % (seed 11, 300 draws).
    assert!(outside > 1.0, "worst residual / bound {outside}");
}

#[test]
fn the_bounds_refuse_without_a_box_and_check_their_inputs() {
    let model = Arc::new(panda());
    let hand = model.frame_id("panda_hand").unwrap();
    let set = rows((*model).clone());
    let mut data = set.new_data();
    let mut outputs = set.outputs().unwrap();
    let n = model.dof();
    let mut x = vec![0.0; 2 * n];
    x[3] = -2.0;
    x[5] = 1.9;
    set.evaluate(&x, &mut data, &mut outputs).unwrap();
    let mut eps = vec![0.0; outputs.len()];
    let mut payload = PayloadError::new(model.clone(), hand, 0.5, HAND_LOWER, HAND_UPPER).unwrap();
    let mut inertia = InertialParameterError::new(model.clone(), 0.1).unwrap();
    for bound in [
        &mut payload as &mut dyn ModelErrorBound,
        &mut inertia as &mut dyn ModelErrorBound,
    ] {
        assert!(bound.bound(0.0, &x, &outputs, None, &mut eps).is_err());
        let open = InputLimits::new(vec![f64::NEG_INFINITY; n], vec![f64::INFINITY; n]).unwrap();
        assert!(bound
            .bound(0.0, &x, &outputs, Some(&open), &mut eps)
            .is_err());
        let limits = effort_box(&model);
        assert!(bound
            .bound(0.0, &x[..n], &outputs, Some(&limits), &mut eps)
            .is_err());
        assert!(bound
            .bound(0.0, &x, &outputs, Some(&limits), &mut eps[1..])
            .is_err());
        bound
            .bound(0.0, &x, &outputs, Some(&limits), &mut eps)
            .unwrap();
        assert!(eps.iter().all(|e| *e > 0.0 && e.is_finite()));
    }
    // No error of no size is no bound: zero mass and zero relative error give 0.
    let mut none = PayloadError::new(model.clone(), hand, 0.0, HAND_LOWER, HAND_UPPER).unwrap();
    none.bound(0.0, &x, &outputs, Some(&effort_box(&model)), &mut eps)
        .unwrap();
    assert!(eps.iter().all(|e| *e == 0.0));
    assert!(PayloadError::new(model.clone(), hand, -0.1, HAND_LOWER, HAND_UPPER).is_err());
    assert!(PayloadError::new(model.clone(), hand, 0.5, HAND_UPPER, HAND_LOWER).is_err());
    assert!(InertialParameterError::new(model.clone(), 1.0).is_err());
    assert!(InertialParameterError::new(model.clone(), -0.1).is_err());
    assert!(InertialParameterError::new(model.clone(), 0.1)
        .unwrap()
        .with_damping(vec![0.1; n - 1])
        .is_err());
    assert!(model.with_payload(hand, f64::NAN, [0.0; 3]).is_err());
    assert!(model.with_scaled_inertias(&vec![1.0; n - 1]).is_err());
    assert!(model.with_scaled_inertias(&vec![0.0; n]).is_err());
}

#[test]
fn a_bound_allocates_nothing() {
    let model = Arc::new(panda());
    let hand = model.frame_id("panda_hand").unwrap();
    let set = rows((*model).clone());
    let mut data = set.new_data();
    let mut outputs = set.outputs().unwrap();
    let limits = effort_box(&model);
    let mut eps = vec![0.0; outputs.len()];
    let n = model.dof();
    let mut payload = PayloadError::new(model.clone(), hand, 0.5, HAND_LOWER, HAND_UPPER)
        .unwrap()
        .with_damping(vec![0.1; n])
        .unwrap();
    let mut inertia = InertialParameterError::new(model.clone(), 0.1).unwrap();
    let mut rng = Rng::new(3);
    for bound in [
        &mut payload as &mut dyn ModelErrorBound,
        &mut inertia as &mut dyn ModelErrorBound,
    ] {
        let (x, _) = draw(&mut rng, &model, &limits);
        set.evaluate(&x, &mut data, &mut outputs).unwrap();
        let before = invariance_fixtures::allocations();
        for _ in 0..10 {
            bound
                .bound(0.0, &x, &outputs, Some(&limits), &mut eps)
                .unwrap();
        }
        assert_eq!(invariance_fixtures::allocations() - before, 0);
    }
}

/// The payload bound at the command (SPEC 14.6), `m_max max_v |J_v a_i| max_v
/// |p''_v - g|`, on the draws of the box test: never exceeded inside the ranges,
/// exceeded by a payload outside them, and much tighter than the bound over the
/// box.
#[test]
fn a_payload_bound_at_the_command_holds_inside_the_ranges_and_is_tighter() {
    let model = panda();
    let hand = model.frame_id("panda_hand").unwrap();
    let mut bound =
        PayloadError::new(Arc::new(model.clone()), hand, 0.5, HAND_LOWER, HAND_UPPER).unwrap();
    let (inside, tightening) =
        worst_ratio_evaluated(&model, &mut bound, Evaluated::AtTheCommand, 300, 7, |rng| {
            let r = std::array::from_fn(|k| rng.uniform(HAND_LOWER[k], HAND_UPPER[k]));
            model.with_payload(hand, rng.uniform(0.0, 0.5), r).unwrap()
        });
    assert!(inside <= 1.0, "worst residual / bound {inside}");
    assert!(inside > 0.3, "worst residual / bound {inside}");
    assert!(
        tightening < 0.5,
        "median bound at the command / over the box {tightening}"
    );
    let (outside, _) =
        worst_ratio_evaluated(&model, &mut bound, Evaluated::AtTheCommand, 300, 7, |_| {
            model.with_payload(hand, 0.6, [0.02, 0.02, 0.12]).unwrap()
        });
    // Measured (seed 7, 300 draws): 0.948 inside, the median bound 0.19 of the
    // box's; 1.07 with 0.6 kg 2 cm beyond the box.
    assert!(outside > 1.0, "worst residual / bound {outside}");
}

/// The inertial-parameter bound at the command (SPEC 14.6), first order per row
/// plus the second-order remainder: never exceeded inside the range, exceeded
/// outside it, and tighter than the bound over the box.
#[test]
fn scaled_links_bound_at_the_command_holds_inside_the_range_and_is_tighter() {
    let model = panda();
    let n = model.dof();
    let mut bound = InertialParameterError::new(Arc::new(model.clone()), 0.1).unwrap();
    let ends = |rng: &mut Rng, low: f64, high: f64| -> Vec<f64> {
        (0..n)
            .map(|_| {
                if rng.uniform(0.0, 1.0) < 0.5 {
                    low
                } else {
                    high
                }
            })
            .collect()
    };
    let (inside, tightening) = worst_ratio_evaluated(
        &model,
        &mut bound,
        Evaluated::AtTheCommand,
        300,
        11,
        |rng| {
            let scale = if rng.uniform(0.0, 1.0) < 0.5 {
                ends(rng, 0.9, 1.1)
            } else {
                (0..n).map(|_| rng.uniform(0.9, 1.1)).collect()
            };
            model.with_scaled_inertias(&scale).unwrap()
        },
    );
    assert!(inside <= 1.0, "worst residual / bound {inside}");
    assert!(inside > 0.3, "worst residual / bound {inside}");
    assert!(
        tightening < 0.5,
        "median bound at the command / over the box {tightening}"
    );
    let (outside, _) = worst_ratio_evaluated(
        &model,
        &mut bound,
        Evaluated::AtTheCommand,
        300,
        11,
        |rng| model.with_scaled_inertias(&ends(rng, 0.85, 1.15)).unwrap(),
    );
    // Measured (seed 11, 300 draws): 0.515 inside, the median bound 0.12 of the
    // box's; 1.51 with 15 %.
    assert!(outside > 1.0, "worst residual / bound {outside}");
}
