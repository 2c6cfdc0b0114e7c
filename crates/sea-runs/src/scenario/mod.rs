//! Scenario files (TOML): a robot with its SEA spec, a link-side backend, rates, sensors, a
//! controller (or open-loop motor torques), the initial state, disturbances and the
//! duration; see `docs/scenarios.md` for the schema and `examples/scenarios/` for files.
//! A scenario is a thin layer over [`sea_sim::SimulationBuilder`]: [`Scenario::builder`]
//! gives the builder it describes.

mod build;
mod overrides;
mod schema;

pub use overrides::{Override, ScenarioText};
pub use schema::*;

use sea_sim::SimError;
use std::path::{Path, PathBuf};

fn parse_error(what: String) -> SimError {
    SimError::InvalidConfig {
        field: "scenario".into(),
        reason: what,
    }
}

impl Scenario {
    /// Parses TOML text; its relative paths resolve against the current directory (or the
    /// one given to [`Scenario::with_directory`]).
    pub fn from_toml_str(text: &str) -> Result<Scenario, SimError> {
        toml::from_str(text).map_err(|e| parse_error(e.to_string()))
    }

    /// Reads a file; its relative paths resolve against the file's directory.
    pub fn from_file(path: &Path) -> Result<Scenario, SimError> {
        let text = std::fs::read_to_string(path).map_err(|e| SimError::InvalidConfig {
            field: "scenario file".into(),
            reason: format!("cannot read '{}': {e}", path.display()),
        })?;
        let scenario: Scenario = toml::from_str(&text).map_err(|e| SimError::InvalidConfig {
            field: "scenario file".into(),
            reason: format!("'{}': {e}", path.display()),
        })?;
        Ok(scenario.with_directory(file_directory(path)))
    }

    /// The same scenario with its relative paths resolved against `directory`.
    pub fn with_directory(mut self, directory: impl Into<PathBuf>) -> Self {
        self.directory = directory.into();
        self
    }

    /// The directory its relative paths resolve against (empty: the current directory).
    pub fn directory(&self) -> &Path {
        &self.directory
    }
}

/// The directory of the file at `path` (empty for a bare file name: the current directory).
pub(crate) fn file_directory(path: &Path) -> PathBuf {
    path.parent().map(Path::to_path_buf).unwrap_or_default()
}
