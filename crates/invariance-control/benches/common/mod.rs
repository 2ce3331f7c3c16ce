//! Problems shared by the benchmarks: the paper's plant (SPEC 8), random planes on
//! chains of integrators, a seeded generator, a counting allocator and the
//! criterion settings.

#![allow(dead_code)] // each bench uses a part

use criterion::Criterion;
use invariance_control::{
    ConstraintModel, CorrectiveLaw, InvarianceFilter, LinearConstraint, LinearConstraints,
};
use nalgebra::DMatrix;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

/// The paper's sampling interval `T_A = 1 ms`.
pub const T_A: f64 = 1e-3;
/// The paper's `gamma = -18` for every constraint.
pub const GAMMA: f64 = -18.0;

/// Short runs: the machine is shared, and medians of 1 s of samples are stable
/// enough for ratios of 10 and more.
pub fn criterion() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_millis(400))
        .measurement_time(Duration::from_millis(1200))
        .sample_size(40)
        .noise_threshold(0.05)
}

/// The paper's Cartesian robot `M q'' = u`, `M = 15 kg I3`, with the constraints
/// `x1 >= 0.57`, `x2 >= 0.13`, `x1 <= 0.70` and the tilted plane
/// `0.86 x1 + x2 - 1.0 <= 0` (variant h1), all with `gamma = -18` (SPEC 8).
pub fn paper_planes() -> Vec<LinearConstraint> {
    vec![
        LinearConstraint::new(vec![-1.0, 0.0, 0.0], 0.57, GAMMA),
        LinearConstraint::new(vec![0.0, -1.0, 0.0], 0.13, GAMMA),
        LinearConstraint::new(vec![1.0, 0.0, 0.0], -0.70, GAMMA),
        LinearConstraint::new(vec![0.86, 1.0, 0.0], -1.0, GAMMA),
    ]
}

/// The paper's plant as linear constraints.
pub fn paper_model() -> LinearConstraints {
    let mass = DMatrix::from_diagonal_element(3, 3, 15.0);
    LinearConstraints::mechanical(&mass, &paper_planes()).expect("the paper's model is valid")
}

/// A state `x = (q, q')` with a nominal command and the number of constraints
/// that the bench expects to be active there.
#[derive(Clone, Debug)]
pub struct Sample {
    pub label: &'static str,
    pub x: Vec<f64>,
    pub u_no: Vec<f64>,
    pub active: usize,
}

/// States on the paper's plant where every law (standard, Euler look-ahead, novel,
/// CBF-QP with the default pole) has exactly 0, 1 and 2 active constraints: just
/// beyond the invariant set's boundary, where the standard law engages too.
pub fn paper_samples() -> Vec<Sample> {
    vec![
        Sample {
            label: "none",
            x: vec![0.60, 0.15, 0.0, 0.0, 0.0, 0.0],
            u_no: vec![0.0, 0.0, 0.0],
            active: 0,
        },
        Sample {
            // 2 mm from the wall x1 <= 0.70 at 0.3 m/s: Phi(gamma) = 0.5 mm > 0.
            label: "one",
            x: vec![0.698, 0.30, 0.0, 0.3, 0.0, 0.0],
            u_no: vec![100.0, 0.0, 0.0],
            active: 1,
        },
        Sample {
            // The corner of the wall and the tilted plane, moving into both.
            label: "two",
            x: vec![0.698, 0.396, 0.0, 0.3, 0.2, 0.0],
            u_no: vec![100.0, 100.0, 0.0],
            active: 2,
        },
    ]
}

/// States in front of the boundary, where the novel law works in cases 2b/3b
/// (conditions C1 and C2, its most expensive branch) and the standard law is idle.
pub fn paper_samples_case_b() -> Vec<Sample> {
    vec![
        Sample {
            // 2.6 mm from the wall at 0.3 m/s (the crate's doc example).
            label: "one_case_b",
            x: vec![0.6974, 0.30, 0.0, 0.3, 0.0, 0.0],
            u_no: vec![100.0, 0.0, 0.0],
            active: 1,
        },
        Sample {
            label: "two_case_b",
            x: vec![0.6974, 0.394, 0.0, 0.3, 0.2, 0.0],
            u_no: vec![100.0, 100.0, 0.0],
            active: 2,
        },
    ]
}

/// A filter at `sample`, checked to have the expected number of active
/// constraints, so the bench measures what its name says.
pub fn checked_filter<M: ConstraintModel, L: CorrectiveLaw>(
    model: M,
    law: L,
    sample: &Sample,
) -> InvarianceFilter<M, L> {
    let mut filter = InvarianceFilter::new(model, law).expect("valid filter");
    let u = filter
        .step(&sample.x, &sample.u_no, T_A)
        .expect("valid step")
        .to_vec();
    assert!(u.iter().all(|v| v.is_finite()));
    let active = filter.report().active().len();
    assert_eq!(
        active,
        sample.active,
        "law {} at {}: active {:?}, cases {:?}",
        filter.law().name(),
        sample.label,
        filter.report().active(),
        filter.report().cases()
    );
    filter
}

/// SplitMix64: a seeded generator, so every run benchmarks the same planes.
pub struct SplitMix(u64);

impl SplitMix {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A random unit vector in `R^m` (normalised Gaussian by Box-Muller).
    pub fn unit_vector(&mut self, m: usize) -> Vec<f64> {
        let mut v: Vec<f64> = (0..m)
            .map(|_| {
                let (u1, u2) = (1.0 - self.uniform(), self.uniform());
                (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
            })
            .collect();
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        v.iter_mut().for_each(|x| *x /= norm);
        v
    }
}

/// `m` chains of `r` integrators, `q^(r) = u`, state `x = (q, q', ..., q^(r-1))`
/// (`n = r m`), with `l` planes `n_i^T q + c_i <= 0`, all of relative degree `r`.
///
/// The first `active` planes are the coordinate planes `q_i <= delta_r` (with the
/// state at `q = 0`, moving towards them at `q' = 0.3`, and `u_no = 50` pushing);
/// the other `l - active` have random unit normals (fixed seed) at distance 1 to 2
/// from the origin, so a few constraints are active and most are far.
pub fn integrator_chains(
    r: usize,
    m: usize,
    l: usize,
    active: usize,
) -> (LinearConstraints, Sample) {
    assert!(active <= m && active <= l);
    let n = r * m;
    let mut f = DMatrix::zeros(n, n);
    for k in 0..r - 1 {
        f.view_mut((k * m, (k + 1) * m), (m, m))
            .fill_with_identity();
    }
    let mut b = DMatrix::zeros(n, m);
    b.view_mut(((r - 1) * m, 0), (m, m)).fill_with_identity();
    // Distances at which the novel law and the CBF-QP both engage (checked).
    let delta = match r {
        1 => 0.01,
        2 => 0.003,
        _ => 0.037,
    };
    let mut rng = SplitMix::new(0x5EED_0000 + (r * 1000 + m * 10000 + l) as u64);
    let mut planes = Vec::with_capacity(l);
    for i in 0..l {
        let (normal, offset) = if i < active {
            let mut e = vec![0.0; m];
            e[i] = 1.0;
            (e, -delta)
        } else {
            (rng.unit_vector(m), -(1.0 + rng.uniform()))
        };
        let mut lifted = normal;
        lifted.resize(n, 0.0);
        planes.push(LinearConstraint::new(lifted, offset, GAMMA));
    }
    let model = LinearConstraints::new(&f, &b, &planes).expect("valid chains");
    let mut x = vec![0.0; n];
    if r >= 2 {
        x[m..2 * m].fill(0.3);
    }
    let sample = Sample {
        label: "chains",
        x,
        u_no: vec![50.0; m],
        active,
    };
    (model, sample)
}

/// A global allocator that counts allocations, to check in a bench's setup that a
/// law allocates nothing per sample.
pub struct CountingAllocator;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// Allocations made so far (with [`CountingAllocator`] installed).
pub fn allocations() -> usize {
    ALLOCATIONS.load(Ordering::Relaxed)
}
