//! Proposition 2 on chains of integrators: started inside the invariant set and
//! pushed outward, the novel law keeps the continuous output non-positive at 100
//! points inside every interval over 10,000 samples; the standard law crosses zero
//! (the chattering of SPEC 3).
//!
//! Plant: `x_1' = x_2, ..., x_r' = u` under zero-order hold, constraint
//! `h = x_1 - 1 <= 0` of relative degree `r`. With `u` held, the output over an
//! interval is exactly the polynomial `sum_j x_{j+1} s^j/j! + u s^r/r! - 1`; it is
//! written out here independently of the library.

use invariance_control::{
    ChatteringReductionLaw, CorrectiveLaw, InvarianceFilter, LinearConstraint, LinearConstraints,
    StandardLaw,
};
use nalgebra::DMatrix;

const T_A: f64 = 1e-3;
const STEPS: usize = 10_000;
const POINTS: usize = 100;

fn factorial(j: usize) -> f64 {
    (1..=j).map(|k| k as f64).product()
}

/// State of the chain after `s` seconds of constant input `u`.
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

fn chain_model(r: usize, gamma: f64) -> LinearConstraints {
    let mut f = DMatrix::zeros(r, r);
    for j in 0..r - 1 {
        f[(j, j + 1)] = 1.0;
    }
    let mut b = DMatrix::zeros(r, 1);
    b[(r - 1, 0)] = 1.0;
    let mut normal = vec![0.0; r];
    normal[0] = 1.0;
    LinearConstraints::new(&f, &b, &[LinearConstraint::new(normal, -1.0, gamma)]).unwrap()
}

/// A stabilising state feedback to `x_1 = 1.5`, beyond the boundary at 1, with
/// poles at -4 (`(s + 4)^r`), plus a slow sinusoidal push so the boundary is
/// approached, left and re-approached.
fn nominal(x: &[f64], t: f64) -> f64 {
    let r = x.len();
    let lambda: f64 = 4.0;
    let binomial = |n: usize, k: usize| factorial(n) / (factorial(k) * factorial(n - k));
    let mut u = 0.0;
    for (j, &xj) in x.iter().enumerate() {
        let err = if j == 0 { xj - 1.5 } else { xj };
        u -= binomial(r, j) * lambda.powi((r - j) as i32) * err;
    }
    u + 3.0 * (0.7 * t).sin()
}

/// Runs the closed loop; returns (max output over samples and interior points,
/// number of samples with a correction).
fn run(r: usize, law: impl CorrectiveLaw) -> (f64, usize) {
    let mut filter = InvarianceFilter::new(chain_model(r, -2.0), law).unwrap();
    let mut x = vec![0.0; r];
    x[0] = 0.2;
    let mut worst = f64::NEG_INFINITY;
    let mut corrective = 0;
    for k in 0..STEPS {
        let t = k as f64 * T_A;
        let u_no = [nominal(&x, t)];
        let u = filter.step(&x, &u_no, T_A).unwrap()[0];
        assert!(u.is_finite());
        if (u - u_no[0]).abs() > 1e-9 {
            corrective += 1;
        }
        for p in 1..=POINTS {
            let s = T_A * p as f64 / (POINTS + 1) as f64;
            worst = worst.max(chain_flow(&x, u, s)[0] - 1.0);
        }
        x = chain_flow(&x, u, T_A);
        worst = worst.max(x[0] - 1.0);
    }
    (worst, corrective)
}

fn check(r: usize) {
    let (novel, novel_corrective) = run(r, ChatteringReductionLaw::new());
    let (standard, _) = run(r, StandardLaw::new());
    eprintln!("r={r}: novel max {novel:e} ({novel_corrective} corrective samples), standard max {standard:e}");
    assert!(novel_corrective > 0, "r={r}: the boundary must be reached");
    assert!(novel <= 1e-12, "r={r}: novel law reaches {novel:e}");
    assert!(
        novel > -1e-3,
        "r={r}: the output must come close to the boundary, got {novel:e}"
    );
    assert!(standard > 0.0, "r={r}: standard law stays at {standard:e}");
}

#[test]
fn relative_degree_1() {
    check(1);
}

#[test]
fn relative_degree_2() {
    check(2);
}

#[test]
fn relative_degree_3() {
    check(3);
}
