//! The paper's guarantees as property tests that search for counterexamples
//! (SPEC 6): Proposition 2 (one constraint, the novel law keeps the continuous
//! output non-positive, between the samples too), Proposition 3 (several linear
//! constraints, under condition (37)), Proposition 1 (the Lyapunov function of the
//! nominal loop does not increase under condition (29)), and the fallback when
//! Assumptions 5 and 7 fail.
//!
//! Every run is simulated exactly (SPEC 7): the plants are linear, the command is
//! held over each interval, and the flow is the matrix exponential of the augmented
//! system (`common::ZeroOrderHold`) or, for `M q'' = u`, the closed-form parabola
//! (`common::MechanicalPlant`), in the one closed loop `common::run_closed_loop`.
//! The continuous output is checked at `INTERIOR_POINTS = 50` points strictly inside
//! every interval and at its end, for `STEPS = 2000` steps.
//!
//! # Tolerance (stated once, used everywhere)
//! The law decides from the output state `xi` that the model computes from `x`; the
//! oracle evaluates the output from the same `x` through the exact flow. Both are a
//! few dozen floating-point operations on terms whose size is `scale` (the largest of
//! `|d|` and the terms `|c_i x_i(s)|` of the output over the interval), each with
//! relative error `eps = 2.2e-16`; the law's targets put the output exactly on zero
//! (for instance `z_c2` lands it on `y = 0` at the next sample), so the sign there is
//! decided by rounding of order `1e2 eps scale ~ 2e-14 scale`. The root finding of
//! the invariance function for `r >= 3` converges to the last bit, and its error
//! enters the maxima only at second order. The tolerance is
//! `TOL_RELATIVE * max(1, scale)` with `TOL_RELATIVE = 1e-9`: four orders of
//! magnitude above that estimate, and far below the violations a broken law
//! produces (for `gamma = -18`, `T_A = 1e-3`, skipping case 3 lets the output rise
//! by about `|z| T_A^2 / 8 ~ 2e-6`; docs/verification.md records what was measured).
//!
//! # What is exact, and where Proposition 2 is claimed
//! Proposition 2 needs Assumption 6: the pseudo input `z = a^T u + b(x)` is constant
//! over the interval. With `u` held, that needs `b(x(t))` constant. For a chain of
//! integrators with a constant bias state (`x_r' = B_row u + g w`, `w' = 0`) and for
//! any similarity transform of it with extra dynamics that the output chain does not
//! see, `b = k g w` is constant along every trajectory, so the output is exactly the
//! prediction polynomial and the proposition must hold to rounding. For a general
//! linear plant where the extra dynamics feed back into the output chain, `b` varies
//! with `x` and the guarantee is only approximate (`O(T_A^(r+1) |b'|)`); the test
//! `assumption_6_is_needed_when_the_drift_varies` shows such a violation, so the
//! properties below are restricted to the setting where the proposition is exact.

mod common;

use common::{
    bilinear, check_points, config, dot, horner, mat_vec, random_spd, run_closed_loop, Interval,
    IntervalFlow, MechanicalFlow, MechanicalPlant, Rng, ZeroOrderHold,
};
use invariance_control::diagnostics::{invariance_condition, stability_condition, SIGN_TOLERANCE};
use invariance_control::{
    invariance_function, Case, ChatteringReductionLaw, CommandSource, ConstraintModel,
    CorrectiveLaw, InvarianceFilter, LinearConstraint, LinearConstraints, StandardLaw,
};
use nalgebra::DMatrix;
use proptest::prelude::*;
use std::collections::HashMap;
use std::ops::ControlFlow;

/// Where proptest stores failing seeds (relative to the crate, where cargo runs
/// the tests); the shrunk cases are also copied into named regression tests below.
const REGRESSIONS: &str = "proptest-regressions/propositions.txt";

/// Steps per simulated run.
const STEPS: usize = 2000;

/// Relative rounding tolerance, derived in the crate documentation above.
const TOL_RELATIVE: f64 = 1e-9;

fn tolerance(scale: f64) -> f64 {
    TOL_RELATIVE * scale.max(1.0)
}

// ---------------------------------------------------------------------------
// Proposition 2: one constraint of relative degree r = 1..4.
// ---------------------------------------------------------------------------

/// The parameters proptest draws (and shrinks); the random matrices, the start and
/// the nominal sequence come from `seed`.
#[derive(Clone, Debug)]
struct SingleSpec {
    relative_degree: usize,
    inputs: usize,
    /// Dimension of the extra dynamics the output chain does not see.
    extra: usize,
    /// Whether the coordinates are mixed by a random similarity transform.
    transformed: bool,
    sampling_interval: f64,
    gamma: f64,
    /// Mean of the nominal pseudo input in units of `|gamma|`: the outward push.
    push: f64,
    seed: u64,
}

/// A linear plant `x' = F x + B u` with one output `c^T x + d` of relative degree `r`
/// and a constant drift term `b` (see the crate documentation).
struct SinglePlant {
    drift: DMatrix<f64>,
    input: DMatrix<f64>,
    c: Vec<f64>,
    d: f64,
    /// `a^T = c^T F^(r-1) B`, known from the construction.
    a: Vec<f64>,
    /// `b = c^T F^r x`, constant along trajectories by construction.
    b: f64,
    x0: Vec<f64>,
}

fn single_plant(spec: &SingleSpec, rng: &mut Rng) -> SinglePlant {
    let r = spec.relative_degree;
    let m = spec.inputs;
    let e = spec.extra;
    let n = r + 1 + e;
    let gamma = spec.gamma;
    let horizon = STEPS as f64 * spec.sampling_interval;
    let tau = horizon / 4.0;
    let factorial = |j: usize| (1..=j).product::<usize>() as f64;

    let k = rng.signed(0.5, 2.0);
    let d = rng.uniform(-2.0, 2.0);
    let b_row: Vec<f64> = (0..m).map(|_| rng.signed(0.2, 2.0)).collect();
    let g = rng.signed(0.2, 2.0);
    let b = rng.uniform(-1.0, 1.0) * gamma.abs();
    let w0 = b / (k * g);

    // Output state inside the invariant set: derivatives on the natural scales of
    // braking with gamma over tau, then y so that Phi(xi, gamma) = -slack <= 0.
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

    // Chain coordinates zeta = (x_1..x_r, w, eta).
    let mut f0 = DMatrix::zeros(n, n);
    for j in 0..r - 1 {
        f0[(j, j + 1)] = 1.0;
    }
    f0[(r - 1, r)] = g;
    let mut b0 = DMatrix::zeros(n, m);
    for (col, &v) in b_row.iter().enumerate() {
        b0[(r - 1, col)] = v;
    }
    for i in 0..e {
        let row = r + 1 + i;
        for col in 0..e {
            f0[(row, r + 1 + col)] = if i == col {
                -rng.uniform(0.1, 5.0)
            } else {
                rng.uniform(-0.3, 0.3)
            };
        }
        for col in 0..r {
            f0[(row, col)] = rng.uniform(-1.0, 1.0);
        }
        for col in 0..m {
            b0[(row, col)] = rng.uniform(-1.0, 1.0);
        }
    }
    let mut zeta0 = vec![0.0; n];
    zeta0[0] = (xi[0] - d) / k;
    for j in 1..r {
        zeta0[j] = xi[j] / k;
    }
    zeta0[r] = w0;
    for v in zeta0.iter_mut().skip(r + 1) {
        *v = rng.uniform(-1.0, 1.0);
    }
    let mut c0 = vec![0.0; n];
    c0[0] = k;

    let (transform, inverse) = if spec.transformed {
        loop {
            let t = DMatrix::identity(n, n) + DMatrix::from_fn(n, n, |_, _| rng.uniform(-0.4, 0.4));
            let singular = t.singular_values();
            if singular.min() > 0.2 * singular.max() {
                let inverse = t.clone().try_inverse().expect("well conditioned");
                break (t, inverse);
            }
        }
    } else {
        (DMatrix::identity(n, n), DMatrix::identity(n, n))
    };
    let drift = &transform * f0 * &inverse;
    let input = &transform * b0;
    let c = mat_vec(&inverse.transpose(), &c0);
    let x0 = mat_vec(&transform, &zeta0);
    SinglePlant {
        drift,
        input,
        c,
        d,
        a: b_row.iter().map(|v| k * v).collect(),
        b,
        x0,
    }
}

/// What a run of the single-constraint simulation saw.
#[derive(Debug, Default)]
struct SingleOutcome {
    /// First violation: (step, time into the interval, output, tolerance, case).
    violation: Option<(usize, f64, f64, f64, Case)>,
    /// Largest output relative to its scale over the run (positive: above zero).
    worst_relative: f64,
    cases: HashMap<Case, usize>,
}

fn simulate_single(spec: &SingleSpec, law: Box<dyn CorrectiveLaw>, steps: usize) -> SingleOutcome {
    let mut rng = Rng::new(spec.seed);
    let plant = single_plant(spec, &mut rng);
    let constraint = LinearConstraint::new(plant.c.clone(), plant.d, spec.gamma);
    let model = LinearConstraints::new(&plant.drift, &plant.input, &[constraint])
        .expect("valid single-output plant");
    assert_eq!(model.relative_degrees(), &[spec.relative_degree]);
    let mut filter = InvarianceFilter::new(model, law).expect("valid filter");
    let zoh = ZeroOrderHold::new(&plant.drift, &plant.input);
    let t = spec.sampling_interval;
    let z_scale = spec.gamma.abs();
    let a_norm2 = dot(&plant.a, &plant.a);
    let m = spec.inputs;
    let mut walk = 0.0_f64;
    let mut outcome = SingleOutcome {
        worst_relative: f64::NEG_INFINITY,
        ..SingleOutcome::default()
    };
    let _ = run_closed_loop(
        &mut filter,
        &zoh,
        &plant.x0,
        t,
        steps,
        |_, _| {
            // A bounded random walk of the nominal pseudo input, on average outward.
            walk = (walk + rng.uniform(-0.1, 0.1)).clamp(-1.0, 1.0);
            let z_nominal = z_scale * (spec.push + walk);
            let mut u_no: Vec<f64> = plant
                .a
                .iter()
                .map(|a| a * (z_nominal - plant.b) / a_norm2)
                .collect();
            // A component that does not change z, so multi-input runs differ from
            // single-input ones.
            let noise: Vec<f64> = (0..m).map(|_| rng.uniform(-1.0, 1.0) * z_scale).collect();
            let along = dot(&noise, &plant.a) / a_norm2;
            for (uj, (nj, aj)) in u_no.iter_mut().zip(noise.iter().zip(&plant.a)) {
                *uj += nj - along * aj;
            }
            u_no
        },
        |interval| {
            let u = interval.u;
            assert!(u.iter().all(|v| v.is_finite()), "non-finite command {u:?}");
            let case = interval.filter.report().cases()[0];
            *outcome.cases.entry(case).or_default() += 1;
            let (output, scale) = interval.flow.output_polynomial(&plant.c, plant.d, t);
            let tol = tolerance(scale);
            for s in check_points(t) {
                let y = horner(&output, s);
                outcome.worst_relative = outcome.worst_relative.max(y / scale.max(1.0));
                if y > tol && outcome.violation.is_none() {
                    outcome.violation = Some((interval.step, s, y, tol, case));
                }
            }
            if outcome.violation.is_some() {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        },
    );
    outcome
}

fn single_spec(transformed: bool) -> impl Strategy<Value = SingleSpec> {
    (
        1usize..=4,
        1usize..=3,
        if transformed { 0usize..=2 } else { 0usize..=0 },
        -4.0f64..-2.0,
        -1.0f64..2.0,
        0.0f64..1.0,
        any::<u64>(),
    )
        .prop_map(
            move |(relative_degree, inputs, extra, log_t, log_gamma, push, seed)| SingleSpec {
                relative_degree,
                inputs,
                extra,
                transformed,
                sampling_interval: 10f64.powf(log_t),
                gamma: -(10f64.powf(log_gamma)),
                push,
                seed,
            },
        )
}

proptest! {
    #![proptest_config(config(512, REGRESSIONS))]

    /// Proposition 2 on chains of integrators with a constant bias input.
    #[test]
    fn proposition_2_chain_of_integrators(spec in single_spec(false)) {
        let outcome = simulate_single(&spec, Box::new(ChatteringReductionLaw::new()), STEPS);
        prop_assert!(
            outcome.violation.is_none(),
            "violation (step, s, y, tol, case) = {:?}", outcome.violation
        );
    }

    /// Proposition 2 on random linear plants: a similarity transform of a chain with
    /// extra dynamics the output does not see (so Assumption 6 holds exactly).
    #[test]
    fn proposition_2_random_linear_plant(spec in single_spec(true)) {
        let outcome = simulate_single(&spec, Box::new(ChatteringReductionLaw::new()), STEPS);
        prop_assert!(
            outcome.violation.is_none(),
            "violation (step, s, y, tol, case) = {:?}", outcome.violation
        );
    }
}

/// Fixed specs that span the generator, for the tests that must not be random.
fn fixed_single_specs(count: u64, transformed: bool) -> impl Iterator<Item = SingleSpec> {
    (0..count).map(move |i| {
        let mut rng = Rng::new(0xC0FFEE ^ i.wrapping_mul(0x9E37_79B9));
        SingleSpec {
            relative_degree: 1 + (i % 4) as usize,
            inputs: 1 + (i / 4 % 3) as usize,
            extra: if transformed { (i % 3) as usize } else { 0 },
            transformed,
            sampling_interval: rng.log_uniform(-4.0, -2.0),
            gamma: -rng.log_uniform(-1.0, 2.0),
            push: rng.unit(),
            seed: rng.next_u64(),
        }
    })
}

/// The generator is not vacuous: across fixed seeds the runs reach every
/// corrective case of (26) that the start inside the invariant set allows, and the
/// output comes within rounding of zero. Prints the statistics for the notes.
#[test]
fn proposition_2_runs_exercise_every_case() {
    let mut total: HashMap<Case, usize> = HashMap::new();
    let mut worst = f64::NEG_INFINITY;
    let mut close = 0;
    let runs = 24;
    for spec in fixed_single_specs(runs, false) {
        let outcome = simulate_single(&spec, Box::new(ChatteringReductionLaw::new()), STEPS);
        assert!(
            outcome.violation.is_none(),
            "{spec:?}: {:?}",
            outcome.violation
        );
        for (case, count) in outcome.cases {
            *total.entry(case).or_default() += count;
        }
        worst = worst.max(outcome.worst_relative);
        if outcome.worst_relative > -1e-6 {
            close += 1;
        }
    }
    eprintln!("proposition 2, {runs} fixed runs: cases {total:?}, worst y/scale {worst:e}, runs within 1e-6 of the boundary {close}");
    for case in [Case::Case2a, Case::Case2b, Case::Case3a, Case::Case3b] {
        assert!(
            total.get(&case).copied().unwrap_or(0) > 0,
            "{case:?} never reached: {total:?}"
        );
    }
    assert!(
        close >= runs / 2,
        "only {close} of {runs} runs reached the boundary"
    );
}

/// The same check finds the inter-sample violations of the standard law, so the
/// oracle is able to fail.
#[test]
fn standard_law_violates_between_samples_in_the_same_setting() {
    let violated = fixed_single_specs(24, false)
        .filter(|spec| {
            simulate_single(spec, Box::new(StandardLaw::new()), STEPS)
                .violation
                .is_some()
        })
        .count();
    eprintln!("standard law: {violated} of 24 fixed runs violate");
    assert!(violated > 0);
}

/// Outside the exact setting: extra dynamics that feed back into the output chain
/// make `b(x)` vary over the interval, so Assumption 6 fails and the output can
/// leave the prediction polynomial. This documents why the properties above keep
/// `b` constant; it asserts that a violation above rounding is found.
#[test]
fn assumption_6_is_needed_when_the_drift_varies() {
    // Double integrator whose acceleration also sees a fast, unstable mode eta:
    // x1' = x2, x2' = u + 50 eta, eta' = 30 eta. h = x1 - 1.
    let t = 1e-2;
    let drift = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, 0.0, 0.0, 50.0, 0.0, 0.0, 30.0]);
    let input = DMatrix::from_row_slice(3, 1, &[0.0, 1.0, 0.0]);
    let model = LinearConstraints::new(
        &drift,
        &input,
        &[LinearConstraint::new(vec![1.0, 0.0, 0.0], -1.0, -5.0)],
    )
    .unwrap();
    let mut filter = InvarianceFilter::new(model, ChatteringReductionLaw::new()).unwrap();
    let zoh = ZeroOrderHold::new(&drift, &input);
    let mut worst = f64::NEG_INFINITY;
    let _ = run_closed_loop(
        &mut filter,
        &zoh,
        &[0.0, 0.0, 0.01],
        t,
        400,
        |_, _| vec![2.0],
        |interval| {
            let (output, scale) = interval.flow.output_polynomial(&[1.0, 0.0, 0.0], -1.0, t);
            for s in check_points(t) {
                worst = worst.max(horner(&output, s) - tolerance(scale));
            }
            if interval.flow.state(t).iter().any(|v| v.abs() > 1e6) {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        },
    );
    assert!(
        worst > 0.0,
        "expected a violation once b varies, worst {worst}"
    );
}

// ---------------------------------------------------------------------------
// Proposition 3: several linear constraints on M q'' = u.
// ---------------------------------------------------------------------------

#[derive(Clone, Debug)]
struct CornerSpec {
    positions: usize,
    planes: usize,
    sampling_interval: f64,
    diagonal_mass: bool,
    seed: u64,
}

/// A mechanical plant with linearly independent planes through a corner, a start
/// inside the invariant set of every plane, and an impedance-like nominal law that
/// pushes into the corner.
struct Corner {
    mass: DMatrix<f64>,
    inverse_mass: DMatrix<f64>,
    planes: Vec<LinearConstraint>,
    q0: Vec<f64>,
    v0: Vec<f64>,
    /// Nominal target beyond the corner, outside every plane.
    target: Vec<f64>,
    omega: f64,
    damping: f64,
}

fn corner(spec: &CornerSpec, rng: &mut Rng) -> Corner {
    let p = spec.positions;
    let k = spec.planes;
    let horizon = STEPS as f64 * spec.sampling_interval;
    let omega = 8.0 / horizon;
    let mass_scale = rng.log_uniform(-1.0, 1.3);
    let mass = if spec.diagonal_mass {
        DMatrix::identity(p, p) * mass_scale
    } else {
        random_spd(rng, p, mass_scale)
    };
    let inverse_mass = mass.clone().try_inverse().expect("SPD");
    // Unit normals with a well-conditioned stack (Assumption 7 with margin).
    let normals = loop {
        let n = DMatrix::from_fn(k, p, |_, _| rng.uniform(-1.0, 1.0));
        let n = DMatrix::from_fn(k, p, |i, j| n[(i, j)] / n.row(i).norm());
        let singular = n.singular_values();
        if singular.min() > 0.3 {
            break n;
        }
    };
    let corner: Vec<f64> = (0..p).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let pinv = normals.clone().pseudo_inverse(1e-12).expect("full rank");
    let accel = omega * omega;
    let planes: Vec<LinearConstraint> = (0..k)
        .map(|i| {
            let normal: Vec<f64> = normals.row(i).iter().copied().collect();
            let gamma = -accel * rng.log_uniform(-1.0, 1.0);
            LinearConstraint::new(normal.clone(), -dot(&normal, &corner), gamma)
        })
        .collect();
    let depth: Vec<f64> = (0..k).map(|_| rng.uniform(0.0, 1.0)).collect();
    let inward = mat_vec(&pinv, &depth);
    let q0: Vec<f64> = (0..p).map(|j| corner[j] - inward[j]).collect();
    let mut v0: Vec<f64> = (0..p).map(|_| rng.uniform(-1.0, 1.0) * omega).collect();
    // Scale the velocity into the invariant set: y'^2 <= 2 |gamma| |y| when y' > 0.
    let mut factor = 1.0_f64;
    for (i, plane) in planes.iter().enumerate() {
        let dy = dot(&plane.normal, &v0);
        if dy > 0.0 {
            factor = factor.min((2.0 * plane.gamma.abs() * depth[i]).sqrt() / dy);
        }
    }
    if factor < 1.0 {
        let shrink = factor * rng.uniform(0.7, 1.0);
        v0.iter_mut().for_each(|v| *v *= shrink);
    }
    let beyond: Vec<f64> = (0..k).map(|_| rng.uniform(0.1, 1.0)).collect();
    let outward = mat_vec(&pinv, &beyond);
    let target = (0..p).map(|j| corner[j] + outward[j]).collect();
    Corner {
        mass,
        inverse_mass,
        planes,
        q0,
        v0,
        target,
        omega,
        damping: rng.uniform(0.3, 1.5),
    }
}

/// `h_i(q(s))` of the exact flow `q(s) = q + v s + M^-1 u s^2 / 2` at the check
/// points, reporting the largest excess over the tolerance.
fn worst_inter_sample_excess(
    plane: &LinearConstraint,
    flow: &MechanicalFlow,
    t: f64,
) -> (f64, f64) {
    let (polynomial, scale) = flow.plane_polynomial(&plane.normal, plane.offset, t);
    let tol = tolerance(scale);
    let mut worst = (f64::NEG_INFINITY, 0.0);
    for s in check_points(t) {
        let h = horner(&polynomial, s);
        if h - tol > worst.0 {
            worst = (h - tol, h);
        }
    }
    worst
}

#[derive(Debug, Default)]
struct CornerOutcome {
    /// First violation while (37) had held at every active sample so far.
    violation_under_37: Option<(usize, usize, f64)>,
    /// Any violation at all (step, constraint, h).
    violation: Option<(usize, usize, f64)>,
    active_samples: usize,
    condition_37_holds: usize,
    fallback_samples: usize,
}

fn simulate_corner(spec: &CornerSpec, law: Box<dyn CorrectiveLaw>) -> CornerOutcome {
    let mut rng = Rng::new(spec.seed);
    let plant = corner(spec, &mut rng);
    let p = spec.positions;
    let model =
        LinearConstraints::cartesian_robot(&plant.mass, &plant.planes).expect("valid planes");
    let mut filter = InvarianceFilter::new(model, law).expect("valid filter");
    let t = spec.sampling_interval;
    let x0: Vec<f64> = plant.q0.iter().chain(&plant.v0).copied().collect();
    let mechanical = MechanicalPlant::new(plant.inverse_mass.clone());
    let mut walk = vec![0.0; p];
    let mut outcome = CornerOutcome::default();
    let mut condition_held_so_far = true;
    let omega = plant.omega;
    let _: ControlFlow<()> = run_closed_loop(
        &mut filter,
        &mechanical,
        &x0,
        t,
        STEPS,
        |_, x| {
            let (q, v) = x.split_at(p);
            for w in walk.iter_mut() {
                *w = (*w + rng.uniform(-0.1, 0.1)).clamp(-1.0, 1.0);
            }
            let acceleration: Vec<f64> = (0..p)
                .map(|j| {
                    omega * omega * (plant.target[j] - q[j] + 0.3 * walk[j])
                        - 2.0 * plant.damping * omega * v[j]
                })
                .collect();
            mat_vec(&plant.mass, &acceleration)
        },
        |interval| {
            assert!(interval.u.iter().all(|c| c.is_finite()));
            let filter = interval.filter;
            let report = filter.report();
            if !report.active().is_empty() {
                outcome.active_samples += 1;
                let check = invariance_condition(filter.model(), filter.outputs(), report)
                    .expect("same model");
                if check.holds {
                    outcome.condition_37_holds += 1;
                } else {
                    condition_held_so_far = false;
                }
            }
            if report.command_source().is_fallback() {
                outcome.fallback_samples += 1;
            }
            for (i, plane) in plant.planes.iter().enumerate() {
                let (excess, h) = worst_inter_sample_excess(plane, interval.flow, t);
                if excess > 0.0 {
                    outcome.violation.get_or_insert((interval.step, i, h));
                    if condition_held_so_far {
                        outcome
                            .violation_under_37
                            .get_or_insert((interval.step, i, h));
                    }
                }
            }
            ControlFlow::Continue(())
        },
    );
    outcome
}

fn corner_spec() -> impl Strategy<Value = CornerSpec> {
    (2usize..=3, -4.0f64..-2.0, any::<bool>(), any::<u64>()).prop_flat_map(
        |(positions, log_t, diagonal_mass, seed)| {
            (2..=positions).prop_map(move |planes| CornerSpec {
                positions,
                planes,
                sampling_interval: 10f64.powf(log_t),
                diagonal_mass,
                seed,
            })
        },
    )
}

proptest! {
    #![proptest_config(config(256, REGRESSIONS))]

    /// Proposition 3: 2..m linearly independent planes; no violation at the samples
    /// or between them while condition (37) holds; Assumptions 5 and 7 hold by
    /// construction, so the fallback must never run.
    #[test]
    fn proposition_3_linear_constraints_in_a_corner(spec in corner_spec()) {
        let outcome = simulate_corner(&spec, Box::new(ChatteringReductionLaw::new()));
        prop_assert!(
            outcome.violation_under_37.is_none(),
            "violation while (37) held: {:?}", outcome.violation_under_37
        );
        prop_assert_eq!(outcome.fallback_samples, 0);
    }
}

/// Statistics of (37) over fixed corner runs, for the notes; asserts the
/// implication of Proposition 3 and that the runs reach the corner.
#[test]
fn proposition_3_condition_37_statistics() {
    let (mut active, mut holds, mut violations, mut violations_under) = (0, 0, 0, 0);
    let runs = 16;
    for i in 0..runs {
        let mut rng = Rng::new(0xBADC0DE + i);
        let positions = 2 + (i % 2) as usize;
        let spec = CornerSpec {
            positions,
            planes: 2 + (i as usize / 2) % (positions - 1),
            sampling_interval: rng.log_uniform(-4.0, -2.0),
            diagonal_mass: i % 3 == 0,
            seed: rng.next_u64(),
        };
        let outcome = simulate_corner(&spec, Box::new(ChatteringReductionLaw::new()));
        active += outcome.active_samples;
        holds += outcome.condition_37_holds;
        violations += usize::from(outcome.violation.is_some());
        violations_under += usize::from(outcome.violation_under_37.is_some());
    }
    eprintln!(
        "proposition 3, {runs} fixed runs: {active} samples with an active constraint, (37) held at {holds}; runs with a violation {violations}, with a violation while (37) held {violations_under}"
    );
    assert_eq!(violations_under, 0);
    assert!(active > 0);
}

// ---------------------------------------------------------------------------
// Proposition 1: stability of the impedance loop under condition (29).
// ---------------------------------------------------------------------------

#[derive(Debug, Default)]
struct LyapunovOutcome {
    /// (step, V'(t_k), tolerance) where (29) held but V' > -e'^T D_p e' + tol.
    derivative_failure: Option<(usize, f64, f64)>,
    /// (step, V_{k+1} - V_k, allowed) where (29) held but V rose beyond the bound.
    increase_failure: Option<(usize, f64, f64)>,
    active_samples: usize,
    condition_29_holds: usize,
    /// Samples where (29) held but some active target exceeded its nominal pseudo
    /// input, so that (29) alone does not sign the correction's effect on V.
    targets_above_nominal: usize,
}

fn simulate_impedance(spec: &CornerSpec, law: Box<dyn CorrectiveLaw>) -> LyapunovOutcome {
    let mut rng = Rng::new(spec.seed);
    let plant = corner(spec, &mut rng);
    let p = spec.positions;
    let omega = plant.omega;
    let stiffness = DMatrix::from_fn(p, p, |i, j| {
        if i == j {
            plant.mass[(i, i)] * omega * omega * rng.uniform(0.5, 2.0)
        } else {
            0.0
        }
    });
    let damping = DMatrix::from_fn(p, p, |i, j| {
        if i == j {
            2.0 * plant.damping * (stiffness[(i, i)] * plant.mass[(i, i)]).sqrt()
        } else {
            0.0
        }
    });
    let model =
        LinearConstraints::cartesian_robot(&plant.mass, &plant.planes).expect("valid planes");
    let mut filter = InvarianceFilter::new(model, law).expect("valid filter");
    let mut input_matrix = DMatrix::zeros(2 * p, p);
    input_matrix
        .view_mut((p, 0), (p, p))
        .copy_from(&plant.inverse_mass);
    let t = spec.sampling_interval;
    let x0: Vec<f64> = plant.q0.iter().chain(&plant.v0).copied().collect();
    let mechanical = MechanicalPlant::new(plant.inverse_mass.clone());
    let reference = plant.target.clone();
    let lyapunov = |q: &[f64], v: &[f64]| {
        let e: Vec<f64> = (0..p).map(|j| q[j] - reference[j]).collect();
        0.5 * bilinear(v, &plant.mass, v) + 0.5 * bilinear(&e, &stiffness, &e)
    };
    let error = |q: &[f64]| -> Vec<f64> { (0..p).map(|j| q[j] - reference[j]).collect() };
    let mut outcome = LyapunovOutcome::default();
    let _: ControlFlow<()> = run_closed_loop(
        &mut filter,
        &mechanical,
        &x0,
        t,
        STEPS,
        |_, x| {
            let (q, v) = x.split_at(p);
            // Impedance law (45) with a constant reference and f_ext = 0.
            let ke = mat_vec(&stiffness, &error(q));
            let dv = mat_vec(&damping, v);
            (0..p).map(|j| -ke[j] - dv[j]).collect()
        },
        |interval: &Interval<'_, _, _, MechanicalFlow>| {
            let (q, v) = interval.x.split_at(p);
            let (u, u_no) = (interval.u, interval.u_no);
            let e = error(q);
            let ke = mat_vec(&stiffness, &e);
            let filter = interval.filter;
            let report = filter.report();
            // dV/dx = (K_p e, M e'); with G = [0; M^-1] the row of (29) is e'^T A_K^+.
            let gradient: Vec<f64> = ke.iter().copied().chain(mat_vec(&plant.mass, v)).collect();
            let check = stability_condition(&gradient, &input_matrix, filter.outputs(), report)
                .expect("consistent dimensions");
            let active = !report.active().is_empty();
            let v_dot = dot(v, u) + dot(v, &ke);
            let dissipation = bilinear(v, &damping, v);
            let scale = dot(v, u).abs().max(dot(v, &ke).abs()).max(dissipation);
            let tol = tolerance(scale);
            let a = interval.flow.acceleration();
            let next = interval.flow.state(t);
            let (q_next, v_next) = next.split_at(p);
            if active {
                outcome.active_samples += 1;
                let outputs = filter.outputs();
                let below = report
                    .active()
                    .iter()
                    .all(|&i| report.targets()[i] <= outputs.pseudo_input(i, u_no));
                if check.holds {
                    outcome.condition_29_holds += 1;
                    if !below {
                        outcome.targets_above_nominal += 1;
                    }
                }
                if check.holds && below && report.command_source() == CommandSource::PseudoInverse {
                    // Proposition 1 at the sample: V' = -e'^T D_p e' + e'^T A_K^+ (z_c - z_no).
                    // `holds` accepts entries of the row down to
                    // -SIGN_TOLERANCE max(1, max |row|), which can add that much times
                    // |z_c - z_no| to V' (it shows when the robot rests in a corner,
                    // e' ~ 1e-10, while |z_c - z_no| is large): part of the tolerance.
                    let row_scale = check.values.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
                    let correction: f64 = report
                        .active()
                        .iter()
                        .map(|&i| (report.targets()[i] - outputs.pseudo_input(i, u_no)).abs())
                        .sum();
                    let tol = tol + SIGN_TOLERANCE * row_scale * correction;
                    if v_dot > -dissipation + tol && outcome.derivative_failure.is_none() {
                        outcome.derivative_failure = Some((interval.step, v_dot, tol));
                    }
                    // Over the interval, Taylor: V_{k+1} - V_k <= T V'(t_k) + T^2/2 max V''.
                    // V''(s) = (M^-1 u)^T (u + K_p e(s)) + e'(s)^T K_p e'(s).
                    let mut second = 0.0_f64;
                    for s in std::iter::once(0.0).chain(check_points(t)) {
                        let es: Vec<f64> = (0..p)
                            .map(|j| e[j] + v[j] * s + 0.5 * a[j] * s * s)
                            .collect();
                        let vs: Vec<f64> = (0..p).map(|j| v[j] + a[j] * s).collect();
                        let kes = mat_vec(&stiffness, &es);
                        let value = dot(a, u) + dot(a, &kes) + bilinear(&vs, &stiffness, &vs);
                        second = second.max(value.abs());
                    }
                    let v_now = lyapunov(q, v);
                    let increase = lyapunov(q_next, v_next) - v_now;
                    // Second derivative sampled on 52 points of a quadratic: 1 % margin.
                    let allowed = 0.5 * t * t * second * 1.01 + tolerance(v_now);
                    if increase > allowed && outcome.increase_failure.is_none() {
                        outcome.increase_failure = Some((interval.step, increase, allowed));
                    }
                }
            }
            ControlFlow::Continue(())
        },
    );
    outcome
}

fn impedance_spec() -> impl Strategy<Value = CornerSpec> {
    (1usize..=3, -4.0f64..-2.0, any::<bool>(), any::<u64>()).prop_flat_map(
        |(positions, log_t, diagonal_mass, seed)| {
            (1..=positions).prop_map(move |planes| CornerSpec {
                positions,
                planes,
                sampling_interval: 10f64.powf(log_t),
                diagonal_mass,
                seed,
            })
        },
    )
}

proptest! {
    #![proptest_config(config(256, REGRESSIONS))]

    /// Proposition 1: where (29) holds (and the targets lie below the nominal pseudo
    /// inputs, which (29) needs to sign the correction), the correction does not make
    /// the Lyapunov function of the impedance loop grow: `V' <= -e'^T D_p e'` at the
    /// sample, and `V` rises over the interval by no more than the hold's
    /// integration error `T^2/2 max |V''|`.
    #[test]
    fn proposition_1_lyapunov_function_does_not_increase(spec in impedance_spec(), standard in any::<bool>()) {
        let law: Box<dyn CorrectiveLaw> = if standard {
            Box::new(StandardLaw::new())
        } else {
            Box::new(ChatteringReductionLaw::new())
        };
        let outcome = simulate_impedance(&spec, law);
        prop_assert!(outcome.derivative_failure.is_none(), "{:?}", outcome.derivative_failure);
        prop_assert!(outcome.increase_failure.is_none(), "{:?}", outcome.increase_failure);
    }
}

/// Statistics of (29) over fixed impedance runs, for the notes.
#[test]
fn proposition_1_condition_29_statistics() {
    for (name, standard) in [("novel", false), ("standard", true)] {
        let (mut active, mut holds, mut above) = (0, 0, 0);
        for i in 0..12u64 {
            let mut rng = Rng::new(0x5EED + i);
            let positions = 1 + (i % 3) as usize;
            let spec = CornerSpec {
                positions,
                planes: 1 + (i as usize / 3) % positions,
                sampling_interval: rng.log_uniform(-4.0, -2.0),
                diagonal_mass: i % 2 == 0,
                seed: rng.next_u64(),
            };
            let law: Box<dyn CorrectiveLaw> = if standard {
                Box::new(StandardLaw::new())
            } else {
                Box::new(ChatteringReductionLaw::new())
            };
            let outcome = simulate_impedance(&spec, law);
            assert!(
                outcome.derivative_failure.is_none(),
                "{:?}",
                outcome.derivative_failure
            );
            assert!(
                outcome.increase_failure.is_none(),
                "{:?}",
                outcome.increase_failure
            );
            active += outcome.active_samples;
            holds += outcome.condition_29_holds;
            above += outcome.targets_above_nominal;
        }
        eprintln!(
            "proposition 1, {name} law, 12 fixed runs: {active} active samples, (29) held at {holds}, of which {above} had a target above its nominal pseudo input"
        );
        assert!(active > 0);
    }
}

// ---------------------------------------------------------------------------
// Assumptions 5 and 7 broken: the QP fallback.
// ---------------------------------------------------------------------------

#[derive(Clone, Debug)]
enum Extra {
    /// An exact copy of plane 0 or 1.
    Duplicate(usize),
    /// Plane 0 rotated by `10^exponent` radians about the corner.
    NearlyParallel(f64),
    /// Another plane through the corner: more active constraints than inputs.
    Third,
}

fn extra_plane() -> impl Strategy<Value = Extra> {
    prop_oneof![
        (0usize..2).prop_map(Extra::Duplicate),
        (-9.0f64..-2.0).prop_map(Extra::NearlyParallel),
        Just(Extra::Third),
    ]
}

proptest! {
    #![proptest_config(config(256, REGRESSIONS))]

    /// Two-input plant `M q'' = u` pushed into a corner of 3..5 planes, some of them
    /// duplicated or nearly parallel: every command is finite, and whenever more
    /// planes than inputs or an exactly duplicated pair are active the report says
    /// the fallback computed the command.
    #[test]
    fn fallback_keeps_commands_finite_and_is_reported(
        extras in prop::collection::vec(extra_plane(), 1..=3),
        log_t in -4.0f64..-2.0,
        seed in any::<u64>(),
    ) {
        fallback_run(&extras, log_t, seed)?;
    }
}

/// One run of the fallback property: 400 steps into the corner.
fn fallback_run(extras: &[Extra], log_t: f64, seed: u64) -> Result<(), TestCaseError> {
    let mut rng = Rng::new(seed);
    let t = 10f64.powf(log_t);
    let mass_scale = rng.log_uniform(-1.0, 1.0);
    let mass = random_spd(&mut rng, 2, mass_scale);
    let corner = [rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)];
    let gamma = -rng.log_uniform(0.0, 2.0);
    let through_corner = |normal: [f64; 2]| {
        let norm = (normal[0] * normal[0] + normal[1] * normal[1]).sqrt();
        let normal = vec![normal[0] / norm, normal[1] / norm];
        let offset = -dot(&normal, &corner);
        LinearConstraint::new(normal, offset, gamma)
    };
    let angle0 = rng.uniform(0.0, std::f64::consts::TAU);
    let angle1 = angle0 + rng.uniform(0.6, 2.5);
    let mut planes = vec![
        through_corner([angle0.cos(), angle0.sin()]),
        through_corner([angle1.cos(), angle1.sin()]),
    ];
    let mut duplicates = Vec::new();
    for extra in extras {
        match extra {
            Extra::Duplicate(i) => {
                duplicates.push((*i, planes.len()));
                planes.push(planes[*i].clone());
            }
            Extra::NearlyParallel(exponent) => {
                let angle = angle0 + 10f64.powf(*exponent);
                planes.push(through_corner([angle.cos(), angle.sin()]));
            }
            Extra::Third => {
                // A normal inside the cone of the first two: redundant for the
                // admissible set, but active in the corner (|K| > m).
                let angle = angle0 + (angle1 - angle0) * rng.uniform(0.2, 0.8);
                planes.push(through_corner([angle.cos(), angle.sin()]));
            }
        }
    }
    let model = LinearConstraints::cartesian_robot(&mass, &planes).expect("non-empty corner");
    let mut filter = InvarianceFilter::new(model, ChatteringReductionLaw::new()).unwrap();
    // Start just inside the corner, at rest; push into it.
    let mid = 0.5 * (angle0 + angle1);
    let direction = [mid.cos(), mid.sin()];
    let x0 = [
        corner[0] - 0.05 * direction[0],
        corner[1] - 0.05 * direction[1],
        0.0,
        0.0,
    ];
    let mechanical = MechanicalPlant::new(mass.clone().try_inverse().unwrap());
    let mut fallbacks = 0;
    let mut check = |interval: &Interval<'_, _, _, MechanicalFlow>| -> Result<(), TestCaseError> {
        let u = interval.u;
        prop_assert!(
            u.iter().all(|c| c.is_finite()),
            "non-finite command {:?}",
            u
        );
        let report = interval.filter.report();
        let active = report.active();
        let duplicate_active = duplicates
            .iter()
            .any(|&(i, j)| report.is_active(i) && report.is_active(j));
        if active.len() > 2 || duplicate_active {
            prop_assert!(
                report.command_source().is_fallback(),
                "active {:?} solved by {:?}",
                active,
                report.command_source()
            );
        }
        if report.command_source().is_fallback() {
            fallbacks += 1;
        }
        if report.command_source() == CommandSource::QuadraticProgram {
            // The QP (16) in inequality form: every active target met, to the
            // interior-point solver's accuracy. Clarabel's default feasibility
            // tolerance is 1e-8 relative to the data, and `AlmostSolved` is
            // accepted too, so allow 1e-6 of the size of the terms of z.
            let outputs = interval.filter.outputs();
            for &i in active {
                let z = outputs.pseudo_input(i, u);
                let target = report.targets()[i];
                let terms: f64 = outputs.a(i).iter().zip(u).map(|(a, c)| (a * c).abs()).sum();
                let slack = 1e-6 * (1.0 + target.abs() + terms + outputs.b(i).abs());
                prop_assert!(
                    z <= target + slack,
                    "constraint {} z {} > z_c {}",
                    i,
                    z,
                    target
                );
            }
        }
        Ok(())
    };
    let run = run_closed_loop(
        &mut filter,
        &mechanical,
        &x0,
        t,
        400,
        |_, _| {
            let push = [
                direction[0] * gamma.abs() * 3.0 + rng.uniform(-1.0, 1.0),
                direction[1] * gamma.abs() * 3.0 + rng.uniform(-1.0, 1.0),
            ];
            mat_vec(&mass, &push)
        },
        |interval| match check(interval) {
            Ok(()) => ControlFlow::Continue(()),
            Err(failure) => ControlFlow::Break(failure),
        },
    );
    if let ControlFlow::Break(failure) = run {
        return Err(failure);
    }
    // Not an assertion on the count: a short run may never fill the corner.
    let _ = fallbacks;
    Ok(())
}

/// The first counterexample of `fallback_keeps_commands_finite_and_is_reported`:
/// a QP solution exceeded a target by 6.5e-6 where the terms of `z` are ~1e3,
/// within Clarabel's tolerance; the test's slack is now relative to those terms.
#[test]
fn fallback_regression_duplicate_and_redundant_plane() {
    fallback_run(
        &[Extra::Duplicate(1), Extra::Third],
        -3.2979138160759245,
        14811545508561633099,
    )
    .unwrap();
}

/// Shrunk counterexample of `proposition_1_lyapunov_function_does_not_increase`
/// found with `PROPTEST_CASES=10000`: pressed into a three-plane corner at rest
/// (`e' ~ 1e-10`), `V' = 1.0e-9` exceeded the rounding tolerance `1e-9` because
/// condition (29) had been accepted with a row entry inside its sign tolerance.
/// Not a fault of the law; the test's tolerance now includes that slack.
#[test]
fn proposition_1_regression_three_planes_diagonal_mass() {
    let spec = CornerSpec {
        positions: 3,
        planes: 3,
        sampling_interval: 0.00010012103392301075,
        diagonal_mass: true,
        seed: 284476473229770946,
    };
    let outcome = simulate_impedance(&spec, Box::new(ChatteringReductionLaw::new()));
    assert!(
        outcome.derivative_failure.is_none(),
        "{:?}",
        outcome.derivative_failure
    );
    assert!(
        outcome.increase_failure.is_none(),
        "{:?}",
        outcome.increase_failure
    );
}
