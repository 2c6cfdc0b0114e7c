//! `sea simulate SCENARIO --out DIR`
//!
//! The run streams its rows to `DIR/run.csv`, the metrics and the figures as they are made
//! ([`RunFiles`]), so memory does not grow with the duration. The outputs are written in a
//! staging directory and committed at the end ([`OutputDir`]): a second run into `DIR`
//! fails at once, an unwritable `DIR` fails before the run, and an interrupt (Ctrl-C,
//! SIGTERM) stops the run at the next control cycle and commits what was simulated, with
//! the interruption as its error. Either way `DIR` holds the complete outputs of one run.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use sea::runs::{interrupt, OutputDir, RunFiles, RunInfo, Scenario};
use serde_json::Value;
use std::error::Error;
use std::ops::ControlFlow;
use std::path::PathBuf;
use std::time::{Duration, Instant};

#[derive(clap::Args)]
pub struct Args {
    /// The scenario file (TOML; see docs/scenarios.md).
    scenario: PathBuf,
    /// Directory for run.csv, metrics.json and the figures (created if missing; it must not
    /// be in use by another run).
    #[arg(long)]
    out: PathBuf,
}

pub fn run(args: &Args) -> Result<Value, Box<dyn Error>> {
    let scenario = Scenario::from_file(&args.scenario)?;
    let out = OutputDir::open(&args.out)?;
    let mut simulation = scenario.build()?;
    // The robot's load warnings, once.
    let urdf = scenario.directory().join(&scenario.robot.urdf);
    for w in simulation.model().warnings() {
        eprintln!("warning: {}: {w}", urdf.display());
    }
    for m in simulation.skipped_meshes() {
        eprintln!(
            "warning: collision mesh '{}' of link '{}' skipped: {}",
            m.filename, m.link, m.reason
        );
    }
    let rows = simulation.rows().unwrap_or(0);
    let duration = simulation.duration().unwrap_or(0.0);
    // From now on Ctrl-C stops the run instead of the process: before the staged run.csv
    // exists, so that a SIGINT sent as soon as it appears is already caught.
    interrupt::install_handler();
    let mut files = RunFiles::create(
        &out,
        scenario.rates.control_hz,
        rows as usize,
        duration,
        scenario.stability,
    )?;
    // A progress bar, shown only once the run has taken more than a second.
    let bar = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::hidden());
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {percent}% ({elapsed})")?
            .progress_chars("=> "),
    );
    bar.set_message(format!("simulating {duration:.2} s"));
    let start = Instant::now();
    let mut shown = false;
    let result = simulation.run_into(&mut files, |fraction| {
        if !shown && start.elapsed() > Duration::from_secs(1) {
            bar.set_draw_target(ProgressDrawTarget::stderr());
            shown = true;
        }
        bar.set_position((fraction * 1000.0) as u64);
        if interrupt::requested() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    });
    bar.finish_and_clear();
    let error = result.err();
    let message = error.as_ref().map(|e| e.to_string());
    let summary = files.finish(
        &out,
        &RunInfo {
            name: &scenario.name,
            joint_names: simulation.joint_names(),
            channels: simulation.channels(),
            wall_time_s: start.elapsed().as_secs_f64(),
            error: message.as_deref(),
        },
    )?;
    out.commit()?;
    match error {
        // What was recorded until then is written; the error is still an error.
        Some(e) => Err(format!(
            "{e} (recorded until then: {} and {})",
            args.out.join("run.csv").display(),
            args.out.join("metrics.json").display()
        )
        .into()),
        None => Ok(summary),
    }
}
