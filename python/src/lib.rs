//! `sea._native`: the Rust half of the Python package `sea` (python/sea), over the same
//! crates as the `sea` command:
//! - `model`: `sea.Model`, rigid-body dynamics of a URDF on numpy arrays;
//! - `spec`: `sea.SeaSpec`, a SEA joint spec file;
//! - `scenario`: `sea.Scenario`, a scenario with dotted-key overrides;
//! - `run`: `sea.simulate`, `sea.simulate_many` (rayon, GIL released) and `Run.write`;
//! - `sweep`: `sea.sweep` and the pieces `sea.distributed` schedules on Dask;
//! - `bench`: the Rust side of the package's benchmarks.
//!
//! Foreign types stay at the edges: numpy in `arrays`, Python values in `values`,
//! exceptions in `errors`. A Rust panic becomes pyo3's `PanicException` at the boundary
//! (a run's panic in a sweep becomes that row's error). The crate holds no `unsafe` code of
//! its own; pyo3's and numpy's macros generate some, so `unsafe_code` is not forbidden here
//! as it is in the other crates.

#![warn(missing_docs)]

mod arrays;
mod bench;
mod errors;
mod interrupt;
mod model;
mod run;
mod scenario;
mod spec;
mod sweep;
mod values;

use pyo3::prelude::*;

/// The native module of the `sea` package.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<model::Model>()?;
    m.add_class::<spec::SeaSpec>()?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<sweep::Sweep>()?;
    m.add_class::<sweep::SweepOutput>()?;
    m.add_function(wrap_pyfunction!(run::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(run::simulate_many, m)?)?;
    m.add_function(wrap_pyfunction!(run::write_run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(bench::rust_rnea_ns, m)?)?;
    m.add_function(wrap_pyfunction!(bench::rust_simulate_s, m)?)?;
    Ok(())
}
