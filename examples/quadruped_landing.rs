//! The quadruped example: `cargo run --release --example quadruped_landing -- --out DIR`.
//!
//! ANYmal C on SEAs, held standing by joint compliance (31) with the standing robot's
//! gravity compensation, dropped 15 cm onto the ground as a damped SEA, a standard SEA and
//! an ideal torque source; writes DIR/metrics.json, DIR/report.md, CSVs and figures. The
//! work is done by `sea_experiments::quadruped_landing`; this is its command line. The
//! output directory is locked and checked before the runs, and written whole at the end
//! (`sea::runs::OutputDir`).

use clap::Parser;
use sea_experiments::quadruped_landing;
use std::path::PathBuf;
use std::process::ExitCode;

#[path = "common/cli.rs"]
mod cli;

#[derive(Parser)]
#[command(about = "ANYmal C dropped onto the ground: damped SEA vs standard SEA vs ideal")]
struct Args {
    /// Output directory (created if missing).
    #[arg(long)]
    out: PathBuf,
}

fn main() -> ExitCode {
    let args = Args::parse();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    cli::run_cases(
        &args.out,
        |progress| quadruped_landing::run(&root, progress),
        |run, out| run.write(out),
        |run| serde_json::json!(run.metrics()),
    )
}
