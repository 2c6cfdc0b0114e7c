//! `sea.sweep` and the pieces of a sweep for other schedulers (`sea.distributed`): the
//! plan's points as plain data, one point's row ([`evaluate`]), and the output directory
//! the rows are appended to and completed in. One implementation: sea-sim's `sweep`.

use crate::errors::{raise, to_py, IntoPy, Kind};
use crate::interrupt;
use crate::scenario::Scenario;
use crate::values::to_toml;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sea_runs::scenario::{Override, ScenarioText};
use sea_runs::sweep::{
    self as engine, Mark, Point, ResultsLayout, SweepOutput as RustOutput, SweepPlan,
};
use std::path::PathBuf;
use std::sync::Mutex;

/// The plan of `set` (`{key: [values]}`), `log` (`{key: (low, high, n)}`) and `seeds`.
fn plan(
    set: Option<&Bound<'_, PyDict>>,
    log: Option<&Bound<'_, PyDict>>,
    seeds: Option<u64>,
) -> PyResult<SweepPlan> {
    let mut plan = SweepPlan::new();
    if let Some(set) = set {
        for (k, v) in set.iter() {
            let key: String = k.extract()?;
            let values = v
                .try_iter()
                .map_err(|_| {
                    raise(
                        "SweepError",
                        format!("set['{key}'] must be a list of values"),
                    )
                })?
                .enumerate()
                .map(|(i, x)| to_toml(&format!("set['{key}'][{i}]"), &x?))
                .collect::<PyResult<Vec<_>>>()?;
            plan = plan.set(&key, values).py(Kind::Sweep)?;
        }
    }
    if let Some(log) = log {
        for (k, v) in log.iter() {
            let key: String = k.extract()?;
            let (lo, hi, n): (f64, f64, usize) = v
                .extract()
                .map_err(|_| raise("SweepError", format!("log['{key}'] must be (low, high, n)")))?;
            plan = plan.log(&key, lo, hi, n).py(Kind::Sweep)?;
        }
    }
    if let Some(n) = seeds {
        plan = plan.seeds(n).py(Kind::Sweep)?;
    }
    Ok(plan)
}

fn marks(marks: Option<Vec<(f64, f64, String)>>) -> Vec<Mark> {
    marks
        .unwrap_or_default()
        .into_iter()
        .map(|(x, y, label)| Mark { x, y, label })
        .collect()
}

/// A checked sweep: the scenario, the plan and the columns of `results.csv`.
#[pyclass(module = "sea._native", frozen)]
pub struct Sweep {
    sweep: engine::Sweep,
}

#[pymethods]
impl Sweep {
    /// Checks the sweep before any run (see `sea.sweep`).
    #[new]
    #[pyo3(signature = (scenario, set = None, log = None, seeds = None))]
    fn new(
        py: Python<'_>,
        scenario: Scenario,
        set: Option<&Bound<'_, PyDict>>,
        log: Option<&Bound<'_, PyDict>>,
        seeds: Option<u64>,
    ) -> PyResult<Self> {
        let plan = plan(set, log, seeds)?;
        let sweep = py
            .detach(|| engine::Sweep::new(scenario.text.clone(), plan))
            .py(Kind::Scenario)?;
        Ok(Self { sweep })
    }

    /// The columns of `results.csv`.
    #[getter]
    fn header(&self) -> Vec<String> {
        self.sweep.layout().header()
    }

    /// Every run as plain data (str, int, lists): what a worker needs for ``evaluate``.
    fn payloads<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let layout = self.sweep.layout();
        let scenario = self.sweep.base().to_toml();
        let base_dir = self.sweep.base().directory().display().to_string();
        self.sweep
            .points()
            .iter()
            .map(|p| {
                let d = PyDict::new(py);
                d.set_item("index", p.index)?;
                d.set_item("scenario", &scenario)?;
                d.set_item("base_dir", &base_dir)?;
                d.set_item(
                    "overrides",
                    p.overrides
                        .iter()
                        .map(|o| (o.key().to_string(), o.value().to_string()))
                        .collect::<Vec<_>>(),
                )?;
                d.set_item("parameters", layout.parameters.clone())?;
                d.set_item("metrics", layout.metrics.clone())?;
                Ok(d)
            })
            .collect()
    }

    /// Takes the output directory and opens its `results.csv` (see ``SweepOutput``).
    fn open(&self, py: Python<'_>, out: PathBuf) -> PyResult<SweepOutput> {
        let output = py.detach(|| self.sweep.open(&out)).py(Kind::Sweep)?;
        Ok(SweepOutput {
            output: Mutex::new(Some(output)),
        })
    }
}

/// A sweep's output directory while rows are appended (locked against a second sweep).
#[pyclass(module = "sea._native", frozen)]
pub struct SweepOutput {
    output: Mutex<Option<RustOutput>>,
}

impl SweepOutput {
    fn with<T>(&self, f: impl FnOnce(&mut RustOutput) -> PyResult<T>) -> PyResult<T> {
        let mut guard = self.output.lock().unwrap_or_else(|p| p.into_inner());
        match guard.as_mut() {
            Some(o) => f(o),
            None => Err(raise(
                "SweepError",
                "this sweep output is complete already".into(),
            )),
        }
    }
}

#[pymethods]
impl SweepOutput {
    /// True when run ``index`` has its row already.
    fn is_finished(&self, index: usize) -> PyResult<bool> {
        self.with(|o| Ok(o.results().is_finished(index)))
    }

    /// Appends the row of a finished run (``evaluate``'s fields), whole.
    fn append(&self, fields: Vec<String>) -> PyResult<()> {
        self.with(|o| o.append(fields).py(Kind::Sweep))
    }

    /// Rewrites `results.csv` in plan order, draws the heat maps (``marks``: ``(x, y,
    /// label)``) and commits; raises ``SweepError`` if runs are missing.
    #[pyo3(signature = (sweep, marks = None))]
    fn complete(
        &self,
        py: Python<'_>,
        sweep: &Sweep,
        marks: Option<Vec<(f64, f64, String)>>,
    ) -> PyResult<Vec<PathBuf>> {
        let output = self
            .output
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .take()
            .ok_or_else(|| raise("SweepError", "this sweep output is complete already".into()))?;
        let marks = self::marks(marks);
        py.detach(|| {
            output.complete(|results, out| sweep.sweep.draw_heat_maps(results, out, &marks))
        })
        .py(Kind::Sweep)
    }
}

/// The row (`results.csv` fields, plain strings) of one run of a sweep, from its payload
/// (``Sweep.payloads``); for workers of another scheduler. GIL released.
#[pyfunction]
pub fn evaluate(py: Python<'_>, payload: &Bound<'_, PyDict>) -> PyResult<Vec<String>> {
    let get = |key: &str| {
        payload
            .get_item(key)?
            .ok_or_else(|| raise("SweepError", format!("the run's payload has no '{key}'")))
    };
    let base_dir: PathBuf = get("base_dir")?.extract()?;
    let base = ScenarioText::parse(&get("scenario")?.extract::<String>()?)
        .py(Kind::Sweep)?
        .with_directory(base_dir);
    let overrides = get("overrides")?
        .extract::<Vec<(String, String)>>()?
        .into_iter()
        .map(|(k, v)| Override::new(&k, Override::parse_value(&v)).py(Kind::Sweep))
        .collect::<PyResult<Vec<_>>>()?;
    let point = Point {
        index: get("index")?.extract()?,
        overrides,
    };
    let layout = ResultsLayout {
        parameters: get("parameters")?.extract()?,
        metrics: get("metrics")?.extract()?,
    };
    let row = py.detach(|| engine::evaluate(&base, &point, &layout, &|| false));
    row.ok_or_else(|| raise("SweepError", "the run was interrupted".into()))
}

/// Runs a sweep into `out` on `workers` threads (GIL released, Ctrl-C stops it keeping
/// the finished rows); returns the files written.
#[pyfunction]
#[pyo3(signature = (scenario, out, set = None, log = None, seeds = None, workers = None, marks = None))]
#[allow(clippy::too_many_arguments)]
pub fn sweep(
    py: Python<'_>,
    scenario: Scenario,
    out: PathBuf,
    set: Option<&Bound<'_, PyDict>>,
    log: Option<&Bound<'_, PyDict>>,
    seeds: Option<u64>,
    workers: Option<usize>,
    marks: Option<Vec<(f64, f64, String)>>,
) -> PyResult<Vec<PathBuf>> {
    if workers == Some(0) {
        return Err(raise(
            "SweepError",
            "workers must be at least 1 (or None: one per core)".into(),
        ));
    }
    let plan = plan(set, log, seeds)?;
    let marks = self::marks(marks);
    let report = interrupt::run(py, move |stop| {
        let sweep = engine::Sweep::new(scenario.text.clone(), plan)?;
        sweep.run(
            &out,
            workers,
            &|_| {},
            &|| interrupt::stopped(&stop),
            |results, dir| sweep.draw_heat_maps(results, dir, &marks),
        )
    })?;
    match report {
        Ok(report) => Ok(report.files),
        // The scenario or an override the schema refuses.
        Err(engine::SweepError::Setup(e)) => Err(to_py(Kind::Scenario, &e)),
        Err(e) => Err(to_py(Kind::Sweep, &e)),
    }
}
