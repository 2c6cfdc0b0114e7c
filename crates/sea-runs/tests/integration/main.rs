//! The integration tests of sea-runs, one binary: sweeps, figures, and an hour-long run in
//! bounded memory.

// Counts the heap allocations of the thread inside `allocations_in` (the no-allocation
// tests); every other test allocates as usual.
#[global_allocator]
static GLOBAL: sea_test_support::CountingAllocator = sea_test_support::CountingAllocator;

mod figures;
mod long_run;
mod sweep;
