//! Hot loops allocate nothing: the allocation-counting tests, in one binary of their own because
//! they replace the global allocator.
//!
//! The counter is per thread (a `const` thread-local without destructor, so reading it never
//! allocates), so the tests can run in parallel: each counts only the allocations of the thread
//! that runs its kernel.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

mod damage_path_alloc;
mod dynamics_alloc;
mod rainflow_alloc;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

struct Counting;

fn count() {
    // `try_with`: a thread being torn down has no counter left; its allocations are not ours.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Heap allocations (and reallocations) made so far by the calling thread.
pub fn allocations() -> u64 {
    ALLOCATIONS.with(|c| c.get())
}
