//! The smooth-braking law (SPEC 9): hand-computed commands on constructed states,
//! and Propositions 2 and 3 as property tests on chains of integrators and linear
//! corners, simulated exactly under zero-order hold.

mod common;

use common::{check_points, config, Rng};
use invariance_control::diagnostics::invariance_condition;
use invariance_control::{
    barrier_bound, barrier_gains, fitted_pole, ActiveSetRounds, Case, ChatteringReductionLaw,
    CommandSource, ConstraintOutputs, CorrectiveLaw, InvarianceFilter, LinearConstraint,
    LinearConstraints, SmoothBrakingLaw, TargetRule,
};
use nalgebra::DMatrix;
use proptest::prelude::*;

const REGRESSIONS: &str = "tests/smooth_law.proptest-regressions";

/// `M q'' = u` with one position, mass 1, and the wall `q <= 1`, `gamma = -18`.
fn wall() -> LinearConstraints {
    let mass = DMatrix::from_element(1, 1, 1.0);
    LinearConstraints::cartesian_robot(&mass, &[LinearConstraint::new(vec![1.0], -1.0, -18.0)])
        .unwrap()
}

#[test]
fn the_barrier_bound_binds_where_it_is_below_the_novel_target() {
    // y = -0.1, y' = 0.5, lambda = 10: z_b = -(100 (-0.1) + 20 (0.5)) = 0. The
    // novel law sees no case at z = 5 (Phi_k(gamma) = -0.1 + 0.25/36 < 0, no
    // crossing within 1 ms), so the target is min(5, 0) = 0 and u = 0.
    let x = [0.9, 0.5];
    let mut filter = InvarianceFilter::new(wall(), SmoothBrakingLaw::new(10.0).unwrap()).unwrap();
    let u = filter.step(&x, &[5.0], 1e-3).unwrap()[0];
    assert!(u.abs() < 1e-12, "{u}");
    assert_eq!(filter.report().cases()[0], Case::Barrier);
    assert_eq!(filter.report().active(), &[0]);
    let mut novel = InvarianceFilter::new(wall(), ChatteringReductionLaw::new()).unwrap();
    assert_eq!(novel.step(&x, &[5.0], 1e-3).unwrap()[0], 5.0);
}

#[test]
fn the_novel_target_binds_where_it_is_below_the_barrier_bound() {
    // y = -0.0026, y' = 0.3, z = 100: case 2b, z_c1 = 0.09 / (-0.0052) = -17.3,
    // z_c2 = min(-0.3 / 1e-3, -2 (-0.0026 + 0.0003) / 1e-6) = -300, so z_c = -300;
    // with lambda = 1 the barrier bound -(y + 2 y') = -0.5974 is above it.
    let x = [0.9974, 0.3];
    let mut filter = InvarianceFilter::new(wall(), SmoothBrakingLaw::new(1.0).unwrap()).unwrap();
    let u = filter.step(&x, &[100.0], 1e-3).unwrap()[0];
    assert!((u + 300.0).abs() < 1e-9, "{u}");
    assert_eq!(filter.report().cases()[0], Case::Case2b);
    assert!((barrier_bound(&[-0.0026, 0.3], 1.0) + 0.5974).abs() < 1e-12);
}

#[test]
fn barrier_bounds_give_way_to_the_novel_targets_they_contradict() {
    // A slot 0.5726 <= q <= 1 (mass 1, gamma = -18), q = 0.9974, q' = 0.3: the
    // wall q <= 1 needs the one-step brake z_c2 = -300 (case 2b, as above), so
    // u <= -300. The far wall, y = 0.5726 - q = -0.4248, y' = -0.3, has with
    // lambda = 20 the barrier bound -(400 y + 40 y') = 181.92 on -u, so u >=
    // -181.92. The two contradict; the barrier is a device for smoothness, so it
    // gives way (SPEC 9.3): the command is the novel law's, -300, and the
    // guarantee holds, with no least-squares compromise between the two.
    let mass = DMatrix::from_element(1, 1, 1.0);
    let slot = LinearConstraints::cartesian_robot(
        &mass,
        &[
            LinearConstraint::new(vec![1.0], -1.0, -18.0),
            LinearConstraint::new(vec![-1.0], 0.5726, -18.0),
        ],
    )
    .unwrap();
    let x = [0.9974, 0.3];
    let law = SmoothBrakingLaw::new(20.0).unwrap();
    let far = barrier_bound(&[0.5726 - x[0], -x[1]], 20.0);
    assert!((far - 181.92).abs() < 1e-9, "{far}");
    let mut filter = InvarianceFilter::new(slot.clone(), law).unwrap();
    let u = filter.step(&x, &[100.0], 1e-3).unwrap()[0];
    assert!((u + 300.0).abs() < 1e-9, "{u}");
    let report = filter.report();
    assert_eq!(report.active(), &[0]);
    assert_eq!(report.cases()[0], Case::Case2b);
    assert!(report.guarantee_holds());
    assert_eq!(report.command_source(), CommandSource::PseudoInverse);
    let mut novel = InvarianceFilter::new(slot, ChatteringReductionLaw::new()).unwrap();
    assert!((novel.step(&x, &[100.0], 1e-3).unwrap()[0] - u).abs() < 1e-9);
}

#[test]
fn equal_to_the_novel_law_where_the_barrier_never_binds() {
    // lambda = 1e-3 puts the barrier bound near -2e-3 y': above every novel target
    // and every nominal pseudo input below it on this grid of states.
    let mut rng = Rng::new(7);
    let mut compared = 0;
    for _ in 0..2000 {
        let y = -rng.log_uniform(-4.0, 0.0);
        let dy = rng.uniform(-1.0, 1.0);
        let z = rng.uniform(-50.0, 50.0);
        let x = [1.0 + y, dy];
        let bound = barrier_bound(&[y, dy], 1e-3);
        let mut novel = InvarianceFilter::new(wall(), ChatteringReductionLaw::new()).unwrap();
        let want = novel.step(&x, &[z], 1e-3).unwrap()[0];
        if want > bound {
            continue;
        }
        let mut smooth =
            InvarianceFilter::new(wall(), SmoothBrakingLaw::new(1e-3).unwrap()).unwrap();
        let got = smooth.step(&x, &[z], 1e-3).unwrap()[0];
        assert!(
            (got - want).abs() <= 1e-9 * (1.0 + want.abs()),
            "{x:?} {z}: {got} vs {want}"
        );
        compared += 1;
    }
    assert!(compared > 1000, "{compared}");
}

#[test]
fn the_projection_drops_a_row_whose_multiplier_turns_negative() {
    // x' = u in the plane; h_0 = x_1 - 1 (at 0: case 2a, target 0),
    // h_1 = x_1 + x_2 - 1 (at +0.001: case 1, target gamma = -3), u_no = (2, 0).
    // The iteration (28) with the equality (17) keeps both: u = (0, -3). The
    // inequality projection adds row 0 (the more violated), then row 1, finds the
    // multiplier of row 0 negative (u_no - (0, -3) = -1 (1, 0) + 3 (1, 1)) and drops
    // it: u = u_no - 2.5 (1, 1) = (-0.5, -2.5), which keeps x_1' <= 0.
    let f = DMatrix::zeros(2, 2);
    let b = DMatrix::identity(2, 2);
    let planes = [
        LinearConstraint::new(vec![1.0, 0.0], -1.0, -3.0),
        LinearConstraint::new(vec![1.0, 1.0], -1.0, -3.0),
    ];
    let x = [1.0, 0.001];
    let mut smooth = InvarianceFilter::new(
        LinearConstraints::new(&f, &b, &planes).unwrap(),
        SmoothBrakingLaw::new(1.0).unwrap(),
    )
    .unwrap();
    let u = smooth.step(&x, &[2.0, 0.0], 1e-3).unwrap().to_vec();
    assert!(
        (u[0] + 0.5).abs() < 1e-12 && (u[1] + 2.5).abs() < 1e-12,
        "{u:?}"
    );
    assert_eq!(smooth.report().active(), &[1]);
    let mut novel = InvarianceFilter::new(
        LinearConstraints::new(&f, &b, &planes).unwrap(),
        ChatteringReductionLaw::new(),
    )
    .unwrap();
    let u = novel.step(&x, &[2.0, 0.0], 1e-3).unwrap().to_vec();
    assert!(u[0].abs() < 1e-12 && (u[1] + 3.0).abs() < 1e-12, "{u:?}");
}

// ---------------------------------------------------------------------------
// Proposition 2 on chains of integrators of order 1 to 4.
// ---------------------------------------------------------------------------

fn factorial(j: usize) -> f64 {
    (1..=j).map(|k| k as f64).product()
}

/// The chain `x^(r) = u` after `s` seconds of constant `u`, exactly.
fn chain_flow(x: &[f64], u: f64, s: f64) -> Vec<f64> {
    let r = x.len();
    (0..r)
        .map(|j| {
            (j..r)
                .map(|m| x[m] * s.powi((m - j) as i32) / factorial(m - j))
                .sum::<f64>()
                + u * s.powi((r - j) as i32) / factorial(r - j)
        })
        .collect()
}

#[derive(Clone, Debug)]
struct ChainSpec {
    r: usize,
    lambda: f64,
    sampling_interval: f64,
    gamma: f64,
    seed: u64,
}

fn chain_spec() -> impl Strategy<Value = ChainSpec> {
    (
        1usize..=4,
        -1.0f64..3.0,
        -4.0f64..-1.5,
        0.0f64..2.0,
        any::<u64>(),
    )
        .prop_map(|(r, log_lambda, log_t, log_gamma, seed)| ChainSpec {
            r,
            lambda: 10f64.powf(log_lambda),
            sampling_interval: 10f64.powf(log_t),
            gamma: -(10f64.powf(log_gamma)),
            seed,
        })
}

/// Runs the law on the chain with `x_1 <= 1`, started at rest at 0 (inside the
/// invariant set), pushed outward by a random nominal command; returns the
/// largest output over the samples and the interior points, and the samples
/// whose report did not claim the guarantee.
fn chain_run(spec: &ChainSpec, law: impl CorrectiveLaw) -> (f64, usize) {
    let r = spec.r;
    let mut f = DMatrix::zeros(r, r);
    for j in 0..r - 1 {
        f[(j, j + 1)] = 1.0;
    }
    let mut b = DMatrix::zeros(r, 1);
    b[(r - 1, 0)] = 1.0;
    let mut normal = vec![0.0; r];
    normal[0] = 1.0;
    let model =
        LinearConstraints::new(&f, &b, &[LinearConstraint::new(normal, -1.0, spec.gamma)]).unwrap();
    let mut filter = InvarianceFilter::new(model, law).unwrap();
    let mut rng = Rng::new(spec.seed);
    let t = spec.sampling_interval;
    let scale = spec.gamma.abs() * 5.0;
    let mut x = vec![0.0; r];
    let (mut worst, mut lost) = (f64::NEG_INFINITY, 0);
    for _ in 0..1500 {
        let u_no = rng.uniform(-0.5, 1.0) * scale;
        let u = filter.step(&x, &[u_no], t).unwrap()[0];
        assert!(u.is_finite());
        lost += usize::from(!filter.report().guarantee_holds());
        for s in check_points(t) {
            worst = worst.max(chain_flow(&x, u, s)[0] - 1.0);
        }
        x = chain_flow(&x, u, t);
    }
    (worst, lost)
}

proptest! {
    #![proptest_config(config(96, REGRESSIONS))]

    /// Proposition 2 for the smooth law: the continuous output stays non-positive
    /// between the samples too, for every pole, sampling interval and gamma.
    #[test]
    fn proposition_2_chain_of_integrators(spec in chain_spec()) {
        let law = SmoothBrakingLaw::new(spec.lambda).unwrap();
        let (worst, lost) = chain_run(&spec, law);
        prop_assert!(worst <= 1e-9, "{spec:?}: {worst:e}");
        prop_assert_eq!(lost, 0, "{:?}: samples without the guarantee", spec);
    }
}

/// The smooth rule with its `min` broken into a `max`: where a case of (26) fires,
/// the target is the larger of the novel target and the barrier bound, so with a
/// fast pole (`lambda T_A = 2`, where the barrier condition alone crosses between
/// samples) the barrier's permissive bound replaces the brake the guarantee needs.
struct MaxInsteadOfMin(f64);

impl TargetRule for MaxInsteadOfMin {
    const NAME: &'static str = "max_instead_of_min";
    const ROUNDS: ActiveSetRounds = ActiveSetRounds::UntilSettled;

    fn target(
        &self,
        outputs: &ConstraintOutputs,
        i: usize,
        z: f64,
        sampling_interval: f64,
    ) -> Option<(Case, f64)> {
        let novel = TargetRule::target(
            &ChatteringReductionLaw::new(),
            outputs,
            i,
            z,
            sampling_interval,
        );
        let barrier = barrier_bound(outputs.xi(i), self.0);
        let target = novel.map_or(barrier, |(_, t)| t.max(barrier));
        (z > target).then_some((Case::Barrier, target))
    }
}

/// The property above catches a mutation of the rule: with the `min` of SPEC 9.1
/// turned into a `max`, the same generator finds runs that cross the bound between
/// (or at) the samples, while the law itself stays at or below it on every one.
#[test]
fn the_property_catches_a_max_in_place_of_the_min() {
    let mut crossed = 0;
    for seed in 0..24u64 {
        let spec = ChainSpec {
            r: 1 + (seed % 4) as usize,
            lambda: 2000.0,
            sampling_interval: 1e-3,
            gamma: -20.0,
            seed,
        };
        let (law, lost) = chain_run(&spec, SmoothBrakingLaw::new(spec.lambda).unwrap());
        assert!(law <= 1e-9, "{spec:?}: the law itself crossed by {law:e}");
        assert_eq!(lost, 0, "{spec:?}: samples without the guarantee");
        let (mutant, _) = chain_run(&spec, MaxInsteadOfMin(spec.lambda));
        crossed += usize::from(mutant > 1e-9);
    }
    assert!(
        crossed >= 12,
        "the mutant crossed in only {crossed} of 24 runs"
    );
}

// ---------------------------------------------------------------------------
// Switching on chains pushed through the bound, with the fitted pole (SPEC 9.5).
// ---------------------------------------------------------------------------

/// The poles of the `smooth` laws in `scenarios/chain-r1.toml` .. `chain-r4.toml`,
/// which state that they are `fitted_pole(-20, r, 1.0, 1e-3)`.
#[test]
fn the_chain_scenarios_poles_are_the_fitted_poles() {
    let written = [
        500.0,
        12.156525900873696,
        4.59604250432323,
        2.9988620089578215,
    ];
    for (r, want) in (1..=4).zip(written) {
        let got = fitted_pole(-20.0, r, 1.0, 1e-3).unwrap();
        assert!(
            (got - want).abs() <= 1e-12 * want,
            "r = {r}: {got} vs {want}"
        );
    }
}

#[derive(Clone, Debug)]
struct PushSpec {
    r: usize,
    /// Start at rest at `x_1 = 1 - distance`.
    distance: f64,
    gamma: f64,
    /// Nominal state feedback with every pole at `-pole`, towards `x_1 = goal`.
    pole: f64,
    goal: f64,
}

fn push_spec() -> impl Strategy<Value = PushSpec> {
    (
        1usize..=4,
        0.2f64..1.0,
        0.5f64..2.0,
        1.0f64..6.0,
        1.2f64..3.0,
    )
        .prop_map(|(r, distance, log_gamma, pole, goal)| PushSpec {
            r,
            distance,
            gamma: -(10f64.powf(log_gamma)),
            pole,
            goal,
        })
}

/// 5 s of the chain `x^(r) = u` with `x_1 <= 1`, `T_A = 1 ms`, under `law` and
/// the nominal feedback of `spec`; returns the switches per second (changes of
/// "a constraint is active" between consecutive samples, as the simulator's
/// metric) and the largest output at and between the samples.
fn push_run(spec: &PushSpec, law: impl CorrectiveLaw) -> (f64, f64) {
    let (r, t, end) = (spec.r, 1e-3, 5.0);
    let mut f = DMatrix::zeros(r, r);
    for j in 0..r - 1 {
        f[(j, j + 1)] = 1.0;
    }
    let mut b = DMatrix::zeros(r, 1);
    b[(r - 1, 0)] = 1.0;
    let mut normal = vec![0.0; r];
    normal[0] = 1.0;
    let model =
        LinearConstraints::new(&f, &b, &[LinearConstraint::new(normal, -1.0, spec.gamma)]).unwrap();
    let mut filter = InvarianceFilter::new(model, law).unwrap();
    // u_no = -sum_j k_j (x^(j) - goal [j = 0]), the gains of (s + pole)^r.
    let mut gains = vec![0.0; r];
    barrier_gains(spec.pole, &mut gains);
    let mut x = vec![0.0; r];
    x[0] = 1.0 - spec.distance;
    let (mut switches, mut was_active, mut worst) = (0usize, false, f64::NEG_INFINITY);
    let samples = (end / t) as usize;
    for _ in 0..samples {
        let u_no = -(0..r)
            .map(|j| gains[j] * (x[j] - if j == 0 { spec.goal } else { 0.0 }))
            .sum::<f64>();
        let u = filter.step(&x, &[u_no], t).unwrap()[0];
        let active = !filter.report().active().is_empty();
        switches += usize::from(active != was_active);
        was_active = active;
        for s in check_points(t) {
            worst = worst.max(chain_flow(&x, u, s)[0] - 1.0);
        }
        x = chain_flow(&x, u, t);
    }
    (switches as f64 / end, worst)
}

/// The bound on the smooth law's switches per second in [`push_run`]: the law
/// engages once as the barrier bound falls below the nominal pseudo input and
/// holds the output at the boundary from then on, so a run is expected to have
/// one switch (0.2 per second over 5 s); the bound leaves room for one release
/// and one re-engagement.
const SMOOTH_SWITCHES_PER_SECOND: f64 = 0.6;

proptest! {
    #![proptest_config(config(48, REGRESSIONS))]

    /// With the fitted pole the smooth law engages and stays engaged: at most
    /// [`SMOOTH_SWITCHES_PER_SECOND`], with Proposition 2 holding throughout.
    #[test]
    fn few_switches_with_the_fitted_pole(spec in push_spec()) {
        let lambda = fitted_pole(spec.gamma, spec.r, spec.distance, 1e-3).unwrap();
        let (rate, worst) = push_run(&spec, SmoothBrakingLaw::new(lambda).unwrap());
        prop_assert!(rate <= SMOOTH_SWITCHES_PER_SECOND, "{spec:?}: {rate} per s");
        prop_assert!(worst <= 1e-9, "{spec:?}: {worst:e}");
    }
}

// ---------------------------------------------------------------------------
// Proposition 3: linear constraints in a corner of M q'' = u.
// ---------------------------------------------------------------------------

/// 2 or 3 positions, diagonal mass, `planes` unit planes through a corner near
/// the origin, an impedance-like nominal law pushing beyond the corner. Returns
/// the first inter-sample violation while condition (37) held so far, if any.
fn corner_run(positions: usize, planes: usize, t: f64, lambda: f64, seed: u64) -> Option<f64> {
    let mut rng = Rng::new(seed);
    let mass = rng.log_uniform(-1.0, 1.0);
    let normals = loop {
        let n = DMatrix::from_fn(planes, positions, |_, _| rng.uniform(-1.0, 1.0));
        let n = DMatrix::from_fn(planes, positions, |i, j| n[(i, j)] / n.row(i).norm());
        if n.singular_values().min() > 0.3 {
            break n;
        }
    };
    let constraints: Vec<LinearConstraint> = (0..planes)
        .map(|i| {
            let row: Vec<f64> = normals.row(i).iter().copied().collect();
            LinearConstraint::new(row, -0.1, -rng.log_uniform(0.0, 1.5))
        })
        .collect();
    let m = DMatrix::identity(positions, positions) * mass;
    let model = LinearConstraints::cartesian_robot(&m, &constraints).unwrap();
    let mut filter = InvarianceFilter::new(model, SmoothBrakingLaw::new(lambda).unwrap()).unwrap();
    // Beyond the corner: along the sum of the normals.
    let target: Vec<f64> = (0..positions)
        .map(|j| (0..planes).map(|i| normals[(i, j)]).sum::<f64>())
        .collect();
    let (mut q, mut v) = (vec![0.0; positions], vec![0.0; positions]);
    let omega = 6.0;
    for _ in 0..1500 {
        let u_no: Vec<f64> = (0..positions)
            .map(|j| mass * (omega * omega * (target[j] - q[j]) - 2.0 * omega * v[j]))
            .collect();
        let x: Vec<f64> = q.iter().chain(&v).copied().collect();
        let u = filter.step(&x, &u_no, t).unwrap().to_vec();
        let report = filter.report();
        if !report.active().is_empty()
            && !invariance_condition(filter.model(), filter.outputs(), report)
                .unwrap()
                .holds
        {
            return None;
        }
        let a: Vec<f64> = u.iter().map(|u| u / mass).collect();
        for s in check_points(t) {
            for c in &constraints {
                let h: f64 = (0..positions)
                    .map(|j| c.normal[j] * (q[j] + v[j] * s + 0.5 * a[j] * s * s))
                    .sum::<f64>()
                    + c.offset;
                if h > 1e-9 {
                    return Some(h);
                }
            }
        }
        for j in 0..positions {
            q[j] += v[j] * t + 0.5 * a[j] * t * t;
            v[j] += a[j] * t;
        }
    }
    None
}

proptest! {
    #![proptest_config(config(96, REGRESSIONS))]

    /// Proposition 3 for the smooth law: no violation at or between the samples
    /// while condition (37) holds, with 2..m planes in a corner.
    #[test]
    fn proposition_3_linear_constraints_in_a_corner(
        positions in 2usize..=3,
        extra in 0usize..=1,
        log_t in -4.0f64..-2.0,
        log_lambda in 0.0f64..2.5,
        seed in any::<u64>(),
    ) {
        let planes = (2 + extra).min(positions);
        let violation = corner_run(positions, planes, 10f64.powf(log_t), 10f64.powf(log_lambda), seed);
        prop_assert!(violation.is_none(), "{violation:?}");
    }
}

/// `fitted_gamma` is the inverse of `fitted_pole` where the sampling bound does
/// not bind, and it is the peak braking of the barrier's closed loop from rest,
/// against an RK4 integration of `(d/dt + lambda)^r y = 0` from `y = -d`.
#[test]
fn fitted_gamma_inverts_fitted_pole_and_is_the_barrier_loops_peak_braking() {
    use invariance_control::fitted_gamma;
    for r in 2..=4 {
        let (gamma, d) = (-18.0, 0.09);
        let lambda = fitted_pole(gamma, r, d, 1e-9).unwrap();
        let back = fitted_gamma(lambda, r, d).unwrap();
        assert!((back - gamma).abs() <= 1e-12 * gamma.abs(), "r {r}: {back}");
        // y^(r) = -sum_j C(r, j) lambda^(r-j) y^(j), from rest at -d.
        let binomial =
            |n: usize, k: usize| (1..=k).fold(1.0, |c, i| c * (n + 1 - i) as f64 / i as f64);
        let rate = |y: &[f64]| {
            let mut dy = y[1..].to_vec();
            let top: f64 = (0..r)
                .map(|j| -binomial(r, j) * lambda.powi((r - j) as i32) * y[j])
                .sum();
            dy.push(top);
            (dy, top)
        };
        let mut y = vec![0.0; r];
        y[0] = -d;
        let h = 1e-4 / lambda;
        let mut peak = 0.0_f64;
        for _ in 0..(20.0 / (lambda * h)) as usize {
            let (k1, top) = rate(&y);
            peak = peak.min(top);
            let shift =
                |k: &[f64], s: f64| y.iter().zip(k).map(|(a, b)| a + s * b).collect::<Vec<_>>();
            let (k2, _) = rate(&shift(&k1, 0.5 * h));
            let (k3, _) = rate(&shift(&k2, 0.5 * h));
            let (k4, _) = rate(&shift(&k3, h));
            for i in 0..r {
                y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        assert!(
            (peak - gamma).abs() <= 1e-5 * gamma.abs(),
            "r {r}: peak {peak}"
        );
    }
    assert!(fitted_gamma(20.0, 1, 0.1).is_err());
    assert!(fitted_gamma(-1.0, 2, 0.1).is_err());
    assert!(fitted_gamma(20.0, 2, 0.0).is_err());
}
