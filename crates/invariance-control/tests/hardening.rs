//! Defects an outside user's test found, each with the input that showed it:
//! a huge nominal command that cancelled the correction, near-zero rows that gave
//! enormous commands, a `gamma` so small that the law could not stay exact, and
//! (issue 23) huge nominal commands that the Euler look-ahead let pass or the
//! CBF-QP zeroed, and long chains whose targets the normal equations lost.

mod common;

use invariance_control::{
    AnalyticConstraints, CbfQpLaw, ChatteringReductionLaw, CommandSource, ConstraintModel,
    ConstraintOutputs, CorrectiveLaw, Error, EulerLookAheadLaw, InvarianceFilter, LinearConstraint,
    LinearConstraints, StandardLaw, MIN_GAMMA_MAGNITUDE, TARGET_TOLERANCE,
};
use nalgebra::DMatrix;
use proptest::prelude::*;

const T_A: f64 = 1e-3;

fn every_law() -> Vec<Box<dyn CorrectiveLaw>> {
    vec![
        Box::new(StandardLaw::new()),
        Box::new(EulerLookAheadLaw::new()),
        Box::new(ChatteringReductionLaw::new()),
        Box::new(CbfQpLaw::default()),
    ]
}

/// `a^T u + b - target` in exact arithmetic on the floats, through `i128` after
/// scaling every product to a common binary exponent is more than a test needs;
/// the double-double sum of the products (TwoProduct by fused multiply-add, then a
/// cascade of TwoSums) is exact here to far below the tolerance checked.
fn exact_residual(a: &[f64], u: &[f64], b: f64, target: f64) -> f64 {
    let mut terms: Vec<f64> = vec![b, -target];
    for (&ai, &ui) in a.iter().zip(u) {
        let p = ai * ui;
        terms.push(p);
        terms.push(ai.mul_add(ui, -p));
    }
    // Sum by decreasing magnitude with compensation (Neumaier).
    terms.sort_by(|x, y| y.abs().total_cmp(&x.abs()));
    let (mut sum, mut c) = (0.0_f64, 0.0_f64);
    for t in terms {
        let s = sum + t;
        c += if sum.abs() >= t.abs() {
            (sum - s) + t
        } else {
            (t - s) + sum
        };
        sum = s;
    }
    sum + c
}

// --- 1. a huge nominal command must not cancel the correction ---------------

fn unit_wall() -> LinearConstraints {
    LinearConstraints::cartesian_robot(
        &DMatrix::from_element(1, 1, 1.0),
        &[LinearConstraint::new(vec![1.0], 0.0, -18.0)],
    )
    .unwrap()
}

#[test]
fn a_huge_nominal_command_still_gets_the_corrective_target() {
    // Inside the invariant set; with u = 0 the constraint is crossed within the
    // step. Case 2b with target -10: u_no = 1e18 gave u = 0 through cancellation
    // in u_no + A^+ (z_c - z_no).
    for u_no in [1e16, 1e17, 1e18, 1e100, 1e300] {
        let mut filter = InvarianceFilter::new(unit_wall(), ChatteringReductionLaw::new()).unwrap();
        let u = filter.step(&[-5e-6, 0.01], &[u_no], T_A).unwrap()[0];
        let report = filter.report();
        assert_eq!(report.active(), &[0]);
        let target = report.targets()[0];
        assert!((target - -10.0).abs() < 1e-12, "target {target}");
        assert!((u - -10.0).abs() <= 1e-12, "u_no {u_no:e}: u = {u}");
        assert_eq!(report.nominal_pseudo_inputs(), &[u_no]);
    }
}

#[test]
fn a_correction_that_cannot_be_represented_is_an_error_not_a_wrong_command() {
    // Three inputs, one wall: the correction is along the wall's normal, the
    // other two components keep u_no = 1e18, whose spacing (128) is far coarser
    // than the correction needs; the target cannot be met by any float command.
    let mass = DMatrix::from_diagonal_element(3, 3, 15.0);
    let model = LinearConstraints::cartesian_robot(
        &mass,
        &[LinearConstraint::new(vec![1.0, 1.0, 1.0], -0.70, -18.0)],
    )
    .unwrap();
    let mut filter = InvarianceFilter::new(model, ChatteringReductionLaw::new()).unwrap();
    let x = [0.6974, 0.0, 0.0, 0.3, 0.0, 0.0];
    let err = filter.step(&x, &[1e18, -1e18, 3e17], T_A).unwrap_err();
    assert!(
        matches!(err, Error::TargetNotMet { constraint: 0, .. }),
        "{err:?}"
    );
}

fn check_huge_command(law_index: usize, sign: f64, exponent: i32, seed: u64) {
    let mut rng = common::Rng::new(seed);
    let mass = DMatrix::from_diagonal_element(3, 3, 15.0);
    let planes = [
        LinearConstraint::new(vec![1.0, 0.0, 0.0], -0.70, -18.0),
        LinearConstraint::new(vec![0.86, 1.0, 0.0], -1.0, -18.0),
        LinearConstraint::new(vec![0.0, -1.0, 0.0], 0.13, -18.0),
    ];
    let model = LinearConstraints::cartesian_robot(&mass, &planes).unwrap();
    let mut law = every_law().swap_remove(law_index);
    let mut outputs = model.outputs().unwrap();
    let mut workspace = invariance_control::Workspace::new(&outputs);
    let x = [
        rng.uniform(0.60, 0.699),
        rng.uniform(0.14, 0.39),
        0.0,
        rng.uniform(-0.5, 0.5),
        rng.uniform(-0.5, 0.5),
        0.0,
    ];
    model.evaluate(&x, &mut (), &mut outputs).unwrap();
    let magnitude = 10f64.powi(exponent);
    let u_no = [
        sign * magnitude * rng.uniform(0.5, 1.0),
        magnitude * rng.uniform(-1.0, 1.0),
        magnitude * rng.uniform(-1.0, 1.0),
    ];
    let mut u = [0.0; 3];
    match law.correct(&outputs, &u_no, T_A, &mut workspace, &mut u) {
        Ok(()) => {
            assert!(u.iter().all(|v| v.is_finite()), "{u:?}");
            let report = workspace.report();
            for &i in report.active() {
                let target = report.targets()[i];
                let r =
                    exact_residual(outputs.a(i), &u, outputs.b(i), target) - report.shortfall()[i];
                // The library's target tolerance at this command: relative to the
                // constraint's values, plus the rounding of the pseudo input at u
                // up to a millionth of them (SPEC 6a).
                let tolerance =
                    invariance_control::dense_qp::target_tolerance(&outputs, i, target, &u);
                let values = outputs.gamma(i).abs() + target.abs() + outputs.b(i).abs();
                assert!(tolerance <= (TARGET_TOLERANCE + 1e-6) * values * (1.0 + 1e-12));
                // Corrective control (17) gives the target exactly; the QP (16) and
                // the CBF-QP treat their rows as inequalities, so only the unsafe side
                // counts there; a least-shortfall command misses a row by exactly
                // the shortfall it reports.
                let equality = report.command_source() == CommandSource::PseudoInverse
                    && law.name() != "cbf_qp";
                let excess = if equality { r.abs() } else { r };
                // The library's own check uses a compensated sum as well; allow
                // a factor of two for the difference of the two summations.
                assert!(
                    excess <= 2.0 * tolerance,
                    "{}: constraint {i} misses {target} by {r} with u_no {u_no:?}: u {u:?}",
                    law.name()
                );
            }
        }
        Err(Error::TargetNotMet { .. } | Error::CommandOverflow { .. }) => {
            assert_eq!(u, u_no, "on error the command buffer holds u_no");
        }
        Err(other) => panic!("{}: unexpected error {other:?}", law.name()),
    }
}

proptest! {
    #![proptest_config(common::config(256, "proptest-regressions/hardening.txt"))]

    /// Nominal commands up to 1e300 in magnitude, every law: a finite command
    /// that meets the active targets, or a typed error.
    #[test]
    fn huge_nominal_commands_meet_the_targets_or_fail_loudly(
        law in 0usize..4,
        sign in prop_oneof![Just(1.0), Just(-1.0)],
        exponent in 0i32..=300,
        seed in any::<u64>(),
    ) {
        check_huge_command(law, sign, exponent, seed);
    }
}

#[test]
fn every_law_corrects_a_nominal_command_up_to_1e300() {
    // The unit wall inside its invariant set, a nominal command that crosses it
    // within the step. The Euler look-ahead passed 1e160 and up (its predicted
    // invariance function overflowed to a NaN gamma_tilde) with the guarantee
    // reported as holding; the CBF-QP returned 0 from 1e18 on (the least-squares
    // fallback cancelled its correction) with the guarantee lost.
    let x = [-5e-6, 0.01];
    let euler_gamma = EulerLookAheadLaw::new()
        .adapted_gamma(&x, -18.0, 1e3, T_A)
        .expect("active");
    let barrier = invariance_control::barrier_bound(&x, invariance_control::DEFAULT_POLE);
    for u_no in [1e18, 1e100, 1e155, 1e160, 1e200, 1e300] {
        for (law, want, source) in [
            (
                Box::new(EulerLookAheadLaw::new()) as Box<dyn CorrectiveLaw>,
                euler_gamma,
                CommandSource::PseudoInverse,
            ),
            (
                Box::new(ChatteringReductionLaw::new()),
                -10.0,
                CommandSource::PseudoInverse,
            ),
            (
                Box::new(CbfQpLaw::default()),
                barrier,
                CommandSource::BarrierQuadraticProgram,
            ),
        ] {
            let name = law.name();
            let mut filter = InvarianceFilter::new(unit_wall(), law).unwrap();
            let u = filter.step(&x, &[u_no], T_A).unwrap()[0];
            let report = filter.report();
            assert!(
                (u - want).abs() <= 1e-12 * want.abs(),
                "{name}, u_no {u_no:e}: u = {u}, want {want}"
            );
            assert_eq!(report.command_source(), source, "{name}, u_no {u_no:e}");
            assert_eq!(report.active(), &[0], "{name}, u_no {u_no:e}");
            assert!(report.guarantee_holds(), "{name}, u_no {u_no:e}");
        }
    }
}

/// The joint-space mass matrix of a planar chain of `n` links of length `1/n`
/// with a point mass `1/n` at the end of each and a rotor inertia of `1e-3 / n`
/// per joint, at joint angles `q` (relative): `M = sum_k m_k J_k^T J_k + I_rotor`,
/// `J_k` the Jacobian of mass `k`.
fn planar_chain_mass(q: &[f64]) -> DMatrix<f64> {
    let n = q.len();
    let (l, m) = (1.0 / n as f64, 1.0 / n as f64);
    let mut angle = 0.0;
    let absolute: Vec<f64> = q
        .iter()
        .map(|qi| {
            angle += qi;
            angle
        })
        .collect();
    let mut mass = DMatrix::from_diagonal_element(n, n, 1e-3 / n as f64);
    for k in 0..n {
        let (mut jx, mut jy) = (vec![0.0; n], vec![0.0; n]);
        let (mut sx, mut sy) = (0.0, 0.0);
        for j in (0..=k).rev() {
            sx -= l * absolute[j].sin();
            sy += l * absolute[j].cos();
            jx[j] = sx;
            jy[j] = sy;
        }
        for i in 0..=k {
            for j in 0..=k {
                mass[(i, j)] += m * (jx[i] * jx[j] + jy[i] * jy[j]);
            }
        }
    }
    mass
}

#[test]
fn a_long_chain_at_its_joint_limits_meets_its_targets() {
    // Every joint of an n-link chain just below its upper limit and moving up:
    // all n limits active, rows a_j = e_j^T M^-1 (cond(M) ~ 1e5 to 1e6). The
    // normal equations of (17) square that: the novel law refused 100, 150 and
    // 200 links with TargetNotMet blaming the nominal command (residuals of 9e-9,
    // -8e-9 and 1.7e-5 against a tolerance of 6e-9); through the QR factor of the
    // rows, and with the rounding of the pseudo input at the command in the
    // check, every target is met.
    for n in [50, 100, 150, 200] {
        let mut rng = common::Rng::new(n as u64);
        let q: Vec<f64> = (0..n).map(|_| rng.uniform(-0.5, 0.5)).collect();
        let inverse = planar_chain_mass(&q).try_inverse().expect("M is SPD");
        let mut outputs = ConstraintOutputs::new(n, &vec![2; n], &vec![-5.0; n]).unwrap();
        for j in 0..n {
            let (xi, a, b) = outputs.row_mut(j);
            xi[0] = -1e-4 * (1 + j % 3) as f64;
            xi[1] = 0.05 + 0.01 * (j % 5) as f64;
            a.copy_from_slice(inverse.row(j).transpose().as_slice());
            *b = 0.0;
        }
        let mut workspace = invariance_control::Workspace::new(&outputs);
        let mut u = vec![0.0; n];
        ChatteringReductionLaw::new()
            .correct(&outputs, &vec![1.0; n], T_A, &mut workspace, &mut u)
            .unwrap_or_else(|e| panic!("{n} links: {e}"));
        let report = workspace.report();
        assert_eq!(report.active().len(), n);
        assert_eq!(report.command_source(), CommandSource::PseudoInverse);
        for j in 0..n {
            let target = report.targets()[j];
            let r = exact_residual(outputs.a(j), &u, 0.0, target);
            // Well inside the allowance: a millionth of the target's size.
            assert!(
                r.abs() <= 1e-6 * (5.0 + target.abs()),
                "{n} links, joint {j}: {r:e}"
            );
        }
    }
}

// --- 2. near-zero rows --------------------------------------------------------

fn tiny_row(a: f64) -> AnalyticConstraints {
    // y = x1 - 1 with x1 = 1.1 (outside: case 1), y' = 0, a = [a], b = 0.
    AnalyticConstraints::new(2, 1)
        .unwrap()
        .with_constraint(2, -18.0, move |x, xi, row| {
            xi[0] = x[0] - 1.0;
            xi[1] = x[1];
            row[0] = a;
            0.0
        })
        .unwrap()
}

#[test]
fn a_tiny_row_is_reported_as_unenforced_instead_of_an_enormous_command() {
    for a in [1e-100, 1e-300, 0.0] {
        for law in [
            Box::new(StandardLaw::new()) as Box<dyn CorrectiveLaw>,
            Box::new(EulerLookAheadLaw::new()),
            Box::new(ChatteringReductionLaw::new()),
        ] {
            let name = law.name();
            let mut filter = InvarianceFilter::new(tiny_row(a), law).unwrap();
            let u = filter.step(&[1.1, 0.0], &[3.0], T_A).unwrap()[0];
            let report = filter.report();
            assert_eq!(u, 3.0, "{name}, a = {a:e}: the nominal command passes");
            assert_eq!(report.unenforced(), &[0], "{name}, a = {a:e}");
            assert!(report.active().is_empty());
            assert!(!report.guarantee_holds());
            assert!(report.cases()[0].is_corrective());
        }
    }
    // A small but usable row is corrected as before: a = 1e-3, target -18.
    let mut filter = InvarianceFilter::new(tiny_row(1e-3), ChatteringReductionLaw::new()).unwrap();
    let u = filter.step(&[1.1, 0.0], &[3.0], T_A).unwrap()[0];
    assert!((u - -18e3).abs() < 1e-6, "{u}");
    assert!(filter.report().unenforced().is_empty());
    // The state, 0.1 beyond the bound, is outside the invariant set: corrected,
    // but without a guarantee.
    assert_eq!(
        filter.report().guarantee_loss(0),
        Some(invariance_control::GuaranteeLoss::OutsideInvariantSet)
    );
}

/// The two-link planar arm (point masses `m1, m2` at the ends of links `l1, l2`)
/// stretched straight up, `q = (pi/2, 0)`, at rest, with its tool height bounded
/// just below the reach: the height's gradient `J = (l1 c1 + l2 c12, l2 c12)` is
/// rounding-size (`cos(pi/2) = 6.1e-17`), so the row `a = J M^-1` is too.
fn arm_at_singular_pose() -> (AnalyticConstraints, [f64; 4]) {
    let (m1, m2, l1, l2) = (1.0, 1.0, 0.5, 0.5);
    let model = AnalyticConstraints::new(4, 2)
        .unwrap()
        .with_constraint(2, -18.0, move |x, xi, row| {
            let (q1, q2, dq1, dq2) = (x[0], x[1], x[2], x[3]);
            let (c1, c12) = (q1.cos(), (q1 + q2).cos());
            let (s1, s12) = (q1.sin(), (q1 + q2).sin());
            let reach = 0.999;
            xi[0] = l1 * s1 + l2 * s12 - reach;
            let j = [l1 * c1 + l2 * c12, l2 * c12];
            xi[1] = j[0] * dq1 + j[1] * dq2;
            let c2 = q2.cos();
            let m11 = (m1 + m2) * l1 * l1 + m2 * l2 * l2 + 2.0 * m2 * l1 * l2 * c2;
            let m12 = m2 * l2 * l2 + m2 * l1 * l2 * c2;
            let m22 = m2 * l2 * l2;
            let det = m11 * m22 - m12 * m12;
            // a = M^-1 J^T (M symmetric).
            row[0] = (m22 * j[0] - m12 * j[1]) / det;
            row[1] = (-m12 * j[0] + m11 * j[1]) / det;
            // At rest: no velocity terms; gravity enters through J M^-1 g = 0 here
            // up to rounding, and u_no below compensates it.
            0.0
        })
        .unwrap();
    (model, [std::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0])
}

#[test]
fn the_arms_singular_pose_gives_no_enormous_command() {
    let (model, x) = arm_at_singular_pose();
    let mut outputs = model.outputs().unwrap();
    model.evaluate(&x, &mut (), &mut outputs).unwrap();
    let row = outputs.a(0);
    assert!(row.iter().all(|a| a.abs() < 1e-15), "{row:?}");
    // Outside the constraint (height 1.0 > 0.999): case 1 wants z = gamma = -18,
    // which this row could only give with a command of about 1e17.
    let mut filter = InvarianceFilter::new(model, ChatteringReductionLaw::new()).unwrap();
    let u_no = [9.81, 2.45];
    let u = filter.step(&x, &u_no, T_A).unwrap().to_vec();
    assert_eq!(u, u_no);
    assert_eq!(filter.report().unenforced(), &[0]);
}

// --- 3. extreme gamma -----------------------------------------------------------

#[test]
fn a_gamma_below_the_supported_magnitude_is_refused_with_the_range() {
    for gamma in [-1e-300, -1e-13, -f64::MIN_POSITIVE, -0.0] {
        let err = LinearConstraints::cartesian_robot(
            &DMatrix::from_element(1, 1, 1.0),
            &[LinearConstraint::new(vec![1.0], 0.0, gamma)],
        )
        .unwrap_err();
        assert_eq!(
            err,
            Error::InvalidGamma {
                constraint: 0,
                gamma
            }
        );
        assert!(err.to_string().contains("<= -1e-12"), "{err}");
        assert!(ConstraintOutputs::new(1, &[2], &[gamma]).is_err());
        assert!(AnalyticConstraints::new(2, 1)
            .unwrap()
            .with_constraint(1, gamma, |_, _, _| 0.0)
            .is_err());
    }
    assert!(ConstraintOutputs::new(1, &[2], &[-MIN_GAMMA_MAGNITUDE]).is_ok());
    assert!(ConstraintOutputs::new(1, &[2], &[-1e8]).is_ok());
}
