//! The counting allocator's exact answer: one allocation for a `Vec` with
//! capacity, one more for the reallocation that growing it needs, none for
//! pushes within the capacity, counted per thread.

invariance_fixtures::install_counting_allocator!();

use invariance_fixtures::allocations;
use std::hint::black_box;

#[test]
fn allocations_and_reallocations_are_counted_on_this_thread() {
    let before = allocations();
    let mut v: Vec<u64> = Vec::with_capacity(2);
    assert_eq!(allocations() - before, 1);
    v.push(1);
    v.push(2);
    assert_eq!(allocations() - before, 1);
    v.push(3);
    black_box(&v);
    assert_eq!(allocations() - before, 2);
    drop(v);
    assert_eq!(allocations() - before, 2);
    // Each thread has its own count.
    let other = std::thread::spawn(|| {
        let before = allocations();
        black_box(vec![0u8; 64]);
        allocations() - before
    })
    .join()
    .expect("the thread runs");
    assert_eq!(other, 1);
}
