//! The 7-DOF arm example: `cargo run --release --example arm_7dof -- --out DIR`.
//!
//! The iiwa14 arm reaches through a table top under Cartesian compliance, as a damped SEA,
//! a standard SEA and an ideal torque source; writes DIR/metrics.json, DIR/report.md, CSVs
//! and figures. The work is done by `sea_experiments::arm_7dof`; this is its command line.
//! The output directory is locked and checked before the runs, and written whole at the
//! end (`sea::sim::OutputDir`).

use clap::Parser;
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use sea::sim::OutputDir;
use sea_experiments::arm_7dof::{self, Case};
use std::path::PathBuf;
use std::process::ExitCode;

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
    let out = match OutputDir::open(&args.out) {
        Ok(out) => out,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let bars = MultiProgress::new();
    let style = ProgressStyle::with_template("{prefix:>7} [{bar:40}] {percent:>3}% ({elapsed})")
        .expect("a valid template")
        .progress_chars("=> ");
    let bar: Vec<ProgressBar> = Case::ALL
        .iter()
        .map(|c| {
            let b = bars.add(ProgressBar::new(1000));
            b.set_style(style.clone());
            b.set_prefix(c.name());
            b
        })
        .collect();
    let index = |c: Case| Case::ALL.iter().position(|&x| x == c).unwrap_or(0);
    let result = arm_7dof::run(&scenario, &|case, f| {
        bar[index(case)].set_position((f * 1000.0) as u64)
    })
    .and_then(|run| {
        bar.iter().for_each(ProgressBar::finish);
        run.write(&out)?;
        out.commit()?;
        Ok(run)
    });
    match result {
        Ok(run) => {
            println!(
                "{}",
                serde_json::to_string_pretty(&run.metrics()).unwrap_or_default()
            );
            println!(
                "wrote {} (report.md, metrics.json, CSVs, figures)",
                args.out.display()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
