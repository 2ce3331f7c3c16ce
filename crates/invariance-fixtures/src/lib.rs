//! Fixtures shared by the tests, benchmarks and fuzz targets of the workspace, each
//! in one place with its exact answer where one exists:
//!
//! * [`paper`]: the paper's Cartesian robot `M q'' = u`, `M = 15 kg I3`, its planes
//!   (the variants h1, h2, h3 of `scenarios/paper-fig3.toml`), `gamma = -18` and
//!   the sample states of the benchmarks (SPEC 8);
//! * [`splitmix`]: the SplitMix64 generator for deterministic test sequences;
//! * [`allocator`]: a counting global allocator, to check that a control step
//!   allocates nothing;
//! * [`zoh`]: the exact flow of linear plants under zero-order hold (SPEC 7);
//! * [`closed_loop`]: one sampled-data loop of a filter on an exactly simulated
//!   plant, with the flow of every interval handed to the caller.
//!
//! Test code: the fixtures panic with a message on invalid set-ups instead of
//! returning errors.

pub mod allocator;
pub mod closed_loop;
pub mod paper;
pub mod splitmix;
pub mod zoh;

pub use allocator::{allocations, CountingAllocator};
pub use closed_loop::{run_closed_loop, Interval};
pub use splitmix::SplitMix64;
pub use zoh::{
    check_points, horner, Flow, MechanicalFlow, MechanicalPlant, ZeroOrderHold, INTERIOR_POINTS,
};
