//! Time and memory of building a filter against the input dimension `m` (issue
//! 23, item 4): one plane on `M q'' = u` with `M = I_m`
//! (`LinearConstraints::mechanical`), then `InvarianceFilter::new` with the novel
//! law, without and with input limits (`with_input_limits` sizes the dense QP for
//! the box: `m` active rows at most).
//!
//! Before the timings, the bench prints per `m` the time of one build and the peak
//! of the bytes live during it (a global allocator that counts them), and what
//! the filter holds afterwards, for `BENCHMARKS.md`.
//!
//! `cargo bench -p invariance-control --bench build`

mod common;

use common::criterion;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use invariance_control::{
    ChatteringReductionLaw, InputLimits, InvarianceFilter, LinearConstraint, LinearConstraints,
};
use nalgebra::DMatrix;
use std::alloc::{GlobalAlloc, Layout, System};
use std::hint::black_box;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Forwards to the system allocator and tracks the bytes live and their peak.
struct PeakAllocator;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

fn grow(bytes: usize) {
    let live = LIVE.fetch_add(bytes, Ordering::Relaxed) + bytes;
    PEAK.fetch_max(live, Ordering::Relaxed);
}

// SAFETY: every request goes unchanged to `System`; the counters are atomics.
unsafe impl GlobalAlloc for PeakAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        grow(layout.size());
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        grow(new_size);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: PeakAllocator = PeakAllocator;

const INPUTS: [usize; 5] = [10, 50, 100, 200, 400];

/// The filter of one plane `q_1 <= 1` on `m` unit masses, with the box
/// `|u_j| <= 100` when `limited`.
fn build(m: usize, limited: bool) -> InvarianceFilter<LinearConstraints, ChatteringReductionLaw> {
    let mass = DMatrix::identity(m, m);
    let mut normal = vec![0.0; m];
    normal[0] = 1.0;
    let plane = LinearConstraint::new(normal, -1.0, -18.0);
    let model = LinearConstraints::cartesian_robot(&mass, &[plane]).expect("a valid plane");
    let filter = InvarianceFilter::new(model, ChatteringReductionLaw::new()).expect("a filter");
    if limited {
        let limits = InputLimits::symmetric(&vec![100.0; m]).expect("a box");
        filter
            .with_input_limits(limits)
            .expect("limits of the right size")
    } else {
        filter
    }
}

/// Peak bytes live while `f` runs, above what was live before.
fn peak_bytes<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let before = LIVE.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    let result = f();
    (result, PEAK.load(Ordering::Relaxed) - before)
}

fn builds(c: &mut Criterion) {
    for &m in &INPUTS {
        for limited in [false, true] {
            let started = std::time::Instant::now();
            let (filter, peak) = peak_bytes(|| build(m, limited));
            let seconds = started.elapsed().as_secs_f64();
            let live = {
                let before = LIVE.load(Ordering::Relaxed);
                drop(filter);
                before - LIVE.load(Ordering::Relaxed)
            };
            eprintln!(
                "m = {m:3}, input limits {limited:5}: {seconds:9.4} s, peak {:9.3} MB during \
                 the build, {:9.3} MB held by the filter",
                peak as f64 / 1e6,
                live as f64 / 1e6
            );
        }
    }
    let mut group = c.benchmark_group("filter_build");
    for &m in &INPUTS {
        group.bench_with_input(BenchmarkId::new("one_plane", m), &m, |b, &m| {
            b.iter(|| black_box(build(m, false)))
        });
        group.bench_with_input(BenchmarkId::new("one_plane_limited", m), &m, |b, &m| {
            b.iter(|| black_box(build(m, true)))
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    config = criterion();
    targets = builds
}
criterion_main!(benches);
