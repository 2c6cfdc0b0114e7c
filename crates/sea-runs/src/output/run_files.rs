//! The files of one run in an [`OutputDir`]: `run.csv` (one row per control cycle),
//! `metrics.json` (the [`RunSummary`], the channels and the error) and the run figures
//! (feature `figures`), all made from the rows as they come ([`RunFiles`] is a
//! [`RowSink`]), so a streamed run of any length needs bounded memory. `sea simulate`
//! streams a run into it; a run already in memory is replayed into it
//! ([`Recording::replay_into`]), which gives the same files.

use crate::error::RunError;
#[cfg(feature = "figures")]
use crate::figures::RunFigures;
use crate::metrics::{MetricsSink, Stability, StabilitySink};
use crate::output::csv::CsvFile;
use crate::output::dir::OutputDir;
use crate::summary::RunSummary;
#[cfg(doc)]
use sea_sim::Recording;
use sea_sim::{Channels, RowSink, SimError};
use serde_json::{json, Value};

/// What `metrics.json` says about the run besides its metrics.
#[derive(Clone, Copy, Debug)]
pub struct RunInfo<'a> {
    /// The scenario's name (the figures' title).
    pub name: &'a str,
    /// Joint names in coordinate order.
    pub joint_names: &'a [String],
    /// The layout of the rows.
    pub channels: &'a Channels,
    /// Wall-clock time of the run \[s\].
    pub wall_time_s: f64,
    /// Why the run stopped early, if it did (the error's message).
    pub error: Option<&'a str>,
}

/// The sinks of a run's files (see the module documentation).
pub struct RunFiles {
    csv: CsvFile,
    metrics: MetricsSink,
    stability: Option<StabilitySink>,
    #[cfg(feature = "figures")]
    figures: RunFigures,
}

impl RunFiles {
    /// The files of a run of `rows` rows ending at `duration` \[s\], sampled at `control_hz`
    /// and judged by `stability` if given, staged in `out`.
    pub fn create(
        out: &OutputDir,
        control_hz: f64,
        rows: usize,
        duration: f64,
        stability: Option<Stability>,
    ) -> Result<Self, RunError> {
        #[cfg(not(feature = "figures"))]
        let _ = rows;
        Ok(Self {
            csv: CsvFile::create(out.file("run.csv")?)?,
            metrics: MetricsSink::new(control_hz)?,
            stability: stability.map(|s| StabilitySink::new(s, duration)),
            #[cfg(feature = "figures")]
            figures: RunFigures::new(rows, (0.0, duration)),
        })
    }

    /// Flushes `run.csv`, draws the figures, writes `metrics.json` and returns what it says.
    /// The files take their place when `out` is committed.
    pub fn finish(self, out: &OutputDir, run: &RunInfo<'_>) -> Result<Value, RunError> {
        self.csv.finish()?;
        let rows = self.metrics.rows();
        let completed = run.error.is_none();
        let summary = RunSummary {
            metrics: self.metrics.finish(completed),
            stable: self.stability.map(|s| s.finish(completed)),
        };
        #[cfg(feature = "figures")]
        let figures: Vec<std::path::PathBuf> = self
            .figures
            .write(run.name, out.staging())?
            .iter()
            .filter_map(|p| p.file_name().map(|n| out.root().join(n)))
            .collect();
        #[cfg(not(feature = "figures"))]
        let figures: Vec<std::path::PathBuf> = Vec::new();
        let channels = run.channels;
        let value = json!({
            "scenario": run.name,
            "joint_names": run.joint_names,
            "rows": rows,
            "wall_time_s": run.wall_time_s,
            "metrics": summary,
            "channels": channels
                .iter()
                .map(|c| json!({"name": channels.name(c), "unit": channels.unit(c)}))
                .collect::<Vec<_>>(),
            "figures": figures,
            "error": run.error,
        });
        out.write_json("metrics.json", &value)?;
        Ok(value)
    }
}

impl RowSink for RunFiles {
    fn begin(&mut self, channels: &Channels) -> Result<(), SimError> {
        self.csv.begin(channels)?;
        self.metrics.begin(channels)?;
        if let Some(s) = &mut self.stability {
            s.begin(channels)?;
        }
        #[cfg(feature = "figures")]
        self.figures.begin(channels)?;
        Ok(())
    }

    fn push(&mut self, row: &[f64]) -> Result<(), SimError> {
        self.csv.push(row)?;
        self.metrics.push(row)?;
        if let Some(s) = &mut self.stability {
            s.push(row)?;
        }
        #[cfg(feature = "figures")]
        self.figures.push(row)?;
        Ok(())
    }
}
