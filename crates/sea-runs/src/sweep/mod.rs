//! Sweeps: a scenario run over a grid of values of any of its keys (SEA-spec values through
//! `robot.friction_scale`, `robot.damping_scale`, `robot.damping_per_stiffness`), each grid
//! point for several noise seeds if asked (Monte-Carlo), in parallel, one row of
//! `results.csv` per run, resumable; `sea sweep` and the Python package's `sea.sweep` are
//! this module.
//!
//! 1. A [`SweepPlan`] holds the axes (`--set KEY=V1,V2,…`, `--log KEY=LO:HI:N`) and the
//!    seeds (`--seeds N`); its [`Point`]s are the runs, each a list of
//!    [`crate::scenario::Override`]s.
//! 2. A [`Sweep`] checks the base scenario and every point before any run, and fixes the
//!    columns of `results.csv` ([`ResultsLayout`]: parameters, the [`crate::RunSummary`]
//!    metrics, `error`).
//! 3. [`Sweep::run`] runs the points not yet in the file on a rayon pool, appending each
//!    row whole as its run ends ([`ResultsFile`]); a complete sweep rewrites the file in
//!    plan order and draws the heat maps of a 2-D grid ([`heat_maps`], feature `figures`).
//!    [`evaluate`] is one point's row, for other schedulers (the Python package's Dask
//!    sweep ships points as plain data and appends the rows it gets back).
//!
//! The engine under it, [`study`], runs any [`Study`]: independent runs with their own
//! points and metrics, one row each, resumable in the same way (the paper example's
//! sensitivity study runs every case file of the rig per variation).

#[cfg(feature = "figures")]
mod heatmap;
mod plan;
mod results;
mod runner;
pub mod study;

#[cfg(feature = "figures")]
pub use heatmap::{heat_maps, Mark};
pub use plan::{split_values, Axis, Point, Spacing, SweepPlan, MAX_RUNS, SEED_KEY};
pub use results::{parameter_text, ResultsError, ResultsFile, ResultsLayout, ERROR_COLUMN};
pub use runner::{evaluate, Sweep, SCENARIO_FILE};
pub use study::{
    parallel_map, PointOutcome, Progress, Study, SweepError, SweepOutput, SweepReport, RESULTS_FILE,
};
