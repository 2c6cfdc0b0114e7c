//! # sea-runs
//!
//! The applications of the sea-sim engine: what turns a simulation into an experiment that
//! a file describes, that leaves files behind and that can be repeated over a grid. In the
//! order a run's data flows through them:
//!
//! 1. a [`Scenario`] (TOML, `docs/scenarios.md`) names the robot, its SEA spec, the
//!    backend, rates, sensors, controller, initial state, disturbances and duration; it
//!    remembers the directory of its file, against which its relative paths resolve, and
//!    [`Scenario::build`] turns it into a [`sea_sim::Simulation`] through the engine's
//!    builder. [`scenario::ScenarioText`] edits one by dotted keys ([`scenario::Override`]);
//! 2. the run's rows stream into [`RunFiles`] (a [`sea_sim::RowSink`]) in an [`OutputDir`]
//!    (staged, locked, committed whole): `run.csv` ([`CsvFile`]), `metrics.json`
//!    ([`MetricsSink`] → [`RunMetrics`] → [`RunSummary`], written by [`to_json`]) and the
//!    [`figures`] (feature `figures`);
//! 3. [`sweep`] runs a scenario over a grid of key values, and any [`sweep::Study`] of
//!    independent runs, in parallel ([`sweep::parallel_map`]), one resumable row each;
//! 4. [`interrupt`] turns Ctrl-C into a flag that runs and sweeps poll, once an
//!    application asks for it.
//!
//! Failures are [`RunError`]s, which wrap the engine's [`sea_sim::SimError`]; scenario
//! files report theirs as [`sea_sim::SimError::InvalidConfig`] naming the key.

#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod error;
#[cfg(feature = "figures")]
pub mod figures;
pub mod interrupt;
mod metrics;
mod output;
pub mod scenario;
mod summary;
pub mod sweep;

// 1. The scenario.
pub use scenario::Scenario;

// 2. What a run leaves behind.
pub use output::csv::{write_recording, CsvFile, CsvWriter};
pub use output::dir::{OutputDir, OutputError};
pub use output::json::{to_json, NonFiniteNumber};
pub use output::run_files::{RunFiles, RunInfo};

pub use metrics::{
    high_frequency_rms, is_stable, rms_difference, MetricsError, MetricsSink, RunMetrics,
    Stability, StabilitySink,
};
pub use summary::{MetricValue, RunSummary};

pub use error::RunError;

/// The names most applications use: `use sea_runs::prelude::*;` (with sea-sim's prelude).
pub mod prelude {
    pub use crate::{OutputDir, RunError, RunFiles, RunInfo, RunMetrics, RunSummary, Scenario};
    pub use sea_sim::prelude::*;
}
