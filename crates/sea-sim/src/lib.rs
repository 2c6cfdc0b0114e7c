//! # sea-sim
//!
//! Simulation of robots driven by series elastic actuators: the world of the control cycle
//! (`ARCHITECTURE.md`). One run, in the order its data flows:
//!
//! 1. [`Simulation::builder`] (or a [`Scenario`] file, a thin layer over it) puts together
//!    the robot ([`sea_dynamics::Model`] and its [`sea_dynamics::SeaJoints`]), the link-side
//!    [`Backend`], [`Obstacle`]s, [`Rates`], [`SensorConfig`], the initial state, a
//!    disturbance and a [`Controller`];
//! 2. every control period the [`Sensors`] sample the plant (quantization, noise, delay),
//!    the [`Controller`] turns the [`sea_control::Measurement`] into the motor torque τ_m
//!    (sea-control's [`sea_control::ControlCycle`], [`OpenLoop`], or a user's own law), and
//!    the command is saturated at ±τ_max ([`sea_dynamics::SeaJoints::saturate_motor_torque`]);
//! 3. the [`SeaPlant`] advances in whole physics steps: motor side B θ̈ + τ_j = τ_m + τ_f(θ̇)
//!    with harmonic-drive-like friction ([`friction_torque`]), the spring-damper coupling
//!    (27) τ_j = K_j (θ − q) + D_j (θ̇ − q̇) ([`sea_dynamics::SeaJoints::coupling_torque`]),
//!    and the link side behind the [`LinkBackend`] trait: [`ReducedLinks`] (reduced
//!    coordinates, end stops, compliant contacts) or [`RapierLinks`] (a rapier3d-f64
//!    multibody with rigid contacts, feature `rapier`);
//! 4. one row per control cycle goes to a [`RowSink`]: a [`Recording`] in memory
//!    ([`Simulation::run`]), or streamed ([`Simulation::run_into`]) to a CSV file
//!    ([`CsvWriter`]) and the [`MetricsSink`]; its columns are typed [`Channel`]s whose
//!    names and units are defined once ([`Channels`]);
//! 5. [`RunMetrics`], [`is_stable`], [`rms_difference`] and the [`figures`] (feature
//!    `figures`) summarise it.
//!
//! Step-wise use: [`Simulation::step`] makes one control cycle, [`Simulation::run_until`]
//! runs to a time.

#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod contact;
mod convert;
mod error;
mod links;
mod output;
mod plant;
mod run;
pub mod scenario;
pub mod sweep;

/// Figures of runs (PNG): per-joint run figures, overlays and stacked panels.
#[cfg(feature = "figures")]
pub mod figures {
    pub use crate::output::figures::*;
    pub use crate::output::heatmap::*;
}

pub use contact::collision::{lowest_point, skipped_meshes, Obstacle, SkippedMesh};
pub use contact::compliant::ContactLaw;
pub use error::SimError;
pub use links::base::BaseState;
#[cfg(feature = "rapier")]
pub use links::rapier::{RapierLinks, RapierOptions};
pub use links::reduced::ReducedLinks;
pub use links::{ContactForce, JointDrive, LinkBackend, MidpointDrive};
pub use output::channel::{
    Channel, Channels, CustomChannel, JointSignal, MissingChannel, Quantity, BASE_CHANNELS,
};
pub use output::csv::{CsvFile, CsvWriter};
pub use output::dir::{interrupt_requested, OutputDir, OutputError};
pub use output::envelope::{downsample, Envelope};
#[cfg(feature = "figures")]
pub use output::figures::{FigureError, RunFigures};
pub use output::json::{to_json, NonFiniteNumber};
pub use output::metrics::{
    high_frequency_rms, is_stable, rms_difference, MetricsError, MetricsSink, RunMetrics,
    Stability, StabilitySink,
};
pub use output::recording::{Recording, RowSink};
pub use output::run_files::{RunFiles, RunInfo};
pub use output::summary::{MetricValue, RunSummary};
pub use plant::friction::{friction_torque, DEFAULT_REGULARIZATION_VELOCITY};
pub use plant::{Actuation, Integrator, SeaPlant};
pub use run::builder::{Backend, InitialJointTorque, SimulationBuilder, DEFAULT_DIVERGENCE_SPEED};
pub use run::controller::{Controller, OpenLoop};
pub use run::rates::{Rates, MAX_PHYSICS_HZ, MAX_PHYSICS_STEPS};
pub use run::schedule::{PrescribedTorque, ScheduledCartesianCompliance, ScheduledJointCompliance};
pub use run::sensors::{SensorConfig, Sensors, MAX_DELAY_SAMPLES};
pub use run::signal::Signal;
pub use run::simulation::{RunOutcome, Simulation, MAX_IN_MEMORY_RECORDING_BYTES};
pub use scenario::Scenario;
