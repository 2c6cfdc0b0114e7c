//! # sea-control
//!
//! Controllers for robots driven by series elastic actuators, for a real robot's 1–4 kHz
//! loop as well as for the simulator: pure functions of measurements and internal state,
//! no I/O, no heap allocation per cycle, and typed errors that leave the state unchanged.
//!
//! One cycle (Fig. 2 of the paper):
//!
//! 1. [`StateEstimator`]: [`Measurement`] (θ, q, θ̇, q̇, τ_j, time) → [`JointState`]
//!    (adds q̈ numeric or from the model, q⃛, τ̇_j);
//! 2. an [`OuterLoop`] ([`JointCompliance`] (31), [`CartesianCompliance`]) →
//!    [`TorqueReference`] (τ_d, τ̇_d, τ̈_d);
//! 3. a [`TorqueLoop`] → the saturated motor torque τ_m:
//!    - [`DampedSeaDob`]: the damped-SEA DOB loop (20) corrected, (21), in the observer
//!      form (34)–(35);
//!    - [`SeaPdDob`]: the standard-SEA PD+DOB baseline (29)–(30);
//!    - [`IdealTorqueSource`]: τ_j ≡ τ_d, for comparison runs.

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod error;
pub mod filter;
pub mod state;

mod cartesian_compliance;
mod cycle;
mod damped_sea_dob;
mod estimator;
mod ideal_torque_source;
mod joint_compliance;
mod joint_matrix;
mod observer;
mod outer_loop;
mod reference_filter;
mod sea_pd_dob;
mod torque_loop;

pub use cartesian_compliance::{CartesianCompliance, CartesianComplianceConfig};
pub use cycle::ControlCycle;
pub use damped_sea_dob::{DampedSeaDob, DampedSeaDobGains};
pub use error::ControlError;
pub use estimator::{EstimatorConfig, StateEstimator, VelocitySource};
pub use ideal_torque_source::IdealTorqueSource;
pub use joint_compliance::{GravityCompensation, JointCompliance, JointComplianceConfig};
pub use outer_loop::OuterLoop;
pub use reference_filter::ReferenceStep;
pub use sea_pd_dob::{SeaPdDob, SeaPdDobGains};
pub use state::{AccelerationSource, JointState, Measurement, TorqueReference};
pub use torque_loop::{LinkMotionCompensation, TorqueLoop};
