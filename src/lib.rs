//! # sea
//!
//! Robots driven by series elastic actuators with a physical damper beside the spring.
//! This facade re-exports the workspace crates:
//! - [`dynamics`]: URDF models and rigid-body algorithms ([`sea_dynamics`]);
//! - [`control`]: torque and compliance controllers ([`sea_control`]);
//! - [`sim`]: the simulator ([`sea_sim`]);
//! - [`analysis`]: frequency analysis of the loops and identification of SEA parameters
//!   from logs ([`sea_analysis`]).
//!
//! The `sea` command (`src/bin/sea`) and the examples (`examples/`) are applications of
//! them; the experiments they share live in the unpublished `sea-experiments` crate.

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub use sea_analysis as analysis;
pub use sea_control as control;
pub use sea_dynamics as dynamics;
pub use sea_sim as sim;
