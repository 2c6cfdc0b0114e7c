//! # sea-sim
//!
//! The simulation engine for robots driven by series elastic actuators: one control cycle
//! after another, the sensors, the controller and the physics of the plant, each row of the
//! run handed to whatever keeps it. It reads no files but the URDF's collision meshes
//! (feature `meshes`), writes none, plots nothing and spawns no thread; scenario files,
//! output directories, metrics, figures and sweeps are sea-runs', built on this crate. In
//! the order the data of one run flows:
//!
//! 1. [`Simulation::builder`] puts together the robot ([`sea_dynamics::Model`] and its
//!    [`sea_dynamics::SeaJoints`]), the link-side [`Backend`], [`Obstacle`]s, [`Rates`],
//!    [`SensorConfig`], the initial state ([`BaseState`] for a floating base), a
//!    disturbance ([`Signal`]s) and a [`Controller`];
//! 2. every control period the [`Sensors`] sample the plant (quantization, noise, delay),
//!    the [`Controller`] turns the [`sea_control::Measurement`] into the motor torque τ_m
//!    (sea-control's [`sea_control::ControlCycle`], [`OpenLoop`], the scheduled outer loops
//!    [`ScheduledJointCompliance`] / [`ScheduledCartesianCompliance`], or a user's own law),
//!    and the command is saturated at ±τ_max
//!    ([`sea_dynamics::SeaJoints::saturate_motor_torque`]);
//! 3. the [`SeaPlant`] advances in whole physics steps ([`Integrator`]): motor side
//!    B θ̈ + τ_j = τ_m + τ_f(θ̇) with harmonic-drive-like friction ([`friction_torque`]), the
//!    spring-damper coupling (27) τ_j = K_j (θ − q) + D_j (θ̇ − q̇)
//!    ([`sea_dynamics::SeaJoints::coupling_torque`]), and the link side behind the
//!    [`LinkBackend`] trait: [`ReducedLinks`] (reduced coordinates, end stops, compliant
//!    contacts under a [`ContactLaw`]) or [`RapierLinks`] (a rapier3d-f64 multibody with
//!    rigid contacts, feature `rapier`);
//! 4. one row per control cycle goes to a [`RowSink`] — a [`Recording`] in memory
//!    ([`Simulation::run`]) or any sink of the caller's ([`Simulation::run_into`]); its
//!    columns are typed [`Channel`]s whose names and units are defined once ([`Channels`]).
//!
//! Step-wise use: [`Simulation::step`] makes one control cycle, [`Simulation::run_until`]
//! runs to a time. Every failure is a [`SimError`] that names the joint, body, setting or
//! time. [`prelude`] brings the names most programs use.

#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod contact;
mod convert;
mod error;
mod links;
mod plant;
mod recording;
mod run;

// 1. Putting a run together.
pub use run::builder::{Backend, InitialJointTorque, SimulationBuilder, DEFAULT_DIVERGENCE_SPEED};
pub use run::rates::{Rates, MAX_PHYSICS_HZ, MAX_PHYSICS_STEPS};
pub use run::signal::Signal;
pub use run::simulation::{RunOutcome, Simulation, MAX_IN_MEMORY_RECORDING_BYTES};

// 2. One control cycle: sensors, then the controller.
pub use run::controller::{Controller, OpenLoop};
pub use run::schedule::{PrescribedTorque, ScheduledCartesianCompliance, ScheduledJointCompliance};
pub use run::sensors::{SensorConfig, Sensors, MAX_DELAY_SAMPLES};

// 3. The plant: motor side and coupling, then the link side and its contacts.
pub use plant::friction::{friction_torque, DEFAULT_REGULARIZATION_VELOCITY};
pub use plant::{Actuation, Integrator, SeaPlant};

pub use links::base::BaseState;
#[cfg(feature = "rapier")]
pub use links::rapier::{RapierLinks, RapierOptions};
pub use links::reduced::ReducedLinks;
pub use links::{ContactForce, JointDrive, LinkBackend, MidpointDrive};

pub use contact::collision::{lowest_point, skipped_meshes, Obstacle, SkippedMesh};
pub use contact::compliant::ContactLaw;

// 4. The rows of the run.
pub use recording::channel::{
    Channel, Channels, CustomChannel, JointSignal, MissingChannel, Quantity, BASE_CHANNELS,
};
pub use recording::rows::{Recording, RowSink};

pub use error::SimError;

/// The names most programs that build and run a simulation use:
/// `use sea_sim::prelude::*;`.
pub mod prelude {
    pub use crate::{
        Backend, Channel, Channels, ContactLaw, Controller, JointSignal, LinkBackend, Obstacle,
        OpenLoop, Rates, Recording, RowSink, RunOutcome, SensorConfig, Signal, SimError,
        Simulation, SimulationBuilder,
    };
}
