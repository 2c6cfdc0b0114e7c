//! The Rust side of the Python package's benchmarks (python/benchmarks): the same work
//! timed through the Rust API in this process, so that the Python overhead is measured
//! against it under the same load.

use crate::arrays::read_vector;
use crate::errors::{IntoPy, Kind};
use crate::model::Model;
use crate::scenario::Scenario;
use nalgebra::DVector;
use numpy::PyReadonlyArray1;
use pyo3::prelude::*;
use sea_dynamics::{rnea, Workspace};
use sea_runs::RunSummary;
use std::hint::black_box;
use std::time::Instant;

/// Median over `repeats` batches of `iters` calls of sea-dynamics' `rnea` on `model` at
/// (q, v, a), in ns per call (the Rust call alone, as `sea bench` times it).
#[pyfunction]
pub fn rust_rnea_ns(
    model: &Model,
    q: PyReadonlyArray1<'_, f64>,
    v: PyReadonlyArray1<'_, f64>,
    a: PyReadonlyArray1<'_, f64>,
    iters: usize,
    repeats: usize,
) -> PyResult<f64> {
    let m = &model.model;
    let (mut qv, mut vv, mut av) = (
        DVector::zeros(m.nq()),
        DVector::zeros(m.nv()),
        DVector::zeros(m.nv()),
    );
    read_vector("q", &q, &mut qv, "configuration coordinates (nq)")?;
    read_vector("v", &v, &mut vv, "velocity coordinates (nv)")?;
    read_vector("a", &a, &mut av, "velocity coordinates (nv)")?;
    let mut ws = Workspace::new(m);
    let mut batches = Vec::with_capacity(repeats.max(1));
    for _ in 0..repeats.max(1) {
        let start = Instant::now();
        for _ in 0..iters.max(1) {
            black_box(rnea(m, &mut ws, black_box(&qv), &vv, &av).py(Kind::Model)?);
        }
        batches.push(start.elapsed().as_secs_f64() * 1e9 / iters.max(1) as f64);
    }
    batches.sort_by(f64::total_cmp);
    Ok(batches[batches.len() / 2])
}

/// Wall time [s] of one run of `scenario` through the Rust API, as a Rust program makes
/// it: read the scenario, build, run in memory, compute the summary (GIL released).
#[pyfunction]
pub fn rust_simulate_s(py: Python<'_>, scenario: &Scenario) -> PyResult<f64> {
    py.detach(|| {
        let start = Instant::now();
        let parsed = scenario.text.scenario()?;
        let mut simulation = parsed.build()?;
        let outcome = simulation.run(|_| {});
        let summary = RunSummary::of(
            &outcome.recording,
            parsed.rates.control_hz,
            outcome.error.is_none(),
            parsed.stability.as_ref(),
        )?;
        black_box((outcome, summary));
        Ok::<_, sea_runs::RunError>(start.elapsed().as_secs_f64())
    })
    .py(Kind::Scenario)
}
