//! The dense QP (`invariance_control::dense_qp`) against Clarabel on the same
//! problems, `min ||u - u_0||^2 s.t. N u + b <= c, lower <= u <= upper`: random
//! feasible problems (bounds met by a random point with a random margin, a
//! nominal command out along the sum of the normals so that several rows bind)
//! of the sizes a sample meets:
//!
//! * `m = 3`, 4 rows, no box (the paper's corner);
//! * `m = 7`, 10 rows and the box (a robot arm's active rows inside its effort
//!   box, the bounded QP of SPEC 10.1);
//! * `m = 7`, 428 rows, no box (the CBF-QP on `panda-obstacles`);
//! * `m = 20`, 60 rows and the box.
//!
//! The dense QP cold (from `u_0`) and warm (from the last solve's active set, as
//! on consecutive samples), and Clarabel with a new solver per call (as the
//! library called it per sample before), in the same run; the setup checks that
//! both give the same command to `1e-6`.
//!
//! `cargo bench -p invariance-control --bench dense_qp`

mod common;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
};
use common::{criterion, SplitMix};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use invariance_control::dense_qp::{DenseHalfspaces, DenseQp, Halfspaces, QpOutcome, QpProblem};
use std::hint::black_box;

struct Problem {
    m: usize,
    halfspaces: DenseHalfspaces,
    rows: Vec<usize>,
    bounds: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    nominal: Vec<f64>,
}

fn problem(seed: u64, m: usize, rows: usize, with_box: bool) -> Problem {
    let mut rng = SplitMix::new(seed);
    let feasible: Vec<f64> = (0..m).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let (mut normals, mut offsets, mut bounds) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..rows {
        let n: Vec<f64> = (0..m).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let offset = rng.uniform(-1.0, 1.0);
        let value: f64 = n.iter().zip(&feasible).map(|(a, x)| a * x).sum::<f64>() + offset;
        bounds.push(value + rng.uniform(0.0, 1.0));
        offsets.push(offset);
        normals.extend(n);
    }
    let (lower, upper) = if with_box {
        (
            feasible.iter().map(|f| f - rng.uniform(0.2, 1.0)).collect(),
            feasible.iter().map(|f| f + rng.uniform(0.2, 1.0)).collect(),
        )
    } else {
        (Vec::new(), Vec::new())
    };
    // Out along the sum of the normals, so that several rows bind.
    let push: Vec<f64> = (0..m)
        .map(|j| (0..rows).map(|k| normals[k * m + j]).sum::<f64>() / (rows as f64).sqrt())
        .collect();
    let nominal = feasible
        .iter()
        .zip(&push)
        .map(|(f, p)| f + 2.0 * p + rng.uniform(-0.5, 0.5))
        .collect();
    Problem {
        m,
        halfspaces: DenseHalfspaces::new(m, normals, offsets, vec![1.0; rows])
            .expect("finite data"),
        rows: (0..rows).collect(),
        bounds,
        lower,
        upper,
        nominal,
    }
}

fn dense(p: &Problem, qp: &mut DenseQp, warm: bool, u: &mut [f64]) -> QpOutcome {
    let problem = QpProblem {
        halfspaces: &p.halfspaces,
        hard: &p.rows,
        soft: &[],
        bounds: &p.bounds,
        lower: &p.lower,
        upper: &p.upper,
        nominal: &p.nominal,
    };
    qp.solve(&problem, warm, u).expect("a valid problem")
}

/// Clarabel's solution with a new solver, as the library built one per sample.
fn clarabel(p: &Problem) -> Vec<f64> {
    let m = p.m;
    let mut rows: Vec<(Vec<f64>, f64)> = p
        .rows
        .iter()
        .map(|&k| {
            (
                p.halfspaces.normal(k).to_vec(),
                p.bounds[k] - p.halfspaces.offset(k),
            )
        })
        .collect();
    for j in 0..p.lower.len() {
        let mut e = vec![0.0; m];
        e[j] = 1.0;
        rows.push((e.clone(), p.upper[j]));
        e[j] = -1.0;
        rows.push((e, -p.lower[j]));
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
    let b: Vec<f64> = rows.iter().map(|(_, c)| *c).collect();
    let q: Vec<f64> = p.nominal.iter().map(|x| -x).collect();
    let settings = DefaultSettings {
        verbose: false,
        ..DefaultSettings::default()
    };
    let cones: [SupportedConeT<f64>; 1] = [NonnegativeConeT(k)];
    let mut solver = DefaultSolver::new(&CscMatrix::identity(m), &q, &a, &b, &cones, settings)
        .expect("a valid problem");
    solver.solve();
    assert!(matches!(
        solver.solution.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    ));
    solver.solution.x.clone()
}

fn dense_against_clarabel(c: &mut Criterion) {
    let mut group = c.benchmark_group("dense_qp_against_clarabel");
    for (m, rows, with_box) in [
        (3, 4, false),
        (7, 10, true),
        (7, 428, false),
        (20, 60, true),
    ] {
        let p = problem(42 + m as u64 + rows as u64, m, rows, with_box);
        let label = format!("m{m}_rows{rows}{}", if with_box { "_box" } else { "" });
        let mut qp = DenseQp::new(m, rows, with_box);
        let mut u = vec![0.0; m];
        assert_eq!(dense(&p, &mut qp, false, &mut u), QpOutcome::Solved);
        let active = qp.active_rows().count();
        let reference = clarabel(&p);
        let distance = u
            .iter()
            .zip(&reference)
            .fold(0.0_f64, |d, (a, b)| d.max((a - b).abs()));
        assert!(distance < 1e-6, "{label}: {u:?} against {reference:?}");
        eprintln!(
            "{label}: {active} active rows, {} steps cold, Clarabel within {distance:.1e}",
            qp.iterations()
        );
        group.bench_function(BenchmarkId::new("dense_cold", &label), |b| {
            b.iter(|| black_box(dense(&p, &mut qp, false, &mut u)))
        });
        group.bench_function(BenchmarkId::new("dense_warm", &label), |b| {
            b.iter(|| black_box(dense(&p, &mut qp, true, &mut u)))
        });
        group.bench_function(BenchmarkId::new("clarabel", &label), |b| {
            b.iter(|| black_box(clarabel(&p)))
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = criterion();
    targets = dense_against_clarabel
}
criterion_main!(benches);
