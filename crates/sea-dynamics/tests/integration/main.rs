//! The integration tests of sea-dynamics, one test binary (one link instead of one per
//! file): each module is one subject, against an independent reference where there is one.
//!
//! - [`urdf_loading`], [`urdf_errors`]: what a URDF becomes, and every way one is refused;
//! - [`pinocchio_reference`], [`corpus`]: every algorithm against Pinocchio (committed
//!   fixtures; the whole example-robot-data corpus when its references are made);
//! - [`k_crate`]: kinematics against the `k` crate;
//! - [`properties`], [`floating_base`]: identities of rigid-body mechanics at random states;
//! - [`sea_spec`]: SEA spec files, their resolution and their errors;
//! - [`no_allocation`]: no heap allocation once a workspace exists.

// Counts the allocations of a thread inside `allocations_in` (see `no_allocation`).
#[global_allocator]
static GLOBAL: sea_test_support::CountingAllocator = sea_test_support::CountingAllocator;

mod corpus;
mod floating_base;
mod k_crate;
mod no_allocation;
mod pinocchio_reference;
mod properties;
mod sea_spec;
mod support;
mod urdf_errors;
mod urdf_loading;
