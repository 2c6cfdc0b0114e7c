//! `sea.simulate`, `sea.simulate_many` and `Run.write`: a scenario run in memory, its
//! recording handed to Python as one numpy array per channel (no copy) with the metrics,
//! and written back through the same files `sea simulate` writes ([`RunFiles`]).

use crate::arrays::column;
use crate::errors::{raise, to_py_prefixed, IntoPy, Kind};
use crate::interrupt;
use crate::scenario::Scenario;
use crate::values::{json_to_py, to_toml};
use numpy::PyReadonlyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use sea_runs::sweep::parallel_map;
use sea_runs::{OutputDir, RunError, RunFiles, RunInfo, RunSummary, Stability};
use sea_sim::{Channel, Channels, CustomChannel, Recording, RowSink, SimError};
use serde::Deserialize;
use std::ops::ControlFlow;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// One finished run, in Rust.
struct Outcome {
    name: String,
    control_hz: f64,
    duration: f64,
    planned_rows: u64,
    stability: Option<Stability>,
    joint_names: Vec<String>,
    recording: Recording,
    summary: RunSummary,
    error: Option<String>,
    wall_time_s: f64,
}

/// Builds and runs `scenario` in memory; the error of a build is returned, that of a run
/// (divergence) kept in the outcome with what was recorded.
fn run_one(scenario: &Scenario, stop: &AtomicBool) -> Result<Outcome, RunError> {
    let start = Instant::now();
    let parsed = scenario.text.scenario()?;
    let mut simulation = parsed.build()?;
    let outcome = simulation.run_with(|_| {
        if interrupt::stopped(stop) {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    });
    if let Some(e @ SimError::Interrupted { .. }) = outcome.error {
        return Err(e.into());
    }
    let completed = outcome.error.is_none();
    let summary = RunSummary::of(
        &outcome.recording,
        parsed.rates.control_hz,
        completed,
        parsed.stability.as_ref(),
    )?;
    Ok(Outcome {
        name: parsed.name.clone(),
        control_hz: parsed.rates.control_hz,
        duration: simulation.duration().unwrap_or(0.0),
        planned_rows: simulation.rows().unwrap_or(0),
        stability: parsed.stability,
        joint_names: simulation.joint_names().to_vec(),
        recording: outcome.recording,
        summary,
        error: outcome.error.map(|e| e.to_string()),
        wall_time_s: start.elapsed().as_secs_f64(),
    })
}

/// The channel's kind, signal and joint (or link) for Python's `Channel`.
fn describe(
    channels: &Channels,
    c: Channel,
) -> (&'static str, Option<&'static str>, Option<String>) {
    match c {
        Channel::Time => ("time", None, None),
        Channel::Joint(signal, j) => (
            "joint",
            Some(signal.key()),
            Some(channels.joints()[j].clone()),
        ),
        Channel::ContactForce(l) => ("contact", None, Some(channels.contact_links()[l].clone())),
        Channel::Base(_) => ("base", None, None),
        Channel::Custom(_) => ("custom", None, None),
    }
}

/// The plain data of `sea.Run`.
fn to_python<'py>(py: Python<'py>, o: Outcome) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let channels = o.recording.channels().clone();
    let info = PyList::empty(py);
    for c in channels.iter() {
        let (kind, signal, owner) = describe(&channels, c);
        let item = PyDict::new(py);
        item.set_item("name", channels.name(c))?;
        item.set_item("unit", channels.unit(c))?;
        item.set_item("kind", kind)?;
        item.set_item("signal", signal)?;
        item.set_item("joint", owner)?;
        info.append(item)?;
    }
    let layout = PyDict::new(py);
    layout.set_item("joints", channels.joints().to_vec())?;
    layout.set_item("rotational", channels.rotational().to_vec())?;
    layout.set_item("contact_links", channels.contact_links().to_vec())?;
    layout.set_item(
        "custom",
        channels
            .custom()
            .iter()
            .map(|c| (c.name.clone(), c.unit.clone()))
            .collect::<Vec<_>>(),
    )?;
    let columns = PyDict::new(py);
    let (_, data) = o.recording.into_columns();
    for (name, values) in channels.names().zip(data) {
        columns.set_item(name, column(py, values))?;
    }
    let metrics = PyDict::new(py);
    for (name, value) in o.summary.values(&o.joint_names) {
        match value {
            sea_runs::MetricValue::Number(x) => metrics.set_item(name, x)?,
            sea_runs::MetricValue::Flag(b) => metrics.set_item(name, b)?,
            sea_runs::MetricValue::Absent => metrics.set_item(name, py.None())?,
        }
    }
    d.set_item("scenario", o.name)?;
    d.set_item("columns", columns)?;
    d.set_item("channels", info)?;
    d.set_item("joint_names", o.joint_names)?;
    d.set_item("metrics", metrics)?;
    d.set_item("error", o.error)?;
    d.set_item("control_hz", o.control_hz)?;
    d.set_item("duration", o.duration)?;
    d.set_item("planned_rows", o.planned_rows)?;
    d.set_item("wall_time_s", o.wall_time_s)?;
    d.set_item("layout", layout)?;
    d.set_item(
        "stability",
        match o.stability {
            Some(s) => json_to_py(
                py,
                &serde_json::to_value(s).expect("a criterion serializes"),
            )?,
            None => py.None().into_bound(py),
        },
    )?;
    Ok(d)
}

/// Runs `scenario` (GIL released, Ctrl-C stops it) and returns the data of a `sea.Run`.
#[pyfunction]
pub fn simulate<'py>(py: Python<'py>, scenario: Scenario) -> PyResult<Bound<'py, PyDict>> {
    let outcome = interrupt::run(py, move |stop| run_one(&scenario, &stop))?;
    to_python(py, outcome.py(Kind::Scenario)?)
}

/// Runs `scenarios` in parallel on `workers` threads (default: one per core), GIL
/// released; the data of one `sea.Run` per scenario, in order. The first scenario that
/// does not build raises, naming its position.
#[pyfunction]
#[pyo3(signature = (scenarios, workers = None))]
pub fn simulate_many<'py>(
    py: Python<'py>,
    scenarios: Vec<Scenario>,
    workers: Option<usize>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    if workers == Some(0) {
        return Err(raise(
            "ScenarioError",
            "workers must be at least 1 (or None: one per core)".into(),
        ));
    }
    // The sweep engine's scheduling: one task per run, results in the order given. Every
    // run is started (the stop given to it is never true): a Ctrl-C stops each run at its
    // next control cycle instead, and the interruption is raised.
    let outcomes = interrupt::run(py, move |stop| {
        parallel_map(&scenarios, workers, &|| false, |s| run_one(s, &stop))
    })?
    .py(Kind::Scenario)?;
    outcomes
        .into_iter()
        .flatten()
        .enumerate()
        .map(|(i, o)| match o {
            Ok(o) => to_python(py, o),
            Err(e) => Err(to_py_prefixed(
                Kind::Scenario,
                &e,
                &format!("scenario {i}: "),
            )),
        })
        .collect()
}

/// The `[stability]` of a run's data (a dict) as the Rust criterion.
fn stability(value: &Bound<'_, PyAny>) -> PyResult<Option<Stability>> {
    if value.is_none() {
        return Ok(None);
    }
    let toml = to_toml("stability", value)?;
    Stability::deserialize(toml)
        .map(Some)
        .map_err(|e| raise("ScenarioError", format!("invalid stability: {e}")))
}

/// Writes a run's data to `dir` as `sea simulate` would: `run.csv`, `metrics.json`, the
/// figures, in a locked directory committed whole.
#[pyfunction]
pub fn write_run(py: Python<'_>, dir: PathBuf, run: &Bound<'_, PyDict>) -> PyResult<Vec<PathBuf>> {
    let get = |key: &str| {
        run.get_item(key)?
            .ok_or_else(|| raise("ScenarioError", format!("the run's data has no '{key}'")))
    };
    let layout = get("layout")?;
    let layout = layout.cast::<PyDict>()?;
    let item = |key: &str| {
        layout
            .get_item(key)?
            .ok_or_else(|| raise("ScenarioError", format!("the run's layout has no '{key}'")))
    };
    let custom: Vec<(String, String)> = item("custom")?.extract()?;
    let channels = Channels::new(
        item("joints")?.extract()?,
        item("rotational")?.extract()?,
        item("contact_links")?.extract()?,
    )
    .with_custom(
        custom
            .into_iter()
            .map(|(n, u)| CustomChannel::new(n, u))
            .collect(),
    );
    let columns = get("columns")?;
    let columns = columns.cast::<PyDict>()?;
    let mut data = Vec::with_capacity(channels.len());
    for name in channels.names() {
        let array = columns
            .get_item(&name)?
            .ok_or_else(|| raise("ScenarioError", format!("the run has no column '{name}'")))?;
        let array: PyReadonlyArray1<'_, f64> = array.extract()?;
        data.push(array.as_array().to_vec());
    }
    let recording = Recording::from_columns(channels, data).py(Kind::Scenario)?;
    let name: String = get("scenario")?.extract()?;
    let control_hz: f64 = get("control_hz")?.extract()?;
    let duration: f64 = get("duration")?.extract()?;
    let planned_rows: u64 = get("planned_rows")?.extract()?;
    let wall_time_s: f64 = get("wall_time_s")?.extract()?;
    let error: Option<String> = get("error")?.extract()?;
    let joint_names: Vec<String> = get("joint_names")?.extract()?;
    let stability = stability(&get("stability")?)?;
    py.detach(move || -> Result<Vec<PathBuf>, RunError> {
        let out = OutputDir::open(&dir)?;
        let mut files =
            RunFiles::create(&out, control_hz, planned_rows as usize, duration, stability)?;
        recording
            .replay_into(&mut files as &mut dyn RowSink)
            .map_err(RunError::from)?;
        files.finish(
            &out,
            &RunInfo {
                name: &name,
                joint_names: &joint_names,
                channels: recording.channels(),
                wall_time_s,
                error: error.as_deref(),
            },
        )?;
        Ok(out.commit()?)
    })
    .py(Kind::Scenario)
}
