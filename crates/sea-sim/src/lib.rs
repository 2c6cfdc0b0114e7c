//! # sea-sim
//!
//! Simulation of robots driven by series elastic actuators (the world of the control
//! cycle in `ARCHITECTURE.md`):
//!
//! - [`SeaPlant`]: motor side B θ̈ + τ_j = τ_m + τ_f(θ̇) with harmonic-drive-like friction
//!   ([`friction_torque`]), the spring-damper coupling τ_j = K_j (θ − q) + D_j (θ̇ − q̇), and a
//!   link side behind the [`LinkBackend`] trait: [`ReducedLinks`] (sea-dynamics, joint end
//!   stops) or [`RapierLinks`] (rapier3d-f64 multibody with contacts);
//! - [`Sensors`]: encoder quantization, torque-sensor noise, sample-and-hold, delay;
//! - [`Scenario`] files, the [`Simulation`] runner, [`Recording`]s and [`RunMetrics`].

mod contact;
mod convert;
mod dense;
mod error;
mod links;
mod output;
mod plant;
mod run;
pub mod scenario;

/// Figures of runs (PNG).
pub mod figures {
    pub use crate::output::figures::*;
}

pub use contact::collision::{lowest_point, skipped_meshes, Obstacle, SkippedMesh};
pub use contact::compliant::ContactLaw;
pub use error::SimError;
pub use links::rapier::{RapierLinks, RapierOptions};
pub use links::reduced::ReducedLinks;
pub use links::{ContactForce, JointDrive, LinkBackend};
pub use output::figures::FigureError;
pub use output::metrics::{is_stable, rms_difference, MetricsError, RunMetrics, Stability};
pub use output::recording::Recording;
pub use plant::friction::{friction_torque, DEFAULT_REGULARIZATION_VELOCITY};
pub use plant::{Actuation, SeaPlant};
pub use run::sensors::{SensorConfig, Sensors};
pub use run::signal::Signal;
pub use run::simulation::{Controller, Rates, RunOutcome, Simulation};
pub use scenario::Scenario;
