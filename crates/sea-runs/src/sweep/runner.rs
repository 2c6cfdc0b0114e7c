//! The sweep of one scenario: every point of a [`SweepPlan`] is the scenario with the
//! point's overrides, a [`Study`] run by the engine of [`crate::sweep::study`].

use crate::metrics::{MetricsSink, StabilitySink};
use crate::output::dir::OutputDir;
use crate::scenario::ScenarioText;
use crate::summary::RunSummary;
use crate::sweep::plan::{Point, SweepPlan};
use crate::sweep::results::{parameter_text, ResultsFile, ResultsLayout};
use crate::sweep::study::{
    self, row, PointOutcome, Progress, Study, SweepError, SweepOutput, SweepReport,
};
use sea_sim::{RowSink, SimError};
use std::ops::ControlFlow;
use std::path::Path;

/// The file the base scenario of a sweep is kept in, in its output directory, so that a
/// rerun can tell whether the results there are of the same scenario.
pub const SCENARIO_FILE: &str = "scenario.toml";

/// A sweep ready to run: the base scenario (as text, with the directory its paths are
/// relative to, [`ScenarioText::directory`]), the plan and the layout of `results.csv`.
#[derive(Clone, Debug)]
pub struct Sweep {
    base: ScenarioText,
    plan: SweepPlan,
    points: Vec<Point>,
    layout: ResultsLayout,
}

impl Sweep {
    /// Checks the sweep before any run: the base scenario builds, and every point's
    /// overrides give a scenario that reads (a misspelt key or a value of the wrong type is
    /// an error here, naming the override). What only the simulation refuses (a damper of
    /// zero for the damped-SEA loop, say) and divergence are errors of that point's row.
    pub fn new(base: ScenarioText, plan: SweepPlan) -> Result<Self, SimError> {
        let scenario = base.scenario()?;
        let simulation = scenario.build()?;
        let points = plan.points();
        for p in &points {
            base.with_overrides(&p.overrides)?;
        }
        let layout = ResultsLayout {
            parameters: plan.parameters(),
            metrics: RunSummary::names(simulation.joint_names(), scenario.stability.is_some()),
        };
        Ok(Self {
            base,
            plan,
            points,
            layout,
        })
    }

    /// The plan.
    pub fn plan(&self) -> &SweepPlan {
        &self.plan
    }

    /// Every run, in plan order.
    pub fn points(&self) -> &[Point] {
        &self.points
    }

    /// The columns of `results.csv`.
    pub fn layout(&self) -> &ResultsLayout {
        &self.layout
    }

    /// The base scenario.
    pub fn base(&self) -> &ScenarioText {
        &self.base
    }

    /// Runs every point not yet in `DIR/results.csv` on `workers` threads (default: one per
    /// core), calling `progress` after each run; `stop()` true stops the sweep at the next
    /// control cycle of every run ([`SweepError::Interrupted`]; the rows of the finished
    /// runs stay in the file). A complete sweep rewrites `results.csv` in plan order and
    /// writes what `finish` adds (the heat maps), all committed together
    /// ([`SweepOutput::complete`]).
    pub fn run(
        &self,
        dir: &Path,
        workers: Option<usize>,
        progress: &(dyn Fn(Progress) + Sync),
        stop: &(dyn Fn() -> bool + Sync),
        finish: impl FnOnce(&ResultsFile, &OutputDir) -> Result<(), SweepError>,
    ) -> Result<SweepReport, SweepError> {
        study::run(self, dir, workers, progress, stop, finish)
    }

    /// The heat maps of this sweep's `results` ([`crate::sweep::heat_maps`]) staged in `out`,
    /// `marks` on them: what a complete sweep adds to `results.csv`.
    #[cfg(feature = "figures")]
    pub fn draw_heat_maps(
        &self,
        results: &ResultsFile,
        out: &OutputDir,
        marks: &[crate::sweep::Mark],
    ) -> Result<(), SweepError> {
        crate::sweep::heat_maps(
            &self.plan,
            &self.layout,
            results.rows(),
            marks,
            out.staging(),
        )?;
        Ok(())
    }

    /// Takes the output directory `dir` for this sweep (locked: one sweep at a time) and
    /// opens its `results.csv`, after checking that the directory holds no sweep of another
    /// scenario (and recording this one's scenario, [`SCENARIO_FILE`], when it holds none).
    /// For schedulers other than [`Sweep::run`]'s pool: run [`SweepOutput::pending`] with
    /// [`evaluate`], [`SweepOutput::append`] the rows, then [`SweepOutput::complete`].
    pub fn open(&self, dir: &Path) -> Result<SweepOutput, SweepError> {
        study::open(self, dir)
    }
}

impl Study for Sweep {
    type Point = Point;

    fn identity(&self) -> (&'static str, String) {
        (SCENARIO_FILE, self.base.to_toml())
    }

    fn layout(&self) -> &ResultsLayout {
        &self.layout
    }

    fn points(&self) -> &[Point] {
        &self.points
    }

    fn parameters(&self, point: &Point) -> Vec<String> {
        point_parameters(point)
    }

    fn outcome(
        &self,
        point: &Point,
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Result<PointOutcome, String> {
        run_point(&self.base, point, stop)
    }
}

fn point_parameters(point: &Point) -> Vec<String> {
    point
        .overrides
        .iter()
        .map(|o| parameter_text(o.value()))
        .collect()
}

/// The row of one point: `base` with the point's overrides, built relative to its directory,
/// run to its end with its metrics (and stability) accumulated on the fly, so a long run
/// needs bounded memory. A build error, a divergence or a panic is the row's error; `None`
/// when `stop()` interrupted the run (it has no row, and is made again next time).
pub fn evaluate(
    base: &ScenarioText,
    point: &Point,
    layout: &ResultsLayout,
    stop: &(dyn Fn() -> bool + Sync),
) -> Option<Vec<String>> {
    row(layout, point_parameters(point), || {
        run_point(base, point, stop)
    })
}

fn run_point(
    base: &ScenarioText,
    point: &Point,
    stop: &(dyn Fn() -> bool + Sync),
) -> Result<PointOutcome, String> {
    let error = |e: SimError| e.to_string();
    let scenario = base
        .with_overrides(&point.overrides)
        .and_then(|text| text.scenario())
        .map_err(error)?;
    let mut simulation = scenario.build().map_err(error)?;
    let mut metrics = MetricsSink::new(scenario.rates.control_hz).map_err(|e| e.to_string())?;
    let mut stability = scenario
        .stability
        .map(|s| StabilitySink::new(s, simulation.duration().unwrap_or(0.0)));
    let result = {
        let mut sinks: [&mut dyn RowSink; 2] = match &mut stability {
            Some(s) => [&mut metrics, s],
            None => [&mut metrics, &mut ()],
        };
        simulation.run_into(&mut sinks, |_| {
            if stop() {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        })
    };
    let error = match result {
        Err(SimError::Interrupted { .. }) => return Ok(None),
        Err(e) => Some(e.to_string()),
        Ok(()) => None,
    };
    let completed = error.is_none();
    let summary = RunSummary {
        metrics: metrics.finish(completed),
        stable: stability.map(|s| s.finish(completed)),
    };
    Ok(Some((summary.values(simulation.joint_names()), error)))
}
