//! # sea-experiments
//!
//! The experiments of the workspace, as applications of the library (not part of its
//! API): each takes its scenario files as an argument, runs them through
//! [`sea_sim::Scenario`] and writes its outputs through [`sea_sim::OutputDir`].
//!
//! - [`paper_1dof`]: the paper's simulations on its 1-DOF rig (Figs. 4–8, Tables I–II);
//! - [`arm_7dof`]: the iiwa14 arm reaching through a table top as a damped SEA, a
//!   standard SEA and an ideal torque source.
//!
//! Their command lines are `examples/paper_1dof.rs` and `examples/arm_7dof.rs`; the
//! paper's claims are tested in `tests/paper_1dof.rs`, the arm's in `tests/arm_7dof.rs`.

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod arm_7dof;
pub mod paper_1dof;
