//! # sea
//!
//! Robots driven by series elastic actuators with a physical damper beside the spring.
//! This facade re-exports the workspace crates, in the order a run uses them:
//! - [`dynamics`]: URDF models and rigid-body algorithms ([`sea_dynamics`]);
//! - [`control`]: torque and compliance controllers ([`sea_control`]);
//! - [`sim`]: the simulation engine ([`sea_sim`]);
//! - [`runs`]: scenario files, output directories, metrics, figures and sweeps
//!   ([`sea_runs`]);
//! - [`analysis`]: frequency analysis of the loops and identification of SEA parameters
//!   from logs ([`sea_analysis`]);
//! - [`nalgebra`], the linear algebra of every public signature, so a program needs no
//!   dependency of its own to name a `DVector`;
//! - [`prelude`]: the names most programs use;
//! - [`timing`]: the benchmark harness of `sea bench` (the hot paths timed in the
//!   reference tools' protocol).
//!
//! The `sea` command (`src/bin/sea`) and the examples (`examples/`) are applications of
//! them; the experiments they share live in the unpublished `sea-experiments` crate.

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub use nalgebra;
pub use sea_analysis as analysis;
pub use sea_control as control;
pub use sea_dynamics as dynamics;
pub use sea_runs as runs;
pub use sea_sim as sim;

pub mod timing;

/// The names most programs use: `use sea::prelude::*;`.
pub mod prelude {
    pub use sea_control::{ControlCycle, Measurement};
    pub use sea_dynamics::{Model, SeaJoints, SeaSpec, Workspace};
    pub use sea_runs::prelude::*;
}

/// The Rust examples of the README and of the pages that show Rust, compiled and run as doc
/// tests (`cargo test --doc -p sea`), as a program that depends on `sea` would run them.
#[cfg(doctest)]
mod documentation {
    #[doc = include_str!("../README.md")]
    struct Readme;
    #[doc = include_str!("../docs/library.md")]
    struct Library;
    #[doc = include_str!("../docs/sea-spec.md")]
    struct SeaSpecFiles;
}
