//! The chattering-reduction law (SPEC 4): every branch of (26) on constructed
//! states with hand-derived numbers, the iterative active set (28), and the QP
//! fallback on degenerate active sets.

mod common;

use invariance_control::{
    corrective_pseudo_input, Case, ChatteringReductionLaw, CommandSource, ConstraintOutputs,
    CorrectiveLaw, StandardLaw, Workspace,
};

const T: f64 = 1e-3;

#[test]
fn case_1_outside_the_invariant_set() {
    // y = 1e-3 > 0: Phi_k(gamma) = y > 0.
    let (case, z_c) = corrective_pseudo_input(&[1e-3, 0.0], -18.0, 5.0, T);
    assert_eq!((case, z_c), (Case::Case1, -18.0));
    // min(gamma, z) keeps an already stronger braking input.
    let (case, z_c) = corrective_pseudo_input(&[1e-3, 0.0], -18.0, -40.0, T);
    assert_eq!((case, z_c), (Case::Case1, -40.0));
}

#[test]
fn case_2a_leaves_in_one_step_and_zero_suffices() {
    // At rest 1 um inside; z = 10 gives y_{k+1} = -1e-6 + 10 T^2 / 2 = 4e-6 > 0.
    // Phi_k(0) = y <= 0 (y' = 0), so z_c = min(0, z) = 0.
    let (case, z_c) = corrective_pseudo_input(&[-1e-6, 0.0], -18.0, 10.0, T);
    assert_eq!((case, z_c), (Case::Case2a, 0.0));
    // The same state moving outward by 1 mm/s has Phi_k(0) = +inf: case 2b.
    let (case, _) = corrective_pseudo_input(&[-1e-6, 1e-3], -18.0, 10.0, T);
    assert_eq!(case, Case::Case2b);
}

#[test]
fn case_2b_brakes_within_one_step() {
    // y = -2.6 mm, y' = 0.3 m/s, gamma = -18: Phi_k = -0.0026 + 0.09/36 = -1e-4 <= 0.
    // z = 100/15: y_{k+1} = -0.0026 + 3e-4 + z T^2/2, y'_{k+1} = 0.3 + z T, and
    // Phi_{k+1} = y_{k+1} + y'_{k+1}^2 / 36 > 0. y' > 0, so Phi_k(0) = +inf: case b.
    let (y, dy, z) = (-0.0026, 0.3, 100.0 / 15.0);
    let (case, z_c) = corrective_pseudo_input(&[y, dy], -18.0, z, T);
    assert_eq!(case, Case::Case2b);
    // (27): z_c1 = y'^2/(2y) = -17.3077; z_c2 = min(-y'/T, -2(y + T y')/T^2)
    //      = min(-300, 4600) = -300; z_c = min(z_c1, z_c2, z) = -300.
    assert!((z_c - (-300.0)).abs() < 1e-9, "{z_c}");
}

#[test]
fn case_3a_crosses_between_samples_and_zero_suffices() {
    // r = 3, T = 1: q(s) = p(s; xi, 0) = -0.055 - (s - 0.5)^2 <= 0, so Phi_k(0) < 0.
    // With z = 1.8 the output p(s) = q(s) + 0.3 s^3 peaks at s = 0.7597 with
    // p = 0.0091 > 0, ends at p(1) = -0.005 with p'(1) = -0.1, p''(1) = -0.2:
    // every coefficient of the next state is negative, so Phi_{k+1} = p(1) < 0.
    let xi = [-0.305, 1.0, -2.0];
    let (case, z_c) = corrective_pseudo_input(&xi, -1000.0, 1.8, 1.0);
    assert_eq!((case, z_c), (Case::Case3a, 0.0));
}

#[test]
fn case_3b_crosses_between_samples_with_z_c1_binding() {
    // r = 2, gamma = -1000, y = -1e-5, y' = 0.1: Phi_k = -1e-5 + 0.01/2000 < 0.
    // z = -300: peak at s = 0.1/300 = 3.3e-4 < T with p = -1e-5 + 0.01/600 > 0,
    // y_{k+1} = -1e-5 + 1e-4 - 1.5e-4 = -6e-5 and y'_{k+1} = -0.2: Phi_{k+1} < 0.
    // z_c1 = 0.01 / (-2e-5) = -500; z_c2 = min(-100, -2 (9e-5) / 1e-6) = -180.
    let (case, z_c) = corrective_pseudo_input(&[-1e-5, 0.1], -1000.0, -300.0, T);
    assert_eq!(case, Case::Case3b);
    assert!((z_c - (-500.0)).abs() < 1e-9, "{z_c}");
}

#[test]
fn no_correction_passes_the_candidate() {
    // Far inside and moving away.
    let (case, z_c) = corrective_pseudo_input(&[-0.1, -0.2], -18.0, 3.0, T);
    assert_eq!((case, z_c), (Case::None, 3.0));
}

/// Outputs of constraints of relative degree 2 with rows `a` and `b = 0`.
fn outputs(rows: &[([f64; 2], [f64; 2])]) -> ConstraintOutputs {
    let mut out =
        ConstraintOutputs::new(2, &vec![2; rows.len()], &vec![-18.0; rows.len()]).unwrap();
    for (i, (xi, a)) in rows.iter().enumerate() {
        let (x, arow, b) = out.row_mut(i);
        x.copy_from_slice(xi);
        arow.copy_from_slice(a);
        *b = 0.0;
    }
    out
}

#[test]
fn second_constraint_becomes_active_only_after_the_first_correction() {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    // Wall A: a = (1, 0). Plane B: a = (-1, 1)/sqrt 2. Both at rest 1 um inside.
    // Under u_no = (10, 7), z_A = 10 (case 2a) and z_B = -3/sqrt 2 (safe). The
    // correction of A alone gives u = (0, 7), under which z_B = 7/sqrt 2 drives B
    // out within one step: B joins in the second round, and both get z_c = 0.
    let out = outputs(&[([-1e-6, 0.0], [1.0, 0.0]), ([-1e-6, 0.0], [-s, s])]);
    let mut law = ChatteringReductionLaw::new();
    let mut ws = Workspace::new(&out);
    let mut u = [0.0; 2];
    law.correct(&out, &[10.0, 7.0], T, &mut ws, &mut u).unwrap();
    let report = ws.report();
    assert_eq!(report.active(), &[0, 1]);
    assert_eq!(report.rounds(), 2);
    assert_eq!(report.cases(), &[Case::Case2a, Case::Case2a]);
    assert_eq!(report.command_source(), CommandSource::PseudoInverse);
    for i in 0..2 {
        assert!((out.pseudo_input(i, &u) - report.targets()[i]).abs() < 1e-12);
    }
    assert!(u[0].abs() < 1e-12 && u[1].abs() < 1e-12, "{u:?}");

    // The standard law makes one pass on z_no only: B stays inactive.
    let mut ws = Workspace::new(&out);
    // Move A outside its invariant set so that the standard law acts on it.
    let out_std = outputs(&[([1e-6, 0.0], [1.0, 0.0]), ([-1e-6, 0.0], [-s, s])]);
    StandardLaw::new()
        .correct(&out_std, &[10.0, 7.0], T, &mut ws, &mut u)
        .unwrap();
    assert_eq!(ws.report().active(), &[0]);
    assert!((u[0] - (-18.0)).abs() < 1e-12 && (u[1] - 7.0).abs() < 1e-12);
}

fn pushing_into(rows: &[[f64; 2]], u_no: [f64; 2]) -> (ConstraintOutputs, Workspace, [f64; 2]) {
    let rows: Vec<_> = rows.iter().map(|a| ([-1e-6, 0.0], *a)).collect();
    let out = outputs(&rows);
    let mut ws = Workspace::new(&out);
    let mut u = [f64::NAN; 2];
    ChatteringReductionLaw::new()
        .correct(&out, &u_no, T, &mut ws, &mut u)
        .unwrap();
    (out, ws, u)
}

#[test]
fn duplicate_plane_takes_the_qp_path() {
    let (out, ws, u) = pushing_into(&[[1.0, 0.0], [1.0, 0.0]], [10.0, 3.0]);
    let report = ws.report();
    assert_eq!(report.active().len(), 2);
    assert_eq!(report.command_source(), CommandSource::QuadraticProgram);
    assert!(u.iter().all(|v| v.is_finite()));
    for &i in report.active() {
        assert!(out.pseudo_input(i, &u) <= report.targets()[i] + 1e-7);
    }
    // The projection of u_no onto {u1 <= 0} is (0, 3).
    assert!(u[0].abs() < 1e-6 && (u[1] - 3.0).abs() < 1e-6, "{u:?}");
}

#[test]
fn three_planes_on_a_two_input_plant_take_the_qp_path() {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let (out, ws, u) = pushing_into(&[[1.0, 0.0], [0.0, 1.0], [s, s]], [10.0, 5.0]);
    let report = ws.report();
    assert_eq!(report.active(), &[0, 1, 2]);
    assert_eq!(report.command_source(), CommandSource::QuadraticProgram);
    assert!(report.command_source().is_fallback());
    for &i in report.active() {
        assert!(out.pseudo_input(i, &u) <= report.targets()[i] + 1e-7);
    }
    // min ||u - (10, 5)|| s.t. u1 <= 0, u2 <= 0, u1 + u2 <= 0 is u = (0, 0).
    assert!(u[0].abs() < 1e-6 && u[1].abs() < 1e-6, "{u:?}");
}

#[test]
fn contradictory_targets_still_give_a_finite_command() {
    // Outside two opposite walls at once: u1 <= -18 and -u1 <= -18 cannot both hold.
    let mut out = ConstraintOutputs::new(2, &[2, 2], &[-18.0, -18.0]).unwrap();
    for (i, a) in [[1.0, 0.0], [-1.0, 0.0]].iter().enumerate() {
        let (x, arow, _) = out.row_mut(i);
        x.copy_from_slice(&[1e-3, 0.0]);
        arow.copy_from_slice(a);
    }
    let mut ws = Workspace::new(&out);
    let mut u = [0.0; 2];
    ChatteringReductionLaw::new()
        .correct(&out, &[1.0, 2.0], T, &mut ws, &mut u)
        .unwrap();
    assert!(u.iter().all(|v| v.is_finite()));
    assert!(ws.report().command_source().is_fallback());
}

#[test]
fn overflowing_correction_is_an_error_not_a_non_finite_command() {
    // z_c - z_no = -1.7e308 - 1.7e308 overflows to -inf.
    let mut out = ConstraintOutputs::new(1, &[2], &[-1.7e308]).unwrap();
    let (x, a, _) = out.row_mut(0);
    x.copy_from_slice(&[1e-3, 0.0]);
    a[0] = 1.0;
    let mut ws = Workspace::new(&out);
    let mut u = [0.0];
    let err = ChatteringReductionLaw::new()
        .correct(&out, &[1.7e308], T, &mut ws, &mut u)
        .unwrap_err();
    assert_eq!(
        err,
        invariance_control::Error::CommandOverflow { active: 1 }
    );
    assert_eq!(u, [1.7e308], "u holds u_no, finite");
}

/// The law's case and target from the slice functions of SPEC 2 and 4, written
/// out as in (26): the reference for the specialised `r = 2` path.
fn case_by_definition(xi: &[f64], gamma: f64, z: f64, t: f64) -> (Case, f64) {
    use invariance_control::{invariance_function, max_over_interval, taylor_step, z_c1, z_c2};
    if invariance_function(xi, gamma) > 0.0 {
        return (Case::Case1, gamma.min(z));
    }
    let mut next = vec![0.0; xi.len()];
    taylor_step(xi, z, t, &mut next);
    let leaves = invariance_function(&next, gamma) > 0.0;
    let crosses = max_over_interval(xi, z, t) > 0.0;
    if !leaves && !crosses {
        return (Case::None, z);
    }
    let a = invariance_function(xi, 0.0) <= 0.0;
    let case = match (leaves, a) {
        (true, true) => Case::Case2a,
        (true, false) => Case::Case2b,
        (false, true) => Case::Case3a,
        (false, false) => Case::Case3b,
    };
    let target = if a {
        z.min(0.0)
    } else {
        z_c1(xi).max(gamma).min(z_c2(xi, t)).min(z)
    };
    (case, target)
}

#[test]
fn relative_degree_two_path_agrees_with_the_definition() {
    let mut rng = common::Rng::new(7);
    let mut uniform = |lo: f64, hi: f64| rng.uniform(lo, hi);
    let mut seen = std::collections::HashSet::new();
    for _ in 0..200_000 {
        let xi = [uniform(-3e-3, 1e-4), uniform(-0.5, 0.5)];
        let gamma = -uniform(1.0, 50.0);
        let z = uniform(-400.0, 400.0);
        let t = uniform(1e-4, 1e-2);
        let got = corrective_pseudo_input(&xi, gamma, z, t);
        assert_eq!(
            got,
            case_by_definition(&xi, gamma, z, t),
            "{xi:?} {gamma} {z} {t}"
        );
        seen.insert(got.0);
    }
    // Case 3a cannot occur for r = 2 (y' <= 0 and y <= 0 leave no interior peak).
    for case in [
        Case::None,
        Case::Case1,
        Case::Case2a,
        Case::Case2b,
        Case::Case3b,
    ] {
        assert!(seen.contains(&case), "{case:?} never drawn");
    }
}

/// The iteration (28) by its definition, through the workspace a user law
/// fills: every round checks every constraint outside `K` at its pseudo input
/// under the current command, with no shortcut.
fn by_definition(
    outputs: &ConstraintOutputs,
    u_no: &[f64],
    workspace: &mut Workspace,
    u: &mut [f64],
) -> Result<(), invariance_control::Error> {
    workspace.begin(outputs, u_no, T, u)?;
    loop {
        let before = workspace.report().active().len();
        for i in 0..outputs.len() {
            let report = workspace.report();
            if report.active().contains(&i) || report.unenforced().contains(&i) {
                continue;
            }
            let z = outputs.pseudo_input(i, u);
            let (case, target) = corrective_pseudo_input(outputs.xi(i), outputs.gamma(i), z, T);
            if case.is_corrective() {
                workspace.activate(outputs, i, case, target, z, u_no);
            }
        }
        if workspace.report().active().len() == before {
            break;
        }
        workspace.correct_active(outputs, u_no, u)?;
    }
    workspace.finish(outputs, u);
    Ok(())
}

#[test]
fn the_rounds_skip_only_checks_whose_answer_monotonicity_gives() {
    // The law's rounds check a constraint again only where its pseudo input grew
    // past the largest one found safe, and look ahead (`run_active_set`); on
    // random sets of 60 constraints on 3 inputs, pushed so that several rounds
    // run, they must give the definition's active set and command to the bit.
    let mut several_rounds = 0;
    for seed in 0..200 {
        let mut rng = invariance_fixtures::splitmix::SplitMix64::new(seed);
        let l = 60;
        let mut outputs =
            ConstraintOutputs::new(3, &[2; 60], &[-2.0; 60]).unwrap_or_else(|e| panic!("{e}"));
        for i in 0..l {
            let (xi, a, b) = outputs.row_mut(i);
            xi[0] = -rng.log_uniform(-6.0, -2.0);
            xi[1] = rng.signed(0.0, 0.01);
            for a in a.iter_mut() {
                *a = rng.signed(0.0, 1.0);
            }
            *b = rng.signed(0.0, 1.0);
        }
        let u_no: Vec<f64> = (0..3).map(|_| rng.signed(0.0, 20.0)).collect();
        let mut law = ChatteringReductionLaw::new();
        let mut workspace = Workspace::new(&outputs);
        let mut u = vec![0.0; 3];
        let law_result = law.correct(&outputs, &u_no, T, &mut workspace, &mut u);
        let mut reference = Workspace::new(&outputs);
        let mut u_ref = vec![0.0; 3];
        let reference_result = by_definition(&outputs, &u_no, &mut reference, &mut u_ref);
        assert_eq!(law_result.is_ok(), reference_result.is_ok(), "seed {seed}");
        let bits = |u: &[f64]| u.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&u), bits(&u_ref), "seed {seed}: command");
        let mut active = workspace.report().active().to_vec();
        let mut active_ref = reference.report().active().to_vec();
        active.sort_unstable();
        active_ref.sort_unstable();
        assert_eq!(active, active_ref, "seed {seed}: active set");
        assert_eq!(
            bits(workspace.report().targets()),
            bits(reference.report().targets()),
            "seed {seed}: targets"
        );
        several_rounds += usize::from(workspace.report().rounds() >= 3);
    }
    assert!(
        several_rounds >= 20,
        "only {several_rounds} of 200 sets ran 3 rounds or more"
    );
}
