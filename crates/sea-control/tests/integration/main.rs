//! The integration tests of sea-control, one test binary (one link instead of one per file):
//!
//! - [`paper_1dof`]: the paper's claims on its 1-DOF rig (Table I) in closed-loop
//!   simulation, on the test-side plant and analytic references of [`common`];
//! - [`cartesian_compliance`]: the Cartesian law on published arms against sea-dynamics'
//!   Jacobian and gravity, and its derivatives against finite differences;
//! - [`no_allocation`]: no heap allocation per control cycle.

// Counts the allocations of a thread inside `allocations_in` (see `no_allocation`).
#[global_allocator]
static GLOBAL: sea_test_support::CountingAllocator = sea_test_support::CountingAllocator;

mod cartesian_compliance;
mod common;
mod no_allocation;
mod paper_1dof;
