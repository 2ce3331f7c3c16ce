//! The dense QP (`invariance_control::dense_qp`, SPEC 6a and 10) against
//! independent references: Clarabel on random strictly convex QPs (same active
//! set, command within `1e-9` relative of the exact point of Clarabel's active
//! set), closed forms for dependent and contradictory rows, and for the least
//! shortfall (SPEC 10.2) a brute-force enumeration of every candidate point on
//! small problems.

mod common;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
};
use invariance_control::dense_qp::{DenseHalfspaces, DenseQp, QpOutcome, QpProblem};
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

/// A random problem: `rows` normals, bounds that a random point `x_f` meets
/// with a random margin (no two rows tight at one point but by chance), a box around `x_f` with some sides infinite, and a nominal
/// command far enough out that several rows bind.
struct Random {
    m: usize,
    halfspaces: DenseHalfspaces,
    normals: Vec<Vec<f64>>,
    bounds: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    nominal: Vec<f64>,
    feasible: Vec<f64>,
}

fn random_problem(seed: u64, m: usize, rows: usize, with_box: bool, scale: f64) -> Random {
    let mut rng = common::Rng::new(seed);
    let feasible: Vec<f64> = (0..m).map(|_| rng.uniform(-1.0, 1.0) * scale).collect();
    let mut normals = Vec::new();
    let mut bounds = Vec::new();
    let mut offsets = Vec::new();
    for _ in 0..rows {
        let n: Vec<f64> = (0..m).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let offset = rng.uniform(-1.0, 1.0) * scale;
        let slack = rng.uniform(0.0, 1.0) * scale;
        let value: f64 = n.iter().zip(&feasible).map(|(a, b)| a * b).sum::<f64>() + offset;
        bounds.push(value + slack);
        offsets.push(offset);
        normals.push(n);
    }
    let (mut lower, mut upper) = (Vec::new(), Vec::new());
    if with_box {
        for &f in &feasible {
            let lo = f - rng.uniform(0.0, 1.0) * scale;
            let hi = f + rng.uniform(0.0, 1.0) * scale;
            lower.push(if rng.uniform(0.0, 1.0) < 0.2 {
                f64::NEG_INFINITY
            } else {
                lo
            });
            upper.push(if rng.uniform(0.0, 1.0) < 0.2 {
                f64::INFINITY
            } else {
                hi
            });
        }
    }
    let nominal: Vec<f64> = feasible
        .iter()
        .map(|f| f + rng.uniform(-3.0, 3.0) * scale)
        .collect();
    let flat: Vec<f64> = normals.iter().flatten().copied().collect();
    let halfspaces = DenseHalfspaces::new(m, flat, offsets, vec![scale; rows]).unwrap();
    Random {
        m,
        halfspaces,
        normals,
        bounds,
        lower,
        upper,
        nominal,
        feasible,
    }
}

/// Clarabel's solution: the command, which rows bind and which box sides
/// (input, upper) bind (multiplier above slack).
struct Reference {
    rows: Vec<bool>,
    sides: Vec<(usize, bool)>,
}

/// Clarabel's solution of the same QP.
fn clarabel(p: &Random, scale: f64) -> Option<Reference> {
    let m = p.m;
    let mut rows: Vec<(Vec<f64>, f64)> = p
        .normals
        .iter()
        .zip(&p.bounds)
        .enumerate()
        .map(|(k, (n, c))| {
            (
                n.clone(),
                c - invariance_control::dense_qp::Halfspaces::offset(&p.halfspaces, k),
            )
        })
        .collect();
    let mut sides = Vec::new();
    for j in 0..p.lower.len() {
        let mut e = vec![0.0; m];
        if p.upper[j].is_finite() {
            e[j] = 1.0;
            rows.push((e.clone(), p.upper[j]));
            sides.push((j, true));
        }
        if p.lower[j].is_finite() {
            e[j] = -1.0;
            rows.push((e, -p.lower[j]));
            sides.push((j, false));
        }
    }
    let k = rows.len();
    let mut colptr = vec![0];
    let (mut rowval, mut nzval) = (Vec::new(), Vec::new());
    for j in 0..m {
        for (r, (n, _)) in rows.iter().enumerate() {
            if n[j] != 0.0 {
                rowval.push(r);
                nzval.push(n[j]);
            }
        }
        colptr.push(rowval.len());
    }
    let a = CscMatrix::new(k, m, colptr, rowval, nzval);
    // Clarabel's tolerances are absolute: it solves the problem in units of
    // `scale` (u = scale v, an exact change of variables).
    let b: Vec<f64> = rows.iter().map(|(_, c)| *c / scale).collect();
    let q: Vec<f64> = p.nominal.iter().map(|x| -x / scale).collect();
    let settings = DefaultSettings {
        verbose: false,
        tol_gap_abs: 1e-12,
        tol_gap_rel: 1e-12,
        tol_feas: 1e-12,
        ..DefaultSettings::default()
    };
    let cones: [SupportedConeT<f64>; 1] = [NonnegativeConeT(k)];
    let mut solver =
        DefaultSolver::new(&CscMatrix::identity(m), &q, &a, &b, &cones, settings).ok()?;
    solver.solve();
    if !matches!(
        solver.solution.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    ) {
        return None;
    }
    let s = &solver.solution;
    let binds = |r: usize| s.z[r] > s.s[r];
    let active_rows = (0..p.normals.len()).map(binds).collect();
    let active_sides = sides
        .iter()
        .enumerate()
        .filter(|(i, _)| binds(p.normals.len() + i))
        .map(|(_, side)| *side)
        .collect();
    Some(Reference {
        rows: active_rows,
        sides: active_sides,
    })
}

/// The exact minimiser on the hyperplanes of the given rows and box sides (an
/// SVD least-squares solve, independent of the solver's QR).
fn exact_point(p: &Random, rows: &[bool], sides: &[(usize, bool)]) -> Vec<f64> {
    let m = p.m;
    let mut fixed = vec![None; m];
    for &(j, upper) in sides {
        fixed[j] = Some(if upper { p.upper[j] } else { p.lower[j] });
    }
    let free: Vec<usize> = (0..m).filter(|&j| fixed[j].is_none()).collect();
    let mut u: Vec<f64> = (0..m).map(|j| fixed[j].unwrap_or(p.nominal[j])).collect();
    let active: Vec<usize> = (0..rows.len()).filter(|&k| rows[k]).collect();
    if !active.is_empty() && !free.is_empty() {
        let a = DMatrix::from_fn(active.len(), free.len(), |r, c| {
            p.normals[active[r]][free[c]]
        });
        let rhs = DVector::from_fn(active.len(), |r, _| {
            let k = active[r];
            let value: f64 = p.normals[k].iter().zip(&u).map(|(a, b)| a * b).sum::<f64>()
                + invariance_control::dense_qp::Halfspaces::offset(&p.halfspaces, k);
            p.bounds[k] - value
        });
        let step = a.svd(true, true).solve(&rhs, 1e-14).unwrap();
        for (c, &j) in free.iter().enumerate() {
            u[j] += step[c];
        }
    }
    u
}

fn relative_distance(a: &[f64], b: &[f64], scale: f64) -> f64 {
    let size = a.iter().chain(b).fold(scale, |s, v| s.max(v.abs()));
    a.iter()
        .zip(b)
        .fold(0.0_f64, |d, (x, y)| d.max((x - y).abs()))
        / size
}

fn solve(p: &Random, warm: Option<&mut DenseQp>) -> (Vec<f64>, QpOutcome, Vec<bool>) {
    let hard: Vec<usize> = (0..p.normals.len()).collect();
    let problem = QpProblem {
        halfspaces: &p.halfspaces,
        hard: &hard,
        soft: &[],
        bounds: &p.bounds,
        lower: &p.lower,
        upper: &p.upper,
        nominal: &p.nominal,
    };
    let mut own = DenseQp::new(p.m, p.normals.len(), true);
    let (qp, warm_start) = match warm {
        Some(qp) => (qp, true),
        None => (&mut own, false),
    };
    let mut u = vec![0.0; p.m];
    let outcome = qp.solve(&problem, warm_start, &mut u).unwrap();
    let active = (0..p.normals.len()).map(|k| qp.is_active_row(k)).collect();
    (u, outcome, active)
}

fn check_against_clarabel(seed: u64, m: usize, rows: usize, with_box: bool, scale: f64) {
    let p = random_problem(seed, m, rows, with_box, scale);
    let (u, outcome, active) = solve(&p, None);
    assert_eq!(outcome, QpOutcome::Solved, "seed {seed}");
    let Some(Reference {
        rows: clarabel_rows,
        sides: clarabel_sides,
    }) = clarabel(&p, scale)
    else {
        return;
    };
    assert_eq!(active, clarabel_rows, "seed {seed}: active rows");
    let reference = exact_point(&p, &clarabel_rows, &clarabel_sides);
    let distance = relative_distance(&u, &reference, scale);
    assert!(
        distance <= 1e-9,
        "seed {seed}: {u:?} against {reference:?} ({distance:e})"
    );
}

proptest! {
    #![proptest_config(common::config(256, "proptest-regressions/dense_qp.txt"))]

    /// Random feasible QPs, 1 to 8 inputs, up to 40 rows, with and without a box,
    /// at scales from 1e-8 to 1e8: the dense solver's active rows are Clarabel's
    /// and its command is the exact point of that active set to 1e-9.
    #[test]
    fn the_dense_qp_agrees_with_clarabel(
        seed in any::<u64>(),
        m in 1usize..=8,
        rows in 0usize..=40,
        with_box in any::<bool>(),
        exponent in -8i32..=8,
    ) {
        check_against_clarabel(seed, m, rows, with_box, 10f64.powi(exponent));
    }
}

fn one_input(rows: &[(f64, f64)], nominal: f64) -> (Vec<f64>, QpOutcome) {
    let halfspaces = DenseHalfspaces::new(
        1,
        rows.iter().map(|r| r.0).collect(),
        vec![0.0; rows.len()],
        vec![1.0; rows.len()],
    )
    .unwrap();
    let bounds: Vec<f64> = rows.iter().map(|r| r.1).collect();
    let hard: Vec<usize> = (0..rows.len()).collect();
    let mut qp = DenseQp::new(1, rows.len(), false);
    let mut u = [f64::NAN];
    let outcome = qp
        .solve(
            &QpProblem {
                halfspaces: &halfspaces,
                hard: &hard,
                soft: &[],
                bounds: &bounds,
                lower: &[],
                upper: &[],
                nominal: &[nominal],
            },
            false,
            &mut u,
        )
        .unwrap();
    (u.to_vec(), outcome)
}

#[test]
fn dependent_rows_give_the_projection_and_contradictory_ones_a_certificate() {
    // u <= 1 three times, and 2 u <= 2: the same half-space.
    let (u, outcome) = one_input(&[(1.0, 1.0), (1.0, 1.0), (2.0, 2.0), (1.0, 1.0)], 5.0);
    assert_eq!((u[0], outcome), (1.0, QpOutcome::Solved));
    // u <= 1 and u >= 1: exactly u = 1.
    let (u, outcome) = one_input(&[(1.0, 1.0), (-1.0, -1.0)], 5.0);
    assert_eq!((u[0], outcome), (1.0, QpOutcome::Solved));
    // u <= 0 and u >= 1: no command; the iterate is returned.
    let (u, outcome) = one_input(&[(1.0, 0.0), (-1.0, -1.0)], 5.0);
    assert_eq!(outcome, QpOutcome::Infeasible);
    assert!(u[0].is_finite());
}

#[test]
fn a_box_and_a_row_that_leave_no_command_are_infeasible() {
    // u1 + u2 <= -3 with |u_j| <= 1.
    let halfspaces = DenseHalfspaces::new(2, vec![1.0, 1.0], vec![0.0], vec![1.0]).unwrap();
    let mut qp = DenseQp::new(2, 1, true);
    let mut u = [0.0; 2];
    let problem = QpProblem {
        halfspaces: &halfspaces,
        hard: &[0],
        soft: &[],
        bounds: &[-3.0],
        lower: &[-1.0, -1.0],
        upper: &[1.0, 1.0],
        nominal: &[0.5, 0.0],
    };
    assert_eq!(
        qp.solve(&problem, false, &mut u).unwrap(),
        QpOutcome::Infeasible
    );
    assert!(u.iter().all(|v| v.abs() <= 1.0), "{u:?}");
    // With the row at -2 the corner (-1, -1) is the only command.
    let problem = QpProblem {
        bounds: &[-2.0],
        ..problem
    };
    assert_eq!(
        qp.solve(&problem, false, &mut u).unwrap(),
        QpOutcome::Solved
    );
    assert!(
        u.iter().all(|v| (v + 1.0).abs() <= 4.0 * f64::EPSILON),
        "{u:?}"
    );
}

#[test]
fn a_warm_start_from_the_last_active_set_gives_the_same_command_in_fewer_steps() {
    let p = random_problem(7, 6, 30, true, 1.0);
    let (cold, _, cold_active) = solve(&p, None);
    let mut qp = DenseQp::new(p.m, 30, true);
    let (_, _, _) = solve(&p, Some(&mut qp));
    let first = qp.iterations();
    let (warm, outcome, warm_active) = solve(&p, Some(&mut qp));
    assert_eq!(outcome, QpOutcome::Solved);
    assert_eq!(cold_active, warm_active);
    assert!(relative_distance(&cold, &warm, 1.0) < 1e-12);
    assert!(
        first > 0 && qp.iterations() < first,
        "{} then {}",
        first,
        qp.iterations()
    );
    assert_eq!(qp.iterations(), 0, "the last active set is the solution");
}

#[test]
fn the_iteration_cap_is_reported_when_it_binds() {
    let p = random_problem(11, 6, 30, true, 1.0);
    let hard: Vec<usize> = (0..30).collect();
    let mut qp = DenseQp::new(6, 30, true);
    qp.set_iteration_limit(Some(1));
    let mut u = vec![0.0; 6];
    let problem = QpProblem {
        halfspaces: &p.halfspaces,
        hard: &hard,
        soft: &[],
        bounds: &p.bounds,
        lower: &p.lower,
        upper: &p.upper,
        nominal: &p.nominal,
    };
    assert_eq!(
        qp.solve(&problem, false, &mut u).unwrap(),
        QpOutcome::IterationLimit
    );
    for (j, uj) in u.iter().enumerate() {
        assert!(p.lower[j] <= *uj && *uj <= p.upper[j]);
    }
    qp.set_iteration_limit(None);
    assert_eq!(
        qp.solve(&problem, false, &mut u).unwrap(),
        QpOutcome::Solved
    );
}

#[test]
fn a_huge_nominal_command_does_not_cancel_the_correction() {
    // u <= -10 from u_0 = 1e18 (and from 1e300): u = -10 exactly.
    for nominal in [1e18, 1e100, 1e300] {
        let (u, outcome) = one_input(&[(1.0, -10.0)], nominal);
        assert_eq!((u[0], outcome), (-10.0, QpOutcome::Solved), "{nominal:e}");
    }
}

#[test]
fn bad_problems_are_typed_errors() {
    let halfspaces = DenseHalfspaces::new(2, vec![1.0, 0.0], vec![0.0], vec![1.0]).unwrap();
    let mut qp = DenseQp::new(2, 1, false);
    let mut u = [0.0; 2];
    let problem = QpProblem {
        halfspaces: &halfspaces,
        hard: &[0],
        soft: &[],
        bounds: &[1.0],
        lower: &[],
        upper: &[],
        nominal: &[0.0, 0.0],
    };
    assert!(qp.solve(&problem, false, &mut u).is_ok());
    let bad_row = QpProblem {
        hard: &[1],
        ..problem
    };
    assert!(qp.solve(&bad_row, false, &mut u).is_err());
    let nan = QpProblem {
        nominal: &[f64::NAN, 0.0],
        ..problem
    };
    assert!(qp.solve(&nan, false, &mut u).is_err());
    let boxed = QpProblem {
        lower: &[-1.0, -1.0],
        upper: &[1.0, 1.0],
        ..problem
    };
    // Built without room for a box (one row, two inputs).
    assert!(qp.solve(&boxed, false, &mut u).is_err());
    assert!(DenseHalfspaces::new(2, vec![1.0], vec![0.0], vec![1.0]).is_err());
    assert!(DenseHalfspaces::new(1, vec![1.0], vec![0.0], vec![0.0]).is_err());
}

// --- the least shortfall (SPEC 10.2) against brute force ------------------------

/// A small least-shortfall problem: `soft` rows that the box (and the `hard`
/// rows) may not let every command meet.
struct Shortfall {
    p: Random,
    hard: Vec<usize>,
    soft: Vec<usize>,
}

fn shortfall_problem(seed: u64, m: usize, hard: usize, soft: usize, scale: f64) -> Shortfall {
    let mut p = random_problem(seed, m, hard + soft, true, scale);
    let mut rng = common::Rng::new(seed ^ 0x5eed);
    // Push the soft rows' bounds down so that the box cannot meet them all.
    for k in hard..hard + soft {
        p.bounds[k] -= rng.uniform(0.0, 4.0) * scale;
    }
    // A finite box, so that every candidate point is bounded.
    for j in 0..m {
        if !p.lower[j].is_finite() {
            p.lower[j] = p.feasible[j] - scale;
        }
        if !p.upper[j].is_finite() {
            p.upper[j] = p.feasible[j] + scale;
        }
    }
    Shortfall {
        p,
        hard: (0..hard).collect(),
        soft: (hard..hard + soft).collect(),
    }
}

/// Total missing force `sum_k max(0, n_k^T u + b_k - c_k) / ||n_k||` of the soft
/// rows.
fn missing_force(s: &Shortfall, u: &[f64]) -> f64 {
    s.soft
        .iter()
        .map(|&k| {
            let r = invariance_control::dense_qp::residual(&s.p.halfspaces, k, u, s.p.bounds[k]);
            let norm: f64 = s.p.normals[k].iter().map(|a| a * a).sum::<f64>().sqrt();
            r.max(0.0) / norm
        })
        .sum()
}

/// The least-shortfall command by brute force: the minimiser lies on the
/// intersection of some of the hyperplanes (rows and box faces) where it is the
/// projection of `u_0`, so every such projection onto at most `m` independent
/// hyperplanes is a candidate; among those in the box that meet the hard rows,
/// the least missing force, then the closest to `u_0`.
fn brute_force(s: &Shortfall) -> (Vec<f64>, f64) {
    let p = &s.p;
    let m = p.m;
    // Hyperplanes: (normal, value) with normal^T u = value.
    let mut planes: Vec<(Vec<f64>, f64)> = Vec::new();
    for k in 0..p.normals.len() {
        let offset = invariance_control::dense_qp::Halfspaces::offset(&p.halfspaces, k);
        planes.push((p.normals[k].clone(), p.bounds[k] - offset));
    }
    for j in 0..m {
        let mut e = vec![0.0; m];
        e[j] = 1.0;
        planes.push((e.clone(), p.upper[j]));
        planes.push((e, p.lower[j]));
    }
    let count = planes.len();
    let mut best: Option<(Vec<f64>, f64, f64)> = None;
    let scale = p
        .lower
        .iter()
        .chain(&p.upper)
        .chain(&p.nominal)
        .fold(0.0_f64, |s, v| s.max(v.abs()));
    // Forces equal to rounding are equal: then the closer command wins.
    let tolerance = 1e-12 * scale;
    for mask in 0u32..(1 << count) {
        let chosen: Vec<usize> = (0..count).filter(|i| mask & (1 << i) != 0).collect();
        if chosen.len() > m {
            continue;
        }
        let a = DMatrix::from_fn(chosen.len(), m, |r, c| planes[chosen[r]].0[c]);
        if !chosen.is_empty() && a.rank(1e-9) < chosen.len() {
            continue;
        }
        let mut u = p.nominal.clone();
        if !chosen.is_empty() {
            // u += A^T (A A^T)^-1 (v - A u) by LU, refined twice.
            let gram = (&a * a.transpose()).lu();
            for _ in 0..3 {
                let rhs = DVector::from_fn(chosen.len(), |r, _| {
                    let (n, v) = &planes[chosen[r]];
                    v - n.iter().zip(&u).map(|(a, b)| a * b).sum::<f64>()
                });
                let step = a.transpose() * gram.solve(&rhs).unwrap();
                for j in 0..m {
                    u[j] += step[j];
                }
            }
        }
        let in_box = (0..m)
            .all(|j| p.lower[j] - 1e-12 * scale <= u[j] && u[j] <= p.upper[j] + 1e-12 * scale);
        let hard_met = s.hard.iter().all(|&k| {
            invariance_control::dense_qp::residual(&p.halfspaces, k, &u, p.bounds[k])
                <= 1e-12 * scale
        });
        if !(in_box && hard_met) {
            continue;
        }
        let force = missing_force(s, &u);
        let distance: f64 = u.iter().zip(&p.nominal).map(|(a, b)| (a - b).powi(2)).sum();
        let better = match &best {
            None => true,
            Some((_, f, d)) => {
                // Forces equal to their rounding (relative to the force itself,
                // which a small normal makes large) are equal.
                let tolerance = tolerance + 1e-12 * force.max(*f);
                force < f - tolerance || (force <= f + tolerance && distance < *d)
            }
        };
        if better {
            best = Some((u, force, distance));
        }
    }
    let (u, force, _) = best.expect("the box holds a candidate");
    (u, force)
}

fn check_least_shortfall(seed: u64, m: usize, hard: usize, soft: usize, scale: f64) {
    let s = shortfall_problem(seed, m, hard, soft, scale);
    let p = &s.p;
    let mut qp = DenseQp::new(m, hard + soft, true);
    let mut u = vec![0.0; m];
    let outcome = qp
        .solve(
            &QpProblem {
                halfspaces: &p.halfspaces,
                hard: &s.hard,
                soft: &s.soft,
                bounds: &p.bounds,
                lower: &p.lower,
                upper: &p.upper,
                nominal: &p.nominal,
            },
            false,
            &mut u,
        )
        .unwrap();
    let (reference, force) = brute_force(&s);
    assert_eq!(outcome, QpOutcome::Solved, "seed {seed}");
    let found = missing_force(&s, &u);
    assert!(
        (found - force).abs() <= 1e-9 * scale.max(force),
        "seed {seed}: missing force {found:e} against {force:e}"
    );
    let distance = relative_distance(&u, &reference, scale);
    assert!(
        distance <= 1e-9,
        "seed {seed}: {u:?} against {reference:?} ({distance:e})"
    );
}

proptest! {
    #![proptest_config(common::config(256, "proptest-regressions/dense_qp_shortfall.txt"))]

    /// Random boxes that cannot meet every soft row, 1 to 3 inputs, up to two
    /// hard rows (feasible with the box) and four soft rows, scales 1e-6 to 1e6:
    /// the least missing force of brute force, and its command to 1e-9.
    #[test]
    fn the_least_shortfall_is_the_brute_force_one(
        seed in any::<u64>(),
        m in 1usize..=3,
        hard in 0usize..=2,
        soft in 1usize..=4,
        exponent in -6i32..=6,
    ) {
        check_least_shortfall(seed, m, hard, soft, 10f64.powi(exponent));
    }
}

#[test]
fn a_wall_the_box_cannot_brake_at_is_missed_by_the_least_force() {
    // u <= -18 (soft) with |u| <= 10 from u_0 = 100: u = -10, 8 short.
    let halfspaces = DenseHalfspaces::new(1, vec![1.0], vec![0.0], vec![18.0]).unwrap();
    let mut qp = DenseQp::new(1, 1, true);
    let mut u = [0.0];
    let problem = QpProblem {
        halfspaces: &halfspaces,
        hard: &[],
        soft: &[0],
        bounds: &[-18.0],
        lower: &[-10.0],
        upper: &[10.0],
        nominal: &[100.0],
    };
    assert_eq!(
        qp.solve(&problem, false, &mut u).unwrap(),
        QpOutcome::Solved
    );
    assert_eq!(u, [-10.0]);
    assert!(qp.is_missed_row(0));
    // The same at 1e-9 (the tiny box of issue 23, item 8): braking, not pushing.
    let tiny = DenseHalfspaces::new(1, vec![1.0], vec![0.0], vec![18e-9]).unwrap();
    let problem = QpProblem {
        halfspaces: &tiny,
        bounds: &[-18e-9],
        lower: &[-1e-9],
        upper: &[1e-9],
        nominal: &[1e-7],
        ..problem
    };
    assert_eq!(
        qp.solve(&problem, false, &mut u).unwrap(),
        QpOutcome::Solved
    );
    assert_eq!(u, [-1e-9]);
}

proptest! {
    #![proptest_config(common::config(512, "proptest-regressions/dense_qp_extreme.txt"))]

    /// Rows, bounds, boxes and nominal commands whose entries span 1e-150 to
    /// 1e150 (zero rows, duplicates and contradictions among them): the solver
    /// never panics, and its command is finite and inside the box unless it says
    /// the data overflowed.
    #[test]
    fn extreme_data_gives_an_outcome_and_a_finite_command(
        seed in any::<u64>(),
        m in 1usize..=5,
        rows in 0usize..=12,
        with_box in any::<bool>(),
        soft in any::<bool>(),
    ) {
        let mut rng = common::Rng::new(seed);
        let draw = |rng: &mut common::Rng| {
            let v = rng.signed(1.0, 1.0) * 10f64.powf(rng.uniform(-150.0, 150.0));
            if rng.uniform(0.0, 1.0) < 0.1 { 0.0 } else { v }
        };
        let mut normals = Vec::new();
        for _ in 0..rows * m {
            normals.push(draw(&mut rng));
        }
        let offsets: Vec<f64> = (0..rows).map(|_| draw(&mut rng)).collect();
        let bounds: Vec<f64> = (0..rows).map(|_| draw(&mut rng)).collect();
        let scales: Vec<f64> = (0..rows).map(|_| 10f64.powf(rng.uniform(-150.0, 150.0))).collect();
        let nominal: Vec<f64> = (0..m).map(|_| draw(&mut rng)).collect();
        let (mut lower, mut upper) = (Vec::new(), Vec::new());
        if with_box {
            for _ in 0..m {
                let (a, b) = (draw(&mut rng), draw(&mut rng));
                lower.push(a.min(b));
                upper.push(a.max(b));
            }
        }
        let halfspaces = DenseHalfspaces::new(m, normals, offsets, scales).unwrap();
        let all: Vec<usize> = (0..rows).collect();
        let (hard, soft_rows) = if soft { (&all[..rows / 2], &all[rows / 2..]) } else { (&all[..], &all[..0]) };
        let mut qp = DenseQp::new(m, rows, true);
        let mut u = vec![0.0; m];
        let outcome = qp
            .solve(
                &QpProblem {
                    halfspaces: &halfspaces,
                    hard,
                    soft: soft_rows,
                    bounds: &bounds,
                    lower: &lower,
                    upper: &upper,
                    nominal: &nominal,
                },
                seed % 2 == 0,
                &mut u,
            )
            .unwrap();
        if outcome != QpOutcome::NotFinite {
            prop_assert!(u.iter().all(|v| v.is_finite()), "{outcome:?} {u:?}");
            if with_box {
                for j in 0..m {
                    prop_assert!(lower[j] <= u[j] && u[j] <= upper[j], "{outcome:?} {u:?}");
                }
            }
        } else {
            prop_assert_eq!(&u, &nominal);
        }
    }
}
