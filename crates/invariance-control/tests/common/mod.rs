//! Shared helpers of the behaviour tests: the proptest settings and small matrix
//! helpers. The exact sampled-data simulation of linear plants under zero-order
//! hold (SPEC 7), the closed-loop harness, the paper's plant and the SplitMix64
//! generator live in the `invariance-fixtures` crate and are re-exported here
//! under the names the tests use.

// Each test file uses a different subset of the helpers.
#![allow(dead_code, unused_imports)]

pub use invariance_fixtures::zoh::{HeldInputPlant, IntervalFlow};
pub use invariance_fixtures::{
    check_points, horner, paper, run_closed_loop, Flow, Interval, MechanicalFlow, MechanicalPlant,
    SplitMix64 as Rng, ZeroOrderHold, INTERIOR_POINTS,
};
use nalgebra::DMatrix;
use proptest::test_runner::{Config as ProptestConfig, FileFailurePersistence};

/// Proptest settings: `default_cases` cases unless `PROPTEST_CASES` says otherwise,
/// so a long search is one environment variable away and CI stays at a few minutes.
/// Failing cases are persisted in `regressions` (a path relative to the crate).
pub fn config(default_cases: u32, regressions: &'static str) -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default_cases);
    ProptestConfig {
        cases,
        // The cases are long simulations; shrinking is still wanted but bounded.
        max_shrink_iters: 256,
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(regressions))),
        ..ProptestConfig::default()
    }
}

/// A random symmetric positive definite matrix `L L^T + delta I`, scaled so that its
/// eigenvalues lie roughly in `[scale / 10, 10 scale]`.
pub fn random_spd(rng: &mut Rng, p: usize, scale: f64) -> DMatrix<f64> {
    let l = DMatrix::from_fn(p, p, |_, _| rng.uniform(-1.0, 1.0));
    let spd = &l * l.transpose() + DMatrix::identity(p, p) * 0.3;
    let largest = spd.symmetric_eigenvalues().max();
    spd * (scale / largest) * 3.0
}

/// `x^T A y`.
pub fn bilinear(x: &[f64], a: &DMatrix<f64>, y: &[f64]) -> f64 {
    let mut total = 0.0;
    for i in 0..x.len() {
        for j in 0..y.len() {
            total += x[i] * a[(i, j)] * y[j];
        }
    }
    total
}

/// `A x`.
pub fn mat_vec(a: &DMatrix<f64>, x: &[f64]) -> Vec<f64> {
    (0..a.nrows())
        .map(|i| (0..a.ncols()).map(|j| a[(i, j)] * x[j]).sum())
        .collect()
}

/// `x^T y`.
pub fn dot(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}
