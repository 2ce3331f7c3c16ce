//! Shared helpers of the behaviour tests: the exact sampled-data simulation of
//! linear plants under zero-order hold (SPEC 7), a small deterministic random
//! number generator for the nominal input sequences, and the proptest settings.

// Each test file uses a different subset of the helpers.
#![allow(dead_code)]

use nalgebra::{DMatrix, DVector};
use proptest::test_runner::{Config as ProptestConfig, FileFailurePersistence};

/// Points strictly inside every sampling interval where the continuous output is
/// checked (the issue asks for at least 50; SPEC 7 for at least 10).
pub const INTERIOR_POINTS: usize = 50;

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

/// SplitMix64: tiny, deterministic and good enough for test sequences. Proptest
/// draws the seed, so a failing case is reproduced from its seed.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// `10^u` with `u` uniform in `[lo, hi)`.
    pub fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        10f64.powf(self.uniform(lo, hi))
    }

    /// Uniform in `[-hi, -lo] U [lo, hi]`.
    pub fn signed(&mut self, lo: f64, hi: f64) -> f64 {
        let v = self.uniform(lo, hi);
        if self.next_u64() & 1 == 0 {
            v
        } else {
            -v
        }
    }
}

/// The exact zero-order-hold flow of `x' = F x + B u` over one interval with `u`
/// constant: with the augmented matrix `A = [[F, B], [0, 0]]` and `v = (x, u)`,
/// `(x(s), u) = exp(A s) v = sum_k A^k v s^k / k!`. The terms `A^k v / k!` are
/// computed once per interval; every interior point is then a polynomial
/// evaluation. The series is summed until the terms no longer change the sum at
/// the longest time asked for, so the result is exact to rounding; for nilpotent
/// `A` (chains of integrators) it terminates by itself.
pub struct ZeroOrderHold {
    augmented: DMatrix<f64>,
    n: usize,
}

/// The terms `A^k v / k!` of one interval.
pub struct Flow {
    terms: Vec<DVector<f64>>,
    n: usize,
}

impl ZeroOrderHold {
    /// For `x' = F x + B u`.
    pub fn new(drift: &DMatrix<f64>, input: &DMatrix<f64>) -> Self {
        let n = drift.nrows();
        let m = input.ncols();
        let mut augmented = DMatrix::zeros(n + m, n + m);
        augmented.view_mut((0, 0), (n, n)).copy_from(drift);
        augmented.view_mut((0, n), (n, m)).copy_from(input);
        Self { augmented, n }
    }

    /// The flow from state `x` under the held command `u`, accurate on `[0, horizon]`.
    pub fn flow(&self, x: &[f64], u: &[f64], horizon: f64) -> Flow {
        let mut v = DVector::from_iterator(self.n + u.len(), x.iter().chain(u).copied());
        let scale = v.amax().max(f64::MIN_POSITIVE);
        let mut terms = vec![v.clone()];
        for k in 1..200_i32 {
            v = &self.augmented * v / f64::from(k);
            let size = v.amax() * horizon.powi(k);
            if size == 0.0 {
                break;
            }
            terms.push(v.clone());
            if size < 1e-20 * scale {
                break;
            }
        }
        Flow { terms, n: self.n }
    }
}

impl Flow {
    /// The state `s` seconds into the interval.
    pub fn state(&self, s: f64) -> Vec<f64> {
        let mut x = vec![0.0; self.n];
        for term in self.terms.iter().rev() {
            for (xj, tj) in x.iter_mut().zip(term.iter()) {
                *xj = *xj * s + tj;
            }
        }
        x
    }

    /// Coefficients of the output `c^T x(s) + d` as a polynomial in `s`, and the
    /// scale of its terms at `horizon` (for rounding tolerances).
    pub fn output_polynomial(&self, c: &[f64], d: f64, horizon: f64) -> (Vec<f64>, f64) {
        let mut coefficients: Vec<f64> = self
            .terms
            .iter()
            .map(|t| c.iter().zip(t.iter()).map(|(a, b)| a * b).sum())
            .collect();
        let mut scale = d.abs();
        for (k, term) in self.terms.iter().enumerate() {
            let magnitude: f64 = c.iter().zip(term.iter()).map(|(a, b)| (a * b).abs()).sum();
            scale = scale.max(magnitude * horizon.powi(k as i32));
        }
        coefficients[0] += d;
        (coefficients, scale)
    }
}

/// `sum_k c_k s^k` by Horner's rule.
pub fn horner(coefficients: &[f64], s: f64) -> f64 {
    coefficients.iter().rev().fold(0.0, |acc, c| acc * s + c)
}

/// The interior points `s_j = j T / (INTERIOR_POINTS + 1)`, `j = 1..=INTERIOR_POINTS`,
/// followed by the end of the interval `T`.
pub fn check_points(sampling_interval: f64) -> impl Iterator<Item = f64> {
    (1..=INTERIOR_POINTS + 1)
        .map(move |j| sampling_interval * j as f64 / (INTERIOR_POINTS + 1) as f64)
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
