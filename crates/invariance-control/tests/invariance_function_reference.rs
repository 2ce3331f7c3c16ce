//! The invariance function and the bounds `z_c1`, `z_c2` against independent
//! references, relative degree 1 to 5 (SPEC 2 and 4): dense sampling of the
//! prediction polynomial, and monotone bisection on `zeta` over that sampled
//! maximum. The references never call the root-based code under test.

mod common;

use common::Rng;
use invariance_control::{invariance_function, max_over_interval, taylor_step, z_c1, z_c2};

fn factorial(j: usize) -> f64 {
    (1..=j).map(|k| k as f64).product()
}

/// `p(s; xi, z)` written out term by term, independently of the library's Horner form.
fn p(xi: &[f64], z: f64, s: f64) -> f64 {
    let r = xi.len();
    xi.iter()
        .enumerate()
        .map(|(j, x)| x * s.powi(j as i32) / factorial(j))
        .sum::<f64>()
        + z * s.powi(r as i32) / factorial(r)
}

/// `max_{s in [0, horizon]} p` by a dense grid refined by golden-section search
/// around the best grid points.
fn sampled_max(xi: &[f64], z: f64, horizon: f64) -> f64 {
    let n = 4000;
    let h = horizon / n as f64;
    let mut values: Vec<(f64, f64)> = (0..=n)
        .map(|k| {
            let s = k as f64 * h;
            (p(xi, z, s), s)
        })
        .collect();
    let mut best = values.iter().fold(f64::NEG_INFINITY, |m, v| m.max(v.0));
    values.sort_by(|a, b| b.0.total_cmp(&a.0));
    for &(_, s0) in values.iter().take(8) {
        let (mut a, mut b) = ((s0 - h).max(0.0), (s0 + h).min(horizon));
        let g = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..100 {
            let c = b - g * (b - a);
            let d = a + g * (b - a);
            if p(xi, z, c) > p(xi, z, d) {
                b = d;
            } else {
                a = c;
            }
        }
        best = best.max(p(xi, z, 0.5 * (a + b)));
    }
    best
}

/// A horizon beyond which `p` only decreases (Cauchy's bound on the roots of `p'`).
fn horizon(xi: &[f64], z: f64) -> f64 {
    let r = xi.len();
    let lead = (z / factorial(r - 1)).abs();
    let bound = xi
        .iter()
        .enumerate()
        .skip(1)
        .map(|(j, x)| (x / factorial(j - 1)).abs() / lead)
        .fold(0.0, f64::max);
    1.0 + bound
}

/// Reference `Phi(xi, z)` for `z < 0`, and for `z = 0` with the leading rule of SPEC 2.
fn reference_phi(xi: &[f64], z: f64) -> f64 {
    if z == 0.0 {
        let top = xi.iter().rposition(|&x| x != 0.0);
        return match top {
            None => 0.0,
            Some(0) => xi[0],
            Some(j) if xi[j] > 0.0 => f64::INFINITY,
            Some(j) => sampled_max(&xi[..=j - 1], xi[j], horizon(&xi[..j], xi[j])),
        };
    }
    sampled_max(xi, z, horizon(xi, z))
}

/// Largest `zeta` in `[lo, 0]` with `feasible(zeta)`, by bisection.
fn bisect(lo: f64, feasible: impl Fn(f64) -> bool) -> f64 {
    assert!(feasible(lo), "lower end must be feasible");
    if feasible(0.0) {
        return 0.0;
    }
    let (mut a, mut b) = (lo, 0.0);
    for _ in 0..80 {
        let mid = 0.5 * (a + b);
        if feasible(mid) {
            a = mid;
        } else {
            b = mid;
        }
    }
    a
}

fn random_xi(rng: &mut Rng, r: usize) -> Vec<f64> {
    (0..r)
        .map(|j| {
            let scale = 0.5_f64.powi(j as i32);
            rng.uniform(-1.0, 1.0) * scale
        })
        .collect()
}

#[test]
fn invariance_function_matches_dense_sampling_for_r_1_to_5() {
    let mut rng = Rng::new(1);
    for r in 1..=5 {
        for _ in 0..60 {
            let xi = random_xi(&mut rng, r);
            let gamma = -rng.uniform(0.2, 5.0);
            let got = invariance_function(&xi, gamma);
            let want = reference_phi(&xi, gamma);
            assert!(
                (got - want).abs() <= 1e-9 * (1.0 + want.abs()),
                "r={r} xi={xi:?} gamma={gamma}: {got} vs {want}"
            );
            assert!(got >= want - 1e-12, "the sampled max is a lower bound");
        }
    }
}

#[test]
fn invariance_function_with_zero_pseudo_input() {
    let mut rng = Rng::new(2);
    for r in 1..=5 {
        for _ in 0..40 {
            let xi = random_xi(&mut rng, r);
            let got = invariance_function(&xi, 0.0);
            let want = reference_phi(&xi, 0.0);
            if want.is_infinite() {
                assert_eq!(got, f64::INFINITY, "r={r} xi={xi:?}");
            } else {
                assert!(
                    (got - want).abs() <= 1e-9 * (1.0 + want.abs()),
                    "r={r} xi={xi:?}: {got} vs {want}"
                );
            }
        }
    }
}

#[test]
fn invariance_function_is_monotone() {
    let mut rng = Rng::new(3);
    for r in 1..=5 {
        for _ in 0..40 {
            let xi = random_xi(&mut rng, r);
            let g1 = -rng.uniform(0.5, 5.0);
            let g2 = g1 * rng.uniform(0.1, 0.9); // g1 < g2 < 0
            assert!(invariance_function(&xi, g1) <= invariance_function(&xi, g2) + 1e-15);
            let j = (rng.unit() * r as f64) as usize % r;
            let mut bigger = xi.clone();
            bigger[j] += rng.uniform(0.0, 0.5);
            assert!(invariance_function(&xi, g1) <= invariance_function(&bigger, g1) + 1e-15);
        }
    }
}

#[test]
fn max_over_interval_matches_dense_sampling() {
    let mut rng = Rng::new(4);
    for r in 1..=5 {
        for _ in 0..40 {
            let xi = random_xi(&mut rng, r);
            let z = rng.uniform(-5.0, 5.0);
            let t = rng.uniform(0.05, 2.0);
            let got = max_over_interval(&xi, z, t);
            let want = sampled_max(&xi, z, t);
            assert!(
                (got - want).abs() <= 1e-9 * (1.0 + want.abs()),
                "r={r}: {got} vs {want}"
            );
        }
    }
}

/// States of case b: inside the invariant set of some `gamma`, but `Phi(xi, 0) > 0`.
fn case_b_state(rng: &mut Rng, r: usize) -> (Vec<f64>, f64) {
    loop {
        let mut xi = random_xi(rng, r);
        xi[0] = -rng.uniform(0.01, 1.0);
        xi[r - 1] = rng.uniform(0.01, 1.0) * 0.5_f64.powi(r as i32 - 1);
        let gamma = -rng.uniform(1.0, 50.0);
        if r > 1 && invariance_function(&xi, gamma) <= 0.0 && invariance_function(&xi, 0.0) > 0.0 {
            return (xi, gamma);
        }
    }
}

#[test]
fn z_c1_matches_bisection_for_r_2_to_5() {
    let mut rng = Rng::new(5);
    for r in 2..=5 {
        for _ in 0..25 {
            let (xi, gamma) = case_b_state(&mut rng, r);
            let got = z_c1(&xi);
            let want = bisect(gamma, |zeta| reference_phi(&xi, zeta) <= 0.0);
            assert!(
                (got - want).abs() <= 1e-7 * (1.0 + want.abs()),
                "r={r} xi={xi:?}: {got} vs {want}"
            );
            // Exactness: the bound sits on the boundary of condition C1.
            assert!(invariance_function(&xi, got).abs() <= 1e-12 * (1.0 + xi[0].abs()) * 10.0);
        }
    }
}

#[test]
fn z_c1_for_relative_degree_one_is_zero_inside() {
    assert_eq!(z_c1(&[-0.3]), 0.0);
    assert_eq!(z_c1(&[0.3]), f64::NEG_INFINITY);
}

#[test]
fn z_c2_matches_bisection_for_r_1_to_5() {
    let mut rng = Rng::new(6);
    for r in 1..=5 {
        for _ in 0..25 {
            let (xi, gamma) = if r == 1 {
                (vec![-rng.uniform(0.01, 1.0)], -1.0)
            } else {
                case_b_state(&mut rng, r)
            };
            let t = rng.uniform(0.01, 0.5);
            let mut next = vec![0.0; r];
            let feasible = |zeta: f64| {
                let mut next = vec![0.0; r];
                taylor_step(&xi, zeta, t, &mut next);
                reference_phi(&next, 0.0) <= 0.0
            };
            let got = z_c2(&xi, t);
            let lo = -1e6;
            let want = if feasible(0.0) {
                f64::NAN
            } else {
                bisect(lo, feasible)
            };
            if want.is_nan() {
                // zero already suffices: z_c2 is the largest feasible value, >= 0.
                assert!(got >= 0.0, "r={r}: {got}");
                continue;
            }
            assert!(
                (got - want).abs() <= 1e-7 * (1.0 + want.abs()),
                "r={r} xi={xi:?} t={t} gamma={gamma}: {got} vs {want}"
            );
            taylor_step(&xi, got, t, &mut next);
            assert!(
                invariance_function(&next, 0.0) <= 1e-9,
                "C2 holds at z_c2: r={r} xi={xi:?} t={t} next={next:?} z={got} want={want}"
            );
        }
    }
}

#[test]
fn r2_closed_forms_of_the_paper() {
    // (27): z_c1 = y'^2 / (2 y), z_c2 = min(-y'/T, -2 (y + T y') / T^2).
    let (y, dy, t) = (-0.004, 0.25, 0.001);
    assert!((z_c1(&[y, dy]) - dy * dy / (2.0 * y)).abs() < 1e-12);
    assert!((z_c2(&[y, dy], t) - (-250.0_f64).min(-2.0 * (y + t * dy) / (t * t))).abs() < 1e-9);
    // Phi for r = 2 (SPEC 2).
    assert!((invariance_function(&[y, dy], -18.0) - (y + dy * dy / 36.0)).abs() < 1e-15);
}
