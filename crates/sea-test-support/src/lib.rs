//! Test helpers shared by the workspace's crates. Not part of the public API.
//!
//! [`CountingAllocator`] wraps the system allocator and, for the thread that runs a measured
//! section only, counts its `alloc`, `alloc_zeroed` and `realloc` calls ([`allocations_in`])
//! and the bytes it has live on the heap ([`peak_heap_growth_in`]). Both are thread-local,
//! so the other tests of the binary, which the harness runs on other threads meanwhile,
//! cannot add to them. A test binary installs it with
//!
//! ```ignore
//! #[global_allocator]
//! static GLOBAL: sea_test_support::CountingAllocator = sea_test_support::CountingAllocator;
//! ```

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// The system allocator, counting the allocations of the thread inside [`allocations_in`].
pub struct CountingAllocator;

thread_local! {
    // Const-initialized and without destructors: touching them never allocates.
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
    /// Bytes this thread allocated minus bytes it freed, and the largest value since the
    /// last reset.
    static LIVE: Cell<isize> = const { Cell::new(0) };
    static PEAK: Cell<isize> = const { Cell::new(0) };
}

fn count() {
    if COUNTING.try_with(Cell::get).unwrap_or(false) {
        let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
    }
}

fn grow(bytes: usize) {
    let _ = LIVE.try_with(|live| {
        let now = live.get() + bytes as isize;
        live.set(now);
        let _ = PEAK.try_with(|peak| peak.set(peak.get().max(now)));
    });
}

fn shrink(bytes: usize) {
    let _ = LIVE.try_with(|live| live.set(live.get() - bytes as isize));
}

// SAFETY: every call is forwarded unchanged to `System`; the counting has no effect on the
// memory handed out.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        grow(layout.size());
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        grow(layout.size());
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        grow(new_size);
        shrink(layout.size());
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        shrink(layout.size());
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// The largest growth of the heap by this thread (bytes it allocated and has not yet freed)
/// over its size at the start, while running `f` (0 if [`CountingAllocator`] is not the
/// global allocator). Memory that other threads allocate or free does not count, so run
/// the measured work on the calling thread.
pub fn peak_heap_growth_in(f: impl FnOnce()) -> usize {
    let start = LIVE.with(Cell::get);
    PEAK.with(|peak| peak.set(start));
    f();
    PEAK.with(Cell::get).saturating_sub(start).max(0) as usize
}

/// Heap allocations made by this thread while running `f` (0 if [`CountingAllocator`] is
/// not the global allocator — check with a deliberate allocation first).
pub fn allocations_in(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    COUNTING.with(|c| c.set(true));
    f();
    COUNTING.with(|c| c.set(false));
    ALLOCATIONS.with(Cell::get) - before
}
