//! Constraints that move (SPEC 11): Proposition 2 for a linear constraint whose
//! offset is a piecewise polynomial of time, `r` = 1 to 3, with the novel law, on
//! the exact zero-order-hold simulation of the fixtures; and the bound on the
//! prediction error when the `r`-th derivative of the motion changes inside an
//! interval. The module `time_as_a_state` checks the library's time adapter
//! (`TimeVaryingConstraints`) against the moving plane, finite differences and the
//! closed-form prediction error of a sphere at constant speed.
//!
//! The plant is a chain of integrators `x^(r) = g^T u` (drift-free, so the only
//! time dependence of the pseudo input is the motion's). The motion `m(t)` has a
//! piecewise-constant `m^(r)` with knots on sample times and is `r - 1` times
//! continuously differentiable (it is built by integrating `m^(r)` exactly), so the
//! prediction (10) is exact on every interval and the proposition must hold to
//! rounding. The continuous output `y(t_k + s) = k x_1(s) + d + m(t_k + s)` is
//! checked at the fixtures' 50 interior points and the end of every interval; the
//! tolerance is that of `tests/propositions.rs` (`1e-9 max(1, scale)`, derived
//! there), with the motion's size counted in the scale.

mod common;

use common::{check_points, config, horner, run_closed_loop, Rng, ZeroOrderHold};
use invariance_control::{
    invariance_function, prediction_polynomial, ChatteringReductionLaw, ConstraintModel,
    InvarianceFilter, LinearConstraint, LinearConstraints, PiecewisePolynomial, StandardLaw,
};
use nalgebra::DMatrix;
use proptest::prelude::*;
use std::ops::ControlFlow;

const REGRESSIONS: &str = "proptest-regressions/moving_constraints.txt";
const STEPS: usize = 2000;
const TOL_RELATIVE: f64 = 1e-9;

fn factorial(j: usize) -> f64 {
    (1..=j).product::<usize>() as f64
}

#[derive(Clone, Debug)]
struct MovingSpec {
    relative_degree: usize,
    inputs: usize,
    sampling_interval: f64,
    gamma: f64,
    /// Mean nominal pseudo input in units of `|gamma|`: the outward push.
    push: f64,
    /// Size of `m^(r)` in units of `|gamma|`.
    motion_size: f64,
    /// Degree of the pieces above `r` (0: the exact case) and knots off the samples.
    excess_degree: usize,
    off_grid: bool,
    seed: u64,
}

/// A motion on `[0, end]` built from its highest derivative: on each piece the
/// derivative of order `top` is a random polynomial of degree `excess` (degree 0:
/// constant), and the lower derivatives are carried across the knots, so that the
/// motion is `top - 1` times continuously differentiable. Knots are whole numbers
/// of samples apart, shifted by a fraction of a sample when `off_grid`.
fn motion(
    rng: &mut Rng,
    top: usize,
    excess: usize,
    size: f64,
    t: f64,
    end: f64,
    off_grid: bool,
) -> PiecewisePolynomial {
    let mut knots = vec![0.0];
    let mut pieces = Vec::new();
    // Derivatives 0..top-1 at the current knot.
    let mut at_knot = vec![0.0; top];
    let mut k = 0usize;
    while *knots.last().unwrap_or(&0.0) < end {
        let length = 1 + (rng.unit() * 300.0) as usize;
        k += length;
        let shift = if off_grid { rng.uniform(0.1, 0.9) } else { 0.0 };
        let next = (k as f64 + shift) * t;
        let start = *knots.last().unwrap_or(&0.0);
        let h = next - start;
        // Coefficients in powers of (t - start): c_p = m^(p)(start) / p! for p < top,
        // then the top derivative's polynomial integrated `top` times.
        let mut c: Vec<f64> = at_knot
            .iter()
            .enumerate()
            .map(|(p, v)| v / factorial(p))
            .collect();
        for e in 0..=excess {
            // m^(top) = sum_e w_e s^e / h^e contributes w_e / h^e s^(e + top) e! / (e + top)!.
            let w = size * rng.uniform(-1.0, 1.0);
            c.push(w / h.powi(e as i32) * factorial(e) / factorial(e + top));
        }
        // Derivatives at the next knot, from the piece.
        for (q, slot) in at_knot.iter_mut().enumerate() {
            *slot = (q..c.len())
                .map(|p| c[p] * factorial(p) / factorial(p - q) * h.powi((p - q) as i32))
                .sum();
        }
        pieces.push(c);
        knots.push(next);
    }
    PiecewisePolynomial::new(knots, &pieces).expect("valid motion")
}

struct MovingPlant {
    drift: DMatrix<f64>,
    input: DMatrix<f64>,
    k: f64,
    d: f64,
    a: Vec<f64>,
    x0: Vec<f64>,
    motion: PiecewisePolynomial,
}

fn moving_plant(spec: &MovingSpec, rng: &mut Rng) -> MovingPlant {
    let r = spec.relative_degree;
    let m = spec.inputs;
    let t = spec.sampling_interval;
    let gamma = spec.gamma;
    let tau = STEPS as f64 * t / 4.0;
    let k = rng.signed(0.5, 2.0);
    let d = rng.uniform(-2.0, 2.0);
    let g: Vec<f64> = (0..m).map(|_| rng.signed(0.2, 2.0)).collect();
    let mut drift = DMatrix::zeros(r, r);
    for j in 0..r - 1 {
        drift[(j, j + 1)] = 1.0;
    }
    let input = DMatrix::from_fn(r, m, |i, j| if i == r - 1 { g[j] } else { 0.0 });
    let motion = motion(
        rng,
        r,
        spec.excess_degree,
        spec.motion_size * gamma.abs(),
        t,
        (STEPS + 2) as f64 * t,
        spec.off_grid,
    );
    // Output state inside the invariant set, then the plant state that gives it:
    // y^(j) = k x_(j+1) + d [j = 0] + m^(j)(0).
    let mut xi = vec![0.0; r];
    for (j, xij) in xi.iter_mut().enumerate().skip(1) {
        *xij = rng.uniform(-1.0, 1.0) * 0.5 * gamma.abs() * tau.powi((r - j) as i32)
            / factorial(r - j);
    }
    let reach = gamma.abs() * tau.powi(r as i32) / factorial(r);
    let slack = if rng.unit() < 0.15 {
        0.0
    } else {
        rng.unit().powi(2) * reach
    };
    xi[0] = -invariance_function(&xi, gamma) - slack;
    let mut m0 = vec![0.0; r];
    motion.derivatives(0.0, &mut m0);
    let x0 = (0..r)
        .map(|j| (xi[j] - m0[j] - if j == 0 { d } else { 0.0 }) / k)
        .collect();
    MovingPlant {
        drift,
        input,
        k,
        d,
        a: g.iter().map(|v| k * v).collect(),
        x0,
        motion,
    }
}

#[derive(Debug, Default)]
struct Outcome {
    /// First violation: (step, s, y, tolerance).
    violation: Option<(usize, f64, f64, f64)>,
    /// Largest `|y - p| - bound` over the run, with the bound of SPEC 11.
    worst_excess_over_bound: f64,
    /// Largest prediction error `|y - p|`.
    worst_prediction_error: f64,
    /// Samples at which the law corrected.
    corrections: usize,
}

fn simulate(spec: &MovingSpec, exact_law: bool) -> Outcome {
    let mut rng = Rng::new(spec.seed);
    let plant = moving_plant(spec, &mut rng);
    let r = spec.relative_degree;
    let t = spec.sampling_interval;
    let mut c = vec![0.0; r];
    c[0] = plant.k;
    let model = LinearConstraints::new(
        &plant.drift,
        &plant.input,
        &[LinearConstraint::new(c.clone(), plant.d, spec.gamma)],
    )
    .expect("valid chain")
    .with_motion(0, plant.motion.clone())
    .expect("one constraint");
    assert_eq!(model.relative_degrees(), &[r]);
    let law: Box<dyn invariance_control::CorrectiveLaw> = if exact_law {
        Box::new(ChatteringReductionLaw::new())
    } else {
        Box::new(StandardLaw::new())
    };
    let mut filter = InvarianceFilter::new(model, law).expect("valid filter");
    let zoh = ZeroOrderHold::new(&plant.drift, &plant.input);
    let a_norm2: f64 = plant.a.iter().map(|v| v * v).sum();
    let z_scale = spec.gamma.abs();
    let mut walk = 0.0_f64;
    let mut outcome = Outcome {
        worst_excess_over_bound: f64::NEG_INFINITY,
        ..Outcome::default()
    };
    let motion = plant.motion.clone();
    let mut top = vec![0.0; r + 1];
    let _ = run_closed_loop(
        &mut filter,
        &zoh,
        &plant.x0,
        t,
        STEPS,
        |step, _| {
            walk = (walk + rng.uniform(-0.1, 0.1)).clamp(-1.0, 1.0);
            let z_nominal = z_scale * (spec.push + walk);
            let mut now = vec![0.0; r + 1];
            motion.derivatives(step as f64 * t, &mut now);
            plant
                .a
                .iter()
                .map(|a| a * (z_nominal - now[r]) / a_norm2)
                .collect()
        },
        |interval| {
            let start = interval.step as f64 * t;
            let outputs = interval.filter.outputs();
            let xi = outputs.xi(0).to_vec();
            let z = outputs.pseudo_input(0, interval.u);
            if interval.filter.report().command_source()
                != invariance_control::CommandSource::PassThrough
            {
                outcome.corrections += 1;
            }
            let (output, scale) = interval.flow.output_polynomial(&c, plant.d, t);
            // SPEC 11: |y - p| <= T^r / r! max_s |m^(r)(t_k + s) - m^(r)(t_k)|.
            motion.derivatives(start, &mut top);
            let at_start = top[r];
            let mut change: f64 = 0.0;
            let mut samples = Vec::new();
            for s in check_points(t) {
                let m = motion.value(start + s);
                motion.derivatives(start + s, &mut top);
                change = change.max((top[r] - at_start).abs());
                samples.push((s, horner(&output, s) + m, m));
            }
            for (s, y, m) in samples {
                let tol = TOL_RELATIVE * scale.max(m.abs()).max(1.0);
                if y > tol && outcome.violation.is_none() {
                    outcome.violation = Some((interval.step, s, y, tol));
                }
                let error = (y - prediction_polynomial(&xi, z, s)).abs();
                let bound = t.powi(r as i32) / factorial(r) * change;
                outcome.worst_prediction_error = outcome.worst_prediction_error.max(error);
                outcome.worst_excess_over_bound =
                    outcome.worst_excess_over_bound.max(error - bound - tol);
            }
            if outcome.violation.is_some() && exact_law && spec.excess_degree == 0 && !spec.off_grid
            {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        },
    );
    outcome
}

fn moving_spec(excess_degree: usize, off_grid: bool) -> impl Strategy<Value = MovingSpec> {
    (
        1usize..=3,
        1usize..=2,
        -4.0f64..-2.0,
        -1.0f64..2.0,
        0.0f64..1.0,
        0.0f64..3.0,
        any::<u64>(),
    )
        .prop_map(
            move |(relative_degree, inputs, log_t, log_gamma, push, motion_size, seed)| {
                MovingSpec {
                    relative_degree,
                    inputs,
                    sampling_interval: 10f64.powf(log_t),
                    gamma: -(10f64.powf(log_gamma)),
                    push,
                    motion_size,
                    excess_degree,
                    off_grid,
                    seed,
                }
            },
        )
}

proptest! {
    #![proptest_config(config(256, REGRESSIONS))]

    /// Proposition 2 for a moving linear constraint: piecewise-polynomial motion of
    /// degree r with knots on samples, r = 1 to 3, novel law, exact ZOH flow.
    #[test]
    fn proposition_2_moving_linear_constraint(spec in moving_spec(0, false)) {
        let outcome = simulate(&spec, true);
        prop_assert!(
            outcome.violation.is_none(),
            "violation (step, s, y, tol) = {:?}", outcome.violation
        );
        // The prediction is exact: the error is rounding.
        prop_assert!(outcome.worst_excess_over_bound <= 0.0, "{outcome:?}");
    }

    /// Otherwise (motion of degree r + 1 or r + 2, knots between samples) the output
    /// leaves the prediction by at most T^r / r! times the change of m^(r) over the
    /// interval (SPEC 11).
    #[test]
    fn prediction_error_is_within_the_bound_of_the_motion(
        spec in (1usize..=2, any::<bool>()).prop_flat_map(|(e, g)| moving_spec(e, g))
    ) {
        let outcome = simulate(&spec, true);
        prop_assert!(outcome.worst_excess_over_bound <= 0.0, "{outcome:?}");
    }
}

fn fixed_spec(i: u64, excess_degree: usize, off_grid: bool) -> MovingSpec {
    let mut rng = Rng::new(0xBEEF ^ i.wrapping_mul(0x9E37_79B9));
    MovingSpec {
        relative_degree: 1 + (i % 3) as usize,
        inputs: 1 + (i / 3 % 2) as usize,
        sampling_interval: rng.log_uniform(-4.0, -2.0),
        gamma: -rng.log_uniform(-1.0, 2.0),
        push: 0.5 + 0.5 * rng.unit(),
        motion_size: 1.0 + 2.0 * rng.unit(),
        excess_degree,
        off_grid,
        seed: rng.next_u64(),
    }
}

/// The setting is not vacuous: the law corrects in every run, the standard law
/// violates in the same setting (so the oracle can fail), and a motion that is not
/// exact makes a prediction error far above rounding that the bound covers.
#[test]
fn the_moving_runs_are_not_vacuous() {
    let runs = 12;
    let mut standard_violations = 0;
    for i in 0..runs {
        let spec = fixed_spec(i, 0, false);
        let novel = simulate(&spec, true);
        assert!(novel.violation.is_none(), "{spec:?}: {novel:?}");
        assert!(novel.corrections > 0, "{spec:?}: never corrected");
        if simulate(&spec, false).violation.is_some() {
            standard_violations += 1;
        }
        let inexact = simulate(&fixed_spec(i, 1, true), true);
        assert!(inexact.worst_excess_over_bound <= 0.0, "{inexact:?}");
        assert!(
            inexact.worst_prediction_error
                > 1e-6 * spec.sampling_interval.powi(spec.relative_degree as i32 + 1),
            "{inexact:?}"
        );
    }
    eprintln!("moving constraints: standard law violates in {standard_violations} of {runs} runs");
    assert!(standard_violations > 0);
}

/// Automatic differentiation takes time as a state with derivative 1 (SPEC 11):
/// the plant `q'' = u / 15` becomes `(q, q', tau)` with `tau' = 1`, and the moving
/// wall `q - 0.7 + m(tau) <= 0` with `m(tau) = 0.02 tau^2 - 0.01 tau^3` is a
/// time-invariant constraint of that plant. Its outputs equal those of the moving
/// linear constraint at `t = tau`. (Written by hand: the library's adapter
/// `TimeVaryingConstraints` does the same, see `time_as_a_state`.)
#[test]
fn automatic_differentiation_with_time_as_a_state_equals_the_moving_plane() {
    use invariance_control::{
        AutoDiffConstraints, ConstraintFunctions, ControlAffineSystem, RelativeDegreeSearch, Scalar,
    };
    struct ClockedAxis;
    impl ControlAffineSystem for ClockedAxis {
        fn state_dim(&self) -> usize {
            3
        }
        fn input_dim(&self) -> usize {
            1
        }
        fn drift<D: Scalar>(&self, x: &[D], f: &mut [D]) {
            f[0] = x[1];
            f[1] = D::from(0.0);
            f[2] = D::from(1.0);
        }
        fn input_field<D: Scalar>(&self, _x: &[D], _k: usize, g: &mut [D]) {
            g[0] = D::from(0.0);
            g[1] = D::from(1.0 / 15.0);
            g[2] = D::from(0.0);
        }
    }
    struct MovingWall;
    impl ConstraintFunctions for MovingWall {
        fn count(&self) -> usize {
            1
        }
        fn constraint<D: Scalar>(&self, _i: usize, x: &[D]) -> D {
            let tau = x[2];
            x[0] - 0.7 + tau * tau * 0.02 - tau * tau * tau * 0.01
        }
    }
    let by_ad = AutoDiffConstraints::new(
        ClockedAxis,
        MovingWall,
        &[-18.0],
        &[0.6, 0.0, 0.0],
        RelativeDegreeSearch::default(),
    )
    .unwrap();
    assert_eq!(by_ad.relative_degrees(), &[2]);
    let motion = PiecewisePolynomial::new(vec![0.0, 10.0], &[vec![0.0, 0.0, 0.02, -0.01]]).unwrap();
    let by_plane = LinearConstraints::cartesian_robot(
        &DMatrix::from_element(1, 1, 15.0),
        &[LinearConstraint::new(vec![1.0], -0.7, -18.0)],
    )
    .unwrap()
    .with_motion(0, motion)
    .unwrap();
    let (mut ad, mut plane) = (by_ad.outputs().unwrap(), by_plane.outputs().unwrap());
    for (q, v, t) in [(0.6, 0.3, 0.0), (0.65, -0.2, 0.7), (0.69, 0.1, 2.5)] {
        by_ad.evaluate(&[q, v, t], &mut (), &mut ad).unwrap();
        by_plane
            .evaluate_at(t, &[q, v], &mut (), &mut plane)
            .unwrap();
        for j in 0..2 {
            assert!((ad.xi(0)[j] - plane.xi(0)[j]).abs() < 1e-14, "{t}: {j}");
        }
        assert!((ad.a(0)[0] - plane.a(0)[0]).abs() < 1e-15);
        assert!(
            (ad.b(0) - plane.b(0)).abs() < 1e-14,
            "{} {}",
            ad.b(0),
            plane.b(0)
        );
        assert!((plane.b(0) - (0.04 - 0.06 * t)).abs() < 1e-14);
    }
}

#[test]
fn step_at_rejects_a_non_finite_time_and_equals_step_without_motion() {
    let model = LinearConstraints::cartesian_robot(
        &DMatrix::from_element(1, 1, 15.0),
        &[LinearConstraint::new(vec![1.0], -0.7, -18.0)],
    )
    .unwrap();
    let mut filter = InvarianceFilter::new(model, ChatteringReductionLaw::new()).unwrap();
    for t in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert!(matches!(
            filter.step_at(t, &[0.6974, 0.3], &[100.0], 1e-3),
            Err(invariance_control::Error::NonFinite { what: "time", .. })
        ));
    }
    let at_time = filter
        .step_at(123.4, &[0.6974, 0.3], &[100.0], 1e-3)
        .unwrap()
        .to_vec();
    let plain = filter
        .step(&[0.6974, 0.3], &[100.0], 1e-3)
        .unwrap()
        .to_vec();
    assert_eq!(at_time, plain);
    assert!(at_time[0] < 100.0);
}

mod time_as_a_state {
    //! The library's time adapter (`TimeVaryingConstraints`, SPEC 11) against the
    //! moving linear constraints, against finite differences along exact
    //! trajectories, and against the closed form of the prediction error for a
    //! sphere that moves at constant speed.

    use super::*;
    use invariance_control::{
        CartesianRobotSystem, ConstraintFunctions, RelativeDegreeSearch, Scalar,
        TimeVaryingConstraints,
    };

    const MASS: [f64; 2] = [15.0, 9.0];

    fn mass() -> DMatrix<f64> {
        DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&MASS))
    }

    /// A wall with normal `(1, 0.5)` whose offset moves by a two-piece cubic.
    fn wall_motion() -> PiecewisePolynomial {
        PiecewisePolynomial::new(
            vec![0.5, 1.5, 3.0],
            &[vec![0.0, 0.1, -0.3, 0.2], vec![0.0, 0.05, 0.4]],
        )
        .unwrap()
    }

    struct MovingWall(PiecewisePolynomial);
    impl ConstraintFunctions for MovingWall {
        fn count(&self) -> usize {
            1
        }
        fn constraint<D: Scalar>(&self, _i: usize, x: &[D]) -> D {
            x[0] + x[1] * 0.5 - 0.7 + self.0.at(x[4])
        }
    }

    #[test]
    fn the_time_adapter_equals_the_moving_plane() {
        let motion = wall_motion();
        let by_ad = TimeVaryingConstraints::new(
            CartesianRobotSystem::new(&mass()).unwrap(),
            MovingWall(motion.clone()),
            &[-18.0],
            &[0.5, 0.2, 0.0, 0.0],
            0.0,
            RelativeDegreeSearch::default(),
        )
        .unwrap();
        assert_eq!(by_ad.relative_degrees(), &[2]);
        assert_eq!(by_ad.state_dim(), 4);
        let by_plane = LinearConstraints::cartesian_robot(
            &mass(),
            &[LinearConstraint::new(vec![1.0, 0.5], -0.7, -18.0)],
        )
        .unwrap()
        .with_motion(0, motion)
        .unwrap();
        let (mut ad, mut plane) = (by_ad.outputs().unwrap(), by_plane.outputs().unwrap());
        let x = [0.63, 0.21, -0.4, 0.7];
        // Before the first knot, inside both pieces, on the middle knot, after the last.
        for t in [0.0, 0.5, 0.77, 1.5, 2.2, 2.999, 3.0, 7.0] {
            by_ad.evaluate_at(t, &x, &mut (), &mut ad).unwrap();
            by_plane.evaluate_at(t, &x, &mut (), &mut plane).unwrap();
            for j in 0..2 {
                assert!((ad.xi(0)[j] - plane.xi(0)[j]).abs() < 1e-12, "{t}: {j}");
            }
            for k in 0..2 {
                assert!((ad.a(0)[k] - plane.a(0)[k]).abs() < 1e-12, "{t}: a{k}");
            }
            assert!((ad.b(0) - plane.b(0)).abs() < 1e-12, "{t}: b");
        }
        // Without a time both moving models refuse to guess one.
        assert_eq!(
            by_ad.evaluate(&x, &mut (), &mut ad),
            Err(invariance_control::Error::TimeRequired)
        );
        assert_eq!(
            by_plane.evaluate(&x, &mut (), &mut plane),
            Err(invariance_control::Error::TimeRequired)
        );
    }

    /// The obstacle `rho^2 - |q - c(t)|^2 <= 0` with `c(t) = c0 + m(t)` per axis.
    struct MovingSphere {
        centre: [f64; 2],
        radius: f64,
        motion: [PiecewisePolynomial; 2],
    }

    impl MovingSphere {
        fn centre_at(&self, t: f64, derivative: usize) -> [f64; 2] {
            let mut out = [0.0; 2];
            for (axis, slot) in out.iter_mut().enumerate() {
                let mut d = [0.0; 3];
                self.motion[axis].derivatives(t, &mut d);
                *slot = d[derivative]
                    + if derivative == 0 {
                        self.centre[axis]
                    } else {
                        0.0
                    };
            }
            out
        }
    }

    impl ConstraintFunctions for MovingSphere {
        fn count(&self) -> usize {
            1
        }
        fn constraint<D: Scalar>(&self, _i: usize, x: &[D]) -> D {
            let tau = x[4];
            let mut d2 = D::from(0.0);
            for ((&q, m), &c) in x.iter().zip(&self.motion).zip(&self.centre) {
                let e = q - m.at(tau) - c;
                d2 += e * e;
            }
            -d2 + self.radius * self.radius
        }
    }

    fn sphere(motion: [PiecewisePolynomial; 2]) -> MovingSphere {
        MovingSphere {
            centre: [0.75, 0.3],
            radius: 0.05,
            motion,
        }
    }

    fn sphere_model(
        functions: MovingSphere,
    ) -> TimeVaryingConstraints<CartesianRobotSystem, MovingSphere> {
        TimeVaryingConstraints::new(
            CartesianRobotSystem::new(&mass()).unwrap(),
            functions,
            &[-18.0],
            &[0.5, 0.25, 0.0, 0.0],
            0.0,
            RelativeDegreeSearch::default(),
        )
        .unwrap()
    }

    /// `q(t)` of `M q'' = u` with `u` constant from `(q0, v0)` at time 0.
    fn trajectory(q0: [f64; 2], v0: [f64; 2], u: [f64; 2], t: f64) -> [f64; 4] {
        let w = [u[0] / MASS[0], u[1] / MASS[1]];
        [
            q0[0] + v0[0] * t + 0.5 * w[0] * t * t,
            q0[1] + v0[1] * t + 0.5 * w[1] * t * t,
            v0[0] + w[0] * t,
            v0[1] + w[1] * t,
        ]
    }

    #[test]
    fn a_moving_sphere_matches_finite_differences_along_an_exact_trajectory() {
        // A cubic drift in x1 and a constant speed in x2: c'' is not constant.
        let functions = sphere([
            PiecewisePolynomial::new(vec![0.0, 4.0], &[vec![0.0, -0.1, 0.05, 0.02]]).unwrap(),
            PiecewisePolynomial::new(vec![0.0, 4.0], &[vec![0.0, 0.08]]).unwrap(),
        ]);
        let model = sphere_model(functions);
        assert_eq!(model.relative_degrees(), &[2]);
        let mut out = model.outputs().unwrap();
        let (q0, v0, u) = ([0.5, 0.25], [0.3, -0.1], [4.0, -2.5]);
        let y = |t: f64| {
            let x = trajectory(q0, v0, u, t);
            let mut o = model.outputs().unwrap();
            model.evaluate_at(t, &x, &mut (), &mut o).unwrap();
            o.xi(0)[0]
        };
        let h = 1e-4;
        let mut checked = 0;
        for t in [0.3, 1.1, 2.5] {
            let x = trajectory(q0, v0, u, t);
            model.evaluate_at(t, &x, &mut (), &mut out).unwrap();
            // The closed form of y at t, independently of the model.
            let centre = sphere_centre(&model, t);
            let e = [x[0] - centre[0], x[1] - centre[1]];
            assert!((out.xi(0)[0] - (0.05f64.powi(2) - e[0] * e[0] - e[1] * e[1])).abs() < 1e-15);
            let first = (y(t + h) - y(t - h)) / (2.0 * h);
            let second = (y(t + h) - 2.0 * y(t) + y(t - h)) / (h * h);
            assert!(
                (first - out.xi(0)[1]).abs() < 1e-8,
                "{t}: {first} {}",
                out.xi(0)[1]
            );
            let z = out.pseudo_input(0, &u);
            assert!((second - z).abs() < 1e-5, "{t}: {second} {z}");
            checked += 1;
        }
        assert_eq!(checked, 3);
    }

    fn sphere_centre(
        model: &TimeVaryingConstraints<CartesianRobotSystem, MovingSphere>,
        t: f64,
    ) -> [f64; 2] {
        model.extended().functions().centre_at(t, 0)
    }

    /// SPEC 11 for a sphere: with `M q'' = u` held and a centre moving at constant
    /// speed, the relative position `e = q - c` has `e'' = w = M^-1 u`, so
    /// `y = rho^2 - |e|^2` is a quartic in `s` and leaves the prediction (10) by
    /// exactly `-(e'.w) s^3 - |w|^2 s^4 / 4`: what a static sphere with the
    /// relative velocity gives. The motion adds no error; the curvature of `h` does.
    #[test]
    fn a_sphere_at_constant_speed_leaves_the_prediction_by_the_closed_form() {
        let speed = [-0.4, 0.1];
        let functions = sphere([
            PiecewisePolynomial::new(vec![0.0, 10.0], &[vec![0.0, speed[0]]]).unwrap(),
            PiecewisePolynomial::new(vec![0.0, 10.0], &[vec![0.0, speed[1]]]).unwrap(),
        ]);
        let model = sphere_model(functions);
        let mut out = model.outputs().unwrap();
        let t_a = 1e-3;
        let (q0, v0, u) = ([0.62, 0.27], [0.35, 0.05], [-120.0, 40.0]);
        let w = [u[0] / MASS[0], u[1] / MASS[1]];
        let mut worst: f64 = 0.0;
        for start in [0.0, 0.1234, 0.3] {
            // Start each interval on the trajectory at its own time.
            let x = trajectory(q0, v0, u, start);
            model.evaluate_at(start, &x, &mut (), &mut out).unwrap();
            let xi = out.xi(0).to_vec();
            let z = out.pseudo_input(0, &u);
            let ev = [x[2] - speed[0], x[3] - speed[1]];
            for j in 1..=10 {
                let s = t_a * j as f64 / 10.0;
                let later = trajectory(q0, v0, u, start + s);
                let c = sphere_centre(&model, start + s);
                let e = [later[0] - c[0], later[1] - c[1]];
                let y = 0.05f64.powi(2) - e[0] * e[0] - e[1] * e[1];
                let error = y - prediction_polynomial(&xi, z, s);
                let closed = -(ev[0] * w[0] + ev[1] * w[1]) * s.powi(3)
                    - 0.25 * (w[0] * w[0] + w[1] * w[1]) * s.powi(4);
                assert!(
                    (error - closed).abs() < 1e-15,
                    "{start} {s}: {error} {closed}"
                );
                worst = worst.max(error.abs());
            }
        }
        // Far above rounding: the test can fail.
        assert!(worst > 1e-9, "{worst}");
    }

    proptest! {
        #![proptest_config(config(64, REGRESSIONS))]

        /// (11.2) for any obstacle whose centre moves with a constant second
        /// derivative over the interval (a degree-2 piece): the relative position
        /// has `e'' = w = M^-1 u - c''`, and the output leaves the prediction by
        /// `-(e'.w) s^3 - |w|^2 s^4 / 4`, evaluated by the time adapter at the
        /// interval's start and compared along the exact flow.
        #[test]
        fn the_prediction_error_of_a_moving_sphere_is_the_relative_quartic(
            start in 0.0f64..2.0,
            t_a in 1e-4f64..1e-2,
            velocity in proptest::array::uniform2(-0.5f64..0.5),
            acceleration in proptest::array::uniform2(-3.0f64..3.0),
            q0 in proptest::array::uniform2(0.55f64..0.95),
            v0 in proptest::array::uniform2(-1.0f64..1.0),
            u in proptest::array::uniform2(-300.0f64..300.0),
        ) {
            // The centre: c_j(t) = centre_j + v_j (t - 0) + a_j / 2 t^2 on [0, 5).
            let piece = |j: usize| {
                PiecewisePolynomial::new(
                    vec![0.0, 5.0],
                    &[vec![0.0, velocity[j], 0.5 * acceleration[j]]],
                )
                .unwrap()
            };
            let model = sphere_model(sphere([piece(0), piece(1)]));
            let mut out = model.outputs().unwrap();
            // The plant state at `start` is (q0, v0); it is a state, not a flow from 0.
            let x = [q0[0], q0[1], v0[0], v0[1]];
            model.evaluate_at(start, &x, &mut (), &mut out).unwrap();
            let xi = out.xi(0).to_vec();
            let z = out.pseudo_input(0, &u);
            let c0 = sphere_centre(&model, start);
            let c1 = model.extended().functions().centre_at(start, 1);
            let w = [u[0] / MASS[0] - acceleration[0], u[1] / MASS[1] - acceleration[1]];
            let ev = [v0[0] - c1[0], v0[1] - c1[1]];
            let e0 = [q0[0] - c0[0], q0[1] - c0[1]];
            let scale = 1.0 + e0[0].abs() + e0[1].abs() + ev[0].abs() + ev[1].abs();
            for j in 1..=10 {
                let s = t_a * j as f64 / 10.0;
                let later = trajectory(q0, v0, u, s);
                let c = sphere_centre(&model, start + s);
                let e = [later[0] - c[0], later[1] - c[1]];
                let y = 0.05f64.powi(2) - e[0] * e[0] - e[1] * e[1];
                let error = y - prediction_polynomial(&xi, z, s);
                let closed = -(ev[0] * w[0] + ev[1] * w[1]) * s.powi(3)
                    - 0.25 * (w[0] * w[0] + w[1] * w[1]) * s.powi(4);
                prop_assert!(
                    (error - closed).abs() <= 1e-14 * scale * scale,
                    "s = {s}: {error} against {closed}"
                );
            }
        }
    }
}
