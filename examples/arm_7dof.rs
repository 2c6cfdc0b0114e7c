//! The 7-DOF arm example: `cargo run --release --example arm_7dof -- --out DIR`.
//!
//! The iiwa14 arm reaches through a table top under Cartesian compliance, as a damped SEA,
//! a standard SEA and an ideal torque source; writes DIR/metrics.json, DIR/report.md, CSVs
//! and figures. The work is done by `sea_experiments::arm_7dof`; this is its command line.
//! The output directory is locked and checked before the runs, and written whole at the
//! end (`sea::runs::OutputDir`).

use clap::Parser;
use sea_experiments::arm_7dof;
use std::path::PathBuf;
use std::process::ExitCode;

#[path = "common/cli.rs"]
mod cli;

#[derive(Parser)]
#[command(about = "iiwa14 reaching through a table top: damped SEA vs standard SEA vs ideal")]
struct Args {
    /// Output directory (created if missing).
    #[arg(long)]
    out: PathBuf,
    /// The damped-case scenario the three cases are derived from (default: this
    /// repository's examples/scenarios/arm_7dof.toml).
    #[arg(long)]
    scenario: Option<PathBuf>,
}

fn main() -> ExitCode {
    let args = Args::parse();
    let scenario = args
        .scenario
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(arm_7dof::SCENARIO));
    cli::run_cases(
        &args.out,
        |progress| arm_7dof::run(&scenario, progress),
        |run, out| run.write(out),
        |run| serde_json::json!(run.metrics()),
    )
}
