//! Test support for the workspace's allocation tests: a global allocator that forwards every call
//! to the system allocator and counts each allocation and reallocation. A test binary that calls
//! any function of this crate links it, and with it the allocator (`#[global_allocator]` below);
//! binaries that do not are unaffected.
//!
//! * [`allocations`]: every thread's, for a binary that holds a single test (no other test
//!   thread allocates meanwhile);
//! * [`thread_allocations`] and [`allocations_in`]: the current thread's only, for tests that run
//!   in parallel.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The counting allocator (installed below).
struct Counting;

/// Allocations of every thread so far.
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Allocations of this thread so far (a const-initialised `Cell`, which never allocates).
    static THREAD: Cell<usize> = const { Cell::new(0) };
}

fn note_allocation() {
    ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
    // try_with: never panic inside the allocator (e.g. during thread-local teardown).
    let _ = THREAD.try_with(|c| c.set(c.get() + 1));
}

// SAFETY: forwards every call unchanged to the system allocator; the only additions are counter
// increments, which do not allocate.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note_allocation();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note_allocation();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Heap allocations and reallocations of every thread of this binary so far.
pub fn allocations() -> usize {
    ALLOCATIONS.load(Ordering::SeqCst)
}

/// Heap allocations and reallocations of the current thread so far.
pub fn thread_allocations() -> usize {
    THREAD.with(|c| c.get())
}

/// Heap allocations and reallocations made on the current thread while `f` runs.
pub fn allocations_in(f: impl FnOnce()) -> usize {
    let before = thread_allocations();
    f();
    thread_allocations() - before
}
