//! `sea simulate SCENARIO --out DIR`

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use sea::sim::{RunMetrics, Scenario};
use serde_json::{json, Value};
use std::error::Error;
use std::path::PathBuf;
use std::time::{Duration, Instant};

#[derive(clap::Args)]
pub struct Args {
    /// The scenario file (TOML; see docs/scenarios.md).
    scenario: PathBuf,
    /// Directory for run.csv, metrics.json and the figures (created if missing).
    #[arg(long)]
    out: PathBuf,
}

pub fn run(args: &Args) -> Result<Value, Box<dyn Error>> {
    let scenario = Scenario::from_file(&args.scenario)?;
    let base = args
        .scenario
        .parent()
        .map(PathBuf::from)
        .unwrap_or_default();
    let mut simulation = scenario.build(&base)?;
    // The robot's load warnings, once (the simulation holds the same model).
    let urdf = base.join(&scenario.robot.urdf);
    for w in sea::dynamics::Model::from_urdf_file(&urdf)?.warnings() {
        eprintln!("warning: {}: {w}", urdf.display());
    }
    for m in simulation.skipped_meshes() {
        eprintln!(
            "warning: collision mesh '{}' of link '{}' skipped: {}",
            m.filename, m.link, m.reason
        );
    }
    std::fs::create_dir_all(&args.out)
        .map_err(|e| format!("cannot create '{}': {e}", args.out.display()))?;
    // A progress bar, shown only once the run has taken more than a second.
    let bar = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::hidden());
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {percent}% ({elapsed})")?
            .progress_chars("=> "),
    );
    bar.set_message(format!("simulating {:.2} s", simulation.duration()));
    let start = Instant::now();
    let mut shown = false;
    let outcome = simulation.run(|fraction| {
        if !shown && start.elapsed() > Duration::from_secs(1) {
            bar.set_draw_target(ProgressDrawTarget::stderr());
            shown = true;
        }
        bar.set_position((fraction * 1000.0) as u64);
    });
    bar.finish_and_clear();
    let joints = simulation.joint_names().to_vec();
    let csv = args.out.join("run.csv");
    outcome
        .recording
        .write_csv(&csv)
        .map_err(|e| format!("cannot write '{}': {e}", csv.display()))?;
    let figures = sea::sim::figures::write_run_figures(
        &outcome.recording,
        &joints,
        &scenario.name,
        &args.out,
    )?;
    let metrics = RunMetrics::compute(
        &outcome.recording,
        &joints,
        scenario.rates.control_hz,
        outcome.error.is_none(),
    );
    let summary = json!({
        "scenario": scenario.name,
        "joint_names": joints,
        "rows": outcome.recording.len(),
        "wall_time_s": start.elapsed().as_secs_f64(),
        "metrics": metrics,
        "figures": figures,
        "error": outcome.error.as_ref().map(|e| e.to_string()),
    });
    let metrics_path = args.out.join("metrics.json");
    std::fs::write(&metrics_path, serde_json::to_string_pretty(&summary)?)
        .map_err(|e| format!("cannot write '{}': {e}", metrics_path.display()))?;
    match outcome.error {
        // What was recorded until then is written; the error is still an error.
        Some(e) => Err(format!(
            "{e} (recorded until then: {} and {})",
            csv.display(),
            metrics_path.display()
        )
        .into()),
        None => Ok(summary),
    }
}
