//! # sea-experiments
//!
//! The experiments of the workspace, as applications of the library (not part of its
//! API): each takes its scenario files as an argument, runs them through
//! [`sea_runs::Scenario`] and writes its outputs through [`sea_runs::OutputDir`]. All run
//! on one [`harness`]: the cases an experiment compares, run side by side, each with its
//! metrics.
//!
//! - [`paper_1dof`]: the paper's simulations on its 1-DOF rig (Figs. 4–8, Tables I–II);
//!   [`paper_sensitivity`]: their sensitivity to the open settings, a resumable study of
//!   the sweep engine;
//! - [`arm_7dof`]: the iiwa14 arm reaching through a table top as a damped SEA, a
//!   standard SEA and an ideal torque source;
//! - [`quadruped_landing`]: ANYmal C on its SEAs dropped onto the ground, the same three
//!   cases ([`harness::Case::ROBOTS`]).
//!
//! Their command lines are `examples/paper_1dof.rs`, `examples/arm_7dof.rs` and
//! `examples/quadruped_landing.rs`; the claims of each are tested in the modules of the same
//! names in `tests/integration/`.

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod harness;

pub mod arm_7dof;
pub mod paper_1dof;
pub mod paper_sensitivity;
pub mod quadruped_landing;
