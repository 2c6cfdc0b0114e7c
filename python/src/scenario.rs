//! `sea.Scenario`: a scenario (docs/scenarios.md) as TOML text that remembers the directory
//! its paths are relative to; `with_overrides` applies dotted keys on the TOML tree, with the
//! schema's checks and messages.

use crate::errors::{raise, IntoPy, Kind};
use crate::values::{to_toml, toml_to_py};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use sea_runs::scenario::{Override, ScenarioText};
use std::path::{Path, PathBuf};

/// A scenario: a robot with its SEA spec, rates, sensors, a controller, the initial state
/// and the duration. Immutable; ``with_overrides`` makes a changed copy. Plain data: it
/// pickles as its TOML text and base directory.
#[pyclass(module = "sea", frozen, from_py_object)]
#[derive(Clone)]
pub struct Scenario {
    /// The text and its directory (absolute, so that a pickled scenario builds anywhere).
    pub(crate) text: ScenarioText,
}

/// `dir` made absolute (an empty path is the current directory).
fn absolute(dir: &Path) -> PathBuf {
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    std::path::absolute(dir).unwrap_or_else(|_| dir.to_path_buf())
}

impl Scenario {
    fn checked(text: ScenarioText) -> PyResult<Self> {
        let directory = absolute(text.directory());
        let text = text.with_directory(directory);
        text.scenario().py(Kind::Scenario)?;
        Ok(Self { text })
    }
}

#[pymethods]
impl Scenario {
    /// Reads a scenario file; its relative paths are relative to its directory. Raises
    /// ``sea.FileError`` if it cannot be read, ``sea.ScenarioError`` naming the key if it
    /// is invalid.
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Self> {
        std::fs::metadata(&path).map_err(|e| {
            raise(
                "FileError",
                format!("cannot read scenario file '{}': {e}", path.display()),
            )
        })?;
        Self::checked(ScenarioText::read(&path).py(Kind::Scenario)?)
    }

    /// Reads a scenario from TOML text; relative paths in it are relative to ``base_dir``
    /// (default: the current directory).
    #[staticmethod]
    #[pyo3(signature = (text, base_dir = None))]
    fn from_str(text: &str, base_dir: Option<PathBuf>) -> PyResult<Self> {
        let text = ScenarioText::parse(text).py(Kind::Scenario)?;
        Self::checked(text.with_directory(base_dir.unwrap_or_default()))
    }

    /// A copy with ``overrides`` applied: ``{"control.torque_loop.observer": 50.0,
    /// "sensors.seed": 3, "robot.damping_per_stiffness": 0.1}``, dotted keys as in the
    /// TOML (a whole-number segment indexes an array). Raises ``sea.ScenarioError`` naming
    /// the override that breaks the schema.
    fn with_overrides(&self, overrides: &Bound<'_, PyDict>) -> PyResult<Self> {
        let list = overrides
            .iter()
            .map(|(k, v)| {
                let key: String = k.extract().map_err(|_| {
                    raise(
                        "ScenarioError",
                        format!("override keys must be strings, got {k}"),
                    )
                })?;
                let value = to_toml(&format!("override '{key}'"), &v)?;
                Override::new(&key, value).py(Kind::Scenario)
            })
            .collect::<PyResult<Vec<_>>>()?;
        let text = self.text.with_overrides(&list).py(Kind::Scenario)?;
        Ok(Self { text })
    }

    /// The value at a dotted key, or None when the scenario does not set it.
    fn get<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.text.get(key).map(|v| toml_to_py(py, v)).transpose()
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> PyResult<String> {
        Ok(self.text.scenario().py(Kind::Scenario)?.name)
    }

    /// Simulated time [s].
    #[getter]
    fn duration(&self) -> PyResult<f64> {
        Ok(self.text.scenario().py(Kind::Scenario)?.duration)
    }

    /// The directory relative paths start from.
    #[getter]
    fn base_dir(&self) -> PathBuf {
        self.text.directory().to_path_buf()
    }

    /// The scenario as TOML text.
    fn to_toml(&self) -> String {
        self.text.to_toml()
    }

    fn __repr__(&self) -> String {
        let name = self.text.scenario().map(|s| s.name).unwrap_or_default();
        format!(
            "sea.Scenario('{name}', base_dir='{}')",
            self.text.directory().display()
        )
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.text == other.text
    }

    /// Pickles as its TOML text and base directory.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let this = slf.get();
        let ctor = py.get_type::<Scenario>().getattr("from_str")?;
        let args = PyTuple::new(
            py,
            [
                this.text.to_toml().into_pyobject(py)?.into_any(),
                this.text.directory().into_pyobject(py)?.into_any(),
            ],
        )?;
        Ok((ctor, args))
    }
}
