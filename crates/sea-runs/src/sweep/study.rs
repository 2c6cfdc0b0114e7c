//! The engine under every sweep: a [`Study`] is a list of independent runs, each one row of
//! `results.csv` (its parameters, its metrics, its error), run on a pool of worker threads,
//! each row appended whole as its run ends, the rows already in the file skipped. A
//! [`crate::sweep::Sweep`] is the study of one scenario over a [`crate::sweep::SweepPlan`];
//! other studies bring their own points and metrics (the paper example's sensitivity study
//! runs every case file of the rig per variation and reports the claims' numbers).

use crate::output::dir::{OutputDir, OutputError};
use crate::summary::MetricValue;
use crate::sweep::results::{ResultsError, ResultsFile, ResultsLayout};
use rayon::prelude::*;
use sea_sim::SimError;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// The results table.
pub const RESULTS_FILE: &str = "results.csv";

/// Why a sweep could not run or finish.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SweepError {
    /// The base scenario or a point's overrides are invalid (before any run).
    #[error(transparent)]
    Setup(#[from] SimError),
    /// The output directory cannot be used.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A heat map could not be drawn.
    #[cfg(feature = "figures")]
    #[error(transparent)]
    Figure(#[from] crate::figures::FigureError),
    /// `results.csv` cannot be used.
    #[error(transparent)]
    Results(#[from] ResultsError),
    /// The directory holds a sweep of another scenario.
    #[error("'{}' holds a sweep of another scenario (its {file} differs from this one); use another output directory", dir.display())]
    OtherScenario {
        /// The output directory.
        dir: PathBuf,
        /// The file that tells studies apart ([`Study::identity`]).
        file: &'static str,
    },
    /// The sweep was stopped before every run was made; the finished ones are in the file.
    #[error("interrupted with {finished} of {total} runs finished (kept in '{}'); run the same sweep again to make the rest", results.display())]
    Interrupted {
        /// Rows in `results.csv`.
        finished: usize,
        /// Runs of the sweep.
        total: usize,
        /// The results file.
        results: PathBuf,
    },
}

/// Where a sweep is, for a progress display.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    /// Runs with a row, this time and before.
    pub finished: usize,
    /// Runs of the sweep.
    pub total: usize,
    /// Rows with an error.
    pub failed: usize,
}

/// What a completed sweep did.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepReport {
    /// Runs of the sweep.
    pub total: usize,
    /// Runs made this time.
    pub ran: usize,
    /// Runs found finished in `results.csv`.
    pub skipped: usize,
    /// Rows with an error (a diverged run, a setting the simulation refused).
    pub failed: usize,
    /// The files of the sweep, in place.
    pub files: Vec<PathBuf>,
    /// Wall-clock time \[s\].
    pub wall_time_s: f64,
}

/// The metrics of one run and the error that ended it early, if any; `None` when the run
/// was interrupted (it has no row, and is made again next time).
pub type PointOutcome = Option<(Vec<(String, MetricValue)>, Option<String>)>;

/// Independent runs whose rows make one resumable `results.csv`.
pub trait Study: Sync {
    /// One run.
    type Point: Sync;

    /// The file kept in the output directory and its text, which tell this study's
    /// results from another's (a rerun into a directory whose file differs is refused).
    fn identity(&self) -> (&'static str, String);

    /// The columns of `results.csv`.
    fn layout(&self) -> &ResultsLayout;

    /// Every run, in the row order of the final `results.csv`.
    fn points(&self) -> &[Self::Point];

    /// The parameter fields `point`'s row starts with; they name the run, so they differ
    /// between the points of a study.
    fn parameters(&self, point: &Self::Point) -> Vec<String>;

    /// Runs `point`; `stop()` true interrupts it. A setting the simulation refuses or a
    /// divergence is an `Err` (the row's error) or the error of the outcome.
    fn outcome(
        &self,
        point: &Self::Point,
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Result<PointOutcome, String>;

    /// The row of `point` ([`row`] of [`Study::outcome`]); `None` when interrupted.
    fn row(&self, point: &Self::Point, stop: &(dyn Fn() -> bool + Sync)) -> Option<Vec<String>> {
        row(self.layout(), self.parameters(point), || {
            self.outcome(point, stop)
        })
    }
}

/// The fields of a run's row in `layout`: its `parameters`, then what `run` gives, with
/// its panics caught (a panic is the row's error, never the end of the study); `None` when
/// the run was interrupted.
pub fn row(
    layout: &ResultsLayout,
    parameters: Vec<String>,
    run: impl FnOnce() -> Result<PointOutcome, String>,
) -> Option<Vec<String>> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(run)) {
        Ok(Ok(Some((values, error)))) => Some(layout.fields(parameters, Some(&values), error)),
        Ok(Ok(None)) => None,
        Ok(Err(e)) => Some(layout.fields(parameters, None, Some(e))),
        Err(panic) => {
            let message = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            Some(layout.fields(
                parameters,
                None,
                Some(format!(
                    "internal error (a bug of sea): the run panicked: {message}"
                )),
            ))
        }
    }
}

/// Takes the output directory `dir` for `study` (locked: one sweep at a time) and opens its
/// `results.csv`, after checking that the directory holds no other study (and recording
/// this one's [`Study::identity`] when it holds none). For schedulers other than [`run`]'s
/// pool: run [`SweepOutput::pending`] with [`Study::row`], [`SweepOutput::append`] the rows,
/// then [`SweepOutput::complete`].
pub fn open<S: Study>(study: &S, dir: &std::path::Path) -> Result<SweepOutput, SweepError> {
    let out = OutputDir::open(dir)?;
    let (file, text) = study.identity();
    let kept = out.root().join(file);
    match std::fs::read_to_string(&kept) {
        Ok(previous) if previous == text => {}
        Ok(_) => {
            return Err(SweepError::OtherScenario {
                dir: out.root().to_path_buf(),
                file,
            })
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            let tmp = out.root().join(format!(".{file}.tmp"));
            std::fs::write(&tmp, text)
                .and_then(|()| std::fs::rename(&tmp, &kept))
                .map_err(|source| OutputError::Io {
                    path: kept.clone(),
                    source,
                })?;
        }
        Err(source) => return Err(OutputError::Io { path: kept, source }.into()),
    }
    let points: Vec<Vec<String>> = study.points().iter().map(|p| study.parameters(p)).collect();
    let results = ResultsFile::open(&out.root().join(RESULTS_FILE), study.layout(), &points)?;
    Ok(SweepOutput {
        out,
        results,
        total: points.len(),
    })
}

/// Runs every point of `study` not yet in `DIR/results.csv` on `workers` threads (default:
/// one per core), calling `progress` after each run; `stop()` true stops the study at the
/// next control cycle of every run ([`SweepError::Interrupted`]; the rows of the finished
/// runs stay in the file). A complete study rewrites `results.csv` in plan order and writes
/// what `finish` adds (the heat maps, say), all committed together
/// ([`SweepOutput::complete`]).
pub fn run<S: Study>(
    study: &S,
    dir: &std::path::Path,
    workers: Option<usize>,
    progress: &(dyn Fn(Progress) + Sync),
    stop: &(dyn Fn() -> bool + Sync),
    finish: impl FnOnce(&ResultsFile, &OutputDir) -> Result<(), SweepError>,
) -> Result<SweepReport, SweepError> {
    let start = Instant::now();
    let output = open(study, dir)?;
    let total = study.points().len();
    let skipped = output.results().finished();
    let failed = AtomicUsize::new(count_failed(output.results()));
    let finished = AtomicUsize::new(skipped);
    let pending = output.pending(study);
    let output = Mutex::new(output);
    let failure: Mutex<Option<SweepError>> = Mutex::new(None);
    let halt = AtomicBool::new(false);
    let halted = || halt.load(Ordering::Relaxed) || stop();
    progress(Progress {
        finished: skipped,
        total,
        failed: failed.load(Ordering::Relaxed),
    });
    parallel_map(&pending, workers, &halted, |point| {
        let Some(fields) = study.row(point, &halted) else {
            return;
        };
        let error = !fields.last().is_none_or(String::is_empty);
        let appended = output.lock().expect("output lock").append(fields);
        match appended {
            Ok(()) => {
                failed.fetch_add(usize::from(error), Ordering::Relaxed);
                progress(Progress {
                    finished: finished.fetch_add(1, Ordering::Relaxed) + 1,
                    total,
                    failed: failed.load(Ordering::Relaxed),
                });
            }
            Err(e) => {
                failure.lock().expect("failure lock").get_or_insert(e);
                halt.store(true, Ordering::Relaxed);
            }
        }
    })?;
    if let Some(e) = failure.into_inner().expect("failure lock") {
        return Err(e);
    }
    let output = output.into_inner().expect("output lock");
    let failed = count_failed(output.results());
    let files = output.complete(finish)?;
    Ok(SweepReport {
        total,
        ran: total - skipped,
        skipped,
        failed,
        files,
        wall_time_s: start.elapsed().as_secs_f64(),
    })
}

/// A study's output directory while it runs ([`open`]).
#[derive(Debug)]
pub struct SweepOutput {
    out: OutputDir,
    results: ResultsFile,
    total: usize,
}

impl SweepOutput {
    /// The rows so far.
    pub fn results(&self) -> &ResultsFile {
        &self.results
    }

    /// The points of `study` that have no row yet, in plan order.
    pub fn pending<'s, S: Study>(&self, study: &'s S) -> Vec<&'s S::Point> {
        study
            .points()
            .iter()
            .enumerate()
            .filter(|(i, _)| !self.results.is_finished(*i))
            .map(|(_, p)| p)
            .collect()
    }

    /// Appends the row of a finished run ([`Study::row`]'s fields), whole, at once.
    pub fn append(&mut self, fields: Vec<String>) -> Result<(), SweepError> {
        Ok(self.results.append(fields)?)
    }

    /// With every run finished: stages `results.csv` in plan order and what `finish` adds
    /// (the heat maps, say), and commits them ([`OutputDir::commit`]); returns the files.
    /// With runs missing: [`SweepError::Interrupted`], the rows kept.
    pub fn complete(
        self,
        finish: impl FnOnce(&ResultsFile, &OutputDir) -> Result<(), SweepError>,
    ) -> Result<Vec<PathBuf>, SweepError> {
        if self.results.finished() < self.total {
            return Err(SweepError::Interrupted {
                finished: self.results.finished(),
                total: self.total,
                results: self.out.root().join(RESULTS_FILE),
            });
        }
        self.out
            .write(RESULTS_FILE, self.results.sorted_text().as_bytes())?;
        finish(&self.results, &self.out)?;
        Ok(self.out.commit()?)
    }
}

/// Runs `work` on every item on a pool of `workers` threads (default: one per core), each
/// item a task of its own so that the pool balances runs of different lengths; once
/// `stop()` is true the items not yet started are skipped (their result is `None`). The
/// results come back in the order of `items`. The scheduling of [`run`], for other work
/// made of independent runs (`sea.simulate_many`).
pub fn parallel_map<T: Sync, R: Send>(
    items: &[T],
    workers: Option<usize>,
    stop: &(dyn Fn() -> bool + Sync),
    work: impl Fn(&T) -> R + Sync,
) -> Result<Vec<Option<R>>, SimError> {
    if workers == Some(0) {
        return Err(SimError::InvalidConfig {
            field: "workers".into(),
            reason: "must be at least 1 (or absent: one per core)".into(),
        });
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(workers.unwrap_or(0))
        .build()
        .map_err(|e| SimError::InvalidConfig {
            field: "workers".into(),
            reason: format!("cannot start the worker threads: {e}"),
        })?;
    Ok(pool.install(|| {
        items
            .par_iter()
            .with_max_len(1)
            .map(|item| (!stop()).then(|| work(item)))
            .collect()
    }))
}

fn count_failed(results: &ResultsFile) -> usize {
    results
        .rows()
        .filter(|r| !r.last().is_none_or(|e| e.is_empty()))
        .count()
}
