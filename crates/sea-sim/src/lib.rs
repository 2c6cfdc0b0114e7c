//! # sea-sim
//!
//! Simulation of robots driven by series elastic actuators (the world of the control
//! cycle in `ARCHITECTURE.md`):
//!
//! - [`SeaPlant`]: motor side B θ̈ + τ_j = τ_m + τ_f(θ̇) with harmonic-drive-like friction
//!   ([`friction`]), the spring-damper coupling τ_j = K_j (θ − q) + D_j (θ̇ − q̇), and a
//!   link side behind the [`LinkBackend`] trait: [`ReducedLinks`] (sea-dynamics, joint end
//!   stops) or [`RapierLinks`] (rapier3d-f64 multibody with contacts);
//! - [`Sensors`]: encoder quantization, torque-sensor noise, sample-and-hold, delay;
//! - [`Scenario`] files, the [`Simulation`] runner, [`Recording`]s and [`RunMetrics`].

mod broad_phase;
pub mod collision;
pub mod compliant_contact;
mod convert;
mod dense;
pub mod error;
pub mod figures;
pub mod friction;
pub mod link_backend;
mod mesh_file;
pub mod metrics;
pub mod plant;
pub mod rapier;
pub mod recording;
pub mod reduced;
pub mod runner;
pub mod scenario;
pub mod schedule;
pub mod sensors;
pub mod signal;

pub use collision::{Obstacle, SkippedMesh};
pub use compliant_contact::ContactLaw;
pub use error::SimError;
pub use figures::FigureError;
pub use link_backend::{ContactForce, JointDrive, LinkBackend};
pub use metrics::{is_stable, rms_difference, MetricsError, RunMetrics, Stability};
pub use plant::{Actuation, SeaPlant};
pub use rapier::{RapierLinks, RapierOptions};
pub use recording::Recording;
pub use reduced::ReducedLinks;
pub use runner::{Controller, Rates, RunOutcome, Simulation};
pub use scenario::Scenario;
pub use sensors::{SensorConfig, Sensors};
pub use signal::Signal;
