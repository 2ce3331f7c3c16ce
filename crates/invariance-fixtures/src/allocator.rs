//! A global allocator that counts the allocations (and reallocations) made on
//! each thread, to check that a control step allocates nothing after construction
//! (the real-time requirement). It forwards every request to the system allocator.
//!
//! A `#[global_allocator]` must be declared in the binary that uses it (the test
//! or bench target itself), so install it there with one line,
//! `invariance_fixtures::install_counting_allocator!();`, or declare
//! `#[global_allocator] static A: CountingAllocator = CountingAllocator;`. Then
//! the allocations of a piece of code on the current thread are
//! `allocations()` after it minus `allocations()` before it; other threads (the
//! test harness, criterion) do not disturb the count.
//!
//! Exact answer: with the allocator installed, `Vec::<u8>::with_capacity(1)`
//! counts one allocation, and pushing past its capacity one more (a
//! reallocation); without it installed the count stays zero.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// The counting allocator (a unit struct, so a `static` can hold it).
pub struct CountingAllocator;

thread_local! {
    // Const-initialised `Cell<usize>`: no destructor and no lazy initialisation,
    // so reading it from inside the allocator cannot allocate.
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

fn count_one() {
    // try_with: thread-local storage may be gone while a thread shuts down.
    let _ = COUNT.try_with(|c| c.set(c.get() + 1));
}

// SAFETY: every request goes unchanged to `System`; the counter is a
// thread-local `Cell` that never allocates.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_one();
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count_one();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// Allocations and reallocations made so far on the current thread (always zero
/// unless [`CountingAllocator`] is the global allocator).
pub fn allocations() -> usize {
    COUNT.try_with(Cell::get).unwrap_or(0)
}

/// Declares [`CountingAllocator`] as the binary's global allocator.
#[macro_export]
macro_rules! install_counting_allocator {
    () => {
        #[global_allocator]
        static COUNTING_ALLOCATOR: $crate::CountingAllocator = $crate::CountingAllocator;
    };
}

#[cfg(test)]
mod tests {
    use super::allocations;

    // The library's unit-test binary does not install the allocator: nothing is
    // counted. The counting itself is exercised by the allocation tests of
    // invariance-control, which install it and must see the allocations of the
    // model construction.
    #[test]
    fn nothing_is_counted_without_the_allocator_installed() {
        let before = allocations();
        let v: Vec<u8> = Vec::with_capacity(16);
        std::hint::black_box(&v);
        assert_eq!(allocations(), before);
    }
}
