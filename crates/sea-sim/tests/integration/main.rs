//! The integration tests of sea-sim, one binary: the plant against analytic solutions and
//! energy balances, the link backends against each other, contacts, floating bases, meshes,
//! the run loop, and the allocation counts of the hot paths.

// Counts the heap allocations of the thread inside `allocations_in` (the no-allocation
// tests); every other test allocates as usual.
#[global_allocator]
static GLOBAL: sea_test_support::CountingAllocator = sea_test_support::CountingAllocator;

mod common;
mod compliant_contact;
mod floating_base;
mod mesh_colliders;
mod plant;
mod plant_accuracy;
mod rapier_backend;
mod simulation;
