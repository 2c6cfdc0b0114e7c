//! Reproduces the paper's simulations on the 1-DOF rig (Figs. 4–8, Tables I–II,
//! section III): `cargo run --release --example paper_1dof -- --out DIR`.
//!
//! Writes DIR/metrics.json, DIR/report.md, one CSV per run and the figures; the logic is
//! `sea_experiments::paper_1dof`, this is its command line. The output directory is locked
//! and checked before the runs, and written whole at the end (`sea::sim::OutputDir`).

use clap::Parser;
use indicatif::{ProgressBar, ProgressStyle};
use sea::sim::OutputDir;
use sea_experiments::paper_1dof::{
    claims, fig4, sensitivity, sensitivity_variations, write_outputs, Reproduction, Settings,
    CASES_DIR,
};
use std::path::PathBuf;
use std::process::ExitCode;

/// Runs the chirp (Fig. 4) and the collision (Figs. 5–8) for SEA high gain, SEA low gain,
/// the damped SEA and the ideal torque source, the Fig. 4 study (link blocked and free,
/// with and without torque noise) and the sensitivity study.
#[derive(Parser)]
struct Args {
    /// Output directory (created if missing).
    #[arg(long)]
    out: PathBuf,
    /// Noise seed of every case (default: the case files' seed, 1).
    #[arg(long)]
    seed: Option<u64>,
    /// Skip the sensitivity study (the default runs it and adds it to report.md).
    #[arg(long)]
    no_sensitivity: bool,
    /// The directory of the case files (default: this repository's
    /// examples/scenarios/paper_1dof).
    #[arg(long)]
    cases: Option<PathBuf>,
}

fn main() -> ExitCode {
    let args = Args::parse();
    let cases = args
        .cases
        .clone()
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(CASES_DIR));
    let out = match OutputDir::open(&args.out) {
        Ok(out) => out,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    let settings = match args.seed {
        Some(seed) => Settings::default().with("sensors.seed", seed as i64),
        None => Settings::default(),
    };
    let variations = if args.no_sensitivity {
        Vec::new()
    } else {
        sensitivity_variations()
    };
    let total = Reproduction::run_count() * (1 + variations.len());
    let bar = ProgressBar::new(total as u64);
    bar.set_style(
        ProgressStyle::with_template("{msg:40} [{bar:40}] {pos}/{len} runs ({elapsed})")
            .expect("template")
            .progress_chars("=> "),
    );
    let tick = |label: &str| {
        bar.set_message(label.to_string());
        bar.inc(1);
    };
    let result = Reproduction::run(&cases, &settings, tick).and_then(|run| {
        let study = fig4::run(&cases, &settings)?;
        let rows = sensitivity(&cases, &variations, tick)?;
        write_outputs(&run, &study, &rows, &out)?;
        let files = out.commit()?;
        Ok((run, files))
    });
    bar.finish_and_clear();
    match result {
        Ok((run, files)) => {
            let metrics = run.metrics().expect("computed once already");
            for c in claims(&metrics) {
                println!(
                    "{} {}: {}",
                    if c.holds { "holds" } else { "FAILS" },
                    c.id,
                    c.measured
                );
            }
            println!("wrote {} files to {}", files.len(), args.out.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
